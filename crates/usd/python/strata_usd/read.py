"""Reading a composed stage: cameras, render settings and world-space geometry at render
purpose. Instancers come back as prototypes plus instance transforms, never flattened.
Matrices are row-major in USD's row-vector layout, 16 floats (or (n, 16) arrays)."""

import numpy as np
from pxr import Gf, Usd, UsdGeom, UsdRender, UsdSemantics, UsdShade, UsdSkel

from strata_usd.env import BadPrim, record
from strata_usd.inspect import check_stack
from strata_usd.write import MM_PER_CAMERA_UNIT


@record
class Camera:
    path: str
    to_world: list
    focal_length_mm: float
    horizontal_aperture_mm: float
    vertical_aperture_mm: float
    near: float
    far: float


@record
class RenderResolution:
    camera: str
    width: int
    height: int
    product_cameras: list


@record
class TimeRange:
    start: float
    end: float


@record
class WorldMesh:
    """Points (n, 3) float32 in world space, triangles (m, 3) int32."""
    path: str
    points: np.ndarray
    triangles: np.ndarray
    semantic_class: str
    generator: str


@record
class MeshVelocities:
    """World-space velocities (n, 3) float32, per time code."""
    path: str
    velocities: np.ndarray


@record
class SkinnedMesh:
    """A skinned mesh with what skinning needs at one time: rest points (n, 3) float32 in mesh
    space, triangles (m, 3) int32, vertex normals (n, 3) or None; joint indices (n*k,) into
    the skeleton's joints and weights (n*k,), k per point; the skeleton's joints, parent
    indices (-1 for a root), bind and rest transforms (j, 16); its animation at the time
    (animated mask (j,), translations (j, 3), rotations (j, 4) x y z w, scales (j, 3))."""
    path: str
    points: np.ndarray
    triangles: np.ndarray
    normals: object
    joint_indices: np.ndarray
    joint_weights: np.ndarray
    influences_per_point: int
    geom_bind: list
    skeleton: str
    joints: list
    parents: list
    bind: np.ndarray
    rest: np.ndarray
    animated: np.ndarray
    translations: np.ndarray
    rotations: np.ndarray
    scales: np.ndarray
    skel_to_world: list
    semantic_class: str
    generator: str


@record
class Sphere:
    path: str
    to_world: list
    radius: float
    semantic_class: str
    generator: str


@record
class Points:
    """Particles: world points (n, 3) float32, widths (n,) float32, ids (n,) int64."""
    path: str
    positions: np.ndarray
    widths: np.ndarray
    ids: np.ndarray
    semantic_class: str


@record
class VolumeField:
    name: str
    file: str
    grid: str


@record
class Volume:
    """A volume's fields and Strata's medium parameters (`strata:volume:<name>`)."""
    path: str
    to_world: list
    fields: list
    semantic_class: str
    params: dict


@record
class Fog:
    """Height fog: density at the base (1/m), falloff height and base altitude (m)."""
    path: str
    density: float
    falloff_height: float
    base_altitude: float


@record
class Water:
    """A water medium: surface level (m), absorption and scattering per channel (1/m)."""
    path: str
    level: float
    absorption: tuple
    scattering: tuple


@record
class MeshPart:
    """One gprim of a prototype in prototype space: points (n, 3) float32, triangles (m, 3)."""
    points: np.ndarray
    triangles: np.ndarray


@record
class Prototype:
    path: str
    parts: list


@record
class Instancer:
    """Prototypes, and per shown instance its prototype index, world transform (n, 16) and id."""
    path: str
    prototypes: list
    proto_indices: np.ndarray
    transforms: np.ndarray
    ids: np.ndarray
    semantic_class: str
    generator: str


def open_stage(path):
    return check_stack(path).stage


def open_stack(sublayers):
    """A composed stage of the given layer files (strongest first) without a root file."""
    return check_stack(None, sublayers).stage


def _is_rendered(prim, time=Usd.TimeCode.Default()):
    img = UsdGeom.Imageable(prim)
    return img.ComputeVisibility(time) != UsdGeom.Tokens.invisible and img.ComputePurpose() in (
        UsdGeom.Tokens.default_, UsdGeom.Tokens.render)


