//! Infinigen's own dataset loader and ground-truth tools read a Strata scene folder: a small
//! scene, rendered for two frames, its ground truth, then `tests/infinigen/read_like_infinigen.py`
//! under `.venv-infinigen` (Infinigen's code, installed by scripts/bootstrap).

use std::path::Path;
use std::process::{Command, Output};

fn strata(args: &[&str]) -> Output {
    let output = Command::new(env!("CARGO_BIN_EXE_strata")).args(args).output().expect("strata runs");
    assert!(output.status.success(), "strata {args:?}: {}", String::from_utf8_lossy(&output.stderr));
    output
}

#[test]
fn infinigen_tools_read_a_strata_scene() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let python = root.join(".venv-infinigen/bin/python");
    assert!(python.exists(), "{} is missing: run scripts/bootstrap", python.display());
    let tmp = tempfile::tempdir().unwrap();
    let scene = tmp.path().join("scene");
    let dir = scene.to_str().unwrap();
    // The mountain: normals from depth by finite differences are only meaningful on surfaces
    // wider than a pixel, and the plain's ground is now dense grass.
    strata(&[
        "generate",
        "--seed",
        "1",
        "--biome",
        "mountain",
        "--resolution",
        "320x180",
        "--out",
        dir,
        "--no-render",
        "--no-gt",
    ]);
    strata(&["render", dir, "--samples", "1", "--frames", "1:2"]);
    strata(&["gt", dir, "--frames", "1:2"]);
    // Strata's own files stay in gt/, Infinigen's tree is the scene folder's frames/.
    assert!(scene.join("gt/camera_0/depth_0001.exr").is_file());
    assert!(scene.join("frames/Image/camera_0/Image_0_0_0002_0.png").is_file());
    assert!(!scene.join("gt/frames").exists());

    let output = Command::new(&python)
        .arg(root.join("tests/infinigen/read_like_infinigen.py"))
        .arg(&scene)
        .arg(tmp.path())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(output.status.success(), "{stdout}\n{}", String::from_utf8_lossy(&output.stderr));
    assert!(stdout.trim_end().ends_with("ok"), "{stdout}");
    println!("{stdout}");
}
