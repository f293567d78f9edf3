"""UsdGeom.Mesh to triangle arrays Mitsuba takes: fan triangulation of polygons, holes,
left-handed winding, primvars (st, displayColor, displayOpacity) and normals of any
interpolation, a part per bound material (GeomSubsets of the materialBind family),
Catmull-Clark where authored, UsdSkel posed at the frame."""

import numpy as np
from pxr import Usd, UsdGeom, UsdShade, UsdSkel

from . import subdiv

SUBDIV_LEVELS = 2


class Part:
    """One triangle mesh with one material: positions (n, 3), triangles (m, 3), optional
    normals (n, 3), st (n, 2) and colour (n, 3)."""

    def __init__(self, positions, triangles, normals, st, colour, material, opacity):
        self.positions, self.triangles = positions, triangles
        self.normals, self.st, self.colour = normals, st, colour
        self.material, self.opacity = material, opacity


def _primvar(prim, name, t):
    """(flattened values, interpolation) of a primvar, or (None, None)."""
    pv = UsdGeom.PrimvarsAPI(prim).GetPrimvar(name)
    if not pv or not pv.HasValue():
        return None, None
    value = pv.ComputeFlattened(t)
    if value is None or len(value) == 0:
        return None, None
    return np.asarray(value, dtype=np.float64), pv.GetInterpolation()


def _per_corner(values, interp, v, face_of, what, path, gaps):
    """Values of any interpolation expanded to one row per face corner."""
    if values is None:
        return None
    values = values.reshape(len(values), -1)
    n_points = int(v.max()) + 1 if len(v) else 0
    if interp == UsdGeom.Tokens.constant or len(values) == 1:
        return np.repeat(values[:1], len(v), axis=0)
    if interp in (UsdGeom.Tokens.vertex, UsdGeom.Tokens.varying) and len(values) >= n_points:
        return values[v]
    if interp == UsdGeom.Tokens.faceVarying and len(values) == len(v):
        return values
    if interp == UsdGeom.Tokens.uniform and len(values) > face_of.max(initial=0):
        return values[face_of]
    gaps.add("%s with %d values for its %s interpolation (ignored)" % (what, len(values), interp),
             path)
    return None


def _is_per_vertex(values, interp, n_points):
    return values is None or interp == UsdGeom.Tokens.constant or len(values) == 1 or (
        interp in (UsdGeom.Tokens.vertex, UsdGeom.Tokens.varying) and len(values) >= n_points)


def smooth_normals(points, triangles):
    """Area-weighted vertex normals of a triangle mesh."""
    a, b, c = points[triangles[:, 0]], points[triangles[:, 1]], points[triangles[:, 2]]
    fn = np.cross(b - a, c - a)
    n = np.zeros_like(points)
    for k in range(3):
        np.add.at(n, triangles[:, k], fn)
    length = np.linalg.norm(n, axis=1, keepdims=True)
    return np.where(length > 0, n / np.maximum(length, 1e-30), np.array([0.0, 0.0, 1.0]))


def skinned_points(stage, t, gaps):
    """Mesh prim path -> world-space points posed at t, for every mesh a Skeleton binds, by
    usd-core's own UsdSkel skinning (the skinning query, linear blend or dual quaternion as
    authored). Skinned points come in the skeleton's space; its local-to-world places them."""
    out = {}
    cache = UsdSkel.Cache()
    for prim in stage.Traverse():
        if not prim.IsA(UsdSkel.Root):
            continue
        root = UsdSkel.Root(prim)
        cache.Populate(root, Usd.PrimDefaultPredicate)
        for binding in cache.ComputeSkelBindings(root, Usd.PrimDefaultPredicate):
            skel = binding.GetSkeleton()
            query = cache.GetSkelQuery(skel)
            xforms = query.ComputeSkinningTransforms(t)
            if xforms is None:
                gaps.add("skeleton without skinning transforms (rest pose kept)", str(skel.GetPath()))
                continue
            to_world = np.array(UsdGeom.Xformable(skel.GetPrim()).ComputeLocalToWorldTransform(t))
            for target in binding.GetSkinningTargets():
                mesh_prim = target.GetPrim()
                if not mesh_prim.IsA(UsdGeom.Mesh):
                    if mesh_prim.IsA(UsdGeom.PointBased):
                        gaps.add("skinned %s (rest pose kept)" % mesh_prim.GetTypeName(),
                                 str(mesh_prim.GetPath()))
                    continue
                points = UsdGeom.Mesh(mesh_prim).GetPointsAttr().Get(t)
                if points is None or not target.ComputeSkinnedPoints(xforms, points, t):
                    gaps.add("skinning failed (rest pose kept)", str(mesh_prim.GetPath()))
                    continue
                p = np.asarray(points, dtype=np.float64)
                out[str(mesh_prim.GetPath())] = p @ to_world[:3, :3] + to_world[3, :3]
    return out