def _time(t):
    return Usd.TimeCode.Default() if t is None else Usd.TimeCode(t)


def _rows(m):
    """A Gf.Matrix4d as 16 floats, row-major."""
    return [m[i][j] for i in range(4) for j in range(4)]


def cameras(stage, time=None):
    """Every camera of the stage at `time`, as Camera records."""
    t = _time(time)
    out = []
    cache = UsdGeom.XformCache(t)
    for prim in stage.Traverse():
        if not prim.IsA(UsdGeom.Camera):
            continue
        cam = UsdGeom.Camera(prim)
        m = cache.GetLocalToWorldTransform(prim)
        near, far = cam.GetClippingRangeAttr().Get(t)
        out.append(Camera(
            path=str(prim.GetPath()),
            to_world=_rows(m),
            focal_length_mm=cam.GetFocalLengthAttr().Get(t) * MM_PER_CAMERA_UNIT,
            horizontal_aperture_mm=cam.GetHorizontalApertureAttr().Get(t) * MM_PER_CAMERA_UNIT,
            vertical_aperture_mm=cam.GetVerticalApertureAttr().Get(t) * MM_PER_CAMERA_UNIT,
            near=near,
            far=far,
        ))
    return out


def world_position(stage, path, time=None):
    """The world-space origin of the xformable prim at `path` at `time`, or None without one."""
    prim = stage.GetPrimAtPath(path)
    if not prim or not prim.IsA(UsdGeom.Xformable):
        return None
    m = UsdGeom.Xformable(prim).ComputeLocalToWorldTransform(_time(time))
    t = m.ExtractTranslation()
    return (t[0], t[1], t[2])


def render_resolution(stage):
    """The camera, width and height of the stage's render settings, or None."""
    path = stage.GetMetadata("renderSettingsPrimPath")
    settings = UsdRender.Settings(stage.GetPrimAtPath(path)) if path else None
    if not settings:
        found = [p for p in stage.Traverse() if p.IsA(UsdRender.Settings)]
        if not found:
            return None
        settings = UsdRender.Settings(found[0])
    targets = settings.GetCameraRel().GetTargets()
    w, h = settings.GetResolutionAttr().Get()
    return RenderResolution(str(targets[0]) if targets else "", int(w), int(h), product_cameras(stage, settings))


def product_cameras(stage, settings):
    """The camera of each render product the settings list, in their order (a product
    without its own camera renders the settings' camera)."""
    default = settings.GetCameraRel().GetTargets()
    out = []
    for path in settings.GetProductsRel().GetForwardedTargets():
        product = UsdRender.Product(stage.GetPrimAtPath(path))
        if not product:
            continue
        targets = product.GetCameraRel().GetTargets() or default
        if targets:
            out.append(str(targets[0]))
    return out


def bound_material(stage, path):
    prim = stage.GetPrimAtPath(path)
    if not prim:
        return None
    material = UsdShade.MaterialBindingAPI(prim).ComputeBoundMaterial()[0]
    return str(material.GetPath()) if material else None


def is_animated(stage):
    """Whether any attribute of any prim (instance proxies included) may vary over time."""
    for prim in Usd.PrimRange.Stage(stage, Usd.TraverseInstanceProxies()):
        if any(attr.ValueMightBeTimeVarying() for attr in prim.GetAttributes()):
            return True
    return False


def time_range(stage):
    """The start and end time codes the stage declares, or 1 and 1."""
    if stage.HasAuthoredTimeCodeRange():
        return TimeRange(stage.GetStartTimeCode(), stage.GetEndTimeCode())
    return TimeRange(1.0, 1.0)


def _triangulate(counts, indices):
    """Fan-triangulates polygons; returns an (n, 3) int32 array."""
    counts = np.asarray(counts, dtype=np.int32)
    if len(counts) and np.all(counts == 3):
        # USD's int arrays are int32 already: no copies through int64.
        return np.asarray(indices, dtype=np.int32).reshape(-1, 3)
    counts, indices = counts.astype(np.int64), np.asarray(indices, dtype=np.int64)
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    tris = []
    for k in range(1, int(counts.max(initial=0)) - 1):
        sel = counts > k + 1
        s = starts[sel]
        tris.append(np.stack([indices[s], indices[s + k], indices[s + k + 1]], axis=1))
    if not tris:
        return np.zeros((0, 3), dtype=np.int32)
    return np.concatenate(tris).astype(np.int32)


