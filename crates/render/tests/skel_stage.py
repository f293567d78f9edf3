"""Authors the small skinned stage of crates/render/tests/skel.rs with usd-core (.venv) and
bakes its skinning with UsdSkel.BakeSkinning, the reference Blender's pose is held to.

    .venv/bin/python crates/render/tests/skel_stage.py OUT_DIR FRAME [FRAME ...]

Writes OUT_DIR/scene.usda: a 3-joint skeleton bending a tube (smooth weights, a non-identity
geomBindTransform, a SkelRoot moved off the origin, two GeomSubsets with their own materials)
and a rigidly bound eye, skinned fur on the tube (BasisCurves), a SkelAnimation over frames
1..4, a static BasisCurves tuft of hairs, camera and sun; OUT_DIR/nofur/scene.usda, the same
stage with both hairs deactivated (a scene folder of its own, as strata_render::render
wants); and OUT_DIR/baked.json: {"<prim>": {"<frame>": [[x, y, z], ...]}}, each skinned
prim's world-space points at each FRAME, from an in-memory copy of the stage baked by
UsdSkel.BakeSkinning.
"""

import json
import math
import os
import sys

from pxr import Gf, Sdf, Usd, UsdGeom, UsdLux, UsdShade, UsdSkel, Vt

RINGS, SEGMENTS = 24, 16          # 384 tube vertices
RADIUS, LENGTH = 0.12, 1.5
JOINTS = ["root", "root/j1", "root/j1/j2"]
JOINT_Z = [0.0, 0.5, 1.0]         # joints along the tube's axis (skeleton space +Z)
JOINT_TILT = [Gf.Rotation(Gf.Vec3d(0, 1, 0), 90), Gf.Rotation(Gf.Vec3d(1, 1, 0), 35),
              Gf.Rotation(Gf.Vec3d(0, 0, 1), -60)]
FRAMES = [1, 2, 3, 4]
HAIRS, HAIR_POINTS = 300, 4
CAMERA = (3.0, 0.3, 0.9)          # looking down -X; skel.rs projects with the same numbers
SKEL_ROOT = "/World/Creature"
TUBE = SKEL_ROOT + "/Tube"
EYE = SKEL_ROOT + "/Eye"
SKIN_FUR = SKEL_ROOT + "/Fur"
FUR = "/World/Fur"
SKINNED = [TUBE, EYE, SKIN_FUR]
SKIN_HAIRS, HAIR_LENGTH = 200, 0.08


def tube():
    points, counts, indices = [], [], []
    for r in range(RINGS):
        z = LENGTH * r / (RINGS - 1)
        for s in range(SEGMENTS):
            a = 2.0 * math.pi * s / SEGMENTS
            points.append(Gf.Vec3f(RADIUS * math.cos(a), RADIUS * math.sin(a), z))
    for r in range(RINGS - 1):
        for s in range(SEGMENTS):
            a, b = r * SEGMENTS + s, r * SEGMENTS + (s + 1) % SEGMENTS
            counts.append(4)
            indices += [a, b, b + SEGMENTS, a + SEGMENTS]
    return points, counts, indices


def weights(z):
    """Three smooth, positive influences per vertex (element size 3), summing to 1."""
    w = [math.exp(-((z - jz) / 0.35) ** 2) + 1e-3 for jz in JOINT_Z]
    total = sum(w)
    return [x / total for x in w]


def translate(x, y, z):
    return Gf.Matrix4d().SetTranslate(Gf.Vec3d(x, y, z))


def rotate(rotation):
    return Gf.Matrix4d().SetRotate(rotation)


def material(stage, path, rgb):
    mat = UsdShade.Material.Define(stage, path)
    shader = UsdShade.Shader.Define(stage, path + "/Surface")
    shader.CreateIdAttr("UsdPreviewSurface")
    shader.CreateInput("diffuseColor", Sdf.ValueTypeNames.Color3f).Set(Gf.Vec3f(*rgb))
    shader.CreateInput("roughness", Sdf.ValueTypeNames.Float).Set(0.6)
    mat.CreateSurfaceOutput().ConnectToSource(shader.ConnectableAPI(), "surface")
    return mat


