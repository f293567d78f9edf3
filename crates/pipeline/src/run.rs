//! Running the stages in order, skipping those whose inputs are unchanged.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use strata_core::{Digest, Seed, memory};

use crate::manifest::{Manifest, StageRecord, StageStatus};
use crate::stack::contract;
use crate::stage::{DynStage, StageContext, StageError};

/// The seed a stage draws from: the scene seed's child by the stage's name, so adding a
/// stage never reshuffles the others.
pub fn stage_seed(scene_seed: Seed, stage: &str) -> Seed {
    scene_seed.child(stage)
}

pub struct SceneSpec {
    pub dir: PathBuf,
    pub seed: Seed,
    pub biome: String,
    pub fps: f64,
    /// The scene's first and last frame (time codes), `(1, 1)` for a still image.
    pub frames: (i64, i64),
}

/// The longest frame range a scene may have (an hour at 24 fps): more is a typo, not a video.
pub const MAX_FRAMES: i64 = 86_400;

/// Checks a frame range: first <= last, neither negative, at most [`MAX_FRAMES`] long.
pub fn check_frames((first, last): (i64, i64)) -> Result<(), String> {
    if first < 0 || last < 0 {
        return Err(format!("frames {first}:{last}: frames cannot be negative"));
    }
    if first > last {
        return Err(format!("frames {first}:{last}: the first frame is after the last"));
    }
    if last - first + 1 > MAX_FRAMES {
        return Err(format!("frames {first}:{last}: {} frames, at most {MAX_FRAMES}", last - first + 1));
    }
    Ok(())
}

#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Run just this stage, even if its inputs are unchanged.
    pub only: Option<String>,
    /// Run this stage and every later one, even if their inputs are unchanged.
    pub from: Option<String>,
}

