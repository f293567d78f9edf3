"""Water as a medium on the Blender side (render/strata_water.py): the caustic gobo moves the
sun's light into a network of lines without changing its mean, and the medium's nodes give
the coefficients asked for. Small scenes built in bpy, 96x96 pixels, an orthographic camera
looking straight down at a sunlit floor."""

import os
import tempfile
import unittest

from _util import sp  # noqa: F401  (imports bpy with Strata's plugin path)

import bpy
import numpy as np

import strata_water

WATER = {"absorption": (0.35, 0.05, 0.025), "scattering": (0.03, 0.045, 0.05), "anisotropy": 0.8,
         "caustics": 1.0, "causticScale": 0.3, "path": "/World/Terrain/Water"}


def _floor_under_gobo(caustics):
    """Mean and standard deviation of a white floor's red channel lit by a 3 W/m2 sun from
    straight above, under the caustic gobo of contrast `caustics` (None: no gobo)."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    sc = bpy.context.scene
    sc.render.engine = "CYCLES"
    sc.cycles.device = "CPU"
    sc.cycles.samples = 4
    sc.render.resolution_x = sc.render.resolution_y = 96
    sc.world = bpy.data.worlds.new("black")
    sc.world.color = (0.0, 0.0, 0.0)
    floor = bpy.data.meshes.new("floor")
    floor.from_pydata([(-20, -20, 0), (20, -20, 0), (20, 20, 0), (-20, 20, 0)], [], [(0, 1, 2, 3)])
    sc.collection.objects.link(bpy.data.objects.new("floor", floor))
    if caustics is not None:
        gobo = bpy.data.meshes.new("gobo")
        gobo.from_pydata([(-50, -50, 3), (50, -50, 3), (50, 50, 3), (-50, 50, 3)], [], [(0, 1, 2, 3)])
        obj = bpy.data.objects.new("gobo", gobo)
        obj.data.materials.append(strata_water._caustic_material(dict(WATER, caustics=caustics), 1))
        for ray in ("camera", "diffuse", "glossy", "transmission", "volume_scatter"):
            setattr(obj, "visible_" + ray, False)
        sc.collection.objects.link(obj)
    lamp = bpy.data.lights.new("sun", "SUN")
    lamp.energy = 3.0
    lamp.angle = 0.0
    sc.collection.objects.link(bpy.data.objects.new("sun", lamp))
    cam = bpy.data.cameras.new("cam")
    cam.type = "ORTHO"
    cam.ortho_scale = 6.0
    cam_obj = bpy.data.objects.new("cam", cam)
    cam_obj.location = (0.0, 0.0, 1.0)
    sc.collection.objects.link(cam_obj)
    sc.camera = cam_obj
    with tempfile.TemporaryDirectory() as tmp:
        sc.render.filepath = os.path.join(tmp, "floor.exr")
        sc.render.image_settings.file_format = "OPEN_EXR"
        bpy.ops.render.render(write_still=True)
        img = bpy.data.images.load(sc.render.filepath)
        red = np.array(img.pixels[:]).reshape(-1, 4)[:, 0]
        bpy.data.images.remove(img)
    return float(red.mean()), float(red.std())


class CausticGoboTest(unittest.TestCase):
    def test_caustics_move_light_around_without_adding_any(self):
        bare, bare_sd = _floor_under_gobo(None)
        lit, lit_sd = _floor_under_gobo(1.0)
        self.assertGreater(bare, 0.5)
        self.assertLess(bare_sd, 0.02 * bare, "an evenly lit floor without the gobo")
        self.assertAlmostEqual(lit / bare, 1.0, delta=0.15, msg="the pattern keeps the sun's mean")
        self.assertGreater(lit_sd, 0.3 * bare, "a network of bright lines and darker cells")
        # Half the contrast, about half the spread.
        _, half_sd = _floor_under_gobo(0.5)
        self.assertAlmostEqual(half_sd / lit_sd, 0.5, delta=0.15)


class MediumTest(unittest.TestCase):
    def test_the_volume_nodes_give_the_coefficients_asked_for(self):
        mat = strata_water._medium_material(WATER)
        nodes = {n.bl_idname: n for n in mat.node_tree.nodes}
        for kind, idname in (("absorption", "ShaderNodeVolumeAbsorption"),
                             ("scattering", "ShaderNodeVolumeScatter")):
            node = nodes[idname]
            density = node.inputs["Density"].default_value
            color = node.inputs["Color"].default_value[:3]
            # Absorption is density x (1 - colour), scattering density x colour.
            got = [density * (1.0 - c) if kind == "absorption" else density * c for c in color]
            for g, want in zip(got, WATER[kind]):
                self.assertAlmostEqual(g, want, places=6)
        self.assertAlmostEqual(nodes["ShaderNodeVolumeScatter"].inputs["Anisotropy"].default_value, 0.8,
                               places=6)


if __name__ == "__main__":
    unittest.main()
