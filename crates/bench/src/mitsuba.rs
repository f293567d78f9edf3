//! `strata bench mitsuba DIR`: the second renderer against Cycles on one stage. Both render
//! the same stage at the same size and samples (Cycles through its UsdPreviewSurface fallback,
//! `--preview-surface`, adaptive sampling off), each timed as a whole process (start, import
//! or translation, render, files) with its own peak memory; then each semantic class's mean
//! radiance is compared (classes from Strata's ground truth, computed here at the same size)
//! and Mitsuba's depth against the ground truth's.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use strata_render::{Device, MITSUBA_DIR, MitsubaOptions, MitsubaVariant, RenderOptions};

use crate::write_atomic;

pub struct MitsubaBenchOptions {
    pub resolution: (u32, u32),
    pub samples: u32,
    /// The timing table; the per-class table goes beside it (`<stem>_classes.csv`).
    pub csv: PathBuf,
}

/// One renderer's cost on the stage.
#[derive(Clone, Debug)]
pub struct Timing {
    pub renderer: &'static str,
    /// The whole render process, s.
    pub wall_seconds: f64,
    /// The renderer's own render time (render.json `render_seconds`), s.
    pub render_seconds: f64,
    pub peak_memory_bytes: u64,
}

/// One semantic class: its pixels and mean linear radiance in each render.
#[derive(Clone, Debug)]
pub struct ClassRow {
    pub class: String,
    pub pixels: usize,
    pub cycles: [f64; 3],
    pub mitsuba: [f64; 3],
}

impl ClassRow {
    /// |mitsuba - cycles| / |cycles| of the mean RGB (the fallback test's measure).
    pub fn relative_difference(&self) -> f64 {
        let norm = |v: [f64; 3]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
        let d = [0, 1, 2].map(|c| self.mitsuba[c] - self.cycles[c]);
        norm(d) / norm(self.cycles).max(1e-12)
    }
}

pub struct Comparison {
    pub classes: Vec<ClassRow>,
    /// Median |Mitsuba depth - ground truth| / ground truth over interior pixels.
    pub depth_median: f64,
    pub depth_pixels: usize,
}

fn channel(path: &Path, name: &str) -> Result<Vec<f64>, String> {
    let parts = strata_usd::read_image(path).map_err(|e| format!("{}: {e}", path.display()))?;
    parts.iter().find_map(|p| p.channel(name)).ok_or_else(|| format!("{}: no channel {name}", path.display()))
}

fn json(path: &Path) -> Result<serde_json::Value, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))
}

/// The first frame's file `<stem>_<frame>.exr` in a ground-truth camera folder.
fn first_frame(camera: &Path, stem: &str) -> Result<PathBuf, String> {
    let mut names: Vec<PathBuf> = std::fs::read_dir(camera)
        .map_err(|e| format!("{}: {e}", camera.display()))?
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.file_name().and_then(|n| n.to_str()).is_some_and(|n| n.starts_with(&format!("{stem}_"))))
        .collect();
    names.sort();
    names.into_iter().next().ok_or_else(|| format!("{}: no {stem}_*.exr", camera.display()))
}

/// Pixels whose 3x3 neighbourhood sees one instance: away from every edge.
fn interior(instance: &[f64], w: usize, h: usize) -> Vec<bool> {
    (0..w * h)
        .map(|i| {
            let (x, y) = (i % w, i / w);
            x > 0
                && y > 0
                && x + 1 < w
                && y + 1 < h
                && (0..9).all(|k| instance[(y + k / 3 - 1) * w + x + k % 3 - 1] == instance[i])
        })
        .collect()
}

