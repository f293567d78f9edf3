"""Authoring layers: the layer writer, the scene's root layer and empty layers."""

import os

import numpy as np
from pxr import Gf, Sdf, Usd, UsdGeom, UsdLux, UsdRender, UsdSemantics, UsdShade, UsdSkel, Vt

from strata_usd.env import BadPrim

# Stage metadata every Strata layer carries (DESIGN.md, USD conventions).
UP_AXIS = UsdGeom.Tokens.z
METERS_PER_UNIT = 1.0
DEFAULT_PRIM = "World"

# USD camera lengths are in tenths of a scene unit: millimetres / 100 in a metres stage.
MM_PER_CAMERA_UNIT = 100.0


class LayerWriter:
    """Authors one layer in memory; `save` exports it atomically to its final path."""

    def __init__(self, path, fps):
        self.path = path
        self.layer = _layer_at(path)
        self.stage = Usd.Stage.Open(self.layer)
        UsdGeom.SetStageUpAxis(self.stage, UP_AXIS)
        UsdGeom.SetStageMetersPerUnit(self.stage, METERS_PER_UNIT)
        self.stage.SetFramesPerSecond(fps)
        self.stage.SetTimeCodesPerSecond(fps)
        self.layer.defaultPrim = DEFAULT_PRIM

    def prim(self, path):
        prim = self.stage.GetPrimAtPath(path)
        if not prim:
            raise ValueError(f"no prim at {path}")
        return prim

    def define(self, path, type_name, kind):
        prim = self.stage.DefinePrim(path, type_name)
        if kind:
            Usd.ModelAPI(prim).SetKind(kind)

    def set_default_prim(self, name):
        self.layer.defaultPrim = name

    def over(self, path):
        self.stage.OverridePrim(path)

    def xform_ops(self, path, translate, rotate_xyz, scale):
        xf = UsdGeom.Xformable(self.prim(path))
        xf.ClearXformOpOrder()
        xf.AddTranslateOp().Set(Gf.Vec3d(*translate))
        xf.AddRotateXYZOp().Set(Gf.Vec3f(*rotate_xyz))
        if scale is not None:
            xf.AddScaleOp().Set(Gf.Vec3f(*scale))

    def xform_samples(self, path, samples):
        """Time-sampled translate / rotateXYZ / scale: [(time, translate, rotate, scale)]."""
        xf = UsdGeom.Xformable(self.prim(path))
        xf.ClearXformOpOrder()
        translate, rotate = xf.AddTranslateOp(), xf.AddRotateXYZOp()
        scale = xf.AddScaleOp() if samples[0][3] is not None else None
        for time, t, r, s in samples:
            translate.Set(Gf.Vec3d(*t), time)
            rotate.Set(Gf.Vec3f(*r), time)
            if scale is not None:
                scale.Set(Gf.Vec3f(*s), time)

    def reference(self, path, asset_path, instanceable):
        prim = self.prim(path)
        prim.GetReferences().AddReference(asset_path)
        if instanceable:
            prim.SetInstanceable(True)

    def mesh(self, path, points, triangles, normals, colors, uvs, attr_names, attr_values):
        mesh = self._polygon_mesh(path, points, np.full(len(triangles), 3, dtype=np.int32),
                                  triangles.reshape(-1), normals)
        primvars = UsdGeom.PrimvarsAPI(mesh)
        if colors is not None:
            pv = primvars.CreatePrimvar("displayColor", Sdf.ValueTypeNames.Color3fArray, UsdGeom.Tokens.vertex)
            pv.Set(Vt.Vec3fArray.FromNumpy(colors))
        if uvs is not None:
            pv = primvars.CreatePrimvar("st", Sdf.ValueTypeNames.TexCoord2fArray, UsdGeom.Tokens.vertex)
            pv.Set(Vt.Vec2fArray.FromNumpy(uvs))
        for name, values in zip(attr_names, attr_values):
            pv = primvars.CreatePrimvar(name, Sdf.ValueTypeNames.FloatArray, UsdGeom.Tokens.vertex)
            pv.Set(Vt.FloatArray.FromNumpy(values))

    def _polygon_mesh(self, path, points, counts, indices, normals):
        """A polygon mesh, not subdivided, right-handed, with its extent and optional vertex
        normals: what `mesh` and `skinned_mesh` share."""
        mesh = UsdGeom.Mesh.Define(self.stage, path)
        pts = Vt.Vec3fArray.FromNumpy(points)
        mesh.CreatePointsAttr(pts)
        mesh.CreateFaceVertexCountsAttr(Vt.IntArray.FromNumpy(counts))
        mesh.CreateFaceVertexIndicesAttr(Vt.IntArray.FromNumpy(indices))
        mesh.CreateSubdivisionSchemeAttr(UsdGeom.Tokens.none)
        mesh.CreateOrientationAttr(UsdGeom.Tokens.rightHanded)
        mesh.CreateExtentAttr(UsdGeom.PointBased.ComputeExtent(pts))
        if normals is not None:
            mesh.CreateNormalsAttr(Vt.Vec3fArray.FromNumpy(normals))
            mesh.SetNormalsInterpolation(UsdGeom.Tokens.vertex)
        return mesh

    def hide(self, path):
        UsdGeom.Imageable(self.stage.OverridePrim(path)).CreateVisibilityAttr(UsdGeom.Tokens.invisible)

    def double_sided(self, path):
        UsdGeom.Mesh(self.prim(path)).CreateDoubleSidedAttr(True)

    def point_instancer(self, path, prototypes, proto_indices, positions, orientations, scales, ids, invisible_ids):
        pi = UsdGeom.PointInstancer.Define(self.stage, path)
        pi.CreatePrototypesRel().SetTargets([Sdf.Path(p) for p in prototypes])
        pi.CreateProtoIndicesAttr(Vt.IntArray.FromNumpy(proto_indices))
        pi.CreatePositionsAttr(Vt.Vec3fArray.FromNumpy(positions))
        pi.CreateOrientationsAttr(Vt.QuathArray.FromNumpy(orientations.astype(np.float16)))
        pi.CreateScalesAttr(Vt.Vec3fArray.FromNumpy(scales))
        pi.CreateIdsAttr(Vt.Int64Array.FromNumpy(ids))
        if len(invisible_ids):
            pi.CreateInvisibleIdsAttr(Vt.Int64Array.FromNumpy(invisible_ids))

    def point_instancer_samples(self, path, prototypes, samples):
        """An animated instancer: [(time, (proto indices, positions, orientations (x, y, z, w),
        scales, velocities, ids))]; the first sample is also the default value."""
        pi = UsdGeom.PointInstancer.Define(self.stage, path)
        pi.CreatePrototypesRel().SetTargets([Sdf.Path(p) for p in prototypes])
        attrs = (pi.CreateProtoIndicesAttr(), pi.CreatePositionsAttr(), pi.CreateOrientationsAttr(),
                 pi.CreateScalesAttr(), pi.CreateVelocitiesAttr(), pi.CreateIdsAttr())
        rows = []
        for time, (indices, positions, orientations, scales, velocities, ids) in samples:
            rows.append((time, (Vt.IntArray.FromNumpy(indices), Vt.Vec3fArray.FromNumpy(positions),
                                Vt.QuathArray.FromNumpy(orientations.astype(np.float16)), Vt.Vec3fArray.FromNumpy(scales),
                                Vt.Vec3fArray.FromNumpy(velocities), Vt.Int64Array.FromNumpy(ids))))
        _set_samples(attrs, rows)

    def points(self, path, samples):
        """Particles: [(time, (positions, widths, velocities, ids))]; the first sample is also
        the default value."""
        pts = UsdGeom.Points.Define(self.stage, path)
        attrs = (pts.CreatePointsAttr(), pts.CreateWidthsAttr(), pts.CreateVelocitiesAttr(), pts.CreateIdsAttr(),
                 pts.CreateExtentAttr())
        pts.SetWidthsInterpolation(UsdGeom.Tokens.vertex)
        rows = []
        for time, (positions, widths, velocities, ids) in samples:
            p = Vt.Vec3fArray.FromNumpy(positions)
            rows.append((time, (p, Vt.FloatArray.FromNumpy(widths), Vt.Vec3fArray.FromNumpy(velocities),
                                Vt.Int64Array.FromNumpy(ids), UsdGeom.PointBased.ComputeExtent(p))))
        _set_samples(attrs, rows)

    def mesh_point_samples(self, path, samples):
        """An animated mesh surface: [(time, points, normals, primvar names, their values)],
        the first also as default."""
        mesh = UsdGeom.Mesh(self.prim(path))
        primvars = UsdGeom.PrimvarsAPI(mesh)
        names = samples[0][3] if samples else []
        attrs = [mesh.GetPointsAttr(), mesh.GetNormalsAttr(), mesh.GetExtentAttr()]
        attrs += [primvars.CreatePrimvar(n, Sdf.ValueTypeNames.FloatArray, UsdGeom.Tokens.vertex).GetAttr()
                  for n in names]
        rows = []
        for time, points, normals, sample_names, values in samples:
            if list(sample_names) != list(names):
                raise ValueError(f"{path} at {time}: primvars {list(sample_names)} differ from {list(names)}")
            p = Vt.Vec3fArray.FromNumpy(points)
            rows.append((time, (p, Vt.Vec3fArray.FromNumpy(normals), UsdGeom.PointBased.ComputeExtent(p),
                                *(Vt.FloatArray.FromNumpy(v) for v in values))))
        _set_samples(attrs, rows)

    def mesh_samples(self, path, samples):
        """A mesh whose topology may change at every time (a liquid surface): [(time, points,
        triangles, normals, velocities, primvar names, their values, st or None)], the first
        also as default."""
        mesh = UsdGeom.Mesh.Define(self.stage, path)
        mesh.CreateSubdivisionSchemeAttr(UsdGeom.Tokens.none)
        mesh.CreateOrientationAttr(UsdGeom.Tokens.rightHanded)
        primvars = UsdGeom.PrimvarsAPI(mesh)
        names = samples[0][5] if samples else []
        attrs = [mesh.CreatePointsAttr(), mesh.CreateFaceVertexCountsAttr(), mesh.CreateFaceVertexIndicesAttr(),
                 mesh.CreateNormalsAttr(), mesh.CreateVelocitiesAttr(), mesh.CreateExtentAttr()]
        mesh.SetNormalsInterpolation(UsdGeom.Tokens.vertex)
        attrs += [primvars.CreatePrimvar(n, Sdf.ValueTypeNames.FloatArray, UsdGeom.Tokens.vertex).GetAttr()
                  for n in names]
        with_st = bool(samples) and samples[0][7] is not None
        if with_st:
            attrs.append(primvars.CreatePrimvar("st", Sdf.ValueTypeNames.TexCoord2fArray,
                                                UsdGeom.Tokens.vertex).GetAttr())
        rows = []
        for time, points, triangles, normals, velocities, sample_names, values, st in samples:
            if list(sample_names) != list(names):
                raise ValueError(f"{path} at {time}: primvars {list(sample_names)} differ from {list(names)}")
            p = Vt.Vec3fArray.FromNumpy(points)
            counts = Vt.IntArray.FromNumpy(np.full(len(triangles), 3, dtype=np.int32))
            rows.append((time, (p, counts, Vt.IntArray.FromNumpy(triangles.reshape(-1)),
                                Vt.Vec3fArray.FromNumpy(normals), Vt.Vec3fArray.FromNumpy(velocities),
                                UsdGeom.PointBased.ComputeExtent(p), *(Vt.FloatArray.FromNumpy(v) for v in values),
                                *([Vt.Vec2fArray.FromNumpy(st)] if with_st else []))))
        _set_samples(attrs, rows)

    def volume(self, path, fields):
        """A Volume with an OpenVDBAsset child per (field name, file path)."""
        from pxr import UsdVol

        vol = UsdVol.Volume.Define(self.stage, path)
        for name, file_path in fields:
            asset = UsdVol.OpenVDBAsset.Define(self.stage, f"{path}/{name}")
            asset.CreateFilePathAttr(Sdf.AssetPath(file_path))
            asset.CreateFieldNameAttr(name)
            vol.CreateFieldRelationship(name, asset.GetPath())

    def camera(self, path, focal_length_mm, h_aperture_mm, v_aperture_mm, near, far, focus_distance):
        cam = UsdGeom.Camera.Define(self.stage, path)
        cam.CreateProjectionAttr(UsdGeom.Tokens.perspective)
        cam.CreateFocalLengthAttr(focal_length_mm / MM_PER_CAMERA_UNIT)
        cam.CreateHorizontalApertureAttr(h_aperture_mm / MM_PER_CAMERA_UNIT)
        cam.CreateVerticalApertureAttr(v_aperture_mm / MM_PER_CAMERA_UNIT)
        cam.CreateClippingRangeAttr(Gf.Vec2f(near, far))
        if focus_distance > 0:
            cam.CreateFocusDistanceAttr(focus_distance)

    def render_settings(self, path, camera_path, width, height):
        settings = UsdRender.Settings.Define(self.stage, path)
        settings.CreateCameraRel().SetTargets([Sdf.Path(camera_path)])
        settings.CreateResolutionAttr(Gf.Vec2i(width, height))
        settings.CreatePixelAspectRatioAttr(1.0)
        self.layer.GetPrimAtPath("/").SetInfo("renderSettingsPrimPath", path)

    def render_products(self, settings_path, products):
        """A UsdRender.Product per (path, camera path, product name), listed in that order by
        the settings' `products`: how UsdRender names several cameras to render."""
        settings = UsdRender.Settings(self.prim(settings_path))
        for path, camera_path, name in products:
            product = UsdRender.Product.Define(self.stage, path)
            product.CreateCameraRel().SetTargets([Sdf.Path(camera_path)])
            product.CreateProductNameAttr(name)
        settings.CreateProductsRel().SetTargets([Sdf.Path(p[0]) for p in products])

    def distant_light(self, path, intensity, angle_deg, color):
        light = UsdLux.DistantLight.Define(self.stage, path)
        light.CreateIntensityAttr(intensity)
        light.CreateAngleAttr(angle_deg)
        light.CreateColorAttr(Gf.Vec3f(*color))

    def sphere_light(self, path, intensity, radius, color):
        light = UsdLux.SphereLight.Define(self.stage, path)
        light.CreateIntensityAttr(intensity)
        light.CreateRadiusAttr(radius)
        light.CreateColorAttr(Gf.Vec3f(*color))

    def dome_light(self, path, intensity, color):
        light = UsdLux.DomeLight.Define(self.stage, path)
        light.CreateIntensityAttr(intensity)
        light.CreateColorAttr(Gf.Vec3f(*color))

    def apply_api(self, path, schema, attrs, rels):
        """Applies a (codeless) API schema and sets its attributes by name."""
        prim = self.prim(path)
        if not prim.ApplyAPI(schema):
            raise ValueError(f"cannot apply {schema} to {path}: is the schema registered?")
        for name, type_name, value in attrs:
            set_attr(prim, name, type_name, value)
        for name, target in rels:
            prim.CreateRelationship(name, custom=False).SetTargets([Sdf.Path(target)])

    def set_attrs(self, path, attrs):
        prim = self.prim(path)
        for name, type_name, value in attrs:
            set_attr(prim, name, type_name, value)

    def semantic_label(self, path, label):
        labels = UsdSemantics.LabelsAPI.Apply(self.prim(path), "class")
        labels.CreateLabelsAttr([label])

    def preview_material(self, path, diffuse, roughness, metallic, emissive, color_primvar, textures=None):
        material = UsdShade.Material.Define(self.stage, path)
        surface = UsdShade.Shader.Define(self.stage, path + "/PreviewSurface")
        surface.CreateIdAttr("UsdPreviewSurface")
        surface.CreateInput("metallic", Sdf.ValueTypeNames.Float).Set(metallic)
        if any(emissive):
            surface.CreateInput("emissiveColor", Sdf.ValueTypeNames.Color3f).Set(Gf.Vec3f(*emissive))
        diffuse_input = surface.CreateInput("diffuseColor", Sdf.ValueTypeNames.Color3f)
        rough_input = surface.CreateInput("roughness", Sdf.ValueTypeNames.Float)
        if textures:
            self._textured(path, surface, diffuse_input, rough_input, diffuse, roughness, *textures)
        elif color_primvar:
            rough_input.Set(roughness)
            reader = UsdShade.Shader.Define(self.stage, path + "/ColorReader")
            reader.CreateIdAttr("UsdPrimvarReader_float3")
            reader.CreateInput("varname", Sdf.ValueTypeNames.String).Set(color_primvar)
            reader.CreateInput("fallback", Sdf.ValueTypeNames.Float3).Set(Gf.Vec3f(*diffuse))
            diffuse_input.ConnectToSource(reader.ConnectableAPI(), "result", UsdShade.AttributeType.Output,
                                          Sdf.ValueTypeNames.Float3)
        else:
            rough_input.Set(roughness)
            diffuse_input.Set(Gf.Vec3f(*diffuse))
        material.CreateSurfaceOutput().ConnectToSource(surface.ConnectableAPI(), "surface")

    def _textured(self, path, surface, diffuse_input, rough_input, diffuse, roughness, diffuse_file,
                  rough_file, normal_file, tile):
        """st -> UsdTransform2d (1 / tile) -> three UsdUVTextures: diffuse (sRGB), roughness
        and a tangent-space normal map (raw, scale 2 bias -1, as the spec has it)."""
        st = UsdShade.Shader.Define(self.stage, path + "/StReader")
        st.CreateIdAttr("UsdPrimvarReader_float2")
        st.CreateInput("varname", Sdf.ValueTypeNames.String).Set("st")
        st_out = st.CreateOutput("result", Sdf.ValueTypeNames.Float2)
        scale = UsdShade.Shader.Define(self.stage, path + "/Tile")
        scale.CreateIdAttr("UsdTransform2d")
        scale.CreateInput("in", Sdf.ValueTypeNames.Float2).ConnectToSource(st_out)
        scale.CreateInput("scale", Sdf.ValueTypeNames.Float2).Set(Gf.Vec2f(1.0 / tile, 1.0 / tile))
        uv = scale.CreateOutput("result", Sdf.ValueTypeNames.Float2)

        def texture(name, file, color_space, fallback):
            t = UsdShade.Shader.Define(self.stage, path + "/" + name)
            t.CreateIdAttr("UsdUVTexture")
            t.CreateInput("file", Sdf.ValueTypeNames.Asset).Set(Sdf.AssetPath(file))
            t.CreateInput("st", Sdf.ValueTypeNames.Float2).ConnectToSource(uv)
            t.CreateInput("wrapS", Sdf.ValueTypeNames.Token).Set("repeat")
            t.CreateInput("wrapT", Sdf.ValueTypeNames.Token).Set("repeat")
            t.CreateInput("sourceColorSpace", Sdf.ValueTypeNames.Token).Set(color_space)
            t.CreateInput("fallback", Sdf.ValueTypeNames.Float4).Set(Gf.Vec4f(*fallback))
            return t

        d = texture("DiffuseTexture", diffuse_file, "sRGB", tuple(diffuse) + (1.0,))
        diffuse_input.ConnectToSource(d.CreateOutput("rgb", Sdf.ValueTypeNames.Float3))
        r = texture("RoughnessTexture", rough_file, "raw", (roughness,) * 3 + (1.0,))
        rough_input.ConnectToSource(r.CreateOutput("r", Sdf.ValueTypeNames.Float))
        n = texture("NormalTexture", normal_file, "raw", (0.5, 0.5, 1.0, 1.0))
        n.CreateInput("scale", Sdf.ValueTypeNames.Float4).Set(Gf.Vec4f(2.0, 2.0, 2.0, 1.0))
        n.CreateInput("bias", Sdf.ValueTypeNames.Float4).Set(Gf.Vec4f(-1.0, -1.0, -1.0, 0.0))
        surface.CreateInput("normal", Sdf.ValueTypeNames.Normal3f).ConnectToSource(
            n.CreateOutput("rgb", Sdf.ValueTypeNames.Float3))

    def material_subset(self, mesh_path, name, faces, material_path):
        self._face_subset(UsdGeom.Mesh(self.prim(mesh_path)), name, faces, material_path)

    def _face_subset(self, mesh, name, faces, material_path):
        """A `materialBind` GeomSubset of the mesh's faces, bound to the material if one is given."""
        subset = UsdGeom.Subset.CreateGeomSubset(mesh, name, UsdGeom.Tokens.face,
                                                 Vt.IntArray.FromNumpy(faces.astype(np.int32)),
                                                 UsdShade.Tokens.materialBind, UsdGeom.Tokens.nonOverlapping)
        if material_path:
            UsdShade.MaterialBindingAPI.Apply(subset.GetPrim()).Bind(UsdShade.Material(self.prim(material_path)))

    def skel_root(self, path):
        UsdSkel.Root.Define(self.stage, path)

    def skeleton(self, path, joints, bind, rest):
        """A Skeleton: joint paths (parents first), bind (world) and rest (joint-local)
        transforms as (n, 4, 4) float64 arrays in USD's row-vector layout."""
        tokens = Vt.TokenArray(list(joints))
        valid, reason = UsdSkel.Topology(tokens).Validate()
        if not valid:
            raise BadPrim(f"skeleton {path}: {reason}")
        skel = UsdSkel.Skeleton.Define(self.stage, path)
        skel.CreateJointsAttr(tokens)
        skel.CreateBindTransformsAttr(Vt.Matrix4dArray.FromNumpy(np.ascontiguousarray(bind)))
        skel.CreateRestTransformsAttr(Vt.Matrix4dArray.FromNumpy(np.ascontiguousarray(rest)))

    def skel_animation(self, path, joints, samples):
        """A SkelAnimation: [(time, translations (n, 3), rotations (n, 4) x y z w, scales (n, 3))],
        joint-local; the first sample is also the default value."""
        anim = UsdSkel.Animation.Define(self.stage, path)
        anim.CreateJointsAttr(Vt.TokenArray(list(joints)))
        attrs = (anim.CreateTranslationsAttr(), anim.CreateRotationsAttr(), anim.CreateScalesAttr())
        rows = [(time, (Vt.Vec3fArray.FromNumpy(t), Vt.QuatfArray.FromNumpy(r),
                        Vt.Vec3hArray.FromNumpy(s.astype(np.float16)))) for time, t, r, s in samples]
        _set_samples(attrs, rows)
        if len(rows) == 1:
            # A still's pose is a time sample too: Blender's importer builds an action only from
            # time samples, and without one it leaves the armature at rest.
            time, values = rows[0]
            for attr, value in zip(attrs, values):
                attr.Set(value, time)

    def animation_source(self, skeleton_path, animation_path):
        binding = UsdSkel.BindingAPI.Apply(self.prim(skeleton_path))
        binding.CreateAnimationSourceRel().SetTargets([Sdf.Path(animation_path)])

    def skinned_mesh(self, path, points, counts, indices, normals, uvs, joint_indices, joint_weights, element_size,
                     geom_bind, skeleton_path, extras):
        """A polygon mesh skinned by UsdSkel (linear blend): joint influences (`element_size`
        per vertex, or one block for all: a rigid binding), its geomBindTransform (row-vector
        4x4), vertex normals, face-varying `st`; `extras` = (a materialBind GeomSubset per
        (name, faces, material or None), more float3 vertex primvars as (name, values), and
        GeomSubsets of family `part` partitioning the faces by part, as (name, faces))."""
        subsets, vertex_primvars, parts = extras
        mesh = self._polygon_mesh(path, points, counts, indices, normals)
        if uvs is not None:
            pv = UsdGeom.PrimvarsAPI(mesh).CreatePrimvar("st", Sdf.ValueTypeNames.TexCoord2fArray,
                                                         UsdGeom.Tokens.faceVarying)
            pv.Set(Vt.Vec2fArray.FromNumpy(uvs))
        binding = UsdSkel.BindingAPI.Apply(mesh.GetPrim())
        binding.CreateSkeletonRel().SetTargets([Sdf.Path(skeleton_path)])
        # One block of influences for every point: UsdSkel's rigid (constant) binding.
        constant = len(joint_indices) == element_size and len(points) != 1
        binding.CreateJointIndicesPrimvar(constant, element_size).Set(Vt.IntArray.FromNumpy(joint_indices))
        binding.CreateJointWeightsPrimvar(constant, element_size).Set(Vt.FloatArray.FromNumpy(joint_weights))
        binding.CreateGeomBindTransformAttr(Gf.Matrix4d(np.asarray(geom_bind, dtype=np.float64).tolist()))
        for name, faces, material_path in subsets:
            self._face_subset(mesh, name, faces, material_path)
        for name, faces in parts:
            UsdGeom.Subset.CreateGeomSubset(mesh, name, UsdGeom.Tokens.face,
                                            Vt.IntArray.FromNumpy(faces.astype(np.int32)), "part",
                                            UsdGeom.Tokens.partition)
        for name, values in vertex_primvars:
            pv = UsdGeom.PrimvarsAPI(mesh).CreatePrimvar(name, Sdf.ValueTypeNames.Float3Array, UsdGeom.Tokens.vertex)
            pv.Set(Vt.Vec3fArray.FromNumpy(values))

    def skinned_curves(self, path, points, counts, widths, joint_indices, joint_weights, element_size, skeleton_path,
                       colors):
        """Linear BasisCurves (hair) skinned by UsdSkel like a mesh: `element_size` influences per
        point, vertex `widths`, and a displayColor for renderers' hair shaders, constant (one
        colour) or uniform (one per curve)."""
        curves = UsdGeom.BasisCurves.Define(self.stage, path)
        pts = Vt.Vec3fArray.FromNumpy(points)
        curves.CreatePointsAttr(pts)
        curves.CreateCurveVertexCountsAttr(Vt.IntArray.FromNumpy(counts))
        curves.CreateTypeAttr(UsdGeom.Tokens.linear)
        curves.CreateWidthsAttr(Vt.FloatArray.FromNumpy(widths))
        curves.SetWidthsInterpolation(UsdGeom.Tokens.vertex)
        curves.CreateExtentAttr(UsdGeom.Curves.ComputeExtent(pts, Vt.FloatArray.FromNumpy(widths)))
        per_curve = len(colors) > 1
        curves.CreateDisplayColorPrimvar(UsdGeom.Tokens.uniform if per_curve else UsdGeom.Tokens.constant).Set(
            Vt.Vec3fArray.FromNumpy(colors))
        binding = UsdSkel.BindingAPI.Apply(curves.GetPrim())
        binding.CreateSkeletonRel().SetTargets([Sdf.Path(skeleton_path)])
        binding.CreateJointIndicesPrimvar(False, element_size).Set(Vt.IntArray.FromNumpy(joint_indices))
        binding.CreateJointWeightsPrimvar(False, element_size).Set(Vt.FloatArray.FromNumpy(joint_weights))
        binding.CreateGeomBindTransformAttr(Gf.Matrix4d(1.0))

    def bind_material(self, path, material_path):
        prim = self.prim(path)
        UsdShade.MaterialBindingAPI.Apply(prim).Bind(UsdShade.Material(self.prim(material_path)))

    def save(self, tmp_path):
        """Exports to `tmp_path`; the Rust side renames it over the final path."""
        if not self.layer.Export(tmp_path):
            raise IOError(f"cannot write {tmp_path}")


