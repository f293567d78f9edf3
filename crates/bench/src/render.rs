//! `strata bench render`: Cycles' speed against its noise, so that the render defaults are
//! chosen from measurements. One light scene is rendered through `strata_render` (the code
//! path of `strata render`) at a grid of samples, adaptive thresholds and denoisers. Each
//! setting's time is Cycles' own (render.json's `render_seconds`: no Blender start, no scene
//! import); its noise is the relative RMSE of the beauty against a many-sample reference.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use strata_render::{Device, RenderOptions};

use crate::chart::{Chart, Series};
use crate::write_atomic;

/// Samples per pixel of the grid.
pub const SAMPLES: [u32; 7] = [4, 8, 16, 32, 64, 128, 256];
/// Adaptive sampling noise thresholds of the grid; 0 turns adaptive sampling off.
pub const ADAPTIVE_THRESHOLDS: [f64; 3] = [0.0, 0.01, 0.05];
/// Cycles' sampling seed of the grid (`strata render`'s default).
const GRID_SEED: u64 = 0;
/// Another seed for the reference, so that its first samples are not the grid's own: shared
/// samples would hide part of a setting's noise.
const REFERENCE_SEED: u64 = 1;

pub struct RenderBenchOptions {
    pub resolution: (u32, u32),
    pub reference_samples: u32,
    /// The relative RMSE the chosen setting must stay under.
    pub noise_level: f64,
    /// What the scene is (biome, seed), for the choice file.
    pub scene_label: String,
    pub out_dir: PathBuf,
}

/// One way of rendering: what `strata render`'s flags choose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Setting {
    pub samples: u32,
    /// 0: adaptive sampling off.
    pub adaptive_threshold: f64,
    pub denoise: bool,
}

