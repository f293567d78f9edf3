"""Cycles shaders from Strata's material graphs.

Every library material carries its family's shading graph as JSON
(strata:material:graph, written by the materials crate) and its parameter values
(strata:material:params:*). This module turns the graph into Cycles nodes one for one; a
parameter input reads the composed value, so an override layer's change reaches the shader.
Materials on one mesh that name a weight primvar (the terrain's regions) are blended into one
shader by those weights. A material without a graph keeps the importer's UsdPreviewSurface
network, the fallback every renderer reads; so does every material with --preview-surface.
"""

import json

import bpy

INSTANCE_AOV = "strata_instance"


def _seed_offset(seed):
    """A deterministic texture-space offset from the material's seed (Blender noise has no
    seed input): three 16-bit slices of the 64-bit seed, scaled to +-1000."""
    s = int(seed) & 0xFFFFFFFFFFFFFFFF
    return tuple(((s >> (16 * k)) & 0xFFFF) / 65535.0 * 2000.0 - 1000.0 for k in range(3))


class StrataMaterialError(Exception):
    pass


class _Builder:
    def __init__(self, nt):
        self.nt = nt
        self.x = 0

    def node(self, kind, **props):
        n = self.nt.nodes.new(kind)
        n.location = (self.x, 0)
        self.x += 200
        inputs = props.pop("inputs", {})
        for k, v in props.items():
            setattr(n, k, v)
        for k, v in inputs.items():
            n.inputs[k].default_value = v
        return n

    def link(self, a, b):
        self.nt.links.new(a, b)

    def feed(self, socket, v):
        """A constant (float or tuple) or a node output into an input socket."""
        if isinstance(v, (int, float)):
            if hasattr(socket.default_value, "__len__"):
                socket.default_value = (float(v),) * len(socket.default_value)
            else:
                socket.default_value = float(v)
        elif isinstance(v, tuple):
            if hasattr(socket.default_value, "__len__"):
                socket.default_value = tuple(v) + (1.0,) * (len(socket.default_value) - len(v))
            else:  # a colour into a float socket: its luminance, as Cycles converts
                socket.default_value = 0.2126 * v[0] + 0.7152 * v[1] + 0.0722 * v[2]
        else:
            self.link(v, socket)

    def math(self, op, a, b=0.0, clamp=False):
        n = self.node("ShaderNodeMath", operation=op, use_clamp=clamp)
        self.feed(n.inputs[0], a)
        self.feed(n.inputs[1], b)
        return n.outputs[0]

    def mix(self, t, a, b, color=True, blend="MIX"):
        n = self.node("ShaderNodeMix", data_type="RGBA" if color else "FLOAT", blend_type=blend,
                      clamp_factor=True)
        ins = (n.inputs[0], n.inputs[6], n.inputs[7]) if color else (n.inputs[0], n.inputs[2],
                                                                      n.inputs[3])
        for sock, v in zip(ins, (t, a, b)):
            self.feed(sock, v)
        return n.outputs[2] if color else n.outputs[0]

    def instance_aov(self):
        """AOV "strata_instance": 1 + the PointInstancer instance's index into its `ids`
        (the point attribute strata_instance_index, read from the instancer), 0 elsewhere."""
        a = self.node("ShaderNodeAttribute", attribute_name="strata_instance_index",
                      attribute_type="INSTANCER")
        plus = self.math("ADD", a.outputs["Fac"], 1.0)
        # Alpha is 1 where the attribute exists, 0 where it does not.
        val = self.math("MULTIPLY", plus, a.outputs["Alpha"])
        aov = self.node("ShaderNodeOutputAOV")
        aov.aov_name = INSTANCE_AOV
        self.link(val, aov.inputs["Value"])


_MATH = {"add": "ADD", "subtract": "SUBTRACT", "multiply": "MULTIPLY", "divide": "DIVIDE",
         "power": "POWER", "minimum": "MINIMUM", "maximum": "MAXIMUM", "absolute": "ABSOLUTE",
         "sine": "SINE", "fract": "FRACT"}


