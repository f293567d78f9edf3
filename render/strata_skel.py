"""UsdSkel skeletons and BasisCurves hair in the render.

Blender 5.0.1's importer (import_skeletons, import_curves: on by default) already builds a
Skeleton as an Armature object (one bone per joint, named by the joint path's last element),
each skinned Mesh with an Armature modifier and one vertex group per joint, and the
SkelAnimation as an Action on the armature (LINEAR keys at its time samples); the mesh keeps
its material bindings and GeomSubsets. Measured against UsdSkel.BakeSkinning
(crates/render/tests/skel.rs): within 3e-7 m at the samples, 1.5e-4 m a quarter frame between
them (Blender lerps quaternion components where USD slerps). What it gets wrong, each checked
or fixed here:

- Bones are named by the joint's last path element: two joints with the same last element
  ("root/leg_l/foot", "root/leg_r/foot") share one vertex group and one bone's channels, and
  the mesh poses wrong by decimetres, silently. `fix_skeletons` raises, naming them.
- A BasisCurves prim's material binding is dropped (the material is not even imported) and
  Cycles renders the hair with the default grey surface: `fix_curves` gives each curves
  object a Principled Hair BSDF of its bound UsdPreviewSurface's diffuseColor (or of its
  displayColor primvar, which imports as a curve or point attribute).
- Skinned BasisCurves (SkelBindingAPI) import unskinned: the joint primvars become plain
  attributes and the hair stays at its rest position (and Blender's Armature modifier does not
  take hair curves). `skin_curves` poses them with a geometry-nodes linear blend skinning over
  the armature's bones (within 3e-7 m of BakeSkinning, as the meshes).

Widths import as the `radius` point attribute (= width / 2); other primvars as attributes on
their domain (uniform -> CURVE, vertex -> POINT); `linear` curves as POLY.
"""

import bpy

HAIR_ROUGHNESS = 0.3        # Principled Hair's own default, for hair without a roughness
HAIR_RADIAL_ROUGHNESS = 0.3
DISPLAY_COLOR = "displayColor"   # the attribute the importer makes of primvars:displayColor


def _sp():
    """strata_pipeline, which imports this module: its helpers are looked up at call time."""
    import strata_pipeline
    return strata_pipeline


def read(prim, path, t, info):
    """Skeletons, skinned meshes and curves of the stage, into info (from read_stage)."""
    from pxr import UsdGeom, UsdShade, UsdSkel
    if prim.IsA(UsdSkel.Skeleton):
        joints = [str(j) for j in (UsdSkel.Skeleton(prim).GetJointsAttr().Get() or [])]
        info["skeletons"][path] = {"joints": joints}
    elif prim.IsA(UsdGeom.Mesh) and prim.HasAPI(UsdSkel.BindingAPI):
        binding = UsdSkel.BindingAPI(prim)
        skel = binding.GetInheritedSkeleton()
        indices = binding.GetJointIndicesPrimvar()
        if skel and indices and indices.HasAuthoredValue():
            info["skinned_meshes"][path] = str(skel.GetPath())
    elif prim.IsA(UsdGeom.BasisCurves):
        # displayColor is a Gprim schema attribute: it exists unauthored on every curve.
        display = UsdGeom.PrimvarsAPI(prim).GetPrimvar("displayColor")
        curves = {"material": None, "color": None, "roughness": None,
                  "display_color": bool(display and display.HasAuthoredValue()),
                  "skin": _curve_skin(prim, t)}
        mat = UsdShade.MaterialBindingAPI(prim).ComputeBoundMaterial()[0]
        if mat:
            curves["material"] = str(mat.GetPath())
            shader = mat.ComputeSurfaceSource()[0]
            if shader and shader.GetIdAttr().Get() == "UsdPreviewSurface":
                for key, name in (("color", "diffuseColor"), ("roughness", "roughness")):
                    inp = shader.GetInput(name)
                    v = inp.Get(t) if inp else None
                    if v is not None:
                        curves[key] = tuple(float(c) for c in v) if key == "color" else float(v)
        info["curves"][path] = curves


