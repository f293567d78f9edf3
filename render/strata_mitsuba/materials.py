"""UsdPreviewSurface networks to Mitsuba BSDFs (and emitters), as a USD importer reads them.

diffuseColor, roughness, metallic, ior, clearcoat, opacity (with opacityThreshold), normal and
emissiveColor, each a constant or a UsdUVTexture (file, st through UsdTransform2d and
UsdPrimvarReader_float2, wrap modes, scale, bias, fallback, sourceColorSpace, the output
channel). Textures are decoded here (sRGB to linear, scale and bias, the channel) into
in-memory bitmaps, shared between materials that read the same file the same way.
The BSDF is mask(twosided(normalmap(principled))): two-sided as Blender renders every face.
"""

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


def _srgb_to_linear(x):
    return np.where(x <= 0.04045, x / 12.92, ((x + 0.055) / 1.055) ** 2.4)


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
        p = {"type": "principled",
             "base_color": _spectrum(self._input(surface, "diffuseColor", 3, where)),
             "roughness": _scalar(self._input(surface, "roughness", 1, where)),
             "metallic": _scalar(self._input(surface, "metallic", 1, where))}
        ior = float(_input_value(surface, "ior") or 1.5)
        p["specular"] = min(1.0, ((ior - 1.0) / (ior + 1.0)) ** 2 / 0.08)
        cc = float(_input_value(surface, "clearcoat") or 0.0)
        if cc > 0:
            p["clearcoat"] = cc
            p["clearcoat_gloss"] = 1.0 - float(_input_value(surface, "clearcoatRoughness") or 0.01)
        bsdf = p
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


def _spectrum(v):
    return v if isinstance(v, dict) else {"type": "rgb", "value": list(v)}


def _scalar(v):
    return v if isinstance(v, dict) else float(v)
