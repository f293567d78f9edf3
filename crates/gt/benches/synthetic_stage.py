"""Writes the synthetic ground-truth benchmark stage: a 10M-triangle ground mesh, 100k
instances of a 320-triangle rock, a camera and 1920x1080 render settings (the same scene as
benches/synthetic.rs builds in memory, here as a real stage for the whole `strata gt`).

    .venv/bin/python crates/gt/benches/synthetic_stage.py /tmp/syn/synthetic.usdc
    /usr/bin/time ./target/release/strata gt /tmp/syn/synthetic.usdc --out /tmp/syn/gt
"""

import sys

import numpy as np
from pxr import Gf, Usd, UsdGeom, UsdRender, Vt


def ground_height(x, y):
    return 2.0 * np.sin(x * 0.02) * np.cos(y * 0.017)


def ground(stage):
    """2237 x 2236 cells, two triangles each: 10,003,864 triangles over 1 km."""
    nx, ny = 2237, 2236
    x, y = np.meshgrid(np.linspace(-500, 500, nx + 1), np.linspace(-100, 900, ny + 1))
    points = np.stack([x, y, ground_height(x, y)], -1).reshape(-1, 3).astype(np.float32)
    corner = (np.arange(ny)[:, None] * (nx + 1) + np.arange(nx)[None, :]).ravel()
    tris = np.stack([corner, corner + 1, corner + nx + 2, corner, corner + nx + 2, corner + nx + 1], -1)
    mesh = UsdGeom.Mesh.Define(stage, "/World/Ground")
    mesh.CreatePointsAttr(Vt.Vec3fArray.FromNumpy(points))
    mesh.CreateFaceVertexCountsAttr(Vt.IntArray.FromNumpy(np.full(len(corner) * 2, 3, np.int32)))
    mesh.CreateFaceVertexIndicesAttr(Vt.IntArray.FromNumpy(tris.reshape(-1).astype(np.int32)))


def icosphere(levels):
    """A unit icosphere: 20 * 4^levels triangles, closed and counter-clockwise outward."""
    t = (1 + 5 ** 0.5) / 2
    verts = [np.array(p, float) for p in [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t),
                                          (0, -1, -t), (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]]
    verts = [v / np.linalg.norm(v) for v in verts]
    faces = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4), (11, 10, 2),
             (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9), (4, 9, 5), (2, 4, 11),
             (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    for _ in range(levels):
        midpoints = {}

        def mid(a, b):
            key = (min(a, b), max(a, b))
            if key not in midpoints:
                p = verts[a] + verts[b]
                verts.append(p / np.linalg.norm(p))
                midpoints[key] = len(verts) - 1
            return midpoints[key]

        finer = []
        for a, b, c in faces:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            finer += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        faces = finer
    return np.array(verts), faces


def rocks(stage):
    """100k instances on a 3 m lattice, standing on the ground."""
    instancer = UsdGeom.PointInstancer.Define(stage, "/World/Rocks")
    verts, faces = icosphere(2)
    proto = UsdGeom.Mesh.Define(stage, "/World/Rocks/Prototypes/rock")
    proto.CreatePointsAttr(Vt.Vec3fArray.FromNumpy((verts * 0.4).astype(np.float32)))
    proto.CreateFaceVertexCountsAttr([3] * len(faces))
    proto.CreateFaceVertexIndicesAttr([i for face in faces for i in face])
    instancer.CreatePrototypesRel().SetTargets([proto.GetPath()])
    k = np.arange(100_000)
    x, y = (k % 316) * 3.0 - 474.0, (k // 316) * 3.0 - 50.0
    positions = np.stack([x, y, ground_height(x, y)], -1).astype(np.float32)
    instancer.CreatePositionsAttr(Vt.Vec3fArray.FromNumpy(positions))
    instancer.CreateProtoIndicesAttr(Vt.IntArray.FromNumpy(np.zeros(len(k), np.int32)))
    instancer.CreateIdsAttr(Vt.Int64Array.FromNumpy(k.astype(np.int64)))


def camera(stage):
    cam = UsdGeom.Camera.Define(stage, "/World/Cam")
    cam.CreateFocalLengthAttr(0.24)
    cam.CreateHorizontalApertureAttr(0.36)
    cam.CreateVerticalApertureAttr(0.2025)
    cam.CreateClippingRangeAttr(Gf.Vec2f(0.1, 10000))
    xform = UsdGeom.Xformable(cam)
    xform.AddTranslateOp().Set(Gf.Vec3d(0, -120, 12))
    xform.AddRotateXYZOp().Set(Gf.Vec3f(80, 0, 0))
    settings = UsdRender.Settings.Define(stage, "/Render/Settings")
    settings.CreateCameraRel().SetTargets([cam.GetPath()])
    settings.CreateResolutionAttr(Gf.Vec2i(1920, 1080))


def main(path):
    stage = Usd.Stage.CreateNew(path)
    UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.z)
    UsdGeom.SetStageMetersPerUnit(stage, 1.0)
    stage.SetDefaultPrim(UsdGeom.Xform.Define(stage, "/World").GetPrim())
    ground(stage)
    rocks(stage)
    camera(stage)
    stage.GetRootLayer().Save()


if __name__ == "__main__":
    main(sys.argv[1])