class _Graph:
    """One material's graph in a node tree: `outputs()` gives the sockets (or constants) of
    colour, roughness, height, translucency, emission and transmission."""

    def __init__(self, b, spec, where, attributes):
        self.b, self.spec, self.where = b, spec, where
        # Attribute names every mesh using the material has: a missing attribute reads as
        # black with alpha 1 in Cycles, so the graph's fallback is used outright instead.
        self.attributes = attributes
        try:
            self.g = json.loads(spec["graph"])
        except ValueError as e:
            raise StrataMaterialError("%s: strata:material:graph is not valid JSON: %s" % (where, e))
        self.values = []
        self.coords = None

    def param(self, name):
        if name not in self.spec["params"]:
            raise StrataMaterialError("%s: the graph reads strata:material:params:%s, which the "
                                      "prim does not have" % (self.where, name))
        v = self.spec["params"][name]
        return tuple(float(x) for x in v) if isinstance(v, tuple) else float(v)

    def get(self, i):
        if isinstance(i, (int, float)):
            return float(i)
        if isinstance(i, list):
            return tuple(float(x) for x in i)
        if "param" in i:
            return self.param(i["param"])
        out = self.values[i["node"]]
        return out[i.get("out", 0)]

    def position(self):
        # Object space offset by the seed: the pattern sticks to the object, and two materials
        # of one family differ.
        if self.coords is None:
            mp = self.b.node("ShaderNodeMapping", vector_type="POINT",
                             inputs={"Location": _seed_offset(self.spec["seed"])})
            rest = self.spec.get("rest")
            if rest and rest in self.attributes:
                # A skinned surface's bind pose: the coat stays on the skin as it moves.
                a = self.b.node("ShaderNodeAttribute", attribute_name=rest, attribute_type="GEOMETRY")
                self.b.link(a.outputs["Vector"], mp.inputs["Vector"])
            else:
                tc = self.b.node("ShaderNodeTexCoord")
                self.b.link(tc.outputs["Object"], mp.inputs["Vector"])
            self.coords = mp.outputs["Vector"]
        return self.coords

    def build(self):
        b = self.b
        for n in self.g["nodes"]:
            op = n["op"]
            if op == "position":
                out = [self.position()]
            elif op == "uv":
                out = [b.node("ShaderNodeUVMap", uv_map="st").outputs["UV"]]
            elif op == "up":
                geo = b.node("ShaderNodeNewGeometry")
                # The geometric normal in object space.
                tr = b.node("ShaderNodeVectorTransform", vector_type="NORMAL",
                            convert_from="WORLD", convert_to="OBJECT")
                b.link(geo.outputs["True Normal"], tr.inputs["Vector"])
                sep = b.node("ShaderNodeSeparateXYZ")
                b.link(tr.outputs["Vector"], sep.inputs["Vector"])
                out = [sep.outputs["Z"]]
            elif op == "facing":
                # Blend 0.5: 1 - |cos| of the angle between the shading normal and the view.
                lw = b.node("ShaderNodeLayerWeight", inputs={"Blend": 0.5})
                out = [lw.outputs["Facing"]]
            elif op == "attribute":
                if n["name"] in self.attributes:
                    a = b.node("ShaderNodeAttribute", attribute_name=n["name"], attribute_type="GEOMETRY")
                    out = [a.outputs["Fac"]]
                else:
                    out = [float(n["default"])]
            elif op == "vertex_color":
                if "displayColor" in self.attributes:
                    a = b.node("ShaderNodeAttribute", attribute_name="displayColor",
                               attribute_type="GEOMETRY")
                    out = [a.outputs["Color"]]
                else:
                    out = [self.get(n["fallback"])]
            elif op == "stretch":
                v = b.node("ShaderNodeVectorMath", operation="MULTIPLY")
                b.feed(v.inputs[0], self.get(n["v"]))
                v.inputs[1].default_value = n["by"]
                out = [v.outputs["Vector"]]
            elif op == "warp":
                t = b.node("ShaderNodeTexNoise", noise_dimensions="3D", normalize=True,
                           inputs={"Detail": 2.0, "Roughness": 0.5, "Lacunarity": 2.0})
                b.feed(t.inputs["Vector"], self.get(n["v"]))
                b.feed(t.inputs["Scale"], self.get(n["scale"]))
                centred = b.node("ShaderNodeVectorMath", operation="MULTIPLY_ADD")
                b.link(t.outputs["Color"], centred.inputs[0])
                centred.inputs[1].default_value = (2.0, 2.0, 2.0)
                centred.inputs[2].default_value = (-1.0, -1.0, -1.0)
                scaled = b.node("ShaderNodeVectorMath", operation="SCALE")
                b.link(centred.outputs["Vector"], scaled.inputs[0])
                b.feed(scaled.inputs["Scale"], self.get(n["amount"]))
                add = b.node("ShaderNodeVectorMath", operation="ADD")
                b.feed(add.inputs[0], self.get(n["v"]))
                b.link(scaled.outputs["Vector"], add.inputs[1])
                out = [add.outputs["Vector"]]
            elif op == "noise":
                t = b.node("ShaderNodeTexNoise", noise_dimensions="3D", normalize=True,
                           inputs={"Detail": float(n["detail"]), "Roughness": float(n["roughness"]),
                                   "Lacunarity": 2.0, "Distortion": 0.0})
                b.feed(t.inputs["Vector"], self.get(n["v"]))
                b.feed(t.inputs["Scale"], self.get(n["scale"]))
                out = [t.outputs["Fac"]]
            elif op == "voronoi":
                feature = {"f1": "F1", "edge": "DISTANCE_TO_EDGE"}[n["feature"]]
                t = b.node("ShaderNodeTexVoronoi", voronoi_dimensions="3D", feature=feature,
                           distance="EUCLIDEAN", inputs={"Randomness": float(n["randomness"])})
                b.feed(t.inputs["Vector"], self.get(n["v"]))
                b.feed(t.inputs["Scale"], self.get(n["scale"]))
                if feature == "F1":
                    sep = b.node("ShaderNodeSeparateColor")
                    b.link(t.outputs["Color"], sep.inputs["Color"])
                    out = [t.outputs["Distance"], sep.outputs[0]]
                else:
                    # Distance to edge has no cell colour: an F1 twin gives it.
                    f1 = b.node("ShaderNodeTexVoronoi", voronoi_dimensions="3D", feature="F1",
                                distance="EUCLIDEAN", inputs={"Randomness": float(n["randomness"])})
                    b.feed(f1.inputs["Vector"], self.get(n["v"]))
                    b.feed(f1.inputs["Scale"], self.get(n["scale"]))
                    sep = b.node("ShaderNodeSeparateColor")
                    b.link(f1.outputs["Color"], sep.inputs["Color"])
                    out = [t.outputs["Distance"], sep.outputs[0]]
            elif op == "component":
                sep = b.node("ShaderNodeSeparateXYZ")
                b.feed(sep.inputs["Vector"], self.get(n["v"]))
                out = [sep.outputs[int(n["axis"])]]
            elif op == "math":
                out = [b.math(_MATH[n["f"]], self.get(n["a"]), self.get(n["b"]))]
            elif op == "ramp":
                r = b.node("ShaderNodeMapRange", data_type="FLOAT", clamp=True,
                           interpolation_type="SMOOTHSTEP" if n["smooth"] else "LINEAR",
                           inputs={"To Min": 0.0, "To Max": 1.0})
                b.feed(r.inputs["Value"], self.get(n["x"]))
                b.feed(r.inputs["From Min"], self.get(n["lo"]))
                b.feed(r.inputs["From Max"], self.get(n["hi"]))
                out = [r.outputs["Result"]]
            elif op == "mix":
                out = [b.mix(self.get(n["t"]), self.get(n["a"]), self.get(n["b"]),
                             color=n["ty"] != "f")]
            elif op == "tint":
                v = b.node("ShaderNodeVectorMath", operation="SCALE")
                b.feed(v.inputs[0], self.get(n["c"]))
                b.feed(v.inputs["Scale"], self.get(n["k"]))
                out = [v.outputs["Vector"]]
            elif op == "relief":
                if self.spec.get("relief") and self.spec["relief"] in self.attributes:
                    a = b.node("ShaderNodeAttribute", attribute_name=self.spec["relief"],
                               attribute_type="GEOMETRY")
                    out = [a.outputs["Fac"]]
                else:
                    out = [self.get(n["of"])]
            elif op == "per_instance":
                out = [self.per_instance(self.get(n["c"]), float(n["hue"]), float(n["value"]))]
            else:
                raise StrataMaterialError("%s: unknown graph node %r" % (self.where, op))
            self.values.append(out)
        o = self.g["outputs"]
        return {
            "color": self.get(o["color"]),
            "roughness": self.get(o["roughness"]),
            "height": self.get(o["height"]) if o.get("height") is not None else None,
            "bump_distance": float(o.get("bump_distance", 0.0)),
            "translucency": self.get(o["translucency"]),
            "emission": self.get(o["emission"]) if o.get("emission") is not None else None,
            "emission_strength": float(o.get("emission_strength", 0.0)),
            "metallic": float(o.get("metallic", 0.0)),
            "ior": float(o.get("ior", 1.5)),
            "transmission": self.get(o["transmission"]) if o.get("transmission") is not None else None,
        }

    def per_instance(self, color, hue, value):
        """The colour varied per object and per PointInstancer instance: hue by up to +-hue,
        value by up to +-value. The random number is white noise of (instance index, object
        pass index, material seed), all set by Strata, not Object Info's random, which hashes
        Blender's object names and so follows the order the importer happened to name them
        in. All parts of one plant instance vary alike."""
        b = self.b
        inst = b.node("ShaderNodeAttribute", attribute_name="strata_instance_index",
                      attribute_type="INSTANCER")
        info = b.node("ShaderNodeObjectInfo")
        key = b.node("ShaderNodeCombineXYZ")
        b.link(inst.outputs["Fac"], key.inputs["X"])
        b.link(info.outputs["Object Index"], key.inputs["Y"])
        key.inputs["Z"].default_value = (int(self.spec["seed"]) % 65521) / 65521.0
        noise = b.node("ShaderNodeTexWhiteNoise", noise_dimensions="3D")
        b.link(key.outputs["Vector"], noise.inputs["Vector"])
        centred = b.math("SUBTRACT", noise.outputs["Value"], 0.5)
        hsv = b.node("ShaderNodeHueSaturation")
        b.link(b.math("ADD", b.math("MULTIPLY", centred, 2.0 * hue), 0.5), hsv.inputs["Hue"])
        b.link(b.math("ADD", b.math("MULTIPLY", centred, 2.0 * value), 1.0), hsv.inputs["Value"])
        b.feed(hsv.inputs["Color"], color)
        return hsv.outputs["Color"]


