//! `strata bench plants`: every scatter generator's cost per asset at each level of detail,
//! the figure to hold against Infinigen's minutes of plant assets per scene. Each asset is
//! generated on one thread (as the scatter stage does, one asset per worker), several seeds
//! each; the median, least and most time and the median triangle count are reported.

use std::path::{Path, PathBuf};
use std::time::Instant;

use strata_core::Seed;
use strata_plants::Detail;

use crate::chart::{Chart, Series};

pub struct PlantRow {
    pub generator: String,
    pub class: String,
    pub detail: Detail,
    pub median_ms: f64,
    pub min_ms: f64,
    pub max_ms: f64,
    pub triangles: usize,
}

pub struct PlantBench {
    pub rows: Vec<PlantRow>,
    pub csv: PathBuf,
    pub chart: PathBuf,
}

/// Times every generator over `seeds` seeds; writes `plants.csv` and `plants.png` in `out`.
pub fn run(out: &Path, seeds: u32, log: &mut dyn FnMut(&str)) -> Result<PlantBench, String> {
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let mut rows = Vec::new();
    for g in strata_placement::catalogue() {
        for detail in Detail::ALL {
            let mut times = Vec::new();
            let mut triangles = Vec::new();
            for s in 0..seeds.max(1) {
                let start = Instant::now();
                let plant = g.generate(Seed(u64::from(s)), detail);
                times.push(start.elapsed().as_secs_f64() * 1e3);
                triangles.push(plant.triangle_count());
            }
            times.sort_by(f64::total_cmp);
            triangles.sort_unstable();
            let row = PlantRow {
                generator: g.name().to_owned(),
                class: g.class().to_owned(),
                detail,
                median_ms: times[times.len() / 2],
                min_ms: times[0],
                max_ms: times[times.len() - 1],
                triangles: triangles[triangles.len() / 2],
            };
            log(&format!(
                "{:<22} {:<5} {:>9.2} ms median ({:.2} .. {:.2}) {:>9} triangles",
                row.generator,
                detail.name(),
                row.median_ms,
                row.min_ms,
                row.max_ms,
                row.triangles
            ));
            rows.push(row);
        }
    }
    let csv = out.join("plants.csv");
    let mut text = String::from("generator,class,detail,median_ms,min_ms,max_ms,triangles\n");
    for r in &rows {
        text += &format!(
            "{},{},{},{:.3},{:.3},{:.3},{}\n",
            r.generator,
            r.class,
            r.detail.name(),
            r.median_ms,
            r.min_ms,
            r.max_ms,
            r.triangles
        );
    }
    std::fs::write(&csv, text).map_err(|e| format!("{}: {e}", csv.display()))?;
    let chart = out.join("plants.png");
    draw(&rows, &chart)?;
    Ok(PlantBench { rows, csv, chart })
}

/// One series per class and detail: its generators by triangle count.
fn draw(rows: &[PlantRow], path: &Path) -> Result<(), String> {
    let mut series: Vec<Series> = Vec::new();
    for r in rows {
        let style = if r.detail == Detail::Near { "near" } else { "far" };
        let label = format!("{} ({style})", r.class);
        let point = (r.triangles.max(1) as f64, [r.median_ms, r.triangles as f64 / r.median_ms.max(1e-6), r.max_ms]);
        match series.iter_mut().find(|s| s.label == label) {
            Some(s) => s.points.push(point),
            None => series.push(Series { label, group: r.class.clone(), style, points: vec![point] }),
        }
    }
    for s in &mut series {
        s.points.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    Chart {
        title: "Plant and boulder generators: cost per asset (one thread)",
        x_label: "triangles per asset",
        panels: ["median time per asset, ms", "triangles per ms", "slowest seed, ms"],
        series,
    }
    .draw(path)
}