impl Setting {
    /// The render program's name for the denoiser (`--denoiser`).
    pub fn denoiser(&self) -> &'static str {
        if self.denoise { "oidn" } else { "none" }
    }

    fn adaptive(&self) -> String {
        if self.adaptive_threshold > 0.0 {
            format!("adaptive {}", self.adaptive_threshold)
        } else {
            "adaptive off".into()
        }
    }

    pub fn describe(&self) -> String {
        format!("{} samples, {}, denoiser {}", self.samples, self.adaptive(), self.denoiser())
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct RenderRow {
    pub setting: Setting,
    /// Cycles' render time, s.
    pub seconds: f64,
    /// Relative RMSE of the beauty against the reference.
    pub rel_rmse: f64,
}

pub struct RenderBench {
    pub rows: Vec<RenderRow>,
    pub reference_seconds: f64,
    /// The fastest setting under the noise level, if any is.
    pub choice: Option<RenderRow>,
    pub csv: PathBuf,
    pub chart: PathBuf,
    pub choice_file: PathBuf,
}

impl RenderBenchOptions {
    /// The grid, less the settings of as many samples as the reference or more: a setting is
    /// only measured against an image less noisy than itself.
    pub fn grid(&self) -> Vec<Setting> {
        let mut grid = Vec::new();
        for adaptive_threshold in ADAPTIVE_THRESHOLDS {
            for denoise in [false, true] {
                for samples in SAMPLES.into_iter().filter(|&s| s < self.reference_samples) {
                    grid.push(Setting { samples, adaptive_threshold, denoise });
                }
            }
        }
        grid
    }
}

/// Generates the scene with `generate` (into a temporary folder, removed afterwards), renders
/// the reference and the grid, and writes `render.csv`, `render.png` and `render_choice.txt`
/// into the output folder. Render defaults are left as they are.
pub fn run(
    opts: &RenderBenchOptions,
    generate: impl FnOnce(&Path) -> Result<(), String>,
    log: &mut dyn FnMut(&str),
) -> Result<RenderBench, String> {
    let grid = opts.grid();
    if grid.is_empty() {
        return Err(format!("no grid setting has fewer samples than the reference's {}", opts.reference_samples));
    }
    // Before the renders, so that an unwritable folder fails in seconds rather than in hours.
    std::fs::create_dir_all(&opts.out_dir).map_err(|e| format!("{}: {e}", opts.out_dir.display()))?;
    let work = tempfile::Builder::new()
        .prefix("strata-bench-render-")
        .tempdir()
        .map_err(|e| format!("temporary folder: {e}"))?;
    let scene = work.path().join("scene");
    generate(&scene)?;

    let reference_setting = Setting { samples: opts.reference_samples, adaptive_threshold: 0.0, denoise: false };
    let (reference_seconds, reference) = render_once(&scene, &reference_setting, opts.resolution, REFERENCE_SEED)?;
    log(&format!("reference: {}: {reference_seconds:.2} s", reference_setting.describe()));
    let mut rows = Vec::new();
    let total = grid.len();
    for (k, setting) in grid.into_iter().enumerate() {
        let (seconds, beauty) = render_once(&scene, &setting, opts.resolution, GRID_SEED)?;
        let rel_rmse = relative_rmse(&beauty, &reference)?;
        log(&format!("{:>2}/{total} {}: {seconds:.2} s, relative RMSE {rel_rmse:.4}", k + 1, setting.describe()));
        rows.push(RenderRow { setting, seconds, rel_rmse });
    }

    let csv = opts.out_dir.join("render.csv");
    write_atomic(&csv, csv_text(&rows).as_bytes())?;
    let chart = opts.out_dir.join("render.png");
    draw(&rows, &chart)?;
    let choice = cheapest_under(&rows, opts.noise_level).cloned();
    let choice_file = opts.out_dir.join("render_choice.txt");
    write_atomic(&choice_file, choice_text(opts, reference_seconds, choice.as_ref(), &rows).as_bytes())?;
    Ok(RenderBench { rows, reference_seconds, choice, csv, chart, choice_file })
}

/// Renders one setting: Cycles' time and the beauty's values (every R, then G, then B).
fn render_once(scene: &Path, setting: &Setting, resolution: (u32, u32), seed: u64) -> Result<(f64, Vec<f64>), String> {
    let options = RenderOptions {
        samples: Some(setting.samples),
        resolution: Some(resolution),
        device: Device::Cpu,
        seed,
        adaptive_threshold: Some(setting.adaptive_threshold),
        denoise: setting.denoise,
        frames: None,
        preview_surface: false,
        fallback_materials: Vec::new(),
        camera_images: false,
    };
    let report = strata_render::render(scene, &options).map_err(|e| format!("{}: {e}", setting.describe()))?;
    let seconds = report
        .get("render_seconds")
        .and_then(|v| v.as_f64())
        .ok_or_else(|| format!("{}: render.json has no render_seconds", setting.describe()))?;
    Ok((seconds, beauty(&scene.join("render/passes.exr"))?))
}

/// The Combined pass's RGB (Blender's EXR channels `ViewLayer.Combined.R` ...), channel after
/// channel: the RMSE over all values does not depend on their order.
fn beauty(path: &Path) -> Result<Vec<f64>, String> {
    let parts = strata_usd::read_image(path).map_err(|e| e.to_string())?;
    let mut values = Vec::new();
    for c in ["R", "G", "B"] {
        let name = format!("ViewLayer.Combined.{c}");
        let channel = parts.iter().find_map(|p| p.channel(&name));
        values.extend(channel.ok_or_else(|| format!("{}: no channel {name}", path.display()))?);
    }
    Ok(values)
}

/// sqrt(mean((x - ref)^2)) / mean(ref) over every value: the noise in units of the image's
/// mean brightness, so that one level means the same in a bright scene and a dim one.
pub fn relative_rmse(image: &[f64], reference: &[f64]) -> Result<f64, String> {
    if image.len() != reference.len() || reference.is_empty() {
        return Err(format!("an image of {} values against a reference of {}", image.len(), reference.len()));
    }
    let n = reference.len() as f64;
    let mean = reference.iter().sum::<f64>() / n;
    if !(mean > 0.0 && mean.is_finite()) {
        return Err(format!("the reference's mean is {mean}, no scale for the noise"));
    }
    let mse = image.iter().zip(reference).map(|(x, r)| (x - r) * (x - r)).sum::<f64>() / n;
    Ok(mse.sqrt() / mean)
}

/// The fastest setting whose relative RMSE is under `level`.
pub fn cheapest_under(rows: &[RenderRow], level: f64) -> Option<&RenderRow> {
    rows.iter().filter(|r| r.rel_rmse < level).min_by(|a, b| a.seconds.total_cmp(&b.seconds))
}

fn csv_text(rows: &[RenderRow]) -> String {
    let mut out = String::from("samples,adaptive_threshold,denoiser,seconds,rel_rmse\n");
    for r in rows {
        let s = &r.setting;
        let _ =
            writeln!(out, "{},{},{},{:.4},{:.6}", s.samples, s.adaptive_threshold, s.denoiser(), r.seconds, r.rel_rmse);
    }
    out
}

fn choice_text(
    opts: &RenderBenchOptions,
    reference_seconds: f64,
    choice: Option<&RenderRow>,
    rows: &[RenderRow],
) -> String {
    let (w, h) = opts.resolution;
    let mut out = format!(
        "# strata bench render: the fastest setting under the noise level (render defaults are not changed)\n\
         scene: {} at {w}x{h}, Cycles on the CPU\n\
         noise level: relative RMSE under {} against a {}-sample reference \
         (adaptive sampling off, no denoiser, {reference_seconds:.2} s)\n",
        opts.scene_label, opts.noise_level, opts.reference_samples
    );
    match choice {
        Some(r) => {
            let _ = writeln!(out, "choice: {}", r.setting.describe());
            let _ = writeln!(out, "seconds: {:.4}\nrel_rmse: {:.6}", r.seconds, r.rel_rmse);
        }
        None => {
            let _ = writeln!(out, "choice: none, no setting is under the level");
            if let Some(r) = rows.iter().min_by(|a, b| a.rel_rmse.total_cmp(&b.rel_rmse)) {
                let _ = writeln!(
                    out,
                    "least noisy: {}, {:.4} s, rel_rmse {:.6}",
                    r.setting.describe(),
                    r.seconds,
                    r.rel_rmse
                );
            }
        }
    }
    out
}

/// One series per adaptive threshold and denoiser, its points by samples; a colour each, the
/// marker telling the denoiser.
fn draw(rows: &[RenderRow], path: &Path) -> Result<(), String> {
    let mut series: Vec<Series<1>> = Vec::new();
    for r in rows {
        let label = format!("{}, denoiser {}", r.setting.adaptive(), r.setting.denoiser());
        let point = (r.seconds.max(1e-4), [r.rel_rmse]);
        match series.iter_mut().find(|s| s.label == label) {
            Some(s) => s.points.push(point),
            None => {
                series.push(Series { group: label.clone(), label, style: r.setting.denoiser(), points: vec![point] })
            }
        }
    }
    Chart {
        title: "Cycles: render time against noise (along a curve, samples double)",
        x_label: "render time, s (render.json render_seconds)",
        panels: ["relative RMSE of the beauty against the reference"],
        series,
    }
    .draw(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(samples: u32, adaptive_threshold: f64, denoise: bool, seconds: f64, rel_rmse: f64) -> RenderRow {
        RenderRow { setting: Setting { samples, adaptive_threshold, denoise }, seconds, rel_rmse }
    }

    #[test]
    fn relative_rmse_is_rms_difference_over_mean_reference() {
        let reference = [1.0, 2.0, 3.0, 2.0];
        assert_eq!(relative_rmse(&reference, &reference), Ok(0.0));
        // Differences 1, -1, 1, -1: RMS 1; mean of the reference 2.
        let image = [2.0, 1.0, 4.0, 1.0];
        assert!((relative_rmse(&image, &reference).unwrap() - 0.5).abs() < 1e-12);
        // One difference of 4 among four values: RMS 2.
        let image = [1.0, 6.0, 3.0, 2.0];
        assert!((relative_rmse(&image, &reference).unwrap() - 1.0).abs() < 1e-12);
        assert!(relative_rmse(&[1.0], &reference).is_err());
        assert!(relative_rmse(&[0.0, 0.0], &[0.0, 0.0]).is_err());
    }

    #[test]
    fn the_choice_is_the_fastest_under_the_level() {
        let rows = [
            row(4, 0.0, false, 0.5, 0.20),
            row(16, 0.0, true, 1.1, 0.029),
            row(32, 0.01, true, 0.9, 0.025),
            row(64, 0.0, false, 3.0, 0.02),
            // Fast but exactly at the level: not under it.
            row(8, 0.05, true, 0.6, 0.03),
            row(8, 0.05, false, 0.4, f64::NAN),
        ];
        assert_eq!(cheapest_under(&rows, 0.03), Some(&rows[2]));
        assert_eq!(cheapest_under(&rows, 0.021), Some(&rows[3]));
        assert_eq!(cheapest_under(&rows, 0.01), None);
        assert_eq!(cheapest_under(&rows, 1.0), Some(&rows[0]));
    }

    #[test]
    fn the_grid_stays_below_the_reference() {
        let opts = |reference_samples| RenderBenchOptions {
            resolution: (64, 36),
            reference_samples,
            noise_level: 0.03,
            scene_label: String::new(),
            out_dir: PathBuf::new(),
        };
        assert_eq!(opts(1024).grid().len(), SAMPLES.len() * ADAPTIVE_THRESHOLDS.len() * 2);
        let small = opts(64).grid();
        assert_eq!(small.len(), 4 * ADAPTIVE_THRESHOLDS.len() * 2);
        assert!(small.iter().all(|s| s.samples < 64));
        assert!(opts(4).grid().is_empty());
    }

    #[test]
    fn the_choice_file_names_the_setting_and_the_level() {
        let opts = RenderBenchOptions {
            resolution: (320, 180),
            reference_samples: 1024,
            noise_level: 0.03,
            scene_label: "desert seed 1".into(),
            out_dir: PathBuf::new(),
        };
        let rows = [row(32, 0.01, true, 0.9, 0.025)];
        let text = choice_text(&opts, 12.0, Some(&rows[0]), &rows);
        assert!(text.contains("choice: 32 samples, adaptive 0.01, denoiser oidn"), "{text}");
        assert!(text.contains("under 0.03 against a 1024-sample reference"), "{text}");
        assert!(choice_text(&opts, 12.0, None, &rows).contains("least noisy: 32 samples"));
    }
}