def _weighted(b, parts, key, color):
    """Sum of weight x part[key] over parts [(weight socket or None, outputs)]."""
    total = None
    for w, o in parts:
        v = o[key]
        if v is None:
            v = 0.0
        term = v if w is None else (b.mix(1.0, v, w, blend="MULTIPLY") if color
                                    else b.math("MULTIPLY", v, w))
        total = term if total is None else (b.mix(1.0, total, term, blend="ADD") if color
                                            else b.math("ADD", total, term))
    return total


def _grey(b, v):
    """A float (socket or constant) as a grey colour."""
    if isinstance(v, (int, float)):
        return (float(v),) * 3
    c = b.node("ShaderNodeCombineColor")
    for k in range(3):
        b.link(v, c.inputs[k])
    return c.outputs["Color"]


def _surface(b, parts):
    """One Principled BSDF from the (weighted) graphs' outputs, into the material output."""
    b.instance_aov()
    bsdf = b.node("ShaderNodeBsdfPrincipled")
    color = _weighted(b, parts, "color", True)
    b.feed(bsdf.inputs["Base Color"], color)
    b.feed(bsdf.inputs["Roughness"], _weighted(b, parts, "roughness", False))
    bsdf.inputs["Metallic"].default_value = max(o["metallic"] for _, o in parts)
    bsdf.inputs["IOR"].default_value = parts[0][1]["ior"]
    bumped = [(w, dict(o, height_m=(b.math("MULTIPLY", o["height"], o["bump_distance"])
                                    if o["height"] is not None else 0.0))) for w, o in parts]
    if any(o["height"] is not None for _, o in parts):
        bump = b.node("ShaderNodeBump", inputs={"Strength": 1.0, "Distance": 1.0})
        b.feed(bump.inputs["Height"], _weighted(b, bumped, "height_m", False))
        b.link(bump.outputs["Normal"], bsdf.inputs["Normal"])
    if any(o["emission"] is not None for _, o in parts):
        b.feed(bsdf.inputs["Emission Color"], _weighted(b, parts, "emission", True))
        bsdf.inputs["Emission Strength"].default_value = max(o["emission_strength"] for _, o in parts)
    out = b.node("ShaderNodeOutputMaterial")
    shader = bsdf.outputs["BSDF"]
    translucency = [o["translucency"] for _, o in parts]
    if any(t != 0.0 for t in translucency):
        # A thin part lets the share t of the light through and diffusely reflects the rest;
        # its gloss is the surface's and stays whole: Principled of colour (1 - t) plus a
        # Translucent BSDF of colour t (the baked fallback's diffuse is the reflected share).
        t = _weighted(b, parts, "translucency", False)
        keep = b.math("SUBTRACT", 1.0, t)
        b.feed(bsdf.inputs["Base Color"], b.mix(1.0, color, _grey(b, keep), blend="MULTIPLY"))
        thin = b.node("ShaderNodeBsdfTranslucent")
        b.feed(thin.inputs["Color"], b.mix(1.0, color, _grey(b, t), blend="MULTIPLY"))
        add = b.node("ShaderNodeAddShader")
        b.link(shader, add.inputs[0])
        b.link(thin.outputs["BSDF"], add.inputs[1])
        shader = add.outputs["Shader"]
    if any(o["transmission"] is not None for _, o in parts):
        # A see-through film (the supplement's jellyfish): the share t passes straight through
        # a Transparent BSDF tinted by the colour, and the rest is the surface, refracting
        # that share too, so that the body reads glassy rather than milky. The graph has made
        # t smaller edge-on (its Fresnel), where the film shows.
        t = _weighted(b, parts, "transmission", False)
        b.feed(bsdf.inputs["Transmission Weight"], t)
        clear = b.node("ShaderNodeBsdfTransparent")
        b.feed(clear.inputs["Color"], b.mix(0.5, (1.0, 1.0, 1.0), color))
        through = b.node("ShaderNodeMixShader")
        b.feed(through.inputs["Fac"], t)
        b.link(shader, through.inputs[1])
        b.link(clear.outputs["BSDF"], through.inputs[2])
        shader = through.outputs["Shader"]
    b.link(shader, out.inputs["Surface"])
    return bsdf


