"""Exposure: how bright a frame is, as the render settings' StrataExposureAPI asks.

    auto      meter the view: a small, few-sample pre-pass of the camera's own view (every
              light, cloud, fog and canopy in it), then the exposure whose AgX image has the
              mean sRGB luma `targetLuma`. One exposure for all frames of a video: no flicker.
    fixed     `ev` stops: Cycles' film exposure is 2^ev, whatever the lights do (a dimmer sun in
              an override is a darker frame). `strata generate` stores the EV it metered this way.
    incident  a 0.18 grey card facing the sun renders at 0.18 (the incident-light meter,
              strata_pipeline.fix_exposure); a scene without a sun keeps film exposure 1.

Why a pre-pass and not an estimate from ground-truth albedo: the pre-pass sees what the
render will see (shadows under canopy, cloud and fog extinction, a flashlight in a cave) with
no model of its own to drift from Cycles; at 96 pixels across and 8 samples it costs one
small render.
"""

import math
import os
import tempfile
import time

import bpy
import numpy as np

ATTR = "strata:exposure:"
FALLBACKS = {"mode": "auto", "ev": 0.0, "targetLuma": 125.0, "look": "none"}
MODES = ("auto", "fixed", "incident")
# Blender 5.0's AgX looks by the token a layer names them with.
LOOKS = {
    "none": "None",
    "punchy": "AgX - Punchy",
    "very_high_contrast": "AgX - Very High Contrast",
    "high_contrast": "AgX - High Contrast",
    "medium_high_contrast": "AgX - Medium High Contrast",
    "base_contrast": "AgX - Base Contrast",
    "medium_low_contrast": "AgX - Medium Low Contrast",
    "low_contrast": "AgX - Low Contrast",
    "very_low_contrast": "AgX - Very Low Contrast",
    "greyscale": "AgX - Greyscale",
}
METER_WIDTH = 96
METER_SAMPLES = 8
# At most this many frames of a video are metered (first, middle, last).
METER_FRAMES = 3
# EV search range (stops of film exposure) and the step a stored EV is rounded to: a
# hundredth of a stop is far below what the eye sees, and keeps the last bits of a CPU's
# floating point out of the layer.
EV_RANGE = (-16.0, 24.0)
EV_QUANTUM = 0.01


class ExposureError(Exception):
    """A bad exposure opinion on the stage, named with its attribute."""


def read(settings_prim, scene_dir):
    """The composed StrataExposureAPI values of the render settings prim (fallbacks where
    unauthored), each with the layer that set it (`None`: the fallback)."""
    out, sources = dict(FALLBACKS), {}
    if settings_prim is not None:
        for key in FALLBACKS:
            attr = settings_prim.GetAttribute(ATTR + key)
            if not attr or not attr.HasAuthoredValue():
                continue
            value = attr.Get()
            out[key] = float(value) if isinstance(FALLBACKS[key], float) else str(value)
            stack = attr.GetPropertyStack()
            if stack:
                layer = stack[0].layer
                path = layer.realPath or layer.identifier
                sources[key] = os.path.relpath(path, scene_dir) if scene_dir and layer.realPath else path
    out["sources"] = sources
    return out


def check(exposure, where):
    """One line naming the attribute and what it allows, for a value the render cannot use."""
    if exposure["mode"] not in MODES:
        raise ExposureError("%s.%smode: unknown mode %r (one of %s)"
                            % (where, ATTR, exposure["mode"], ", ".join(MODES)))
    if exposure["look"] not in LOOKS:
        raise ExposureError("%s.%slook: unknown look %r (one of %s)"
                            % (where, ATTR, exposure["look"], ", ".join(LOOKS)))
    if not (EV_RANGE[0] <= exposure["ev"] <= EV_RANGE[1]):
        raise ExposureError("%s.%sev: %g is outside %g..%g stops"
                            % (where, ATTR, exposure["ev"], EV_RANGE[0], EV_RANGE[1]))
    if not (1.0 <= exposure["targetLuma"] <= 254.0):
        raise ExposureError("%s.%stargetLuma: %g is outside 1..254"
                            % (where, ATTR, exposure["targetLuma"]))


def mean_luma(pixels):
    """Mean sRGB luma (Rec. 709 weights on the encoded values) of flat RGBA pixels in 0..1,
    on 0..255."""
    rgba = np.asarray(pixels, dtype=np.float64).reshape(-1, 4)
    if len(rgba) == 0:
        return 0.0
    return 255.0 * float((rgba[:, :3] @ np.array([0.2126, 0.7152, 0.0722])).mean())


def _display_luma(scene, images, ev, png):
    """Mean sRGB luma of `images` (scene-linear) through the scene's view transform and look at
    view exposure `ev` stops: Blender's own colour management writes each as an 8-bit PNG."""
    scene.view_settings.exposure = ev
    s = scene.render.image_settings
    s.media_type = "IMAGE"
    s.file_format = "PNG"
    s.color_mode = "RGBA"
    s.color_depth = "8"
    total = 0.0
    for img in images:
        img.save_render(png, scene=scene)
        shown = bpy.data.images.load(png)
        try:
            pixels = np.empty(len(shown.pixels), dtype=np.float32)
            shown.pixels.foreach_get(pixels)
            total += mean_luma(pixels)
        finally:
            bpy.data.images.remove(shown)
    return total / len(images)


