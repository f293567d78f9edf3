"""Reading the stage through a USDHook (Blender's bundled pxr): everything the fixes need, as
plain Python data, since the stage is gone once the import returns."""

import os

import bpy
import strata_exposure
import strata_skel
import strata_surface_weather
import strata_water
from strata_common import _val
from strata_schema import has_api, read_api

_CAPTURE = {}


def _labels(prim):
    """UsdSemantics LabelsAPI, taxonomy "class": the first label, or None."""
    v = _val(prim, "semantics:labels:class")
    if v:
        return str(v[0])
    return None


def read_stage(stage):
    """Everything the fixes need, as plain Python data (the stage is gone after import)."""
    from pxr import Usd, UsdGeom, UsdLux, UsdRender  # Blender's bundled USD
    info = {"lights": {}, "materials": {}, "labels": {}, "instancers": {}, "cameras": [],
            "sky": None, "volumes": {}, "fog": None, "precipitation": {}, "water": None,
            "surfaces": None, "skeletons": {}, "skinned_meshes": {}, "curves": {}}
    info["fps"] = stage.GetFramesPerSecond() if stage.HasAuthoredMetadata("framesPerSecond") \
        else stage.GetTimeCodesPerSecond()
    info["time_codes_per_second"] = stage.GetTimeCodesPerSecond()
    info["start"] = stage.GetStartTimeCode() if stage.HasAuthoredTimeCodeRange() else None
    info["end"] = stage.GetEndTimeCode() if stage.HasAuthoredTimeCodeRange() else None
    info["meters_per_unit"] = UsdGeom.GetStageMetersPerUnit(stage)
    info["up_axis"] = str(UsdGeom.GetStageUpAxis(stage))

    # Render settings: the root layer's renderSettingsPrimPath, else the first RenderSettings.
    rs_path = stage.GetRootLayer().customLayerData.get("renderSettingsPrimPath")
    md = stage.GetMetadata("renderSettingsPrimPath")
    if md:
        rs_path = md
    settings = None
    if rs_path:
        p = stage.GetPrimAtPath(rs_path)
        if p and p.IsA(UsdRender.Settings):
            settings = UsdRender.Settings(p)
    for prim in stage.Traverse():
        if settings is None and prim.IsA(UsdRender.Settings):
            settings = UsdRender.Settings(prim)
        if prim.IsA(UsdGeom.Camera):
            info["cameras"].append(str(prim.GetPath()))
    info["render_camera"] = None
    info["resolution"] = None
    # Each render product's camera, in the settings' order (a stereo pair: main, partner).
    info["render_cameras"] = []
    if settings is not None:
        targets = settings.GetCameraRel().GetTargets()
        if targets:
            info["render_camera"] = str(targets[0])
        for product_path in settings.GetProductsRel().GetForwardedTargets():
            product = UsdRender.Product(stage.GetPrimAtPath(product_path))
            cams = (product.GetCameraRel().GetTargets() if product else []) or targets
            if product and cams:
                info["render_cameras"].append(str(cams[0]))
        res = settings.GetResolutionAttr().Get()
        if res is not None:
            info["resolution"] = (int(res[0]), int(res[1]))
    info["render_settings"] = str(settings.GetPath()) if settings is not None else None
    root = stage.GetRootLayer().realPath
    info["exposure"] = strata_exposure.read(settings.GetPrim() if settings is not None else None,
                                            os.path.dirname(root) if root else None)

    t = Usd.TimeCode.Default() if info["start"] is None else Usd.TimeCode(info["start"])
    for prim in stage.Traverse():
        path = str(prim.GetPath())
        label = _labels(prim)
        if label:
            info["labels"][path] = label
        if prim.IsA(UsdLux.DistantLight) or prim.IsA(UsdLux.SphereLight) \
                or prim.IsA(UsdLux.RectLight) or prim.IsA(UsdLux.DiskLight):
            light = {"type": prim.GetTypeName()}
            for k in ("intensity", "exposure", "angle", "radius", "width", "height",
                      "normalize"):
                a = prim.GetAttribute("inputs:" + k)
                if a and a.HasValue():
                    light[k] = a.Get(t)
            light.setdefault("intensity", 1.0)
            light.setdefault("exposure", 0.0)
            light.setdefault("normalize", False)
            # Fallbacks of UsdLux where not authored.
            if light["type"] == "DistantLight":
                light.setdefault("angle", 0.53)
            elif light["type"] in ("SphereLight", "DiskLight"):
                light.setdefault("radius", 0.5)
            elif light["type"] == "RectLight":
                light.setdefault("width", 1.0)
                light.setdefault("height", 1.0)
            info["lights"][path] = light
        if prim.HasAPI("StrataSkyAPI"):
            sky = {"path": path}
            for k, d in (("model", "multipleScattering"), ("sunElevation", 45.0),
                         ("sunAzimuth", 0.0), ("sunAngularDiameter", 0.545),
                         ("sunIntensity", 1.0), ("sunDisc", True), ("altitude", 0.0),
                         ("airDensity", 1.0), ("dustDensity", 1.0), ("ozoneDensity", 1.0)):
                a = prim.GetAttribute("strata:sky:" + k)
                v = a.Get(t) if a else None
                sky[k] = d if v is None else (str(v) if k == "model" else v)
            sky["intensity"] = _val(prim, "inputs:intensity", 1.0) * \
                2.0 ** _val(prim, "inputs:exposure", 0.0)
            rel = prim.GetRelationship("strata:sky:sun")
            targets = rel.GetTargets() if rel else []
            sky["sun"] = str(targets[0]) if targets else None
            if info["sky"] is None:
                info["sky"] = sky
        if prim.HasAPI("StrataMaterialAPI"):
            mat = {"family": str(_val(prim, "strata:material:family", "")),
                   "seed": int(_val(prim, "strata:material:seed", 0)), "params": {},
                   "graph": str(_val(prim, "strata:material:graph", "") or ""),
                   "weight": str(_val(prim, "strata:material:weightPrimvar", "") or ""),
                   "relief": str(_val(prim, "strata:material:reliefPrimvar", "") or ""),
                   "rest": str(_val(prim, "strata:material:restPrimvar", "") or "")}
            for a in prim.GetAttributes():
                n = a.GetName()
                if n.startswith("strata:material:params:") and a.HasValue():
                    v = a.Get()
                    if isinstance(v, (bool, int, float)):
                        pass
                    elif hasattr(v, "__len__") and not isinstance(v, str):
                        v = tuple(float(x) for x in v)
                    else:
                        v = str(v)
                    mat["params"][n[len("strata:material:params:"):]] = v
            info["materials"][path] = mat
        _read_weather(prim, path, t, info)
        strata_skel.read(prim, path, t, info)
        if info["water"] is None:
            info["water"] = strata_water.read(prim, t)
        if path == "/World/Weather":
            info["surfaces"] = strata_surface_weather.read(prim, t)
        if prim.IsA(UsdGeom.PointInstancer):
            pi = UsdGeom.PointInstancer(prim)
            ids = pi.GetIdsAttr().Get(t)
            n = len(pi.GetProtoIndicesAttr().Get(t) or [])
            info["instancers"][path] = {
                "ids": [int(i) for i in ids] if ids is not None and len(ids) else list(range(n)),
                "authored_ids": ids is not None and len(ids) > 0,
                "prototypes": [str(p) for p in pi.GetPrototypesRel().GetTargets()],
                "typeless_ancestor": _typeless_ancestor(prim),
            }
    return info