def _attributes_of(mat):
    """Attribute names that every mesh object using `mat` has (none if no mesh uses it)."""
    names = None
    for obj in bpy.data.objects:
        if obj.type != "MESH" or not any(s.material == mat for s in obj.material_slots):
            continue
        have = {a.name for a in obj.data.attributes}
        names = have if names is None else names & have
    return names or set()


def build_material(mat, specs, attributes=None):
    """Rebuilds `mat`'s node tree from [(prim path, spec)]: one graph, or several blended by
    their weight primvars."""
    if attributes is None:
        attributes = _attributes_of(mat)
    mat.use_nodes = True
    nt = mat.node_tree
    nt.nodes.clear()
    b = _Builder(nt)
    parts = []
    weights = []
    for path, spec in specs:
        outputs = _Graph(b, spec, path, attributes).build()
        w = None
        if len(specs) > 1:
            a = b.node("ShaderNodeAttribute", attribute_name=spec["weight"], attribute_type="GEOMETRY")
            w = a.outputs["Fac"]
            weights.append(w)
        parts.append((w, outputs))
    if weights:
        # Normalised, so that interpolation across a triangle never dims the blend.
        total = weights[0]
        for w in weights[1:]:
            total = b.math("ADD", total, w)
        total = b.math("MAXIMUM", total, 1e-4)
        parts = [(b.math("DIVIDE", w, total), o) for (w, o) in parts]
    _surface(b, parts)


