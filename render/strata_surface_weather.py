"""Surfaces under the weather, on the Blender side: wet in rain, snow on upward faces while it
snows. The weather layer says how much (`strata:weather:wetness`, `strata:weather:snowCover`
on /World/Weather, 0..1; any stronger layer may override them); every Principled BSDF of the
scene's surface materials is changed in its node graph, so the change follows each material's
own textures:

- Wet: the albedo darker and the roughness lower, most on faces that look up (where water
  stays) and a third as much on walls. A wet soil or rock reflects less diffusely because
  water fills its pores and lowers the index contrast at the grains (Lekner and Dorf 1988):
  at wetness 1 an upward face keeps WET_ALBEDO of its albedo (wet sand and soil
  reflect about half what they do dry), a wall 85 %.
- Snow: a white matte layer where the shading normal points up, its edge broken by noise.

Ground truth is geometry and does not change. The materials of precipitation, fog, water and
other see-through surfaces (transmission) are left alone.
"""

import bpy
from strata_schema import has_api, read_api

# An upward face at wetness 1 keeps this share of its albedo, and its roughness goes to
# WET_ROUGHNESS (a film of water on it).
WET_ALBEDO = 0.5
WET_ROUGHNESS = 0.08
# Walls are wetted this much of what upward faces are.
WET_WALLS = 0.3
SNOW_ALBEDO = (0.90, 0.91, 0.94)
SNOW_ROUGHNESS = 0.55
# The normal's z where snow starts and where it covers fully (before the noise).
SNOW_FROM, SNOW_FULL = 0.45, 0.8


def read(prim, t):
    """The weather prim's surface amounts (0 where unauthored), or None when it has neither."""
    if not has_api(prim, "StrataWeatherAPI"):
        return None
    weather = read_api(prim, "StrataWeatherAPI", t)
    return {key: min(max(weather[key], 0.0), 1.0) for key in ("wetness", "snowCover")}


def _source(nt, socket, kind):
    """What feeds `socket` (the linked output, or a constant node holding its value), with the
    link removed."""
    if socket.is_linked:
        link = socket.links[0]
        source = link.from_socket
        nt.links.remove(link)
        return source
    if kind == "colour":
        node = nt.nodes.new("ShaderNodeRGB")
        node.outputs[0].default_value = tuple(socket.default_value)
    else:
        node = nt.nodes.new("ShaderNodeValue")
        node.outputs[0].default_value = float(socket.default_value)
    return node.outputs[0]


def _math(nt, op, a, b, c=None):
    node = nt.nodes.new("ShaderNodeMath")
    node.operation = op
    for i, v in enumerate((a, b) if c is None else (a, b, c)):
        if isinstance(v, (int, float)):
            node.inputs[i].default_value = float(v)
        else:
            nt.links.new(v, node.inputs[i])
    return node.outputs[0]


def _lerp_colour(nt, a, b, factor):
    """a + (b - a) x factor, colours as vectors (b a constant)."""
    sub = nt.nodes.new("ShaderNodeVectorMath")
    sub.operation = "SUBTRACT"
    sub.inputs[0].default_value = tuple(b)
    nt.links.new(a, sub.inputs[1])
    scale = nt.nodes.new("ShaderNodeVectorMath")
    scale.operation = "SCALE"
    nt.links.new(sub.outputs[0], scale.inputs[0])
    nt.links.new(factor, scale.inputs["Scale"])
    add = nt.nodes.new("ShaderNodeVectorMath")
    add.operation = "ADD"
    nt.links.new(a, add.inputs[0])
    nt.links.new(scale.outputs[0], add.inputs[1])
    return add.outputs[0]


def _lerp(nt, a, b, factor):
    """a + (b - a) x factor, floats (b a constant)."""
    return _math(nt, "MULTIPLY_ADD", factor, _math(nt, "SUBTRACT", b, a), a)


