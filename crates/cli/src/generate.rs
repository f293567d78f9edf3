//! `strata generate`: a scene's layers from a seed and a biome, then its render and ground
//! truth, each step recorded in the scene's manifest.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use strata_biomes::Preset;
use strata_core::Seed;
use strata_core::preset::Validate;
use strata_gt::GtOptions;
use strata_pipeline::{DynStage, Manifest, RunOptions, SceneSpec, StageStatus, contract, generate};
use strata_render::RenderOptions;

use crate::{DeviceArg, Failure, check_stack, megabytes, parse_frames, parse_resolution};

#[derive(clap::Args)]
pub(crate) struct Args {
    #[arg(long)]
    seed: u64,
    /// A built-in biome (see `strata biomes`) or the path of a .toml preset.
    #[arg(long, default_value = "plain")]
    biome: String,
    /// Scene folder [default: out/<biome>-<seed>].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Image size WxH, overriding the preset's camera.
    #[arg(long, value_parser = parse_resolution)]
    resolution: Option<(u32, u32)>,
    /// Cycles samples per pixel (for the render step) [default: 16, denoised].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=65536))]
    samples: Option<u32>,
    /// Run only this stage, even if its inputs are unchanged.
    #[arg(long, conflicts_with = "from")]
    only: Option<String>,
    /// Run this stage and all later ones, even if their inputs are unchanged.
    #[arg(long)]
    from: Option<String>,
    #[arg(long)]
    no_render: bool,
    #[arg(long)]
    no_gt: bool,
    /// Worker threads (results never depend on it).
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..=1024))]
    threads: Option<u16>,
    /// Render device.
    #[arg(long, value_enum, default_value = "cpu")]
    device: DeviceArg,
    /// Rain, snow and dust as objects in the ground truth's depth and segmentation.
    #[arg(long)]
    gt_particles: bool,
    /// A stereo pair: the camera stage adds the partner camera (camera_1) at the preset's
    /// [camera] stereo_baseline, and the render and ground truth cover both.
    #[arg(long)]
    stereo: bool,
    /// Frames START:END: the camera walks over them (a video) [default: 1:1, a still].
    #[arg(long, value_parser = parse_frames)]
    frames: Option<(i64, i64)>,
}

pub(crate) fn run(args: Args) -> Result<ExitCode, Failure> {
    let Args {
        seed,
        biome,
        out,
        resolution,
        samples,
        only,
        from,
        no_render,
        no_gt,
        threads,
        device,
        gt_particles,
        stereo,
        frames,
    } = args;
    let mut preset = preset_for(&biome, resolution)?;
    if stereo {
        preset.camera.stereo = true;
        if let Err(v) = preset.validate() {
            let (field, message) = &v.0[0];
            return Err(Failure(format!("--stereo: {field}: {message}"), 2));
        }
    }
    if let Some(n) = threads {
        rayon::ThreadPoolBuilder::new().num_threads(usize::from(n)).build_global()?;
    }
    let biome_name = biome_name(&biome);
    let dir = out.unwrap_or_else(|| PathBuf::from(format!("out/{biome_name}-{seed}")));
    let options = RunOptions { only, from };
    crate::log_to(&dir);
    let frames = frames.unwrap_or((1, 1));
    strata_pipeline::check_frames(frames).map_err(|e| Failure(format!("--frames: {e}"), 2))?;
    generate_scene(&dir, Seed(seed), &biome_name, &preset, frames, &options)?;
    keep_preset(&dir, &biome, resolution, stereo)?;
    println!("scene     {}", dir.join(&contract().root).display());
    check_stack(&dir.join(&contract().root))?;
    if no_render {
        skip_step(&dir, "render", "--no-render given")?;
    } else {
        // The stage's render settings already carry --resolution.
        let render = RenderOptions {
            samples,
            resolution: None,
            device: device.into(),
            seed: 0,
            adaptive_threshold: None,
            denoise: false,
            frames: None,
            preview_surface: false,
            fallback_materials: Vec::new(),
            camera_images: true,
        };
        crate::render::render_scene(&dir, &render)?;
    }
    if no_gt {
        skip_step(&dir, "gt", "--no-gt given")?;
    } else {
        let options =
            GtOptions { particles: gt_particles, infinigen_root: Some(dir.clone()), ..GtOptions::from(&preset.gt) };
        crate::gt::ground_truth(&dir, &dir.join("gt"), &options)?;
    }
    Manifest::mark_done(&dir, generate_request())?;
    Ok(ExitCode::SUCCESS)
}

