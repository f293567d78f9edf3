//! The codeless schemas: generated files current, and registered in both Python processes.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn run(program: &str, args: &[&str]) {
    let output = Command::new(root().join(program))
        .args(args)
        .current_dir(root())
        .env("PXR_PLUGINPATH_NAME", root().join("schemas"))
        .output()
        .unwrap_or_else(|e| panic!("{program}: {e}"));
    assert!(
        output.status.success(),
        "{program} {args:?}: {}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
}

#[test]
fn generated_schema_files_are_current() {
    run("scripts/gen-schemas", &["--check"]);
}

#[test]
fn usd_core_registers_the_schemas() {
    run(".venv/bin/python", &["schemas/check.py"]);
}

#[test]
fn blenders_usd_registers_the_schemas() {
    run(".venv-blender/bin/python", &["schemas/check.py", "--blender"]);
}
