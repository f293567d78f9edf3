"""Procedural Cycles shaders per StrataMaterialAPI family.

A Material whose family is known here gets its node tree rebuilt; any other keeps the
importer's UsdPreviewSurface network (the fallback every renderer reads).
"""

import bpy

INSTANCE_AOV = "strata_instance"


def _seed_offset(seed):
    """A deterministic texture-space offset from the material's seed (Blender noise has no
    seed input): three 16-bit slices of the 64-bit seed, scaled to +-1000."""
    s = int(seed) & 0xFFFFFFFFFFFFFFFF
    return tuple(((s >> (16 * k)) & 0xFFFF) / 65535.0 * 2000.0 - 1000.0 for k in range(3))


class _Builder:
    def __init__(self, mat):
        self.nt = mat.node_tree
        self.nt.nodes.clear()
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

    def coords(self, seed):
        tc = self.node("ShaderNodeTexCoord")
        mp = self.node("ShaderNodeMapping", inputs={"Location": _seed_offset(seed)})
        self.link(tc.outputs["Object"], mp.inputs["Vector"])
        return mp.outputs["Vector"]

    def noise(self, vec, scale, detail=4.0, roughness=0.55):
        n = self.node("ShaderNodeTexNoise", inputs={"Scale": scale, "Detail": detail,
                                                     "Roughness": roughness})
        self.link(vec, n.inputs["Vector"])
        return n.outputs["Fac"]

    def math(self, op, a, b, clamp=False):
        n = self.node("ShaderNodeMath", operation=op, use_clamp=clamp)
        for i, v in enumerate((a, b)):
            if isinstance(v, (int, float)):
                n.inputs[i].default_value = v
            else:
                self.link(v, n.inputs[i])
        return n.outputs[0]

    def mix(self, fac, a, b, blend="MIX"):
        n = self.node("ShaderNodeMix", data_type="RGBA", blend_type=blend)
        for sock, v in ((n.inputs[0], fac), (n.inputs[6], a), (n.inputs[7], b)):
            if isinstance(v, (int, float)):
                sock.default_value = v
            elif isinstance(v, tuple):
                sock.default_value = tuple(v) + (1.0,) * (4 - len(v))
            else:
                self.link(v, sock)
        return n.outputs[2]

    def attr(self, name):
        return self.node("ShaderNodeAttribute", attribute_name=name, attribute_type="GEOMETRY")

    def instance_aov(self):
        """AOV "strata_instance": 1 + the PointInstancer instance's index into its `ids`
        (the point attribute strata_instance_index, read from the instancer), 0 elsewhere."""
        a = self.node("ShaderNodeAttribute", attribute_name="strata_instance_index",
                      attribute_type="INSTANCER")
        plus = self.math("ADD", a.outputs["Fac"], 1.0)
        has = self.node("ShaderNodeAttribute", attribute_name="strata_instance_index",
                        attribute_type="INSTANCER")
        # Alpha is 1 where the attribute exists, 0 where it does not.
        val = self.math("MULTIPLY", plus, has.outputs["Alpha"])
        aov = self.node("ShaderNodeOutputAOV")
        aov.aov_name = INSTANCE_AOV
        self.link(val, aov.inputs["Value"])

    def feed(self, socket, v):
        """A constant or a node output into an input socket."""
        if isinstance(v, (int, float)):
            socket.default_value = v
        elif isinstance(v, tuple):
            socket.default_value = tuple(v) + (1.0,) * (len(socket.default_value) - len(v))
        else:
            self.link(v, socket)

    def finish(self, color, roughness, normal, translucency=0.0):
        """Principled BSDF into the material output; thin parts (translucency > 0) also let
        light through: a Translucent BSDF of the same colour mixed in by that share."""
        self.instance_aov()
        bsdf = self.node("ShaderNodeBsdfPrincipled")
        self.feed(bsdf.inputs["Base Color"], color)
        self.feed(bsdf.inputs["Roughness"], roughness)
        if normal is not None:
            self.link(normal, bsdf.inputs["Normal"])
        out = self.node("ShaderNodeOutputMaterial")
        shader = bsdf.outputs["BSDF"]
        if translucency > 0.0:
            thin = self.node("ShaderNodeBsdfTranslucent")
            self.feed(thin.inputs["Color"], color)
            mix = self.node("ShaderNodeMixShader", inputs={"Fac": float(translucency)})
            self.link(shader, mix.inputs[1])
            self.link(thin.outputs["BSDF"], mix.inputs[2])
            shader = mix.outputs["Shader"]
        self.link(shader, out.inputs["Surface"])
        return bsdf

    def per_instance(self, color, hue=0.03, value=0.25):
        """The colour varied per object and per PointInstancer instance (Object Info's random
        number, which Cycles draws per instance): hue by up to +-hue, value by up to +-value."""
        info = self.node("ShaderNodeObjectInfo")
        centred = self.math("SUBTRACT", info.outputs["Random"], 0.5)
        hsv = self.node("ShaderNodeHueSaturation")
        self.link(self.math("ADD", self.math("MULTIPLY", centred, 2.0 * hue), 0.5), hsv.inputs["Hue"])
        self.link(self.math("ADD", self.math("MULTIPLY", centred, 2.0 * value), 1.0), hsv.inputs["Value"])
        self.feed(hsv.inputs["Color"], color)
        return hsv.outputs["Color"]


