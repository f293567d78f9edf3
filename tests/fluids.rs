//! The fluids layer end to end on a coarse river: ground truth sees the liquid and its flow,
//! a rerun is a cache hit, the layer does not depend on the thread count, bad parameters are
//! one line, and a blow-up is one line with no layer written.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

mod common;

fn strata(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_strata")).args(args).output().expect("strata runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// The simulated river with a coarse, short simulation: 2 m cells over 80 x 40 m, a 10 s
/// settle; `extra` lines go into its `[fluids]`.
fn preset(dir: &Path, name: &str, extra: &str) -> PathBuf {
    let base =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../stages/biomes/simulated_river.toml"))
            .unwrap();
    let coarse = base
        .replace("cell = 0.5", "cell = 2.0")
        .replace("length = 160.0", "length = 80.0")
        .replace("width = 80.0", "width = 40.0")
        .replace("settle_max = 90.0", &format!("settle_max = 10.0\n{extra}"));
    assert_ne!(coarse, base, "the preset has the fields replaced");
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, coarse).unwrap();
    path
}

fn generate(dir: &Path, preset: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["generate", "--seed", "1", "--out", dir.to_str().unwrap(), "--biome", preset.to_str().unwrap()];
    args.extend_from_slice(&["--resolution", "160x90", "--frames", "1:2", "--no-render"]);
    args.extend_from_slice(extra);
    strata(&args)
}

/// A small, young smoke plume in front of the camera.
const SMOKE: &str =
    "[fluids.smoke]\nchance = 1.0\ndistance = 4.0\noffset = 0.0\nvoxels = 16\nage = 2.0\nextinction = 5.0\n";

fn with_smoke(preset: PathBuf) -> PathBuf {
    let body = std::fs::read_to_string(&preset).unwrap();
    std::fs::write(&preset, format!("{body}\n{SMOKE}")).unwrap();
    preset
}

/// The coarse river and the smoke over two frames with their ground truth, generated once.
fn river() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let root = tempfile::tempdir().unwrap().keep();
        let p = with_smoke(preset(&root, "coarse_river", ""));
        let dir = root.join("river");
        let out = generate(&dir, &p, &[]);
        assert!(out.status.success(), "generate: {}", text(&out.stderr));
        dir
    })
}

fn manifest(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap()
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap().flatten() {
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            copy_dir(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), target).unwrap();
        }
    }
}

#[test]
fn ground_truth_sees_the_river_as_water_and_its_flow() {
    let dir = river();
    let objects = common::gt_objects(&dir.join("gt/objects.json"));
    let river = objects["objects"]
        .as_array()
        .unwrap()
        .iter()
        .find(|o| o["prim_path"] == "/World/Fluids/River")
        .expect("the river surface is an object");
    assert_eq!(river["class"], "water");
    let id = river["id"].as_f64().unwrap();
    let parts = strata_usd::read_image(&dir.join("gt/camera_0/segmentation_0001.exr")).unwrap();
    let instance = parts.iter().find_map(|p| p.channel("instance")).unwrap();
    let flow_parts = strata_usd::read_image(&dir.join("gt/camera_0/flow_0001.exr")).unwrap();
    let scene: Vec<Vec<f64>> = ["scene.X", "scene.Y", "scene.Z"]
        .iter()
        .map(|c| flow_parts.iter().find_map(|p| p.channel(c)).unwrap())
        .collect();
    let on_river: Vec<usize> = (0..instance.len()).filter(|&i| instance[i] == id).collect();
    assert!(on_river.len() > instance.len() / 20, "the river covers {} of {} pixels", on_river.len(), instance.len());
    // The water moves through the frame: at least a centimetre a frame on most of its pixels
    // (well beyond what the camera's walk alone gives the still ground).
    let moved: Vec<f64> =
        on_river.iter().map(|&i| (scene[0][i].powi(2) + scene[1][i].powi(2) + scene[2][i].powi(2)).sqrt()).collect();
    assert!(moved.iter().all(|m| m.is_finite()), "flow is defined on the water");
    let mut sorted = moved.clone();
    sorted.sort_by(f64::total_cmp);
    let median = sorted[sorted.len() / 2];
    assert!(median > 0.01 && median < 1.0, "median scene flow {median} m per frame");
    let report = &manifest(dir)["stages"]["fluids"]["report"];
    assert_eq!(report["flow"], "river", "{report}");
    assert!(report["settle_seconds"].as_f64().unwrap() <= 10.0 + 3.0 + 1e-9, "{report}");
}