def _material_of(prim):
    mat, _ = UsdShade.MaterialBindingAPI(prim).ComputeBoundMaterial()
    return mat.GetPath() if mat else None


def mesh_parts(prim, t, to_world, posed, gaps):
    """The Parts of a UsdGeom.Mesh. `to_world` (4x4, row vectors) is applied here unless the
    points were posed by a skeleton (already in world space); None keeps local space (for
    prototypes, whose instances carry the transform)."""
    path = str(prim.GetPath())
    mesh = UsdGeom.Mesh(prim)
    if path in posed:
        points, to_world = posed[path], None
    else:
        points = mesh.GetPointsAttr().Get(t)
        points = np.asarray(points if points is not None else [], dtype=np.float64).reshape(-1, 3)
    counts = np.asarray(mesh.GetFaceVertexCountsAttr().Get(t) or [], dtype=np.int64)
    v = np.asarray(mesh.GetFaceVertexIndicesAttr().Get(t) or [], dtype=np.int64)
    if len(points) == 0 or len(counts) == 0:
        return []
    if counts.sum() != len(v) or (len(v) and (v.min() < 0 or v.max() >= len(points))):
        gaps.add("mesh with inconsistent topology (skipped)", path)
        return []
    face_of = np.repeat(np.arange(len(counts)), counts)
    start = np.concatenate([[0], np.cumsum(counts)[:-1]])

    st, st_i = _primvar(prim, "st", t)
    colour, col_i = _primvar(prim, "displayColor", t)
    opacity, op_i = _primvar(prim, "displayOpacity", t)
    normals, n_i = None, None
    pv_normals, pvn_i = _primvar(prim, "normals", t)
    if pv_normals is not None:
        normals, n_i = pv_normals, pvn_i
    elif mesh.GetNormalsAttr().HasValue():
        normals = np.asarray(mesh.GetNormalsAttr().Get(t), dtype=np.float64)
        n_i = mesh.GetNormalsInterpolation()
    if path in posed:
        normals = None  # posed: recomputed from the posed points below

    scheme = mesh.GetSubdivisionSchemeAttr().Get(t)
    subdivide = scheme not in (None, UsdGeom.Tokens.none) and len(counts) > 0
    welded = all(_is_per_vertex(x, i, len(points))
                 for x, i in ((st, st_i), (colour, col_i), (normals, n_i)))

    # Everything per corner, then either welded (one vertex per point) or one per corner.
    corner = {}
    for name, values, interp, what in (("st", st, st_i, "primvars:st"),
                                       ("colour", colour, col_i, "primvars:displayColor"),
                                       ("normals", normals, n_i, "normals")):
        corner[name] = _per_corner(values, interp, v, face_of, what, path, gaps)
    op = _per_corner(opacity, op_i, v, face_of, "primvars:displayOpacity", path, gaps)
    constant_opacity = float(op[:, 0].mean()) if op is not None else 1.0

    holes = np.asarray(mesh.GetHoleIndicesAttr().Get(t) or [], dtype=np.int64)
    # Material per face: GeomSubsets of the materialBind family, the rest the mesh's own.
    face_material = np.full(len(counts), -1, dtype=np.int64)
    materials = [_material_of(prim)]
    for subset in UsdShade.MaterialBindingAPI(prim).GetMaterialBindSubsets():
        faces = np.asarray(subset.GetIndicesAttr().Get(t) or [], dtype=np.int64)
        faces = faces[(faces >= 0) & (faces < len(counts))]
        materials.append(_material_of(subset.GetPrim()) or materials[0])
        face_material[faces] = len(materials) - 1
    face_material[face_material < 0] = 0
    if subdivide:
        if scheme != UsdGeom.Tokens.catmullClark:
            gaps.add("subdivisionScheme %s (refined as catmullClark)" % scheme, path)
        if mesh.GetCreaseIndicesAttr().HasValue() or mesh.GetCornerIndicesAttr().HasValue():
            gaps.add("subdivision creases and corners (refined smooth)", path)
        names = [k for k in ("st", "colour") if corner[k] is not None]
        data = [corner[k] for k in names] + [face_material[face_of, None].astype(np.float64),
                                             np.isin(face_of, holes)[:, None].astype(np.float64)]
        points, counts, v, data = subdiv.refine(points, counts, v, data, SUBDIV_LEVELS)
        for k, d in zip(names, data):
            corner[k] = d
        corner["normals"] = None
        face_of = np.repeat(np.arange(len(counts)), counts)
        start = np.concatenate([[0], np.cumsum(counts)[:-1]])
        face_material = np.rint(data[-2][start, 0]).astype(np.int64)
        holes = np.nonzero(data[-1][start, 0] > 0.5)[0]
        welded = all(corner[k] is None for k in ("st", "colour"))

    # Fan triangulation: face f's corners c0..c(n-1) give (c0, ck, ck+1).
    tri_face = np.repeat(np.arange(len(counts)), np.maximum(counts - 2, 0))
    k = np.arange(len(tri_face)) - np.repeat(np.cumsum(np.maximum(counts - 2, 0)) - np.maximum(counts - 2, 0),
                                             np.maximum(counts - 2, 0))
    c0 = start[tri_face]
    tri_corners = np.stack([c0, c0 + k + 1, c0 + k + 2], axis=1)
    if mesh.GetOrientationAttr().Get(t) == UsdGeom.Tokens.leftHanded:
        tri_corners = tri_corners[:, ::-1]
    keep = ~np.isin(tri_face, holes)
    tri_corners, tri_face = tri_corners[keep], tri_face[keep]

    if to_world is not None:
        m = np.asarray(to_world, dtype=np.float64)
        points = points @ m[:3, :3] + m[3, :3]
        if corner["normals"] is not None:
            inv_t = np.linalg.inv(m[:3, :3]).T
            corner["normals"] = corner["normals"] @ inv_t

    if corner["normals"] is None:
        # Smooth normals on the welded points, so unwelding for face-varying data keeps them.
        corner["normals"] = smooth_normals(points, v[tri_corners])[v]
    if welded:
        n_points = len(points)
        vert = {key: (None if d is None else _to_points(d, v, n_points)) for key, d in corner.items()}
        positions, tris = points, v[tri_corners]
    else:
        vert = corner
        positions, tris = points[v], tri_corners

    parts = []
    for m_index, mat in enumerate(materials):
        sel = face_material[tri_face] == m_index
        if not sel.any():
            continue
        t_sel = tris[sel]
        used, remap = np.unique(t_sel, return_inverse=True)
        pick = lambda a: None if a is None else a[used]  # noqa: E731
        parts.append(Part(positions[used], remap.reshape(-1, 3), pick(vert["normals"]),
                          pick(vert["st"]), pick(vert["colour"]), mat, constant_opacity))
    return parts


def _to_points(corner_values, v, n_points):
    """Per-corner values that are per point (constant or vertex) back to one row per point."""
    out = np.zeros((n_points, corner_values.shape[1]))
    out[v] = corner_values
    return out