# Segments around implicit round shapes: chord error r * (1 - cos(pi / n)) ~ 3e-5 r.
_ROUND_SEGMENTS = 384


def _lathe(profile, segments):
    """A closed surface of revolution about +Z from (radius, z) profile points, listed from
    the bottom pole to the top pole (radius 0 at both ends)."""
    ring = [(r, z) for r, z in profile[1:-1]]
    angles = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    points = [(0.0, 0.0, profile[0][1])]
    for r, z in ring:
        points.extend(zip(r * np.cos(angles), r * np.sin(angles), np.full(segments, z)))
    points.append((0.0, 0.0, profile[-1][1]))
    tris = []
    top = len(points) - 1
    for j in range(segments):
        k = (j + 1) % segments
        tris.append((0, 1 + k, 1 + j))
        for ring_index in range(len(ring) - 1):
            a, b = 1 + ring_index * segments, 1 + (ring_index + 1) * segments
            tris.append((a + j, a + k, b + k))
            tris.append((a + j, b + k, b + j))
        last = 1 + (len(ring) - 1) * segments
        tris.append((last + j, last + k, top))
    return np.asarray(points, dtype=np.float64), np.asarray(tris, dtype=np.int32)


def _axis_matrix(axis):
    """Rotation taking +Z to the shape's axis token."""
    if axis == "X":
        return np.array([[0, 0, 1], [0, 1, 0], [-1, 0, 0]], dtype=np.float64)
    if axis == "Y":
        return np.array([[1, 0, 0], [0, 0, 1], [0, -1, 0]], dtype=np.float64)
    return np.eye(3)


def _implicit_mesh(prim, t):
    """Points (object space) and triangles of an implicit shape, or None if not one."""
    if prim.IsA(UsdGeom.Cube):
        h = UsdGeom.Cube(prim).GetSizeAttr().Get(t) / 2.0
        points = np.array([[x, y, z] for z in (-h, h) for y in (-h, h) for x in (-h, h)], dtype=np.float64)
        quads = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
        tris = [(a, b, c) for a, b, c, d in quads] + [(a, c, d) for a, b, c, d in quads]
        return points, np.asarray(tris, dtype=np.int32)
    if prim.IsA(UsdGeom.Cylinder) or prim.IsA(UsdGeom.Cone):
        shape = UsdGeom.Cylinder(prim) if prim.IsA(UsdGeom.Cylinder) else UsdGeom.Cone(prim)
        r, h = shape.GetRadiusAttr().Get(t), shape.GetHeightAttr().Get(t)
        top = r if prim.IsA(UsdGeom.Cylinder) else 1e-9
        points, tris = _lathe([(0, -h / 2), (r, -h / 2), (top, h / 2), (0, h / 2)], _ROUND_SEGMENTS)
        return points @ _axis_matrix(shape.GetAxisAttr().Get(t)).T, tris
    return None


def _labels(prim):
    """(semantic class, generator name) from the prim or its nearest ancestor that has them."""
    cls, gen = "", ""
    p = prim
    while p and not p.IsPseudoRoot() and not (cls and gen):
        if not cls and p.HasAPI(UsdSemantics.LabelsAPI, "class"):
            labels = UsdSemantics.LabelsAPI(p, "class").GetLabelsAttr().Get()
            cls = str(labels[0]) if labels else ""
        if not gen:
            attr = p.GetAttribute("strata:generator:name")
            gen = str(attr.Get()) if attr and attr.HasAuthoredValue() else ""
        p = p.GetParent()
    return cls, gen


def _world(points, m):
    """Points times a USD (row-vector) matrix, in float64; untouched (in their own type) by
    an identity, so that a large float32 mesh in world space is never copied."""
    m = np.asarray(m, dtype=np.float64)
    if np.array_equal(m, np.eye(4)):
        return points
    return points.astype(np.float64) @ m[:3, :3] + m[3, :3]


