"""Render a USD stage with Mitsuba 3.

    .venv-mitsuba/bin/python -m strata_mitsuba STAGE --out DIR [--resolution WxH]
        [--samples N] [--seed N] [--frame F] [--variant auto|cpu|cuda|llvm|scalar]
        [--max-depth N] [--blender-python PY] [--blender-script SCRIPT]

Writes DIR/preview.png (8-bit sRGB through an AgX fit), DIR/image.exr (scene-linear RGB,
the stage's film exposure applied as Cycles applies it), DIR/depth.exr (Z: distance along
the camera's view axis, the convention of Strata's ground truth; inf where nothing is hit),
DIR/render.json, and DIR/sky.exr where the stage has a physical sky. Everything is written
into a temporary folder beside DIR and renamed into place. stdout carries `progress
<fraction> <message>` lines; a failure is one `mitsuba: error: <what>` line on stderr and
exit status 1; what could not be translated is one `mitsuba: untranslated: ...` line on
stderr and the `untranslated` table of render.json.
"""

import argparse
import os
import resource
import sys
import time

import strata_cli
import strata_schema

strata_schema.register_plugins()  # before anything imports pxr

PREFIX = "mitsuba"



def fail(message):
    strata_cli.fail(PREFIX, message)


def _positive(text):
    v = int(text)
    if v < 1:
        raise argparse.ArgumentTypeError("must be >= 1, got %s" % text)
    return v


def parse_args(argv):
    p = strata_cli.parser(PREFIX, prog="strata_mitsuba", description=__doc__.split("\n")[1].strip())
    p.add_argument("stage")
    p.add_argument("--out", required=True)
    p.add_argument("--resolution", type=strata_cli.resolution, default=None)
    p.add_argument("--samples", type=_positive, default=64)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--frame", type=float, default=None)
    p.add_argument("--variant", choices=["auto", "cpu", "cuda", "llvm", "scalar"], default="auto")
    p.add_argument("--max-depth", type=_positive, default=12)
    p.add_argument("--blender-python", default=None)
    p.add_argument("--blender-script", default=None)
    return p.parse_args(argv)


