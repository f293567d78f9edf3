//! The Stage trait and what a stage sees while it runs.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Serialize;
use strata_core::Seed;
use strata_usd::{ComposedStage, LayerWriter, StageCamera};

/// One step of the pipeline. A stage first gathers everything it reads (its preset section,
/// values from the composed stage below it); the digest of that decides whether it runs.
pub trait Stage {
    /// Everything the output depends on, besides the seed and the stage's version.
    type Inputs: Serialize;

    /// The stage's name, equal to its layer's name in `layers/stack.toml`.
    fn name(&self) -> &'static str;

    /// Bumped whenever the same inputs would give different layers.
    fn version(&self) -> u32;

    fn gather(&self, ctx: &StageContext) -> Result<Self::Inputs, StageError>;

    fn run(&self, inputs: Self::Inputs, ctx: &mut StageContext) -> Result<StageReport, StageError>;
}

/// What a stage says about its work, kept in the manifest (counts, sizes, choices made).
#[derive(Clone, Debug, Default)]
pub struct StageReport(pub BTreeMap<String, serde_json::Value>);

impl StageReport {
    pub fn with(mut self, key: &str, value: impl Into<serde_json::Value>) -> StageReport {
        self.0.insert(key.to_owned(), value.into());
        self
    }
}

#[derive(Debug, thiserror::Error)]
#[error("stage {stage}: {message}")]
pub struct StageError {
    pub stage: String,
    pub message: String,
}

impl StageError {
    pub fn new(stage: &str, message: impl std::fmt::Display) -> StageError {
        StageError { stage: stage.to_owned(), message: message.to_string() }
    }
}

pub struct StageContext {
    pub(crate) stage: &'static str,
    pub(crate) scene_dir: PathBuf,
    pub(crate) scene_seed: Seed,
    pub(crate) seed: Seed,
    pub(crate) fps: f64,
    pub(crate) frames: (i64, i64),
    /// Layer files below this stage, strongest first (the user's layer first).
    pub(crate) below: Vec<PathBuf>,
    pub(crate) layer: PathBuf,
    pub(crate) outputs: Vec<PathBuf>,
}

impl StageContext {
    /// The stage's own seed: the scene seed's child named after the stage.
    pub fn seed(&self) -> Seed {
        self.seed
    }

    /// The scene seed, for generators shared between stages (the terrain field the camera
    /// traces); each derives its own child from it.
    pub fn scene_seed(&self) -> Seed {
        self.scene_seed
    }

    pub fn fps(&self) -> f64 {
        self.fps
    }

    /// The scene's first and last frame; a stage that reads it puts it in its inputs.
    pub fn frames(&self) -> (i64, i64) {
        self.frames
    }

    /// Every camera of `stage` at every frame of the scene, frame by frame. A still scene
    /// reads the default (un-animated) values, as stages always did.
    pub fn cameras_over_frames(&self, stage: &ComposedStage) -> Result<Vec<StageCamera>, StageError> {
        let (first, last) = self.frames;
        let cameras = if first == last {
            stage.cameras().map_err(|e| self.error(e))?
        } else {
            let mut all = Vec::new();
            for frame in first..=last {
                all.extend(stage.cameras_at(Some(frame as f64)).map_err(|e| self.error(e))?);
            }
            all
        };
        Ok(cameras)
    }

    pub fn scene_dir(&self) -> &Path {
        &self.scene_dir
    }

    /// The stages that ran before this one, composed with the user's overrides on top.
    pub fn composed(&self) -> Result<ComposedStage, StageError> {
        ComposedStage::open_stack(&self.below).map_err(|e| self.error(e))
    }

    /// This stage's layer file, relative to the scene directory.
    pub fn layer_file(&self) -> &Path {
        self.layer.strip_prefix(&self.scene_dir).unwrap_or(&self.layer)
    }

    /// A writer for this stage's layer.
    pub fn layer_writer(&mut self) -> Result<LayerWriter, StageError> {
        let path = self.layer.clone();
        self.writer(&path)
    }

    /// A writer for another file this stage owns (an asset layer), relative to the scene.
    pub fn asset_writer(&mut self, relative: &str) -> Result<LayerWriter, StageError> {
        let path = self.scene_dir.join(relative);
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).map_err(|e| self.error(format!("{}: {e}", dir.display())))?;
        }
        self.writer(&path)
    }

    /// Another file this stage owns that is not a layer (a volume), relative to the scene: its
    /// folder is made, and the file counts among the stage's outputs.
    pub fn output_file(&mut self, relative: &str) -> Result<PathBuf, StageError> {
        let path = self.scene_dir.join(relative);
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).map_err(|e| self.error(format!("{}: {e}", dir.display())))?;
        }
        self.outputs.push(path.clone());
        Ok(path)
    }

    fn writer(&mut self, path: &Path) -> Result<LayerWriter, StageError> {
        self.outputs.push(path.to_owned());
        LayerWriter::new(path, self.fps).map_err(|e| self.error(e))
    }

    pub fn error(&self, message: impl std::fmt::Display) -> StageError {
        StageError::new(self.stage, message)
    }
}

/// A stage whose inputs are gathered and digested, ready to run.
pub type Prepared<'a> =
    (strata_core::Digest, Box<dyn FnOnce(&mut StageContext) -> Result<StageReport, StageError> + 'a>);

/// The object-safe face of [`Stage`], so the runner can hold a list of different stages.
pub trait DynStage {
    fn name(&self) -> &'static str;
    fn prepare(&self, ctx: &StageContext) -> Result<Prepared<'_>, StageError>;
}

impl<S: Stage> DynStage for S {
    fn name(&self) -> &'static str {
        Stage::name(self)
    }

    fn prepare(&self, ctx: &StageContext) -> Result<Prepared<'_>, StageError> {
        let inputs = self.gather(ctx)?;
        let json = serde_json::to_vec(&inputs).map_err(|e| ctx.error(e))?;
        let digest = strata_core::Digest::of_parts([
            ("stage", self.name().as_bytes()),
            ("version", &self.version().to_le_bytes()),
            ("seed", &ctx.seed.0.to_le_bytes()),
            ("inputs", &json),
        ]);
        Ok((digest, Box::new(move |ctx: &mut StageContext| self.run(inputs, ctx))))
    }
}
