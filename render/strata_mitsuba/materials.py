"""UsdPreviewSurface networks to Mitsuba BSDFs (and emitters), as a USD importer reads them.

diffuseColor, roughness, metallic, ior, clearcoat, opacity (with opacityThreshold), normal and
emissiveColor, each a constant or a UsdUVTexture (file, st through UsdTransform2d and
UsdPrimvarReader_float2, wrap modes, scale, bias, fallback, sourceColorSpace, the output
channel). Textures are decoded here (sRGB to linear, scale and bias, the channel) into
in-memory bitmaps, shared between materials that read the same file the same way.
The BSDF is mask(twosided(normalmap(surface))): two-sided as Blender renders every face.
The surface is the UsdPreviewSurface model itself where the material is a dielectric: a
Lambertian base under a GGX reflection with the dielectric Fresnel of `ior`, the base weighted
by what the reflection leaves (as Cycles' principled layers them). Mitsuba's `principled`
(Disney's diffuse, with its retro-reflection) renders rough ground 20 % brighter than that, so
it is kept for metals and clearcoats only.
"""

import functools
import os

import numpy as np
from pxr import Sdf, UsdShade

_SURFACE_INPUTS = ("diffuseColor", "roughness", "metallic", "opacity", "normal",
                   "emissiveColor", "ior", "clearcoat", "clearcoatRoughness",
                   "opacityThreshold", "useSpecularWorkflow", "specularColor", "occlusion",
                   "displacement")
_DEFAULTS = {"diffuseColor": (0.18, 0.18, 0.18), "roughness": 0.5, "metallic": 0.0,
             "opacity": 1.0, "emissiveColor": (0.0, 0.0, 0.0), "ior": 1.5, "clearcoat": 0.0,
             "clearcoatRoughness": 0.01, "opacityThreshold": 0.0, "useSpecularWorkflow": 0}


# The smallest GGX alpha rendered: a mirror-smooth input still gets a lobe Mitsuba can sample.
_MIN_ALPHA = 1e-4


def _srgb_to_linear(x):
    return np.where(x <= 0.04045, x / 12.92, ((x + 0.055) / 1.055) ** 2.4)


def _fresnel_dielectric(cos_i, eta):
    """Unpolarised Fresnel reflectance from outside a dielectric of relative index `eta`."""
    sin_t2 = (1.0 - cos_i ** 2) / eta ** 2
    cos_t = np.sqrt(np.maximum(0.0, 1.0 - sin_t2))
    rs = (cos_i - eta * cos_t) / (cos_i + eta * cos_t)
    rp = (eta * cos_i - cos_t) / (eta * cos_i + cos_t)
    return np.where(sin_t2 >= 1.0, 1.0, 0.5 * (rs ** 2 + rp ** 2))


@functools.lru_cache(maxsize=None)
def specular_albedo(alpha, eta, n=24):
    """The cosine-weighted mean directional albedo of a GGX reflection (roughness `alpha`,
    Smith shadowing) with a dielectric's Fresnel: the share of light the specular layer takes
    before the base sees it. Quadrature over view angles and visible-normal samples (Heitz
    2018), deterministic."""
    alpha = max(float(alpha), 1e-3)
    u = (np.arange(n) + 0.5) / n
    mu = np.sqrt(u)                                     # view cosines, cosine-weighted
    u1, u2 = np.meshgrid(u, u, indexing="ij")
    u1, u2 = u1.ravel(), u2.ravel()
    total = 0.0
    for m in mu:
        wo = np.array([np.sqrt(1.0 - m * m), 0.0, m])
        vh = np.array([alpha * wo[0], 0.0, wo[2]])
        vh /= np.linalg.norm(vh)
        t1 = np.array([0.0, 1.0, 0.0])                  # vh lies in the xz plane
        t2 = np.cross(vh, t1)
        r = np.sqrt(u1)
        phi = 2.0 * np.pi * u2
        p1, p2 = r * np.cos(phi), r * np.sin(phi)
        s = 0.5 * (1.0 + vh[2])
        p2 = (1.0 - s) * np.sqrt(np.maximum(0.0, 1.0 - p1 * p1)) + s * p2
        p3 = np.sqrt(np.maximum(0.0, 1.0 - p1 * p1 - p2 * p2))
        nh = p1[:, None] * t1 + p2[:, None] * t2 + p3[:, None] * vh
        h = np.stack([alpha * nh[:, 0], alpha * nh[:, 1], np.maximum(1e-6, nh[:, 2])], axis=1)
        h /= np.linalg.norm(h, axis=1, keepdims=True)
        cos_oh = h @ wo
        wi = 2.0 * cos_oh[:, None] * h - wo
        ok = wi[:, 2] > 0
        lam = lambda c: 0.5 * (np.sqrt(1.0 + alpha ** 2 * (1.0 - c * c) / np.maximum(c * c, 1e-12)) - 1.0)
        g1_i = 1.0 / (1.0 + lam(np.clip(wi[:, 2], 1e-6, 1.0)))
        total += np.mean(np.where(ok, _fresnel_dielectric(np.clip(cos_oh, 0.0, 1.0), eta) * g1_i, 0.0))
    return total / n


