//! `strata bench gt`: what supersampling buys the occlusion boundaries and what it costs.
//! Boundaries are the one ground-truth channel that depends on supersampling: a blade of
//! grass thinner than a pixel falls between pixel centres, and only a finer grid of samples
//! finds its edges. Each setting's boundary mask is compared with a much finer reference on
//! the same frame, and `Frame::compute` is timed (median of a few runs) at each.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use strata_gt::{Camera, Frame, FrameOptions, Scene};
use strata_usd::ComposedStage;

use crate::chart::{Chart, Series};
use crate::write_atomic;

/// Samples per pixel side of the grid.
pub const SUPERSAMPLING: [usize; 6] = [1, 2, 3, 4, 6, 8];

pub struct GtBenchOptions {
    pub resolution: (usize, usize),
    /// Samples per pixel side of the reference; above the grid's finest.
    pub reference: usize,
    /// Timed runs per setting; the median is kept.
    pub runs: usize,
    pub out_dir: PathBuf,
}

/// Writes a scene into the folder it is given.
pub type Generate<'a> = Box<dyn FnOnce(&Path) -> Result<(), String> + 'a>;

/// A scene to measure: its label and how to generate it.
pub struct BenchScene<'a> {
    pub label: String,
    pub generate: Generate<'a>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct GtRow {
    pub scene: String,
    pub supersampling: usize,
    /// Median wall time of `Frame::compute`, s.
    pub seconds: f64,
    /// Share of the reference's boundary pixels this setting marks too.
    pub recall: f64,
    /// Share of this setting's boundary pixels the reference marks too.
    pub precision: f64,
    pub boundary_pixels: usize,
}

impl GtRow {
    pub fn f1(&self) -> f64 {
        let sum = self.recall + self.precision;
        if sum > 0.0 { 2.0 * self.recall * self.precision / sum } else { 0.0 }
    }
}

pub struct GtBench {
    pub rows: Vec<GtRow>,
    pub references: Vec<Reference>,
    pub csv: PathBuf,
    pub chart: PathBuf,
}

/// What the reference of one scene found, and what it cost.
pub struct Reference {
    pub scene: String,
    pub triangles: usize,
    pub boundary_pixels: usize,
    pub seconds: f64,
}

/// Generates each scene, loads its first frame, computes the reference and the grid, and
/// writes `gt.csv` and `gt.png` into the output folder.
pub fn run(opts: &GtBenchOptions, scenes: Vec<BenchScene>, log: &mut dyn FnMut(&str)) -> Result<GtBench, String> {
    if opts.reference <= *SUPERSAMPLING.last().expect("a grid") {
        return Err(format!("reference supersampling {} must be above the grid's finest", opts.reference));
    }
    // Before the scenes, so that an unwritable folder fails in seconds rather than minutes.
    std::fs::create_dir_all(&opts.out_dir).map_err(|e| format!("{}: {e}", opts.out_dir.display()))?;
    let (mut rows, mut references) = (Vec::new(), Vec::new());
    for scene in scenes {
        let (grid, reference) = measure(opts, scene, log)?;
        rows.extend(grid);
        references.push(reference);
    }
    let csv = opts.out_dir.join("gt.csv");
    write_atomic(&csv, csv_text(&rows, opts).as_bytes())?;
    let chart = opts.out_dir.join("gt.png");
    draw(&rows, &chart)?;
    Ok(GtBench { rows, references, csv, chart })
}