#[derive(Debug, thiserror::Error)]
pub enum GenerateError {
    #[error("{0}")]
    Setup(String),
    #[error(transparent)]
    Stage(#[from] StageError),
}

/// Runs `stages` (in the contract's run order) into `scene.dir`, reporting each stage's record
/// as it finishes, and writes `scene.usda` and `manifest.json`.
pub fn generate(
    scene: &SceneSpec,
    stages: &[&dyn DynStage],
    options: &RunOptions,
    mut on_stage: impl FnMut(&str, &StageRecord),
) -> Result<Manifest, GenerateError> {
    let contract = contract();
    let order: Vec<&str> = contract.run_order().map(|l| l.name.as_str()).collect();
    let names: Vec<&str> = stages.iter().map(|s| s.name()).collect();
    assert_eq!(names, order, "stages must match layers/stack.toml");
    let position = |flag: &str, name: &Option<String>| -> Result<Option<usize>, GenerateError> {
        name.as_ref()
            .map(|n| {
                names.iter().position(|s| s == n).ok_or_else(|| {
                    GenerateError::Setup(format!("--{flag} {n}: unknown stage (one of {})", names.join(", ")))
                })
            })
            .transpose()
    };
    check_frames(scene.frames).map_err(GenerateError::Setup)?;
    let only = position("only", &options.only)?;
    let from = position("from", &options.from)?;

    // The Python side must be usable before anything is written.
    strata_usd::environment_ready().map_err(|e| GenerateError::Setup(e.to_string()))?;
    let dir = &scene.dir;
    std::fs::create_dir_all(dir.join("layers"))
        .map_err(|e| GenerateError::Setup(format!("cannot create output folder {}: {e}", dir.display())))?;
    let probe = dir.join(".strata-write-test");
    std::fs::write(&probe, b"")
        .and_then(|_| std::fs::remove_file(&probe))
        .map_err(|e| GenerateError::Setup(format!("cannot write to output folder {}: {e}", dir.display())))?;

    let user_layer = dir.join(&contract.user_layer().file);
    if !user_layer.exists() {
        let documentation = "Your overrides: the strongest layer; Strata never rewrites it.";
        strata_usd::write_empty_layer(&user_layer, documentation).map_err(|e| GenerateError::Setup(e.to_string()))?;
    }
    // The user's layer is the one edited by hand; the stages compose it, so a broken one
    // stops the run before anything is written rather than being skipped in silence.
    strata_usd::check_layers(std::slice::from_ref(&user_layer)).map_err(|e| GenerateError::Setup(e.to_string()))?;

    let manifest_path = dir.join("manifest.json");
    let mut previous = Manifest::load_or_default(&manifest_path);
    let save = |manifest: &Manifest| {
        manifest
            .save(&manifest_path)
            .map_err(|e| GenerateError::Setup(format!("cannot write {}: {e}", manifest_path.display())))
    };
    // The scene stops being finished before any layer of this run replaces one of the last.
    if previous.done.take().is_some() {
        save(&previous)?;
    }
    let started = Instant::now();
    let mut manifest = Manifest {
        seed: scene.seed.0,
        biome: scene.biome.clone(),
        wall_seconds: 0.0,
        peak_memory_bytes: None,
        stages: BTreeMap::new(),
        steps: BTreeMap::new(),
        done: None,
    };
    let mut below = vec![user_layer];
    for (index, stage) in stages.iter().enumerate() {
        let name = stage.name();
        let layer = dir.join(&contract.layer(name).expect("checked above").file);
        let selected = only.is_none_or(|o| o == index) && from.is_none_or(|f| index >= f);
        let forced = only.is_some() || from.is_some();
        let earlier = previous.stages.get(name).filter(|r| outputs_intact(dir, r));

        let record = if !selected {
            let record = earlier.cloned().ok_or_else(|| {
                GenerateError::Setup(format!(
                    "stage {name} has no intact output in {} yet: run generate without --only/--from first",
                    dir.display()
                ))
            })?;
            StageRecord { status: StageStatus::Skipped, ..record }
        } else {
            let mut ctx = StageContext {
                stage: name,
                scene_dir: dir.clone(),
                scene_seed: scene.seed,
                seed: stage_seed(scene.seed, name),
                fps: scene.fps,
                frames: scene.frames,
                below: below.clone(),
                layer: layer.clone(),
                outputs: Vec::new(),
            };
            let (input_digest, run) = stage.prepare(&ctx)?;
            match earlier.filter(|r| !forced && r.input_digest == input_digest.to_hex()) {
                Some(unchanged) => StageRecord { status: StageStatus::Skipped, ..unchanged.clone() },
                None => {
                    memory::reset_peak();
                    let started = Instant::now();
                    let spinner = strata_core::progress::Progress::spinner(name);
                    let report = run(&mut ctx);
                    spinner.finish();
                    let report = report?;
                    let wall_seconds = started.elapsed().as_secs_f64();
                    let outputs = digest_outputs(dir, &ctx.outputs).map_err(|e| ctx.error(e))?;
                    if let Some(old) = previous.stages.get(name) {
                        remove_stale(dir, old, &outputs);
                    }
                    let output_digest =
                        Digest::of_parts(outputs.iter().map(|(f, d)| (f.as_str(), d.as_bytes()))).to_hex();
                    StageRecord {
                        status: StageStatus::Ran,
                        input_digest: input_digest.to_hex(),
                        output_digest,
                        outputs,
                        wall_seconds,
                        peak_memory_bytes: memory::peak_bytes(),
                        report: report.0,
                    }
                }
            }
        };
        if record.status == StageStatus::Ran {
            manifest.peak_memory_bytes = manifest.peak_memory_bytes.max(record.peak_memory_bytes);
        }
        on_stage(name, &record);
        manifest.stages.insert(name.to_owned(), record);
        // Saved after each stage, so a run killed later resumes from the next stage; the
        // stages not reached yet keep their earlier records (and are re-checked) on resume.
        let mut partial = manifest.clone();
        for (later, record) in &previous.stages {
            partial.stages.entry(later.clone()).or_insert_with(|| record.clone());
        }
        save(&partial)?;
        // Later stages see this layer as the strongest of those below them (after the user's).
        below.insert(1, layer);
    }

    // A stage that ran changed what the camera sees: its stored exposure no longer holds.
    let ran = manifest.stages.values().any(|r| r.status == StageStatus::Ran);
    if ran || !crate::exposure::layer_path(dir).exists() {
        crate::exposure::reset(dir).map_err(|e| GenerateError::Setup(e.to_string()))?;
    }
    let sublayers: Vec<String> = contract.layers.iter().map(|l| l.file.clone()).collect();
    strata_usd::write_root(
        &dir.join(&contract.root),
        &sublayers,
        scene.fps,
        (scene.frames.0 as f64, scene.frames.1 as f64),
        Some(&contract.render_settings),
    )
    .map_err(|e| GenerateError::Setup(e.to_string()))?;
    manifest.wall_seconds = started.elapsed().as_secs_f64();
    save(&manifest)?;
    Ok(manifest)
}

/// Whether every file a record lists is still there with the digest it had.
fn outputs_intact(dir: &Path, record: &StageRecord) -> bool {
    record.outputs.iter().all(|(file, digest)| Digest::of_file(&dir.join(file)).is_ok_and(|d| d.to_hex() == *digest))
}

fn digest_outputs(dir: &Path, files: &[PathBuf]) -> std::io::Result<BTreeMap<String, String>> {
    files
        .iter()
        .map(|f| {
            let relative = f.strip_prefix(dir).unwrap_or(f).display().to_string();
            Ok((relative, Digest::of_file(f)?.to_hex()))
        })
        .collect()
}

/// Files an earlier run of the stage wrote that this run did not (a prototype no longer used).
fn remove_stale(dir: &Path, old: &StageRecord, current: &BTreeMap<String, String>) {
    for file in old.outputs.keys().filter(|f| !current.contains_key(*f)) {
        let _ = std::fs::remove_file(dir.join(file));
    }
}