def main(argv):
    args = parse_args(argv)
    started = time.time()
    from . import stage as stage_mod
    from . import variant as variant_mod
    strata_cli.progress(0.0, "reading %s" % args.stage)
    try:
        stage = stage_mod.open_stage(args.stage)
    except stage_mod.StageError as e:
        fail(e)
    strata_cli.progress(0.02, "loading Mitsuba")
    try:
        variant, variant_note = variant_mod.choose(args.variant, stage_mod.instances_geometry(stage))
    except RuntimeError as e:
        fail(e)
    import mitsuba as mi
    import numpy as np

    from strata_schema import read_api

    from . import exposure, output
    from .gaps import Gaps
    from .translate import Builder

    out = os.path.abspath(args.out)
    tmp = output.partial_dir(out)
    try:
        os.makedirs(tmp, exist_ok=True)
    except OSError as e:
        fail("cannot create %s: %s" % (tmp, e.strerror))
    try:
        t = stage_mod.frame_time(stage, args.frame)
        settings = stage_mod.render_settings(stage)
        size = stage_mod.resolution(settings, args.resolution)
        gaps = Gaps()
        cam_prim = stage_mod.camera_prim(stage, settings)
        sensor, cam_info = stage_mod.camera(stage, cam_prim, t, size, gaps)
        expo = exposure.read(settings)
        t_read = time.time()
        strata_cli.progress(0.05, "translating the stage")
        builder = Builder(stage, t, gaps, args)
        shapes = builder.build(tmp, out if os.path.isdir(out) else None, strata_cli.progress)
        t_translate = time.time()
        strata_cli.progress(0.4, "building Mitsuba's scene (%d shapes and instances)" % len(shapes))
        inner = {"type": "volpath" if builder.media else "path", "max_depth": args.max_depth,
                 "rr_depth": 5}
        scene_dict = dict(shapes, type="scene", sensor=sensor, integrator=inner)
        scene = mi.load_dict(scene_dict)
        del scene_dict, shapes
        t_load = time.time()
        strata_cli.progress(0.45, "rendering %dx%d at %d spp (%s)" % (size[0], size[1], args.samples, variant))
        rgb = np.array(mi.render(scene, spp=args.samples, seed=args.seed), dtype=np.float64)[:, :, :3]
        rgb, repaired = output.repair_non_finite(rgb)
        t_render = time.time()
        # Depth by rays through the pixel centres, as Strata's ground truth samples them (the
        # `aov` integrator around `path` rendered 900 times slower in scalar_rgb, and a
        # box-filtered depth over jittered samples is off by the depth's curvature inside the
        # pixel: a median 3.3e-3 on the desert's grazing ground at 320x180).
        strata_cli.progress(0.9, "depth")
        ray_t = pixel_centre_depth(scene, size, variant)
        t_depth = time.time()
    except (stage_mod.StageError, exposure.ExposureError) as e:
        output.shutil.rmtree(tmp, ignore_errors=True)
        fail(e)
    except Exception as e:  # noqa: BLE001 - Mitsuba's own errors are RuntimeErrors
        output.shutil.rmtree(tmp, ignore_errors=True)
        if type(e).__name__ == "SkyError":
            fail(e)
        raise

    strata_cli.progress(0.95, "saving")
    hit = np.isfinite(ray_t) & (ray_t > 0)
    # Mitsuba's camera rays start on the near clipping plane: its t leaves out near / cos.
    depth = np.where(hit, ray_t * stage_mod.z_factor(cam_info, size) + cam_info["clip"][0], np.inf)
    ev_report = {"mode": expo["mode"], "look": expo["look"]}
    if expo["mode"] == "fixed":
        ev = expo["ev"]
    elif expo["mode"] == "incident":
        ev = _incident_ev(stage, t, builder, tmp)
    else:
        ev = exposure.meter(rgb, expo["targetLuma"])
        ev_report["metered_luma"] = round(exposure.mean_luma(exposure.agx(rgb[::4, ::4] * 2.0 ** ev)), 2)
    film = 2.0 ** ev
    ev_report.update(ev=ev, film_exposure=film, note=exposure.NOTES[expo["mode"]])
    if expo["look"] != "none":
        gaps.add("AgX look %s (the base AgX curve used in the preview)" % expo["look"],
                 str(settings.GetPath()) if settings else "/")
    weather = stage.GetPrimAtPath("/World/Weather")
    # An override that deactivates the weather takes its wet and snowy surfaces with it.
    surfaces = read_api(weather, "StrataWeatherAPI", t) if weather and weather.IsActive() else {}
    for name in ("wetness", "snowCover"):
        if surfaces.get(name):
            gaps.add("strata:weather:%s (wet and snowy surfaces are Cycles only)" % name, "/World/Weather")
    output.write_exr(os.path.join(tmp, "image.exr"), rgb * film, "RGB")
    output.write_exr(os.path.join(tmp, "depth.exr"), depth, "Z")
    output.write_png(os.path.join(tmp, "preview.png"), exposure.agx(rgb * film))
    line = gaps.line()
    report = {
        "stage": os.path.abspath(args.stage),
        "renderer": "mitsuba",
        "mitsuba_version": mi.__version__,
        "variant": variant,
        "variant_note": variant_note,
        "settings": {"resolution": list(size), "samples": args.samples, "seed": args.seed,
                     "integrator": inner["type"], "max_depth": args.max_depth,
                     "rr_depth": inner["rr_depth"], "rfilter": "box",
                     "time_code": None if t.IsDefault() else t.GetValue()},
        "camera": cam_info,
        "exposure": ev_report,
        "sky": builder.sky_report,
        "scene": dict(builder.stats, materials=builder.materials.stats["materials"],
                      textures=builder.materials.stats["textures"],
                      texture_bytes=builder.materials.stats["texture_bytes"]),
        "untranslated": gaps.report(),
        "non_finite_pixels_repaired": repaired,
        "notes": builder.notes,
        "outputs": {"preview": "preview.png", "image": "image.exr", "depth": "depth.exr"},
        "outputs_note": "image.exr: scene-linear Rec.709 radiance x film_exposure (divide by it "
                        "for radiance); depth.exr Z: distance along the view axis of the first "
                        "surface a ray through the pixel's centre meets (Mitsuba's ray "
                        "intersection, scaled by the centre's cosine), inf where none",
        "read_seconds": round(t_read - started, 4),
        "translate_seconds": round(t_translate - t_read, 4),
        "load_seconds": round(t_load - t_translate, 4),
        "render_seconds": round(t_render - t_load, 4),
        "depth_seconds": round(t_depth - t_render, 4),
        "save_seconds": round(time.time() - t_depth, 4),
        "peak_memory_bytes": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024,
    }
    output.write_json(os.path.join(tmp, "render.json"), report)
    output.commit(tmp, out)
    if line:
        print(line, file=sys.stderr, flush=True)
    strata_cli.progress(1.0, "done")
    return 0