def _set_samples(attrs, rows):
    """Each attribute's value per time, rows = [(time, values in attrs' order)]: the first row
    is also the default value (readers that ask for no time see the first frame), and a single
    row is only the default (a still layer has no time samples)."""
    for k, (time, values) in enumerate(rows):
        for attr, value in zip(attrs, values):
            if k == 0:
                attr.Set(value)
            if len(rows) > 1:
                attr.Set(value, time)


def _layer_at(path):
    """An empty in-memory layer whose identifier is its destination, so that relative asset
    paths resolve as they will once it is written. A layer of that name that this process
    already holds is emptied and reused: it is about to be replaced anyway."""
    layer = Sdf.Layer.Find(path)
    if layer:
        layer.Clear()
        return layer
    ext = os.path.splitext(path)[1].lstrip(".")
    return Sdf.Layer.New(Sdf.FileFormat.FindByExtension(ext), path)


_VALUE_TYPES = {
    "token": Sdf.ValueTypeNames.Token,
    "string": Sdf.ValueTypeNames.String,
    "int": Sdf.ValueTypeNames.Int,
    "int64": Sdf.ValueTypeNames.Int64,
    "uint64": Sdf.ValueTypeNames.UInt64,
    "float": Sdf.ValueTypeNames.Float,
    "double": Sdf.ValueTypeNames.Double,
    "bool": Sdf.ValueTypeNames.Bool,
    "color3f": Sdf.ValueTypeNames.Color3f,
    "vector3f": Sdf.ValueTypeNames.Vector3f,
}


