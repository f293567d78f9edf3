//! `manifest.json`: what each stage read (input digest), what it wrote (output digest), how
//! long it took and how much memory it needed.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Manifest {
    pub seed: u64,
    pub biome: String,
    /// This run: wall time of all stages, and the largest per-stage peak among those that ran.
    #[serde(default)]
    pub wall_seconds: f64,
    #[serde(default)]
    pub peak_memory_bytes: Option<u64>,
    /// Keyed by stage name; BTreeMap so the file's order never depends on hashing.
    pub stages: BTreeMap<String, StageRecord>,
    /// The steps after the stages (render, ground truth): what each reported, or why it was
    /// skipped. Regenerating the stages clears them, since they described the old layers.
    #[serde(default)]
    pub steps: BTreeMap<String, serde_json::Value>,
    /// Set once every step a `strata generate` was asked for has finished: the options it ran
    /// with (what decides the scene's content), so that a batch can skip a finished scene of
    /// the same request. Any new run clears it first.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub done: Option<Vec<String>>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StageStatus {
    Ran,
    Skipped,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct StageRecord {
    pub status: StageStatus,
    pub input_digest: String,
    pub output_digest: String,
    /// Files written, relative to the scene folder, with their digests.
    pub outputs: BTreeMap<String, String>,
    /// Of the run that produced the outputs (kept when a later run skips the stage).
    pub wall_seconds: f64,
    pub peak_memory_bytes: Option<u64>,
    pub report: BTreeMap<String, serde_json::Value>,
}

impl Manifest {
    /// The manifest of an earlier run, or an empty one when there is none or it is unreadable
    /// (then every stage simply runs again).
    pub fn load_or_default(path: &Path) -> Manifest {
        std::fs::read_to_string(path).ok().and_then(|t| serde_json::from_str(&t).ok()).unwrap_or_default()
    }

    /// Records one step's report in the manifest of the scene at `dir`.
    pub fn record_step(dir: &Path, step: &str, report: serde_json::Value) -> std::io::Result<()> {
        let path = dir.join("manifest.json");
        let mut manifest = Manifest::load_or_default(&path);
        manifest.steps.insert(step.to_owned(), report);
        manifest.save(&path)
    }

    /// Marks the scene at `dir` finished for `request` (see [`Manifest::done`]).
    pub fn mark_done(dir: &Path, request: Vec<String>) -> std::io::Result<()> {
        let path = dir.join("manifest.json");
        let mut manifest = Manifest::load_or_default(&path);
        manifest.done = Some(request);
        manifest.save(&path)
    }

    pub fn save(&self, path: &Path) -> std::io::Result<()> {
        let text = serde_json::to_string_pretty(self).expect("manifest serialises") + "\n";
        let tmp = path.with_file_name(".manifest.tmp.json");
        std::fs::write(&tmp, text)?;
        std::fs::rename(&tmp, path)
    }
}
