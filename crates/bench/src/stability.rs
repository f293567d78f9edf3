//! Stability at scale: many seeds round-robin over the biomes through the batch pool (each
//! scene its own process, with a timeout), every failure with the command that reproduces it,
//! and the distribution of scene times per biome.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use plotters::prelude::*;
use strata_batch::{Pairing, Plan, Status, SummaryScene, percentile};

pub struct StabilityOptions {
    pub seeds: u64,
    pub resolution: (u32, u32),
    pub jobs: usize,
    pub gt: bool,
    pub timeout_seconds: f64,
    pub out_dir: PathBuf,
    pub scenes_dir: PathBuf,
}

/// One biome's scene times (the whole `strata generate` process, seconds).
pub struct BiomeTimes {
    pub biome: String,
    pub scenes: usize,
    pub failures: usize,
    /// p50, p90, p99, max.
    pub percentiles: [f64; 4],
    pub times: Vec<f64>,
}

pub struct StabilityBench {
    pub scenes: Vec<SummaryScene>,
    /// Per biome, then "all".
    pub biomes: Vec<BiomeTimes>,
    pub csv: PathBuf,
    pub biomes_csv: PathBuf,
    pub chart: PathBuf,
    pub batch_json: PathBuf,
}

impl StabilityBench {
    pub fn failures(&self) -> impl Iterator<Item = &SummaryScene> {
        self.scenes.iter().filter(|s| s.result.status != Status::Done)
    }
}

pub fn run(
    exe: &Path,
    biomes: &[String],
    options: &StabilityOptions,
    on_line: &(dyn Fn(&str) + Sync),
) -> Result<StabilityBench, String> {
    let mut plan = Plan::new(&options.scenes_dir, (1, options.seeds), biomes, Pairing::RoundRobin)?;
    let (w, h) = options.resolution;
    plan.generate_args = vec!["--resolution".into(), format!("{w}x{h}"), "--no-render".into()];
    if !options.gt {
        plan.generate_args.push("--no-gt".into());
    }
    // A failure is what is measured: no second chance.
    (plan.retries, plan.timeout_seconds) = (0, options.timeout_seconds);
    plan.save()?;
    let results = strata_batch::run_local(exe, &plan, options.jobs, &|_, r| on_line(&strata_batch::progress_line(r)));
    let summary = strata_batch::summarise(&plan, &results)?;

    let mut by_biome: BTreeMap<&str, Vec<&SummaryScene>> = BTreeMap::new();
    for s in &summary.scenes {
        by_biome.entry(&s.result.biome).or_default().push(s);
    }
    let times_of = |name: &str, scenes: &[&SummaryScene]| {
        let mut times: Vec<f64> =
            scenes.iter().filter(|s| s.result.status == Status::Done).map(|s| s.result.wall_seconds).collect();
        let percentiles = [0.5, 0.9, 0.99, 1.0].map(|q| percentile(&mut times, q));
        let failures = scenes.iter().filter(|s| s.result.status != Status::Done).count();
        BiomeTimes { biome: name.to_owned(), scenes: scenes.len(), failures, percentiles, times }
    };
    let mut rows: Vec<BiomeTimes> =
        biomes.iter().filter_map(|b| by_biome.get(b.as_str()).map(|scenes| times_of(b, scenes))).collect();
    rows.push(times_of("all", &summary.scenes.iter().collect::<Vec<_>>()));

    std::fs::create_dir_all(&options.out_dir).map_err(|e| format!("{}: {e}", options.out_dir.display()))?;
    let csv = options.out_dir.join("stability.csv");
    crate::write_atomic(&csv, scenes_csv(&summary.scenes).as_bytes())?;
    let biomes_csv = options.out_dir.join("stability_biomes.csv");
    let mut text = String::from("biome,scenes,failures,p50_s,p90_s,p99_s,max_s\n");
    for r in &rows {
        let [p50, p90, p99, max] = r.percentiles;
        text += &format!("{},{},{},{p50:.3},{p90:.3},{p99:.3},{max:.3}\n", r.biome, r.scenes, r.failures);
    }
    crate::write_atomic(&biomes_csv, text.as_bytes())?;
    let chart = options.out_dir.join("stability.png");
    draw(&chart, &rows, options)?;
    let batch_json = plan.out.join(strata_batch::SUMMARY_FILE);
    Ok(StabilityBench { scenes: summary.scenes, biomes: rows, csv, biomes_csv, chart, batch_json })
}

