"""Render a Strata stage with Blender Cycles (bpy 5.0.1 as a module).

    .venv-blender/bin/python render/strata_render.py SCENE_USDA --out DIR --resolution WxH
        --samples N [--adaptive-threshold F] [--denoiser none|oidn] [--device cpu|cuda|optix]
        [--seed N] [--frames START:END] [--preview-surface] [--image-dir IMAGES]

Writes DIR/preview.png (AgX view, 8-bit sRGB), DIR/passes.exr (multilayer EXR: Blender's own
beauty and passes) and DIR/render.json; with several frames, preview_NNNN.png and
passes_NNNN.exr per frame. These are camera_0's. With --image-dir IMAGES, every camera of the
stage's render products (camera_0 the main one, camera_1 a stereo partner, ...) is rendered
at every frame into IMAGES/camera_<i>/Image_0_0_<frame:04>_<i>.png (Infinigen's names).
Prints `progress <fraction> <message>` lines on stdout; any failure is one
`render: error: <what>` line on stderr and exit status 1.
"""

import argparse
import json
import os
import re
import resource
import shutil
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import strata_cli  # noqa: E402

VIEW_TRANSFORM = "AgX"


def fail(message):
    strata_cli.fail("render", message)


def _frames(text):
    m = re.fullmatch(r"(-?\d+):(-?\d+)", text)
    if not m or int(m.group(2)) < int(m.group(1)):
        raise argparse.ArgumentTypeError("--frames must be START:END with END >= START, got %r"
                                         % text)
    return int(m.group(1)), int(m.group(2))


def _positive(text):
    v = int(text)
    if v < 1:
        raise argparse.ArgumentTypeError("must be >= 1, got %s" % text)
    return v


def parse_args(argv):
    p = strata_cli.parser("render", prog="strata_render.py", description=__doc__.split("\n")[0])
    p.add_argument("scene")
    p.add_argument("--out", required=True)
    p.add_argument("--resolution", type=strata_cli.resolution, required=True)
    p.add_argument("--samples", type=_positive, required=True)
    p.add_argument("--adaptive-threshold", type=float, default=0.01)
    p.add_argument("--denoiser", choices=["none", "oidn"], default="none")
    p.add_argument("--device", choices=["cpu", "cuda", "optix"], default="cpu")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--frames", type=_frames, default=None)
    p.add_argument("--image-dir", default=None,
                   help="render every render-product camera into IMAGES/camera_<i>/")
    p.add_argument("--preview-surface", action="store_true",
                   help="keep every material's UsdPreviewSurface network (Strata's shaders off)")
    p.add_argument("--fallback", action="append", default=[],
                   help="a material prim to keep as its UsdPreviewSurface network")
    a = p.parse_args(argv)
    if a.adaptive_threshold < 0:
        fail("bad arguments: --adaptive-threshold must be >= 0, got %g" % a.adaptive_threshold)
    return a


def select_device(bpy, scene, wanted):
    """Cycles device. cuda/optix without such a GPU: one line, then the CPU."""
    scene.cycles.device = "CPU"
    if wanted == "cpu":
        return "cpu"
    kind = wanted.upper()
    found = []
    try:
        prefs = bpy.context.preferences.addons["cycles"].preferences
        prefs.compute_device_type = kind
        prefs.get_devices()
        found = [d for d in prefs.devices if d.type == kind]
        for d in prefs.devices:
            d.use = d.type == kind
    except Exception:  # noqa: BLE001 - no such backend in this build
        found = []
    if not found:
        print("render: no %s device found, rendering on the CPU" % kind, flush=True)
        return "cpu"
    scene.cycles.device = "GPU"
    return wanted


