//! `strata batch`: many scenes, each the `strata generate` of one (biome, seed) in its own
//! process, so that a crash, an abort or a hang in one scene cannot take the batch down.
//!
//! The plan (`DIR/batch-plan.json`) lists the scenes; the local pool or a Slurm job array runs
//! them; each scene's result is `DIR/<scene>/batch-task.json`; the summary is `DIR/batch.json`.

mod plan;
mod pool;
pub mod slurm;
mod summary;
mod task;

pub use plan::{PLAN_FILE, Pairing, Plan, Scene, parse_seeds};
pub use pool::run_local;
pub use summary::{SUMMARY_FILE, Summary, SummaryScene, line as progress_line, percentile, summarise};
pub use task::{RESULT_FILE, Status, TaskResult, is_done, read_result, run_scene};
