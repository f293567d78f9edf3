//! Stereo end to end: `generate --stereo` puts a partner camera under the main one, renders
//! both, and the disparity block-matched between the two rendered images agrees with the
//! ground truth's fx * baseline / depth.

use std::path::Path;
use std::process::{Command, Output};

use strata_usd::{ComposedStage, read_image};

const BASELINE: f64 = 0.075;
const W: usize = 320;
const H: usize = 180;
/// Block-matching window radius (a 9x9 window) and the largest disparity searched, px.
const R: usize = 4;
const MAX_DISPARITY: usize = 24;
/// What the median absolute disparity error may reach, px: measured 0.12 at 8 samples
/// denoised, where half the baseline gives 0.63 and twice the baseline 1.29.
const TOLERANCE: f64 = 0.3;

fn strata(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_strata")).args(args).output().expect("strata runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn channel(path: &Path, name: &str) -> Vec<f64> {
    let parts = read_image(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    parts.iter().find_map(|p| p.channel(name)).unwrap_or_else(|| panic!("{name} in {}", path.display()))
}

/// Rec. 709 luma of an 8-bit RGB image, 0..1.
fn luma(path: &Path) -> Vec<f64> {
    let [r, g, b] = ["R", "G", "B"].map(|c| channel(path, c));
    (0..r.len()).map(|i| 0.2126 * r[i] + 0.7152 * g[i] + 0.0722 * b[i]).collect()
}

/// Sum of squared differences between the left window at (x, y) and the right one at (x - d, y).
fn ssd(left: &[f64], right: &[f64], x: usize, y: usize, d: usize) -> f64 {
    let mut sum = 0.0;
    for v in y - R..=y + R {
        for u in x - R..=x + R {
            let e = left[v * W + u] - right[v * W + u - d];
            sum += e * e;
        }
    }
    sum
}

/// The disparity of left pixel (x, y) by block matching along its row, refined below a
/// pixel by a parabola through the best cost and its neighbours.
fn match_disparity(left: &[f64], right: &[f64], x: usize, y: usize) -> Option<f64> {
    let reach = MAX_DISPARITY.min(x - R);
    let costs: Vec<f64> = (0..=reach).map(|d| ssd(left, right, x, y, d)).collect();
    let best = (0..costs.len()).min_by(|&a, &b| costs[a].total_cmp(&costs[b]))?;
    if best == 0 || best == reach {
        return None;
    }
    let (a, b, c) = (costs[best - 1], costs[best], costs[best + 1]);
    let curvature = a - 2.0 * b + c;
    (curvature > 0.0).then(|| best as f64 + 0.5 * (a - c) / curvature)
}

/// The standard deviation of the left window at (x, y): texture to match on.
fn texture(image: &[f64], x: usize, y: usize) -> f64 {
    let values: Vec<f64> = (y - R..=y + R).flat_map(|v| (x - R..=x + R).map(move |u| image[v * W + u])).collect();
    let mean = values.iter().sum::<f64>() / values.len() as f64;
    (values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / values.len() as f64).sqrt()
}

fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    values[values.len() / 2]
}

#[test]
fn stereo_disparity_of_the_rendered_pair_agrees_with_the_ground_truth() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("plain");
    let scene = dir.to_str().unwrap();
    let out =
        strata(&["generate", "--seed", "1", "--out", scene, "--resolution", "320x180", "--stereo", "--no-render"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    // 8 samples denoised: at 4 the denoiser's blotches double the matching error.
    let out = strata(&["render", scene, "--samples", "8", "--denoise"]);
    assert!(out.status.success(), "{}", text(&out.stderr));

    // The partner: a child of Main, `BASELINE` along Main's right, named by the render products.
    let stage = ComposedStage::open(&dir.join("scene.usda")).unwrap();
    let cameras = stage.cameras().unwrap();
    let find = |path: &str| cameras.iter().find(|c| c.path == path).unwrap_or_else(|| panic!("no {path}"));
    let (main, right) = (find("/World/Cameras/Main"), find("/World/Cameras/Main/Right"));
    let main_right = main.to_world.x_axis.truncate().normalize();
    let expected = main.to_world.w_axis.truncate() + main_right * BASELINE;
    let moved = right.to_world.w_axis.truncate();
    assert!(moved.distance(expected) < 1e-6, "partner at {moved}, expected {expected}");
    assert!(right.to_world.x_axis.truncate().normalize().dot(main_right) > 1.0 - 1e-9, "partner turned");
    assert_eq!(right.focal_length_mm, main.focal_length_mm);
    let settings = stage.render_resolution().unwrap().expect("render settings");
    assert_eq!(settings.product_cameras, ["/World/Cameras/Main", "/World/Cameras/Main/Right"]);

    // Both cameras rendered, camera_0's image being the preview's pixels.
    let image = |c: usize| dir.join(format!("frames/Image/camera_{c}/Image_0_0_0001_{c}.png"));
    assert_eq!(std::fs::read(image(0)).unwrap(), std::fs::read(dir.join("render/preview.png")).unwrap());
    let (left, right_image) = (luma(&image(0)), luma(&image(1)));
    assert_eq!((left.len(), right_image.len()), (W * H, W * H));

    // Ground truth for both, the partner's at the stage's own rig.
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["steps"]["gt"]["report"]["cameras"], 2, "{}", manifest["steps"]["gt"]);
    assert_eq!(manifest["steps"]["render"]["report"]["images"].as_object().map(|m| m.len()), Some(2));
    let depth = |c: usize| channel(&dir.join(format!("gt/camera_{c}/depth_0001.exr")), "Z");
    let (depth_0, depth_1) = (depth(0), depth(1));
    let fx = main.focal_length_mm / main.horizontal_aperture_mm * W as f64;
    let disparity: Vec<f64> = depth_0.iter().map(|z| if z.is_finite() { fx * BASELINE / z } else { 0.0 }).collect();

    // Textured pixels whose window sees one surface, also seen by the partner (not occluded).
    let mut found = Vec::new();
    for y in R..H - R {
        for x in R + MAX_DISPARITY..W - R {
            let d = disparity[y * W + x];
            let window = (y - R..=y + R).flat_map(|v| (x - R..=x + R).map(move |u| v * W + u));
            let (lo, hi) =
                window.fold((f64::MAX, f64::MIN), |(lo, hi), i| (lo.min(disparity[i]), hi.max(disparity[i])));
            let seen = depth_1[y * W + (x as f64 - d).round() as usize];
            let visible = (seen - depth_0[y * W + x]).abs() < 0.01 * depth_0[y * W + x];
            if d < 1.0 || hi - lo > 0.5 || !visible || texture(&left, x, y) < 0.02 {
                continue;
            }
            if let Some(m) = match_disparity(&left, &right_image, x, y) {
                found.push((m, d));
            }
        }
    }
    assert!(found.len() > 300, "only {} textured, unoccluded pixels to match", found.len());
    let error = |scale: f64| median(found.iter().map(|(m, d)| (m - scale * d).abs()).collect());
    let (right_baseline, doubled, halved) = (error(1.0), error(2.0), error(0.5));
    eprintln!(
        "stereo: {} pixels, median |disparity error| {right_baseline:.3} px (2x baseline {doubled:.3}, 0.5x {halved:.3})",
        found.len()
    );
    assert!(right_baseline < TOLERANCE, "median disparity error {right_baseline} px");
    assert!(doubled > TOLERANCE && halved > TOLERANCE, "a wrong baseline passes too: 2x {doubled}, 0.5x {halved}");

    // The stage's own partner and an ad-hoc one cannot both be camera_1.
    let other = tmp.path().join("gt-adhoc");
    let out = strata(&["gt", dir.to_str().unwrap(), "--stereo-baseline", "0.1", "--out", other.to_str().unwrap()]);
    let stderr = text(&out.stderr);
    assert!(!out.status.success() && stderr.trim().lines().count() == 1, "{stderr}");
    assert!(stderr.contains("stereo partner") && !other.exists(), "{stderr}");
}

#[test]
fn without_stereo_the_camera_layer_has_no_partner_and_no_products() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("mono");
    let out = strata(&[
        "generate",
        "--seed",
        "1",
        "--out",
        dir.to_str().unwrap(),
        "--resolution",
        "160x90",
        "--only",
        "camera",
    ]);
    // --only camera on a fresh folder runs the camera stage, then stops for the missing rest.
    let layer = std::fs::read_to_string(dir.join("layers/camera.usda")).unwrap_or_else(|_| text(&out.stderr));
    assert!(layer.contains("def Camera \"Main\""), "{layer}");
    assert!(!layer.contains("Right") && !layer.contains("RenderProduct") && !layer.contains("products"), "{layer}");
}