def _mesh_arrays(prim, t):
    """Points (object space) and triangles of a Mesh or implicit shape at time t, or None."""
    if prim.IsA(UsdGeom.Mesh):
        mesh = UsdGeom.Mesh(prim)
        # USD's points are float3: read as they are, widened only where they are transformed.
        points = np.asarray(mesh.GetPointsAttr().Get(t) or [], dtype=np.float32).reshape(-1, 3)
        tris = _triangulate(mesh.GetFaceVertexCountsAttr().Get(t) or [], mesh.GetFaceVertexIndicesAttr().Get(t) or [])
        return points, tris
    return _implicit_mesh(prim, t)


def _gprims(stage, root, t):
    """Rendered Gprims under `root` at time t, outside PointInstancers (whose prototypes are
    drawn only through their instances)."""
    start = stage.GetPrimAtPath(root)
    if not start:
        return
    it = iter(Usd.PrimRange(start, Usd.TraverseInstanceProxies()))
    for prim in it:
        if prim.IsA(UsdGeom.PointInstancer):
            it.PruneChildren()
        elif prim.IsA(UsdGeom.Gprim) and _is_rendered(prim, t):
            yield prim


def _is_skinned(prim):
    """A mesh that UsdSkel deforms: SkelBindingAPI with joint influences or its own
    skeleton binding, under a SkelRoot. `skinned_meshes` has these; `meshes` leaves them out.
    Outside any SkelRoot no UsdSkel reader poses a mesh, whatever bindings it keeps: a stage
    baked by `UsdSkel.BakeSkinning` turns its SkelRoots into Xforms and leaves the posed
    points as time samples, so such meshes are plain meshes at their authored points."""
    if not prim.HasAPI(UsdSkel.BindingAPI):
        return False
    binding = UsdSkel.BindingAPI(prim)
    indices = binding.GetJointIndicesPrimvar()
    bound = bool(indices and indices.HasAuthoredValue()) or binding.GetSkeletonRel().HasAuthoredTargets()
    return bound and _skel_root(prim) is not None


def _skel_root(prim):
    """The nearest SkelRoot above `prim`, or None."""
    p = prim.GetParent()
    while p and not p.IsPseudoRoot():
        if p.IsA(UsdSkel.Root):
            return p
        p = p.GetParent()
    return None


def _skel_rel_target(prim, name):
    """The first target of relationship `name` on the prim or its nearest ancestor that
    authors it, or None."""
    p = prim
    while p and not p.IsPseudoRoot():
        rel = p.GetRelationship(name)
        if rel and rel.HasAuthoredTargets():
            targets = rel.GetTargets()
            return targets[0] if targets else None
        p = p.GetParent()
    return None


def _rows16(matrices):
    """A Vt.Matrix4dArray (or None) as (n, 16) float64, row-major (USD's row-vector layout)."""
    return np.asarray(matrices if matrices is not None else [], dtype=np.float64).reshape(-1, 16)


def _joint_pose(skel, joints, t):
    """The skeleton's animation at t in skeleton joint order: (animated mask, translations,
    rotations x y z w, scales). Joints the animation does not name keep their rest transform,
    as UsdSkel's sparse animation mapping has it."""
    n = len(joints)
    animated = np.zeros(n, dtype=bool)
    translations, scales = np.zeros((n, 3), dtype=np.float32), np.ones((n, 3), dtype=np.float32)
    rotations = np.tile(np.array([0, 0, 0, 1], dtype=np.float32), (n, 1))
    target = _skel_rel_target(skel.GetPrim(), "skel:animationSource")
    if target is None:
        return animated, translations, rotations, scales
    anim = UsdSkel.Animation(skel.GetPrim().GetStage().GetPrimAtPath(target))
    if not anim:
        raise BadPrim(f"skeleton {skel.GetPath()}: skel:animationSource targets {target}, which is not a SkelAnimation")
    anim_joints = list(anim.GetJointsAttr().Get() or [])
    t_values, r_values = anim.GetTranslationsAttr().Get(t), anim.GetRotationsAttr().Get(t)
    s_values = anim.GetScalesAttr().Get(t)
    if t_values is None or r_values is None:
        raise BadPrim(f"animation {target}: translations and rotations must both be authored")
    if s_values is None:
        s_values = np.ones((len(anim_joints), 3))
    for name, values in (("translations", t_values), ("rotations", r_values), ("scales", s_values)):
        if len(values) != len(anim_joints):
            raise BadPrim(f"animation {target}: {len(values)} {name} for {len(anim_joints)} joints")
    index = {j: k for k, j in enumerate(joints)}
    # Gf.Quatf is (real, imaginary) in Python: reorder to x y z w.
    quats = np.array([[q.GetImaginary()[0], q.GetImaginary()[1], q.GetImaginary()[2], q.GetReal()]
                      for q in r_values], dtype=np.float32).reshape(-1, 4)
    t_arr = np.asarray(t_values, dtype=np.float32).reshape(-1, 3)
    s_arr = np.asarray(s_values, dtype=np.float32).reshape(-1, 3)
    for k, name in enumerate(anim_joints):
        j = index.get(name)
        if j is not None:
            animated[j] = True
            translations[j], rotations[j], scales[j] = t_arr[k], quats[k], s_arr[k]
    return animated, translations, rotations, scales


