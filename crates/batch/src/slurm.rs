//! Slurm: the plan's scenes as a job array (array index = index into the plan), submitted with
//! `sbatch`, waited for through `squeue`, failed tasks resubmitted as an array of just them.
//! Each task is `strata batch --task I --plan FILE` of the same binary.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use crate::plan::Plan;
use crate::task::{Output, Status, TaskResult, is_done, read_result, run_scene};

#[derive(Clone, Debug, Default)]
pub struct SlurmOptions {
    pub partition: Option<String>,
    pub time: Option<String>,
    pub mem: Option<String>,
}

/// The array task's side: scene `index` of the plan, its output into the task's Slurm log.
pub fn task(exe: &Path, plan: &Plan, index: usize, attempt: u32) -> Result<TaskResult, String> {
    if index >= plan.scenes.len() {
        return Err(format!("--task {index}: the plan has {} scenes", plan.scenes.len()));
    }
    let threads = std::env::var("SLURM_CPUS_PER_TASK").ok().and_then(|n| n.parse().ok());
    Ok(run_scene(exe, plan, index, attempt, threads, Output::Inherit))
}

pub fn script_path(plan: &Plan) -> PathBuf {
    plan.out.join("slurm").join("batch.sbatch")
}

/// Writes `DIR/slurm/batch.sbatch`, submits the scenes not done yet, waits, resubmits the
/// failed ones up to the plan's retries. Results in plan order; `on_line` hears progress.
pub fn run(
    exe: &Path,
    plan: &Plan,
    plan_path: &Path,
    options: &SlurmOptions,
    on_line: &dyn Fn(&str),
) -> Result<Vec<TaskResult>, String> {
    let logs = plan.out.join("slurm").join("logs");
    std::fs::create_dir_all(&logs).map_err(|e| format!("{}: {e}", logs.display()))?;
    let script = script_path(plan);
    strata_imagefiles::write_file(&script, sbatch_script(exe, plan, plan_path, options).as_bytes())
        .map_err(|e| e.to_string())?;

    // Scenes done earlier keep their result; the others are submitted.
    let mut results: Vec<Option<TaskResult>> = (0..plan.scenes.len())
        .map(|index| {
            let earlier = read_result(plan, index).filter(|r| r.status == Status::Done && is_done(plan, index));
            earlier.map(|r| TaskResult { skipped: true, ..r })
        })
        .collect();
    let mut pending: Vec<usize> = (0..plan.scenes.len()).filter(|&i| results[i].is_none()).collect();
    for attempt in 1..=plan.retries + 1 {
        if pending.is_empty() {
            break;
        }
        let job = submit(&script, &pending, attempt)?;
        on_line(&format!("slurm: job {job}: {} task(s), attempt {attempt}", pending.len()));
        wait(&job)?;
        let mut failed = Vec::new();
        for &index in &pending {
            let result = read_result(plan, index)
                .filter(|r| r.attempts == attempt)
                .unwrap_or_else(|| missing_result(plan, index, &job, attempt));
            on_line(&crate::summary::line(&result));
            if result.status != Status::Done {
                failed.push(index);
            }
            results[index] = Some(result);
        }
        pending = failed;
    }
    Ok(results.into_iter().map(|r| r.expect("every scene has a result")).collect())
}

fn sbatch_script(exe: &Path, plan: &Plan, plan_path: &Path, options: &SlurmOptions) -> String {
    let logs = plan.out.join("slurm").join("logs");
    let mut s = String::from("#!/bin/bash\n");
    s += "# Written by `strata batch --slurm`: one array task per scene of batch-plan.json.\n";
    s += "# `strata batch` submits it with --array set to the scenes still to do.\n";
    s += "#SBATCH --job-name=strata-batch\n";
    s += &format!("#SBATCH --array=0-{}\n", plan.scenes.len().saturating_sub(1));
    s += &format!("#SBATCH --output={}/%A_%a.out\n", logs.display());
    s += &format!("#SBATCH --error={}/%A_%a.err\n", logs.display());
    for (flag, value) in [("partition", &options.partition), ("time", &options.time), ("mem", &options.mem)] {
        if let Some(v) = value {
            s += &format!("#SBATCH --{flag}={v}\n");
        }
    }
    s += &format!(
        "exec {} batch --task \"$SLURM_ARRAY_TASK_ID\" --plan {} --attempt \"${{STRATA_BATCH_ATTEMPT:-1}}\"\n",
        quote(&exe.display().to_string()),
        quote(&plan_path.display().to_string())
    );
    s
}

fn quote(text: &str) -> String {
    format!("'{}'", text.replace('\'', r"'\''"))
}