def _typeless_ancestor(prim):
    """The nearest ancestor defined without a type (`def "X"`), or None."""
    p = prim.GetParent()
    while p and not p.IsPseudoRoot():
        if not p.GetTypeName():
            return str(p.GetPath())
        p = p.GetParent()
    return None


def _read_weather(prim, path, t, info):
    """Clouds (UsdVol Volumes: their strata:volume:* and the grid name of each field), the
    fog (the first prim with strata:fog:density) and precipitation Points (their kind)."""
    from pxr import UsdGeom, UsdVol
    if prim.IsA(UsdVol.Volume):
        volume = read_api(prim, "StrataVolumeAPI", t)
        volume["fields"] = {}
        for field, target in UsdVol.Volume(prim).GetFieldPaths().items():
            asset = prim.GetStage().GetPrimAtPath(target)
            file = _val(asset, "filePath", None, t)
            volume["fields"][str(field)] = {"grid": str(_val(asset, "fieldName", field, t)),
                                            "file": file.path if file is not None else ""}
        info["volumes"][path] = volume
    if info["fog"] is None and has_api(prim, "StrataFogAPI"):
        info["fog"] = dict(read_api(prim, "StrataFogAPI", t), path=path)
    if prim.IsA(UsdGeom.Points) and has_api(prim, "StrataPrecipitationAPI"):
        info["precipitation"][path] = read_api(prim, "StrataPrecipitationAPI", t)["kind"]


def _register_hook():
    class StrataImportHook(bpy.types.USDHook):
        bl_idname = "strata_import_hook"
        bl_label = "Strata import"
        bl_description = "Reads Strata API schemas and semantics the importer drops"

        @staticmethod
        def on_import(context):
            try:
                _CAPTURE["info"] = read_stage(context.get_stage())
                pm = {}
                for path, ids in context.get_prim_map().items():
                    pm[str(path)] = list(ids if isinstance(ids, (list, tuple)) else [ids])
                _CAPTURE["prim_map"] = pm
            except Exception as e:  # noqa: BLE001 - reported after the import returns
                import traceback
                _CAPTURE["error"] = "%s: %s\n%s" % (type(e).__name__, e, traceback.format_exc())

    bpy.utils.register_class(StrataImportHook)
    return StrataImportHook