/// A biome's name: a built-in's own, or a preset file's stem.
pub(crate) fn biome_name(biome: &str) -> String {
    Path::new(biome).file_stem().map_or(biome.to_owned(), |s| s.to_string_lossy().into_owned())
}

/// A biome's preset with --resolution applied and checked.
pub(crate) fn preset_for(biome: &str, resolution: Option<(u32, u32)>) -> Result<Preset, Failure> {
    let mut preset = strata_biomes::load(biome).map_err(|e| Failure(e.to_string(), 2))?;
    if let Some((w, h)) = resolution {
        preset.camera.width = i64::from(w);
        preset.camera.height = i64::from(h);
        if let Err(v) = preset.validate() {
            let (field, message) = &v.0[0];
            return Err(Failure(format!("--resolution {w}x{h}: {field}: {message}"), 2));
        }
    }
    Ok(preset)
}

/// What this `strata generate` was asked for, for the manifest's done mark: its arguments
/// without `--out` and `--threads` (which decide nothing in the scene).
fn generate_request() -> Vec<String> {
    let mut request = Vec::new();
    let mut args = std::env::args().skip_while(|a| a != "generate").skip(1);
    while let Some(arg) = args.next() {
        if arg == "--out" || arg == "--threads" {
            args.next();
        } else if !arg.starts_with("--out=") && !arg.starts_with("--threads=") {
            request.push(arg);
        }
    }
    request
}

/// Runs the stages into `dir`, one progress line each.
pub(crate) fn generate_scene(
    dir: &Path,
    seed: Seed,
    biome: &str,
    preset: &Preset,
    frames: (i64, i64),
    options: &RunOptions,
) -> Result<(), Failure> {
    let camera = strata_stage_camera::CameraStage {
        params: preset.camera.clone(),
        terrain: preset.terrain.shape.clone(),
        scatter: preset.scatter.clone(),
    };
    let terrain = strata_stage_terrain::TerrainStage { params: preset.terrain.clone() };
    let scatter =
        strata_stage_scatter::ScatterStage { params: preset.scatter.clone(), terrain: preset.terrain.shape.clone() };
    let creatures = strata_stage_creatures::CreaturesStage {
        params: preset.creatures.clone(),
        terrain: preset.terrain.shape.clone(),
        scatter: preset.scatter.clone(),
    };
    let fluids = strata_stage_fluids::FluidsStage {
        params: preset.fluids.clone(),
        terrain: preset.terrain.shape.clone(),
        scatter: preset.scatter.clone(),
    };
    let weather = strata_stage_weather::WeatherStage { params: preset.weather.clone() };
    let lights = strata_stage_lights::LightsStage { params: preset.lights.clone() };
    let stages: [&dyn DynStage; 7] = [&camera, &terrain, &scatter, &creatures, &fluids, &weather, &lights];
    let scene = SceneSpec { dir: dir.to_owned(), seed, biome: biome.to_owned(), fps: 24.0, frames };
    let manifest = generate(&scene, &stages, options, |name, record| {
        let status = match record.status {
            StageStatus::Ran => "ran",
            StageStatus::Skipped => "skipped",
        };
        println!("{name:<9} {status:<8} {:.2} s{}", record.wall_seconds, megabytes(record.peak_memory_bytes));
    })?;
    println!("{:<9} {:<8} {:.2} s{}", "stages", "total", manifest.wall_seconds, megabytes(manifest.peak_memory_bytes));
    Ok(())
}

/// Copies the preset's text into the scene folder, so that `strata why` can say which preset
/// field set each parameter, and the scene can be made again from its folder alone.
fn keep_preset(dir: &Path, biome: &str, resolution: Option<(u32, u32)>, stereo: bool) -> Result<(), Failure> {
    let mut text = strata_biomes::source(biome).map_err(|e| Failure(e.to_string(), 2))?;
    if stereo {
        text = format!("# generated with --stereo, which sets [camera] stereo = true\n{text}");
    }
    if let Some((w, h)) = resolution {
        text = format!("# generated with --resolution {w}x{h}, which replaces [camera] width and height\n{text}");
    }
    Ok(strata_imagefiles::write_file(&dir.join(crate::why::PRESET_FILE), text.as_bytes())?)
}

fn skip_step(dir: &Path, step: &str, reason: &str) -> Result<(), Failure> {
    println!("{step:<9} skipped: {reason}");
    Manifest::record_step(dir, step, serde_json::json!({ "status": "skipped", "reason": reason }))?;
    Ok(())
}
