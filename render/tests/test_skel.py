"""Skeletons and hair (strata_skel): the importer traps, each with a test of the fix and one
pinning what bpy 5.0.1 does without it. The stage is crates/render/tests/skel_stage.py's,
authored by usd-core in .venv; the pose itself is checked against UsdSkel.BakeSkinning by
crates/render/tests/skel.rs."""

import os
import shutil
import subprocess
import sys
import tempfile
import unittest

from _util import REPO, sp

import bpy

STAGE_SCRIPT = os.path.join(REPO, "crates", "render", "tests", "skel_stage.py")
USD_PYTHON = os.path.join(REPO, ".venv", "bin", "python")
_DIR = {}


def stage(variant="scene"):
    """The test stage (authored once per module); "repeated" has joints root/j1 and
    root/j1/j1, whose last elements repeat."""
    if "tmp" not in _DIR:
        _DIR["tmp"] = tempfile.mkdtemp(prefix="strata-skel-test-")
        subprocess.run([USD_PYTHON, STAGE_SCRIPT, _DIR["tmp"], "4"], check=True,
                       capture_output=True, timeout=120)
    scene = os.path.join(_DIR["tmp"], "scene.usda")
    if variant == "scene":
        return scene
    repeated = os.path.join(_DIR["tmp"], "repeated.usda")
    with open(scene) as f:
        text = f.read()
    with open(repeated, "w") as f:
        f.write(text.replace('"root/j1/j2"', '"root/j1/j1"'))
    return repeated


def tearDownModule():
    if "tmp" in _DIR:
        shutil.rmtree(_DIR["tmp"], ignore_errors=True)


def hair_color(obj):
    nodes = [n for n in obj.data.materials[0].node_tree.nodes
             if n.bl_idname == "ShaderNodeBsdfHairPrincipled"]
    return tuple(nodes[0].inputs["Color"].default_value)[:3]


def evaluated_points(obj, frame):
    bpy.context.scene.frame_set(frame)
    ev = obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
    return [tuple(ev.matrix_world @ p.position) for p in ev.data.points]


class SkeletonTraps(unittest.TestCase):
    def test_repeated_joint_names_raise_naming_the_joints(self):
        with self.assertRaises(sp.StrataError) as e:
            sp.import_stage(stage("repeated"))
        self.assertIn("root/j1, root/j1/j1", str(e.exception))

    def test_importer_merges_joints_whose_last_names_repeat(self):
        sp.import_stage(stage("repeated"), fixes={"-fix_skeletons"})
        tube = bpy.data.objects["Tube"]
        self.assertEqual([g.name for g in tube.vertex_groups], ["root", "j1"])

    def test_skinned_mesh_keeps_its_subsets_materials(self):
        sp.import_stage(stage())
        tube = bpy.data.objects["Tube"]
        self.assertEqual([s.material.name for s in tube.material_slots], ["Red", "Blue"])
        self.assertEqual([m.type for m in tube.modifiers], ["ARMATURE"])


class CurveTraps(unittest.TestCase):
    def test_curves_get_a_hair_material_of_their_binding(self):
        ctx = sp.import_stage(stage())
        for path, rgb in (("/World/Fur", (0.9, 0.75, 0.2)),
                          ("/World/Creature/Fur", (0.2, 0.8, 0.3))):
            obj = bpy.data.objects[ctx["fixed"]["fix_curves"][path]["object"]]
            for got, want in zip(hair_color(obj), rgb):
                self.assertAlmostEqual(got, want, places=5)

    def test_display_color_colours_the_hair(self):
        from pxr import Sdf   # Blender's bundled USD (strata_pipeline put it on sys.path)
        scene = stage()
        variant = os.path.join(os.path.dirname(scene), "display-color.usda")
        layer = Sdf.Layer.CreateNew(variant)
        layer.TransferContent(Sdf.Layer.FindOrOpen(scene))
        attr = Sdf.AttributeSpec(layer.GetPrimAtPath("/World/Fur"), "primvars:displayColor",
                                 Sdf.ValueTypeNames.Color3fArray)
        attr.default = [(1.0, 0.0, 0.0)]
        attr.SetInfo("interpolation", "constant")
        layer.Save()
        ctx = sp.import_stage(variant)
        obj = bpy.data.objects[ctx["fixed"]["fix_curves"]["/World/Fur"]["object"]]
        hair = [n for n in obj.data.materials[0].node_tree.nodes
                if n.bl_idname == "ShaderNodeBsdfHairPrincipled"][0]
        source = hair.inputs["Color"].links[0].from_node
        self.assertEqual((source.bl_idname, source.attribute_name),
                         ("ShaderNodeAttribute", "displayColor"))
        self.assertIn("displayColor", obj.data.attributes)

    def test_importer_drops_the_curves_material_binding(self):
        ctx = sp.import_stage(stage(), fixes={"-fix_curves"})
        for path in ("/World/Fur", "/World/Creature/Fur"):
            obj = sp._objects_of(ctx, path, {"CURVES"})[0]
            self.assertEqual(len(obj.data.materials), 0, path)
        self.assertNotIn("Fur", bpy.data.materials)

    def test_importer_leaves_skinned_curves_at_rest(self):
        ctx = sp.import_stage(stage(), fixes={"-fix_curves"})
        fur = sp._objects_of(ctx, "/World/Creature/Fur", {"CURVES"})[0]
        self.assertIn("skel:jointIndices", fur.data.attributes)
        self.assertEqual(evaluated_points(fur, 1), evaluated_points(fur, 4))

    def test_skinned_curves_follow_the_skeleton(self):
        ctx = sp.import_stage(stage())
        fur = sp._objects_of(ctx, "/World/Creature/Fur", {"CURVES"})[0]
        a, b = evaluated_points(fur, 1), evaluated_points(fur, 4)
        moved = max(sum((x - y) ** 2 for x, y in zip(p, q)) ** 0.5 for p, q in zip(a, b))
        self.assertGreater(moved, 0.1)


class PoseTool(unittest.TestCase):
    def test_bad_input_is_one_line_and_no_output(self):
        out = os.path.join(tempfile.mkdtemp(prefix="strata-pose-test-"), "pose.json")
        try:
            for args, what in (([stage(), "--frames", "two"], "bad arguments"),
                               ([os.path.join(_DIR["tmp"], "missing.usda"), "--frames", "2"],
                                "scene file not found")):
                r = subprocess.run([sys.executable, os.path.join(REPO, "render", "strata_pose.py")]
                                   + args + ["--out", out], capture_output=True, text=True,
                                   timeout=120)
                self.assertEqual(r.returncode, 1, r.stderr)
                errors = [l for l in r.stderr.splitlines() if l.startswith("pose: error:")]
                self.assertEqual(len(errors), 1, r.stderr)
                self.assertIn(what, errors[0])
                self.assertFalse(os.path.exists(out))
        finally:
            shutil.rmtree(os.path.dirname(out), ignore_errors=True)


if __name__ == "__main__":
    unittest.main()
