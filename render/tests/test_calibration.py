"""Calibration: a hand-written stage with known numbers, imported through strata_pipeline.

Every importer trap has a test asserting the fixed value (it fails if the fix is removed) and a
test pinning what bpy 5.0.1's importer does without the fix (it fails when Blender changes, so
the compensation can be revisited).
"""

import math
import os
import tempfile
import unittest

from _util import sp

import bpy
import strata_sky
from mathutils import Euler, Matrix

TOL = 1e-4

STAGE = """#usda 1.0
(
    defaultPrim = "World"
    upAxis = "Z"
    metersPerUnit = 1
    framesPerSecond = 30
    timeCodesPerSecond = 30
    startTimeCode = 5
    endTimeCode = 20
    renderSettingsPrimPath = "/Render/Settings"
)

def Xform "World"
{
    def Mesh "Plane"
    {
        int[] faceVertexCounts = [4]
        int[] faceVertexIndices = [0, 1, 2, 3]
        point3f[] points = [(-10, -10, 0), (10, -10, 0), (10, 10, 0), (-10, 10, 0)]
        float3[] extent = [(-10, -10, 0), (10, 10, 0)]
    }

    def Sphere "Ball"
    {
        double radius = 1
        double3 xformOp:translate = (0, 0, 1)
        uniform token[] xformOpOrder = ["xformOp:translate"]
    }

    def Xform "Lights"
    {
        def DistantLight "Sun"
        {
            float inputs:intensity = 3
            float inputs:angle = 0.53
            float3 xformOp:rotateXYZ = (30, 0, 60)
            uniform token[] xformOpOrder = ["xformOp:rotateXYZ"]
        }

        def SphereLight "Bulb"
        {
            float inputs:intensity = 10
            float inputs:radius = 0.25
            double3 xformOp:translate = (2, -1, 3)
            uniform token[] xformOpOrder = ["xformOp:translate"]
        }

        def SphereLight "Torch" (
            prepend apiSchemas = ["ShapingAPI"]
        )
        {
            float inputs:intensity = 40
            float inputs:radius = 0.02
            float inputs:shaping:cone:angle = 22
            float inputs:shaping:cone:softness = 0.35
            double3 xformOp:translate = (0, 0, 4)
            uniform token[] xformOpOrder = ["xformOp:translate"]
        }

        def DomeLight "Fill"
        {
            color3f inputs:color = (0.5, 0.6, 0.7)
            float inputs:intensity = 1
        }
    }

    def Scope "Cameras"
    {
        def Camera "Side"
        {
            float focalLength = 0.5
            float horizontalAperture = 0.36
            float verticalAperture = 0.24
        }

        def Camera "Cam"
        {
            float focalLength = 0.35
            float horizontalAperture = 0.36
            float verticalAperture = 0.24
            float2 clippingRange = (0.05, 800)
            double3 xformOp:translate = (1, -8, 2)
            float3 xformOp:rotateXYZ = (80, 0, 10)
            uniform token[] xformOpOrder = ["xformOp:translate", "xformOp:rotateXYZ"]
        }
    }
}

def Scope "Render"
{
    def RenderSettings "Settings"
    {
        rel camera = </World/Cameras/Cam>
        uniform int2 resolution = (96, 64)
        uniform float pixelAspectRatio = 1
    }
}
"""

SKY_STAGE = """#usda 1.0
(
    defaultPrim = "World"
    upAxis = "Z"
    metersPerUnit = 1
)

def Xform "World"
{
    def Mesh "Plane"
    {
        int[] faceVertexCounts = [4]
        int[] faceVertexIndices = [0, 1, 2, 3]
        point3f[] points = [(-10, -10, 0), (10, -10, 0), (10, 10, 0), (-10, 10, 0)]
    }

    def Camera "Cam"
    {
        float focalLength = 0.35
        float horizontalAperture = 0.36
        float verticalAperture = 0.24
        double3 xformOp:translate = (0, 0, 2)
        float3 xformOp:rotateXYZ = (80, 0, 0)
        uniform token[] xformOpOrder = ["xformOp:translate", "xformOp:rotateXYZ"]
    }

    def DistantLight "Sun"
    {
        float inputs:intensity = 3
        float inputs:angle = 0.53
        float3 xformOp:rotateXYZ = (%(rx)r, 0, %(rz)r)
        uniform token[] xformOpOrder = ["xformOp:rotateXYZ"]
    }

    def DomeLight "Sky" (
        prepend apiSchemas = ["StrataSkyAPI"]
    )
    {
        float inputs:intensity = 1
        uniform token strata:sky:model = "%(model)s"
        float strata:sky:sunElevation = %(elev)r
        float strata:sky:sunAzimuth = %(az)r
        float strata:sky:sunAngularDiameter = 0.53
        float strata:sky:altitude = 250
        float strata:sky:airDensity = 1.5
        float strata:sky:dustDensity = 0.5
        float strata:sky:ozoneDensity = 2
        bool strata:sky:sunDisc = 1
        rel strata:sky:sun = </World/Sun>
    }
}
"""


