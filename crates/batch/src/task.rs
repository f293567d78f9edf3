//! One scene: `strata generate` in a child process with a timeout, its outcome written to
//! `DIR/<scene>/batch-task.json`.

use std::io::{BufRead, BufReader, Write};
use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};
use strata_pipeline::Manifest;

use crate::plan::Plan;

pub const RESULT_FILE: &str = "batch-task.json";
/// The child's output, in the local pool (a Slurm task's goes to its Slurm log).
pub const LOG_FILE: &str = "batch-task.log";

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Finished: its manifest carries the done mark of this request.
    Done,
    /// `strata generate` exited with an error.
    Failed,
    /// Ended by a signal (a segfault, an abort, the out-of-memory killer).
    Crashed,
    /// Still running after the plan's timeout: killed.
    Timeout,
}

impl Status {
    pub fn word(self) -> &'static str {
        match self {
            Status::Done => "done",
            Status::Failed => "failed",
            Status::Crashed => "crashed",
            Status::Timeout => "timeout",
        }
    }
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct TaskResult {
    pub scene: String,
    pub biome: String,
    pub seed: u64,
    pub status: Status,
    pub exit_code: Option<i32>,
    pub signal: Option<i32>,
    /// The one-line error (`strata: error: ...` without the prefix), or what ended the process.
    pub error: Option<String>,
    pub wall_seconds: f64,
    /// Attempts made, this one included.
    pub attempts: u32,
    /// True when this run found the scene already done and left it as it was.
    #[serde(default)]
    pub skipped: bool,
    /// The command that reproduces the scene (`strata generate ...`).
    pub command: String,
}

/// Whether scene `index`'s manifest says it was finished for exactly the plan's request.
pub fn is_done(plan: &Plan, index: usize) -> bool {
    let manifest = plan.scene_dir(index).join("manifest.json");
    Manifest::load_or_default(&manifest).done.as_ref() == Some(&plan.request(index))
}

pub fn read_result(plan: &Plan, index: usize) -> Option<TaskResult> {
    let text = std::fs::read_to_string(plan.scene_dir(index).join(RESULT_FILE)).ok()?;
    serde_json::from_str(&text).ok()
}

/// Where the child's output goes.
pub enum Output {
    /// Into `DIR/<scene>/batch-task.log` (the local pool: many scenes at once).
    SceneLog,
    /// Into this process's own stdout and stderr (a Slurm task: its own log per task).
    Inherit,
}

/// Runs (or, when already done, skips) scene `index` as attempt `attempt`, writes its result
/// file and returns it.
pub fn run_scene(
    exe: &Path,
    plan: &Plan,
    index: usize,
    attempt: u32,
    threads: Option<usize>,
    output: Output,
) -> TaskResult {
    let scene = &plan.scenes[index];
    let dir = plan.scene_dir(index);
    let request = plan.request(index);
    let mut command = request.clone();
    command.extend(["--out".to_string(), dir.display().to_string()]);
    let mut result = TaskResult {
        scene: scene.name(),
        biome: scene.biome.clone(),
        seed: scene.seed,
        status: Status::Done,
        exit_code: None,
        signal: None,
        error: None,
        wall_seconds: 0.0,
        attempts: attempt,
        skipped: false,
        command: format!("strata generate {}", command.join(" ")),
    };
    if is_done(plan, index) {
        if let Some(earlier) = read_result(plan, index).filter(|r| r.status == Status::Done) {
            return TaskResult { skipped: true, ..earlier };
        }
        // Finished outside a batch (the same generate by hand): its result is written now.
        result.skipped = true;
        write_result(&dir, &mut result);
        return result;
    }
    if let Some(n) = threads {
        command.extend(["--threads".to_string(), n.to_string()]);
    }
    let started = Instant::now();
    match spawn_and_wait(exe, &command, &dir, output, plan.timeout_seconds) {
        Err(e) => {
            result.status = Status::Failed;
            result.error = Some(e);
        }
        Ok(ended) => {
            result.exit_code = ended.exit_code;
            result.signal = ended.signal;
            let line = ended.error_line;
            (result.status, result.error) = match (ended.timed_out, ended.signal, ended.exit_code) {
                (true, ..) => (Status::Timeout, Some(format!("no result after {:.0} s: killed", plan.timeout_seconds))),
                (false, Some(sig), _) => {
                    let what = format!("killed by signal {sig} ({})", signal_name(sig));
                    (Status::Crashed, Some(line.map_or(what.clone(), |l| format!("{what} after: {l}"))))
                }
                (false, None, Some(0)) if is_done(plan, index) => (Status::Done, None),
                (false, None, Some(0)) => (Status::Failed, Some("exited 0 without the manifest's done mark".into())),
                (false, None, code) => {
                    (Status::Failed, Some(line.unwrap_or_else(|| format!("exit status {}", code.unwrap_or(-1)))))
                }
            };
        }
    }
    result.wall_seconds = started.elapsed().as_secs_f64();
    write_result(&dir, &mut result);
    result
}

