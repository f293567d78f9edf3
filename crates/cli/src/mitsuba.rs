//! `strata render TARGET --renderer mitsuba`: the second renderer on a scene folder or on any
//! stage file, into `render-mitsuba/` beside the stage.

use std::path::Path;

use strata_pipeline::Manifest;
use strata_render::{MITSUBA_DIR, MitsubaOptions, render_mitsuba};

use crate::{Failure, check_stack, megabytes, stage_of};

/// Mitsuba has no denoiser here: 64 samples where Cycles takes 16 denoised.
pub const DEFAULT_SAMPLES: u32 = 64;

pub fn render(target: &Path, options: &MitsubaOptions) -> Result<(), Failure> {
    let stage = stage_of(target);
    if !stage.is_file() {
        return Err(Failure(format!("{}: no such scene folder or stage", target.display()), 2));
    }
    check_stack(&stage)?;
    let folder = stage.parent().unwrap_or(Path::new("."));
    let out = folder.join(MITSUBA_DIR);
    let (report, untranslated) = render_mitsuba(&stage, &out, options)?;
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
