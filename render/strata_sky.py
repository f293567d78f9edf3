"""The sky: StrataSkyAPI as Cycles' physical sky, scaled to the stage's sun lamp, and the
incident-light exposure metered on a grey card."""

import math
import os
import sys

import bpy
from strata_common import _objects_of
from strata_traps import fix_world_before_import, light_energy

SKY_TYPES = {"multipleScattering": "MULTIPLE_SCATTERING", "singleScattering": "SINGLE_SCATTERING"}


def sky_rotation_from_azimuth(azimuth_deg):
    """Blender's sky puts its sun at (cos e sin r, cos e cos r, sin e) for sun_rotation r:
    r = 0 is +Y and r grows clockwise seen from above. Measured in 5.0.1 (a narrow camera aimed
    at azimuth a sees the disc only for r = 90 - a; a - 90, a + 90, a, -a, -90 - a miss it), so
    for Strata's azimuth a (counter-clockwise from +X) r = 90 - a degrees."""
    return math.radians((90.0 - azimuth_deg) % 360.0)


def sun_from_direction(obj):
    """(elevation, azimuth) in degrees of the direction light comes FROM for a sun lamp:
    its local +Z in world space (the lamp shines down its local -Z)."""
    z = obj.matrix_world.to_3x3().col[2].normalized()
    elev = math.degrees(math.asin(max(-1.0, min(1.0, z.z))))
    az = math.degrees(math.atan2(z.y, z.x)) % 360.0
    return elev, az


def _sky_node(nt, sky, disc):
    n = nt.nodes.new("ShaderNodeTexSky")
    n.sky_type = SKY_TYPES.get(sky["model"], "MULTIPLE_SCATTERING")
    n.sun_elevation = math.radians(sky["sunElevation"])
    n.sun_rotation = sky_rotation_from_azimuth(sky["sunAzimuth"])
    n.sun_size = math.radians(sky["sunAngularDiameter"])
    n.sun_intensity = sky["sunIntensity"]
    n.sun_disc = bool(disc)
    n.altitude = max(0.0, sky["altitude"])
    n.air_density = sky["airDensity"]
    n.aerosol_density = sky["dustDensity"]
    n.ozone_density = sky["ozoneDensity"]
    return n


def sun_vector(elevation_deg, azimuth_deg):
    from mathutils import Vector
    e, a = math.radians(elevation_deg), math.radians(azimuth_deg)
    return Vector((math.cos(e) * math.cos(a), math.cos(e) * math.sin(a), math.sin(e)))


def _side_render(sc, samples, size):
    """Renders the side scene `sc` (a square image of `size` pixels, CPU, no adaptive sampling
    or denoising, the Standard view) and returns its scene-linear RGBA pixels, flat."""
    import tempfile
    sc.render.engine = "CYCLES"
    sc.cycles.device = "CPU"
    sc.cycles.samples = samples
    sc.cycles.use_adaptive_sampling = False
    sc.cycles.use_denoising = False
    sc.render.resolution_x = sc.render.resolution_y = size
    sc.render.resolution_percentage = 100
    sc.view_settings.view_transform = "Standard"
    bpy.ops.render.render(scene=sc.name)
    fd, path = tempfile.mkstemp(suffix=".exr", prefix="strata_side_")
    os.close(fd)
    try:
        s = sc.render.image_settings
        s.media_type = "IMAGE"
        s.file_format = "OPEN_EXR"
        s.color_depth = "32"
        bpy.data.images["Render Result"].save_render(path, scene=sc)
        img = bpy.data.images.load(path)
        px = list(img.pixels[:])
        bpy.data.images.remove(img)
        return px
    finally:
        os.remove(path)