def configure_cycles(bpy, scene, args):
    scene.render.engine = "CYCLES"
    c = scene.cycles
    c.samples = args.samples
    c.use_adaptive_sampling = args.adaptive_threshold > 0
    if args.adaptive_threshold > 0:
        c.adaptive_threshold = args.adaptive_threshold
    c.use_denoising = args.denoiser == "oidn"
    if args.denoiser == "oidn":
        c.denoiser = "OPENIMAGEDENOISE"
    c.seed = args.seed
    c.use_animated_seed = False
    scene.render.threads_mode = "FIXED"
    scene.render.threads = os.cpu_count() or 1
    scene.render.use_persistent_data = False
    scene.render.film_transparent = False
    # Colour management: AgX, because the physical sky and sun disc are far above 1.0 and
    # Standard would clip them to flat white with hue shifts; AgX is also Blender's default,
    # so the preview looks as it does in Blender. The EXR stays scene-linear either way. The
    # look and the exposure are the stage's (strata_exposure.choose, after this).
    vs = scene.view_settings
    scene.display_settings.display_device = "sRGB"
    vs.view_transform = VIEW_TRANSFORM
    vs.look = "None"
    vs.exposure = 0.0
    vs.gamma = 1.0
    return {"engine": "CYCLES", "samples": args.samples,
            "adaptive_threshold": args.adaptive_threshold, "denoiser": args.denoiser,
            "seed": args.seed, "threads": scene.render.threads,
            "view_transform": VIEW_TRANSFORM, "display": "sRGB"}  # the look: strata_exposure


# Blender 5.0's names for the passes it writes: EXR channels "ViewLayer.<pass>.<channel>"
# (5.0 names the object index pass "Object Index", no longer "IndexOB").
def enable_passes(scene):
    vl = scene.view_layers[0]
    vl.use_pass_combined = True
    vl.use_pass_z = True
    vl.use_pass_normal = True
    vl.use_pass_object_index = True
    vl.cycles.denoising_store_passes = True
    import strata_materials
    if strata_materials.INSTANCE_AOV not in vl.aovs:
        aov = vl.aovs.add()
        aov.name = strata_materials.INSTANCE_AOV
        aov.type = "VALUE"
    return [
        {"name": "Combined", "channels": "RGBA", "what": "beauty, scene-linear"},
        {"name": "Depth", "channels": "Z", "what": "planar depth along the camera axis, one "
         "sample (not antialiased)"},
        {"name": "Normal", "channels": "XYZ", "what": "world-space shading normal"},
        {"name": "Object Index", "channels": "X", "what": "object pass_index (strata_pipeline "
         "fix_semantics: 1.. in prim-path order, 0 = sky; instances share their instancer's)"},
        {"name": "strata_instance", "channels": "X", "what": "AOV written by Strata's "
         "procedural shaders: 1 + the PointInstancer instance's index into its ids "
         "(render.json objects/instancers map it to ids), 0 where no instance; 0 too on "
         "materials kept as the UsdPreviewSurface fallback"},
        {"name": "Denoising Normal", "channels": "XYZ", "what": "denoiser feature"},
        {"name": "Denoising Albedo", "channels": "RGB", "what": "denoiser feature"},
        {"name": "Denoising Depth", "channels": "Z", "what": "denoiser feature"},
    ]


class RenderProgress:
    """Turns Cycles' render stats ("... | Sample 3/8") into progress lines in [lo, hi]."""

    def __init__(self, lo, hi, label):
        self.lo, self.hi, self.label, self.last = lo, hi, label, -1.0

    def __call__(self, *args):
        text = " ".join(str(a) for a in args)
        m = re.search(r"Sample (\d+)/(\d+)", text)
        if not m:
            return
        done, total = int(m.group(1)), max(1, int(m.group(2)))
        f = self.lo + (self.hi - self.lo) * done / total
        if f - self.last >= 0.01 or done == total:
            self.last = f
            strata_cli.progress(f, "%s sample %d/%d" % (self.label, done, total))


def save_outputs(bpy, scene, exr_path, png_path):
    """The render result as a multilayer EXR (skipped when `exr_path` is None) and an 8-bit
    sRGB PNG."""
    img = bpy.data.images.get("Render Result")
    if img is None:
        raise RuntimeError("no Render Result after rendering")
    s = scene.render.image_settings
    # Written under a temporary name and renamed: an interrupted run leaves no half file.
    tmp_png = partial_path(png_path)
    if exr_path is not None:
        s.media_type = "MULTI_LAYER_IMAGE"
        s.file_format = "OPEN_EXR_MULTILAYER"
        s.color_depth = "32"
        s.exr_codec = "ZIP"
        img.save_render(partial_path(exr_path), scene=scene)
    s.media_type = "IMAGE"
    s.file_format = "PNG"
    s.color_mode = "RGB"
    s.color_depth = "8"
    s.compression = 15
    img.save_render(tmp_png, scene=scene)
    if exr_path is not None:
        os.replace(partial_path(exr_path), exr_path)
    os.replace(tmp_png, png_path)


