"""Weather on the Blender side: clouds (Volumes over VDBs written by strata_vdb), height fog
(a volume domain around the camera) and precipitation (Points), on small stages built here
with Blender's bundled pxr, rendered at 160x90 with few samples and judged by image
statistics. A stage without /World/Weather imports as before.
"""

import contextlib
import io
import json
import math
import os
import shutil
import tempfile
import unittest

from _util import load_png, luminance, run_render, sp

import bpy
import numpy as np
from mathutils import Vector

import strata_vdb

W, H = 160, 90
SAMPLES = 8
LENS_MM, SENSOR_MM = 24.0, 36.0     # horizontal field of view 73.7 degrees
CAMERA = (0.0, 0.0, 2.0)            # looking along +Y
SUN = {"elevation": 35.0, "azimuth": 120.0}


# --------------------------------------------------------------------------------------------
# Stages.
# --------------------------------------------------------------------------------------------

def _base_layer(path, pitch, boxes, grey_ground=False):
    """Camera at CAMERA looking along +Y, `pitch` degrees above level; a 4 km grey ground (with
    `grey_ground`, bound to a rough 0.3 grey UsdPreviewSurface, the boxes too); a 3 W/m2 sun with
    the physical sky that agrees; dark boxes (centre, half-size)."""
    from pxr import Gf, Sdf, Usd, UsdGeom, UsdLux, UsdShade
    stage = Usd.Stage.CreateNew(path)
    UsdGeom.SetStageUpAxis(stage, "Z")
    UsdGeom.SetStageMetersPerUnit(stage, 1.0)
    stage.SetDefaultPrim(UsdGeom.Xform.Define(stage, "/World").GetPrim())
    cam = UsdGeom.Camera.Define(stage, "/World/Cameras/Main")
    cam.CreateFocalLengthAttr(LENS_MM / 10.0)        # tenths of a scene unit, as USD's
    cam.CreateHorizontalApertureAttr(SENSOR_MM / 10.0)
    cam.CreateVerticalApertureAttr(SENSOR_MM / 10.0 * H / W)
    cam.CreateClippingRangeAttr(Gf.Vec2f(0.1, 5000.0))
    xf = UsdGeom.Xformable(cam)
    xf.AddTranslateOp().Set(Gf.Vec3d(*CAMERA))
    xf.AddRotateXYZOp().Set(Gf.Vec3f(90.0 + pitch, 0.0, 0.0))
    # These tests compare weather against clear air under one exposure: the incident meter's,
    # which weather never changes (metering the view would undo what they measure).
    from pxr import UsdRender
    settings = UsdRender.Settings.Define(stage, "/Render/Settings")
    settings.CreateCameraRel().SetTargets([cam.GetPath()])
    settings.CreateResolutionAttr(Gf.Vec2i(W, H))
    settings.GetPrim().CreateAttribute("strata:exposure:mode", Sdf.ValueTypeNames.Token).Set("incident")
    ground = UsdGeom.Mesh.Define(stage, "/World/Ground")
    ground.CreatePointsAttr([(-2000, -2000, 0), (2000, -2000, 0), (2000, 2000, 0),
                             (-2000, 2000, 0)])
    ground.CreateFaceVertexCountsAttr([4])
    ground.CreateFaceVertexIndicesAttr([0, 1, 2, 3])
    ground.CreateDisplayColorAttr([(0.3, 0.3, 0.3)])
    dark = UsdShade.Material.Define(stage, "/World/Looks/Dark")
    shader = UsdShade.Shader.Define(stage, "/World/Looks/Dark/Surface")
    shader.CreateIdAttr("UsdPreviewSurface")
    shader.CreateInput("diffuseColor", Sdf.ValueTypeNames.Color3f).Set(Gf.Vec3f(0.03, 0.03, 0.03))
    dark.CreateSurfaceOutput().ConnectToSource(shader.ConnectableAPI(), "surface")
    grey = UsdShade.Material.Define(stage, "/World/Looks/Grey")
    surface = UsdShade.Shader.Define(stage, "/World/Looks/Grey/Surface")
    surface.CreateIdAttr("UsdPreviewSurface")
    surface.CreateInput("diffuseColor", Sdf.ValueTypeNames.Color3f).Set(Gf.Vec3f(0.3, 0.3, 0.3))
    surface.CreateInput("roughness", Sdf.ValueTypeNames.Float).Set(0.7)
    grey.CreateSurfaceOutput().ConnectToSource(surface.ConnectableAPI(), "surface")
    if grey_ground:
        UsdShade.MaterialBindingAPI.Apply(ground.GetPrim()).Bind(grey)
    for i, (centre, half) in enumerate(boxes):
        box = _box_mesh(stage, "/World/Box_%d" % i, centre, half)
        UsdShade.MaterialBindingAPI.Apply(box.GetPrim()).Bind(grey if grey_ground else dark)
    sun = UsdLux.DistantLight.Define(stage, "/World/Lights/Sun")
    sun.CreateIntensityAttr(3.0)
    sun.CreateAngleAttr(0.53)
    # rotateXYZ (90 - elevation, 0, azimuth + 90) turns +Z toward (elevation, azimuth).
    UsdGeom.Xformable(sun).AddRotateXYZOp().Set(
        Gf.Vec3f(90.0 - SUN["elevation"], 0.0, SUN["azimuth"] + 90.0))
    sky = UsdLux.DomeLight.Define(stage, "/World/Lights/Sky")
    sky.GetPrim().AddAppliedSchema("StrataSkyAPI")
    for name, kind, value in (("model", Sdf.ValueTypeNames.Token, "multipleScattering"),
                              ("sunElevation", Sdf.ValueTypeNames.Float, SUN["elevation"]),
                              ("sunAzimuth", Sdf.ValueTypeNames.Float, SUN["azimuth"]),
                              ("sunAngularDiameter", Sdf.ValueTypeNames.Float, 0.53)):
        sky.GetPrim().CreateAttribute("strata:sky:" + name, kind).Set(value)
    sky.GetPrim().CreateRelationship("strata:sky:sun").SetTargets([sun.GetPath()])
    stage.GetRootLayer().Save()


