"""Provenance: every layer's opinion on a prim, a property or an instance, and the
generator that made it. Returned as JSON text."""

import json
import os

from pxr import Sdf, Usd, UsdGeom

from strata_usd.diff import format_value
from strata_usd.env import StackError
from strata_usd.inspect import check_stack, layer_label


def why(root_path, prim_path, prop_name, instance_id):
    """Where a prim's or a property's value comes from: the composed value, every layer with an
    opinion (strongest first, with its value), and the generator that made the prim (nearest
    StrataGeneratorAPI ancestor: name, version, seed, preset section and parameters). With
    `instance_id`, the prim is a PointInstancer and the answer is about that instance: its
    index, prototype, and each layer's value for it. Returned as JSON text."""
    stage = check_stack(root_path).stage
    base = os.path.dirname(os.path.abspath(root_path))
    prim = stage.GetPrimAtPath(prim_path)
    if not prim:
        raise StackError(f"{prim_path}: no such prim in {layer_label(stage.GetRootLayer().identifier, base)}")
    out = {"prim": prim_path, "type": str(prim.GetTypeName()),
           "specs": [{"layer": layer_label(s.layer.identifier, base), "path": str(s.path),
                      "specifier": str(s.specifier).rsplit("Specifier", 1)[-1]} for s in prim.GetPrimStack()
                     if not s.layer.anonymous]}
    if prop_name is not None:
        prop = prim.GetProperty(prop_name)
        if not prop:
            raise StackError(f"{prim_path}.{prop_name}: no such property")
        out["property"] = _opinions(prop, base, None)
    if instance_id is not None:
        out["instance"] = _instance(stage, prim, instance_id, base)
    out["generator"] = _provenance_of(prim)
    return json.dumps(out)


def _opinions(prop, base, index):
    """The composed value of a property and each layer's opinion, strongest first; with
    `index`, only that element of array values."""
    def pick(value):
        if index is None or value is None:
            return format_value(value)
        return format_value(value[index]) if index < len(value) else f"(no element {index}: {len(value)} elements)"

    composed = prop.Get() if isinstance(prop, Usd.Attribute) else [str(t) for t in prop.GetTargets()]
    opinions = []
    for spec in prop.GetPropertyStack(Usd.TimeCode.Default()):
        if spec.layer.anonymous:
            continue
        entry = {"layer": layer_label(spec.layer.identifier, base), "path": str(spec.path)}
        if isinstance(spec, Sdf.AttributeSpec):
            if spec.HasDefaultValue():
                entry["value"] = pick(spec.default)
            samples = spec.layer.ListTimeSamplesForPath(spec.path)
            if samples:
                entry["samples"] = len(samples)
                entry["value_at_first_sample"] = pick(spec.layer.QueryTimeSample(spec.path, samples[0]))
        else:
            entry["value"] = str(spec.targetPathList)
        opinions.append(entry)
    return {"name": prop.GetName(), "composed": pick(composed), "opinions": opinions}


def _instance(stage, prim, instance_id, base):
    inst = UsdGeom.PointInstancer(prim)
    if not inst:
        raise StackError(f"{prim.GetPath()}: not a PointInstancer, so it has no instance {instance_id}")
    ids = inst.GetIdsAttr().Get()
    ids = list(ids) if ids is not None else list(range(len(inst.GetProtoIndicesAttr().Get() or [])))
    if instance_id not in ids:
        raise StackError(f"{prim.GetPath()}: no instance with id {instance_id} ({len(ids)} instances)")
    index = ids.index(instance_id)
    proto_index = int(inst.GetProtoIndicesAttr().Get()[index])
    prototype = inst.GetPrototypesRel().GetTargets()[proto_index]
    arrays = [a for a in (inst.GetPositionsAttr(), inst.GetOrientationsAttr(), inst.GetScalesAttr(),
                          inst.GetProtoIndicesAttr()) if a.HasAuthoredValue()]
    return {"id": instance_id, "index": index, "prototype": str(prototype),
            "properties": [_opinions(a, base, index) for a in arrays],
            "prototype_generator": _provenance_of(stage.GetPrimAtPath(prototype))}


def _provenance_of(prim):
    """StrataGeneratorAPI of the prim or its nearest ancestor, or, below a prototype that
    references an asset, of the asset's root."""
    p = prim
    while p and not p.IsPseudoRoot():
        name = p.GetAttribute("strata:generator:name")
        if name and name.HasValue():
            def get(field, p=p):
                attr = p.GetAttribute(f"strata:generator:{field}")
                return attr.Get() if attr else None

            params = [(a.GetName()[len("strata:generator:params:"):].replace(":", "."), format_value(a.Get()))
                      for a in p.GetAttributes() if a.GetName().startswith("strata:generator:params:")]
            return {"prim": str(p.GetPath()), "name": str(name.Get()), "version": get("version"),
                    "seed": get("seed"), "preset": str(get("preset") or ""), "params": params}
        if p == prim:
            # A prototype holds its asset below it: look one level down too.
            for child in p.GetChildren():
                a = child.GetAttribute("strata:generator:name")
                if a and a.HasValue():
                    return _provenance_of(child)
        p = p.GetParent()
    return None
