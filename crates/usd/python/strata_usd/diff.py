"""Semantic diffs: two versions of one layer spec by spec, and two composed stages'
values of the properties an override changes. Returned as JSON text, which the Rust side
parses into its own types."""

import json
import os

import numpy as np
from pxr import Sdf, Usd

from strata_usd.inspect import check_stack, open_layer

# How many changed elements of an array a diff shows with their values.
DIFF_SAMPLES = 5


def diff_layers(path_a, path_b, tolerance):
    """What changed between two versions of one layer, spec by spec: prims added and removed,
    and per changed prim each field (attribute value, time samples, metadata) with its old and
    new value. Arrays are summarised (lengths, how many elements changed, the largest change,
    the first few changed elements), so the size follows the change, not the data. Each prim
    names the generator that made it (the nearest StrataGeneratorAPI ancestor), if any.
    Returned as JSON text."""
    a = open_layer(os.path.abspath(path_a), None) if path_a else None
    b = open_layer(os.path.abspath(path_b), None) if path_b else None
    specs_a, specs_b = _prim_specs(a), _prim_specs(b)
    out = {"metadata": _fields_diff(_info(a.pseudoRoot) if a else {}, _info(b.pseudoRoot) if b else {}, tolerance),
           "added": [], "removed": [], "changed": []}
    for path in sorted(set(specs_a) | set(specs_b)):
        sa, sb = specs_a.get(path), specs_b.get(path)
        generator = _generator_of(b if sb else a, path)
        if sa is None or sb is None:
            spec = sb or sa
            entry = {"path": path, "type": spec.typeName, "generator": generator}
            if sa is None:
                # What an added prim authors (an override's values, most often).
                entry["fields"] = [f for f in _fields_diff({}, _prim_fields(sb), tolerance) if f["name"][0] != "["]
            out["added" if sa is None else "removed"].append(entry)
            continue
        fields = _fields_diff(_prim_fields(sa), _prim_fields(sb), tolerance)
        if fields:
            out["changed"].append({"path": path, "generator": generator, "fields": fields})
    return json.dumps(out)


def _prim_specs(layer):
    if layer is None:
        return {}
    found = {}
    layer.Traverse(Sdf.Path.absoluteRootPath, lambda p: found.__setitem__(str(p), None) if p.IsPrimPath() else None)
    return {p: layer.GetPrimAtPath(p) for p in found}


def _info(spec):
    return {k: spec.GetInfo(k) for k in spec.ListInfoKeys() if k not in ("primChildren", "properties")}


def _prim_fields(spec):
    """Every field of a prim spec by name: its metadata, and each property's metadata and
    value (a property's time samples are one field, `name.timeSamples`)."""
    fields = {f"[{k}]": v for k, v in _info(spec).items()}
    for prop in spec.properties:
        for key, value in _info(prop).items():
            if key == "default":
                fields[prop.name] = value
            elif key == "timeSamples":
                fields[f"{prop.name}.timeSamples"] = value
            elif key == "targetPaths":
                fields[f"{prop.name}.targets"] = value
            elif key == "connectionPaths":
                fields[f"{prop.name}.connect"] = value
            elif key not in ("custom",):
                fields[f"{prop.name} [{key}]"] = value
    return fields


def _generator_of(layer, path):
    p = Sdf.Path(path)
    while p != Sdf.Path.absoluteRootPath:
        spec = layer.GetPrimAtPath(p)
        attr = spec.attributes.get("strata:generator:name") if spec else None
        if attr is not None and attr.default:
            return str(attr.default)
        p = p.GetParentPath()
    return ""


def _fields_diff(fa, fb, tolerance):
    out = []
    for name in sorted(set(fa) | set(fb)):
        if name not in fa:
            out.append({"name": name, "added": format_value(fb[name])})
        elif name not in fb:
            out.append({"name": name, "removed": format_value(fa[name])})
        elif name.endswith(".timeSamples"):
            change = _samples_diff(fa[name], fb[name], tolerance)
            if change:
                out.append({"name": name, **change})
        else:
            change = _value_diff(fa[name], fb[name], tolerance)
            if change:
                out.append({"name": name, **change})
    # A property added or removed whole: its own metadata (type, variability) says nothing more.
    whole = {f["name"] for f in out if "added" in f or "removed" in f}
    return [f for f in out if " [" not in f["name"] or f["name"].split(" [")[0] not in whole]


