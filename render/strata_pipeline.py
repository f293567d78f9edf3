"""Import a Strata stage into Blender 5.0.1 and fix what its USD importer gets wrong.

Importing this module sets PXR_PLUGINPATH_NAME (Strata's schemas) before bpy loads, imports bpy
and puts Blender's bundled pxr on sys.path (bpy as a module leaves it off, and a USDHook that
calls context.get_stage() without it aborts the process). Never import usd-core's pxr here.

Each importer trap has its own small function (fix_*), applied by `import_stage`; the numbers
each one compensates were measured on bpy 5.0.1 (see render/README.md).
"""

import math
import os
import sys
import time

import strata_schema

strata_schema.register_plugins()

import bpy  # noqa: E402  (after PXR_PLUGINPATH_NAME)
import strata_exposure  # noqa: E402
import strata_skel  # noqa: E402
from strata_schema import has_api, read_api  # noqa: E402
import strata_surface_weather  # noqa: E402
import strata_water  # noqa: E402

BUNDLED_PXR = os.path.join(bpy.utils.resource_path("LOCAL"), "python", "lib",
                           "python%d.%d" % sys.version_info[:2], "site-packages")
if BUNDLED_PXR not in sys.path:
    sys.path.append(BUNDLED_PXR)

# What Blender 5.0.1's USD importer does to lights (measured; see render/README.md).
IMPORTER_SUN_STRENGTH_PER_INTENSITY = 4.0   # sun strength = 4 x inputs:intensity
IMPORTER_SUN_ANGLE_PER_ANGLE = 2.0          # sun angle = 2 x inputs:angle
IMPORTER_LOCAL_WATTS_PER_INTENSITY = math.pi  # sphere/rect/disk: pi x intensity W, normalize off

# The Object Index pass and the instance-id attributes start at 1; 0 is "nothing" (the sky).
INSTANCE_ID_ATTRS = ("strata_instance_id_lo", "strata_instance_id_hi")
INSTANCE_INDEX_ATTR = "strata_instance_index"


class StrataError(Exception):
    """A failure with a message fit for `render: error: <message>`."""


# --------------------------------------------------------------------------------------------
# Reading the stage through a USDHook (Blender's bundled pxr).
# --------------------------------------------------------------------------------------------

_CAPTURE = {}


def _val(prim, name, default=None, time=None):
    attr = prim.GetAttribute(name)
    if attr and attr.HasValue():
        v = attr.Get() if time is None else attr.Get(time)
        return default if v is None else v
    return default


def _labels(prim):
    """UsdSemantics LabelsAPI, taxonomy "class": the first label, or None."""
    v = _val(prim, "semantics:labels:class")
    if v:
        return str(v[0])
    return None