/// `0-3,7,9-10`: Slurm's array list.
fn array_list(indices: &[usize]) -> String {
    let mut parts: Vec<String> = Vec::new();
    let mut k = 0;
    while k < indices.len() {
        let start = indices[k];
        while k + 1 < indices.len() && indices[k + 1] == indices[k] + 1 {
            k += 1;
        }
        parts.push(if indices[k] == start { start.to_string() } else { format!("{start}-{}", indices[k]) });
        k += 1;
    }
    parts.join(",")
}

fn submit(script: &Path, indices: &[usize], attempt: u32) -> Result<String, String> {
    let output = Command::new("sbatch")
        .arg("--parsable")
        .arg(format!("--array={}", array_list(indices)))
        .arg(format!("--export=ALL,STRATA_BATCH_ATTEMPT={attempt}"))
        .arg(script)
        .output()
        .map_err(|e| format!("sbatch: {e} (is Slurm installed? scripts/slurm up)"))?;
    if !output.status.success() {
        let text = String::from_utf8_lossy(&output.stderr);
        return Err(format!("sbatch: {}", text.lines().next().unwrap_or("failed").trim()));
    }
    let text = String::from_utf8_lossy(&output.stdout);
    let job = text.trim().split(';').next().unwrap_or("").to_owned();
    if job.is_empty() {
        return Err("sbatch --parsable printed no job id".into());
    }
    Ok(job)
}

/// Until `squeue` lists none of the job's tasks; `squeue` failing for a minute is an error.
fn wait(job: &str) -> Result<(), String> {
    let mut failing_since: Option<Instant> = None;
    loop {
        match Command::new("squeue").args(["-h", "-j", job, "-o", "%i"]).output() {
            Ok(out) if out.status.success() => {
                failing_since = None;
                if String::from_utf8_lossy(&out.stdout).trim().is_empty() {
                    return Ok(());
                }
            }
            Ok(out) => {
                let since = *failing_since.get_or_insert_with(Instant::now);
                if since.elapsed() > Duration::from_secs(60) {
                    let text = String::from_utf8_lossy(&out.stderr);
                    return Err(format!("squeue -j {job}: {}", text.lines().next().unwrap_or("failed").trim()));
                }
            }
            Err(e) => return Err(format!("squeue: {e}")),
        }
        std::thread::sleep(Duration::from_millis(500));
    }
}

/// A task that wrote no result (killed by Slurm: its time or memory limit, a node failure):
/// its state and exit status as `scontrol` still knows them.
fn missing_result(plan: &Plan, index: usize, job: &str, attempt: u32) -> TaskResult {
    let scene = &plan.scenes[index];
    let id = format!("{job}_{index}");
    let shown = Command::new("scontrol").args(["-o", "show", "job", &id]).output().ok();
    let text = shown.map(|o| String::from_utf8_lossy(&o.stdout).into_owned()).unwrap_or_default();
    let field = |key: &str| text.split_whitespace().find_map(|w| w.strip_prefix(key)).map(str::to_owned);
    let state = field("JobState=").unwrap_or_else(|| "UNKNOWN".into());
    let (code, signal) = field("ExitCode=")
        .and_then(|c| c.split_once(':').map(|(a, b)| (a.parse().ok(), b.parse().ok().filter(|s: &i32| *s != 0))))
        .unwrap_or((None, None));
    let log = plan.out.join("slurm").join("logs").join(format!("{id}.err"));
    TaskResult {
        scene: scene.name(),
        biome: scene.biome.clone(),
        seed: scene.seed,
        status: if state == "TIMEOUT" { Status::Timeout } else { Status::Crashed },
        exit_code: code,
        signal,
        error: Some(format!("Slurm task {id} ended {state} without a result (see {})", log.display())),
        wall_seconds: 0.0,
        attempts: attempt,
        skipped: false,
        command: format!("strata generate {} --out {}", plan.request(index).join(" "), plan.scene_dir(index).display()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn array_lists_compress_runs() {
        assert_eq!(array_list(&[0, 1, 2, 3, 7, 9, 10]), "0-3,7,9-10");
        assert_eq!(array_list(&[4]), "4");
    }

    #[test]
    fn script_runs_the_same_binary_per_task() {
        let mut plan = Plan::new(Path::new("/tmp/b"), (1, 3), &["plain".into()], crate::Pairing::Cross).unwrap();
        plan.retries = 1;
        let options = SlurmOptions { partition: Some("debug".into()), time: Some("10:00".into()), mem: None };
        let s = sbatch_script(Path::new("/opt/it's/strata"), &plan, Path::new("/tmp/b/batch-plan.json"), &options);
        assert!(s.contains("#SBATCH --array=0-2\n"));
        assert!(s.contains("#SBATCH --output=/tmp/b/slurm/logs/%A_%a.out\n"));
        assert!(s.contains("#SBATCH --partition=debug\n#SBATCH --time=10:00\n"));
        assert!(!s.contains("--mem"));
        assert!(s.contains(r"exec '/opt/it'\''s/strata' batch --task "));
    }
}