def _samples_diff(a, b, tolerance):
    """Time samples: the times added, removed and changed, and the first changed time's value
    diff."""
    a, b = (a if isinstance(a, dict) else {}), (b if isinstance(b, dict) else {})
    changed = [t for t in sorted(set(a) & set(b)) if _value_diff(a[t], b[t], tolerance)]
    added, removed = sorted(set(b) - set(a)), sorted(set(a) - set(b))
    if not (changed or added or removed):
        return None
    out = {"samples": {"times": len(b), "added": [float(t) for t in added[:DIFF_SAMPLES]],
                       "removed": [float(t) for t in removed[:DIFF_SAMPLES]],
                       "changed": [float(t) for t in changed[:DIFF_SAMPLES]],
                       "changed_count": len(changed)}}
    if changed:
        out["samples"]["first"] = _value_diff(a[changed[0]], b[changed[0]], tolerance)
    return out


def _numeric(value):
    """The value as a numeric array (element rows of components), or None if not numeric.
    Integers stay integers: ids are 64-bit and would lose digits as floats."""
    if isinstance(value, (bool, str)) or value is None:
        return None
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError):
        return None
    if arr.dtype.kind == "f":
        return arr.astype(np.float64)
    return arr if arr.dtype.kind in "iu" else None


def _changed(a, b, tolerance):
    """Per element (row), whether it changed: beyond the tolerance for floats, at all for
    integers (the tolerance is for floats only)."""
    if a.dtype.kind == "f" or b.dtype.kind == "f":
        moved = np.abs(a.astype(np.float64) - b.astype(np.float64)) > tolerance
    else:
        moved = a != b
    return moved.reshape(len(moved), -1).any(axis=1) if moved.ndim else moved.reshape(1)


def _is_array(value):
    return type(value).__module__.endswith("Vt") and hasattr(value, "__len__")


def _value_diff(a, b, tolerance):
    na, nb = _numeric(a), _numeric(b)
    if na is not None and nb is not None and na.shape == nb.shape:
        if na.size == 0 or not _changed(na, nb, tolerance).any():
            return None
    elif _is_array(a) and _is_array(b) and len(a) == len(b):
        if all(x == y for x, y in zip(a, b)):
            return None
    elif a == b:
        return None
    if not (_is_array(a) or _is_array(b)):
        return {"value": {"old": format_value(a), "new": format_value(b)}}
    return {"array": _array_diff(a, b, na, nb, tolerance)}


def _array_diff(a, b, na, nb, tolerance):
    out = {"type": type(b).__name__, "old_len": len(a), "new_len": len(b)}
    n = min(len(a), len(b))
    if na is not None and nb is not None and n and na.ndim == nb.ndim:
        da, db = na[:n].reshape(n, -1), nb[:n].reshape(n, -1)
        if da.shape == db.shape:
            changed = np.nonzero(_changed(da, db, tolerance))[0]
            delta = np.abs(da[changed].astype(np.float64) - db[changed].astype(np.float64))
            out["largest"] = float(delta.max()) if len(changed) else 0.0
        else:
            changed = np.arange(n)
    else:
        changed = np.array([i for i in range(n) if a[i] != b[i]], dtype=np.int64)
    out["changed"] = int(len(changed))
    out["first"] = [[int(i), format_value(a[int(i)]), format_value(b[int(i)])] for i in changed[:DIFF_SAMPLES]]
    return out


def format_value(value):
    """A short text form of a scalar, vector, matrix or small list."""
    if isinstance(value, float):
        return f"{value:.7g}"
    if isinstance(value, str):
        return repr(value)
    if _is_array(value) and len(value) > DIFF_SAMPLES:
        return f"{type(value).__name__}[{len(value)}]"
    arr = _numeric(value)
    if arr is not None and arr.ndim >= 1:
        return "(" + ", ".join(f"{x:.7g}" for x in arr.ravel()) + ")"
    if _is_array(value):
        return "[" + ", ".join(format_value(v) for v in value) + "]"
    return str(value)


def diff_composed(root_a, root_b, properties, tolerance):
    """The composed values of the given properties (`/prim.name`) in two stages: what an
    override changes as renderers see it, element by element. Returned as JSON text."""
    stages = [check_stack(root_a).stage, check_stack(root_b).stage]
    out = []
    for path in properties:
        values = []
        for stage in stages:
            prop = stage.GetPropertyAtPath(path)
            if not prop:
                values.append(None)
            elif isinstance(prop, Usd.Attribute):
                values.append(prop.Get(Usd.TimeCode.EarliestTime()))
            else:
                values.append([str(t) for t in prop.GetTargets()])
        a, b = values
        if a is None and b is None:
            continue
        if a is None or b is None:
            change = {"added": format_value(b)} if a is None else {"removed": format_value(a)}
        else:
            change = _value_diff(a, b, tolerance)
        if change:
            out.append({"name": path, **change})
    return json.dumps(out)