def read_stage(stage):
    """Everything the fixes need, as plain Python data (the stage is gone after import)."""
    from pxr import Usd, UsdGeom, UsdLux, UsdRender  # Blender's bundled USD
    info = {"lights": {}, "materials": {}, "labels": {}, "instancers": {}, "cameras": [],
            "sky": None, "volumes": {}, "fog": None, "precipitation": {}, "water": None,
            "surfaces": None, "skeletons": {}, "skinned_meshes": {}, "curves": {}}
    info["fps"] = stage.GetFramesPerSecond() if stage.HasAuthoredMetadata("framesPerSecond") \
        else stage.GetTimeCodesPerSecond()
    info["time_codes_per_second"] = stage.GetTimeCodesPerSecond()
    info["start"] = stage.GetStartTimeCode() if stage.HasAuthoredTimeCodeRange() else None
    info["end"] = stage.GetEndTimeCode() if stage.HasAuthoredTimeCodeRange() else None
    info["meters_per_unit"] = UsdGeom.GetStageMetersPerUnit(stage)
    info["up_axis"] = str(UsdGeom.GetStageUpAxis(stage))

    # Render settings: the root layer's renderSettingsPrimPath, else the first RenderSettings.
    rs_path = stage.GetRootLayer().customLayerData.get("renderSettingsPrimPath")
    md = stage.GetMetadata("renderSettingsPrimPath")
    if md:
        rs_path = md
    settings = None
    if rs_path:
        p = stage.GetPrimAtPath(rs_path)
        if p and p.IsA(UsdRender.Settings):
            settings = UsdRender.Settings(p)
    for prim in stage.Traverse():
        if settings is None and prim.IsA(UsdRender.Settings):
            settings = UsdRender.Settings(prim)
        if prim.IsA(UsdGeom.Camera):
            info["cameras"].append(str(prim.GetPath()))
    info["render_camera"] = None
    info["resolution"] = None
    # Each render product's camera, in the settings' order (a stereo pair: main, partner).
    info["render_cameras"] = []
    if settings is not None:
        targets = settings.GetCameraRel().GetTargets()
        if targets:
            info["render_camera"] = str(targets[0])
        for product_path in settings.GetProductsRel().GetForwardedTargets():
            product = UsdRender.Product(stage.GetPrimAtPath(product_path))
            cams = (product.GetCameraRel().GetTargets() if product else []) or targets
            if product and cams:
                info["render_cameras"].append(str(cams[0]))
        res = settings.GetResolutionAttr().Get()
        if res is not None:
            info["resolution"] = (int(res[0]), int(res[1]))
    info["render_settings"] = str(settings.GetPath()) if settings is not None else None
    root = stage.GetRootLayer().realPath
    info["exposure"] = strata_exposure.read(settings.GetPrim() if settings is not None else None,
                                            os.path.dirname(root) if root else None)

    t = Usd.TimeCode.Default() if info["start"] is None else Usd.TimeCode(info["start"])
    for prim in stage.Traverse():
        path = str(prim.GetPath())
        label = _labels(prim)
        if label:
            info["labels"][path] = label
        if prim.IsA(UsdLux.DistantLight) or prim.IsA(UsdLux.SphereLight) \
                or prim.IsA(UsdLux.RectLight) or prim.IsA(UsdLux.DiskLight):
            light = {"type": prim.GetTypeName()}
            for k in ("intensity", "exposure", "angle", "radius", "width", "height",
                      "normalize"):
                a = prim.GetAttribute("inputs:" + k)
                if a and a.HasValue():
                    light[k] = a.Get(t)
            light.setdefault("intensity", 1.0)
            light.setdefault("exposure", 0.0)
            light.setdefault("normalize", False)
            # Fallbacks of UsdLux where not authored.
            if light["type"] == "DistantLight":
                light.setdefault("angle", 0.53)
            elif light["type"] in ("SphereLight", "DiskLight"):
                light.setdefault("radius", 0.5)
            elif light["type"] == "RectLight":
                light.setdefault("width", 1.0)
                light.setdefault("height", 1.0)
            info["lights"][path] = light
        if prim.HasAPI("StrataSkyAPI"):
            sky = {"path": path}
            for k, d in (("model", "multipleScattering"), ("sunElevation", 45.0),
                         ("sunAzimuth", 0.0), ("sunAngularDiameter", 0.545),
                         ("sunIntensity", 1.0), ("sunDisc", True), ("altitude", 0.0),
                         ("airDensity", 1.0), ("dustDensity", 1.0), ("ozoneDensity", 1.0)):
                a = prim.GetAttribute("strata:sky:" + k)
                v = a.Get(t) if a else None
                sky[k] = d if v is None else (str(v) if k == "model" else v)
            sky["intensity"] = _val(prim, "inputs:intensity", 1.0) * \
                2.0 ** _val(prim, "inputs:exposure", 0.0)
            rel = prim.GetRelationship("strata:sky:sun")
            targets = rel.GetTargets() if rel else []
            sky["sun"] = str(targets[0]) if targets else None
            if info["sky"] is None:
                info["sky"] = sky
        if prim.HasAPI("StrataMaterialAPI"):
            mat = {"family": str(_val(prim, "strata:material:family", "")),
                   "seed": int(_val(prim, "strata:material:seed", 0)), "params": {},
                   "graph": str(_val(prim, "strata:material:graph", "") or ""),
                   "weight": str(_val(prim, "strata:material:weightPrimvar", "") or ""),
                   "relief": str(_val(prim, "strata:material:reliefPrimvar", "") or ""),
                   "rest": str(_val(prim, "strata:material:restPrimvar", "") or "")}
            for a in prim.GetAttributes():
                n = a.GetName()
                if n.startswith("strata:material:params:") and a.HasValue():
                    v = a.Get()
                    if isinstance(v, (bool, int, float)):
                        pass
                    elif hasattr(v, "__len__") and not isinstance(v, str):
                        v = tuple(float(x) for x in v)
                    else:
                        v = str(v)
                    mat["params"][n[len("strata:material:params:"):]] = v
            info["materials"][path] = mat
        _read_weather(prim, path, t, info)
        strata_skel.read(prim, path, t, info)
        if info["water"] is None:
            info["water"] = strata_water.read(prim, t)
        if path == "/World/Weather":
            info["surfaces"] = strata_surface_weather.read(prim, t)
        if prim.IsA(UsdGeom.PointInstancer):
            pi = UsdGeom.PointInstancer(prim)
            ids = pi.GetIdsAttr().Get(t)
            n = len(pi.GetProtoIndicesAttr().Get(t) or [])
            info["instancers"][path] = {
                "ids": [int(i) for i in ids] if ids is not None and len(ids) else list(range(n)),
                "authored_ids": ids is not None and len(ids) > 0,
                "prototypes": [str(p) for p in pi.GetPrototypesRel().GetTargets()],
                "typeless_ancestor": _typeless_ancestor(prim),
            }
    return info