def set_attr(prim, name, type_name, value):
    attr = prim.GetAttribute(name)
    if not attr:
        attr = prim.CreateAttribute(name, _VALUE_TYPES[type_name], custom=False, variability=Sdf.VariabilityUniform)
    attr.Set(Gf.Vec3f(*value) if type_name in ("color3f", "vector3f") else value)


def write_root(path, tmp_path, sublayers, fps, start, end, render_settings):
    """The scene's root layer: metadata and the sub-layer stack only."""
    # Authored at the Sdf level: no stage is composed, so nothing tries to open the
    # sub-layers (some are written after the root).
    layer = Sdf.Layer.CreateAnonymous("scene.usda")
    layer.subLayerPaths = sublayers
    layer.defaultPrim = DEFAULT_PRIM
    root = layer.pseudoRoot
    root.SetInfo(UsdGeom.Tokens.upAxis, UP_AXIS)
    root.SetInfo(UsdGeom.Tokens.metersPerUnit, METERS_PER_UNIT)
    layer.framesPerSecond = fps
    layer.timeCodesPerSecond = fps
    layer.startTimeCode = start
    layer.endTimeCode = end
    if render_settings:
        # Renderers read this from the root layer only.
        root.SetInfo("renderSettingsPrimPath", render_settings)
    if not layer.Export(tmp_path):
        raise IOError(f"cannot write {tmp_path}")


def write_empty_layer(tmp_path, documentation):
    layer = Sdf.Layer.CreateAnonymous(os.path.basename(tmp_path))
    layer.documentation = documentation
    if not layer.Export(tmp_path):
        raise IOError(f"cannot write {tmp_path}")