def _influences(prim, binding, joints, n, t):
    """Joint indices (into the skeleton's joints) and weights, `k` per point, expanded to
    every point when constant: (indices (n*k,) int32, weights (n*k,) float32, k)."""
    where = prim.GetPath()
    ji, jw = binding.GetJointIndicesPrimvar(), binding.GetJointWeightsPrimvar()
    if not (ji and ji.HasAuthoredValue() and jw and jw.HasAuthoredValue()):
        raise BadPrim(f"mesh {where}: skinned but primvars:skel:jointIndices or jointWeights is missing")
    k = ji.GetElementSize()
    indices = np.asarray(ji.Get(t), dtype=np.int64)
    weights = np.asarray(jw.Get(t), dtype=np.float32)
    if jw.GetElementSize() != k or len(indices) != len(weights):
        raise BadPrim(f"mesh {where}: jointIndices ({len(indices)}, elementSize {k}) and jointWeights "
                      f"({len(weights)}, elementSize {jw.GetElementSize()}) do not match")
    interpolation = ji.GetInterpolation()
    if interpolation == UsdGeom.Tokens.constant and len(indices) == k:
        indices, weights = np.tile(indices, n), np.tile(weights, n)
    elif interpolation != UsdGeom.Tokens.vertex or len(indices) != n * k:
        raise BadPrim(f"mesh {where}: {len(indices)} joint influences ({interpolation}, elementSize {k}) "
                      f"for {n} points")
    names = binding.GetJointsAttr().Get() if binding.GetJointsAttr().HasAuthoredValue() else None
    order = joints if names is None else list(names)
    if len(indices) and (indices.min() < 0 or indices.max() >= len(order)):
        bad = int(indices.min() if indices.min() < 0 else indices.max())
        raise BadPrim(f"mesh {where}: joint index {bad} out of range ({len(order)} joints)")
    if names is not None:
        position = {j: i for i, j in enumerate(joints)}
        missing = [j for j in order if j not in position]
        if missing:
            raise BadPrim(f"mesh {where}: skel:joints names {missing[0]}, which the skeleton does not have")
        indices = np.asarray([position[j] for j in order], dtype=np.int64)[indices]
    return indices.astype(np.int32), weights, k


