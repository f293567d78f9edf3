"""The walk over the composed stage that assembles Mitsuba's scene: meshes (native instances
and PointInstancers as shapegroups and instances), implicit spheres and cubes, lights, the
dome. Anything else that renders is named in the gaps."""

import numpy as np
from pxr import Usd, UsdGeom, UsdLux, UsdShade, UsdVol
from strata_schema import has_api

from . import geometry, lights, sky, volumes
from .materials import Materials
from .stage import renderable

# Prim types that carry no geometry or light of their own (or are read through another).
_SILENT = {"", "Xform", "Scope", "Camera", "Material", "Shader", "NodeGraph", "GeomSubset",
           "SkelRoot", "Skeleton", "SkelAnimation", "BlendShape", "RenderSettings",
           "RenderProduct", "RenderVar", "OpenVDBAsset", "Field3DAsset", "GeometryLight"}
_LIGHTS = {"DistantLight", "SphereLight", "RectLight", "DiskLight"}
# Strata's own attributes that describe media a USD reader does not know.
_STRATA_MEDIA = (("StrataFogAPI", "height fog (StrataFogAPI)"),
                 ("StrataWaterMediumAPI", "water medium and caustics (StrataWaterMediumAPI)"))


class Builder:
    def __init__(self, stage, t, gaps, options):
        self.stage, self.t, self.gaps, self.options = stage, t, gaps, options
        self.materials = Materials(stage, gaps)
        self.posed = geometry.skinned_points(stage, t, gaps)
        self.xf = UsdGeom.XformCache(t)
        self.objects, self.notes = {}, []
        self._bsdf_objects, self._groups = {}, {}
        self.stats = {"meshes": 0, "triangles": 0, "instanced_triangles": 0, "instances": 0,
                      "shapegroups": 0, "lights": 0, "skinned_meshes": len(self.posed),
                      "subdivided_meshes": 0}
        self.dome, self.sky_report, self.media = None, None, []

    # ---- shapes -------------------------------------------------------------------------
    def _bsdf(self, material, has_colour):
        import mitsuba as mi
        key = (material, has_colour)
        if key not in self._bsdf_objects:
            self._bsdf_objects[key] = mi.load_dict(self.materials.bsdf(material, has_colour or None))
        return self._bsdf_objects[key]

    def _mesh(self, part, name, instanced):
        import mitsuba as mi
        has_colour = part.material is None and part.colour is not None
        props = mi.Properties()
        props["bsdf"] = self._bsdf(part.material, has_colour)
        emitter = self.materials.emitter(part.material)
        if emitter is not None:
            if instanced:
                self.gaps.add("emissive material on instanced prototypes (emission dropped)",
                              str(part.material))
            else:
                props["emitter"] = mi.load_dict(emitter)
        mesh = mi.Mesh(name, len(part.positions), len(part.triangles), props,
                       has_vertex_normals=part.normals is not None,
                       has_vertex_texcoords=part.st is not None)
        params = mi.traverse(mesh)

        def put(key, values, dtype=np.float32):
            # The parameter's own flat array type (Dr.Jit's or, in scalar variants, a
            # dynamic array), filled from the row-major numpy array.
            params[key] = type(params[key])(np.ascontiguousarray(values, dtype=dtype).ravel())

        put("vertex_positions", part.positions)
        put("faces", part.triangles, np.uint32)
        if part.normals is not None:
            put("vertex_normals", part.normals / np.maximum(
                np.linalg.norm(part.normals, axis=1, keepdims=True), 1e-20))
        if part.st is not None:
            put("vertex_texcoords", part.st[:, :2])
        params.update()
        if has_colour:
            colour = np.ascontiguousarray(part.colour[:, :3], dtype=np.float32).ravel()
            mesh.add_attribute("vertex_color", 3, type(params["vertex_positions"])(colour))
        return mesh

    def _shapes_of(self, prim, to_world, instanced, prefix):
        """Mitsuba shapes for a geometric prim (a list; empty for what is not geometry)."""
        kind = prim.GetTypeName()
        path = str(prim.GetPath())
        if prim.IsA(UsdGeom.Mesh):
            mesh = UsdGeom.Mesh(prim)
            scheme = mesh.GetSubdivisionSchemeAttr().Get(self.t)
            if scheme not in (None, UsdGeom.Tokens.none):
                self.stats["subdivided_meshes"] += 1
            parts = geometry.mesh_parts(prim, self.t, to_world, self.posed, self.gaps)
            out = []
            for k, part in enumerate(parts):
                out.append(self._mesh(part, "%s%s:%d" % (prefix, path, k), instanced))
                n = len(part.triangles)
                self.stats["instanced_triangles" if instanced else "triangles"] += n
            self.stats["meshes"] += 1
            return out
        if kind in ("Sphere", "Cube"):
            import mitsuba as mi
            m = np.asarray(to_world if to_world is not None else np.eye(4), dtype=np.float64)
            if kind == "Sphere":
                r = float(UsdGeom.Sphere(prim).GetRadiusAttr().Get(self.t))
                d = {"type": "sphere", "radius": r}
            else:
                s = 0.5 * float(UsdGeom.Cube(prim).GetSizeAttr().Get(self.t))
                m = np.diag([s, s, s, 1.0]) @ m
                d = {"type": "cube"}
            d["to_world"] = mi.ScalarTransform4f(m.T.tolist())
            mat, _ = UsdShade.MaterialBindingAPI(prim).ComputeBoundMaterial()
            colour = UsdGeom.Gprim(prim).GetDisplayColorAttr().Get(self.t)
            if mat:
                d["bsdf"] = self._bsdf(mat.GetPath(), False)
                emitter = self.materials.emitter(mat.GetPath())
                if emitter is not None and not instanced:
                    d["emitter"] = emitter
            else:
                c = [float(x) for x in colour[0]] if colour else [0.18, 0.18, 0.18]
                d["bsdf"] = {"type": "twosided", "bsdf": {"type": "diffuse",
                                                          "reflectance": {"type": "rgb", "value": c}}}
            return [mi.load_dict(d)]
        if prim.IsA(UsdGeom.Gprim):
            self.gaps.add("prim type %s" % kind, path)
        return []

    # ---- instancing ---------------------------------------------------------------------
    def _group(self, root, key):
        """A shapegroup of every renderable mesh under `root`, placed relative to it."""
        if key in self._groups:
            return self._groups[key]
        import mitsuba as mi
        shapes = {}
        it = iter(Usd.PrimRange(root))
        for prim in it:
            if not renderable(prim, self.t):
                it.PruneChildren()
                continue
            if prim.IsA(UsdGeom.PointInstancer) and prim != root:
                self.gaps.add("nested PointInstancer in a prototype", str(prim.GetPath()))
                it.PruneChildren()
                continue
            if prim.IsInstance():
                self.gaps.add("native instance inside a prototype", str(prim.GetPath()))
                it.PruneChildren()
                continue
            rel, _ = self.xf.ComputeRelativeTransform(prim, root)
            for s in self._shapes_of(prim, np.array(rel), True, key + "|"):
                shapes["s%d" % len(shapes)] = s
        group = mi.load_dict(dict(shapes, type="shapegroup")) if shapes else None
        self.stats["shapegroups"] += bool(group)
        self._groups[key] = group
        return group

    def _point_instancer(self, prim):
        import mitsuba as mi
        pi = UsdGeom.PointInstancer(prim)
        t = self.t
        protos = pi.GetPrototypesRel().GetForwardedTargets()
        indices = pi.GetProtoIndicesAttr().Get(t)
        if indices is None or len(indices) == 0 or not protos:
            return {}
        xforms = pi.ComputeInstanceTransformsAtTime(t, t)
        mask = pi.ComputeMaskAtTime(t)
        world = np.array(self.xf.GetLocalToWorldTransform(prim))
        groups = [self._group(self.stage.GetPrimAtPath(p), str(p)) for p in protos]
        out = {}
        path = str(prim.GetPath())
        for i, (proto, m) in enumerate(zip(indices, xforms)):
            if (mask and not mask[i]) or proto >= len(groups) or groups[proto] is None:
                continue
            full = np.array(m) @ world
            out["%s#%d" % (path, i)] = {"type": "instance", "shapegroup": groups[proto],
                                        "to_world": mi.ScalarTransform4f(full.T.tolist())}
        self.stats["instances"] += len(out)
        return out

    def _native_instance(self, prim):
        import mitsuba as mi
        proto = prim.GetPrototype()
        group = self._group(proto, str(proto.GetPath()))
        if group is None:
            return {}
        world = np.array(self.xf.GetLocalToWorldTransform(prim))
        self.stats["instances"] += 1
        return {str(prim.GetPath()): {"type": "instance", "shapegroup": group,
                                       "to_world": mi.ScalarTransform4f(world.T.tolist())}}

    # ---- the walk -----------------------------------------------------------------------
    def build(self, out_dir, previous_dir, progress):
        scene = {}
        prims = iter(Usd.PrimRange(self.stage.GetPseudoRoot()))
        for prim in prims:
            kind = prim.GetTypeName()
            path = str(prim.GetPath())
            if prim.IsPseudoRoot():
                continue
            for schema, what in _STRATA_MEDIA:
                if has_api(prim, schema):
                    self.gaps.add(what, path)
            if not renderable(prim, self.t):
                prims.PruneChildren()
                continue
            if prim.IsInstance():
                scene.update(self._native_instance(prim))
                prims.PruneChildren()
            elif prim.IsA(UsdGeom.PointInstancer):
                scene.update(self._point_instancer(prim))
                prims.PruneChildren()
            elif prim.IsA(UsdVol.Volume):
                medium = volumes.translate(prim, self.t, self.gaps, self.options, out_dir)
                if medium is not None:
                    scene[path] = medium
                    self.media.append(path)
            elif kind in _LIGHTS:
                for k, d in enumerate(lights.translate(prim, self.t, self.gaps, self.notes)):
                    scene["%s:%d" % (path, k)] = d
                self.stats["lights"] += 1
            elif prim.IsA(UsdLux.DomeLight):
                self._dome(prim, out_dir, previous_dir)
                self.stats["lights"] += 1
            elif prim.IsA(UsdLux.BoundableLightBase) or prim.IsA(UsdLux.NonboundableLightBase):
                self.gaps.add("light type %s" % kind, path)
            elif prim.IsA(UsdGeom.Gprim):
                world = np.array(self.xf.GetLocalToWorldTransform(prim))
                for k, s in enumerate(self._shapes_of(prim, world, False, "")):
                    scene["%s:%d" % (path, k)] = s
            elif kind not in _SILENT and not prim.IsA(UsdGeom.Imageable):
                pass  # typed non-imageable prims (schemas of other domains) have nothing to draw
            elif kind not in _SILENT:
                self.gaps.add("prim type %s" % kind, path)
        if self.dome is not None:
            scene["dome"] = self.dome
        # An instance finds its shapegroup only when the group is in the scene too; Mitsuba's
        # dictionary keys are plugin ids, which prim paths (with '/', ':') are not.
        items = [g for g in self._groups.values() if g is not None] + list(scene.values())
        return {"item_%06d" % k: v for k, v in enumerate(items)}

    def _dome(self, prim, out_dir, previous_dir):
        if self.dome is not None:
            self.gaps.add("a second DomeLight (the first kept)", str(prim.GetPath()))
            return
        if "StrataSkyAPI" in prim.GetAppliedSchemas() or prim.HasAttribute("strata:sky:model"):
            self.dome, self.sky_report = sky.bake(prim, self.t, self.options.blender_python,
                                                  self.options.blender_script, out_dir, previous_dir)
        else:
            self.dome = lights.dome(prim, self.t, self.gaps)
