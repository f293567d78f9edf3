//! Exposure end to end: the view's meter brings dark and bright biomes into the same range, the
//! first render keeps what it metered in `layers/exposure.usda`, a dimmer sun in the user's
//! layer then darkens the frame, and `auto` in the user's layer meters it back. Tiny frames.

use std::path::Path;
use std::process::{Command, Output};

use strata_usd::read_image;

fn strata(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_strata")).args(args).output().expect("strata runs")
}

fn ok(args: &[&str]) -> String {
    let out = strata(args);
    assert!(out.status.success(), "strata {args:?}: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

/// `strata generate` of `biome`, seed 1, 96x54 at 4 samples, no ground truth.
fn generate(dir: &Path, biome: &str) {
    let d = dir.to_str().unwrap();
    ok(&[
        "generate",
        "--seed",
        "1",
        "--biome",
        biome,
        "--out",
        d,
        "--resolution",
        "96x54",
        "--samples",
        "4",
        "--no-gt",
    ]);
}

fn render_json(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("render/render.json")).unwrap()).unwrap()
}

/// Mean sRGB luma (0..255) of the preview, as `strata bench frame` measures it.
fn mean_luma(dir: &Path) -> f64 {
    let part = &read_image(&dir.join("render/preview.png")).unwrap()[0];
    let luma = strata_bench::frame::image_luma(part);
    strata_bench::frame::image_figures(&luma, part.width, part.height).mean_luma
}

fn overrides(dir: &Path, body: &str) {
    std::fs::write(dir.join("overrides.usda"), format!("#usda 1.0\n\n{body}")).unwrap();
}

const DIM_SUN: &str = r#"over "World"
{
    over "Lights"
    {
        over "Sun"
        {
            float inputs:intensity = 0.15
        }
    }
}
"#;

const AUTO: &str = r#"over "Render"
{
    over "Settings"
    {
        uniform token strata:exposure:mode = "auto"
    }
}
"#;

#[test]
fn a_dark_forest_and_a_bright_snowfield_are_metered_into_range() {
    let tmp = tempfile::tempdir().unwrap();
    for biome in ["forest", "arctic"] {
        let dir = tmp.path().join(biome);
        generate(&dir, biome);
        let exposure = &render_json(&dir)["exposure"];
        assert_eq!(exposure["mode"], "auto", "{biome}: {exposure}");
        let metered = exposure["metered"]["metered_luma"].as_f64().unwrap();
        assert!((metered - 125.0).abs() < 3.0, "{biome}: the pre-pass reached {metered}");
        let luma = mean_luma(&dir);
        assert!((100.0..=150.0).contains(&luma), "{biome}: mean luma {luma:.1}");
    }
}

#[test]
fn a_stored_exposure_lets_a_dimmer_sun_darken_the_frame_and_auto_meters_it_back() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("plain");
    let d = dir.to_str().unwrap();
    generate(&dir, "plain");
    let first = render_json(&dir)["exposure"].clone();
    let bright = mean_luma(&dir);
    let why = ok(&["why", "/Render/Settings.strata:exposure:ev", d]);
    assert!(why.contains("layers/exposure.usda"), "the metered EV is the exposure layer's:\n{why}");

    // The sun at a twentieth (3 -> 0.15 W/m2): the stages are skipped, the stored EV holds.
    overrides(&dir, DIM_SUN);
    generate(&dir, "plain");
    let held = render_json(&dir)["exposure"].clone();
    assert_eq!(held["mode"], "fixed", "{held}");
    let ev = |e: &serde_json::Value| e["ev"].as_f64().unwrap();
    // Stored as a float attribute: equal to f32 precision.
    assert!((ev(&held) - ev(&first)).abs() < 1e-6, "the stored EV is kept: {held} against {first}");
    assert_eq!(held["set_by"]["ev"], "layers/exposure.usda", "{held}");
    let dim = mean_luma(&dir);
    assert!(dim < 0.6 * bright, "a dimmer sun renders darker: {dim:.1} against {bright:.1}");

    // `auto` in the user's layer meters the dim scene back into range.
    overrides(&dir, &format!("{DIM_SUN}\n{AUTO}"));
    generate(&dir, "plain");
    let metered = render_json(&dir)["exposure"].clone();
    assert_eq!(metered["set_by"]["mode"], "overrides.usda", "{metered}");
    assert!(ev(&metered) > ev(&first) + 2.0, "{metered}");
    let back = mean_luma(&dir);
    assert!((back - bright).abs() < 0.15 * bright, "metered back: {back:.1} against {bright:.1}");
    let why = ok(&["why", "/Render/Settings.strata:exposure:mode", d]);
    assert!(why.contains("overrides.usda") && why.contains("layers/exposure.usda"), "{why}");
}

#[test]
fn an_unknown_look_is_one_line_naming_the_field_and_the_looks() {
    let tmp = tempfile::tempdir().unwrap();
    // In a preset: the field and the allowed values, before anything is written.
    let plain = strata_biomes::source("plain").unwrap();
    let preset = tmp.path().join("vivid.toml");
    let vivid = plain.replace("[camera.exposure]\nlook = \"high_contrast\"", "[camera.exposure]\nlook = \"vivid\"");
    assert_ne!(vivid, plain, "the plain preset sets its look");
    std::fs::write(&preset, vivid).unwrap();
    let dir = tmp.path().join("s");
    let out = strata(&["generate", "--seed", "1", "--biome", preset.to_str().unwrap(), "--out", dir.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("camera.exposure.look") && err.contains("vivid") && err.contains("punchy"), "{err}");
    assert!(!dir.join("scene.usda").exists(), "nothing written");

    // On the stage, from the user's layer: the render names the attribute and the looks (before
    // it renders anything, so the scene needs no render of its own first).
    ok(&["generate", "--seed", "1", "--out", dir.to_str().unwrap(), "--resolution", "96x54", "--no-render", "--no-gt"]);
    overrides(
        &dir,
        "over \"Render\"\n{\n    over \"Settings\"\n    {\n        uniform token strata:exposure:look = \"vivid\"\n    }\n}\n",
    );
    let out = strata(&["render", dir.to_str().unwrap(), "--samples", "1"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{err}");
    let line = err.lines().find(|l| l.contains("strata: error")).unwrap_or_default();
    assert!(line.contains("strata:exposure:look") && line.contains("vivid") && line.contains("punchy"), "{err}");
}