def author(path):
    stage = Usd.Stage.CreateNew(path)
    UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.z)
    UsdGeom.SetStageMetersPerUnit(stage, 1.0)
    stage.SetStartTimeCode(FRAMES[0])
    stage.SetEndTimeCode(FRAMES[-1])
    stage.SetTimeCodesPerSecond(24)
    stage.SetFramesPerSecond(24)
    world = UsdGeom.Xform.Define(stage, "/World")
    stage.SetDefaultPrim(world.GetPrim())

    cam = UsdGeom.Camera.Define(stage, "/World/Camera")
    cam.CreateFocalLengthAttr(3.5)          # tenths of a scene unit: 35 mm
    cam.CreateHorizontalApertureAttr(3.6)
    cam.CreateVerticalApertureAttr(2.7)
    cam.CreateClippingRangeAttr(Gf.Vec2f(0.1, 100.0))
    # At CAMERA looking down -X at the tube (a camera looks down its -Z, up its +Y).
    look = Gf.Matrix4d(0, 1, 0, 0, 0, 0, 1, 0, 1, 0, 0, 0, *CAMERA, 1)
    UsdGeom.Xformable(cam).AddTransformOp().Set(look)

    sun = UsdLux.DistantLight.Define(stage, "/World/Sun")
    sun.CreateIntensityAttr(3.0)
    UsdGeom.Xformable(sun).AddRotateXYZOp().Set(Gf.Vec3f(40, 0, 60))
    dome = UsdLux.DomeLight.Define(stage, "/World/Sky")
    dome.CreateIntensityAttr(0.3)

    root = UsdSkel.Root.Define(stage, SKEL_ROOT)
    UsdGeom.Xformable(root).AddTranslateOp().Set(Gf.Vec3d(0.2, 0.3, 0.1))
    skel = UsdSkel.Skeleton.Define(stage, SKEL_ROOT + "/Skel")
    skel.CreateJointsAttr(JOINTS)
    # Joint frames turned off the tube's axis, as a creature's are: rotations in the bind
    # transforms, so rest-local transforms are not plain translations.
    bind = [rotate(JOINT_TILT[i]) * translate(0, 0, z) for i, z in enumerate(JOINT_Z)]
    rest = [bind[0]] + [bind[i] * bind[i - 1].GetInverse() for i in (1, 2)]
    skel.CreateBindTransformsAttr(Vt.Matrix4dArray(bind))
    skel.CreateRestTransformsAttr(Vt.Matrix4dArray(rest))

    anim = UsdSkel.Animation.Define(stage, SKEL_ROOT + "/Skel/Walk")
    anim.CreateJointsAttr(JOINTS)
    tr, rot, sc = (anim.CreateTranslationsAttr(), anim.CreateRotationsAttr(),
                   anim.CreateScalesAttr())
    for k, f in enumerate(FRAMES):
        bend = 12.0 + 14.0 * k                              # degrees at each bending joint
        delta = [Gf.Rotation(Gf.Vec3d(0, 0, 1), 10.0 * k), Gf.Rotation(Gf.Vec3d(0, 1, 0), bend),
                 Gf.Rotation(Gf.Vec3d(1, 0, 0.3), -bend)]
        local = [rotate(d) * m for d, m in zip(delta, rest)]
        local[0] = local[0] * translate(0.05 * k, 0, 0)     # root motion
        tr.Set(Vt.Vec3fArray([Gf.Vec3f(m.ExtractTranslation()) for m in local]), f)
        rot.Set(Vt.QuatfArray([Gf.Quatf(m.ExtractRotationQuat()) for m in local]), f)
        # A non-uniform scale on the last joint at the last frame.
        last = Gf.Vec3h(1, 1.25, 0.8) if f == FRAMES[-1] else Gf.Vec3h(1, 1, 1)
        sc.Set(Vt.Vec3hArray([Gf.Vec3h(1, 1, 1)] * 2 + [last]), f)
    binding = UsdSkel.BindingAPI.Apply(skel.GetPrim())
    binding.CreateAnimationSourceRel().SetTargets([anim.GetPath()])

    points, counts, indices = tube()
    # The tube is authored 0.25 m below its bind position: geomBindTransform lifts it back.
    lowered = [p - Gf.Vec3f(0, 0, 0.25) for p in points]
    mesh = UsdGeom.Mesh.Define(stage, TUBE)
    mesh.CreatePointsAttr(Vt.Vec3fArray(lowered))
    mesh.CreateFaceVertexCountsAttr(counts)
    mesh.CreateFaceVertexIndicesAttr(indices)
    mesh.CreateSubdivisionSchemeAttr(UsdGeom.Tokens.none)
    mesh.CreateExtentAttr(UsdGeom.PointBased.ComputeExtent(Vt.Vec3fArray(lowered)))
    mb = UsdSkel.BindingAPI.Apply(mesh.GetPrim())
    mb.CreateSkeletonRel().SetTargets([skel.GetPath()])
    mb.CreateGeomBindTransformAttr(translate(0, 0, 0.25))
    ji, jw = [], []
    for p in points:
        ji += [0, 1, 2, 0]
        jw += weights(p[2]) + [0.0]
    # Four influences a vertex (the creatures' k), the fourth unused.
    mb.CreateJointIndicesPrimvar(False, 4).Set(ji)
    mb.CreateJointWeightsPrimvar(False, 4).Set(jw)

    # A rigid part (an eye): one joint for the whole mesh, constant interpolation.
    eye_pts = [Gf.Vec3f(x, y, z) for z in (1.2, 1.3) for y in (-0.05, 0.05)
               for x in (0.12, 0.2)]
    eye_mesh = UsdGeom.Mesh.Define(stage, EYE)
    eye_mesh.CreatePointsAttr(Vt.Vec3fArray(eye_pts))
    eye_mesh.CreateFaceVertexCountsAttr([4] * 6)
    eye_mesh.CreateFaceVertexIndicesAttr([0, 2, 3, 1, 4, 5, 7, 6, 0, 1, 5, 4, 2, 6, 7, 3,
                                          0, 4, 6, 2, 1, 3, 7, 5])
    eye_mesh.CreateSubdivisionSchemeAttr(UsdGeom.Tokens.none)
    eb = UsdSkel.BindingAPI.Apply(eye_mesh.GetPrim())
    eb.CreateSkeletonRel().SetTargets([skel.GetPath()])
    eb.CreateJointIndicesPrimvar(True, 1).Set([2])
    eb.CreateJointWeightsPrimvar(True, 1).Set([1.0])

    # Two parts as GeomSubsets, each bound to its own material (as the creatures stage does).
    half = len(counts) // 2
    red = material(stage, "/World/Looks/Red", (0.8, 0.1, 0.1))
    blue = material(stage, "/World/Looks/Blue", (0.1, 0.2, 0.8))
    for name, faces, mat in (("lower", range(half), red),
                             ("upper", range(half, len(counts)), blue)):
        subset = UsdGeom.Subset.CreateGeomSubset(mesh, name, UsdGeom.Tokens.face,
                                                 Vt.IntArray(list(faces)),
                                                 UsdShade.Tokens.materialBind)
        UsdShade.MaterialBindingAPI.Apply(subset.GetPrim()).Bind(mat)

    # Fur on the tube, skinned as the tube is (vertex interpolation, the root's weights).
    fur = UsdGeom.BasisCurves.Define(stage, SKIN_FUR)
    fur.CreateTypeAttr(UsdGeom.Tokens.linear)
    fp, fi, fw = [], [], []
    for h in range(SKIN_HAIRS):
        z = 0.1 + 1.3 * ((h * 0.618034) % 1.0)
        a = 2.399963 * h
        out = Gf.Vec3f(math.cos(a), math.sin(a), 0.0)
        for k in range(3):
            fp.append(Gf.Vec3f(0, 0, z - 0.25) + out * (RADIUS + HAIR_LENGTH * k / 2))
            fi += [0, 1, 2, 0]
            fw += weights(z) + [0.0]
    fur.CreatePointsAttr(Vt.Vec3fArray(fp))
    fur.CreateCurveVertexCountsAttr([3] * SKIN_HAIRS)
    fur.CreateWidthsAttr([0.008])
    fur.SetWidthsInterpolation(UsdGeom.Tokens.constant)
    fur.CreateExtentAttr(UsdGeom.PointBased.ComputeExtent(Vt.Vec3fArray(fp)))
    fb = UsdSkel.BindingAPI.Apply(fur.GetPrim())
    fb.CreateSkeletonRel().SetTargets([skel.GetPath()])
    fb.CreateGeomBindTransformAttr(translate(0, 0, 0.25))
    fb.CreateJointIndicesPrimvar(False, 4).Set(fi)
    fb.CreateJointWeightsPrimvar(False, 4).Set(fw)
    UsdShade.MaterialBindingAPI.Apply(fur.GetPrim()).Bind(
        material(stage, "/World/Looks/Pelt", (0.2, 0.8, 0.3)))

    # A tuft of hair on the ground beside the tube.
    hair = UsdGeom.BasisCurves.Define(stage, FUR)
    hair.CreateTypeAttr(UsdGeom.Tokens.linear)
    hp, hw = [], []
    for h in range(HAIRS):
        a = 2.399963 * h                                     # golden-angle spiral
        r = 0.35 * math.sqrt((h + 0.5) / HAIRS)
        x, y = 0.2 + r * math.cos(a), -0.55 + r * math.sin(a)
        for k in range(HAIR_POINTS):
            t = k / (HAIR_POINTS - 1)
            hp.append(Gf.Vec3f(x + 0.05 * t * t, y, 0.45 * t))
            hw.append(0.012 * (1.0 - 0.8 * t))
    hair.CreatePointsAttr(Vt.Vec3fArray(hp))
    hair.CreateCurveVertexCountsAttr([HAIR_POINTS] * HAIRS)
    hair.CreateWidthsAttr(hw)
    hair.SetWidthsInterpolation(UsdGeom.Tokens.vertex)
    hair.CreateExtentAttr(UsdGeom.PointBased.ComputeExtent(Vt.Vec3fArray(hp)))
    fur = material(stage, "/World/Looks/Fur", (0.9, 0.75, 0.2))
    UsdShade.MaterialBindingAPI.Apply(hair.GetPrim()).Bind(fur)
    stage.GetRootLayer().Save()
    return stage