def _box_mesh(stage, path, centre, half):
    """An axis-aligned cube mesh (the importer binds no material to a UsdGeom.Cube)."""
    from pxr import UsdGeom
    mesh = UsdGeom.Mesh.Define(stage, path)
    mesh.CreatePointsAttr([tuple(c + s * half for c, s in zip(centre, (sx, sy, sz)))
                           for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    mesh.CreateFaceVertexCountsAttr([4] * 6)
    mesh.CreateFaceVertexIndicesAttr([0, 1, 3, 2, 4, 6, 7, 5, 0, 4, 5, 1, 2, 3, 7, 6,
                                      0, 2, 6, 4, 1, 5, 7, 3])
    return mesh


def _label(prim, cls):
    from pxr import UsdSemantics
    UsdSemantics.LabelsAPI.Apply(prim, "class").CreateLabelsAttr().Set([cls])


def _float_attr(prim, name, value):
    from pxr import Sdf
    prim.CreateAttribute(name, Sdf.ValueTypeNames.Float).Set(float(value))


def _colour_attr(prim, name, value):
    from pxr import Gf, Sdf
    prim.CreateAttribute(name, Sdf.ValueTypeNames.Color3f).Set(Gf.Vec3f(*value))


def write_ball_vdb(path, centre, radius, voxel):
    """A soft ball of cloud, 1 at the centre falling to 0 at `radius`, through strata_vdb's
    own writer (as the Rust side's write_vdb does)."""
    n = int(math.ceil(2.0 * radius / voxel)) + 2
    origin = [c - 0.5 * (n - 1) * voxel for c in centre]
    i = np.arange(n)
    x, y, z = np.meshgrid(i, i, i, indexing="ij")
    r = np.sqrt(sum((a * voxel + o - c) ** 2 for a, o, c in zip((x, y, z), origin, centre)))
    values = np.clip(1.0 - r / radius, 0.0, None).astype(np.float32)
    return strata_vdb.write_grids(path, [("density", "fog", origin, voxel, values)])


def _add_cloud(stage, index, vdb_relative, density, albedo=(0.95, 0.95, 0.95),
               anisotropy=0.7):
    from pxr import Sdf, UsdVol
    path = "/World/Weather/Clouds/Cloud_%d" % index
    volume = UsdVol.Volume.Define(stage, path)
    field = UsdVol.OpenVDBAsset.Define(stage, path + "/density")
    field.CreateFilePathAttr(Sdf.AssetPath(vdb_relative))
    field.CreateFieldNameAttr("density")
    volume.CreateFieldRelationship("density", field.GetPath())
    prim = volume.GetPrim()
    _float_attr(prim, "strata:volume:density", density)
    _colour_attr(prim, "strata:volume:albedo", albedo)
    _float_attr(prim, "strata:volume:anisotropy", anisotropy)
    _label(prim, "cloud")


def _add_fog(stage, fog):
    from pxr import UsdGeom
    prim = UsdGeom.Scope.Define(stage, "/World/Weather/Fog").GetPrim()
    for key in ("density", "falloffHeight", "baseAltitude", "anisotropy"):
        _float_attr(prim, "strata:fog:" + key, fog[key])
    _colour_attr(prim, "strata:fog:albedo", fog["albedo"])


FALL = (0.0, 0.0, -5.0)      # m/s, the velocity of a point row that names none


def _add_points(stage, kind, frames):
    """Points `kind` with time samples {frame: [(x, y, z, width[, vx, vy, vz])]} (velocities in
    m/s, FALL where a row has none)."""
    from pxr import Gf, Sdf, UsdGeom, Vt
    points = UsdGeom.Points.Define(stage, "/World/Weather/Precipitation/" + kind.title())
    for frame, rows in frames.items():
        points.CreatePointsAttr().Set(Vt.Vec3fArray([Gf.Vec3f(*r[:3]) for r in rows]), frame)
        points.CreateWidthsAttr().Set(Vt.FloatArray([r[3] for r in rows]), frame)
        points.CreateVelocitiesAttr().Set(
            Vt.Vec3fArray([Gf.Vec3f(*(r[4:7] if len(r) > 4 else FALL)) for r in rows]), frame)
        points.CreateIdsAttr().Set(Vt.Int64Array(list(range(100, 100 + len(rows)))), frame)
    points.GetPrim().CreateAttribute("strata:precipitation:kind",
                                     Sdf.ValueTypeNames.Token).Set(kind)
    _label(points.GetPrim(), kind)


def _add_leaves(stage, frames):
    """A PointInstancer of one upright triangle leaf (0.6 m), positions {frame: [(x, y, z)]}."""
    from pxr import Gf, Sdf, UsdGeom, Vt
    path = "/World/Weather/Precipitation/Leaves"
    instancer = UsdGeom.PointInstancer.Define(stage, path)
    UsdGeom.Scope.Define(stage, path + "/Prototypes")
    leaf = UsdGeom.Mesh.Define(stage, path + "/Prototypes/Leaf")
    leaf.CreatePointsAttr([(-0.3, 0, 0), (0.3, 0, 0), (0, 0, 0.6)])
    leaf.CreateFaceVertexCountsAttr([3])
    leaf.CreateFaceVertexIndicesAttr([0, 1, 2])
    leaf.CreateDisplayColorAttr([(0.6, 0.3, 0.05)])
    instancer.CreatePrototypesRel().SetTargets([leaf.GetPath()])
    for frame, rows in frames.items():
        instancer.CreatePositionsAttr().Set(Vt.Vec3fArray([Gf.Vec3f(*r) for r in rows]), frame)
        instancer.CreateProtoIndicesAttr().Set(Vt.IntArray([0] * len(rows)), frame)
        instancer.CreateIdsAttr().Set(Vt.Int64Array(list(range(len(rows)))), frame)
    instancer.GetPrim().CreateAttribute("strata:precipitation:kind",
                                        Sdf.ValueTypeNames.Token).Set("leaves")
    _label(instancer.GetPrim(), "leaves")


def build_stage(folder, pitch=0.0, boxes=(), clouds=(), fog=None, points=None, leaves=None,
                surfaces=None, grey_ground=False):
    """scene.usda in `folder` over layers/base.usda and, when there is weather,
    layers/weather.usda with the VDBs in assets/weather/ (the weather stage's layout; every
    prim on the way typed, as the contract asks). clouds: [(centre, radius, voxel, density)];
    fog: strata:fog:* values; points: {kind: {frame: [(x, y, z, width)]}}; leaves:
    {frame: [(x, y, z)]}; surfaces: {"wetness": w, "snowCover": s} on /World/Weather."""
    from pxr import Usd, UsdGeom
    os.makedirs(os.path.join(folder, "layers"), exist_ok=True)
    _base_layer(os.path.join(folder, "layers", "base.usda"), pitch, boxes, grey_ground)
    scene = Usd.Stage.CreateNew(os.path.join(folder, "scene.usda"))
    UsdGeom.SetStageUpAxis(scene, "Z")
    UsdGeom.SetStageMetersPerUnit(scene, 1.0)
    layers = ["layers/base.usda"]
    if clouds or fog or points or leaves or surfaces:
        weather = Usd.Stage.CreateNew(os.path.join(folder, "layers", "weather.usda"))
        UsdGeom.Xform.Define(weather, "/World")
        for scope in ("/World/Weather", "/World/Weather/Clouds",
                      "/World/Weather/Precipitation"):
            UsdGeom.Scope.Define(weather, scope)
        for i, (centre, radius, voxel, density) in enumerate(clouds):
            vdb = os.path.join(folder, "assets", "weather", "cloud_%d.vdb" % i)
            os.makedirs(os.path.dirname(vdb), exist_ok=True)
            write_ball_vdb(vdb, centre, radius, voxel)
            _add_cloud(weather, i, "../assets/weather/cloud_%d.vdb" % i, density)
        if fog:
            _add_fog(weather, fog)
        for kind, frames in (points or {}).items():
            _add_points(weather, kind, frames)
        if leaves:
            _add_leaves(weather, leaves)
        for name, value in (surfaces or {}).items():
            _float_attr(weather.GetPrimAtPath("/World/Weather"), "strata:weather:" + name, value)
        weather.GetRootLayer().Save()
        layers.insert(0, "layers/weather.usda")
    scene.GetRootLayer().subLayerPaths = layers
    frames = sorted({f for kinds in (points or {}).values() for f in kinds} | set(leaves or ()))
    if frames:
        scene.SetStartTimeCode(frames[0])
        scene.SetEndTimeCode(frames[-1])
    scene.GetRootLayer().Save()
    return os.path.join(folder, "scene.usda")


# --------------------------------------------------------------------------------------------
# Rendering and measuring.
# --------------------------------------------------------------------------------------------

_TMP = {}        # "dir": the module's temporary folder
_RENDERS = {}    # stage name -> (image, render.json)


def _tmp():
    if "dir" not in _TMP:
        _TMP["dir"] = tempfile.mkdtemp(prefix="strata-weather-test-")
    return _TMP["dir"]


def tearDownModule():
    if "dir" in _TMP:
        shutil.rmtree(_TMP["dir"], ignore_errors=True)


def render(name, frame=None, **stage):
    """Builds stage `name` once, renders it with strata_render.py; (image, render.json)."""
    if name not in _RENDERS:
        folder = os.path.join(_tmp(), name)
        scene = build_stage(folder, **stage)
        extra = ["--frames", "%d:%d" % (frame, frame)] if frame is not None else []
        out = os.path.join(folder, "render")
        r = run_render(scene, out, *extra, resolution="%dx%d" % (W, H), samples=SAMPLES)
        if r.returncode != 0:
            raise AssertionError("rendering %s failed: %s" % (name, r.stderr[-2000:]))
        with open(os.path.join(out, "render.json")) as f:
            report = json.load(f)
        _RENDERS[name] = (load_png(os.path.join(out, report["outputs"][0]["preview"])),
                          report)
    return _RENDERS[name]


def saturation(rgb):
    """HSV saturation per pixel: (max - min) / max."""
    hi, lo = rgb.max(axis=-1), rgb.min(axis=-1)
    return np.where(hi > 1e-6, (hi - lo) / np.maximum(hi, 1e-6), 0.0)


def pixel_of(point, pitch=0.0):
    """(row, column) where the camera (CAMERA, looking +Y, `pitch` up) sees a world point."""
    p = np.subtract(point, CAMERA)
    t = math.radians(pitch)
    forward = p[1] * math.cos(t) + p[2] * math.sin(t)
    up = -p[1] * math.sin(t) + p[2] * math.cos(t)
    f = LENS_MM / SENSOR_MM * W              # focal length in pixels
    return H / 2.0 - f * up / forward, W / 2.0 + f * p[0] / forward


def disc_mask(centre, radius, pitch=0.0):
    """Pixels within `radius` (pixels) of where a world point projects."""
    row, col = pixel_of(centre, pitch)
    rr, cc = np.mgrid[0:H, 0:W] + 0.5
    return (rr - row) ** 2 + (cc - col) ** 2 <= radius ** 2


def projected_radius(centre, radius):
    """Pixel radius of a ball of `radius` at `centre` seen from CAMERA."""
    d = math.dist(centre, CAMERA)
    return LENS_MM / SENSOR_MM * W * math.tan(math.asin(min(radius / d, 0.999)))


def along_view(distance, pitch):
    """The point `distance` m from CAMERA along a view pitched `pitch` degrees up."""
    t = math.radians(pitch)
    return (CAMERA[0], CAMERA[1] + distance * math.cos(t), CAMERA[2] + distance * math.sin(t))


def import_only(scene, *skip):
    """The stage through import_stage without the sky and exposure side renders (a second
    each) and without the fixes named in `skip`."""
    return sp.import_stage(scene, resolution=(W, H),
                           fixes=["-" + f for f in ("fix_sky", "fix_exposure") + skip])


def snapshot(scene):
    """What an import made: every object's name, type, data, materials and modifiers, the
    world's nodes and the bounce limits."""
    objs = sorted((o.name, o.type, o.data.name if o.data else "",
                   tuple(s.material.name if s.material else "" for s in o.material_slots),
                   tuple(m.type for m in o.modifiers)) for o in bpy.data.objects)
    world = sorted(n.bl_idname for n in scene.world.node_tree.nodes) if scene.world else []
    c = scene.cycles
    return objs, world, (c.volume_bounces, c.max_bounces), sorted(bpy.data.materials.keys())


# --------------------------------------------------------------------------------------------
# The tests.
# --------------------------------------------------------------------------------------------

CLOUD_PITCH = 15.0
# (centre, radius m, voxel m, extinction at the core 1/m): optical depth 2.4 through the small
# cloud's centre, 14 through the overcast's (which fills the view, between camera and sun).
SMALL_CLOUD = (along_view(80.0, CLOUD_PITCH), 12.0, 1.0, 0.2)
OVERCAST = (along_view(100.0, CLOUD_PITCH), 80.0, 4.0, 0.18)


class CloudTest(unittest.TestCase):
    def test_a_cloud_changes_the_pixels_it_covers(self):
        clear, _ = render("clear", pitch=CLOUD_PITCH)
        cloud, report = render("cloud", pitch=CLOUD_PITCH, clouds=[SMALL_CLOUD])
        centre, radius = SMALL_CLOUD[0], SMALL_CLOUD[1]
        r = projected_radius(centre, radius)
        diff = np.abs(cloud - clear).mean(axis=-1)
        inside = disc_mask(centre, 0.6 * r, CLOUD_PITCH)
        # The sky away from the cloud (its shadow falls on the ground in view).
        sky = ~disc_mask(centre, 1.5 * r, CLOUD_PITCH)
        sky[H // 2:] = False
        self.assertGreater(diff[inside].mean(), 0.1, "the cloud is not seen")
        self.assertLess(diff[sky].mean(), 0.02, "the cloud changed the open sky")
        self.assertEqual(report["objects"]["/World/Weather/Clouds/Cloud_0"]["class"], "cloud")

    def test_overcast_is_darker_and_greyer(self):
        clear, _ = render("clear", pitch=CLOUD_PITCH)
        overcast, _ = render("overcast", pitch=CLOUD_PITCH, clouds=[OVERCAST])
        self.assertLess(luminance(overcast).mean(), 0.95 * luminance(clear).mean())
        mean_colour = [img.reshape(-1, 3).mean(axis=0) for img in (clear, overcast)]
        self.assertLess(saturation(mean_colour[1]), 0.8 * saturation(mean_colour[0]),
                        mean_colour)

    def test_cloud_material_maps_the_volume_attributes(self):
        scene = build_stage(os.path.join(_tmp(), "cloud-import"), pitch=CLOUD_PITCH,
                            clouds=[SMALL_CLOUD])
        ctx = import_only(scene)
        obj = ctx["fixed"]["fix_clouds"]["/World/Weather/Clouds/Cloud_0"]
        node = [n for n in obj.data.materials[0].node_tree.nodes
                if n.bl_idname == "ShaderNodeVolumePrincipled"][0]
        self.assertAlmostEqual(node.inputs["Density"].default_value, 0.2, places=6)
        self.assertEqual(node.inputs["Density Attribute"].default_value, "density")
        self.assertAlmostEqual(node.inputs["Anisotropy"].default_value, 0.7, places=6)
        self.assertAlmostEqual(node.inputs["Color"].default_value[0], 0.95, places=6)
        self.assertEqual(tuple(node.inputs["Absorption Color"].default_value[:3]), (0, 0, 0))
        self.assertEqual(ctx["scene"].cycles.volume_bounces, sp.CLOUD_VOLUME_BOUNCES)
        # The grid sits where it was written (its active voxels: the ball, to a voxel), and
        # Blender reads it there (its bound box is the grid's 8-voxel leaves around them).
        centre, radius, voxel = SMALL_CLOUD[:3]
        info = strata_vdb.file_info(obj.data.filepath)["grids"][0]
        lo, hi = (np.array(c) for c in info["world_bbox"])
        self.assertTrue(np.allclose(lo, np.subtract(centre, radius), atol=voxel), lo)
        self.assertTrue(np.allclose(hi, np.add(centre, radius), atol=voxel), hi)
        box = np.array([tuple(obj.matrix_world @ Vector(c)) for c in obj.bound_box])
        self.assertTrue(np.all(box.min(0) <= lo) and np.all(box.max(0) >= hi), box)

    def test_a_missing_vdb_is_one_clear_error(self):
        folder = os.path.join(_tmp(), "cloud-missing")
        scene = build_stage(folder, clouds=[SMALL_CLOUD])
        os.remove(os.path.join(folder, "assets", "weather", "cloud_0.vdb"))
        with self.assertRaises(sp.StrataError) as e:
            import_only(scene)
        self.assertIn("Volume /World/Weather/Clouds/Cloud_0: its field's filePath "
                      "@../assets/weather/cloud_0.vdb@ does not resolve", str(e.exception))


    def test_a_vdb_without_the_fields_grid_is_one_clear_error(self):
        folder = os.path.join(_tmp(), "cloud-smoke")
        scene = build_stage(folder, clouds=[SMALL_CLOUD])
        vdb = os.path.join(folder, "assets", "weather", "cloud_0.vdb")
        strata_vdb.write_grids(vdb, [("smoke", "fog", [0, 0, 0], 1.0,
                                      np.ones((2, 2, 2), np.float32))])
        with self.assertRaises(sp.StrataError) as e:
            import_only(scene)
        self.assertIn("Volume /World/Weather/Clouds/Cloud_0: %s has no grid 'density' "
                      "(grids: smoke)" % vdb, str(e.exception))

    def test_trap_importer_gives_a_volume_no_shader_and_a_missing_file_no_path(self):
        folder = os.path.join(_tmp(), "cloud-raw")
        scene = build_stage(folder, clouds=[SMALL_CLOUD])
        ctx = import_only(scene, "fix_clouds")
        volume = sp._objects_of(ctx, "/World/Weather/Clouds/Cloud_0", {"VOLUME"})[0].data
        self.assertEqual((len(volume.materials), ctx["scene"].cycles.volume_bounces), (0, 0))
        os.remove(os.path.join(folder, "assets", "weather", "cloud_0.vdb"))
        ctx = import_only(scene, "fix_clouds")
        volume = sp._objects_of(ctx, "/World/Weather/Clouds/Cloud_0", {"VOLUME"})[0].data
        self.assertEqual(volume.filepath, "")
        self.assertTrue(volume.grids.load())       # "loads", with nothing in it
        self.assertEqual(len(volume.grids), 0)


BOXES = [((-3.0, 12.0, 1.0), 1.0), ((40.0, 300.0, 15.0), 15.0)]   # near, far (dark)
FOG = {"density": 0.006, "falloffHeight": 100.0, "baseAltitude": 0.0,
       "albedo": (0.9, 0.9, 0.92), "anisotropy": 0.2}


def box_and_background(img, box):
    """Median luminance of a box's middle and of what is around it: the ground beside the
    near box, the sky above the far one."""
    (x, y, z), half = box
    lum = luminance(img)
    beside = (x - 4.5 * half, y, z - 0.5 * half) if y < 100 else (x, y, z + 2.0 * half)
    return (float(np.median(lum[disc_mask((x, y, z), 3)])),
            float(np.median(lum[disc_mask(beside, 3)])))


class FogTest(unittest.TestCase):
    def test_fog_veils_the_far_box_more_than_the_near_one(self):
        plain, _ = render("plain", boxes=BOXES)
        fog, _ = render("fog", boxes=BOXES, fog=FOG)
        (near0, near_bg0), (far0, far_bg0) = (box_and_background(plain, b) for b in BOXES)
        (near1, near_bg1), (far1, far_bg1) = (box_and_background(fog, b) for b in BOXES)
        # The far dark box greys toward the fog's colour; the near one hardly changes.
        self.assertGreater(far1 - far0, 0.1, (far0, far1))
        self.assertLess(abs(near1 - near0), 0.05, (near0, near1))
        far_contrast = abs(far1 - far_bg1) / abs(far0 - far_bg0)
        near_contrast = abs(near1 - near_bg1) / abs(near0 - near_bg0)
        self.assertLess(far_contrast, 0.5)
        self.assertLess(far_contrast, near_contrast)

    def test_zero_density_fog_renders_like_no_fog(self):
        plain, _ = render("plain", boxes=BOXES)
        none, _ = render("fog0", boxes=BOXES, fog=dict(FOG, density=0.0))
        self.assertLessEqual(np.abs(plain - none).max(), 1.0 / 255.0)

    def test_fog_leaves_the_exposure_alone(self):
        _, plain = render("plain", boxes=BOXES)
        _, fog = render("fog", boxes=BOXES, fog=FOG)
        self.assertAlmostEqual(fog["exposure"]["film_exposure"],
                               plain["exposure"]["film_exposure"], places=6)

    def test_fog_domain_is_a_cube_around_the_camera(self):
        scene = build_stage(os.path.join(_tmp(), "fog-import"), boxes=BOXES, fog=FOG)
        ctx = import_only(scene)
        fixed = ctx["fixed"]["fix_fog"]
        half = sp.fog_domain_half_size(dict(FOG), CAMERA[2], 5000.0)
        self.assertAlmostEqual(fixed["half_size"], half, places=3)
        obj = fixed["object"]
        box = np.array([tuple(v.co) for v in obj.data.vertices])
        self.assertTrue(np.allclose(box.min(0), np.subtract(CAMERA, half), atol=1e-2))
        self.assertTrue(np.allclose(box.max(0), np.add(CAMERA, half), atol=1e-2))
        for poly in obj.data.polygons:      # outward, so rays enter and leave the fog
            self.assertGreater(poly.normal.dot(poly.center - Vector(CAMERA)), 0.0)

    def test_fog_domain_half_size(self):
        fog = dict(FOG, density=0.01, falloffHeight=50.0)
        depth = -math.log(sp.FOG_NEGLIGIBLE_TRANSMITTANCE)
        # In the fog, level rays decide; high above it, the far clip; thin fog, the climb.
        self.assertAlmostEqual(sp.fog_domain_half_size(fog, 0.0, 1e5), depth / 0.01)
        self.assertEqual(sp.fog_domain_half_size(fog, 5000.0, 2000.0), 2000.0)
        self.assertAlmostEqual(sp.fog_domain_half_size(dict(fog, density=1.0), 0.0, 1e5),
                               depth * 50.0)


XS = {"rain": (-2.4, -1.8), "snow": (-0.3, 0.3), "dust": (1.8, 2.4)}
POINT_DISTANCE = 5.0


def _point_rows(kind, z):
    return [(x, POINT_DISTANCE, z, 0.4) for x in XS[kind]]


POINTS = {kind: {1: _point_rows(kind, 3.0), 2: _point_rows(kind, 2.3)} for kind in XS}
# Two large drops against the sky in frame 2 (frame 1 has fewer rain points: a count change),
# one flying sideways at STREAK_SPEED m/s, one at rest; both in the "points" render.
STREAK_SPEED = 40.0
MOVING_DROP = (-1.0, POINT_DISTANCE, 3.5)
STILL_DROP = (1.5, POINT_DISTANCE, 3.5)
STREAK_DROPS = [MOVING_DROP + (0.3, STREAK_SPEED, 0.0, 0.0), STILL_DROP + (0.3, 0.0, 0.0, 0.0)]
POINTS["rain"][2] = POINTS["rain"][2] + STREAK_DROPS
LEAVES = {1: [(-1.2, 4.0, 0.4)], 2: [(-1.2, 4.0, 0.8), (1.2, 4.0, 0.8)]}


class PrecipitationTest(unittest.TestCase):
    def test_points_render_where_the_frame_puts_them(self):
        plain, _ = render("plain", boxes=BOXES)
        pts, report = render("points", frame=2, boxes=BOXES, points=POINTS, leaves=LEAVES)
        diff = np.abs(pts - plain).mean(axis=-1)
        least = {"rain": 0.04, "snow": 0.04, "dust": 0.015}   # dust is mostly see-through
        for kind, xs in XS.items():
            now = np.any([disc_mask((x, POINT_DISTANCE, 2.3), 3) for x in xs], axis=0)
            before = np.any([disc_mask((x, POINT_DISTANCE, 3.0), 3) for x in xs], axis=0)
            self.assertGreater(diff[now].mean(), least[kind], kind)
            self.assertLess(diff[before].mean(), 0.005, "%s: frame 1's points drawn" % kind)
            self.assertEqual(report["objects"]["/World/Weather/Precipitation/" + kind.title()]
                             ["class"], kind)
        # The leaves' instancer: frame 2's two leaves, not frame 1's one.
        for x, y, z in LEAVES[2]:
            self.assertGreater(diff[disc_mask((x, y, z + 0.2), 2)].mean(), 0.05, (x, z))

    def test_an_unknown_kind_is_one_clear_error(self):
        folder = os.path.join(_tmp(), "hail")
        scene = build_stage(folder, points={"snow": {1: _point_rows("snow", 2.3)}})
        _retype(folder, "/World/Weather/Precipitation/Snow", kind="hail")
        with self.assertRaises(sp.StrataError) as e:
            import_only(scene)
        self.assertIn("/World/Weather/Precipitation/Snow: strata:precipitation:kind 'hail' "
                      "is not one of dust, rain, snow", str(e.exception))

    def test_an_instancer_under_a_typeless_prim_is_one_clear_error(self):
        folder = os.path.join(_tmp(), "typeless")
        scene = build_stage(folder, leaves={1: LEAVES[1]})
        _retype(folder, "/World/Weather/Precipitation", type_name="")
        with self.assertRaises(sp.StrataError) as e:
            import_only(scene)
        self.assertIn("PointInstancer /World/Weather/Precipitation/Leaves imported without its "
                      "prototypes; its ancestor /World/Weather/Precipitation has no type",
                      str(e.exception))

    def test_trap_an_instancer_under_a_typeless_prim_instances_nothing(self):
        folder = os.path.join(_tmp(), "typeless-raw")
        scene = build_stage(folder, leaves={1: LEAVES[1]})
        _retype(folder, "/World/Weather/Precipitation", type_name="")
        ctx = import_only(scene, "fix_instancer_prototypes")
        obj = sp._objects_of(ctx, "/World/Weather/Precipitation/Leaves", {"POINTCLOUD"})[0]
        self.assertEqual([n.inputs["Collection"].default_value
                          for n in sp._collection_info_nodes(obj)], [None])


def point_spread(diff, centre, half_rows=10, half_cols=25):
    """(mean column, x variance, y variance), in pixels and pixels^2, of |difference| in a
    window around where `centre` projects: where one point's change lies and how far it
    spreads."""
    row, col = (int(round(v)) for v in pixel_of(centre))
    window = diff[row - half_rows:row + half_rows + 1, col - half_cols:col + half_cols + 1]
    out = []
    for axis, lo in ((0, col - half_cols), (1, row - half_rows)):
        weight = window.sum(axis=axis)
        at = np.arange(len(weight)) + lo + 0.5
        mean = (weight * at).sum() / weight.sum()
        out.append((float(mean), float((weight * (at - mean) ** 2).sum() / weight.sum())))
    return out[0][0], out[0][1], out[1][1]


class PrecipitationBlurTest(unittest.TestCase):
    """Cycles blurs the precipitation point clouds from their `velocity` attribute over a
    half-frame shutter centred on the frame: a drop's streak is speed x 0.5 / fps long (the
    weather stage's assumption); a drop at rest stays round."""

    def test_a_moving_drop_streaks_along_its_velocity_and_a_still_one_does_not(self):
        plain, _ = render("plain", boxes=BOXES)
        pts, report = render("points", frame=2, boxes=BOXES, points=POINTS, leaves=LEAVES)
        diff = np.abs(pts - plain).mean(axis=-1)
        fps = report["settings"]["fps"]
        self.assertEqual(fps, 24.0)
        expected = STREAK_SPEED * 0.5 / fps * (LENS_MM / SENSOR_MM * W) / POINT_DISTANCE
        mean_x, moving_x, moving_y = point_spread(diff, MOVING_DROP)
        _, still_x, still_y = point_spread(diff, STILL_DROP)
        # A drop swept over L pixels is the still drop convolved with a box L wide: its x
        # variance grows by L^2 / 12 (the two drops differ only in their velocity).
        length = math.sqrt(12.0 * max(moving_x - still_x, 0.0))
        self.assertAlmostEqual(length, expected, delta=0.25 * expected,
                               msg="streak %.1f px, %.1f px expected" % (length, expected))
        self.assertGreater(moving_x, 5.0 * moving_y, "the moving drop is not a streak")
        self.assertLess(still_x, 2.0 * still_y, "the drop at rest was smeared")
        # Sideways motion leaves the drop's height alone; the shutter is centred on the frame.
        self.assertLess(abs(math.sqrt(moving_y) - math.sqrt(still_y)), 1.0,
                        (moving_y, still_y))
        self.assertAlmostEqual(mean_x, pixel_of(MOVING_DROP)[1], delta=0.1 * expected)

    def _stage(self, name):
        """A still: the two drops (one time sample), boxes and a leaf."""
        return build_stage(os.path.join(_tmp(), name), boxes=BOXES,
                           points={"rain": {1: STREAK_DROPS}}, leaves={1: LEAVES[1]})

    def test_motion_blur_is_on_for_precipitation_only_with_velocities_in_m_per_s(self):
        ctx = import_only(self._stage("blur-import"))
        scene = ctx["scene"]
        r = scene.render
        self.assertEqual((r.use_motion_blur, r.motion_blur_shutter, r.motion_blur_position),
                         (True, 0.5, "CENTER"))
        rain = ctx["fixed"]["fix_precipitation"]["/World/Weather/Precipitation/Rain"]
        velocity = rain.data.attributes[sp.VELOCITY_ATTR]
        self.assertEqual((velocity.data_type, velocity.domain), ("FLOAT_VECTOR", "POINT"))
        self.assertEqual([tuple(v.vector) for v in velocity.data],
                         [(STREAK_SPEED, 0.0, 0.0), (0.0, 0.0, 0.0)])
        blurred = sorted(o.name for o in bpy.data.objects if o.cycles.use_motion_blur)
        self.assertEqual(blurred, [rain.name])          # not the camera, boxes or leaves
        self.assertTrue(rain.cycles.use_deform_motion)
        ctx = import_only(build_stage(os.path.join(_tmp(), "blur-none"), boxes=BOXES))
        self.assertFalse(ctx["scene"].render.use_motion_blur)

    def test_trap_importer_copies_velocities_but_leaves_motion_blur_off(self):
        ctx = import_only(self._stage("blur-raw"), "fix_precipitation")
        self.assertFalse(ctx["scene"].render.use_motion_blur)
        rain = sp._objects_of(ctx, "/World/Weather/Precipitation/Rain", {"POINTCLOUD"})[0]
        self.assertEqual([tuple(v.vector) for v in rain.data.attributes["velocity"].data],
                         [(STREAK_SPEED, 0.0, 0.0), (0.0, 0.0, 0.0)])

    def test_points_without_velocities_get_a_warning(self):
        from pxr import Usd
        folder = os.path.join(_tmp(), "blur-no-velocities")
        scene = self._stage("blur-no-velocities")
        stage = Usd.Stage.Open(os.path.join(folder, "layers", "weather.usda"))
        stage.GetPrimAtPath("/World/Weather/Precipitation/Rain").GetAttribute(
            "velocities").Clear()
        stage.GetRootLayer().Save()
        err = io.StringIO()
        with contextlib.redirect_stderr(err):
            ctx = import_only(scene)
        self.assertIn("render: warning: /World/Weather/Precipitation/Rain has no velocities",
                      err.getvalue())
        self.assertTrue(ctx["scene"].render.use_motion_blur)


def _retype(folder, path, type_name=None, kind=None):
    """Edits the weather layer: the prim's type name, or its precipitation kind."""
    from pxr import Usd
    stage = Usd.Stage.Open(os.path.join(folder, "layers", "weather.usda"))
    prim = stage.GetPrimAtPath(path)
    if type_name is not None:
        prim.SetTypeName(type_name)
    if kind is not None:
        prim.GetAttribute("strata:precipitation:kind").Set(kind)
    stage.GetRootLayer().Save()


# A grey box on grey ground seen from above: its top and the ground look up, its side does not.
SLAB = ((1.5, 5.0, 0.5), 0.5)
SLAB_PITCH = -30.0


class SurfaceWeatherTest(unittest.TestCase):
    """Wet and snowy surfaces (strata_surface_weather), on a grey ground and box."""

    def _render(self, name, **surfaces):
        return render(name, pitch=SLAB_PITCH, boxes=[SLAB], grey_ground=True,
                      surfaces=surfaces or None)

    def _faces(self, img):
        """Median luminance of the ground (the lowest fifth), the box's top and its -x side."""
        lum = luminance(img)
        (x, y, z), half = SLAB
        at = lambda p: float(np.median(lum[disc_mask(p, 1.5, pitch=SLAB_PITCH)]))
        return (float(np.median(lum[int(0.8 * H):, :])), at((x, y, z + half)),
                at((x - half, y - 0.3 * half, z)))

    def test_rain_darkens_the_ground_by_a_fifth_to_two_fifths_and_walls_less(self):
        dry, dry_report = self._render("dry")
        wet, report = self._render("wet", wetness=0.8, snowCover=0.0)
        (g0, _, w0), (g1, _, w1) = self._faces(dry), self._faces(wet)
        darker = 1.0 - g1 / g0
        self.assertGreater(darker, 0.2, (g0, g1))
        self.assertLess(darker, 0.4, (g0, g1))
        self.assertLess(1.0 - w1 / w0, 0.6 * darker, "walls hold less water: %s" % ((w0, w1),))
        self.assertAlmostEqual(report["surfaces"]["wetness"], 0.8, places=6)
        self.assertEqual(report["surfaces"]["snowCover"], 0.0)
        self.assertAlmostEqual(report["exposure"]["film_exposure"],
                               dry_report["exposure"]["film_exposure"], places=6)

    def test_snow_whitens_upward_faces_more_than_walls(self):
        dry, _ = self._render("dry")
        snowy, _ = self._render("snowy", snowCover=1.0)
        (g0, t0, w0), (g1, t1, w1) = self._faces(dry), self._faces(snowy)
        self.assertGreater(g1 / g0, 1.25, (g0, g1))
        self.assertGreater(t1 / t0, 1.25, (t0, t1))
        # The side brightens only by what the white ground sends it.
        self.assertLess(w1 / w0 - 1.0, 0.7 * (t1 / t0 - 1.0), ((w0, w1), (t0, t1)))

    def test_zero_amounts_leave_the_materials_alone(self):
        dry, _ = self._render("dry")
        none, report = self._render("none", wetness=0.0, snowCover=0.0)
        self.assertLessEqual(np.abs(dry - none).max(), 1.0 / 255.0)
        self.assertEqual(report["surfaces"], {"wetness": 0.0, "snowCover": 0.0})


class NoWeatherTest(unittest.TestCase):
    def test_a_stage_without_weather_imports_as_before(self):
        scene = build_stage(os.path.join(_tmp(), "no-weather"), boxes=BOXES)
        ctx = import_only(scene)
        self.assertEqual((ctx["info"]["volumes"], ctx["info"]["fog"],
                          ctx["info"]["precipitation"]), ({}, None, {}))
        self.assertEqual((ctx["fixed"]["fix_clouds"], ctx["fixed"]["fix_fog"],
                          ctx["fixed"]["fix_precipitation"]), ({}, None, {}))
        with_weather_fixes = snapshot(ctx["scene"])
        ctx = import_only(scene, "fix_clouds", "fix_fog", "fix_precipitation",
                          "fix_instancer_prototypes")
        self.assertEqual(snapshot(ctx["scene"]), with_weather_fixes)


if __name__ == "__main__":
    unittest.main()
