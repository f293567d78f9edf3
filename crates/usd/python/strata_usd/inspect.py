"""Looking at layers as a pipeline engineer does: USD's diagnostics, checking every layer of a
stack before it is composed, validation, text dumps and text diffs."""

import difflib
import os

from pxr import Sdf, Tf, Usd, UsdShade, UsdUtils

from strata_usd.env import StackError, record

# USD's diagnostics are collected here rather than printed: the Rust side drains them, turns
# them into one-line warnings and keeps the full text for the log.
_DIAGNOSTICS = UsdUtils.CoalescingDiagnosticDelegate()


@record
class Diagnostic:
    """One of USD's diagnostics: its kind (`warning`, `status`, ...) and full text."""
    kind: str
    text: str


@record
class CheckedStack:
    """A stage composed from a stack whose every layer opened, and the opinions in it that
    have no effect, one line each."""
    stage: Usd.Stage
    warnings: list


@record
class Finding:
    """A validation result: `Error`, `Warn` or `Info`, and its message."""
    severity: str
    message: str


@record
class MaterialParam:
    """One parameter: a float for a number, three for a colour."""
    name: str
    values: list


@record
class MaterialSpec:
    path: str
    family: str
    params: list


def take_diagnostics(last=False):
    """USD's diagnostics since the last call, as Diagnostic records. The `last` call also
    drops the delegate, while USD is whole: one still registered when the process tears USD
    down can be called half-destroyed ("pure virtual method called")."""
    global _DIAGNOSTICS
    if _DIAGNOSTICS is None:
        return []
    found = [Diagnostic(d.diagnosticCodeString.replace("TF_DIAGNOSTIC_", "").replace("_TYPE", "").lower(),
                        d.commentary) for d in _DIAGNOSTICS.TakeUncoalescedDiagnostics()]
    if last:
        _DIAGNOSTICS = None
    return found


def layer_label(path, base):
    """A layer's name as a user knows it: relative to the scene folder where it lies inside."""
    if base and path.startswith(base + os.sep):
        return path[len(base) + 1:]
    return path


def open_layer(path, base):
    """Opens one layer file (re-read if this process holds an older copy), or raises
    StackError naming it with USD's reason."""
    fmt = os.path.splitext(path)[1].lstrip(".") or "usd"
    try:
        layer = Sdf.Layer.Find(path)
        if layer is None:
            layer = Sdf.Layer.FindOrOpen(path)
        elif not layer.dirty:
            # Raises if the file changed into something that does not parse; returns False
            # when it had not changed at all.
            layer.Reload()
    except Tf.ErrorException as e:
        reasons = [str(getattr(a, "commentary", a)).strip() for a in e.args] or [str(e).strip()]
        reason = "; ".join(r.replace(path + ":", "line ").replace(f"<{path}> ", "").rstrip("\n") for r in reasons)
        if fmt == "usda" and not _starts_with(path, b"#usda"):
            reason = "no `#usda 1.0` header on line 1"
        raise StackError(f"{layer_label(path, base)}: not a valid {fmt} layer: {reason}") from None
    if layer is None:
        raise StackError(f"{layer_label(path, base)}: not a valid {fmt} layer")
    return layer


def _starts_with(path, prefix):
    with open(path, "rb") as f:
        return f.read(len(prefix)) == prefix


def check_stack(root_path, sublayers=None):
    """Opens every layer that the stack composes (sub-layers, references and payloads, to any
    depth) and then the stage. A layer that is missing or does not parse raises StackError;
    nothing is composed from a partial stack. Returns the stage with Strata's warnings for
    opinions that have no effect: an `over` of a prim that no layer defines, or an attribute
    that no other layer and no schema has (most likely a misspelt name)."""
    if root_path is None:
        root = Sdf.Layer.CreateAnonymous("stack.usda")
        root.subLayerPaths = list(sublayers)
        base = os.path.commonpath([os.path.dirname(os.path.abspath(p)) for p in sublayers]) if sublayers else ""
        stack = []
    else:
        root_path = os.path.abspath(root_path)
        base = os.path.dirname(root_path)
        if not os.path.isfile(root_path):
            raise StackError(f"{root_path}: no such layer")
        root = open_layer(root_path, base)
        stack = [root]
    held, seen = [root], {root.identifier}

    def visit(layer, in_stack):
        for asset in layer.GetCompositionAssetDependencies():
            path = layer.ComputeAbsolutePath(asset)
            if path in seen:
                continue
            seen.add(path)
            is_sublayer = asset in layer.subLayerPaths
            if not os.path.isfile(path):
                how = "sub-layer" if is_sublayer else "reference or payload"
                of = layer_label(layer.identifier, base)
                raise StackError(f"{layer_label(path, base)}: missing ({how} @{asset}@ of {of})")
            child = open_layer(path, base)
            held.append(child)
            if in_stack and is_sublayer:
                stack.append(child)
            visit(child, in_stack and is_sublayer)

    visit(root, True)
    stage = _refresh(Usd.Stage.Open(root))
    if stage is None:
        raise StackError(f"{layer_label(root.identifier, base)}: the stage does not compose")
    return CheckedStack(stage, _ineffective_opinions(stage, stack, base))


