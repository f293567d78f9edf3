"""The importer's traps in cameras, resolution, frame rate and lights: one function each,
applied by strata_pipeline.import_stage; the numbers each one compensates were measured on
bpy 5.0.1 (see render/README.md)."""

import math

import bpy
from strata_common import StrataError, _objects_of

# What Blender 5.0.1's USD importer does to lights (measured; see render/README.md).
IMPORTER_SUN_STRENGTH_PER_INTENSITY = 4.0   # sun strength = 4 x inputs:intensity
IMPORTER_SUN_ANGLE_PER_ANGLE = 2.0          # sun angle = 2 x inputs:angle
IMPORTER_LOCAL_WATTS_PER_INTENSITY = math.pi  # sphere/rect/disk: pi x intensity W, normalize off


def fix_world_before_import(scene):
    """Trap: with no World, the importer drops DomeLights silently (create_world_material needs
    one to write into). Create an empty World before importing."""
    if scene.world is None:
        scene.world = bpy.data.worlds.new("World")
    return scene.world


def fix_scene_camera(scene, ctx):
    """Trap: the importer does not set scene.camera. Use the render settings' camera, else the
    first camera of the stage."""
    info = ctx["info"]
    candidates = ([info["render_camera"]] if info.get("render_camera") else []) + info["cameras"]
    for path in candidates:
        objs = _objects_of(ctx, path, {"CAMERA"})
        if objs:
            scene.camera = objs[0]
            objs[0]["strata_prim_path"] = path
            return objs[0]
    cams = [o for o in scene.objects if o.type == "CAMERA"]
    if cams:
        scene.camera = sorted(cams, key=lambda o: o.name)[0]
        return scene.camera
    raise StrataError("the stage has no camera (looked for %s)"
                      % (", ".join(candidates) or "any UsdGeom.Camera"))


def render_cameras(ctx):
    """The camera objects to render, in order (camera_0, camera_1, ...): one per render
    product of the settings, else the scene camera alone. Raises naming a product camera that
    did not import."""
    out = []
    for path in ctx["info"].get("render_cameras") or []:
        objs = _objects_of(ctx, path, {"CAMERA"})
        if not objs:
            raise StrataError("render product camera %s did not import as a camera" % path)
        objs[0]["strata_prim_path"] = path
        out.append(objs[0])
    return out or [ctx["scene"].camera]


def fix_camera_units(scene, ctx):
    """Check (not trust) the importer's camera units: lens and sensor in mm from tenths of a
    scene unit, clipping in scene units. Measured in 5.0.1: correct for metersPerUnit = 1; the
    fit is HORIZONTAL. Raises if a camera came out inconsistent (e.g. a zero sensor)."""
    for obj in scene.objects:
        if obj.type != "CAMERA":
            continue
        cam = obj.data
        if cam.lens <= 0 or cam.sensor_width <= 0 or cam.clip_end <= cam.clip_start:
            raise StrataError("camera %s imported with lens %g mm, sensor %g mm, clip %g..%g"
                              % (obj.name, cam.lens, cam.sensor_width, cam.clip_start,
                                 cam.clip_end))
    return scene.camera


def fix_resolution(scene, ctx, resolution=None):
    """Trap: the importer ignores UsdRender.Settings resolution (the scene keeps 1920x1080).
    Use the CLI's resolution, else the stage's."""
    res = resolution or ctx["info"].get("resolution")
    if res:
        scene.render.resolution_x, scene.render.resolution_y = int(res[0]), int(res[1])
    scene.render.resolution_percentage = 100
    scene.render.pixel_aspect_x = scene.render.pixel_aspect_y = 1.0
    return (scene.render.resolution_x, scene.render.resolution_y)


def fix_fps_and_frames(scene, ctx):
    """Trap: the importer sets the frame range but leaves fps at Blender's 24 (a 30 fps stage
    imports at 24). Set fps from framesPerSecond and the range from start/end time codes."""
    info = ctx["info"]
    fps = float(info.get("fps") or 24.0)
    # fps is an int plus a divisor: 29.97 = 30000 / 1001 style.
    base = 1.0
    if abs(fps - round(fps)) > 1e-6:
        base = round(fps) / fps if fps > 0 else 1.0
        scene.render.fps = int(round(fps))
        scene.render.fps_base = base
    else:
        scene.render.fps = int(round(fps))
        scene.render.fps_base = 1.0
    if info.get("start") is not None:
        tc = info["time_codes_per_second"] or fps
        scale = fps / tc if tc else 1.0   # time codes -> frames
        scene.frame_start = int(round(info["start"] * scale))
        scene.frame_end = int(round(info["end"] * scale))
    return scene.render.fps / scene.render.fps_base, scene.frame_start, scene.frame_end


def light_energy(light):
    """Blender light energy (sun: W/m2; others: W) for what a UsdLux light means.

    DistantLight: intensity x 2^exposure is the sun's irradiance, Blender's sun strength.
    SphereLight/DiskLight/RectLight, normalize off (UsdLux's default): intensity x 2^exposure
    is the surface's radiance L, so the emitted power is L x pi x area (sphere area 4 pi r^2,
    disk pi r^2, rect w h, one-sided), which is what Blender's watts mean with its own
    normalize on. normalize on: the power no longer depends on the size: pi x intensity.
    A zero-size light falls back to pi x intensity watts."""
    k = light["intensity"] * 2.0 ** light["exposure"]
    t = light["type"]
    if t == "DistantLight":
        return k
    if light.get("normalize"):
        return math.pi * k
    if t == "SphereLight":
        area = 4.0 * math.pi * light["radius"] ** 2
    elif t == "DiskLight":
        area = math.pi * light["radius"] ** 2
    else:
        area = light["width"] * light["height"]
    return math.pi * k * area if area > 0 else math.pi * k


def fix_lights(scene, ctx):
    """Trap: 5.0.1 maps DistantLight to a sun of strength 4 x intensity and angle 2 x angle,
    and sphere/rect/disk lights to pi x intensity watts with Blender's normalize off (whatever
    their size). Set energy and angle to what the stage means (light_energy), normalize on."""
    done = {}
    for path, light in ctx["info"]["lights"].items():
        for obj in _objects_of(ctx, path, {"LIGHT"}):
            bl = obj.data
            bl.energy = light_energy(light)
            # The importer leaves Blender's normalize off (USD's normalize fallback), which for
            # a sun makes Cycles treat strength as the disc's radiance: a 3 W/m2 sun lit a white
            # plane at 0.040 instead of 0.76 (measured). Strength means irradiance/watts only
            # with normalize on.
            bl.normalize = True
            if light["type"] == "DistantLight":
                bl.angle = math.radians(light["angle"])
            else:
                if light["type"] in ("SphereLight", "DiskLight") and hasattr(bl, "shadow_soft_size"):
                    bl.shadow_soft_size = light["radius"]
            done[path] = obj
    return done