def _up(nt):
    """The shading normal's world z."""
    geometry = nt.nodes.new("ShaderNodeNewGeometry")
    split = nt.nodes.new("ShaderNodeSeparateXYZ")
    nt.links.new(geometry.outputs["Normal"], split.inputs[0])
    return split.outputs["Z"]


def _wet_factor(nt, wetness):
    """wetness x (WET_WALLS + (1 - WET_WALLS) x max(up, 0))."""
    up = _math(nt, "MAXIMUM", _up(nt), 0.0)
    return _math(nt, "MULTIPLY", _math(nt, "MULTIPLY_ADD", up, 1.0 - WET_WALLS, WET_WALLS), wetness)


def _snow_factor(nt, cover):
    """cover x smoothstep(SNOW_FROM, SNOW_FULL, up + noise), the noise breaking the edge."""
    noise = nt.nodes.new("ShaderNodeTexNoise")
    noise.inputs["Scale"].default_value = 6.0
    jitter = _math(nt, "MULTIPLY_ADD", noise.outputs["Fac"], 0.3, -0.15)
    ramp = nt.nodes.new("ShaderNodeMapRange")
    ramp.interpolation_type = "SMOOTHSTEP"
    nt.links.new(_math(nt, "ADD", _up(nt), jitter), ramp.inputs["Value"])
    ramp.inputs["From Min"].default_value = SNOW_FROM
    ramp.inputs["From Max"].default_value = SNOW_FULL
    return _math(nt, "MULTIPLY", ramp.outputs["Result"], cover)


def _weathered(bsdf):
    """Whether a Principled BSDF is an opaque surface's (not glass, water or a drop)."""
    t = bsdf.inputs.get("Transmission Weight")
    return t is None or t.is_linked or t.default_value < 0.5


SKIPPED_PREFIXES = ("strata_precipitation_", "strata_fog", "strata_water")


def apply(materials, wetness, snow_cover):
    """Wets and snows every opaque Principled BSDF of `materials`; returns the names changed."""
    changed = []
    if wetness <= 0.0 and snow_cover <= 0.0:
        return changed
    for mat in materials:
        if mat.node_tree is None or mat.name.startswith(SKIPPED_PREFIXES):
            continue
        nt = mat.node_tree
        bsdfs = [n for n in nt.nodes if n.type == "BSDF_PRINCIPLED" and _weathered(n)]
        for bsdf in bsdfs:
            colour = _source(nt, bsdf.inputs["Base Color"], "colour")
            rough = _source(nt, bsdf.inputs["Roughness"], "float")
            if wetness > 0.0:
                wet = _wet_factor(nt, wetness)
                keep = _math(nt, "MULTIPLY_ADD", wet, WET_ALBEDO - 1.0, 1.0)
                scale = nt.nodes.new("ShaderNodeVectorMath")
                scale.operation = "SCALE"
                nt.links.new(colour, scale.inputs[0])
                nt.links.new(keep, scale.inputs["Scale"])
                colour = scale.outputs[0]
                rough = _lerp(nt, rough, WET_ROUGHNESS, wet)
            if snow_cover > 0.0:
                snow = _snow_factor(nt, snow_cover)
                colour = _lerp_colour(nt, colour, SNOW_ALBEDO, snow)
                rough = _lerp(nt, rough, SNOW_ROUGHNESS, snow)
            nt.links.new(colour, bsdf.inputs["Base Color"])
            nt.links.new(rough, bsdf.inputs["Roughness"])
        if bsdfs:
            changed.append(mat.name)
    return changed


def fix_surface_weather(scene, ctx):
    """Applies the weather prim's wetness and snow cover to the scene's materials."""
    amounts = ctx["info"].get("surfaces")
    if not amounts:
        return {"wetness": 0.0, "snowCover": 0.0, "materials": []}
    changed = apply(bpy.data.materials, amounts["wetness"], amounts["snowCover"])
    return dict(amounts, materials=changed)