def sky_disc_irradiance(sky, size=48):
    """Irradiance (at normal incidence) from the physical sky's sun disc at sunIntensity 1, in
    the sky texture's own units: a tiny side render looks straight at the sun through a lens
    whose field is 3 sun diameters, with a world of (sky with disc - sky without), and sums
    radiance x pixel solid angle. Camera rays only, so it is exact up to pixel filtering."""
    from mathutils import Vector  # noqa: F401
    sc = bpy.data.scenes.new("strata_sky_calibration")
    world = bpy.data.worlds.new("strata_sky_calibration")
    cam_data = bpy.data.cameras.new("strata_sky_calibration")
    cam = bpy.data.objects.new("strata_sky_calibration", cam_data)
    try:
        sc.world = world
        nt = world.node_tree
        nt.nodes.clear()
        unit = dict(sky, sunIntensity=1.0)
        with_disc, without = _sky_node(nt, unit, True), _sky_node(nt, unit, False)
        diff = nt.nodes.new("ShaderNodeMixRGB")
        diff.blend_type = "SUBTRACT"
        diff.inputs["Fac"].default_value = 1.0
        nt.links.new(with_disc.outputs["Color"], diff.inputs["Color1"])
        nt.links.new(without.outputs["Color"], diff.inputs["Color2"])
        bg = nt.nodes.new("ShaderNodeBackground")
        out = nt.nodes.new("ShaderNodeOutputWorld")
        nt.links.new(diff.outputs["Color"], bg.inputs["Color"])
        nt.links.new(bg.outputs["Background"], out.inputs["Surface"])
        fov = 3.0 * math.radians(max(sky["sunAngularDiameter"], 0.05))
        cam_data.sensor_fit = "HORIZONTAL"
        cam_data.sensor_width = 36.0
        cam_data.lens = 18.0 / math.tan(fov / 2.0)
        cam_data.clip_start, cam_data.clip_end = 0.01, 10.0
        d = sun_vector(sky["sunElevation"], sky["sunAzimuth"])
        cam.rotation_mode = "QUATERNION"
        cam.rotation_quaternion = d.to_track_quat("-Z", "Y")
        sc.collection.objects.link(cam)
        sc.camera = cam
        px = _side_render(sc, samples=4, size=size)
        # Luminance-weighted sum (Rec.709/sRGB primaries, Blender's scene linear).
        total = 0.0
        for i in range(0, len(px), 4):
            total += 0.2126 * px[i] + 0.7152 * px[i + 1] + 0.0722 * px[i + 2]
        pixel = 36.0 / size / cam_data.lens     # pixel edge / focal length (small angles)
        return total * pixel * pixel
    finally:
        bpy.data.objects.remove(cam)
        bpy.data.cameras.remove(cam_data)
        bpy.data.scenes.remove(sc)
        bpy.data.worlds.remove(world)


GREY_CARD = 0.18


def meter_grey_card(scene, lamp, samples=64, size=12):
    """Linear luminance of a Lambertian card of albedo GREY_CARD facing the sun, lit by the
    scene's world and its sun lamp in open air (an incident-light meter): a side scene with
    the same world and lamp, the card filling an orthographic camera."""
    from mathutils import Vector
    sc = bpy.data.scenes.new("strata_grey_card")
    mesh = bpy.data.meshes.new("strata_grey_card")
    mesh.from_pydata([(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)], [], [(0, 1, 2, 3)])
    card = bpy.data.objects.new("strata_grey_card", mesh)
    mat = bpy.data.materials.new("strata_grey_card")
    cam_data = bpy.data.cameras.new("strata_grey_card")
    cam = bpy.data.objects.new("strata_grey_card_camera", cam_data)
    sun = bpy.data.objects.new("strata_grey_card_sun", lamp.data)
    try:
        sc.world = scene.world
        mat.use_nodes = True
        bsdf = mat.node_tree.nodes.new("ShaderNodeBsdfDiffuse")
        bsdf.inputs["Color"].default_value = (GREY_CARD, GREY_CARD, GREY_CARD, 1.0)
        out = [n for n in mat.node_tree.nodes if n.type == "OUTPUT_MATERIAL"][0]
        mat.node_tree.links.new(bsdf.outputs["BSDF"], out.inputs["Surface"])
        mesh.materials.append(mat)
        d = lamp.matrix_world.to_quaternion() @ Vector((0.0, 0.0, 1.0))   # towards the sun
        card.rotation_mode = "QUATERNION"
        card.rotation_quaternion = d.to_track_quat("Z", "Y")
        cam.rotation_mode = "QUATERNION"
        cam.rotation_quaternion = (-d).to_track_quat("-Z", "Y")
        cam.location = d * 3.0
        cam_data.type = "ORTHO"
        cam_data.ortho_scale = 1.0
        cam_data.clip_start, cam_data.clip_end = 0.01, 10.0
        sun.matrix_world = lamp.matrix_world
        for o in (card, cam, sun):
            sc.collection.objects.link(o)
        sc.camera = cam
        px = _side_render(sc, samples=samples, size=size)
        n = len(px) // 4
        return sum(0.2126 * px[4 * i] + 0.7152 * px[4 * i + 1] + 0.0722 * px[4 * i + 2]
                   for i in range(n)) / n
    finally:
        for o in (card, cam, sun):
            bpy.data.objects.remove(o)
        bpy.data.meshes.remove(mesh)
        bpy.data.materials.remove(mat)
        bpy.data.cameras.remove(cam_data)
        bpy.data.scenes.remove(sc)


