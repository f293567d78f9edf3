"""Water as a medium (`strata:water:*` on the terrain's water prim): Cycles sees the water
below the surface as a volume of the prim's absorption and scattering, the surface lets the
sun through to what lies below, and the caustics are projected onto it as a light gobo.

Why a gobo: Cycles finds caustics under a refracting surface only by chance (a diffuse point
cannot aim its shadow rays through the surface at the sun), so they stay noise at any sample
count Strata renders with; its manifold next-event estimation needs flagged casters and
receivers and is slow on CPU. Instead the surface casts no shadow, and a plane just below it,
seen only by shadow rays, passes the sun through a caustic network: Voronoi cell edges at
`causticScale` metres, two octaves drifting with the frame. The pattern keeps the sun's mean
(its transmission averages 1 and peaks above), so the caustics move light around without
adding any; `caustics` sets the contrast.
"""

import math

import bpy
from strata_schema import has_api, read_api


def _sp():
    """strata_pipeline, which imports this module: its helpers are looked up at call time."""
    import strata_pipeline
    return strata_pipeline

# The medium reaches where the clearest channel's transmittance is this small (or the far clip).
NEGLIGIBLE_TRANSMITTANCE = 1e-4
# Metres below the surface the gobo plane sits: under the flat water, above what lies below.
GOBO_DEPTH = 0.02
# How far the caustic network drifts per frame, in cells (the waves move it).
CAUSTIC_DRIFT_PER_FRAME = 0.04
# The mean of the caustic lines over the plane (measured: render/tests/test_water.py).
CAUSTIC_LINES_MEAN = 0.32
# Luminance weights (Rec. 709), for the exposure's single extinction.
LUMINANCE = (0.2126, 0.7152, 0.0722)


def read(prim, t):
    """The prim's medium, or None when it has none (the render reads it from read_stage)."""
    if not has_api(prim, "StrataWaterMediumAPI"):
        return None
    return dict(read_api(prim, "StrataWaterMediumAPI", t), path=str(prim.GetPath()))


def extinction(water):
    """Absorption + scattering per channel, 1/m."""
    return tuple(a + s for a, s in zip(water["absorption"], water["scattering"]))


def _level(objects):
    """The water surface's height: the highest vertex of the water objects, world space."""
    top = -math.inf
    for obj in objects:
        m = obj.matrix_world
        for v in obj.data.vertices:
            top = max(top, (m @ v.co).z)
    return top


def _medium_material(water):
    """Volume Absorption + Volume Scatter. Each node's coefficient is density x (1 - colour)
    (absorption) or density x colour (scattering), so with density = the largest channel the
    colours give the exact per-channel coefficients."""
    mat, b = _sp()._node_material("strata_water_medium")
    shaders = []
    for kind, coeffs in (("absorption", water["absorption"]), ("scattering", water["scattering"])):
        top = max(coeffs)
        if top <= 0.0:
            continue
        if kind == "absorption":
            node = b.node("ShaderNodeVolumeAbsorption")
            color = tuple(1.0 - c / top for c in coeffs)
        else:
            node = b.node("ShaderNodeVolumeScatter")
            node.inputs["Anisotropy"].default_value = water["anisotropy"]
            color = tuple(c / top for c in coeffs)
        node.inputs["Color"].default_value = color + (1.0,)
        node.inputs["Density"].default_value = top
        shaders.append(node.outputs["Volume"])
    out = b.node("ShaderNodeOutputMaterial")
    if len(shaders) == 2:
        add = b.node("ShaderNodeAddShader")
        b.link(shaders[0], add.inputs[0])
        b.link(shaders[1], add.inputs[1])
        b.link(add.outputs["Shader"], out.inputs["Volume"])
    elif shaders:
        b.link(shaders[0], out.inputs["Volume"])
    return mat


def _caustic_lines(b, water, frame):
    """The caustic network, 0..1: 1 on Voronoi cell edges, fading over a twentieth of a cell (two
    octaves, drifting with the frame)."""
    coords = b.node("ShaderNodeTexCoord")
    lines = None
    for octave, (scale, weight) in enumerate(((1.0, 0.65), (2.3, 0.35))):
        vor = b.node("ShaderNodeTexVoronoi", voronoi_dimensions="4D", feature="DISTANCE_TO_EDGE")
        vor.inputs["Scale"].default_value = scale / water["causticScale"]
        vor.inputs["W"].default_value = frame * CAUSTIC_DRIFT_PER_FRAME * (1.0 + octave) + 17.0 * octave
        b.link(coords.outputs["Object"], vor.inputs["Vector"])
        edge = b.math("EXPONENT", b.math("MULTIPLY", vor.outputs["Distance"], -20.0))
        term = b.math("MULTIPLY", edge, weight)
        lines = term if lines is None else b.math("ADD", lines, term)
    return lines