def _curve_skin(prim, t):
    """The joint influences of skinned curves, in their skeleton's joint order, or None:
    {"skeleton", "size" (influences a point), "constant" (one set for all points), "indices",
    "weights", "geom_bind" (4x4, column vectors)}."""
    from pxr import UsdSkel
    if not prim.HasAPI(UsdSkel.BindingAPI):
        return None
    binding = UsdSkel.BindingAPI(prim)
    skel = binding.GetInheritedSkeleton()
    indices, weights = binding.GetJointIndicesPrimvar(), binding.GetJointWeightsPrimvar()
    if not skel or not indices or not indices.HasAuthoredValue() or not weights:
        return None
    joints = [str(j) for j in (skel.GetJointsAttr().Get() or [])]
    order = list(range(len(joints)))
    local = binding.GetJointsAttr().Get() if binding.GetJointsAttr() else None
    if local:   # skel:joints on the prim: its indices name these joints
        order = [joints.index(str(j)) if str(j) in joints else -1 for j in local]
    ids = [order[i] if 0 <= i < len(order) else -1 for i in indices.Get(t)]
    if min(ids, default=0) < 0:
        raise _sp().StrataError("%s: skel:jointIndices name joints that skeleton %s lacks"
                                % (prim.GetPath(), skel.GetPath()))
    gb = binding.GetGeomBindTransformAttr().Get(t) if binding.GetGeomBindTransformAttr() \
        else None
    # USD matrices are row-vector (translation in the last row); Blender's are column-vector.
    geom_bind = [[float(gb[c][r]) if gb is not None else float(r == c) for c in range(4)]
                 for r in range(4)]
    return {"skeleton": str(skel.GetPath()), "size": indices.GetElementSize(),
            "constant": indices.GetInterpolation() == "constant", "indices": ids,
            "weights": [float(w) for w in weights.Get(t)], "geom_bind": geom_bind}


def fix_skeletons(scene, ctx):
    """Checks what the importer made of each Skeleton: joints whose last path elements repeat
    (one bone and vertex group for several joints: the pose comes out wrong) raise, and so
    does a mesh bound to a skeleton that imported without an Armature modifier. Returns
    {skeleton path: {"armature", "bones", "action", "meshes"}}."""
    objects_of = _sp()._objects_of
    done = {}
    for path, skel in sorted(ctx["info"]["skeletons"].items()):
        leaves = {}
        for joint in skel["joints"]:
            leaves.setdefault(joint.rsplit("/", 1)[-1], []).append(joint)
        repeated = sorted(js for js in leaves.values() if len(js) > 1)
        if repeated:
            raise _sp().StrataError(
                "Skeleton %s: joints %s end in the same name, and Blender 5.0.1 names bones "
                "and vertex groups by that last element alone, so they would pose as one "
                "(give each joint a unique last element)" % (path, "; ".join(
                    ", ".join(js) for js in repeated)))
        armatures = objects_of(ctx, path, {"ARMATURE"})
        arm = armatures[0] if armatures else None
        action = arm.animation_data.action if arm and arm.animation_data else None
        done[path] = {"armature": arm.name if arm else None,
                      "bones": len(arm.data.bones) if arm else 0,
                      "action": action.name if action else None, "meshes": []}
    for mesh_path, skel_path in sorted(ctx["info"]["skinned_meshes"].items()):
        for obj in objects_of(ctx, mesh_path, {"MESH"}):
            if not any(m.type == "ARMATURE" and m.object for m in obj.modifiers):
                raise _sp().StrataError("mesh %s is bound to skeleton %s but imported without "
                                        "an armature: it would render unposed"
                                        % (mesh_path, skel_path))
            if skel_path in done:
                done[skel_path]["meshes"].append(mesh_path)
    return done


