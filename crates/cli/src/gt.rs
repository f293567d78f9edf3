//! `strata gt`: exact ground truth from a scene folder or any USD stage with a camera.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use strata_core::preset::Validate;
use strata_gt::{GtOptions, GtParams};
use strata_pipeline::Manifest;

use crate::{Failure, check_stack, parse_frames, parse_resolution, stage_of};

#[derive(clap::Args)]
pub(crate) struct Args {
    /// A scene folder or a stage file.
    target: PathBuf,
    /// Output folder [default: gt/ beside the stage].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Image size when the stage has no UsdRenderSettings (or to override them).
    #[arg(long, value_parser = parse_resolution)]
    resolution: Option<(u32, u32)>,
    /// Camera prim when the stage's render settings name none.
    #[arg(long)]
    camera: Option<String>,
    /// Samples per pixel side for occlusion boundaries [default: 2].
    #[arg(long)]
    supersampling: Option<i64>,
    /// Window side (pixels, odd) of the depth-fitted normals [default: 5].
    #[arg(long)]
    normal_window: Option<i64>,
    /// Also a stereo partner this many metres to the right (camera_1), for stages without
    /// one of their own (`generate --stereo` makes those); 0.075 is typical.
    #[arg(long)]
    stereo_baseline: Option<f64>,
    /// Frames START:END [default: the stage's time range].
    #[arg(long, value_parser = parse_frames)]
    frames: Option<(i64, i64)>,
    /// Rain, snow and dust as objects in depth and segmentation (by default only in
    /// the precipitation mask).
    #[arg(long)]
    particles: bool,
    /// Write Strata's EXRs uncompressed (faster, about 6x the disk).
    #[arg(long)]
    uncompressed_exr: bool,
}

pub(crate) fn run(args: Args) -> Result<ExitCode, Failure> {
    let Args {
        target,
        out,
        resolution,
        camera,
        supersampling,
        normal_window,
        stereo_baseline,
        frames,
        particles,
        uncompressed_exr,
    } = args;
    // The flags are checked as a preset's [gt] section would be.
    let defaults = GtParams::default();
    let params = GtParams {
        supersampling: supersampling.unwrap_or(defaults.supersampling),
        normal_window: normal_window.unwrap_or(defaults.normal_window),
        uncompressed_exr,
    };
    if let Err(v) = params.validate() {
        let (field, message) = &v.0[0];
        return Err(Failure(format!("--{}: {message}", field.replace('_', "-")), 2));
    }
    if let Some(b) = stereo_baseline.filter(|b| !(b.is_finite() && (0.001..=100.0).contains(b))) {
        return Err(Failure(format!("--stereo-baseline {b}: must be in 0.001 ..= 100"), 2));
    }
    // Without --out, Strata's files go to X/gt and Infinigen's tree to X/frames, so that
    // the scene folder X is an Infinigen scene folder; with --out, both go under OUT.
    let infinigen_root = out.clone().unwrap_or_else(|| strata_gt::scene_folder(&target));
    let options = GtOptions {
        camera,
        resolution: resolution.map(|(w, h)| (w as usize, h as usize)),
        frames,
        particles,
        stereo_baseline,
        infinigen_root: Some(infinigen_root),
        ..GtOptions::from(&params)
    };
    let out = out.unwrap_or_else(|| strata_gt::default_output(&target));
    ground_truth(&target, &out, &options)?;
    Ok(ExitCode::SUCCESS)
}

/// Ground truth for a scene folder (recorded in its manifest) or a stage file.
pub(crate) fn ground_truth(target: &Path, out: &Path, options: &GtOptions) -> Result<(), Failure> {
    let is_scene = target.is_dir();
    let stage = stage_of(target);
    if !stage.is_file() {
        return Err(Failure(format!("{}: no such stage", stage.display()), 2));
    }
    check_stack(&stage)?;
    let spinner = strata_core::progress::Progress::spinner("gt");
    let report = strata_gt::run(&stage, out, options);
    spinner.finish();
    let report = report?;
    println!(
        "gt        ran      load {:.2} s, compute {:.2} s, write {:.2} s ({} objects, {} triangles, {}x{})",
        report.load_seconds,
        report.compute_seconds,
        report.write_seconds,
        report.objects,
        report.triangles,
        report.resolution.0,
        report.resolution.1
    );
    println!("gt        {}", out.display());
    if is_scene {
        let entry = serde_json::json!({ "status": "ran", "report": report });
        Manifest::record_step(target, "gt", entry)?;
    }
    Ok(())
}