def baked_world_points(scene, frames):
    """The tube's world-space points at `frames`, after UsdSkel.BakeSkinning of an in-memory
    copy of the stage."""
    stage = Usd.Stage.Open(Sdf.Layer.FindOrOpen(scene), Usd.Stage.LoadAll)
    layer = Sdf.Layer.CreateAnonymous(".usda")
    layer.TransferContent(stage.GetRootLayer())
    baked = Usd.Stage.Open(layer)
    if not UsdSkel.BakeSkinning(baked.Traverse(), Gf.Interval(FRAMES[0], FRAMES[-1])):
        raise SystemExit("skel_stage: UsdSkel.BakeSkinning failed")
    out = {}
    for path in SKINNED:
        mesh = UsdGeom.PointBased(baked.GetPrimAtPath(path))
        out[path] = {}
        for f in frames:
            m = mesh.ComputeLocalToWorldTransform(f)
            out[path][str(f)] = [list(m.Transform(Gf.Vec3d(p)))
                                 for p in mesh.GetPointsAttr().Get(f)]
    return out


def without_fur(scene, path):
    """A stage over `scene` with the hair deactivated."""
    layer = Sdf.Layer.CreateNew(path)
    layer.subLayerPaths.append(os.path.relpath(scene, os.path.dirname(path)))
    for prim in (FUR, SKIN_FUR):
        over = Sdf.CreatePrimInLayer(layer, prim)
        over.specifier = Sdf.SpecifierOver
        over.active = False
    layer.Save()


def main(argv):
    out_dir, frames = argv[0], [int(f) for f in argv[1:]]
    os.makedirs(out_dir, exist_ok=True)
    scene = os.path.join(out_dir, "scene.usda")
    author(scene)
    os.makedirs(os.path.join(out_dir, "nofur"), exist_ok=True)
    without_fur(scene, os.path.join(out_dir, "nofur", "scene.usda"))
    with open(os.path.join(out_dir, "baked.json"), "w") as f:
        json.dump(baked_world_points(scene, frames), f)


if __name__ == "__main__":
    main(sys.argv[1:])