def build_terrain_ground(mat, spec):
    """terrainGround: the terrain's vertex colour (displayColor, grass/earth from the
    generator), pulled toward the family's grass/earth colours by large-scale noise and varied
    in brightness by fine noise; noise-varied roughness and a fine noise bump."""
    p = spec["params"]
    grass = tuple(p.get("grassColor", (0.16, 0.22, 0.07)))[:3]
    earth = tuple(p.get("earthColor", (0.24, 0.18, 0.12)))[:3]
    b = _Builder(mat)
    vec = b.coords(spec["seed"])
    patches = b.noise(vec, 0.08, 3.0, 0.5)
    fine = b.noise(vec, 6.0, 6.0, 0.6)
    patch_mask = b.node("ShaderNodeMapRange", inputs={"From Min": 0.42, "From Max": 0.62})
    b.link(patches, patch_mask.inputs["Value"])
    family = b.mix(patch_mask.outputs["Result"], grass, earth)
    vcol = b.attr("displayColor").outputs["Color"]
    base = b.mix(0.3, vcol, family)
    shade = b.node("ShaderNodeMapRange", inputs={"To Min": 0.8, "To Max": 1.2})
    b.link(fine, shade.inputs["Value"])
    color = b.mix(1.0, base, shade.outputs["Result"], blend="MULTIPLY")
    rough = b.node("ShaderNodeMapRange", inputs={"To Min": 0.82, "To Max": 0.98})
    b.link(fine, rough.inputs["Value"])
    bump = b.node("ShaderNodeBump", inputs={"Strength": 0.35, "Distance": 0.02})
    b.link(b.noise(vec, 24.0, 4.0, 0.6), bump.inputs["Height"])
    return b.finish(color, rough.outputs["Result"], bump.outputs["Normal"])


def build_stone(mat, spec):
    """stone: vertex colour darkened by the cavity attribute (params:cavityMask names it,
    default "cavity"), varied by noise; a voronoi + noise bump; noise-varied roughness."""
    p = spec["params"]
    cavity_name = str(p.get("cavityMask", "cavity"))
    b = _Builder(mat)
    vec = b.coords(spec["seed"])
    vcol = b.attr("displayColor").outputs["Color"]
    cav = b.attr(cavity_name).outputs["Fac"]
    darken = b.node("ShaderNodeMapRange", inputs={"To Min": 1.0, "To Max": 0.35})
    b.link(cav, darken.inputs["Value"])
    fine = b.noise(vec, 9.0, 5.0, 0.6)
    shade = b.node("ShaderNodeMapRange", inputs={"To Min": 0.8, "To Max": 1.2})
    b.link(fine, shade.inputs["Value"])
    c1 = b.mix(1.0, vcol, darken.outputs["Result"], blend="MULTIPLY")
    color = b.mix(1.0, c1, shade.outputs["Result"], blend="MULTIPLY")
    vor = b.node("ShaderNodeTexVoronoi", inputs={"Scale": 3.5})
    vor.feature = "F1"
    b.link(vec, vor.inputs["Vector"])
    height = b.math("ADD", vor.outputs["Distance"], b.math("MULTIPLY", fine, 0.5))
    bump = b.node("ShaderNodeBump", inputs={"Strength": 0.4, "Distance": 0.03})
    b.link(height, bump.inputs["Height"])
    rough = b.node("ShaderNodeMapRange", inputs={"To Min": 0.65, "To Max": 0.9})
    b.link(fine, rough.inputs["Value"])
    return b.finish(color, rough.outputs["Result"], bump.outputs["Normal"])


