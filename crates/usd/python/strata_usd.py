"""usd-core side of strata-usd: authoring and reading layers for the Rust crate.

Rust calls these functions through pyo3 and passes geometry as numpy arrays, so that every
array crosses the language boundary in one copy, never element by element. Nothing here
decides what a scene contains; it only turns plain data into USD and back.
"""

import difflib
import os

import numpy as np
from pxr import Gf, Sdf, Tf, Usd, UsdGeom, UsdLux, UsdRender, UsdSemantics, UsdShade, UsdSkel, UsdUtils, Vt

# USD's diagnostics are collected here rather than printed: the Rust side drains them, turns
# them into one-line warnings and keeps the full text for the log.
_DIAGNOSTICS = UsdUtils.CoalescingDiagnosticDelegate()

# Stage metadata every Strata layer carries (DESIGN.md, USD conventions).
UP_AXIS = UsdGeom.Tokens.z
METERS_PER_UNIT = 1.0
DEFAULT_PRIM = "World"

# USD camera lengths are in tenths of a scene unit: millimetres / 100 in a metres stage.
MM_PER_CAMERA_UNIT = 100.0


# --------------------------------------------------------------------------- writing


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
        mesh = UsdGeom.Mesh.Define(self.stage, path)
        pts = Vt.Vec3fArray.FromNumpy(points)
        mesh.CreatePointsAttr(pts)
        mesh.CreateFaceVertexCountsAttr(Vt.IntArray.FromNumpy(np.full(len(triangles), 3, dtype=np.int32)))
        mesh.CreateFaceVertexIndicesAttr(Vt.IntArray.FromNumpy(triangles.reshape(-1)))
        mesh.CreateSubdivisionSchemeAttr(UsdGeom.Tokens.none)
        mesh.CreateOrientationAttr(UsdGeom.Tokens.rightHanded)
        mesh.CreateExtentAttr(UsdGeom.PointBased.ComputeExtent(pts))
        if normals is not None:
            mesh.CreateNormalsAttr(Vt.Vec3fArray.FromNumpy(normals))
            mesh.SetNormalsInterpolation(UsdGeom.Tokens.vertex)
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
                       color):
        """Linear BasisCurves (hair) skinned by UsdSkel like a mesh: `element_size` influences per
        point, vertex `widths`, and a constant displayColor for renderers' hair shaders."""
        curves = UsdGeom.BasisCurves.Define(self.stage, path)
        pts = Vt.Vec3fArray.FromNumpy(points)
        curves.CreatePointsAttr(pts)
        curves.CreateCurveVertexCountsAttr(Vt.IntArray.FromNumpy(counts))
        curves.CreateTypeAttr(UsdGeom.Tokens.linear)
        curves.CreateWidthsAttr(Vt.FloatArray.FromNumpy(widths))
        curves.SetWidthsInterpolation(UsdGeom.Tokens.vertex)
        curves.CreateExtentAttr(UsdGeom.Curves.ComputeExtent(pts, Vt.FloatArray.FromNumpy(widths)))
        curves.CreateDisplayColorPrimvar(UsdGeom.Tokens.constant).Set(Vt.Vec3fArray([Gf.Vec3f(*color)]))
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


# --------------------------------------------------------------------------- reading


def _refresh(stage):
    """Re-reads the stage's layers that changed on disk since this process loaded them (an
    edit made by another program). Only this stage's layers, and never one with unsaved
    edits: other threads may be authoring layers of their own meanwhile."""
    for layer in stage.GetUsedLayers():
        if not layer.anonymous and not layer.dirty:
            layer.Reload()
    return stage


def open_stage(path):
    return check_stack(path)[0]


def open_stack(sublayers):
    """A composed stage of the given layer files (strongest first) without a root file."""
    return check_stack(None, sublayers)[0]


# --------------------------------------------------------------------------- checking the stack


class StackError(Exception):
    """A layer of the stack that does not open or does not resolve: one line, naming it."""


class BadPrim(Exception):
    """A prim whose data cannot mean what its schema says (a mesh bound to a missing
    skeleton, a joint index past the skeleton's joints): one line, naming the prim."""


def take_diagnostics(last=False):
    """USD's diagnostics since the last call, as (kind, full text) pairs. The `last` call also
    drops the delegate, while USD is whole: one still registered when the process tears USD
    down can be called half-destroyed ("pure virtual method called")."""
    global _DIAGNOSTICS
    if _DIAGNOSTICS is None:
        return []
    found = [(d.diagnosticCodeString.replace("TF_DIAGNOSTIC_", "").replace("_TYPE", "").lower(), d.commentary)
             for d in _DIAGNOSTICS.TakeUncoalescedDiagnostics()]
    if last:
        _DIAGNOSTICS = None
    return found