class Materials:
    """Translates and caches materials by prim path; textures by how they are read."""

    def __init__(self, stage, gaps):
        self.stage, self.gaps = stage, gaps
        self._bsdfs, self._emission, self._images, self._textures = {}, {}, {}, {}
        self.stats = {"materials": 0, "textures": 0, "texture_bytes": 0}

    # ---- textures -----------------------------------------------------------------------
    def _image(self, path):
        """Decoded image (rows bottom-up, so Mitsuba's v = USD's t), float32 0..1, and
        whether it was 8-bit (sRGB by `auto`)."""
        if path not in self._images:
            import mitsuba as mi
            bmp = mi.Bitmap(path)
            arr = np.array(bmp)
            eight = arr.dtype == np.uint8
            arr = arr.astype(np.float32) / (255.0 if eight else (65535.0 if arr.dtype == np.uint16 else 1.0))
            if arr.ndim == 2:
                arr = arr[:, :, None]
            self._images[path] = (np.ascontiguousarray(arr[::-1]), eight)
        return self._images[path]

    def _texture(self, shader, output, channels, where, post=None):
        """A Mitsuba texture dict for UsdUVTexture `shader`'s `output`, `channels` wide,
        or None (the file unreadable: its fallback is used, and the gap said)."""
        import mitsuba as mi
        asset = _input_value(shader, "file")
        fallback = _input_value(shader, "fallback") or (0.0, 0.0, 0.0, 1.0)
        path = asset.resolvedPath if isinstance(asset, Sdf.AssetPath) else None
        if not path or not os.path.isfile(path):
            self.gaps.add("texture file missing (fallback used)", where)
            return None
        space = str(_input_value(shader, "sourceColorSpace") or "auto")
        scale = np.array(_input_value(shader, "scale") or (1, 1, 1, 1), dtype=np.float32)
        bias = np.array(_input_value(shader, "bias") or (0, 0, 0, 0), dtype=np.float32)
        wrap_s = str(_input_value(shader, "wrapS") or "useMetadata")
        wrap_t = str(_input_value(shader, "wrapT") or "useMetadata")
        st_matrix = self._st_transform(shader, where)
        key = (path, output, space, tuple(scale), tuple(bias), wrap_s, channels, post)
        if key not in self._textures:
            try:
                img, eight = self._image(path)
            except Exception as e:  # noqa: BLE001 - an unreadable image file
                self.gaps.add("texture file unreadable (%s; fallback used)" % e, where)
                return None
            n = img.shape[2]
            rgba = np.concatenate([img[:, :, :min(n, 3)]] * (3 if n == 1 else 1) +
                                  ([img[:, :, 3:4]] if n == 4 else
                                   [np.full(img.shape[:2] + (1,), fallback[3], np.float32)]), axis=2) \
                if n != 2 else np.concatenate([img[:, :, :1]] * 3 + [img[:, :, 1:2]], axis=2)
            if space == "sRGB" or (space == "auto" and eight):
                rgba[:, :, :3] = _srgb_to_linear(rgba[:, :, :3])
            rgba = rgba * scale + bias
            pick = {"rgb": [0, 1, 2], "r": [0], "g": [1], "b": [2], "a": [3]}.get(output)
            if pick is None:
                self.gaps.add("UsdUVTexture output %s (rgb used)" % output, where)
                pick = [0, 1, 2]
            data = np.ascontiguousarray(rgba[:, :, pick], dtype=np.float32)
            if channels == 3 and data.shape[2] == 1:
                data = np.repeat(data, 3, axis=2)
            if post == "normal":
                # Tangent-space normals (-1..1) in the 0..1 encoding Mitsuba's normalmap decodes.
                data = data * 0.5 + 0.5
            elif post == "alpha":
                data = np.maximum(data * data, _MIN_ALPHA)     # roughness to GGX's alpha
            elif isinstance(post, tuple):
                data = data * post[1]                          # ("scale", k)
            elif post is not None:
                data = (data >= post).astype(np.float32)   # opacityThreshold: a cut-out
            data = np.ascontiguousarray(data, dtype=np.float32)
            self._textures[key] = mi.Bitmap(data)
            self.stats["textures"] += 1
            self.stats["texture_bytes"] += data.nbytes
        if wrap_s != wrap_t:
            self.gaps.add("different wrapS and wrapT (wrapS used)", where)
        wrap = {"repeat": "repeat", "mirror": "mirror", "clamp": "clamp"}.get(wrap_s, "repeat")
        if wrap_s == "black":
            self.gaps.add("wrap mode black (clamp used)", where)
            wrap = "clamp"
        tex = {"type": "bitmap", "bitmap": self._textures[key], "raw": True,
               "filter_type": "bilinear", "wrap_mode": wrap}
        if st_matrix is not None:
            tex["to_uv"] = mi.ScalarTransform4f(st_matrix.tolist())
        return tex

    def _st_transform(self, shader, where):
        """The UsdTransform2d between the texture and its primvar reader, as a 4x4 acting
        on (u, v, 0, 1), or None."""
        src = _source(shader, "st")
        if src is None:
            return None
        node, _ = src
        ident = str(UsdShade.Shader(node.GetPrim()).GetIdAttr().Get() or "")
        if ident == "UsdTransform2d":
            s = _input_value(node, "scale") or (1.0, 1.0)
            r = np.radians(float(_input_value(node, "rotation") or 0.0))
            tr = _input_value(node, "translation") or (0.0, 0.0)
            inner = _source(node, "in")
            if inner is not None:
                self._check_reader(inner[0], where)
            c, sn = np.cos(r), np.sin(r)
            m = np.eye(4)
            m[:2, :2] = np.array([[c, -sn], [sn, c]]) @ np.diag([s[0], s[1]])
            m[:2, 3] = tr
            return m
        self._check_reader(node, where)
        return None

    def _check_reader(self, node, where):
        shader = UsdShade.Shader(node.GetPrim())
        ident = str(shader.GetIdAttr().Get() or "")
        if ident.startswith("UsdPrimvarReader"):
            name = str(_input_value(node, "varname") or "st")
            if name not in ("st", "uv"):
                self.gaps.add("texture coordinates from primvar %s (st used)" % name, where)
        else:
            self.gaps.add("texture coordinates from %s (st used)" % ident, where)

    # ---- inputs -------------------------------------------------------------------------
    def _input(self, surface, name, channels, where, post=None):
        """A constant (float or RGB) or a Mitsuba texture dict for an input of the surface."""
        src = _source(surface, name)
        if src is not None:
            node, output = src
            ident = str(UsdShade.Shader(node.GetPrim()).GetIdAttr().Get() or "")
            if ident == "UsdUVTexture":
                tex = self._texture(node, output, channels, where, post)
                if tex is not None:
                    return tex
                fb = _input_value(node, "fallback") or (0.0, 0.0, 0.0, 1.0)
                return _pick(fb, output, channels)
            self.gaps.add("shader %s driving %s (its value or the default used)" % (ident, name),
                          where)
        value = _input_value(surface, name)
        if value is None:
            value = _DEFAULTS.get(name)
        if channels == 3:
            return tuple(float(x) for x in value)
        return float(value)

    # ---- materials ----------------------------------------------------------------------
    def bsdf(self, material_path, colour=None):
        """The BSDF dict of a material (None: the mesh's displayColor, or grey)."""
        key = (material_path, colour is not None)
        if key in self._bsdfs:
            return self._bsdfs[key]
        surface = self._surface(material_path)
        if surface is None:
            base = {"type": "mesh_attribute", "name": "vertex_color"} if colour is not None \
                else {"type": "rgb", "value": [0.18, 0.18, 0.18]}
            bsdf = {"type": "twosided", "bsdf": {"type": "diffuse", "reflectance": base}}
            self._bsdfs[key] = bsdf
            return bsdf
        where = str(material_path)
        self.stats["materials"] += 1
        for name in ("displacement",):
            if _source(surface, name) is not None or _input_value(surface, name):
                self.gaps.add("UsdPreviewSurface %s" % name, where)
        if int(_input_value(surface, "useSpecularWorkflow") or 0):
            self.gaps.add("specular workflow (rendered as metallic)", where)
        metallic = self._input(surface, "metallic", 1, where)
        ior = float(_input_value(surface, "ior") or 1.5)
        cc = float(_input_value(surface, "clearcoat") or 0.0)
        if isinstance(metallic, dict) or metallic > 0 or cc > 0:
            bsdf = self._principled(surface, metallic, ior, cc, where)
        else:
            bsdf = self._dielectric(surface, ior, where)
        normal_src = _source(surface, "normal")
        if normal_src is not None:
            n = self._input(surface, "normal", 3, where, post="normal")
            if isinstance(n, dict):
                bsdf = {"type": "normalmap", "normalmap": n, "bsdf": bsdf}
        bsdf = {"type": "twosided", "bsdf": bsdf}
        threshold = float(_input_value(surface, "opacityThreshold") or 0.0)
        opacity = self._input(surface, "opacity", 1, where, post=threshold if threshold > 0 else None)
        if isinstance(opacity, dict) or opacity < 1.0:
            if threshold > 0 and not isinstance(opacity, dict):
                opacity = 1.0 if opacity >= threshold else 0.0
            if isinstance(opacity, dict) or opacity < 1.0:
                bsdf = {"type": "mask", "opacity": _scalar(opacity), "bsdf": bsdf}
        self._bsdfs[key] = bsdf
        emissive = self._input(surface, "emissiveColor", 3, where)
        if isinstance(emissive, dict) or max(emissive) > 0:
            self._emission[material_path] = {"type": "area", "radiance": _spectrum(emissive)}
        return bsdf

    def _dielectric(self, surface, ior, where):
        """Lambertian base under a GGX dielectric reflection, the base weighted by the share
        the reflection leaves (its mean albedo; Cycles weighs by the albedo at the view's
        angle). Mitsuba blends BSDFs convexly, so both halves are doubled under an even blend;
        the doubled reflectances are bitmaps, which (unlike constants) may exceed 1."""
        # A texture comes back squared into alpha; a constant (or a fallback) as roughness.
        alpha = self._input(surface, "roughness", 1, where, post="alpha")
        if isinstance(alpha, dict):
            mean_alpha = float(np.mean(np.asarray(alpha["bitmap"])))
        else:
            alpha = mean_alpha = max(alpha * alpha, _MIN_ALPHA)
        base_weight = 2.0 * (1.0 - specular_albedo(round(mean_alpha, 3), round(ior, 3)))
        base = self._input(surface, "diffuseColor", 3, where, post=("scale", base_weight))
        if not isinstance(base, dict):
            base = _constant(tuple(base_weight * x for x in base))
        return {"type": "blendbsdf", "weight": 0.5,
                "bsdf_0": {"type": "diffuse", "reflectance": base},
                "bsdf_1": {"type": "roughconductor", "distribution": "ggx", "alpha": _scalar(alpha),
                           "eta": ior, "k": 0.0, "specular_reflectance": _constant((2.0, 2.0, 2.0))}}

    def _principled(self, surface, metallic, ior, clearcoat, where):
        """Mitsuba's principled BSDF, for metals and clearcoats."""
        p = {"type": "principled",
             "base_color": _spectrum(self._input(surface, "diffuseColor", 3, where)),
             "roughness": _scalar(self._input(surface, "roughness", 1, where)),
             "metallic": _scalar(metallic),
             "specular": min(1.0, ((ior - 1.0) / (ior + 1.0)) ** 2 / 0.08)}
        if clearcoat > 0:
            p["clearcoat"] = clearcoat
            p["clearcoat_gloss"] = 1.0 - float(_input_value(surface, "clearcoatRoughness") or 0.01)
        return p

    def emitter(self, material_path):
        """An area emitter for a material with emissiveColor, or None (after bsdf())."""
        return self._emission.get(material_path)

    def _surface(self, material_path):
        if material_path is None:
            return None
        prim = self.stage.GetPrimAtPath(material_path)
        mat = UsdShade.Material(prim)
        if not mat:
            return None
        shader = mat.ComputeSurfaceSource()[0]
        if not shader:
            self.gaps.add("material without a surface shader (grey used)", str(material_path))
            return None
        ident = str(shader.GetIdAttr().Get() or "")
        if ident != "UsdPreviewSurface":
            self.gaps.add("surface shader %s (grey used)" % ident, str(material_path))
            return None
        return shader