def fix_exposure(scene, ctx):
    """The default exposure: Cycles' film exposure set so that a grey card of albedo 0.18
    facing the sun renders at 0.18 (scene-linear, in the EXR and before the view transform),
    as a photographer exposes with an incident-light meter. Scenes without a sun lamp (caves)
    keep exposure 1. Returns {"film_exposure", "grey_card_unexposed"}."""
    sky = ctx["info"].get("sky")
    lamp = None
    if sky and sky.get("sun"):
        objs = _objects_of(ctx, sky["sun"], {"LIGHT"})
        lamp = objs[0] if objs else None
    if lamp is None or lamp.data.type != "SUN" or lamp.data.energy <= 0:
        scene.cycles.film_exposure = 1.0
        return {"film_exposure": 1.0, "grey_card_unexposed": None}
    measured = meter_grey_card(scene, lamp)
    k = GREY_CARD / measured if measured > 1e-9 else 1.0
    scene.cycles.film_exposure = k
    return {"film_exposure": k, "grey_card_unexposed": measured}


def fix_sky(scene, ctx):
    """StrataSkyAPI on the dome light becomes Cycles' physical sky, replacing the importer's
    world (a flat Background). Where the sky names a sun lamp, that lamp lights the scene and
    the sky's disc is only seen by camera rays (no double sun); with no lamp the disc lights it.
    Returns (world, elevation/azimuth of the sky's sun, of its lamp or None)."""
    sky = ctx["info"].get("sky")
    if sky is None:
        return scene.world, None, None
    world = scene.world or fix_world_before_import(scene)
    nt = world.node_tree
    nt.nodes.clear()
    out = nt.nodes.new("ShaderNodeOutputWorld")
    bg = nt.nodes.new("ShaderNodeBackground")
    bg.inputs["Strength"].default_value = sky["intensity"]
    lamp = None
    if sky.get("sun"):
        objs = _objects_of(ctx, sky["sun"], {"LIGHT"})
        lamp = objs[0] if objs else None
    # Blender's physical sky is in its own units (its sun is some 50x brighter than a 3 W/m2
    # sun lamp). With a sun lamp, scale the whole sky so that its physical sun would equal the
    # lamp: sky and lamp then keep the atmosphere's ratio, at the stage's sun irradiance.
    # Without a lamp (or a sun below the horizon) the sky keeps its own units.
    scale = 1.0
    if lamp is not None and sky["sunElevation"] > -0.5 * sky["sunAngularDiameter"]:
        e_disc = sky_disc_irradiance(sky)
        light = ctx["info"]["lights"].get(sky["sun"])
        if e_disc > 1e-9 and light is not None:
            scale = light_energy(light) / e_disc
        ctx["sky_disc_irradiance"] = e_disc
    ctx["sky_scale"] = scale
    bg.inputs["Strength"].default_value = sky["intensity"] * scale
    if lamp is not None and sky["sunDisc"]:
        lit = _sky_node(nt, sky, disc=False)
        seen = _sky_node(nt, sky, disc=True)
        path = nt.nodes.new("ShaderNodeLightPath")
        mix = nt.nodes.new("ShaderNodeMixRGB")
        nt.links.new(path.outputs["Is Camera Ray"], mix.inputs["Fac"])
        nt.links.new(lit.outputs["Color"], mix.inputs["Color1"])
        nt.links.new(seen.outputs["Color"], mix.inputs["Color2"])
        nt.links.new(mix.outputs["Color"], bg.inputs["Color"])
    else:
        node = _sky_node(nt, sky, disc=sky["sunDisc"] and lamp is None)
        nt.links.new(node.outputs["Color"], bg.inputs["Color"])
    nt.links.new(bg.outputs["Background"], out.inputs["Surface"])
    lamp_dir = sun_from_direction(lamp) if lamp is not None else None
    if lamp_dir is not None:
        de = abs(lamp_dir[0] - sky["sunElevation"])
        da = abs((lamp_dir[1] - sky["sunAzimuth"] + 180.0) % 360.0 - 180.0)
        if de > 0.5 or (da > 0.5 and lamp_dir[0] < 89.5):
            print("render: warning: sky sun (elevation %.2f, azimuth %.2f) and %s (%.2f, %.2f) "
                  "disagree; the sky follows StrataSkyAPI" % (sky["sunElevation"],
                  sky["sunAzimuth"], sky["sun"], lamp_dir[0], lamp_dir[1]), file=sys.stderr)
    # The dome light itself became the world; a leftover light object would double the sky.
    for obj in _objects_of(ctx, sky["path"], {"LIGHT"}):
        bpy.data.objects.remove(obj, do_unlink=True)
    return world, (sky["sunElevation"], sky["sunAzimuth"]), lamp_dir