def _typeless_ancestor(prim):
    """The nearest ancestor defined without a type (`def "X"`), or None."""
    p = prim.GetParent()
    while p and not p.IsPseudoRoot():
        if not p.GetTypeName():
            return str(p.GetPath())
        p = p.GetParent()
    return None


def _read_weather(prim, path, t, info):
    """Clouds (UsdVol Volumes: their strata:volume:* and the grid name of each field), the
    fog (the first prim with strata:fog:density) and precipitation Points (their kind)."""
    from pxr import UsdGeom, UsdVol
    if prim.IsA(UsdVol.Volume):
        volume = read_api(prim, "StrataVolumeAPI", t)
        volume["fields"] = {}
        for field, target in UsdVol.Volume(prim).GetFieldPaths().items():
            asset = prim.GetStage().GetPrimAtPath(target)
            file = _val(asset, "filePath", None, t)
            volume["fields"][str(field)] = {"grid": str(_val(asset, "fieldName", field, t)),
                                            "file": file.path if file is not None else ""}
        info["volumes"][path] = volume
    if info["fog"] is None and has_api(prim, "StrataFogAPI"):
        info["fog"] = dict(read_api(prim, "StrataFogAPI", t), path=path)
    if prim.IsA(UsdGeom.Points) and has_api(prim, "StrataPrecipitationAPI"):
        info["precipitation"][path] = read_api(prim, "StrataPrecipitationAPI", t)["kind"]


def _register_hook():
    class StrataImportHook(bpy.types.USDHook):
        bl_idname = "strata_import_hook"
        bl_label = "Strata import"
        bl_description = "Reads Strata API schemas and semantics the importer drops"

        @staticmethod
        def on_import(context):
            try:
                _CAPTURE["info"] = read_stage(context.get_stage())
                pm = {}
                for path, ids in context.get_prim_map().items():
                    pm[str(path)] = list(ids if isinstance(ids, (list, tuple)) else [ids])
                _CAPTURE["prim_map"] = pm
            except Exception as e:  # noqa: BLE001 - reported after the import returns
                import traceback
                _CAPTURE["error"] = "%s: %s\n%s" % (type(e).__name__, e, traceback.format_exc())

    bpy.utils.register_class(StrataImportHook)
    return StrataImportHook


# --------------------------------------------------------------------------------------------
# The traps, one function each.
# --------------------------------------------------------------------------------------------

def fix_world_before_import(scene):
    """Trap: with no World, the importer drops DomeLights silently (create_world_material needs
    one to write into). Create an empty World before importing."""
    if scene.world is None:
        scene.world = bpy.data.worlds.new("World")
    return scene.world


def _objects_of(ctx, path, types=None):
    """Objects a prim became. The prim map names an Object or its data (with merged parent
    Xforms, the parent prim maps to the Object and the child prim to its Mesh/PointCloud data),
    so data blocks are resolved to the objects that use them."""
    out = []
    for idb in ctx["prim_map"].get(path, []):
        if isinstance(idb, bpy.types.Object):
            objs = [idb]
        elif isinstance(idb, bpy.types.Material):
            objs = []
        else:
            objs = ctx["users"].get(idb.as_pointer(), [])
        for obj in objs:
            if (types is None or obj.type in types) and obj not in out:
                out.append(obj)
    return out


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


# --------------------------------------------------------------------------------------------
# Sky.
# --------------------------------------------------------------------------------------------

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


# --------------------------------------------------------------------------------------------
# Semantics and instance ids.
# --------------------------------------------------------------------------------------------

RENDERABLE = {"MESH", "POINTCLOUD", "CURVES", "VOLUME", "CURVE", "SURFACE", "META", "FONT"}