def sky_stage(elev, az, model="multipleScattering"):
    """A DistantLight whose +Z points at (elev, az), and a StrataSkyAPI sky that agrees:
    rotateXYZ (90 - elev, 0, az + 90) tilts +Z from the zenith toward -Y, then turns it."""
    return SKY_STAGE % {"rx": 90.0 - elev, "rz": az + 90.0, "elev": elev, "az": az,
                        "model": model}


class _Stage(unittest.TestCase):
    text = STAGE

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory(prefix="strata-cal-")
        cls.path = os.path.join(cls.tmp.name, "cal.usda")
        with open(cls.path, "w") as f:
            f.write(cls.text)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def load(self, *skip):
        return sp.import_stage(self.path, fixes=["-" + s for s in skip])

    def obj(self, name):
        return bpy.data.objects[name]


class CameraTest(_Stage):
    def test_scene_camera_is_the_render_settings_camera(self):
        self.load()
        self.assertEqual(bpy.context.scene.camera, self.obj("Cam"))

    def test_trap_importer_sets_no_scene_camera(self):
        self.load("fix_scene_camera")
        self.assertIsNone(bpy.context.scene.camera)

    def test_lens_sensor_fit_clipping(self):
        self.load()
        cam = bpy.context.scene.camera.data
        self.assertAlmostEqual(cam.lens, 35.0, delta=TOL)
        self.assertAlmostEqual(cam.sensor_width, 36.0, delta=TOL)
        self.assertAlmostEqual(cam.sensor_height, 24.0, delta=TOL)
        self.assertEqual(cam.sensor_fit, "HORIZONTAL")
        self.assertAlmostEqual(cam.clip_start, 0.05, delta=TOL)
        self.assertAlmostEqual(cam.clip_end, 800.0, delta=TOL)
        self.assertEqual(cam.type, "PERSP")

    def test_world_matrix(self):
        self.load()
        want = Matrix.Translation((1, -8, 2)) @ \
            Euler([math.radians(a) for a in (80, 0, 10)], "XYZ").to_matrix().to_4x4()
        got = bpy.context.scene.camera.matrix_world
        for i in range(4):
            for j in range(4):
                self.assertAlmostEqual(got[i][j], want[i][j], delta=TOL, msg="(%d, %d)" % (i, j))

    def test_resolution_from_render_settings(self):
        self.load()
        r = bpy.context.scene.render
        self.assertEqual((r.resolution_x, r.resolution_y, r.resolution_percentage), (96, 64, 100))

    def test_trap_importer_ignores_resolution(self):
        self.load("fix_resolution")
        r = bpy.context.scene.render
        self.assertEqual((r.resolution_x, r.resolution_y), (1920, 1080))

    def test_cli_resolution_wins(self):
        sp.import_stage(self.path, resolution=(40, 30))
        r = bpy.context.scene.render
        self.assertEqual((r.resolution_x, r.resolution_y), (40, 30))


class TimeTest(_Stage):
    def test_fps_and_frame_range(self):
        self.load()
        sc = bpy.context.scene
        self.assertAlmostEqual(sc.render.fps / sc.render.fps_base, 30.0, delta=TOL)
        self.assertEqual((sc.frame_start, sc.frame_end), (5, 20))

    def test_trap_importer_leaves_fps_at_24(self):
        self.load("fix_fps_and_frames")
        sc = bpy.context.scene
        self.assertEqual(sc.render.fps / sc.render.fps_base, 24.0)
        self.assertEqual((sc.frame_start, sc.frame_end), (5, 20))  # the range it does set


