"""What Blender poses: import a stage as strata_render.py does (strata_pipeline.import_stage)
and dump each mesh's and curve's evaluated, world-space positions at the frames asked for.

    .venv-blender/bin/python render/strata_pose.py SCENE_USDA --frames 2,4.5 --out POSE.json
        [--prim /World/Creature/Tube ...]

POSE.json: {"frames": [2, 4.5], "prims": {"<prim path>": {"object", "type" ("mesh" |
"curves"); a mesh's "armature" (the armature object deforming it, or null), "materials"
(slot names), "vertex_groups", "faces_per_material" (faces per slot index); curves' "curves"
and "modifiers"; "points": {"<frame>": [[x, y, z], ...]}}}}: world positions in metres, in
the USD points' order, from the evaluated depsgraph (armature modifier, curve skinning and
action applied) at each frame; a fractional frame is a subframe, as motion blur samples it.
Without --prim every imported mesh and curves prim is dumped. A failure is one
`pose: error: <what>` line on stderr and exit status 1, and no POSE.json.
"""

import argparse
import json
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
if HERE not in sys.path:
    sys.path.insert(0, HERE)


def fail(message):
    print("pose: error: %s" % message, file=sys.stderr, flush=True)
    sys.exit(1)


def _frames(text):
    try:
        frames = [float(f) for f in text.split(",") if f.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError("expected frames like 2,4 or 2.5, got %r" % text)
    if not frames:
        raise argparse.ArgumentTypeError("expected at least one frame, got %r" % text)
    return frames


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        fail("bad arguments: %s" % message)


def frame_key(frame):
    """POSE.json's name for a frame: 2 -> "2", 2.5 -> "2.5"."""
    return "%g" % frame


def summary(obj):
    """How the importer built one object: for a mesh its deforming armature, materials and
    vertex groups; for curves their modifiers."""
    if obj.type == "CURVES":
        return {"object": obj.name, "type": "curves", "curves": len(obj.data.curves),
                "modifiers": [m.name for m in obj.modifiers], "points": {}}
    armatures = [m.object.name for m in obj.modifiers if m.type == "ARMATURE" and m.object]
    counts = [0] * max(1, len(obj.material_slots))
    for poly in obj.data.polygons:
        if poly.material_index < len(counts):
            counts[poly.material_index] += 1
    return {"object": obj.name, "type": "mesh", "armature": armatures[0] if armatures else None,
            "materials": [s.material.name if s.material else None for s in obj.material_slots],
            "vertex_groups": [g.name for g in obj.vertex_groups],
            "faces_per_material": counts, "points": {}}


def world_points(obj, depsgraph):
    """The evaluated mesh's vertices or curves' points in world space, as lists."""
    ev = obj.evaluated_get(depsgraph)
    m = ev.matrix_world
    if obj.type == "CURVES":
        return [list(m @ p.position) for p in ev.data.points]
    mesh = ev.to_mesh()
    try:
        return [list(m @ v.co) for v in mesh.vertices]
    finally:
        ev.to_mesh_clear()


def pose(scene_path, frames, prims=()):
    """{prim path: summary with points per frame} for the stage's meshes and curves (or
    `prims`)."""
    import strata_pipeline as sp
    import bpy
    ctx = sp.import_stage(scene_path)
    found = {}
    for path in list(prims) or sorted(ctx["prim_map"]):
        objs = sp._objects_of(ctx, path, {"MESH", "CURVES"})
        if not objs:
            if prims:
                raise sp.StrataError("%s did not import as a mesh or curves" % path)
            continue
        # Merged parent xforms map the parent and the child prim to one object: the deepest
        # (sorted last) names it.
        found = {p: o for p, o in found.items() if o != objs[0]}
        found[path] = objs[0]
    dumped = {path: summary(obj) for path, obj in found.items()}
    scene = ctx["scene"]
    for f in frames:
        whole = math.floor(f)
        scene.frame_set(int(whole), subframe=f - whole)
        dg = bpy.context.evaluated_depsgraph_get()
        for path, obj in found.items():
            dumped[path]["points"][frame_key(f)] = world_points(obj, dg)
    return {"frames": frames, "prims": dumped}


def main(argv):
    p = _Parser(prog="strata_pose.py", description=__doc__.split("\n")[0])
    p.add_argument("scene")
    p.add_argument("--frames", type=_frames, required=True)
    p.add_argument("--out", required=True)
    p.add_argument("--prim", action="append", default=[])
    a = p.parse_args(argv)
    import strata_pipeline as sp
    try:
        result = pose(a.scene, a.frames, a.prim)
    except sp.StrataError as e:
        fail(e)
    tmp = os.path.join(os.path.dirname(os.path.abspath(a.out)),
                       ".%s.partial" % os.path.basename(a.out))
    try:
        with open(tmp, "w") as f:
            json.dump(result, f)
        os.replace(tmp, a.out)
    except OSError as e:
        fail("writing %s: %s" % (a.out, e.strerror))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