/// The plain with a `[camera.rig]` of its own, as a preset file in `dir`.
fn plain_with_rig(dir: &Path, rig: &str) -> std::path::PathBuf {
    let preset = dir.join("rig.toml");
    std::fs::write(&preset, format!("{}\n[camera.rig]\n{rig}\n", strata_biomes::source("plain").unwrap())).unwrap();
    preset
}

/// A ring rig of three: a camera and a render product per view, and ground truth for each
/// view that differs from the main one's (each stands elsewhere on the arc).
#[test]
fn a_ring_rig_is_ground_truthed_for_every_view() {
    let tmp = tempfile::tempdir().unwrap();
    let preset = plain_with_rig(tmp.path(), "kind = \"ring\"\ncount = 3\narc_deg = 40");
    let dir = tmp.path().join("ring");
    let out = strata(&[
        "generate",
        "--seed",
        "4",
        "--biome",
        preset.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
        "--resolution",
        "64x36",
        "--no-render",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let layer = std::fs::read_to_string(dir.join("layers/camera.usda")).unwrap();
    for name in ["View_1", "View_2", "camera_0", "camera_1", "camera_2"] {
        assert!(layer.contains(&format!("\"{name}\"")), "{name} in {layer}");
    }
    let depth = |k: usize| channel(&dir.join(format!("gt/camera_{k}/depth_0001.exr")), "Z");
    let main = depth(0);
    for k in 1..=2 {
        let view = depth(k);
        assert_eq!(view.len(), main.len());
        let differ = main.iter().zip(&view).filter(|(a, b)| (*a - *b).abs() > 0.01 * a.abs().max(1.0)).count();
        assert!(differ > main.len() / 4, "view {k} differs from the main one at {differ} pixels only");
    }
}

#[test]
fn an_unknown_rig_or_a_rig_beside_stereo_is_one_line() {
    let tmp = tempfile::tempdir().unwrap();
    for (rig, expect) in [
        ("kind = \"dome\"", "`camera.rig.kind`: unknown variant `dome`, expected one of `single`, `ring`, `grid`"),
        ("kind = \"grid\"\nrows = 2", "camera.rig.rows"),
    ] {
        let preset = plain_with_rig(tmp.path(), rig);
        let dir = tmp.path().join("never");
        let out =
            strata(&["generate", "--seed", "1", "--biome", preset.to_str().unwrap(), "--out", dir.to_str().unwrap()]);
        let stderr = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{stderr}");
        assert!(stderr.trim().lines().count() == 1 && stderr.contains(expect), "{stderr}");
        assert!(!dir.exists(), "nothing written");
    }
    let preset = plain_with_rig(tmp.path(), "kind = \"ring\"");
    let dir = tmp.path().join("both");
    let out = strata(&[
        "generate",
        "--seed",
        "1",
        "--biome",
        preset.to_str().unwrap(),
        "--stereo",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let stderr = text(&out.stderr);
    assert!(!out.status.success() && stderr.trim().lines().count() == 1, "{stderr}");
    assert!(stderr.contains("camera.stereo") && !dir.exists(), "{stderr}");
}