class LightTest(_Stage):
    def test_sun_strength_and_angle_mean_the_stage(self):
        self.load()
        sun = self.obj("Sun").data
        self.assertEqual(sun.type, "SUN")
        self.assertAlmostEqual(sun.energy, 3.0, delta=TOL)              # W/m2 = intensity
        self.assertAlmostEqual(sun.angle, math.radians(0.53), delta=TOL)  # diameter = angle
        self.assertTrue(sun.normalize)

    def test_trap_importer_sun_is_4x_intensity_2x_angle_unnormalized(self):
        self.load("fix_lights")
        sun = self.obj("Sun").data
        self.assertAlmostEqual(sun.energy / 3.0, sp.IMPORTER_SUN_STRENGTH_PER_INTENSITY,
                               delta=TOL)
        self.assertAlmostEqual(sun.angle / math.radians(0.53), sp.IMPORTER_SUN_ANGLE_PER_ANGLE,
                               delta=TOL)
        self.assertFalse(sun.normalize)

    def test_sun_direction(self):
        self.load()
        want = Euler([math.radians(a) for a in (30, 0, 60)], "XYZ").to_matrix()
        got = self.obj("Sun").matrix_world.to_3x3()
        for i in range(3):
            for j in range(3):
                self.assertAlmostEqual(got[i][j], want[i][j], delta=TOL)

    def test_sphere_light_power_means_the_stage(self):
        """Convention (UsdLux, normalize off): intensity is the surface radiance L, so the
        power is L x pi x 4 pi r^2 watts, which is what Blender's watts mean with its
        normalize on."""
        self.load()
        bulb = self.obj("Bulb").data
        self.assertEqual(bulb.type, "POINT")
        self.assertAlmostEqual(bulb.energy, 10.0 * math.pi * 4.0 * math.pi * 0.25 ** 2,
                               delta=TOL)
        self.assertAlmostEqual(bulb.shadow_soft_size, 0.25, delta=TOL)
        self.assertTrue(bulb.normalize)

    def test_trap_importer_sphere_light_is_pi_x_intensity_whatever_its_size(self):
        self.load("fix_lights")
        bulb = self.obj("Bulb").data
        self.assertAlmostEqual(bulb.energy, sp.IMPORTER_LOCAL_WATTS_PER_INTENSITY * 10.0,
                               delta=TOL)
        self.assertFalse(bulb.normalize)

    def test_a_shaped_sphere_light_is_a_spot_with_its_cone(self):
        """A SphereLight with a ShapingAPI cone (the camera's flashlight): the importer makes a
        spot of twice the cone's half-angle with its softness as the blend (measured); its
        power is the whole sphere's, as for any sphere light."""
        self.load()
        torch = self.obj("Torch").data
        self.assertEqual(torch.type, "SPOT")
        self.assertAlmostEqual(torch.spot_size, math.radians(44.0), delta=1e-5)
        self.assertAlmostEqual(torch.spot_blend, 0.35, delta=1e-5)
        self.assertAlmostEqual(torch.energy, 40.0 * math.pi * 4.0 * math.pi * 0.02 ** 2, delta=TOL)

    def test_light_energy_conventions(self):
        k = {"intensity": 2.0, "exposure": 1.0, "normalize": False}
        self.assertAlmostEqual(sp.light_energy(dict(k, type="DistantLight")), 4.0)
        self.assertAlmostEqual(sp.light_energy(dict(k, type="RectLight", width=2.0,
                                                    height=0.5)), 4.0 * math.pi)
        self.assertAlmostEqual(sp.light_energy(dict(k, type="DiskLight", radius=1.0)),
                               4.0 * math.pi * math.pi)
        self.assertAlmostEqual(sp.light_energy(dict(k, type="SphereLight", radius=3.0,
                                                    normalize=True)), 4.0 * math.pi)


class WorldTest(_Stage):
    def test_dome_light_becomes_the_world(self):
        self.load()
        world = bpy.context.scene.world
        self.assertIsNotNone(world)
        bg = [n for n in world.node_tree.nodes if n.bl_idname == "ShaderNodeBackground"]
        self.assertEqual(len(bg), 1)
        self.assertEqual([round(c, 4) for c in bg[0].inputs["Color"].default_value[:3]],
                         [0.5, 0.6, 0.7])

    def test_trap_without_a_world_the_importer_drops_the_dome_light(self):
        self.load("fix_world_before_import")
        self.assertIsNone(bpy.context.scene.world)


