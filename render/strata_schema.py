"""Strata's API schemas as the render side reads them.

schemas/schema.usda is the one place that names a schema's properties and states their
fallbacks; a reader asks USD's schema registry for both, so Cycles, Mitsuba and ground truth
agree on an unauthored value by construction. Needs pxr with Strata's schemas registered
(PXR_PLUGINPATH_NAME naming schemas/ before pxr is first imported): Blender's bundled pxr on the
Cycles side, usd-core in .venv-mitsuba on the Mitsuba side. pxr is imported at call time, since
the Blender side puts its bundled pxr on sys.path only after bpy has loaded.
"""

import os

SCHEMAS = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "schemas")


def register_plugins():
    """Put Strata's schemas/ on PXR_PLUGINPATH_NAME; USD reads it once, when pxr is first
    imported, so this runs before anything imports pxr (or bpy, which loads its own)."""
    paths = [p for p in os.environ.get("PXR_PLUGINPATH_NAME", "").split(os.pathsep) if p]
    if not any(os.path.realpath(p) == os.path.realpath(SCHEMAS) for p in paths):
        paths.insert(0, SCHEMAS)
    os.environ["PXR_PLUGINPATH_NAME"] = os.pathsep.join(paths)


def read_api(prim, schema, t=None):
    """{short name: value} for every attribute of the API schema `schema` on `prim`
    (strata:fog:falloffHeight -> "falloffHeight"): the authored value at time t, else the
    schema's fallback, else None. Vectors and colours come back as tuples of floats, numbers as
    floats, tokens as strings. The schema need not be applied: a stage authored by hand with
    only some of the attributes reads the same."""
    definition = _definition(schema)
    out = {}
    for name in definition.GetPropertyNames():
        if not definition.GetPropertyDefinition(name).IsAttribute():
            continue
        attr = prim.GetAttribute(name)
        value = None
        if attr and attr.HasAuthoredValue():
            value = attr.Get() if t is None else attr.Get(t)
        if value is None:
            value = definition.GetAttributeFallbackValue(name)
        out[name.rsplit(":", 1)[1]] = _plain(value)
    return out


def has_api(prim, schema):
    """Whether the prim carries `schema`: applied, or some of its attributes authored by hand."""
    return prim.HasAPI(schema) or any(prim.GetAttribute(n).IsAuthored()
                                      for n in _definition(schema).GetPropertyNames() if prim.HasAttribute(n))


def _definition(schema):
    from pxr import Usd
    definition = Usd.SchemaRegistry().FindAppliedAPIPrimDefinition(schema)
    if definition is None:
        raise LookupError("API schema %s is not registered: PXR_PLUGINPATH_NAME must name "
                          "Strata's schemas/ folder before pxr is imported" % schema)
    return definition


def _plain(value):
    from pxr import Gf
    if isinstance(value, (Gf.Vec3f, Gf.Vec3d)):
        return tuple(float(c) for c in value)
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return value
    if isinstance(value, (int, float)):
        return float(value)
    return str(value)