def _caustic_material(water, frame):
    """A Transparent BSDF of colour 1 - caustics + caustics x lines / CAUSTIC_LINES_MEAN: at
    least 1 - caustics anywhere, and 1 on average."""
    mat, b = _sp()._node_material("strata_water_caustics")
    lines = _caustic_lines(b, water, frame)
    c = water["caustics"]
    transmit = b.math("ADD", b.math("MULTIPLY", lines, c / CAUSTIC_LINES_MEAN), 1.0 - c)
    bsdf = b.node("ShaderNodeBsdfTransparent")
    b.link(transmit, bsdf.inputs["Color"])
    out = b.node("ShaderNodeOutputMaterial")
    b.link(bsdf.outputs["BSDF"], out.inputs["Surface"])
    return mat


def fix_water(scene, ctx):
    """The medium below the surface (a box around the camera, top at the water level, reaching
    where the clearest channel's transmittance is NEGLIGIBLE_TRANSMITTANCE), the surface
    transparent to shadow rays, and the caustic gobo. Returns a report or None."""
    water = ctx["info"].get("water")
    if water is None:
        return None
    objects_of = _sp()._objects_of
    surfaces = list(objects_of(ctx, water["path"], {"MESH"}))
    # Waves replace the flat water (which is hidden): they are the surface then.
    ocean = [o for path, label in ctx["info"]["labels"].items() if label == "water"
             and path != water["path"] for o in objects_of(ctx, path, {"MESH"})]
    shown = [o for o in surfaces + ocean if not o.hide_render]
    if not shown:
        return None
    level = _level([o for o in surfaces if not o.hide_render] or shown)
    for obj in shown:
        obj.visible_shadow = False
    cam = scene.camera.matrix_world.translation
    sigma = extinction(water)
    clearest = min(sigma)
    reach = -math.log(NEGLIGIBLE_TRANSMITTANCE) / clearest if clearest > 0 else math.inf
    reach = min(reach, scene.camera.data.clip_end, 5000.0)
    report = {"path": water["path"], "level": level, "reach_m": reach, "extinction": list(sigma),
              "caustics": water["caustics"], "exposure_gain": 1.0}
    if max(sigma) > 0.0:
        box = _sp()._box("strata_water_medium", (cam.x - reach, cam.y - reach, level - reach),
                   (cam.x + reach, cam.y + reach, level))
        box.data.materials.append(_medium_material(water))
        box["strata_prim_path"] = water["path"]
        scene.collection.objects.link(box)
        c = scene.cycles
        c.volume_bounces = max(c.volume_bounces, 4)
    if water["caustics"] > 0.0:
        mesh = bpy.data.meshes.new("strata_water_caustics")
        z = level - GOBO_DEPTH
        mesh.from_pydata([(cam.x - reach, cam.y - reach, z), (cam.x + reach, cam.y - reach, z),
                          (cam.x + reach, cam.y + reach, z), (cam.x - reach, cam.y + reach, z)],
                         [], [(0, 1, 2, 3)])
        gobo = bpy.data.objects.new("strata_water_caustics", mesh)
        gobo.data.materials.append(_caustic_material(water, scene.frame_current))
        for ray in ("camera", "diffuse", "glossy", "transmission", "volume_scatter"):
            setattr(gobo, "visible_" + ray, False)
        scene.collection.objects.link(gobo)
        scene.cycles.transparent_max_bounces = max(scene.cycles.transparent_max_bounces, 8)
    # Exposed as a diver's meter would be at the camera's depth: the open-air exposure raised
    # by the sun's transmittance down to the camera (the grey card meters open air).
    depth = max(level - cam.z, 0.0)
    if depth > 0.0 and ctx["fixed"].get("fix_exposure", {}).get("grey_card_unexposed"):
        sun = _sun_elevation(ctx)
        path = depth / max(math.sin(sun), 0.2)
        k = math.exp(sum(w * s for w, s in zip(LUMINANCE, sigma)) * path)
        scene.cycles.film_exposure *= k
        report["exposure_gain"] = k
    return report


def _sun_elevation(ctx):
    """The sun lamp's elevation above the horizon, radians (45 degrees without one)."""
    from mathutils import Vector
    sky = ctx["info"].get("sky") or {}
    lamps = _sp()._objects_of(ctx, sky["sun"], {"LIGHT"}) if sky.get("sun") else []
    if not lamps:
        return math.radians(45.0)
    towards = lamps[0].matrix_world.to_quaternion() @ Vector((0.0, 0.0, 1.0))
    return math.asin(max(-1.0, min(1.0, towards.z)))