/// Compares `cycles` (a `--preview-surface` render folder) and `mitsuba` (a render-mitsuba
/// folder) class by class, and Mitsuba's depth, against the ground truth in `gt` (its
/// `objects.json` and `camera_0/`), all of one size. Sky pixels (no surface) are class `sky`.
pub fn compare(gt: &Path, cycles: &Path, mitsuba: &Path) -> Result<Comparison, String> {
    let camera = gt.join("camera_0");
    let segmentation = first_frame(&camera, "segmentation")?;
    let semantic = channel(&segmentation, "semantic")?;
    let instance = channel(&segmentation, "instance")?;
    let depth = channel(&first_frame(&camera, "depth")?, "Z")?;
    let classes = json(&gt.join("objects.json"))?["classes"].clone();
    let name_of: BTreeMap<u64, String> = classes
        .as_object()
        .ok_or("objects.json: no classes")?
        .iter()
        .filter_map(|(name, id)| id.as_f64().map(|id| ((id as f32).to_bits() as u64, name.clone())))
        .collect();
    // Radiance: each image over its own film exposure.
    let radiance = |dir: &Path, file: &str, prefix: &str| -> Result<Vec<Vec<f64>>, String> {
        let film = json(&dir.join("render.json"))?["exposure"]["film_exposure"].as_f64().unwrap_or(1.0);
        ["R", "G", "B"]
            .iter()
            .map(|c| Ok(channel(&dir.join(file), &format!("{prefix}{c}"))?.into_iter().map(|v| v / film).collect()))
            .collect()
    };
    let cyc = radiance(cycles, "passes.exr", "ViewLayer.Combined.")?;
    let mts = radiance(mitsuba, "image.exr", "")?;
    let n = depth.len();
    if cyc[0].len() != n || mts[0].len() != n {
        return Err(format!(
            "sizes differ: ground truth {n} pixels, Cycles {}, Mitsuba {} (render both at the ground truth's size)",
            cyc[0].len(),
            mts[0].len()
        ));
    }
    let mut sums: BTreeMap<String, ([f64; 3], [f64; 3], usize)> = BTreeMap::new();
    for i in 0..n {
        let class = if !depth[i].is_finite() {
            "sky".to_owned()
        } else {
            let Some(name) = name_of.get(&((semantic[i] as f32).to_bits() as u64)) else { continue };
            name.clone()
        };
        let e = sums.entry(class).or_default();
        for c in 0..3 {
            e.0[c] += cyc[c][i];
            e.1[c] += mts[c][i];
        }
        e.2 += 1;
    }
    let classes = sums
        .into_iter()
        .map(|(class, (a, b, k))| ClassRow {
            class,
            pixels: k,
            cycles: a.map(|v| v / k as f64),
            mitsuba: b.map(|v| v / k as f64),
        })
        .collect();
    let mitsuba_z = channel(&mitsuba.join("depth.exr"), "Z")?;
    let (w, h) = size_of(gt, n)?;
    let inside = interior(&instance, w, h);
    let mut rel: Vec<f64> = (0..n)
        .filter(|&i| inside[i] && depth[i].is_finite() && mitsuba_z[i].is_finite())
        .map(|i| (mitsuba_z[i] - depth[i]).abs() / depth[i])
        .collect();
    rel.sort_by(f64::total_cmp);
    let depth_median = rel.get(rel.len() / 2).copied().unwrap_or(f64::NAN);
    Ok(Comparison { classes, depth_median, depth_pixels: rel.len() })
}

