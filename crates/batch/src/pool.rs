//! The local pool: `jobs` scenes at a time, each in its own `strata generate` process.

use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use crate::plan::Plan;
use crate::task::{Output, Status, TaskResult, run_scene};

/// Runs every scene of the plan (skipping those already done, retrying failures up to the
/// plan's retries), `jobs` at a time; `on_finished` hears each scene as it ends. Results are
/// in plan order.
pub fn run_local(
    exe: &Path,
    plan: &Plan,
    jobs: usize,
    on_finished: &(dyn Fn(usize, &TaskResult) + Sync),
) -> Vec<TaskResult> {
    let jobs = jobs.clamp(1, plan.scenes.len().max(1));
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    // Each scene gets its share of the cores (the content never depends on it).
    let threads = (cores / jobs).max(1);
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<TaskResult>>> = Mutex::new(vec![None; plan.scenes.len()]);
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            scope.spawn(|| {
                loop {
                    let index = next.fetch_add(1, Ordering::Relaxed);
                    if index >= plan.scenes.len() {
                        break;
                    }
                    let mut result = run_scene(exe, plan, index, 1, Some(threads), Output::SceneLog);
                    for attempt in 2..=plan.retries + 1 {
                        if result.status == Status::Done {
                            break;
                        }
                        result = run_scene(exe, plan, index, attempt, Some(threads), Output::SceneLog);
                    }
                    on_finished(index, &result);
                    results.lock().unwrap_or_else(|p| p.into_inner())[index] = Some(result);
                }
            });
        }
    });
    results.into_inner().unwrap_or_else(|p| p.into_inner()).into_iter().map(|r| r.expect("every scene ran")).collect()
}