def skinned_meshes(stage, root, time=None):
    """Meshes under `root` that UsdSkel skins, with what skinning needs at time t, as
    SkinnedMesh records."""
    t = _time(time)
    cache = UsdGeom.XformCache(t)
    out = []
    for prim in _gprims(stage, root, t):
        if not (prim.IsA(UsdGeom.Mesh) and _is_skinned(prim)):
            continue
        where = prim.GetPath()
        binding = UsdSkel.BindingAPI(prim)
        skel = binding.GetInheritedSkeleton()
        if not skel:
            target = _skel_rel_target(prim, "skel:skeleton")
            what = f"skel:skeleton targets {target}, which is not a Skeleton" if target else "bound to no skeleton"
            raise BadPrim(f"mesh {where}: {what}")
        joints = [str(j) for j in (skel.GetJointsAttr().Get() or [])]
        topology = UsdSkel.Topology(joints)
        valid, reason = topology.Validate()
        if not valid:
            raise BadPrim(f"skeleton {skel.GetPath()}: {reason}")
        bind, rest = _rows16(skel.GetBindTransformsAttr().Get()), _rows16(skel.GetRestTransformsAttr().Get())
        if len(bind) != len(joints) or len(rest) != len(joints):
            raise BadPrim(f"skeleton {skel.GetPath()}: {len(joints)} joints, {len(bind)} bindTransforms, "
                          f"{len(rest)} restTransforms")
        mesh = UsdGeom.Mesh(prim)
        points, tris = _mesh_arrays(prim, t)
        normals = mesh.GetNormalsAttr().Get(t)
        normals = np.asarray(normals, dtype=np.float32).reshape(-1, 3) if normals is not None \
            and len(normals) == len(points) and mesh.GetNormalsInterpolation() == UsdGeom.Tokens.vertex else None
        indices, weights, k = _influences(prim, binding, joints, len(points), t)
        geom_bind = binding.GetGeomBindTransformAttr().Get(t)
        geom_bind = np.asarray(geom_bind if geom_bind is not None else Gf.Matrix4d(1.0), dtype=np.float64)
        animated, translations, rotations, scales = _joint_pose(skel, joints, t)
        to_world = np.asarray(cache.GetLocalToWorldTransform(skel.GetPrim()), dtype=np.float64)
        parents = np.asarray(topology.GetParentIndices(), dtype=np.int32)
        semantic_class, generator = _labels(prim)
        out.append(SkinnedMesh(
            path=str(where), points=points.astype(np.float32), triangles=tris, normals=normals,
            joint_indices=indices, joint_weights=weights, influences_per_point=k,
            geom_bind=geom_bind.reshape(16).tolist(),
            skeleton=str(skel.GetPath()), joints=joints, parents=parents.tolist(), bind=bind, rest=rest,
            animated=animated, translations=translations, rotations=rotations, scales=scales,
            skel_to_world=to_world.reshape(16).tolist(), semantic_class=semantic_class, generator=generator))
    return out


def meshes(stage, root, time=None):
    """World-space surfaces at render purpose under `root`, outside instancer prototypes:
    meshes, and implicit shapes tessellated. Spheres are left to `spheres` (exact), skinned
    meshes to `skinned_meshes`."""
    t = _time(time)
    cache = UsdGeom.XformCache(t)
    out = []
    for prim in _gprims(stage, root, t):
        arrays = _mesh_arrays(prim, t) if not _is_skinned(prim) else None
        if arrays is None:
            continue
        m = np.array(cache.GetLocalToWorldTransform(prim), dtype=np.float64)
        points = _world(arrays[0], m).astype(np.float32, copy=False)
        out.append(WorldMesh(str(prim.GetPath()), points, arrays[1], *_labels(prim)))
    return out


def mesh_velocities(stage, root, time=None):
    """World-space `velocities` of the (unskinned) meshes under `root` that author one per point,
    per time code (m per frame, not per second)."""
    t = _time(time)
    cache = UsdGeom.XformCache(t)
    per_code = 1.0 / (stage.GetTimeCodesPerSecond() or 24.0)
    out = []
    for prim in _gprims(stage, root, t):
        if not prim.IsA(UsdGeom.Mesh) or _is_skinned(prim):
            continue
        mesh = UsdGeom.Mesh(prim)
        velocities, points = mesh.GetVelocitiesAttr().Get(t), mesh.GetPointsAttr().Get(t)
        if velocities is None or points is None or len(velocities) != len(points):
            continue
        m = np.array(cache.GetLocalToWorldTransform(prim), dtype=np.float64)
        v = np.asarray(velocities, dtype=np.float64).reshape(-1, 3) @ m[:3, :3] * per_code
        out.append(MeshVelocities(str(prim.GetPath()), v.astype(np.float32)))
    return out


