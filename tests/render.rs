//! The Blender side's own tests (render/tests, Python unittest in .venv-blender), run with
//! the strata binary this build made, so that none of them can skip for want of it.

use std::path::Path;
use std::process::Command;

#[test]
fn render_side_tests_pass() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let output = Command::new(root.join(".venv-blender/bin/python"))
        .args(["-m", "unittest", "discover", "-s", "render/tests"])
        .current_dir(&root)
        .env("STRATA_BIN", env!("CARGO_BIN_EXE_strata"))
        .output()
        .expect("the render environment runs (scripts/bootstrap makes it)");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "render/tests failed:\n{stderr}");
    assert!(!stderr.contains("skipped"), "no render test may skip here:\n{stderr}");
    let summary = stderr.lines().rev().find(|l| l.starts_with("Ran ")).unwrap_or("");
    let ran: usize = summary.split_whitespace().nth(1).and_then(|n| n.parse().ok()).unwrap_or(0);
    assert!(ran >= 20, "expected the render suite, got `{summary}`");
}