def _collection_info_nodes(obj):
    return [n for m in obj.modifiers if m.type == "NODES" and m.node_group
            for n in m.node_group.nodes if n.bl_idname == "GeometryNodeCollectionInfo"]


def fix_instancer_prototypes(scene, ctx):
    """Only checks. Trap (measured): a PointInstancer with a typeless ancestor (`def "X"`, no
    type) imports as a point cloud whose Collection Info names no collection, so it instances
    nothing, and its prototypes stay ordinary visible objects. Raises, naming the ancestor."""
    for path, inst in sorted(ctx["info"]["instancers"].items()):
        for obj in _objects_of(ctx, path, {"POINTCLOUD"}):
            nodes = _collection_info_nodes(obj)
            if nodes and all(n.inputs["Collection"].default_value is not None for n in nodes):
                continue
            cause = ""
            if inst.get("typeless_ancestor"):
                cause = ("; its ancestor %s has no type, and Blender 5.0.1 then drops an "
                         "instancer's prototypes (define it as a Scope or Xform)"
                         % inst["typeless_ancestor"])
            raise StrataError("PointInstancer %s imported without its prototypes%s"
                              % (path, cause))
    return sorted(ctx["info"]["instancers"])


def prim_instance_id(path):
    """Stable instance id of a plain prim: FNV-1a 64 of its path, sign bit cleared. (A
    PointInstancer's instances use its `ids` entries.)"""
    h = 0xCBF29CE484222325
    for b in path.encode("utf-8"):
        h = ((h ^ b) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return h & 0x7FFFFFFFFFFFFFFF


def _class_of(labels, path):
    p = path
    while p and p != "/":
        if p in labels:
            return labels[p]
        p = p.rsplit("/", 1)[0] or "/"
    return None


def split_id(i):
    """int64 -> (lo, hi) signed int32 halves (Blender has no 64-bit attribute)."""
    u = i & 0xFFFFFFFFFFFFFFFF
    lo, hi = u & 0xFFFFFFFF, u >> 32
    return (lo - (1 << 32) if lo >= 1 << 31 else lo), (hi - (1 << 32) if hi >= 1 << 31 else hi)


def join_id(lo, hi):
    u = ((hi & 0xFFFFFFFF) << 32) | (lo & 0xFFFFFFFF)
    return u - (1 << 64) if u >= 1 << 63 else u


def fix_semantics(scene, ctx):
    """Trap: the importer drops UsdSemantics labels. Put on every renderable object:
    strata_prim_path, strata_class (the nearest labelled ancestor-or-self prim), strata_instance_id
    (decimal string: ids are 64-bit, Blender int properties 32-bit) and pass_index (1.. in
    prim-path order; the Object Index pass). A PointInstancer (imported as a point cloud with a
    geometry-nodes Instance on Points modifier) gets per-point INT attributes
    strata_instance_id_lo/_hi (its `ids`, split) and strata_instance_index (the id's index),
    which propagate to the instances; its prototype objects share its pass_index."""
    info = ctx["info"]
    labels = info["labels"]
    owners = {}
    for path in sorted(ctx["prim_map"]):
        for obj in _objects_of(ctx, path):
            if obj.type in RENDERABLE:
                # The deepest prim that maps to the object names it (merged parent xforms map
                # the parent and the child to one object).
                if obj.name not in owners or len(path) > len(owners[obj.name][0]):
                    owners[obj.name] = (path, obj)
    result = {}
    instancer_index = {}
    index = 0
    protos = [p for inst in info["instancers"].values() for p in inst["prototypes"]]
    for path, obj in sorted(owners.values(), key=lambda po: po[0]):
        cls = _class_of(labels, path)
        if not any(path == p or path.startswith(p + "/") for p in protos):
            index += 1   # prototypes take their instancer's index below
        obj["strata_prim_path"] = path
        obj["strata_class"] = cls or ""
        obj["strata_instance_id"] = str(prim_instance_id(path))
        obj.pass_index = index
        result[path] = obj
        if path in info["instancers"] and obj.type == "POINTCLOUD":
            ids = info["instancers"][path]["ids"]
            pc = obj.data
            n = len(pc.points)
            if n != len(ids):
                raise StrataError("%s: %d points imported but %d ids" % (path, n, len(ids)))
            halves = [split_id(i) for i in ids]
            for name, vals in ((INSTANCE_ID_ATTRS[0], [h[0] for h in halves]),
                               (INSTANCE_ID_ATTRS[1], [h[1] for h in halves]),
                               (INSTANCE_INDEX_ATTR, list(range(n)))):
                a = pc.attributes.get(name) or pc.attributes.new(name, "INT", "POINT")
                a.data.foreach_set("value", vals)
            obj["strata_instance_id"] = ""   # per point, see the attributes
            obj["strata_instance_count"] = n
            instancer_index[path] = (index, cls)
    # Prototypes of an instancer: its pass index, and its class unless they carry their own.
    for ipath, (pidx, icls) in instancer_index.items():
        for proto in info["instancers"][ipath]["prototypes"]:
            for path, obj in result.items():
                if path == proto or path.startswith(proto + "/"):
                    obj.pass_index = pidx
                    obj["strata_instancer"] = ipath
                    if not obj["strata_class"]:
                        obj["strata_class"] = icls or ""
    return result


# --------------------------------------------------------------------------------------------
# Weather: clouds (Volumes over VDB grids), height fog (a domain around the camera) and
# precipitation (Points). Applied after the exposure is metered: the grey card meters the sun
# and sky in open air, so weather changes the image, never the exposure.
# --------------------------------------------------------------------------------------------

# Scattering orders a cloud gets. Cycles' default is 0 (single scattering), which leaves a
# cloud of albedo 0.95 dark grey; measured on an optical depth 24 cloud at 160x90, 8 samples:
# mean luminance 0.277 at 8 bounces, 0.356 at 32, 0.361 at 64, render time unchanged.
CLOUD_VOLUME_BOUNCES = 32
# The fog domain reaches where the fog's transmittance is this small (or the far clip).
FOG_NEGLIGIBLE_TRANSMITTANCE = 1e-4


def _node_material(name):
    """A new material with an empty node tree, and the node helper the procedural shaders use.
    (Blender 5.0 makes materials with a node tree; use_nodes is deprecated.)"""
    import strata_materials
    mat = bpy.data.materials.new(name)
    mat.node_tree.nodes.clear()
    return mat, strata_materials._Builder(mat.node_tree)


def _principled_volume(name, albedo, anisotropy):
    """A material whose only shader is a Principled Volume of single-scattering albedo
    `albedo` and Henyey-Greenstein `anisotropy`. With Absorption Color black, Cycles'
    Principled Volume has scattering = density x Color and absorption = density x (1 - Color),
    so its Density is the extinction (1/m) and Color the albedo. Returns (material, builder,
    node)."""
    mat, b = _node_material(name)
    node = b.node("ShaderNodeVolumePrincipled")
    node.inputs["Color"].default_value = tuple(albedo) + (1.0,)
    node.inputs["Absorption Color"].default_value = (0.0, 0.0, 0.0, 1.0)
    node.inputs["Anisotropy"].default_value = anisotropy
    out = b.node("ShaderNodeOutputMaterial")
    b.link(node.outputs["Volume"], out.inputs["Volume"])
    return mat, b, node


def _volume_grid(obj, path, spec):
    """The grid a cloud's density comes from (the fieldName of its field:density, else of its
    only field), checked to be in the loaded VDB. Trap: a filePath that resolves to no file
    imports with an empty filepath and no grids, and renders as nothing, without a word."""
    fields = spec["fields"]
    field = fields.get("density") or (next(iter(fields.values())) if len(fields) == 1 else None)
    if field is None:
        raise StrataError("Volume %s has no field:density (fields: %s)"
                          % (path, ", ".join(sorted(fields)) or "none"))
    if not obj.data.filepath:
        raise StrataError("Volume %s: its field's filePath @%s@ does not resolve to a file"
                          % (path, field["file"]))
    grids = obj.data.grids
    names = [g.name for g in grids] if grids.load() else []
    if field["grid"] not in names:
        raise StrataError("Volume %s: %s has no grid %r (grids: %s%s)"
                          % (path, obj.data.filepath, field["grid"], ", ".join(names) or "none",
                             "; " + grids.error_message if grids.error_message else ""))
    return field["grid"]


def fix_clouds(scene, ctx):
    """Volumes (clouds): the importer reads the VDB but gives no shader. Each gets a Principled
    Volume: Density Attribute = its density grid, Density = strata:volume:density (grid value x
    it = extinction, 1/m), Color = strata:volume:albedo, Anisotropy = strata:volume:anisotropy;
    with strata:volume:blackbody > 0 and a temperature field (fire), blackbody emission at
    strata:volume:maxTemperature times that grid.
    Cycles' volume (and total) bounces rise to CLOUD_VOLUME_BOUNCES when there is a cloud."""
    done = {}
    for path, spec in sorted(ctx["info"]["volumes"].items()):
        for obj in _objects_of(ctx, path, {"VOLUME"}):
            grid = _volume_grid(obj, path, spec)
            mat, _b, node = _principled_volume("strata_volume " + path, spec["albedo"],
                                               spec["anisotropy"])
            node.inputs["Density"].default_value = spec["density"]
            node.inputs["Density Attribute"].default_value = grid
            # Fire glows by blackbody: Cycles multiplies Temperature by the temperature grid.
            temperature = spec["fields"].get("temperature")
            if spec["blackbody"] > 0.0 and temperature is not None:
                node.inputs["Blackbody Intensity"].default_value = spec["blackbody"]
                node.inputs["Temperature Attribute"].default_value = temperature["grid"]
                node.inputs["Temperature"].default_value = spec["maxTemperature"]
            obj.data.materials.clear()
            obj.data.materials.append(mat)
            done[path] = obj
    if done:
        c = scene.cycles
        c.volume_bounces = max(c.volume_bounces, CLOUD_VOLUME_BOUNCES)
        c.max_bounces = max(c.max_bounces, CLOUD_VOLUME_BOUNCES)   # it caps every kind
    return done


def fog_extinction(fog, z):
    """Extinction (1/m) at altitude z: density up to the base, e-folding every falloffHeight
    above it (crates/weather's HeightFog)."""
    return fog["density"] * math.exp(-max(z - fog["baseAltitude"], 0.0) / fog["falloffHeight"])


def fog_domain_half_size(fog, camera_z, clip_end):
    """Half the edge of the fog cube around the camera. A level ray keeps the camera's
    extinction k, so past ln(1/T)/k it is opaque to T = FOG_NEGLIGIBLE_TRANSMITTANCE; a rising
    ray leaves the fog within ln(1/T) falloff heights (the extinction has fallen by T there).
    The larger of the two, at most the camera's far clip (nothing beyond is drawn)."""
    depth = -math.log(FOG_NEGLIGIBLE_TRANSMITTANCE)
    k = fog_extinction(fog, camera_z)
    level = depth / k if k > 0.0 else math.inf
    return min(max(level, depth * fog["falloffHeight"]), clip_end)


def _box(name, lo, hi):
    """A closed box mesh object from corner `lo` to `hi`, faces wound outward (Cycles enters
    and leaves a volume by the side of the face a ray crosses)."""
    verts = [(x, y, z) for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    faces = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(verts, [], faces)
    mesh.update()
    return bpy.data.objects.new(name, mesh)


def _cube(name, centre, half):
    """A closed cube of half-size `half` around `centre`."""
    return _box(name, tuple(c - half for c in centre), tuple(c + half for c in centre))


def _fog_density(b, fog):
    """density x exp(min(base - z, 0) / falloff) of the shading point's world z, as nodes."""
    geometry = b.node("ShaderNodeNewGeometry")
    xyz = b.node("ShaderNodeSeparateXYZ")
    b.link(geometry.outputs["Position"], xyz.inputs["Vector"])
    above = b.math("SUBTRACT", fog["baseAltitude"], xyz.outputs["Z"])
    above = b.math("MINIMUM", above, 0.0)
    decay = b.math("EXPONENT", b.math("DIVIDE", above, fog["falloffHeight"]))
    return b.math("MULTIPLY", decay, fog["density"])


def fix_fog(scene, ctx):
    """strata:fog:* becomes a cube around the camera (fog_domain_half_size) whose Principled
    Volume has Density = density x exp(-max(z - baseAltitude, 0) / falloffHeight) from the
    shading position's world z, Color = albedo, Anisotropy = anisotropy. Cycles' world volume
    is homogeneous only, hence the domain. Fog of density 0 adds nothing. Returns
    {"object", "half_size"} or None."""
    fog = ctx["info"].get("fog")
    if fog is None or fog["density"] <= 0.0:
        return None
    if fog["falloffHeight"] <= 0.0:
        raise StrataError("fog %s: strata:fog:falloffHeight must be > 0 m, got %g"
                          % (fog["path"], fog["falloffHeight"]))
    cam = scene.camera
    centre = cam.matrix_world.translation
    half = fog_domain_half_size(fog, centre.z, cam.data.clip_end)
    obj = _cube("strata_fog", centre, half)
    mat, b, node = _principled_volume("strata_fog", fog["albedo"], fog["anisotropy"])
    node.inputs["Density Attribute"].default_value = ""   # the density is the node graph's
    b.link(_fog_density(b, fog), node.inputs["Density"])
    obj.data.materials.append(mat)
    obj["strata_prim_path"] = fog["path"]
    scene.collection.objects.link(obj)
    return {"object": obj, "half_size": half}


# Principled BSDF inputs per precipitation kind; "translucency" (not a Principled input) is the
# share of light a flake passes through diffusely (a Translucent BSDF mixed in).
PRECIPITATION_LOOKS = {
    # Drops: clear water, a smooth refracting sphere.
    "rain": {"Base Color": (1.0, 1.0, 1.0), "Roughness": 0.02, "IOR": 1.33,
             "Transmission Weight": 1.0},
    # Flakes: white, matte, some light through.
    "snow": {"Base Color": (0.95, 0.95, 0.97), "Roughness": 0.9, "translucency": 0.3},
    # Dust: pale tan, matte, mostly see-through.
    "dust": {"Base Color": (0.76, 0.68, 0.54), "Roughness": 1.0, "Alpha": 0.3},
}


def precipitation_material(kind):
    """The shared material of a precipitation kind (PRECIPITATION_LOOKS)."""
    name = "strata_precipitation_" + kind
    if name in bpy.data.materials:
        return bpy.data.materials[name]
    look = dict(PRECIPITATION_LOOKS[kind])
    translucency = look.pop("translucency", 0.0)
    mat, b = _node_material(name)
    bsdf = b.node("ShaderNodeBsdfPrincipled")
    for socket, value in look.items():
        b.feed(bsdf.inputs[socket], value)
    shader = bsdf.outputs["BSDF"]
    if translucency:
        thin = b.node("ShaderNodeBsdfTranslucent")
        b.feed(thin.inputs["Color"], look["Base Color"])
        mix = b.node("ShaderNodeMixShader", inputs={"Fac": translucency})
        b.link(shader, mix.inputs[1])
        b.link(thin.outputs["BSDF"], mix.inputs[2])
        shader = mix.outputs["Shader"]
    out = b.node("ShaderNodeOutputMaterial")
    b.link(shader, out.inputs["Surface"])
    return mat


# The shutter, in frames, the weather stage sized precipitation for: a particle's streak is its
# speed x PRECIPITATION_SHUTTER / fps long, centred on where the frame puts it.
PRECIPITATION_SHUTTER = 0.5
# The point-cloud attribute Cycles turns into motion steps (the importer's name for `velocities`).
VELOCITY_ATTR = "velocity"


def _blur_precipitation(scene, objects):
    """Motion blur for the precipitation point clouds only. Measured on bpy 5.0.1
    (render/tests/test_weather.py, PrecipitationBlurTest): with scene motion blur on and the
    object's own flag on, Cycles moves each point from P - v s / (2 fps) to P + v s / (2 fps)
    across the shutter (s frames, centred), v = its `velocity` attribute in scene units (m) per
    second, which the importer copies from `velocities` unchanged. A still (one time sample)
    blurs alike. A point cloud with `velocity` never gets the MeshSequenceCache's deformation
    motion (positions re-read at sub-frames: held past the first and last sample, and dropped
    by Cycles where the point count changes), even where velocity is 0. Every other object, the
    camera included, keeps its blur off: weather changes only the weather, and a weather scene
    still compares with its clear twin pixel for pixel."""
    r = scene.render
    r.use_motion_blur = True
    r.motion_blur_shutter = PRECIPITATION_SHUTTER
    r.motion_blur_position = "CENTER"
    blurred = {o.as_pointer() for o in objects}
    for obj in bpy.data.objects:
        on = obj.as_pointer() in blurred
        obj.cycles.use_motion_blur = on
        if on:
            obj.cycles.use_deform_motion = True


def fix_precipitation(scene, ctx):
    """Precipitation Points (strata:precipitation:kind rain | snow | dust) import as point
    clouds (radius = width / 2, `velocities` -> the `velocity` attribute in m/s; time-sampled
    points through a MeshSequenceCache modifier that re-reads the stage each frame, keeping the
    data's materials) without a shader and, Cycles' motion blur being off, as sharp dots: each
    gets its kind's material, and Cycles blurs them over a PRECIPITATION_SHUTTER-frame shutter
    from their velocities (_blur_precipitation). Points without velocities get a warning: their
    blur then comes from the time samples alone (none in a still)."""
    done, blurred = {}, []
    for path, kind in sorted(ctx["info"]["precipitation"].items()):
        if kind not in PRECIPITATION_LOOKS:
            raise StrataError("%s: strata:precipitation:kind %r is not one of %s"
                              % (path, kind, ", ".join(sorted(PRECIPITATION_LOOKS))))
        for obj in _objects_of(ctx, path, {"POINTCLOUD"}):
            obj.data.materials.clear()
            obj.data.materials.append(precipitation_material(kind))
            velocity = obj.data.attributes.get(VELOCITY_ATTR)
            if velocity is None or (velocity.data_type, velocity.domain) != ("FLOAT_VECTOR",
                                                                             "POINT"):
                print("render: warning: %s has no velocities: it blurs only between its time "
                      "samples" % path, file=sys.stderr)
            done[path] = obj
            blurred.append(obj)
    if blurred:
        _blur_precipitation(scene, blurred)
    return done


# --------------------------------------------------------------------------------------------
# The whole import.
# --------------------------------------------------------------------------------------------

def import_stage(path, resolution=None, fixes=None, progress=None, preview_surface=False,
                 fallback=()):
    """Factory-empty scene, import `path`, apply the fixes. `fixes` = names of fix_* functions
    to skip ({"-fix_lights"}) for tests that show each trap. Returns ctx (info, prim_map, ...).
    """
    skip = {f[1:] for f in (fixes or ()) if f.startswith("-")}
    if not os.path.isfile(path):
        raise StrataError("scene file not found: %s" % path)
    t0 = time.time()
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    if "fix_world_before_import" not in skip:
        fix_world_before_import(scene)
    _CAPTURE.clear()
    hook = _register_hook()
    try:
        result = bpy.ops.wm.usd_import(filepath=os.path.abspath(path))
    except RuntimeError as e:
        raise StrataError("Blender's USD import of %s failed: %s" % (path, str(e).strip()))
    finally:
        bpy.utils.unregister_class(hook)
    if result != {"FINISHED"}:
        raise StrataError("Blender's USD import of %s returned %s" % (path, sorted(result)))
    if "error" in _CAPTURE:
        raise StrataError("reading %s in the import hook: %s" % (path, _CAPTURE["error"]))
    if "info" not in _CAPTURE:
        raise StrataError("the import hook did not run for %s" % path)
    users = {}
    for obj in bpy.data.objects:
        if obj.data is not None:
            users.setdefault(obj.data.as_pointer(), []).append(obj)
    ctx = {"info": _CAPTURE["info"], "prim_map": _CAPTURE["prim_map"], "scene": scene,
           "users": users, "preview_surface": preview_surface, "fallback": set(fallback)}
    if progress:
        progress(0.1, "imported")
    steps = [("fix_scene_camera", fix_scene_camera), ("fix_camera_units", fix_camera_units),
             ("fix_resolution", lambda s, c: fix_resolution(s, c, resolution)),
             ("fix_fps_and_frames", fix_fps_and_frames), ("fix_lights", fix_lights),
             ("fix_sky", fix_sky), ("fix_exposure", fix_exposure),
             ("fix_instancer_prototypes", fix_instancer_prototypes),
             ("fix_semantics", fix_semantics),
             ("fix_skeletons", strata_skel.fix_skeletons),
             ("fix_materials", _fix_materials),
             ("fix_curves", strata_skel.fix_curves),
             ("fix_clouds", fix_clouds), ("fix_fog", fix_fog),
             ("fix_precipitation", fix_precipitation),
             ("fix_water", strata_water.fix_water),
             ("fix_surface_weather", strata_surface_weather.fix_surface_weather)]
    ctx["fixed"] = {}
    ctx["timings"] = {"import": time.time() - t0}
    t1 = time.time()
    for name, fn in steps:
        if name in skip:
            continue
        t = time.time()
        ctx["fixed"][name] = fn(scene, ctx)
        ctx["timings"][name] = time.time() - t
    ctx["timings"]["fixes"] = time.time() - t1
    return ctx


def _fix_materials(scene, ctx):
    import strata_materials
    return strata_materials.build_materials(ctx, ctx.get("preview_surface", False),
                                            ctx.get("fallback", set()))