def build_materials(ctx, preview_surface=False, fallback=()):
    """Rebuild each imported Material that has a graph; with `preview_surface`, keep every
    importer network (the fallback) as a renderer without Strata's hook would. Materials on one
    object that name weight primvars become one blend on all of that object's slots. Returns
    {prim path: (material name, family, "procedural" | "preview-surface fallback" | reason)}."""
    done = {}
    by_name = {}
    for path, spec in sorted(ctx["info"]["materials"].items()):
        for idb in ctx["prim_map"].get(path, []):
            if isinstance(idb, bpy.types.Material):
                by_name[idb.name] = (path, spec, idb)
                if preview_surface:
                    done[path] = (idb.name, spec["family"], "preview-surface fallback (asked)")
                elif path in fallback:
                    done[path] = (idb.name, spec["family"],
                                  "preview-surface fallback (the library rejects it)")
                elif not spec.get("graph"):
                    done[path] = (idb.name, spec["family"], "preview-surface fallback (no graph)")
    if preview_surface:
        return done
    blended = set()
    for obj in bpy.data.objects:
        slots = [s.material for s in getattr(obj, "material_slots", []) if s.material]
        members = [by_name[m.name] for m in slots if m.name in by_name and by_name[m.name][1].get("weight")
                   and by_name[m.name][0] not in done]
        if len(members) < 2:
            continue
        key = tuple(sorted(p for p, _, _ in members))
        mat = bpy.data.materials.new("strata_blend")
        build_material(mat, [(p, s) for p, s, _ in sorted(members, key=lambda m: m[0])],
                       {a.name for a in obj.data.attributes})
        for slot in obj.material_slots:
            if slot.material and slot.material.name in by_name and by_name[slot.material.name][1].get("weight"):
                slot.material = mat
        for p, s, idb in members:
            done[p] = (mat.name, s["family"], "procedural (blended: %s)" % ", ".join(key))
            blended.add(p)
    for name, (path, spec, idb) in sorted(by_name.items()):
        if path in blended or not spec.get("graph") or path in done:
            continue
        build_material(idb, [(path, spec)])
        idb["strata_material_family"] = spec["family"]
        done[path] = (idb.name, spec["family"], "procedural")
    return done