def _label(path, base):
    """A layer's name as a user knows it: relative to the scene folder where it lies inside."""
    if base and path.startswith(base + os.sep):
        return path[len(base) + 1:]
    return path


def _open_layer(path, base):
    """Opens one layer file (re-read if this process holds an older copy), or raises
    StackError naming it with USD's reason."""
    fmt = os.path.splitext(path)[1].lstrip(".") or "usd"
    try:
        layer = Sdf.Layer.Find(path)
        if layer is None:
            layer = Sdf.Layer.FindOrOpen(path)
        elif not layer.dirty:
            # Raises if the file changed into something that does not parse; returns False
            # when it had not changed at all.
            layer.Reload()
    except Tf.ErrorException as e:
        reasons = [str(getattr(a, "commentary", a)).strip() for a in e.args] or [str(e).strip()]
        reason = "; ".join(r.replace(path + ":", "line ").replace(f"<{path}> ", "").rstrip("\n") for r in reasons)
        if fmt == "usda" and not _starts_with(path, b"#usda"):
            reason = "no `#usda 1.0` header on line 1"
        raise StackError(f"{_label(path, base)}: not a valid {fmt} layer: {reason}") from None
    if layer is None:
        raise StackError(f"{_label(path, base)}: not a valid {fmt} layer")
    return layer


def _starts_with(path, prefix):
    with open(path, "rb") as f:
        return f.read(len(prefix)) == prefix


def check_stack(root_path, sublayers=None):
    """Opens every layer that the stack composes (sub-layers, references and payloads, to any
    depth) and then the stage. A layer that is missing or does not parse raises StackError;
    nothing is composed from a partial stack. Returns the stage and Strata's warnings for
    opinions that have no effect: an `over` of a prim that no layer defines, or an attribute
    that no other layer and no schema has (most likely a misspelt name)."""
    if root_path is None:
        root = Sdf.Layer.CreateAnonymous("stack.usda")
        root.subLayerPaths = list(sublayers)
        base = os.path.commonpath([os.path.dirname(os.path.abspath(p)) for p in sublayers]) if sublayers else ""
        stack = []
    else:
        root_path = os.path.abspath(root_path)
        base = os.path.dirname(root_path)
        if not os.path.isfile(root_path):
            raise StackError(f"{root_path}: no such layer")
        root = _open_layer(root_path, base)
        stack = [root]
    held, seen = [root], {root.identifier}

    def visit(layer, in_stack):
        for asset in layer.GetCompositionAssetDependencies():
            path = layer.ComputeAbsolutePath(asset)
            if path in seen:
                continue
            seen.add(path)
            is_sublayer = asset in layer.subLayerPaths
            if not os.path.isfile(path):
                how = "sub-layer" if is_sublayer else "reference or payload"
                raise StackError(f"{_label(path, base)}: missing ({how} @{asset}@ of {_label(layer.identifier, base)})")
            child = _open_layer(path, base)
            held.append(child)
            if in_stack and is_sublayer:
                stack.append(child)
            visit(child, in_stack and is_sublayer)

    visit(root, True)
    stage = _refresh(Usd.Stage.Open(root))
    if stage is None:
        raise StackError(f"{_label(root.identifier, base)}: the stage does not compose")
    return stage, _ineffective_opinions(stage, stack, base)


def _ineffective_opinions(stage, layers, base):
    out = []
    for layer in layers:
        name = _label(layer.identifier, base)

        def check(spec_path):
            spec = layer.GetPrimAtPath(spec_path)
            if spec is None:
                return
            prim = stage.GetPrimAtPath(spec_path)
            if spec.specifier == Sdf.SpecifierOver and (not prim or not prim.IsDefined()):
                out.append(f"{name}: {spec_path} overrides a prim that no layer defines; the override has no effect")
                return
            if spec.specifier == Sdf.SpecifierOver and prim:
                definition = prim.GetPrimDefinition()
                for prop in spec.properties:
                    if definition.GetPropertyDefinition(prop.name):
                        continue
                    composed = prim.GetProperty(prop.name)
                    others = [s for s in composed.GetPropertyStack() if s.layer != layer] if composed else []
                    if not others:
                        out.append(f"{name}: {spec_path}.{prop.name}: no other layer and no schema has this "
                                   "property; is the name misspelt?")
            for child in spec.nameChildren:
                check(child.path)

        for child in layer.pseudoRoot.nameChildren:
            check(child.path)
    return out