const STAGES: [&str; 8] = ["camera", "terrain", "scatter", "creatures", "fluids", "weather", "lights", "gt"];

fn scenes_csv(scenes: &[SummaryScene]) -> String {
    let mut text = format!(
        "biome,seed,status,exit_code,signal,wall_s,{},error,command\n",
        STAGES.map(|s| format!("{s}_s")).join(",")
    );
    for s in scenes {
        let r = &s.result;
        let stages: Vec<String> =
            STAGES.iter().map(|k| s.stage_seconds.get(*k).map_or(String::new(), |v| format!("{v:.3}"))).collect();
        let opt = |v: Option<i32>| v.map_or(String::new(), |v| v.to_string());
        text += &format!(
            "{},{},{},{},{},{:.3},{},{},{}\n",
            r.biome,
            r.seed,
            r.status.word(),
            opt(r.exit_code),
            opt(r.signal),
            r.wall_seconds,
            stages.join(","),
            csv_field(r.error.as_deref().unwrap_or("")),
            csv_field(&r.command)
        );
    }
    text
}

fn csv_field(text: &str) -> String {
    if text.contains([',', '"', '\n']) { format!("\"{}\"", text.replace('"', "\"\"")) } else { text.to_owned() }
}

/// Per biome: every scene's time as a dot, its p50, p90 and p99 as ticks, from zero.
fn draw(path: &Path, rows: &[BiomeTimes], options: &StabilityOptions) -> Result<(), String> {
    crate::chart::register_font();
    let err = |e: &dyn std::fmt::Display| format!("chart {}: {e}", path.display());
    let hi = rows.iter().flat_map(|r| r.times.iter().copied()).fold(0.0, f64::max).max(1.0) * 1.1;
    let root = BitMapBackend::new(path, (1500, 640)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let (w, h) = options.resolution;
    let failures: usize = rows.last().map_or(0, |r| r.failures);
    let title = format!("{} seeds at {w}x{h}, no render: scene time per biome ({failures} failures)", options.seeds);
    let n = rows.len();
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 24))
        .margin(14)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(-0.5..(n as f64 - 0.5), 0.0..hi)
        .map_err(|e| err(&e))?;
    let names: Vec<String> = rows.iter().map(|r| r.biome.clone()).collect();
    chart
        .configure_mesh()
        .x_labels(n)
        .x_label_formatter(&|x| {
            let k = x.round();
            if (x - k).abs() < 1e-6 && k >= 0.0 {
                names.get(k as usize).cloned().unwrap_or_default()
            } else {
                String::new()
            }
        })
        .x_label_style(("sans-serif", 12))
        .y_desc("seconds per scene (strata generate, whole process)")
        .disable_x_mesh()
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(|e| err(&e))?;
    let dot = RGBColor(31, 119, 180).mix(0.35).filled();
    let marks = [(RGBColor(44, 160, 44), "p50"), (RGBColor(255, 127, 14), "p90"), (RGBColor(214, 39, 40), "p99")];
    for (k, r) in rows.iter().enumerate() {
        // Spread the dots sideways by rank, so that equal times do not hide each other.
        let count = r.times.len().max(1) as f64;
        chart
            .draw_series(
                r.times
                    .iter()
                    .enumerate()
                    .map(|(i, &t)| Circle::new((k as f64 - 0.3 + 0.6 * i as f64 / count, t), 3, dot)),
            )
            .map_err(|e| err(&e))?;
    }
    for (m, (colour, label)) in marks.iter().enumerate() {
        let ticks: Vec<(usize, f64)> = rows
            .iter()
            .enumerate()
            .map(|(k, r)| (k, r.percentiles[m]))
            .filter(|(_, t)| t.is_finite() && *t > 0.0)
            .collect();
        let colour = *colour;
        chart
            .draw_series(ticks.iter().map(|&(k, t)| {
                PathElement::new(vec![(k as f64 - 0.4, t), (k as f64 + 0.4, t)], colour.stroke_width(3))
            }))
            .map_err(|e| err(&e))?
            .label(*label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(3)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .position(SeriesLabelPosition::UpperLeft)
        .draw()
        .map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))
}
