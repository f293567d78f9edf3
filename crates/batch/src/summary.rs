//! `DIR/batch.json` and the printed table: each scene's outcome and stage times, the time per
//! stage over the scenes (median, p95), the failures grouped by reason.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use strata_pipeline::Manifest;

use crate::plan::Plan;
use crate::task::{Status, TaskResult};

pub const SUMMARY_FILE: &str = "batch.json";

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SummaryScene {
    #[serde(flatten)]
    pub result: TaskResult,
    /// Seconds per stage from the scene's manifest, and per step (render, gt) it reported.
    pub stage_seconds: BTreeMap<String, f64>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Summary {
    pub scenes: Vec<SummaryScene>,
    pub done: usize,
    pub failed: usize,
    /// Per stage: [median, p95] seconds over the scenes that have it.
    pub stage_percentiles: BTreeMap<String, [f64; 2]>,
    /// "status: error line" -> scenes.
    pub failures_by_reason: BTreeMap<String, Vec<String>>,
}

/// Builds the summary from the results and the scenes' manifests and writes `DIR/batch.json`.
pub fn summarise(plan: &Plan, results: &[TaskResult]) -> Result<Summary, String> {
    let scenes: Vec<SummaryScene> = results
        .iter()
        .enumerate()
        .map(|(index, r)| SummaryScene { result: r.clone(), stage_seconds: stage_seconds(plan, index) })
        .collect();
    let mut per_stage: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    let mut failures_by_reason: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for s in &scenes {
        for (stage, seconds) in &s.stage_seconds {
            per_stage.entry(stage.clone()).or_default().push(*seconds);
        }
        if s.result.status != Status::Done {
            let reason = format!("{}: {}", s.result.status.word(), s.result.error.as_deref().unwrap_or("?"));
            failures_by_reason.entry(reason).or_default().push(s.result.scene.clone());
        }
    }
    let stage_percentiles = per_stage
        .into_iter()
        .map(|(k, mut v)| ([percentile(&mut v, 0.5), percentile(&mut v, 0.95)], k))
        .map(|(p, k)| (k, p))
        .collect();
    let done = scenes.iter().filter(|s| s.result.status == Status::Done).count();
    let summary = Summary { failed: scenes.len() - done, done, scenes, stage_percentiles, failures_by_reason };
    let path = plan.out.join(SUMMARY_FILE);
    let text = serde_json::to_string_pretty(&summary).expect("summary serialises") + "\n";
    strata_imagefiles::write_file(&path, text.as_bytes()).map_err(|e| e.to_string())?;
    Ok(summary)
}

impl Summary {
    /// The printed table: time per stage, then failures by reason.
    pub fn table(&self) -> String {
        let mut out = format!("{:<10} {:>7} {:>10} {:>10}\n", "stage", "scenes", "median s", "p95 s");
        let order =
            ["camera", "terrain", "scatter", "creatures", "fluids", "weather", "lights", "render", "gt", "total"];
        let mut names: Vec<&String> = self.stage_percentiles.keys().collect();
        names.sort_by_key(|n| order.iter().position(|o| o == n).unwrap_or(order.len()));
        for name in names {
            let [median, p95] = self.stage_percentiles[name];
            let count = self.scenes.iter().filter(|s| s.stage_seconds.contains_key(name)).count();
            out += &format!("{name:<10} {count:>7} {median:>10.2} {p95:>10.2}\n");
        }
        out += &format!("{} scene(s) done, {} failed\n", self.done, self.failed);
        for (reason, scenes) in &self.failures_by_reason {
            out += &format!("  {:>3} x {reason}  ({})\n", scenes.len(), scenes.join(", "));
        }
        out
    }
}

/// Nearest-rank percentile (`q` in 0..=1) of the values; NaN when there are none.
pub fn percentile(values: &mut [f64], q: f64) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    values.sort_by(f64::total_cmp);
    let rank = (q * values.len() as f64).ceil() as usize;
    values[rank.clamp(1, values.len()) - 1]
}

/// One progress line for a finished scene.
pub fn line(r: &TaskResult) -> String {
    let what = match (r.status, r.skipped) {
        (Status::Done, true) => "done (earlier)".to_string(),
        (Status::Done, false) => format!("done in {:.1} s", r.wall_seconds),
        (s, _) => format!(
            "{} after {:.1} s (exit {}, attempt {}): {}",
            s.word(),
            r.wall_seconds,
            r.exit_code.map_or_else(|| r.signal.map_or("?".into(), |s| format!("signal {s}")), |c| c.to_string()),
            r.attempts,
            r.error.as_deref().unwrap_or("?")
        ),
    };
    format!("{:<24} {what}", r.scene)
}

/// The manifest's time per stage, the render's and ground truth's reported times, and their
/// sum as `total`.
fn stage_seconds(plan: &Plan, index: usize) -> BTreeMap<String, f64> {
    let manifest = Manifest::load_or_default(&plan.scene_dir(index).join("manifest.json"));
    let mut times: BTreeMap<String, f64> =
        manifest.stages.iter().map(|(name, record)| (name.clone(), record.wall_seconds)).collect();
    let step_keys = [
        ("render", &["import_seconds", "setup_seconds", "render_seconds"][..]),
        ("gt", &["load_seconds", "compute_seconds", "write_seconds"][..]),
    ];
    for (step, keys) in step_keys {
        let report = manifest.steps.get(step).and_then(|s| s.get("report"));
        if let Some(report) = report {
            let sum: f64 = keys.iter().filter_map(|k| report.get(*k).and_then(|v| v.as_f64())).sum();
            times.insert(step.to_owned(), sum);
        }
    }
    if !times.is_empty() {
        times.insert("total".to_owned(), times.values().sum());
    }
    times
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank_percentiles() {
        let mut v = vec![5.0, 1.0, 4.0, 2.0, 3.0];
        assert_eq!(percentile(&mut v, 0.5), 3.0);
        assert_eq!(percentile(&mut v, 0.95), 5.0);
        assert_eq!(percentile(&mut v, 0.0), 1.0);
        assert!(percentile(&mut [], 0.5).is_nan());
    }
}
