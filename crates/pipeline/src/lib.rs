//! The stage framework: each stage reads the composition of the layers below it, writes one
//! layer, and is skipped when nothing it reads has changed since the last run.

pub mod exposure;
mod frames;
mod manifest;
pub mod paths;
mod provenance;
mod run;
mod stack;
mod stage;
mod water;

pub mod looks;

pub use frames::{Frames, KEY_ANGLE_DEG, KEY_SPACING, KeyView, key_views};
pub use manifest::{Manifest, StageRecord, StageStatus};
pub use provenance::provenance;
pub use run::{GenerateError, MAX_FRAMES, RunOptions, SceneSpec, check_frames, generate, stage_seed};
pub use stack::{LayerContract, StackContract, contract};
pub use stage::{DynStage, Prepared, Stage, StageContext, StageError, StageReport};
pub use water::TerrainWater;