def key_frames(frames):
    """The frames a video is metered at: first, middle and last (fewer for short ones)."""
    if len(frames) <= METER_FRAMES:
        return list(frames)
    return [frames[0], frames[len(frames) // 2], frames[-1]]


def meter_view(scene, frames, target):
    """The film exposure (stops) at which the camera's view, pre-rendered small, averages
    `target` sRGB luma over the key frames. Leaves the scene's settings as it found them."""
    r, c, vs = scene.render, scene.cycles, scene.view_settings
    saved = dict(res=(r.resolution_x, r.resolution_y, r.resolution_percentage),
                 samples=c.samples, adaptive=c.use_adaptive_sampling,
                 denoise=c.use_denoising, film=c.film_exposure, view=vs.exposure,
                 frame=scene.frame_current)
    width = METER_WIDTH
    height = max(1, round(METER_WIDTH * saved["res"][1] / saved["res"][0]))
    r.resolution_x, r.resolution_y, r.resolution_percentage = width, height, 100
    c.samples, c.use_adaptive_sampling, c.use_denoising = METER_SAMPLES, False, False
    c.film_exposure, vs.exposure = 1.0, 0.0
    started = time.time()
    tmp = tempfile.mkdtemp(prefix="strata_meter_")
    images, png = [], os.path.join(tmp, "shown.png")
    metered = key_frames(frames)
    try:
        for k, frame in enumerate(metered):
            scene.frame_set(frame)
            bpy.ops.render.render(write_still=False)
            exr = os.path.join(tmp, "view_%d.exr" % k)
            s = r.image_settings
            s.media_type = "IMAGE"
            s.file_format = "OPEN_EXR"
            s.color_depth = "32"
            bpy.data.images["Render Result"].save_render(exr, scene=scene)
            images.append(bpy.data.images.load(exr))
        lo, hi = EV_RANGE
        if _display_luma(scene, images, hi, png) < target:
            ev = hi   # black even at the top of the range: nothing lights the view
        elif _display_luma(scene, images, lo, png) > target:
            ev = lo
        else:
            # The mean luma rises with exposure: bisect to well below the stored quantum.
            while hi - lo > EV_QUANTUM / 4:
                mid = 0.5 * (lo + hi)
                if _display_luma(scene, images, mid, png) < target:
                    lo = mid
                else:
                    hi = mid
            ev = 0.5 * (lo + hi)
        ev = round(ev / EV_QUANTUM) * EV_QUANTUM
        reached = _display_luma(scene, images, ev, png)
    finally:
        for img in images:
            bpy.data.images.remove(img)
        for name in os.listdir(tmp):
            os.remove(os.path.join(tmp, name))
        os.rmdir(tmp)
        r.resolution_x, r.resolution_y, r.resolution_percentage = saved["res"]
        c.samples, c.use_adaptive_sampling = saved["samples"], saved["adaptive"]
        c.use_denoising, c.film_exposure, vs.exposure = saved["denoise"], saved["film"], saved["view"]
        scene.frame_set(saved["frame"])
    return ev, {"resolution": [width, height], "samples": METER_SAMPLES, "frames": metered,
                "target_luma": target, "metered_luma": round(reached, 2),
                "seconds": round(time.time() - started, 3)}


def choose(scene, ctx, frames):
    """Sets Cycles' film exposure and the AgX look from the stage's StrataExposureAPI and
    returns what was chosen and why, for render.json. strata_pipeline.fix_exposure has already
    set the incident-meter exposure (grey card, water depth); that is kept for `incident`."""
    exposure = ctx["info"]["exposure"]
    check(exposure, ctx["info"].get("render_settings") or "the render settings")
    incident = scene.cycles.film_exposure
    scene.view_settings.look = LOOKS[exposure["look"]]
    report = {"mode": exposure["mode"], "look": exposure["look"],
              "set_by": {k: exposure["sources"].get(k, "fallback") for k in ("mode", "ev", "look")}}
    if exposure["mode"] == "incident":
        ev = math.log2(incident)
    elif exposure["mode"] == "fixed":
        ev = exposure["ev"]
    else:
        ev, report["metered"] = meter_view(scene, frames, exposure["targetLuma"])
    scene.cycles.film_exposure = 2.0 ** ev
    grey = ctx["fixed"].get("fix_exposure") or {}
    report.update(ev=ev, film_exposure=scene.cycles.film_exposure, incident_ev=math.log2(incident),
                  grey_card_unexposed=grey.get("grey_card_unexposed"))
    if grey.get("grey_card_unexposed"):
        # What an incident meter's 0.18 card facing the sun renders at under this exposure.
        report["sunlit_grey_card_renders_at"] = grey["grey_card_unexposed"] * 2.0 ** ev
    report["note"] = {
        "auto": "metered on the view: a %dpx-wide, %d-sample pre-pass, film exposure 2^ev such "
                "that the AgX image's mean sRGB luma is targetLuma" % (METER_WIDTH, METER_SAMPLES),
        "fixed": "film exposure 2^ev, ev as the stage's render settings give it",
        "incident": "film exposure such that a 0.18 grey card facing the sun renders at 0.18",
    }[exposure["mode"]]
    return report
