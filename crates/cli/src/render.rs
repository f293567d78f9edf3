//! `strata render`: a scene through Blender Cycles into `render/`, or any stage through
//! Mitsuba 3 into `render-mitsuba/` beside it; each run recorded in the scene's manifest.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use strata_pipeline::{Manifest, contract};
use strata_render::{Device, MITSUBA_DIR, MitsubaOptions, RenderOptions, render_mitsuba};

use crate::{DeviceArg, Failure, check_stack, megabytes, parse_frames, parse_resolution, stage_of};

#[derive(clap::Args)]
pub(crate) struct Args {
    dir: PathBuf,
    /// cycles (Blender) or mitsuba (Mitsuba 3 reading the composed stage through usd-core).
    #[arg(long, value_enum, default_value = "cycles")]
    renderer: RendererArg,
    /// Samples per pixel [Cycles: 16, denoised; given samples are not denoised unless
    /// --denoise is given too. Mitsuba: 64].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=65536))]
    samples: Option<u32>,
    /// Image size WxH [default: the stage's render settings].
    #[arg(long, value_parser = parse_resolution)]
    resolution: Option<(u32, u32)>,
    /// Render device [Cycles: cpu; Mitsuba: a GPU where the stage allows one, else cpu].
    #[arg(long, value_enum)]
    device: Option<DeviceArg>,
    /// The sampling seed (Cycles' or Mitsuba's).
    #[arg(long, default_value_t = 0)]
    render_seed: u64,
    /// Adaptive sampling noise threshold (0 turns adaptive sampling off).
    #[arg(long)]
    adaptive_threshold: Option<f64>,
    /// Denoise with OpenImageDenoise.
    #[arg(long)]
    denoise: bool,
    /// Frames START:END [default: the stage's time range].
    #[arg(long, value_parser = parse_frames)]
    frames: Option<(i64, i64)>,
    /// Render through the UsdPreviewSurface fallback only (Strata's shaders off), as a
    /// renderer that does not know Strata sees the stage; into DIR/render-preview-surface.
    #[arg(long)]
    preview_surface: bool,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum RendererArg {
    Cycles,
    Mitsuba,
}

pub(crate) fn run(args: Args) -> Result<ExitCode, Failure> {
    match args.renderer {
        RendererArg::Cycles => cycles(args)?,
        RendererArg::Mitsuba => mitsuba(args)?,
    }
    Ok(ExitCode::SUCCESS)
}

fn cycles(args: Args) -> Result<(), Failure> {
    if let Some(t) = args.adaptive_threshold.filter(|t| !(t.is_finite() && (0.0..=1.0).contains(t))) {
        return Err(Failure(format!("--adaptive-threshold {t}: must be in 0 ..= 1"), 2));
    }
    let options = RenderOptions {
        samples: args.samples,
        resolution: args.resolution,
        device: args.device.unwrap_or(DeviceArg::Cpu).into(),
        seed: args.render_seed,
        adaptive_threshold: args.adaptive_threshold,
        denoise: args.denoise,
        frames: args.frames,
        preview_surface: args.preview_surface,
        fallback_materials: Vec::new(),
        camera_images: true,
    };
    render_scene(&args.dir, &options)
}

/// The default render setting, used when no `--samples` are given: the cheapest setting of
/// `strata bench render` under 2% relative RMSE (docs/bench/render.csv, render_choice.txt):
/// 16 samples denoised with OpenImageDenoise. Asking for samples renders them undenoised
/// unless `--denoise` is given too.
const DEFAULT_SAMPLES: u32 = 16;
const DEFAULT_DENOISE: bool = true;

/// Renders a scene folder with Cycles and records the step in its manifest.
pub(crate) fn render_scene(dir: &Path, options: &RenderOptions) -> Result<(), Failure> {
    check_stack(&dir.join(&contract().root))?;
    let mut options = options.clone();
    if options.samples.is_none() {
        options.samples = Some(DEFAULT_SAMPLES);
        options.denoise |= DEFAULT_DENOISE;
    }
    if options.resolution.is_none() {
        let stage = strata_usd::ComposedStage::open(&dir.join(&contract().root))?;
        let settings = stage.render_resolution()?.ok_or_else(|| {
            Failure(format!("{}: no UsdRenderSettings resolution; pass --resolution WxH", dir.display()), 2)
        })?;
        options.resolution = Some((settings.width, settings.height));
    }
    for (prim, problem) in crate::validate::material_problems(&dir.join(&contract().root))? {
        eprintln!("strata: warning: {prim}: {problem}; rendering its UsdPreviewSurface fallback");
        options.fallback_materials.push(prim);
    }
    let report = strata_render::render(dir, &options)?;
    let seconds = |key: &str| report.get(key).and_then(|v| v.as_f64()).unwrap_or(f64::NAN);
    let peak = report.get("peak_memory_bytes").and_then(|v| v.as_u64());
    println!(
        "render    ran      import {:.2} s, setup {:.2} s, render {:.2} s{}",
        seconds("import_seconds"),
        seconds("setup_seconds"),
        seconds("render_seconds"),
        megabytes(peak)
    );
    store_metered_exposure(dir, &report, options.preview_surface)?;
    let step = if options.preview_surface { "render-preview-surface" } else { "render" };
    // A video's frames are preview_NNNN.png, shown together in preview.gif.
    let image = report.get("preview_gif").and_then(|v| v.as_str()).unwrap_or("preview.png");
    println!("image     {}", dir.join(step).join(image).display());
    let cameras = report.get("images").and_then(|v| v.as_object()).map_or(0, |m| m.len());
    if cameras > 1 {
        println!("images    {} ({cameras} cameras)", dir.join(strata_render::CAMERA_IMAGES).display());
    }
    let mut entry = serde_json::json!({ "status": "ran" });
    entry["report"] = report;
    Manifest::record_step(dir, step, entry)?;
    Ok(())
}

/// Keeps the exposure a render metered (mode `auto`) in the scene's exposure layer, unless one
/// is stored already, so that later renders hold it; a preview-surface render's meter is not
/// the scene's.
fn store_metered_exposure(dir: &Path, report: &serde_json::Value, preview_surface: bool) -> Result<(), Failure> {
    let exposure = &report["exposure"];
    let Some(ev) = exposure["ev"].as_f64().filter(|_| exposure["metered"].is_object()) else {
        return Ok(());
    };
    if preview_surface || strata_pipeline::exposure::is_stored(dir) {
        return Ok(());
    }
    let fps = report["settings"]["fps"].as_f64().unwrap_or(24.0);
    strata_pipeline::exposure::store(dir, fps, ev)?;
    println!("exposure  metered {ev:+.2} EV, kept in {}", strata_pipeline::exposure::layer_path(dir).display());
    Ok(())
}

/// How a studio scene (an asset or a material contact sheet) is rendered: on the CPU, the
/// render program's sampling defaults otherwise.
pub(crate) fn studio_render(samples: u32, resolution: (u32, u32), denoise: bool) -> RenderOptions {
    RenderOptions {
        samples: Some(samples),
        resolution: Some(resolution),
        device: Device::Cpu,
        seed: 0,
        adaptive_threshold: None,
        denoise,
        frames: None,
        preview_surface: false,
        fallback_materials: Vec::new(),
        camera_images: false,
    }
}

/// Mitsuba has no denoiser here: 64 samples where Cycles takes 16 denoised.
const MITSUBA_SAMPLES: u32 = 64;

/// `--renderer mitsuba`: the second renderer on a scene folder or on any stage file, into
/// `render-mitsuba/` beside the stage.
fn mitsuba(args: Args) -> Result<(), Failure> {
    let cycles_only = [
        (args.adaptive_threshold.is_some(), "--adaptive-threshold"),
        (args.denoise, "--denoise"),
        (args.preview_surface, "--preview-surface (Mitsuba reads only the UsdPreviewSurface networks)"),
        (matches!(args.device, Some(DeviceArg::Optix)), "--device optix (Mitsuba's GPU is --device cuda)"),
    ];
    if let Some((_, flag)) = cycles_only.iter().find(|(given, _)| *given) {
        return Err(Failure(format!("{flag} is Cycles-only; not with --renderer mitsuba"), 2));
    }
    let frame = match args.frames {
        Some((a, b)) if a != b => {
            return Err(Failure(format!("--frames {a}:{b}: Mitsuba renders one frame (--frames F:F)"), 2));
        }
        other => other.map(|(a, _)| a),
    };
    let variant = match args.device {
        None => strata_render::MitsubaVariant::Auto,
        Some(DeviceArg::Cpu) => strata_render::MitsubaVariant::Cpu,
        Some(_) => strata_render::MitsubaVariant::Cuda,
    };
    let options = MitsubaOptions {
        samples: args.samples.unwrap_or(MITSUBA_SAMPLES),
        resolution: args.resolution,
        seed: args.render_seed,
        frame,
        variant,
    };
    let target = &args.dir;
    let stage = stage_of(target);
    if !stage.is_file() {
        return Err(Failure(format!("{}: no such scene folder or stage", target.display()), 2));
    }
    check_stack(&stage)?;
    let folder = stage.parent().unwrap_or(Path::new("."));
    let out = folder.join(MITSUBA_DIR);
    let (report, untranslated) = render_mitsuba(&stage, &out, &options)?;
    if let Some(line) = &untranslated {
        eprintln!("strata: warning: {}", line.trim_start_matches("mitsuba: "));
    }
    let seconds = |key: &str| report.get(key).and_then(|v| v.as_f64()).unwrap_or(f64::NAN);
    println!(
        "mitsuba   ran      {}, translate {:.2} s, render {:.2} s, depth {:.2} s{}",
        report["variant"].as_str().unwrap_or("?"),
        seconds("translate_seconds"),
        seconds("render_seconds"),
        seconds("depth_seconds"),
        megabytes(report.get("peak_memory_bytes").and_then(|v| v.as_u64()))
    );
    println!("image     {}", out.join("preview.png").display());
    if folder.join("manifest.json").is_file() {
        let entry = serde_json::json!({ "status": "ran", "report": report });
        Manifest::record_step(folder, MITSUBA_DIR, entry)?;
    }
    Ok(())
}
