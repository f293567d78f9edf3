//! The stage framework: each stage reads the composition of the layers below it, writes one
//! layer, and is skipped when nothing it reads has changed since the last run.

mod manifest;
mod provenance;
mod run;
mod stack;
mod stage;

pub mod looks;

pub use manifest::{Manifest, StageRecord, StageStatus};
pub use provenance::provenance;
pub use run::{GenerateError, RunOptions, SceneSpec, generate, stage_seed};
pub use stack::{LayerContract, StackContract, contract};
pub use stage::{DynStage, Prepared, Stage, StageContext, StageError, StageReport};