def hair_material(name, curves, attributes):
    """Principled Hair BSDF (direct colouring) of the curves' colour: the displayColor
    attribute when the curves' data has it, else the bound material's diffuseColor."""
    mat, b = _sp()._node_material(name)
    hair = b.node("ShaderNodeBsdfHairPrincipled", parametrization="COLOR")
    if curves["display_color"] and DISPLAY_COLOR in attributes:
        attr = b.node("ShaderNodeAttribute", attribute_name=DISPLAY_COLOR,
                      attribute_type="GEOMETRY")
        b.link(attr.outputs["Color"], hair.inputs["Color"])
    else:
        b.feed(hair.inputs["Color"], curves["color"] or (0.5, 0.5, 0.5))
    rough = curves["roughness"]
    b.feed(hair.inputs["Roughness"], HAIR_ROUGHNESS if rough is None else rough)
    b.feed(hair.inputs["Radial Roughness"], HAIR_RADIAL_ROUGHNESS)
    out = b.node("ShaderNodeOutputMaterial")
    b.link(hair.outputs["BSDF"], out.inputs["Surface"])
    b.instance_aov()
    return mat


def fix_curves(scene, ctx):
    """A hair material on every imported BasisCurves (the importer drops their binding), and
    skinned curves posed by their skeleton (skin_curves). Returns {prim path: {"object",
    "material", "curves", "points", "skinned_by"}}."""
    done = {}
    for path, curves in sorted(ctx["info"]["curves"].items()):
        for obj in _sp()._objects_of(ctx, path, {"CURVES"}):
            mat = hair_material("strata_hair_" + path.rsplit("/", 1)[-1], curves,
                                {a.name for a in obj.data.attributes})
            obj.data.materials.clear()
            obj.data.materials.append(mat)
            skin = curves["skin"]
            if skin is not None:
                skin_curves(ctx, path, obj, skin)
            done[path] = {"object": obj.name, "material": mat.name,
                          "curves": len(obj.data.curves), "points": len(obj.data.points),
                          "skinned_by": skin["skeleton"] if skin else None}
    return done


def _point_influences(path, obj, skin):
    """Per influence slot: (joints, weights), one entry a point; constant influences spread
    to every point."""
    k, n = skin["size"], len(obj.data.points)
    indices, weights = skin["indices"], skin["weights"]
    if skin["constant"]:
        indices, weights = indices[:k] * n, weights[:k] * n
    if len(indices) != n * k or len(weights) != n * k:
        raise _sp().StrataError("%s: %d joint indices and %d weights for %d points x %d "
                                "influences" % (path, len(indices), len(weights), n, k))
    return [(indices[i::k], weights[i::k]) for i in range(k)]