/// The ground truth's image size (its depth file's header).
fn size_of(gt: &Path, n: usize) -> Result<(usize, usize), String> {
    let path = first_frame(&gt.join("camera_0"), "depth")?;
    let parts = strata_usd::read_image(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let part = parts.first().ok_or_else(|| format!("{}: empty", path.display()))?;
    if part.width == 0 || !n.is_multiple_of(part.width) {
        return Err(format!("{}: width {} does not divide {n} pixels", path.display(), part.width));
    }
    Ok((part.width, n / part.width))
}

/// Renders the scene folder `dir` with both renderers, computes its ground truth at the same
/// size into a scratch folder, and writes the two tables.
pub fn run(
    dir: &Path,
    options: &MitsubaBenchOptions,
    log: &mut dyn FnMut(&str),
) -> Result<(Vec<Timing>, Comparison), String> {
    let stage = dir.join("scene.usda");
    let (w, h) = options.resolution;
    let scratch = tempfile::tempdir().map_err(|e| e.to_string())?;
    let gt_dir = scratch.path().join("gt");
    let gt_options = strata_gt::GtOptions {
        resolution: Some((w as usize, h as usize)),
        ..strata_gt::GtOptions::from(&strata_gt::GtParams::default())
    };
    strata_gt::run(&stage, &gt_dir, &gt_options).map_err(|e| e.to_string())?;
    log(&format!("gt        {w}x{h} in {}", gt_dir.display()));

    let cycles = RenderOptions {
        samples: Some(options.samples),
        resolution: Some((w, h)),
        device: Device::Cpu,
        seed: 0,
        adaptive_threshold: Some(0.0),
        denoise: false,
        frames: None,
        preview_surface: true,
        fallback_materials: Vec::new(),
        camera_images: false,
    };
    let started = Instant::now();
    let report = strata_render::render(dir, &cycles).map_err(|e| e.to_string())?;
    let cycles_timing = timing("cycles", started, &report);
    log(&format!(
        "cycles    {:.1} s, peak {} MB",
        cycles_timing.wall_seconds,
        cycles_timing.peak_memory_bytes / 1_000_000
    ));

    let mitsuba = MitsubaOptions {
        samples: options.samples,
        resolution: Some((w, h)),
        seed: 0,
        frame: None,
        variant: MitsubaVariant::Cpu,
    };
    let started = Instant::now();
    let (report, untranslated) =
        strata_render::render_mitsuba(&stage, &dir.join(MITSUBA_DIR), &mitsuba).map_err(|e| e.to_string())?;
    let mitsuba_timing = timing("mitsuba", started, &report);
    log(&format!(
        "mitsuba   {:.1} s, peak {} MB ({})",
        mitsuba_timing.wall_seconds,
        mitsuba_timing.peak_memory_bytes / 1_000_000,
        report["variant"].as_str().unwrap_or("?")
    ));
    if let Some(line) = untranslated {
        log(&line);
    }
    let comparison = compare(&gt_dir, &dir.join("render-preview-surface"), &dir.join(MITSUBA_DIR))?;
    let timings = vec![cycles_timing, mitsuba_timing];
    write_tables(dir, options, &timings, &comparison, report["variant"].as_str().unwrap_or("?"))?;
    Ok((timings, comparison))
}

fn timing(renderer: &'static str, started: Instant, report: &serde_json::Value) -> Timing {
    Timing {
        renderer,
        wall_seconds: started.elapsed().as_secs_f64(),
        render_seconds: report["render_seconds"].as_f64().unwrap_or(f64::NAN),
        peak_memory_bytes: report["peak_memory_bytes"].as_u64().unwrap_or(0),
    }
}

fn write_tables(
    dir: &Path,
    options: &MitsubaBenchOptions,
    timings: &[Timing],
    comparison: &Comparison,
    variant: &str,
) -> Result<(), String> {
    let scene = dir.file_name().map_or("scene".into(), |n| n.to_string_lossy().into_owned());
    let (w, h) = options.resolution;
    let mut csv = String::from("scene,renderer,resolution,samples,wall_seconds,render_seconds,peak_memory_mb\n");
    for t in timings {
        let name =
            if t.renderer == "mitsuba" { format!("mitsuba ({variant})") } else { "cycles (preview-surface)".into() };
        let _ = writeln!(
            csv,
            "{scene},{name},{w}x{h},{},{:.1},{:.1},{:.0}",
            options.samples,
            t.wall_seconds,
            t.render_seconds,
            t.peak_memory_bytes as f64 / 1e6
        );
    }
    write_atomic(&options.csv, csv.as_bytes())?;
    let mut classes = String::from(
        "scene,class,pixels,cycles_r,cycles_g,cycles_b,mitsuba_r,mitsuba_g,mitsuba_b,relative_difference\n",
    );
    for c in &comparison.classes {
        let _ = writeln!(
            classes,
            "{scene},{},{},{:.5},{:.5},{:.5},{:.5},{:.5},{:.5},{:.4}",
            c.class,
            c.pixels,
            c.cycles[0],
            c.cycles[1],
            c.cycles[2],
            c.mitsuba[0],
            c.mitsuba[1],
            c.mitsuba[2],
            c.relative_difference()
        );
    }
    let _ = writeln!(
        classes,
        "{scene},depth (median relative),{},,,,,,,{:.3e}",
        comparison.depth_pixels, comparison.depth_median
    );
    write_atomic(&classes_csv(&options.csv), classes.as_bytes())
}

/// `<stem>_classes.csv` beside the timing table.
pub fn classes_csv(csv: &Path) -> PathBuf {
    let stem = csv.file_stem().map_or("mitsuba".into(), |s| s.to_string_lossy().into_owned());
    csv.with_file_name(format!("{stem}_classes.csv"))
}