#[test]
fn a_rerun_is_a_cache_hit_and_one_or_two_threads_write_the_same_layer() {
    let dir = river();
    let tmp = tempfile::tempdir().unwrap();
    let copy = tmp.path().join("river");
    copy_dir(dir, &copy);
    let layer = std::fs::read(copy.join("layers/fluids.usdc")).unwrap();
    let p = with_smoke(preset(tmp.path(), "coarse_river", ""));
    let out = generate(&copy, &p, &["--no-gt"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert_eq!(manifest(&copy)["stages"]["fluids"]["status"], "skipped", "{}", text(&out.stdout));
    // Again on one thread, forced: the same bytes.
    let out = generate(&copy, &p, &["--no-gt", "--only", "fluids", "--threads", "1"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert_eq!(manifest(&copy)["stages"]["fluids"]["status"], "ran");
    assert!(std::fs::read(copy.join("layers/fluids.usdc")).unwrap() == layer, "the layer differs on one thread");
}

#[test]
fn bad_fluid_parameters_are_one_line() {
    let tmp = tempfile::tempdir().unwrap();
    for (name, from, to, field) in [
        ("flow", "flow_amount = 40.0", "flow_amount = -1.0", "fluids.flow_amount"),
        ("tension", "surface_tension = 0.072", "surface_tension = 9.0", "fluids.whitewater.surface_tension"),
        ("kind", "kind = \"river\"", "kind = \"geyser\"", "fluids.kind"),
    ] {
        let p = preset(tmp.path(), name, "");
        let body = std::fs::read_to_string(&p).unwrap();
        assert!(body.contains(from), "{name}: no `{from}`");
        std::fs::write(&p, body.replace(from, to)).unwrap();
        let out = generate(&tmp.path().join(name), &p, &["--no-gt"]);
        let err = text(&out.stderr);
        assert!(!out.status.success(), "{name} accepted");
        assert_eq!(err.trim().lines().count(), 1, "{name}: {err}");
        assert!(err.contains(field), "{name}: {err}");
        assert!(!tmp.path().join(name).join("layers").exists(), "{name}: wrote layers");
    }
}

#[test]
fn a_blown_up_simulation_is_one_line_and_writes_no_layer() {
    let dir = river();
    let tmp = tempfile::tempdir().unwrap();
    let copy = tmp.path().join("river");
    copy_dir(dir, &copy);
    std::fs::remove_file(copy.join("layers/fluids.usdc")).unwrap();
    // Two steps per simulated second cannot hold a 2 m/s river on 2 m cells.
    let p = preset(tmp.path(), "starved", "max_steps_per_second = 2.0");
    let out = generate(&copy, &p, &["--no-gt"]);
    let err = text(&out.stderr);
    assert!(!out.status.success(), "the run went through: {}", text(&out.stdout));
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("blew up") && err.contains("no layer written"), "{err}");
    let layers: Vec<String> = std::fs::read_dir(copy.join("layers"))
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    assert!(!layers.iter().any(|l| l.contains("fluids")), "{layers:?}");
}

#[test]
fn smoke_is_a_volume_with_three_fields_and_ground_truth_sees_its_optical_depth() {
    let dir = river();
    let stage = strata_usd::ComposedStage::open(&dir.join("scene.usda")).unwrap();
    let volumes = stage.volumes_at("/World/Fluids", Some(1.0)).unwrap();
    let smoke = volumes.iter().find(|v| v.path == "/World/Fluids/Smoke").expect("a smoke volume");
    let mut fields: Vec<&str> = smoke.fields.iter().map(|f| f.name.as_str()).collect();
    fields.sort();
    assert_eq!(fields, ["density", "flame", "temperature"]);
    let parts = strata_usd::read_image(&dir.join("gt/camera_0/media_0001.exr")).unwrap();
    let depth = parts.iter().find_map(|p| p.channel("opticalDepth")).unwrap();
    let (w, h) = (parts[0].width, parts[0].height);
    // The plume stands 4 m ahead on the bank, low in the middle of the frame; the haze in
    // front of that near ground is far thinner.
    let centre = (h / 2..h).flat_map(|y| (w / 3..2 * w / 3).map(move |x| y * w + x));
    let thickest = centre.map(|i| depth[i]).fold(0.0f64, f64::max);
    assert!(thickest > 0.5, "optical depth through the smoke at most {thickest}");
}