def skin_curves(ctx, path, obj, skin):
    """Poses skinned curves as the armature modifier poses meshes (Blender has no armature
    modifier for hair curves): a geometry-nodes modifier blends, per point, the deformation
    matrices of its joints' bones, each read through an empty that copies its bone's pose.
    In the curves object's space a joint's matrix is (curves world)^-1 x (bone's posed world)
    x (bone's rest, armature space)^-1 x geomBindTransform, the armature modifier's
    pose x rest^-1 (which matches UsdSkel's joint x bind^-1) between the two frames."""
    from mathutils import Matrix
    sp = _sp()
    arms = sp._objects_of(ctx, skin["skeleton"], {"ARMATURE"})
    if not arms:
        raise sp.StrataError("%s: skeleton %s imported without an armature"
                             % (path, skin["skeleton"]))
    arm = arms[0]
    joints = ctx["info"]["skeletons"][skin["skeleton"]]["joints"]
    influences = _point_influences(path, obj, skin)
    used = sorted({j for ids, _ in influences for j in ids})
    slot = {j: s for s, j in enumerate(used)}
    for i, (ids, ws) in enumerate(influences):
        for name, kind, values in (("strata_skin_joint_%d" % i, "INT", [slot[j] for j in ids]),
                                   ("strata_skin_weight_%d" % i, "FLOAT", ws)):
            a = obj.data.attributes.get(name) or obj.data.attributes.new(name, kind, "POINT")
            a.data.foreach_set("value", values)
    geom_bind = Matrix(skin["geom_bind"])
    collection = obj.users_collection[0]
    b = _GeometryNodes("strata_skin_" + path.rsplit("/", 1)[-1])
    matrices = []
    for j in used:
        bone = joints[j].rsplit("/", 1)[-1]
        if bone not in arm.data.bones:
            raise sp.StrataError("%s: joint %s has no bone in armature %s"
                                 % (path, joints[j], arm.name))
        empty = bpy.data.objects.new("strata_joint_%s_%s" % (obj.name, bone), None)
        empty.empty_display_size = 0.02
        collection.objects.link(empty)
        follow = empty.constraints.new("COPY_TRANSFORMS")
        follow.target, follow.subtarget = arm, bone
        info = b.node("GeometryNodeObjectInfo", transform_space="RELATIVE")
        info.inputs["Object"].default_value = empty
        rest = b.constant_matrix(arm.data.bones[bone].matrix_local.inverted() @ geom_bind)
        matrices.append(b.node("FunctionNodeMatrixMultiply",
                               links=[info.outputs["Transform"], rest]).outputs[0])
    position = b.node("GeometryNodeInputPosition").outputs[0]
    total = None
    for i in range(len(influences)):
        pick = b.node("GeometryNodeIndexSwitch", data_type="MATRIX")
        while len(pick.index_switch_items) < len(matrices):
            pick.index_switch_items.new()
        b.link(b.attribute("strata_skin_joint_%d" % i, "INT"), pick.inputs[0])
        for s, m in enumerate(matrices):
            b.link(m, pick.inputs[1 + s])
        moved = b.node("FunctionNodeTransformPoint", links=[position, pick.outputs[0]])
        term = b.node("ShaderNodeVectorMath", operation="SCALE")
        b.link(moved.outputs[0], term.inputs[0])
        b.link(b.attribute("strata_skin_weight_%d" % i, "FLOAT"), term.inputs["Scale"])
        if total is None:
            total = term.outputs[0]
        else:
            total = b.node("ShaderNodeVectorMath", operation="ADD",
                           links=[total, term.outputs[0]]).outputs[0]
    b.set_position(total)
    mod = obj.modifiers.new("strata_skin", "NODES")
    mod.node_group = b.tree
    return mod


class _GeometryNodes:
    """A geometry-nodes tree Geometry -> Set Position -> Geometry; nodes and links through the
    shader builder of strata_materials, which works on any node tree."""

    def __init__(self, name):
        import strata_materials
        self.tree = bpy.data.node_groups.new(name, "GeometryNodeTree")
        for side in ("INPUT", "OUTPUT"):
            self.tree.interface.new_socket("Geometry", in_out=side,
                                           socket_type="NodeSocketGeometry")
        self.b = strata_materials._Builder(self.tree)
        self.inp = self.b.node("NodeGroupInput")
        self.out = self.b.node("NodeGroupOutput")

    def node(self, kind, links=(), **props):
        """A node whose first inputs take `links` (sockets), in order."""
        n = self.b.node(kind, **props)
        for socket, src in zip(n.inputs, links):
            self.b.link(src, socket)
        return n

    def link(self, a, b):
        self.b.link(a, b)

    def attribute(self, name, kind):
        return self.node("GeometryNodeInputNamedAttribute", data_type=kind,
                         inputs={"Name": name}).outputs["Attribute"]

    def constant_matrix(self, m):
        """A mathutils Matrix as a Combine Matrix node (its inputs are column-major)."""
        n = self.node("FunctionNodeCombineMatrix")
        for col in range(4):
            for row in range(4):
                n.inputs[col * 4 + row].default_value = m[row][col]
        return n.outputs[0]

    def set_position(self, position):
        n = self.node("GeometryNodeSetPosition", links=[self.inp.outputs[0]])
        self.link(position, n.inputs["Position"])
        self.link(n.outputs[0], self.out.inputs[0])