def _ineffective_opinions(stage, layers, base):
    out = []
    for layer in layers:
        name = layer_label(layer.identifier, base)

        def check(spec_path):
            spec = layer.GetPrimAtPath(spec_path)
            if spec is None:
                return
            prim = stage.GetPrimAtPath(spec_path)
            if spec.specifier == Sdf.SpecifierOver and (not prim or not prim.IsDefined()):
                out.append(f"{name}: {spec_path} overrides a prim that no layer defines; the override has no effect")
                return
            if spec.specifier == Sdf.SpecifierOver and prim:
                definition = prim.GetPrimDefinition()
                for prop in spec.properties:
                    if definition.GetPropertyDefinition(prop.name):
                        continue
                    composed = prim.GetProperty(prop.name)
                    others = [s for s in composed.GetPropertyStack() if s.layer != layer] if composed else []
                    if not others:
                        out.append(f"{name}: {spec_path}.{prop.name}: no other layer and no schema has this "
                                   "property; is the name misspelt?")
            for child in spec.nameChildren:
                check(child.path)

        for child in layer.pseudoRoot.nameChildren:
            check(child.path)
    return out


def _refresh(stage):
    """Re-reads the stage's layers that changed on disk since this process loaded them (an
    edit made by another program). Only this stage's layers, and never one with unsaved
    edits: other threads may be authoring layers of their own meanwhile."""
    for layer in stage.GetUsedLayers():
        if not layer.anonymous and not layer.dirty:
            layer.Reload()
    return stage


def validate(path):
    """Runs every registered UsdValidation validator; returns Finding records."""
    from pxr import UsdValidation

    stage = check_stack(path).stage
    registry = UsdValidation.ValidationRegistry()
    context = UsdValidation.ValidationContext(registry.GetOrLoadAllValidators())
    found = [Finding(str(e.GetType()).rsplit(".", 1)[-1], e.GetErrorAsString()) for e in context.Validate(stage)]
    return found + _missing_textures(stage)


def _missing_textures(stage):
    """An error for every UsdUVTexture whose file does not resolve (a renderer would show its
    fallback colour and say nothing)."""
    out = []
    for prim in stage.Traverse():
        if prim.GetTypeName() != "Shader":
            continue
        shader = UsdShade.Shader(prim)
        if shader.GetIdAttr().Get() != "UsdUVTexture":
            continue
        attr = prim.GetAttribute("inputs:file")
        value = attr.Get() if attr else None
        if value is None or not value.path:
            out.append(Finding("Error", f"{prim.GetPath()}: UsdUVTexture has no inputs:file"))
        elif not value.resolvedPath or not os.path.isfile(value.resolvedPath):
            layer = attr.GetPropertyStack()[0].layer.identifier if attr.GetPropertyStack() else "?"
            missing = f"{prim.GetPath()}: texture {value.path} (from {os.path.basename(layer)}) is missing"
            out.append(Finding("Error", missing))
    return out


def material_specs(path):
    """Every StrataMaterialAPI prim of the composed stage with its family and parameters."""
    stage = check_stack(path).stage
    out = []
    for prim in stage.Traverse():
        if not prim.HasAPI("StrataMaterialAPI"):
            continue
        family = prim.GetAttribute("strata:material:family")
        params = []
        for a in prim.GetAttributes():
            n = a.GetName()
            if n.startswith("strata:material:params:") and a.HasValue():
                v = a.Get()
                values = [float(x) for x in v] if hasattr(v, "__len__") else [float(v)]
                params.append(MaterialParam(n[len("strata:material:params:"):], values))
        out.append(MaterialSpec(str(prim.GetPath()), str(family.Get() if family else ""), params))
    return out


def cat(path):
    return open_layer(os.path.abspath(path), os.getcwd()).ExportToString()


def diff(label_a, text_a, label_b, text_b):
    lines = difflib.unified_diff(text_a.splitlines(True), text_b.splitlines(True), label_a, label_b, n=2)
    return "".join(lines)