def spheres(stage, root, time=None):
    """Implicit spheres under `root`, for exact intersection."""
    t = _time(time)
    cache = UsdGeom.XformCache(t)
    out = []
    for prim in _gprims(stage, root, t):
        if prim.IsA(UsdGeom.Sphere):
            m = cache.GetLocalToWorldTransform(prim)
            radius = UsdGeom.Sphere(prim).GetRadiusAttr().Get(t)
            out.append(Sphere(str(prim.GetPath()), _rows(m), radius, *_labels(prim)))
    return out


def points(stage, root, time=None):
    """Particles under `root`: UsdGeom.Points and precipitation instancers (windy leaves)."""
    t = _time(time)
    cache = UsdGeom.XformCache(t)
    out = []
    for prim in _gprims(stage, root, t):
        if not prim.IsA(UsdGeom.Points):
            continue
        pts = UsdGeom.Points(prim)
        positions = np.asarray(pts.GetPointsAttr().Get(t) or [], dtype=np.float64).reshape(-1, 3)
        widths = np.asarray(pts.GetWidthsAttr().Get(t) or [], dtype=np.float32)
        if len(widths) != len(positions):
            widths = np.full(len(positions), widths[0] if len(widths) else 0.0, dtype=np.float32)
        ids = pts.GetIdsAttr().Get(t)
        ids = np.asarray(ids, dtype=np.int64) if ids is not None and len(ids) == len(positions) \
            else np.arange(len(positions), dtype=np.int64)
        m = np.array(cache.GetLocalToWorldTransform(prim), dtype=np.float64)
        world = _world(positions, m).astype(np.float32, copy=False)
        out.append(Points(str(prim.GetPath()), world, widths, ids, _labels(prim)[0]))
    return out + _instanced_particles(stage, root, time)


def volumes(stage, root, time=None):
    """UsdVol.Volume prims under `root`, each field with its resolved file and grid name."""
    from pxr import UsdVol

    t = _time(time)
    cache = UsdGeom.XformCache(t)
    out = []
    for prim in _gprims(stage, root, t):
        if not prim.IsA(UsdVol.Volume):
            continue
        fields = []
        for name, path in UsdVol.Volume(prim).GetFieldPaths().items():
            asset = UsdVol.OpenVDBAsset(stage.GetPrimAtPath(path))
            if not asset:
                continue
            file = asset.GetFilePathAttr().Get(t)
            grid = asset.GetFieldNameAttr().Get(t) or name
            fields.append(VolumeField(str(name), file.resolvedPath if file else "", str(grid)))
        m = cache.GetLocalToWorldTransform(prim)
        params = {a.GetName()[len("strata:volume:"):]: float(a.Get(t)) for a in prim.GetAttributes()
                  if a.GetName().startswith("strata:volume:") and isinstance(a.Get(t), (int, float))}
        out.append(Volume(str(prim.GetPath()), _rows(m), fields, _labels(prim)[0], params))
    return out


def _prims_below(start):
    """The prims from `start` down, the pseudo-root left out (it has no properties to ask for)."""
    return [p for p in (Usd.PrimRange(start) if start else []) if not p.IsPseudoRoot()]


def _api_value(prim, schema, name):
    """A property of an API schema: its authored value, else the schema's fallback
    (schemas/schema.usda states it once for every reader), else None."""
    attr = prim.GetAttribute(name)
    if attr and attr.HasAuthoredValue():
        return attr.Get()
    definition = Usd.SchemaRegistry().FindAppliedAPIPrimDefinition(schema)
    return definition.GetAttributeFallbackValue(name) if definition else None


def fogs(stage, root):
    """Prims carrying height fog (StrataFogAPI), unauthored values at the schema's fallbacks."""
    out = []
    start = stage.GetPrimAtPath(root)
    for prim in _prims_below(start):
        density = prim.GetAttribute("strata:fog:density")
        if density and density.HasAuthoredValue() and _is_rendered(prim):
            values = (_api_value(prim, "StrataFogAPI", "strata:fog:" + n)
                      for n in ("density", "falloffHeight", "baseAltitude"))
            out.append(Fog(str(prim.GetPath()), *(float(v) for v in values)))
    return out


