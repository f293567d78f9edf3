"""UsdLux lights as Mitsuba emitters, with the units Blender's side gives them
(render/README.md, "Light convention"), so both renderers light a stage alike.

DistantLight: intensity x 2^exposure x color is the irradiance (W/m2) -> `directional`.
SphereLight: the power Blender gives it (normalize off: pi L x 4 pi r^2; on: pi x intensity)
-> `point` of intensity power / 4 pi, or with ShapingAPI's cone a `spot` (cutoff = cone
angle, the beam narrowed by the softness). RectLight/DiskLight -> a one-sided rectangle or
disk with an `area` emitter of radiance L. DomeLight: lights.dome (sky.py bakes a physical sky).
"""

import math

import numpy as np
from pxr import Gf, UsdGeom, UsdLux

from .stage import to_mitsuba


def _value(prim, name, default, t):
    a = prim.GetAttribute("inputs:" + name)
    if a and a.HasValue():
        v = a.Get(t)
        if v is not None:
            return v
    return default


def scale_of(prim, t):
    """intensity x 2^exposure, and the colour."""
    k = float(_value(prim, "intensity", 1.0, t)) * 2.0 ** float(_value(prim, "exposure", 0.0, t))
    colour = [float(c) for c in _value(prim, "color", (1.0, 1.0, 1.0), t)]
    return k, colour


def power(prim, kind, t):
    """Blender's watts for a sphere/disk/rect light (strata_pipeline.light_energy)."""
    k, _ = scale_of(prim, t)
    if bool(_value(prim, "normalize", False, t)):
        return math.pi * k
    if kind == "SphereLight":
        area = 4.0 * math.pi * float(_value(prim, "radius", 0.5, t)) ** 2
    elif kind == "DiskLight":
        area = math.pi * float(_value(prim, "radius", 0.5, t)) ** 2
    else:
        area = float(_value(prim, "width", 1.0, t)) * float(_value(prim, "height", 1.0, t))
    return math.pi * k * area if area > 0 else math.pi * k


# Turns a light's -Z (where UsdLux lights shine) into Mitsuba's +Z (spot, rectangle, disk).
_FLIP = Gf.Matrix4d(1, 0, 0, 0, 0, -1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1)


def translate(prim, t, gaps, notes):
    """Mitsuba emitter or shape dicts for a UsdLux light (not the dome): a list."""
    path = str(prim.GetPath())
    kind = prim.GetTypeName()
    world = UsdGeom.Xformable(prim).ComputeLocalToWorldTransform(t)
    k, colour = scale_of(prim, t)
    if bool(_value(prim, "enableColorTemperature", False, t)):
        gaps.add("light colour temperature (colour only)", path)
    if _value(prim, "texture:file", None, t):
        gaps.add("light texture", path)
    if kind == "DistantLight":
        d = -Gf.Vec3d(world.GetRow3(2)).GetNormalized()
        return [{"type": "directional", "direction": list(d),
                 "irradiance": {"type": "rgb", "value": [k * c for c in colour]}}]
    if kind == "SphereLight":
        watts = power(prim, kind, t)
        intensity = [watts / (4.0 * math.pi) * c for c in colour]
        shaping = prim.GetAttribute("inputs:shaping:cone:angle")
        angle = float(shaping.Get(t)) if shaping and shaping.HasValue() else 180.0
        radius = float(_value(prim, "radius", 0.5, t))
        if radius > 0:
            notes.append("%s: a SphereLight of radius %g m rendered as a point (the same "
                         "power; its shadows are sharper)" % (path, radius))
        if angle < 90.0:
            softness = float(_value(prim, "shaping:cone:softness", 0.0, t))
            if prim.GetAttribute("inputs:shaping:focus").HasAuthoredValue():
                gaps.add("ShapingAPI focus", path)
            return [{"type": "spot", "intensity": {"type": "rgb", "value": intensity},
                     "cutoff_angle": angle, "beam_width": angle * (1.0 - min(max(softness, 0.0), 1.0)),
                     "to_world": to_mitsuba(_FLIP * world)}]
        pos = world.ExtractTranslation()
        return [{"type": "point", "position": list(pos),
                 "intensity": {"type": "rgb", "value": intensity}}]
    if kind in ("RectLight", "DiskLight"):
        if kind == "RectLight":
            area = float(_value(prim, "width", 1.0, t)) * float(_value(prim, "height", 1.0, t))
            size = Gf.Matrix4d().SetScale(Gf.Vec3d(0.5 * float(_value(prim, "width", 1.0, t)),
                                                   0.5 * float(_value(prim, "height", 1.0, t)), 1))
            shape = "rectangle"
        else:
            r = float(_value(prim, "radius", 0.5, t))
            area = math.pi * r * r
            size = Gf.Matrix4d().SetScale(Gf.Vec3d(r, r, 1))
            shape = "disk"
        radiance = power(prim, kind, t) / (math.pi * area) if area > 0 else 0.0
        return [{"type": shape, "to_world": to_mitsuba(size * _FLIP * world),
                 "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": [0, 0, 0]}},
                 "emitter": {"type": "area",
                             "radiance": {"type": "rgb", "value": [radiance * c for c in colour]}}}]
    gaps.add("light type %s" % kind, path)
    return []


# Mitsuba's envmap has +Y as its pole and u = atan2(x, -z) / 2 pi. A Z-up stage's lat-long
# image as Blender's equirectangular camera renders it (rotation 90, 0, 0: the top row the
# zenith, column c at azimuth 270 - 360 (c + 0.5) / W degrees; measured) maps onto it with
# world = (-x, z, y) of Mitsuba's local direction.
Z_UP_LATLONG = np.array([[-1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 1.0, 0.0, 0.0],
                         [0.0, 0.0, 0.0, 1.0]])


def dome(prim, t, gaps):
    """A DomeLight without StrataSkyAPI: its lat-long texture as an envmap, else a constant
    radiance intensity x 2^exposure x color."""
    k, colour = scale_of(prim, t)
    tex = prim.GetAttribute("inputs:texture:file")
    asset = tex.Get(t) if tex and tex.HasValue() else None
    if asset is not None and asset.resolvedPath:
        fmt = str(_value(prim, "texture:format", "automatic", t))
        if fmt not in ("automatic", "latlong"):
            gaps.add("DomeLight texture format %s (read as latlong)" % fmt, str(prim.GetPath()))
        world = np.array(UsdGeom.Xformable(prim).ComputeLocalToWorldTransform(t)).T
        import mitsuba as mi
        return {"type": "envmap", "filename": asset.resolvedPath, "scale": k,
                "to_world": mi.ScalarTransform4f(world.tolist())}
    return {"type": "constant", "radiance": {"type": "rgb", "value": [k * c for c in colour]}}