fn write_result(dir: &Path, result: &mut TaskResult) {
    let text = serde_json::to_string_pretty(&result).expect("result serialises") + "\n";
    if let Err(e) = strata_imagefiles::write_file(&dir.join(RESULT_FILE), text.as_bytes()) {
        // The scene folder itself is unusable: the result still goes back to the caller.
        result.error.get_or_insert_with(|| e.to_string());
    }
}

struct Ended {
    exit_code: Option<i32>,
    signal: Option<i32>,
    timed_out: bool,
    /// The last `strata: error:` line the child printed, without the prefix.
    error_line: Option<String>,
}

fn spawn_and_wait(exe: &Path, args: &[String], dir: &Path, output: Output, timeout: f64) -> Result<Ended, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let mut child = Command::new(exe);
    child.arg("generate").args(args).stdin(Stdio::null()).stderr(Stdio::piped());
    let mut log: Box<dyn Write + Send> = match output {
        Output::SceneLog => {
            let path = dir.join(LOG_FILE);
            let file = std::fs::File::create(&path).map_err(|e| format!("{}: {e}", path.display()))?;
            child.stdout(file.try_clone().map_err(|e| format!("{}: {e}", path.display()))?);
            Box::new(file)
        }
        Output::Inherit => Box::new(std::io::stderr()),
    };
    // Its own process group, so that a timeout ends the whole tree (Blender included); and
    // it dies with this process, so that killing a batch does not leave scenes running.
    child.process_group(0);
    // SAFETY: prctl is async-signal-safe and touches no memory of the parent.
    unsafe {
        child.pre_exec(|| {
            libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL);
            Ok(())
        });
    }
    let mut child = child.spawn().map_err(|e| format!("cannot start {}: {e}", exe.display()))?;
    let stderr = child.stderr.take().expect("stderr is piped");
    let reader = std::thread::spawn(move || {
        let mut last = None;
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            let _ = writeln!(log, "{line}");
            if let Some(message) = line.strip_prefix("strata: error: ") {
                last = Some(message.to_owned());
            }
        }
        last
    });
    let started = Instant::now();
    let mut timed_out = false;
    let status = loop {
        match child.try_wait() {
            Ok(Some(status)) => break status,
            Ok(None) if started.elapsed().as_secs_f64() > timeout => {
                timed_out = true;
                // SAFETY: signals the child's own process group, which nothing else is in.
                unsafe { libc::kill(-(child.id() as i32), libc::SIGKILL) };
                break child.wait().map_err(|e| e.to_string())?;
            }
            Ok(None) => std::thread::sleep(Duration::from_millis(50)),
            Err(e) => return Err(format!("waiting for the scene's process: {e}")),
        }
    };
    let error_line = reader.join().unwrap_or(None);
    Ok(Ended { exit_code: status.code(), signal: status.signal(), timed_out, error_line })
}

fn signal_name(signal: i32) -> &'static str {
    match signal {
        libc::SIGSEGV => "SIGSEGV",
        libc::SIGABRT => "SIGABRT",
        libc::SIGKILL => "SIGKILL",
        libc::SIGBUS => "SIGBUS",
        libc::SIGFPE => "SIGFPE",
        libc::SIGILL => "SIGILL",
        libc::SIGTERM => "SIGTERM",
        _ => "signal",
    }
}