def waters(stage, root):
    """Prims carrying a water medium (`strata:water:*`), shown or not (waves may hide the
    flat water whose medium they share), the level being the highest point of the prim in
    world space."""
    out = []
    start = stage.GetPrimAtPath(root)
    cache = UsdGeom.XformCache()
    for prim in _prims_below(start):
        absorption = prim.GetAttribute("strata:water:absorption")
        if not (absorption and absorption.HasAuthoredValue()):
            continue
        scattering = _api_value(prim, "StrataWaterMediumAPI", "strata:water:scattering")
        points = UsdGeom.PointBased(prim).GetPointsAttr().Get() if prim.IsA(UsdGeom.PointBased) else None
        if not points:
            continue
        m = cache.GetLocalToWorldTransform(prim)
        level = max(m.Transform(p)[2] for p in points)
        out.append(Water(str(prim.GetPath()), float(level), tuple(float(c) for c in absorption.Get()),
                         tuple(float(c) for c in scattering)))
    return out


def _is_precipitation(prim):
    """Particles the weather layer writes (rain, snow, dust, windy leaves)."""
    return prim.HasAPI("StrataPrecipitationAPI") or prim.HasAttribute("strata:precipitation:kind")


def instancers(stage, root, time=None, precipitation=False):
    """PointInstancers under `root`: prototype meshes in prototype space plus instance
    transforms (world, row-major, row-vector convention like USD), ids and proto indices;
    instances hidden through invisibleIds are left out. Also the instancer's class and
    generator. Precipitation instancers (windy leaves) only with `precipitation`, and then
    only they: they are particles, which ground truth leaves out unless asked."""
    t = _time(time)
    out = []
    start = stage.GetPrimAtPath(root)
    if not start:
        return out
    cache = UsdGeom.XformCache(t)
    for prim in Usd.PrimRange(start):
        if not prim.IsA(UsdGeom.PointInstancer) or not _is_rendered(prim, t):
            continue
        if _is_precipitation(prim) != precipitation:
            continue
        pi = UsdGeom.PointInstancer(prim)
        protos = []
        for target in pi.GetPrototypesRel().GetForwardedTargets():
            proto = stage.GetPrimAtPath(target)
            parts = []
            for sub in Usd.PrimRange(proto, Usd.TraverseInstanceProxies()):
                if sub.IsA(UsdGeom.Gprim) and _is_rendered(sub, t):
                    arrays = _mesh_arrays(sub, t)
                    if arrays is None:
                        continue
                    rel = np.array(cache.ComputeRelativeTransform(sub, proto)[0], dtype=np.float64)
                    parts.append(MeshPart(_world(arrays[0], rel).astype(np.float32, copy=False), arrays[1]))
            protos.append(Prototype(str(target), parts))
        indices = np.asarray(pi.GetProtoIndicesAttr().Get(t) or [], dtype=np.int32)
        ids = np.asarray(pi.GetIdsAttr().Get(t) or range(len(indices)), dtype=np.int64)
        mask = np.asarray(pi.ComputeMaskAtTime(t) or [True] * len(indices), dtype=bool)
        # The transforms already leave out the instances the mask hides.
        xforms = pi.ComputeInstanceTransformsAtTime(t, t)
        world = np.array(cache.GetLocalToWorldTransform(prim), dtype=np.float64)
        mats = np.array(xforms, dtype=np.float64).reshape(-1, 4, 4) @ world
        out.append(Instancer(str(prim.GetPath()), protos, indices[mask], mats.reshape(-1, 16), ids[mask],
                             *_labels(prim)))
    return out


def _instanced_particles(stage, root, time):
    """Precipitation instancers as particles at their centres, a particle's width being its
    prototype's largest side times its scale."""
    out = []
    for inst in instancers(stage, root, time, precipitation=True):
        sizes = np.array([max((np.ptp(part.points, axis=0).max() for part in proto.parts), default=0.0)
                          for proto in inst.prototypes] + [0.0], dtype=np.float64)
        m = inst.transforms.reshape(-1, 4, 4)
        scale = np.linalg.norm(m[:, 0, :3], axis=1)
        widths = (scale * sizes[np.clip(inst.proto_indices, -1, len(inst.prototypes) - 1)]).astype(np.float32)
        out.append(Points(inst.path, m[:, 3, :3].astype(np.float32), widths, inst.ids, inst.semantic_class))
    return out
