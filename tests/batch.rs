//! `strata batch`: the local pool resumes after a kill -9 in the middle of a scene and ends
//! with the layers of an uninterrupted run; a real single-node Slurm (Debian's packages,
//! started by `scripts/slurm up`) runs an array, retries a failing task and records it.

use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::layer_files;

/// Tiny scenes: what is tested is the batch, not the scenes.
const SMALL: &[&str] = &["--resolution", "64x36", "--no-render", "--no-gt"];

fn strata() -> Command {
    Command::new(env!("CARGO_BIN_EXE_strata"))
}

fn batch(out: &Path, seeds: &str, extra: &[&str]) -> Output {
    let mut args = vec!["batch", "--seeds", seeds, "--out", out.to_str().unwrap()];
    args.extend_from_slice(SMALL);
    args.extend_from_slice(extra);
    strata().args(&args).output().expect("strata runs")
}

fn text(output: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&output.stdout), String::from_utf8_lossy(&output.stderr))
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())))
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn is_done(scene: &Path) -> bool {
    std::fs::read_to_string(scene.join("manifest.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .is_some_and(|m| m.get("done").is_some_and(|d| d.is_array()))
}

#[test]
fn batch_resumes_after_kill_9_mid_scene_with_the_layers_of_an_uninterrupted_run() {
    let tmp = tempfile::tempdir().unwrap();
    let (reference, resumed) = (tmp.path().join("reference"), tmp.path().join("resumed"));
    let scenes = ["plain-1", "plain-2"];

    let output = batch(&reference, "1..=2", &["--jobs", "2"]);
    assert!(output.status.success(), "uninterrupted batch failed: {}", text(&output));

    // The batch in its own process group, killed as a whole once a scene is half made.
    let mut args = vec!["batch", "--seeds", "1..=2", "--out", resumed.to_str().unwrap(), "--jobs", "2"];
    args.extend_from_slice(SMALL);
    let mut child = strata().args(&args).process_group(0).stdout(Stdio::null()).stderr(Stdio::null()).spawn().unwrap();
    let started = Instant::now();
    let half_made = loop {
        let half =
            scenes.iter().map(|s| resumed.join(s)).find(|d| d.join("layers/camera.usda").is_file() && !is_done(d));
        if let Some(dir) = half {
            break dir;
        }
        assert!(child.try_wait().unwrap().is_none(), "the batch ended before any scene was half made");
        assert!(started.elapsed() < Duration::from_secs(300), "no scene started within 300 s");
        std::thread::sleep(Duration::from_millis(20));
    };
    // SAFETY: signals the process group this test just made.
    unsafe { libc::kill(-(child.id() as i32), libc::SIGKILL) };
    child.wait().unwrap();
    // Its scenes die with it (a parent-death signal); give the kernel a moment to end them.
    std::thread::sleep(Duration::from_secs(1));
    assert!(!is_done(&half_made), "{} finished before the kill", half_made.display());

    let output = batch(&resumed, "1..=2", &["--jobs", "2"]);
    assert!(output.status.success(), "resumed batch failed: {}", text(&output));
    for scene in scenes {
        let dir = resumed.join(scene);
        assert!(is_done(&dir), "{scene} not done after the resume");
        let valid = strata().arg("validate").arg(&dir).output().unwrap();
        assert!(valid.status.success(), "{scene} does not validate: {}", text(&valid));
        let (got, want) = (layer_files(&dir), layer_files(&reference.join(scene)));
        assert_eq!(got.keys().collect::<Vec<_>>(), want.keys().collect::<Vec<_>>(), "{scene}: other layer files");
        for (name, bytes) in &want {
            assert!(got[name] == *bytes, "{scene}/{name} differs from the uninterrupted run");
        }
    }
    let summary = json(&resumed.join("batch.json"));
    assert_eq!(summary["done"], 2);
    assert_eq!(summary["failed"], 0);

    // A third run finds everything done and starts nothing.
    let output = batch(&resumed, "1..=2", &[]);
    assert!(output.status.success(), "{}", text(&output));
    assert_eq!(text(&output).matches("done (earlier)").count(), 2, "{}", text(&output));
}

#[test]
fn batch_rejects_bad_input_before_starting_anything() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("b");
    for (seeds, extra, expected) in [
        ("3..3", &[][..], "--seeds 3..3: empty range"),
        ("1..3", &["--biomes", "plain,atlantis"][..], "--biomes: unknown biome `atlantis`"),
    ] {
        let output = batch(&out, seeds, extra);
        assert_eq!(output.status.code(), Some(2), "{}", text(&output));
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
        assert!(stderr.contains(expected), "{stderr}");
        assert!(!out.exists(), "bad input wrote {}", out.display());
    }
    std::fs::write(tmp.path().join("file"), "").unwrap();
    let output = batch(&tmp.path().join("file/b"), "1..3", &[]);
    assert_eq!(output.status.code(), Some(2), "{}", text(&output));
    assert!(String::from_utf8_lossy(&output.stderr).contains("--out "), "{}", text(&output));
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Runs on Debian's Slurm, installed and started by `scripts/slurm up` (root and apt, as CI
/// has them). Scene 2's folder is made unusable beforehand (`layers` is a file), so its task
/// fails the same way twice: once, and once retried.
#[test]
fn batch_runs_an_array_on_a_real_single_node_slurm_and_retries_a_failing_task() {
    let up = Command::new(repo().join("scripts/slurm")).arg("up").output().expect("scripts/slurm runs");
    assert!(up.status.success(), "scripts/slurm up failed: {}", text(&up));

    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("b");
    std::fs::create_dir_all(out.join("plain-2")).unwrap();
    std::fs::write(out.join("plain-2/layers"), "not a folder").unwrap();

    let output = batch(&out, "1..=3", &["--slurm", "--time", "10:00", "--retries", "1"]);
    let log = text(&output);
    assert_eq!(output.status.code(), Some(1), "one scene fails, so the batch does: {log}");
    let jobs: Vec<&str> = log.lines().filter_map(|l| l.strip_prefix("slurm: job ")?.split(':').next()).collect();
    assert_eq!(jobs.len(), 2, "an array and a retry of the failed task: {log}");
    assert!(log.contains(&format!("slurm: job {}: 3 task(s), attempt 1", jobs[0])), "{log}");
    assert!(log.contains(&format!("slurm: job {}: 1 task(s), attempt 2", jobs[1])), "{log}");
    let script = std::fs::read_to_string(out.join("slurm/batch.sbatch")).unwrap();
    assert!(script.contains("#SBATCH --time=10:00"), "{script}");

    for (index, scene) in ["plain-1", "plain-2", "plain-3"].iter().enumerate() {
        for ext in ["out", "err"] {
            let path = out.join(format!("slurm/logs/{}_{index}.{ext}", jobs[0]));
            assert!(path.is_file(), "no log {}", path.display());
        }
        assert_eq!(is_done(&out.join(scene)), *scene != "plain-2", "{scene}");
    }
    let retried = std::fs::read_to_string(out.join(format!("slurm/logs/{}_1.err", jobs[1]))).unwrap();
    assert!(retried.contains("strata: error: cannot create output folder"), "{retried}");

    let summary = json(&out.join("batch.json"));
    assert_eq!((summary["done"].as_u64(), summary["failed"].as_u64()), (Some(2), Some(1)), "{summary}");
    let scenes = summary["scenes"].as_array().unwrap();
    assert_eq!(scenes.len(), 3);
    let failed = &scenes[1];
    assert_eq!((failed["biome"].as_str(), failed["seed"].as_u64()), (Some("plain"), Some(2)));
    assert_eq!(failed["status"], "failed");
    assert_eq!(failed["exit_code"], 1);
    assert_eq!(failed["attempts"], 2);
    assert!(failed["error"].as_str().unwrap().starts_with("cannot create output folder"), "{failed}");
    for done in [&scenes[0], &scenes[2]] {
        assert_eq!(done["status"], "done", "{done}");
        assert!(done["stage_seconds"]["scatter"].as_f64().unwrap() > 0.0, "{done}");
    }
    let reasons = summary["failures_by_reason"].as_object().unwrap();
    assert_eq!(reasons.len(), 1, "{summary}");
    assert!(log.contains("1 x failed: cannot create output folder"), "{log}");

    // Resubmitted, only the failed scene runs again (the others are done).
    let output = batch(&out, "1..=3", &["--slurm", "--retries", "0"]);
    assert!(text(&output).contains("task(s), attempt 1") && text(&output).contains(": 1 task(s)"), "{}", text(&output));
}
