"""The physical sky of a DomeLight with StrataSkyAPI, baked by Blender's sky model
(render/strata_sky_bake.py, run by .venv-blender) into a lat-long map: Mitsuba has no
such sky, and the same model keeps both renderers under the same light. The map is kept
beside the render (sky.exr) and reused while the sky, its sun and the size are unchanged."""

import hashlib
import json
import os
import shutil
import subprocess
import tempfile
import time

from pxr import UsdLux

from . import lights
from .lights import Z_UP_LATLONG

SKY_WIDTH = 1024
_KEYS = (("model", "multipleScattering"), ("sunElevation", 45.0), ("sunAzimuth", 0.0),
         ("sunAngularDiameter", 0.545), ("sunIntensity", 1.0), ("sunDisc", True),
         ("altitude", 0.0), ("airDensity", 1.0), ("dustDensity", 1.0), ("ozoneDensity", 1.0))


class SkyError(Exception):
    pass


def read(prim, t):
    """StrataSkyAPI's values (fallbacks as strata_pipeline.read_stage), the dome's intensity
    and the sun lamp's irradiance (or None)."""
    sky = {}
    for k, d in _KEYS:
        a = prim.GetAttribute("strata:sky:" + k)
        v = a.Get(t) if a and a.HasValue() else None
        sky[k] = d if v is None else (str(v) if k == "model" else (bool(v) if k == "sunDisc" else float(v)))
    k, _ = lights.scale_of(prim, t)
    sky["intensity"] = k
    rel = prim.GetRelationship("strata:sky:sun")
    targets = rel.GetForwardedTargets() if rel else []
    lamp = None
    if targets:
        sun = prim.GetStage().GetPrimAtPath(targets[0])
        if sun and sun.IsA(UsdLux.DistantLight):
            e, colour = lights.scale_of(sun, t)
            lamp = e * max(colour)
    return sky, lamp


def bake(prim, t, blender_python, blender_script, out_dir, previous_dir):
    """The envmap dict for the sky and what render.json says about it."""
    sky, lamp = read(prim, t)
    key = hashlib.sha256(json.dumps([sky, lamp, SKY_WIDTH], sort_keys=True).encode()).hexdigest()[:16]
    target = os.path.join(out_dir, "sky.exr")
    report = {"prim": str(prim.GetPath()), "key": key, "width": SKY_WIDTH, "params": sky,
              "lamp_irradiance": lamp, "file": "sky.exr"}
    old = _previous(previous_dir, key)
    if old is not None:
        shutil.copyfile(os.path.join(previous_dir, "sky.exr"), target)
        report.update(old, reused=True)
    else:
        if not blender_python or not os.path.isfile(blender_python):
            raise SkyError("the physical sky of %s needs Blender's sky model: %s is missing "
                           "(run scripts/bootstrap)" % (prim.GetPath(), blender_python or ".venv-blender"))
        started = time.time()
        with tempfile.TemporaryDirectory(prefix="strata_sky_") as tmp:
            params = os.path.join(tmp, "sky.json")
            with open(params, "w") as f:
                json.dump(sky, f)
            cmd = [blender_python, blender_script, "--sky", params, "--out", target,
                   "--width", str(SKY_WIDTH)]
            if lamp is not None:
                cmd += ["--lamp-irradiance", repr(lamp)]
            run = subprocess.run(cmd, capture_output=True, text=True)
        if run.returncode != 0:
            lines = [l for l in run.stderr.splitlines() if l.strip()]
            raise SkyError("baking the sky of %s: %s" % (prim.GetPath(), lines[-1] if lines else "Blender failed"))
        result = json.loads([l for l in run.stdout.splitlines() if l.startswith("{")][-1])
        report.update(scale=result["scale"], disc_irradiance=result["disc_irradiance"],
                      bake_seconds=round(time.time() - started, 3), reused=False)
    import mitsuba as mi
    emitter = {"type": "envmap", "bitmap": mi.Bitmap(target),
               "to_world": mi.ScalarTransform4f(Z_UP_LATLONG.tolist())}
    report["note"] = ("Blender's sky node, strength = dome intensity x scale (the lamp's "
                      "irradiance over the sky's own sun disc); " +
                      ("the disc left out: the sun lamp lights the scene, and camera rays "
                       "see no disc" if lamp else "the disc in the map"))
    return emitter, report


def _previous(previous_dir, key):
    """The sky part of the previous render.json if it baked the same sky."""
    if not previous_dir:
        return None
    try:
        with open(os.path.join(previous_dir, "render.json")) as f:
            old = json.load(f).get("sky") or {}
    except (OSError, ValueError):
        return None
    if old.get("key") != key or not os.path.isfile(os.path.join(previous_dir, "sky.exr")):
        return None
    return {k: old[k] for k in ("scale", "disc_irradiance") if k in old}