def _plant_color(b, spec):
    """A plant part's albedo: its vertex colours (displayColor, per leaf or blade) where the
    mesh has them, else the family's baseColor; varied per instance."""
    base = tuple(spec["params"].get("baseColor", (0.2, 0.2, 0.2)))[:3]
    vcol = b.attr("displayColor")
    # Alpha is 1 where the mesh carries the attribute.
    color = b.mix(vcol.outputs["Alpha"], base, vcol.outputs["Color"])
    return b.per_instance(color)


def _plant_surface(mat, spec, scale, shade, bump, roughness):
    """A plant part's vertex colour varied per instance and by noise of `scale` (veins,
    blotches) within `shade` (low, high), a bump of (strength, distance), the family's
    roughness and, where it says so, light let through (params:translucency)."""
    p = spec["params"]
    b = _Builder(mat)
    vec = b.coords(spec["seed"])
    fine = b.noise(vec, scale, 3.5, 0.55)
    shaded = b.node("ShaderNodeMapRange", inputs={"To Min": shade[0], "To Max": shade[1]})
    b.link(fine, shaded.inputs["Value"])
    color = b.mix(1.0, _plant_color(b, spec), shaded.outputs["Result"], blend="MULTIPLY")
    bumped = b.node("ShaderNodeBump", inputs={"Strength": bump[0], "Distance": bump[1]})
    b.link(fine, bumped.inputs["Height"])
    return b.finish(color, float(p.get("roughness", roughness)), bumped.outputs["Normal"],
                    float(p.get("translucency", 0.0)))


def build_thin(mat, spec):
    """leaf, petal, moss: thin, translucent surfaces with fine veins and a faint bump."""
    return _plant_surface(mat, spec, 40.0, (0.85, 1.1), (0.15, 0.002), 0.5)


def build_solid(mat, spec):
    """stem, cactus, spine, mushroom: closed plant bodies with coarser blotches and bump."""
    return _plant_surface(mat, spec, 25.0, (0.85, 1.12), (0.25, 0.003), 0.6)


def build_bark(mat, spec):
    """bark: vertex colour with furrows along the stem. The mesh's st are metres around and
    along each branch, so a noise stretched along v makes ridges of one world scale on trunk
    and twig alike; the ridges darken the colour and drive a bump."""
    p = spec["params"]
    b = _Builder(mat)
    uv = b.node("ShaderNodeUVMap", uv_map="st")
    scale = b.node("ShaderNodeMapping", inputs={"Scale": (1.0 / max(float(p.get("furrow_scale", 0.04)), 1e-3),
                                                          1.0 / max(4.0 * float(p.get("furrow_scale", 0.04)), 1e-3),
                                                          1.0)})
    b.link(uv.outputs["UV"], scale.inputs["Vector"])
    ridges = b.noise(scale.outputs["Vector"], 1.0, 6.0, 0.6)
    furrow = b.node("ShaderNodeMapRange", inputs={"From Min": 0.35, "From Max": 0.65, "To Min": 0.55, "To Max": 1.1})
    b.link(ridges, furrow.inputs["Value"])
    color = b.mix(1.0, _plant_color(b, spec), furrow.outputs["Result"], blend="MULTIPLY")
    bump = b.node("ShaderNodeBump", inputs={"Strength": 0.6, "Distance": 0.01})
    b.link(ridges, bump.inputs["Height"])
    return b.finish(color, float(p.get("roughness", 0.85)), bump.outputs["Normal"])


FAMILIES = {"terrainGround": build_terrain_ground, "stone": build_stone, "bark": build_bark,
            "leaf": build_thin, "petal": build_thin, "moss": build_thin, "stem": build_solid,
            "cactus": build_solid, "spine": build_solid, "mushroom": build_solid}


def build_materials(ctx):
    """Rebuild each imported Material whose StrataMaterialAPI family is known. Returns
    {prim path: (material name, family, "procedural" | "preview-surface fallback")}."""
    done = {}
    for path, spec in sorted(ctx["info"]["materials"].items()):
        for idb in ctx["prim_map"].get(path, []):
            if not isinstance(idb, bpy.types.Material):
                continue
            build = FAMILIES.get(spec["family"])
            if build is None:
                done[path] = (idb.name, spec["family"], "preview-surface fallback")
                continue
            build(idb, spec)
            idb["strata_material_family"] = spec["family"]
            done[path] = (idb.name, spec["family"], "procedural")
    return done