fn measure(
    opts: &GtBenchOptions,
    bench: BenchScene,
    log: &mut dyn FnMut(&str),
) -> Result<(Vec<GtRow>, Reference), String> {
    let work =
        tempfile::Builder::new().prefix("strata-bench-gt-").tempdir().map_err(|e| format!("temporary folder: {e}"))?;
    let scene_dir = work.path().join("scene");
    (bench.generate)(&scene_dir)?;
    let root = scene_dir.join(&strata_pipeline::contract().root);
    let err = |e: strata_usd::UsdError| format!("{}: {e}", root.display());
    let stage = ComposedStage::open(&root).map_err(err)?;
    let (start, _) = stage.time_range().map_err(err)?;
    let scene = Scene::load(&stage, start, false).map_err(err)?;
    let settings = stage.render_resolution().map_err(err)?.ok_or("the stage has no render settings")?;
    let cameras = stage.cameras_at(Some(start)).map_err(err)?;
    let main = cameras.iter().find(|c| c.path == settings.camera).ok_or("the render settings name no camera")?;
    let camera = Camera::from_stage(main, opts.resolution.0, opts.resolution.1);
    let label = bench.label;
    log(&format!("{label}: {} triangles, {}x{}", scene.triangle_count(), camera.width, camera.height));

    let compute = |supersampling: usize| {
        let options = FrameOptions { supersampling, ..FrameOptions::default() };
        let t = Instant::now();
        let frame = Frame::compute(&scene, &camera, &options);
        (t.elapsed().as_secs_f64(), frame.occlusion_boundary)
    };
    let (seconds, reference) = compute(opts.reference);
    let reference_pixels = count(&reference);
    let s = opts.reference;
    log(&format!("{label}: reference {s}x{s}: {reference_pixels} boundary pixels, {seconds:.2} s"));
    let mut rows = Vec::new();
    for &supersampling in &SUPERSAMPLING {
        let mut times = Vec::new();
        let mut mask = Vec::new();
        for _ in 0..opts.runs.max(1) {
            let (seconds, boundary) = compute(supersampling);
            times.push(seconds);
            mask = boundary;
        }
        times.sort_by(f64::total_cmp);
        let row = compare(&label, supersampling, times[times.len() / 2], &mask, &reference);
        log(&format!(
            "{label}: {supersampling}x{supersampling}: {:.3} s, recall {:.4}, precision {:.4}",
            row.seconds, row.recall, row.precision
        ));
        rows.push(row);
    }
    let reference =
        Reference { scene: label, triangles: scene.triangle_count(), boundary_pixels: reference_pixels, seconds };
    Ok((rows, reference))
}

fn count(mask: &[u8]) -> usize {
    mask.iter().filter(|&&b| b != 0).count()
}

/// One setting's boundary mask against the reference's.
pub fn compare(scene: &str, supersampling: usize, seconds: f64, mask: &[u8], reference: &[u8]) -> GtRow {
    let both = mask.iter().zip(reference).filter(|(a, b)| **a != 0 && **b != 0).count();
    let (found, wanted) = (count(mask), count(reference));
    let share = |n: usize, of: usize| if of == 0 { 1.0 } else { n as f64 / of as f64 };
    GtRow {
        scene: scene.to_owned(),
        supersampling,
        seconds,
        recall: share(both, wanted),
        precision: share(both, found),
        boundary_pixels: found,
    }
}

fn csv_text(rows: &[GtRow], opts: &GtBenchOptions) -> String {
    let mut out = format!(
        "# {}x{}, reference supersampling {}\nscene,supersampling,seconds,recall,precision,f1,boundary_pixels\n",
        opts.resolution.0, opts.resolution.1, opts.reference
    );
    for r in rows {
        let _ = writeln!(
            out,
            "{},{},{:.4},{:.6},{:.6},{:.6},{}",
            r.scene,
            r.supersampling,
            r.seconds,
            r.recall,
            r.precision,
            r.f1(),
            r.boundary_pixels
        );
    }
    out
}

fn draw(rows: &[GtRow], path: &Path) -> Result<(), String> {
    let mut series: Vec<Series> = Vec::new();
    for r in rows {
        let point = (r.supersampling as f64, [r.seconds, 1.0 - r.recall, 1.0 - r.f1()]);
        match series.iter_mut().find(|s| s.label == r.scene) {
            Some(s) => s.points.push(point),
            None => series.push(Series {
                label: r.scene.clone(),
                group: r.scene.clone(),
                style: "circle",
                points: vec![point],
            }),
        }
    }
    Chart {
        title: "Occlusion boundaries: supersampling against accuracy and time",
        x_label: "samples per pixel side",
        panels: ["seconds per frame (all channels)", "boundary pixels missed (1 - recall)", "1 - F1"],
        series,
    }
    .draw(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recall_and_precision_count_shared_boundary_pixels() {
        let reference = [1, 1, 1, 1, 0, 0];
        let mask = [1, 1, 0, 0, 1, 0];
        let row = compare("a", 2, 0.5, &mask, &reference);
        assert_eq!(row.recall, 0.5);
        assert!((row.precision - 2.0 / 3.0).abs() < 1e-12);
        assert!((row.f1() - 4.0 / 7.0).abs() < 1e-12);
        assert_eq!(row.boundary_pixels, 3);
    }

    #[test]
    fn a_mask_equal_to_the_reference_is_exact() {
        let reference = [0, 1, 0, 1];
        let row = compare("a", 4, 0.1, &reference, &reference);
        assert_eq!((row.recall, row.precision, row.f1()), (1.0, 1.0, 1.0));
    }
}