class SkyTest(unittest.TestCase):
    """StrataSkyAPI -> ShaderNodeTexSky whose sun is where the DistantLight points."""

    def import_sky(self, elev, az, model="multipleScattering"):
        self.tmp = tempfile.TemporaryDirectory(prefix="strata-sky-")
        self.addCleanup(self.tmp.cleanup)
        path = os.path.join(self.tmp.name, "sky.usda")
        with open(path, "w") as f:
            f.write(sky_stage(elev, az, model))
        return sp.import_stage(path)

    def sky_nodes(self):
        return [n for n in bpy.context.scene.world.node_tree.nodes
                if n.bl_idname == "ShaderNodeTexSky"]

    def test_sky_settings(self):
        ctx = self.import_sky(30.0, 200.0, "singleScattering")
        nodes = self.sky_nodes()
        self.assertEqual(len(nodes), 2)   # lit rays: no disc; camera rays: disc
        self.assertEqual(sorted(n.sun_disc for n in nodes), [False, True])
        for n in nodes:
            self.assertEqual(n.sky_type, "SINGLE_SCATTERING")
            self.assertAlmostEqual(n.sun_elevation, math.radians(30.0), delta=TOL)
            self.assertAlmostEqual(n.sun_size, math.radians(0.53), delta=TOL)
            self.assertAlmostEqual(n.altitude, 250.0, delta=TOL)
            self.assertAlmostEqual(n.air_density, 1.5, delta=TOL)
            self.assertAlmostEqual(n.aerosol_density, 0.5, delta=TOL)
            self.assertAlmostEqual(n.ozone_density, 2.0, delta=TOL)
        # The dome light left no light object behind.
        self.assertNotIn("Sky", [o.name for o in bpy.context.scene.objects if o.type == "LIGHT"])
        self.assertGreater(ctx["sky_scale"], 0.0)
        self.assertLess(ctx["sky_scale"], 1.0)   # Blender's sky sun is far above 3 W/m2

    def test_sky_sun_coincides_with_the_sun_lamp(self):
        for elev, az in ((40.0, 113.0), (12.0, 250.0)):
            self.import_sky(elev, az)
            lamp = bpy.data.objects["Sun"].matrix_world.to_3x3().col[2].normalized()
            for n in self.sky_nodes():
                e, r = n.sun_elevation, n.sun_rotation
                # Blender's sky sun direction for (elevation, rotation), measured in 5.0.1.
                sky = (math.cos(e) * math.sin(r), math.cos(e) * math.cos(r), math.sin(e))
                for a, b in zip(sky, lamp):
                    self.assertAlmostEqual(a, b, delta=TOL, msg="elev %g az %g" % (elev, az))

    def test_rotation_convention_by_rendering(self):
        """A narrow camera aimed where the lamp's light comes from sees the sky's disc; aimed
        at the mirrored azimuth (the other convention's sun) it does not."""
        sky = dict(model="multipleScattering", sunElevation=20.0, sunAzimuth=70.0,
                   sunAngularDiameter=0.53, sunIntensity=1.0, sunDisc=True, altitude=0.0,
                   airDensity=1.0, dustDensity=1.0, ozoneDensity=1.0)
        bpy.ops.wm.read_factory_settings(use_empty=True)
        self.assertGreater(sp.sky_disc_irradiance(sky, 16), 1.0)
        # The sky node looks the convention up where it lives, in strata_sky.
        orig = strata_sky.sky_rotation_from_azimuth
        try:
            strata_sky.sky_rotation_from_azimuth = lambda a: math.radians(a - 90.0)
            self.assertEqual(sp.sky_disc_irradiance(sky, 16), 0.0)
        finally:
            strata_sky.sky_rotation_from_azimuth = orig


class IdTest(unittest.TestCase):
    def test_split_join(self):
        for i in (0, 1, -1, 4611683819402035207, -(1 << 63), (1 << 63) - 1, 1 << 31):
            lo, hi = sp.split_id(i)
            self.assertTrue(-(1 << 31) <= lo < 1 << 31 and -(1 << 31) <= hi < 1 << 31)
            self.assertEqual(sp.join_id(lo, hi), i)

    def test_prim_id_is_stable(self):
        self.assertEqual(sp.prim_instance_id("/World/Terrain/Ground"),
                         sp.prim_instance_id("/World/Terrain/Ground"))
        self.assertNotEqual(sp.prim_instance_id("/a"), sp.prim_instance_id("/b"))
        self.assertLess(sp.prim_instance_id("/World"), 1 << 63)


if __name__ == "__main__":
    unittest.main()