def _is_rendered(prim, time=Usd.TimeCode.Default()):
    img = UsdGeom.Imageable(prim)
    return img.ComputeVisibility(time) != UsdGeom.Tokens.invisible and img.ComputePurpose() in (
        UsdGeom.Tokens.default_, UsdGeom.Tokens.render)


def _time(t):
    return Usd.TimeCode.Default() if t is None else Usd.TimeCode(t)


def cameras(stage, time=None):
    """(path, world matrix row-major 16, focal mm, h aperture mm, v aperture mm, near, far)."""
    t = _time(time)
    out = []
    cache = UsdGeom.XformCache(t)
    for prim in stage.Traverse():
        if not prim.IsA(UsdGeom.Camera):
            continue
        cam = UsdGeom.Camera(prim)
        m = cache.GetLocalToWorldTransform(prim)
        near, far = cam.GetClippingRangeAttr().Get(t)
        out.append((
            str(prim.GetPath()),
            [m[i][j] for i in range(4) for j in range(4)],
            cam.GetFocalLengthAttr().Get(t) * MM_PER_CAMERA_UNIT,
            cam.GetHorizontalApertureAttr().Get(t) * MM_PER_CAMERA_UNIT,
            cam.GetVerticalApertureAttr().Get(t) * MM_PER_CAMERA_UNIT,
            near,
            far,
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
    """(camera path, width, height) from the stage's render settings, or None."""
    path = stage.GetMetadata("renderSettingsPrimPath")
    settings = UsdRender.Settings(stage.GetPrimAtPath(path)) if path else None
    if not settings:
        found = [p for p in stage.Traverse() if p.IsA(UsdRender.Settings)]
        if not found:
            return None
        settings = UsdRender.Settings(found[0])
    targets = settings.GetCameraRel().GetTargets()
    w, h = settings.GetResolutionAttr().Get()
    return (str(targets[0]) if targets else "", int(w), int(h), product_cameras(stage, settings))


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
    """(start, end) time codes the stage declares, or (1, 1)."""
    if stage.HasAuthoredTimeCodeRange():
        return (stage.GetStartTimeCode(), stage.GetEndTimeCode())
    return (1.0, 1.0)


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
    """Meshes under `root` that UsdSkel skins, with what skinning needs at time t, grouped as
    Rust reads them: ((path, rest points (n,3) float32 in mesh space, triangles (m,3) int32,
    normals (n,3) or None), (joint indices (n*k,) into the skeleton's joints, weights (n*k,),
    k, geomBindTransform (16)), (skeleton path, joints, parent indices (-1 for a root), bind
    transforms (j,16), rest transforms (j,16)), (animated mask (j,), translations (j,3),
    rotations (j,4) x y z w, scales (j,3)), (skeleton local-to-world (16), class, generator)).
    Matrices row-major, row-vector layout."""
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
        pose = _joint_pose(skel, joints, t)
        to_world = np.asarray(cache.GetLocalToWorldTransform(skel.GetPrim()), dtype=np.float64)
        parents = np.asarray(topology.GetParentIndices(), dtype=np.int32)
        out.append(((str(where), points.astype(np.float32), tris, normals),
                    (indices, weights, k, geom_bind.reshape(16).tolist()),
                    (str(skel.GetPath()), joints, parents.tolist(), bind, rest), pose,
                    (to_world.reshape(16).tolist(),) + _labels(prim)))
    return out


def meshes(stage, root, time=None):
    """World-space surfaces at render purpose under `root`, outside instancer prototypes:
    meshes, and implicit shapes tessellated. Spheres are left to `spheres` (exact), skinned
    meshes to `skinned_meshes`.

    Returns (path, points (n,3) float32 world space, triangles (m,3) int32, class, generator).
    """
    t = _time(time)
    cache = UsdGeom.XformCache(t)
    out = []
    for prim in _gprims(stage, root, t):
        arrays = _mesh_arrays(prim, t) if not _is_skinned(prim) else None
        if arrays is None:
            continue
        m = np.array(cache.GetLocalToWorldTransform(prim), dtype=np.float64)
        out.append((str(prim.GetPath()), _world(arrays[0], m).astype(np.float32, copy=False), arrays[1]) + _labels(prim))
    return out


def mesh_velocities(stage, root, time=None):
    """World-space `velocities` of the (unskinned) meshes under `root` that author one per point,
    per time code (m per frame, not per second): (path, (n,3) float32)."""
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
        out.append((str(prim.GetPath()), v.astype(np.float32)))
    return out


def spheres(stage, root, time=None):
    """Implicit spheres under `root`, for exact intersection: (path, world matrix row-major
    16, radius, class, generator)."""
    t = _time(time)
    cache = UsdGeom.XformCache(t)
    out = []
    for prim in _gprims(stage, root, t):
        if prim.IsA(UsdGeom.Sphere):
            m = cache.GetLocalToWorldTransform(prim)
            radius = UsdGeom.Sphere(prim).GetRadiusAttr().Get(t)
            out.append((str(prim.GetPath()), [m[i][j] for i in range(4) for j in range(4)], radius) + _labels(prim))
    return out


def points(stage, root, time=None):
    """Particles under `root`, UsdGeom.Points and precipitation instancers (windy leaves):
    (path, world points (n,3) float32, widths (n,) float32, ids (n,) int64, class)."""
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
        out.append((str(prim.GetPath()), _world(positions, m).astype(np.float32, copy=False), widths, ids, _labels(prim)[0]))
    return out + _instanced_particles(stage, root, time)


def volumes(stage, root, time=None):
    """UsdVol.Volume prims under `root`: (path, world matrix row-major 16, [(field, resolved
    file, grid name)], class, {strata:volume:<name>: float})."""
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
            fields.append((str(name), file.resolvedPath if file else "", str(grid)))
        m = cache.GetLocalToWorldTransform(prim)
        params = {a.GetName()[len("strata:volume:"):]: float(a.Get(t)) for a in prim.GetAttributes()
                  if a.GetName().startswith("strata:volume:") and isinstance(a.Get(t), (int, float))}
        out.append((str(prim.GetPath()), [m[i][j] for i in range(4) for j in range(4)], fields, _labels(prim)[0],
                    params))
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
    """Prims carrying height fog (StrataFogAPI): (path, density, falloffHeight, baseAltitude)."""
    out = []
    start = stage.GetPrimAtPath(root)
    for prim in _prims_below(start):
        density = prim.GetAttribute("strata:fog:density")
        if density and density.HasAuthoredValue() and _is_rendered(prim):
            values = (_api_value(prim, "StrataFogAPI", "strata:fog:" + n)
                      for n in ("density", "falloffHeight", "baseAltitude"))
            out.append((str(prim.GetPath()), *(float(v) for v in values)))
    return out


def waters(stage, root):
    """Prims carrying a water medium (`strata:water:*`), shown or not (waves may hide the
    flat water whose medium they share): (path, level, absorption rgb, scattering rgb), the
    level being the highest point of the prim in world space."""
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
        out.append((str(prim.GetPath()), float(level), tuple(float(c) for c in absorption.Get()),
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
                    parts.append((_world(arrays[0], rel).astype(np.float32, copy=False), arrays[1]))
            protos.append((str(target), parts))
        indices = np.asarray(pi.GetProtoIndicesAttr().Get(t) or [], dtype=np.int32)
        ids = np.asarray(pi.GetIdsAttr().Get(t) or range(len(indices)), dtype=np.int64)
        mask = np.asarray(pi.ComputeMaskAtTime(t) or [True] * len(indices), dtype=bool)
        # The transforms already leave out the instances the mask hides.
        xforms = pi.ComputeInstanceTransformsAtTime(t, t)
        world = np.array(cache.GetLocalToWorldTransform(prim), dtype=np.float64)
        mats = np.array(xforms, dtype=np.float64).reshape(-1, 4, 4) @ world
        out.append((str(prim.GetPath()), protos, indices[mask], mats.reshape(-1, 16), ids[mask]) + _labels(prim))
    return out


def _instanced_particles(stage, root, time):
    """Precipitation instancers as particles: (path, world centres, widths, ids, class), a
    particle's width being its prototype's largest side times its scale."""
    out = []
    for path, protos, indices, mats, ids, cls, _ in instancers(stage, root, time, precipitation=True):
        sizes = np.array([max((np.ptp(p, axis=0).max() for p, _ in parts), default=0.0) for _, parts in protos]
                         + [0.0], dtype=np.float64)
        m = mats.reshape(-1, 4, 4)
        scale = np.linalg.norm(m[:, 0, :3], axis=1)
        widths = (scale * sizes[np.clip(indices, -1, len(protos) - 1)]).astype(np.float32)
        out.append((path, m[:, 3, :3].astype(np.float32), widths, ids, cls))
    return out


# --------------------------------------------------------------------------- images


def read_image(path):
    """Every channel of an image (or of each EXR part) as float64, read in its own type and
    not normalised, so 32-bit ids stay exact: [(part name, channel names, (H, W, C) array,
    the value that stands for 1 in that type: 255 for 8-bit, 1.0 for float)]."""
    import OpenImageIO as oiio

    inp = oiio.ImageInput.open(path)
    if inp is None:
        raise IOError(f"cannot read {path}: {oiio.geterror()}")
    parts = []
    index = 0
    while inp.seek_subimage(index, 0):
        spec = inp.spec()
        pixels = inp.read_image(spec.format)
        kind = np.asarray(pixels).dtype
        full_scale = float(np.iinfo(kind).max) if np.issubdtype(kind, np.integer) else 1.0
        parts.append((spec.getattribute("name") or "", list(spec.channelnames),
                      np.ascontiguousarray(pixels, dtype=np.float64), full_scale))
        index += 1
    inp.close()
    return parts


# --------------------------------------------------------------------------- inspection


def validate(path):
    """Runs every registered UsdValidation validator; returns (severity, message) pairs."""
    from pxr import UsdValidation

    stage = check_stack(path)[0]
    registry = UsdValidation.ValidationRegistry()
    context = UsdValidation.ValidationContext(registry.GetOrLoadAllValidators())
    found = [(str(e.GetType()).rsplit(".", 1)[-1], e.GetErrorAsString()) for e in context.Validate(stage)]
    return found + _missing_textures(stage)


def _missing_textures(stage):
    """An error for every UsdUVTexture whose file does not resolve (a renderer would show its
    fallback colour and say nothing)."""
    out = []
    for prim in stage.Traverse():
        if prim.GetTypeName() != "Shader":
            continue
        shader = UsdShade.Shader(prim)
        if shader.GetIdAttr().Get() != "UsdUVTexture":
            continue
        attr = prim.GetAttribute("inputs:file")
        value = attr.Get() if attr else None
        if value is None or not value.path:
            out.append(("Error", f"{prim.GetPath()}: UsdUVTexture has no inputs:file"))
        elif not value.resolvedPath or not os.path.isfile(value.resolvedPath):
            layer = attr.GetPropertyStack()[0].layer.identifier if attr.GetPropertyStack() else "?"
            out.append(("Error", f"{prim.GetPath()}: texture {value.path} (from {os.path.basename(layer)}) is missing"))
    return out


def material_specs(path):
    """Every StrataMaterialAPI prim of the composed stage: (path, family, [(parameter, values)])
    with each value as a list of floats (one for a number, three for a colour)."""
    stage = check_stack(path)[0]
    out = []
    for prim in stage.Traverse():
        if not prim.HasAPI("StrataMaterialAPI"):
            continue
        family = prim.GetAttribute("strata:material:family")
        params = []
        for a in prim.GetAttributes():
            n = a.GetName()
            if n.startswith("strata:material:params:") and a.HasValue():
                v = a.Get()
                values = [float(x) for x in v] if hasattr(v, "__len__") else [float(v)]
                params.append((n[len("strata:material:params:"):], values))
        out.append((str(prim.GetPath()), str(family.Get() if family else ""), params))
    return out


def cat(path):
    return _open_layer(os.path.abspath(path), os.getcwd()).ExportToString()


def diff(label_a, text_a, label_b, text_b):
    lines = difflib.unified_diff(text_a.splitlines(True), text_b.splitlines(True), label_a, label_b, n=2)
    return "".join(lines)


# --------------------------------------------------------------------------- semantic diff

# How many changed elements of an array a diff shows with their values.
DIFF_SAMPLES = 5


def diff_layers(path_a, path_b, tolerance):
    """What changed between two versions of one layer, spec by spec: prims added and removed,
    and per changed prim each field (attribute value, time samples, metadata) with its old and
    new value. Arrays are summarised (lengths, how many elements changed, the largest change,
    the first few changed elements), so the size follows the change, not the data. Each prim
    names the generator that made it (the nearest StrataGeneratorAPI ancestor), if any.
    Returned as JSON text."""
    import json

    a = _open_layer(os.path.abspath(path_a), None) if path_a else None
    b = _open_layer(os.path.abspath(path_b), None) if path_b else None
    specs_a, specs_b = _prim_specs(a), _prim_specs(b)
    out = {"metadata": _fields_diff(_info(a.pseudoRoot) if a else {}, _info(b.pseudoRoot) if b else {}, tolerance),
           "added": [], "removed": [], "changed": []}
    for path in sorted(set(specs_a) | set(specs_b)):
        sa, sb = specs_a.get(path), specs_b.get(path)
        generator = _generator_of(b if sb else a, path)
        if sa is None or sb is None:
            spec = sb or sa
            entry = {"path": path, "type": spec.typeName, "generator": generator}
            if sa is None:
                # What an added prim authors (an override's values, most often).
                entry["fields"] = [f for f in _fields_diff({}, _prim_fields(sb), tolerance) if f["name"][0] != "["]
            out["added" if sa is None else "removed"].append(entry)
            continue
        fields = _fields_diff(_prim_fields(sa), _prim_fields(sb), tolerance)
        if fields:
            out["changed"].append({"path": path, "generator": generator, "fields": fields})
    return json.dumps(out)


def _prim_specs(layer):
    if layer is None:
        return {}
    found = {}
    layer.Traverse(Sdf.Path.absoluteRootPath, lambda p: found.__setitem__(str(p), None) if p.IsPrimPath() else None)
    return {p: layer.GetPrimAtPath(p) for p in found}


def _info(spec):
    return {k: spec.GetInfo(k) for k in spec.ListInfoKeys() if k not in ("primChildren", "properties")}


def _prim_fields(spec):
    """Every field of a prim spec by name: its metadata, and each property's metadata and
    value (a property's time samples are one field, `name.timeSamples`)."""
    fields = {f"[{k}]": v for k, v in _info(spec).items()}
    for prop in spec.properties:
        for key, value in _info(prop).items():
            if key == "default":
                fields[prop.name] = value
            elif key == "timeSamples":
                fields[f"{prop.name}.timeSamples"] = value
            elif key == "targetPaths":
                fields[f"{prop.name}.targets"] = value
            elif key == "connectionPaths":
                fields[f"{prop.name}.connect"] = value
            elif key not in ("custom",):
                fields[f"{prop.name} [{key}]"] = value
    return fields


def _generator_of(layer, path):
    p = Sdf.Path(path)
    while p != Sdf.Path.absoluteRootPath:
        spec = layer.GetPrimAtPath(p)
        attr = spec.attributes.get("strata:generator:name") if spec else None
        if attr is not None and attr.default:
            return str(attr.default)
        p = p.GetParentPath()
    return ""


def _fields_diff(fa, fb, tolerance):
    out = []
    for name in sorted(set(fa) | set(fb)):
        if name not in fa:
            out.append({"name": name, "added": _fmt(fb[name])})
        elif name not in fb:
            out.append({"name": name, "removed": _fmt(fa[name])})
        elif name.endswith(".timeSamples"):
            change = _samples_diff(fa[name], fb[name], tolerance)
            if change:
                out.append({"name": name, **change})
        else:
            change = _value_diff(fa[name], fb[name], tolerance)
            if change:
                out.append({"name": name, **change})
    # A property added or removed whole: its own metadata (type, variability) says nothing more.
    whole = {f["name"] for f in out if "added" in f or "removed" in f}
    return [f for f in out if " [" not in f["name"] or f["name"].split(" [")[0] not in whole]


def _samples_diff(a, b, tolerance):
    """Time samples: the times added, removed and changed, and the first changed time's value
    diff."""
    a, b = (a if isinstance(a, dict) else {}), (b if isinstance(b, dict) else {})
    changed = [t for t in sorted(set(a) & set(b)) if _value_diff(a[t], b[t], tolerance)]
    added, removed = sorted(set(b) - set(a)), sorted(set(a) - set(b))
    if not (changed or added or removed):
        return None
    out = {"samples": {"times": len(b), "added": [float(t) for t in added[:DIFF_SAMPLES]],
                       "removed": [float(t) for t in removed[:DIFF_SAMPLES]],
                       "changed": [float(t) for t in changed[:DIFF_SAMPLES]],
                       "changed_count": len(changed)}}
    if changed:
        out["samples"]["first"] = _value_diff(a[changed[0]], b[changed[0]], tolerance)
    return out


def _numeric(value):
    """The value as a numeric array (element rows of components), or None if not numeric.
    Integers stay integers: ids are 64-bit and would lose digits as floats."""
    if isinstance(value, (bool, str)) or value is None:
        return None
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError):
        return None
    if arr.dtype.kind == "f":
        return arr.astype(np.float64)
    return arr if arr.dtype.kind in "iu" else None


def _changed(a, b, tolerance):
    """Per element (row), whether it changed: beyond the tolerance for floats, at all for
    integers (the tolerance is for floats only)."""
    if a.dtype.kind == "f" or b.dtype.kind == "f":
        moved = np.abs(a.astype(np.float64) - b.astype(np.float64)) > tolerance
    else:
        moved = a != b
    return moved.reshape(len(moved), -1).any(axis=1) if moved.ndim else moved.reshape(1)


def _is_array(value):
    return type(value).__module__.endswith("Vt") and hasattr(value, "__len__")


def _value_diff(a, b, tolerance):
    na, nb = _numeric(a), _numeric(b)
    if na is not None and nb is not None and na.shape == nb.shape:
        if na.size == 0 or not _changed(na, nb, tolerance).any():
            return None
    elif _is_array(a) and _is_array(b) and len(a) == len(b):
        if all(x == y for x, y in zip(a, b)):
            return None
    elif a == b:
        return None
    if not (_is_array(a) or _is_array(b)):
        return {"value": {"old": _fmt(a), "new": _fmt(b)}}
    return {"array": _array_diff(a, b, na, nb, tolerance)}


def _array_diff(a, b, na, nb, tolerance):
    out = {"type": type(b).__name__, "old_len": len(a), "new_len": len(b)}
    n = min(len(a), len(b))
    if na is not None and nb is not None and n and na.ndim == nb.ndim:
        da, db = na[:n].reshape(n, -1), nb[:n].reshape(n, -1)
        if da.shape == db.shape:
            changed = np.nonzero(_changed(da, db, tolerance))[0]
            delta = np.abs(da[changed].astype(np.float64) - db[changed].astype(np.float64))
            out["largest"] = float(delta.max()) if len(changed) else 0.0
        else:
            changed = np.arange(n)
    else:
        changed = np.array([i for i in range(n) if a[i] != b[i]], dtype=np.int64)
    out["changed"] = int(len(changed))
    out["first"] = [[int(i), _fmt(a[int(i)]), _fmt(b[int(i)])] for i in changed[:DIFF_SAMPLES]]
    return out


def _fmt(value):
    """A short text form of a scalar, vector, matrix or small list."""
    if isinstance(value, float):
        return f"{value:.7g}"
    if isinstance(value, str):
        return repr(value)
    if _is_array(value) and len(value) > DIFF_SAMPLES:
        return f"{type(value).__name__}[{len(value)}]"
    arr = _numeric(value)
    if arr is not None and arr.ndim >= 1:
        return "(" + ", ".join(f"{x:.7g}" for x in arr.ravel()) + ")"
    if _is_array(value):
        return "[" + ", ".join(_fmt(v) for v in value) + "]"
    return str(value)


# --------------------------------------------------------------------------- provenance


def why(root_path, prim_path, prop_name, instance_id):
    """Where a prim's or a property's value comes from: the composed value, every layer with an
    opinion (strongest first, with its value), and the generator that made the prim (nearest
    StrataGeneratorAPI ancestor: name, version, seed, preset section and parameters). With
    `instance_id`, the prim is a PointInstancer and the answer is about that instance: its
    index, prototype, and each layer's value for it. Returned as JSON text."""
    import json

    stage, _ = check_stack(root_path)
    base = os.path.dirname(os.path.abspath(root_path))
    prim = stage.GetPrimAtPath(prim_path)
    if not prim:
        raise StackError(f"{prim_path}: no such prim in {_label(stage.GetRootLayer().identifier, base)}")
    out = {"prim": prim_path, "type": str(prim.GetTypeName()),
           "specs": [{"layer": _label(s.layer.identifier, base), "path": str(s.path),
                      "specifier": str(s.specifier).rsplit("Specifier", 1)[-1]} for s in prim.GetPrimStack()
                     if not s.layer.anonymous]}
    if prop_name is not None:
        prop = prim.GetProperty(prop_name)
        if not prop:
            raise StackError(f"{prim_path}.{prop_name}: no such property")
        out["property"] = _opinions(prop, base, None)
    if instance_id is not None:
        out["instance"] = _instance(stage, prim, instance_id, base)
    out["generator"] = _provenance_of(prim)
    return json.dumps(out)


def _opinions(prop, base, index):
    """The composed value of a property and each layer's opinion, strongest first; with
    `index`, only that element of array values."""
    def pick(value):
        if index is None or value is None:
            return _fmt(value)
        return _fmt(value[index]) if index < len(value) else f"(no element {index}: {len(value)} elements)"

    composed = prop.Get() if isinstance(prop, Usd.Attribute) else [str(t) for t in prop.GetTargets()]
    opinions = []
    for spec in prop.GetPropertyStack(Usd.TimeCode.Default()):
        if spec.layer.anonymous:
            continue
        entry = {"layer": _label(spec.layer.identifier, base), "path": str(spec.path)}
        if isinstance(spec, Sdf.AttributeSpec):
            if spec.HasDefaultValue():
                entry["value"] = pick(spec.default)
            samples = spec.layer.ListTimeSamplesForPath(spec.path)
            if samples:
                entry["samples"] = len(samples)
                entry["value_at_first_sample"] = pick(spec.layer.QueryTimeSample(spec.path, samples[0]))
        else:
            entry["value"] = str(spec.targetPathList)
        opinions.append(entry)
    return {"name": prop.GetName(), "composed": pick(composed), "opinions": opinions}


def _instance(stage, prim, instance_id, base):
    inst = UsdGeom.PointInstancer(prim)
    if not inst:
        raise StackError(f"{prim.GetPath()}: not a PointInstancer, so it has no instance {instance_id}")
    ids = inst.GetIdsAttr().Get()
    ids = list(ids) if ids is not None else list(range(len(inst.GetProtoIndicesAttr().Get() or [])))
    if instance_id not in ids:
        raise StackError(f"{prim.GetPath()}: no instance with id {instance_id} ({len(ids)} instances)")
    index = ids.index(instance_id)
    proto_index = int(inst.GetProtoIndicesAttr().Get()[index])
    prototype = inst.GetPrototypesRel().GetTargets()[proto_index]
    arrays = [a for a in (inst.GetPositionsAttr(), inst.GetOrientationsAttr(), inst.GetScalesAttr(),
                          inst.GetProtoIndicesAttr()) if a.HasAuthoredValue()]
    return {"id": instance_id, "index": index, "prototype": str(prototype),
            "properties": [_opinions(a, base, index) for a in arrays],
            "prototype_generator": _provenance_of(stage.GetPrimAtPath(prototype))}


def _provenance_of(prim):
    """StrataGeneratorAPI of the prim or its nearest ancestor, or, below a prototype that
    references an asset, of the asset's root."""
    p = prim
    while p and not p.IsPseudoRoot():
        name = p.GetAttribute("strata:generator:name")
        if name and name.HasValue():
            def get(field, p=p):
                attr = p.GetAttribute(f"strata:generator:{field}")
                return attr.Get() if attr else None

            params = [(a.GetName()[len("strata:generator:params:"):].replace(":", "."), _fmt(a.Get()))
                      for a in p.GetAttributes() if a.GetName().startswith("strata:generator:params:")]
            return {"prim": str(p.GetPath()), "name": str(name.Get()), "version": get("version"),
                    "seed": get("seed"), "preset": str(get("preset") or ""), "params": params}
        if p == prim:
            # A prototype holds its asset below it: look one level down too.
            for child in p.GetChildren():
                a = child.GetAttribute("strata:generator:name")
                if a and a.HasValue():
                    return _provenance_of(child)
        p = p.GetParent()
    return None


def diff_composed(root_a, root_b, properties, tolerance):
    """The composed values of the given properties (`/prim.name`) in two stages: what an
    override changes as renderers see it, element by element. Returned as JSON text."""
    import json

    stages = [check_stack(root_a)[0], check_stack(root_b)[0]]
    out = []
    for path in properties:
        values = []
        for stage in stages:
            prop = stage.GetPropertyAtPath(path)
            if not prop:
                values.append(None)
            elif isinstance(prop, Usd.Attribute):
                values.append(prop.Get(Usd.TimeCode.EarliestTime()))
            else:
                values.append([str(t) for t in prop.GetTargets()])
        a, b = values
        if a is None and b is None:
            continue
        if a is None or b is None:
            change = {"added": _fmt(b)} if a is None else {"removed": _fmt(a)}
        else:
            change = _value_diff(a, b, tolerance)
        if change:
            out.append({"name": path, **change})
    return json.dumps(out)