def camera_image_path(image_dir, camera, frame):
    """Infinigen's name for camera `camera`'s image of `frame`."""
    return os.path.join(image_dir, "camera_%d" % camera,
                        "Image_0_0_%04d_%d.png" % (frame, camera))


def partial_path(path):
    """Where `path` is written before it is renamed into place: an interrupted run leaves no
    half file under the real name."""
    d, base = os.path.split(path)
    stem, ext = os.path.splitext(base)
    return os.path.join(d, ".%s.partial%s" % (stem, ext))


def weather_report(ctx, scene):
    """What strata_pipeline made of /World/Weather (fix_clouds, fix_fog, fix_precipitation)."""
    fixed = ctx["fixed"]
    fog = fixed.get("fix_fog") or {}
    return {"clouds": sorted(fixed.get("fix_clouds") or {}),
            "fog_domain_half_size_m": fog.get("half_size"),
            "precipitation": dict(sorted(ctx["info"].get("precipitation", {}).items())),
            "volume_bounces": scene.cycles.volume_bounces}


def main(argv):
    args = parse_args(argv)
    strata_cli.progress(0.0, "importing %s" % args.scene)
    import strata_pipeline as sp   # imports bpy (after PXR_PLUGINPATH_NAME)
    import strata_exposure
    import bpy
    t0 = time.time()
    out = os.path.abspath(args.out)
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as e:
        fail("cannot create --out %s: %s" % (out, e.strerror))
    try:
        ctx = sp.import_stage(args.scene, resolution=args.resolution,
                              preview_surface=args.preview_surface, fallback=args.fallback)
    except sp.StrataError as e:
        fail(e)
    # import = factory reset + Blender's USD import; setup = the fixes (sky calibration too)
    # and the Cycles settings.
    t_import = t0 + ctx["timings"]["import"]
    strata_cli.progress(0.15, "setup")
    scene = ctx["scene"]
    settings = configure_cycles(bpy, scene, args)
    device = select_device(bpy, scene, args.device)
    passes = enable_passes(scene)
    if args.frames:
        scene.frame_start, scene.frame_end = args.frames
    frames = list(range(scene.frame_start, scene.frame_end + 1))
    # Without --image-dir only the scene camera renders, as before the stage had several.
    try:
        cameras = sp.render_cameras(ctx) if args.image_dir else [scene.camera]
    except sp.StrataError as e:
        fail(e)
    try:
        exposure = strata_exposure.choose(scene, ctx, frames)
    except strata_exposure.ExposureError as e:
        fail(e)
    t_setup = time.time()
    written = []
    images = {"camera_%d" % i: [] for i in range(len(cameras))}
    render_seconds = 0.0
    span = 0.8 / (len(frames) * len(cameras))
    for k, frame in enumerate(frames):
        scene.frame_set(frame)
        for i, cam in enumerate(cameras):
            scene.camera = cam
            # A seed per camera: the same seed would lay the same sampling noise on the same
            # pixels of both views, a pattern that pulls stereo matching towards zero disparity.
            scene.cycles.seed = args.seed + i
            name = "frame %d" % frame if len(cameras) == 1 else "frame %d camera_%d" % (frame, i)
            lo = 0.2 + span * (k * len(cameras) + i)
            handler = RenderProgress(lo, lo + span * 0.95, name)
            bpy.app.handlers.render_stats.append(handler)
            strata_cli.progress(lo, "rendering %s" % name)
            t = time.time()
            try:
                bpy.ops.render.render(write_still=False)
            except RuntimeError as e:
                fail("Cycles failed on %s of %s: %s" % (name, args.scene, e))
            finally:
                bpy.app.handlers.render_stats.remove(handler)
            render_seconds += time.time() - t
            strata_cli.progress(lo + span * 0.95, "saving %s" % name)
            try:
                if i == 0:
                    suffix = "" if len(frames) == 1 else "_%04d" % frame
                    exr = os.path.join(out, "passes%s.exr" % suffix)
                    png = os.path.join(out, "preview%s.png" % suffix)
                    save_outputs(bpy, scene, exr, png)
                    written.append({"frame": frame, "preview": os.path.basename(png),
                                    "passes": os.path.basename(exr)})
                if args.image_dir:
                    image = camera_image_path(args.image_dir, i, frame)
                    os.makedirs(os.path.dirname(image), exist_ok=True)
                    if i == 0:
                        # The preview's own pixels, not a second encode.
                        shutil.copyfile(png, partial_path(image))
                        os.replace(partial_path(image), image)
                    else:
                        save_outputs(bpy, scene, None, image)
                    images["camera_%d" % i].append(
                        os.path.relpath(image, os.path.dirname(os.path.abspath(args.scene))))
            except (RuntimeError, OSError) as e:
                fail("saving %s to %s: %s" % (name, out, e))
    t_end = time.time()
    scene.camera = cam = cameras[0]
    report = {
        "scene": os.path.abspath(args.scene),
        "blender_version": bpy.app.version_string,
        "device": device,
        "device_requested": args.device,
        "settings": dict(settings, resolution=[scene.render.resolution_x,
                                               scene.render.resolution_y],
                         frames=[frames[0], frames[-1]],
                         fps=scene.render.fps / scene.render.fps_base),
        "camera": {"object": cam.name, "prim": cam.get("strata_prim_path", ""),
                   "lens_mm": cam.data.lens, "sensor_mm": [cam.data.sensor_width,
                                                          cam.data.sensor_height],
                   "clip": [cam.data.clip_start, cam.data.clip_end]},
        "import_seconds": round(t_import - t0, 4),
        "setup_seconds": round(t_setup - t_import, 4),
        "render_seconds": round(render_seconds, 4),
        "save_seconds": round(t_end - t_setup - render_seconds, 4),
        "peak_memory_bytes": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024,
        "outputs": written,
        "cameras": [{"object": c.name, "prim": c.get("strata_prim_path", "")} for c in cameras],
        "images": images if args.image_dir else {},
        "passes": passes,
        "passes_note": "The EXR's passes are Blender's own render passes (layer 'ViewLayer'), "
                       "not Strata ground truth: Depth is one-sample planar depth, Normal is the "
                       "shading normal, IndexOB the object pass_index. Ground truth is gt/.",
        "exposure": exposure,
        "sky": {"scale": ctx.get("sky_scale"),
                "disc_irradiance_sky_units": ctx.get("sky_disc_irradiance"),
                "note": "world strength = dome intensity x scale, scale = sun lamp irradiance "
                        "/ the sky's own sun-disc irradiance (strata_pipeline.fix_sky)"},
        "weather": weather_report(ctx, scene),
        "water": ctx["fixed"].get("fix_water"),
        "surfaces": {k: v for k, v in (ctx["fixed"].get("fix_surface_weather") or {}).items()
                     if k != "materials"},
        "skeletons": ctx["fixed"].get("fix_skeletons") or {},
        "curves": ctx["fixed"].get("fix_curves") or {},
        "materials": {k: {"material": v[0], "family": v[1], "shader": v[2]}
                      for k, v in ctx["fixed"].get("fix_materials", {}).items()},
        "objects": {p: {"object": o.name, "class": o.get("strata_class", ""),
                        "pass_index": o.pass_index}
                    for p, o in ctx["fixed"].get("fix_semantics", {}).items()},
    }
    with open(os.path.join(out, "render.json.tmp"), "w") as f:
        json.dump(report, f, indent=2, sort_keys=True)
        f.write("\n")
    os.replace(os.path.join(out, "render.json.tmp"), os.path.join(out, "render.json"))
    strata_cli.progress(1.0, "done")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv[1:]))
    except SystemExit:
        raise
    except Exception as e:  # noqa: BLE001
        import traceback
        traceback.print_exc()
        fail("%s: %s" % (type(e).__name__, e))