def pixel_centre_depth(scene, size, variant):
    """Distance along the ray through each pixel's centre to the first surface (inf: none)."""
    import mitsuba as mi
    import numpy as np
    w, h = size
    sensor = scene.sensors()[0]
    if variant.startswith("scalar"):
        out = np.full((h, w), np.inf)
        centre = mi.Point2f(0.5, 0.5)
        for y in range(h):
            for x in range(w):
                ray, _ = sensor.sample_ray(0.0, 0.5, mi.Point2f((x + 0.5) / w, (y + 0.5) / h), centre)
                si = scene.ray_intersect(ray)
                if si.is_valid():
                    out[y, x] = si.t
        return out
    xs, ys = np.meshgrid((np.arange(w) + 0.5) / w, (np.arange(h) + 0.5) / h)
    n = w * h
    ray, _ = sensor.sample_ray(mi.Float(np.zeros(n, np.float32)), mi.Float(np.full(n, 0.5, np.float32)),
                               mi.Point2f(xs.ravel().astype(np.float32), ys.ravel().astype(np.float32)),
                               mi.Point2f(np.full(n, 0.5, np.float32), np.full(n, 0.5, np.float32)))
    si = scene.ray_intersect(ray)
    t = np.where(np.array(si.is_valid()), np.array(si.t), np.inf)
    return t.reshape(h, w)


def _incident_ev(stage, t, builder, tmp):
    """pi / (sun irradiance + the sky's irradiance on a card facing the sun), as stops."""
    import math

    import numpy as np
    from pxr import Gf, UsdGeom, UsdLux

    from . import exposure, lights
    for prim in stage.Traverse():
        if prim.IsA(UsdLux.DistantLight):
            e, colour = lights.scale_of(prim, t)
            m = UsdGeom.Xformable(prim).ComputeLocalToWorldTransform(t)
            to_sun = Gf.Vec3d(m.GetRow3(2)).GetNormalized()
            total = e * (0.2126 * colour[0] + 0.7152 * colour[1] + 0.0722 * colour[2])
            sky_file = os.path.join(tmp, "sky.exr")
            if os.path.isfile(sky_file):
                import mitsuba as mi
                total += exposure.sky_irradiance(np.array(mi.Bitmap(sky_file)), list(to_sun))
            return math.log2(math.pi / total) if total > 0 else 0.0
    return 0.0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv[1:]))
    except SystemExit:
        raise
    except Exception as e:  # noqa: BLE001
        import traceback
        traceback.print_exc()
        fail("%s: %s" % (type(e).__name__, e))
