//! The scene types with water in them, end to end: the river's camera sees its water, and
//! under water the render shows the reef and the ground truth sees it through the water.

use std::path::Path;
use std::process::{Command, Output};

use strata_usd::read_image;

mod common;

fn strata(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_strata")).args(args).output().expect("strata runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn channel(path: &Path, name: &str) -> Vec<f64> {
    let parts = read_image(path).unwrap();
    parts.iter().find_map(|p| p.channel(name)).unwrap_or_else(|| panic!("{name} in {}", path.display()))
}

/// The class id ground truth gave `class` (objects.json), if the scene has it.
fn class_id(dir: &Path, class: &str) -> Option<f64> {
    common::gt_objects(&dir.join("gt/objects.json"))["classes"].get(class).and_then(|v| v.as_f64())
}

fn generate(dir: &Path, biome: &str, extra: &[&str]) {
    let mut args = vec!["generate", "--seed", "1", "--biome", biome, "--out", dir.to_str().unwrap()];
    args.extend_from_slice(&["--resolution", "160x90"]);
    args.extend_from_slice(extra);
    let out = strata(&args);
    assert!(out.status.success(), "{biome}: {}", text(&out.stderr));
}

#[test]
fn the_river_camera_sees_its_water() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("river");
    generate(&dir, "river", &["--no-render"]);
    let water = class_id(&dir, "water").expect("water among the classes");
    let semantic = channel(&dir.join("gt/camera_0/segmentation_0001.exr"), "semantic");
    let share = semantic.iter().filter(|&&c| c == water).count() as f64 / semantic.len() as f64;
    assert!(share > 0.05, "water covers {:.1} % of the frame", 100.0 * share);
}

#[test]
fn under_water_the_reef_renders_and_ground_truth_sees_it_through_the_water() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("reef");
    generate(&dir, "coral_reef", &["--samples", "4"]);

    // Not black: lit through the water, exposed at the camera's depth.
    let image = read_image(&dir.join("render/preview.png")).unwrap();
    let green = image[0].channel("G").unwrap();
    let mean = green.iter().sum::<f64>() / green.len() as f64;
    assert!(mean > 0.08, "a dark render under water: mean green {mean}");
    let render: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("render/render.json")).unwrap()).unwrap();
    assert!(render["water"]["exposure_gain"].as_f64().is_some_and(|k| k > 1.0), "{}", render["water"]);

    // Ground truth sees coral and the sea floor, and the water in front of them.
    let semantic = channel(&dir.join("gt/camera_0/segmentation_0001.exr"), "semantic");
    let depth = channel(&dir.join("gt/camera_0/depth_0001.exr"), "Z");
    let optical = channel(&dir.join("gt/camera_0/media_0001.exr"), "opticalDepth");
    for class in ["coral", "terrain"] {
        let id = class_id(&dir, class).unwrap_or_else(|| panic!("no {class} in the ground truth"));
        let pixels: Vec<usize> = (0..semantic.len()).filter(|&i| semantic[i] == id).collect();
        assert!(pixels.len() > 20, "{class}: {} pixels", pixels.len());
        // The water's mean extinction times the distance: at least the planar depth, at most
        // the range to the frame's corners.
        let preset = std::fs::read_to_string(dir.join("preset.toml")).unwrap();
        let k = extinction(&preset);
        for &i in &pixels {
            let (od, z) = (optical[i], depth[i]);
            assert!(od >= 0.999 * k * z && od <= 1.7 * k * z, "{class} pixel {i}: optical depth {od} at depth {z}");
        }
    }
}

/// The mean extinction of `[terrain.medium]` in a preset's text, 1/m.
fn extinction(preset: &str) -> f64 {
    let table: toml::Table = preset.parse().unwrap();
    let medium = &table["terrain"]["medium"];
    let sum: f64 = ["absorption", "scattering"]
        .iter()
        .flat_map(|kind| ["red", "green", "blue"].map(|c| medium[format!("{kind}_{c}").as_str()].as_float().unwrap()))
        .sum();
    sum / 3.0
}