def _source(shader, name):
    """(connected shader, its output name) of an input, or None."""
    inp = shader.GetInput(name)
    if not inp:
        return None
    sources = inp.GetConnectedSources()[0]
    if not sources:
        return None
    return UsdShade.Shader(sources[0].source.GetPrim()), str(sources[0].sourceName)


def _input_value(shader, name):
    inp = shader.GetInput(name)
    if not inp:
        return None
    return inp.Get()


def _pick(rgba, output, channels):
    idx = {"r": 0, "g": 1, "b": 2, "a": 3}.get(output)
    if idx is not None:
        v = float(rgba[idx])
        return (v, v, v) if channels == 3 else v
    rgb = tuple(float(x) for x in rgba[:3])
    return rgb if channels == 3 else rgb[0]


def _constant(rgb):
    """A constant colour as a 1x1 bitmap: unlike an `rgb` reflectance it may exceed 1."""
    import mitsuba as mi
    return {"type": "bitmap", "bitmap": mi.Bitmap(np.full((1, 1, 3), rgb, np.float32)),
            "raw": True, "filter_type": "nearest"}


def _spectrum(v):
    return v if isinstance(v, dict) else {"type": "rgb", "value": list(v)}


def _scalar(v):
    return v if isinstance(v, dict) else float(v)
