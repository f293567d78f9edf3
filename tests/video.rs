//! Video: `strata generate --frames A:B` walks the camera over the frames; the render writes
//! every frame and a preview GIF, and the ground truth's flow carries one frame onto the next.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn strata(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_strata")).args(args).output().expect("strata runs")
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// An empty folder of its own for each test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("strata-video-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The default preset with a `[camera.trajectory]` of its own, as a preset file.
fn plain_with(dir: &Path, trajectory: &str) -> PathBuf {
    let text = std::fs::read_to_string(repo().join("stages/biomes/plain.toml")).unwrap();
    let path = dir.join("walk.toml");
    std::fs::write(&path, format!("{text}\n[camera.trajectory]\n{trajectory}\n")).unwrap();
    path
}

fn succeeds(args: &[&str]) -> Output {
    let output = strata(args);
    assert!(output.status.success(), "strata {args:?} failed: {}", String::from_utf8_lossy(&output.stderr));
    output
}

/// The one line a failing command prints.
fn fails_in_one_line(args: &[&str]) -> String {
    let output = strata(args);
    assert!(!output.status.success(), "strata {args:?} should fail");
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "one line: {stderr}");
    lines[0].to_owned()
}

/// The Infinigen-named ground-truth file of `kind` for camera 0 at `frame`: the one place
/// that knows where those files sit in a scene folder.
fn gt_frame_file(scene: &Path, kind: &str, frame: u32, extension: &str) -> PathBuf {
    scene.join("frames").join(kind).join("camera_0").join(format!("{kind}_0_0_{frame:04}_0.{extension}"))
}

/// Infinigen's `optical_flow_warp` in numpy: frame 2 sampled (bilinear) at each frame-1 pixel
/// plus its flow. Prints the mean absolute RGB error over co-visible pixels that move at least
/// a pixel (the flow lands inside the image and frame 2's depth there agrees with frame 1's
/// depth plus dZ), for the flow and for the controls: no flow, and the flow reversed.
const WARP: &str = r#"
import sys, json, numpy as np, OpenImageIO as oiio
png1, png2, flow, depth1, depth2 = sys.argv[1:6]
img = lambda p: oiio.ImageBuf(p).get_pixels(oiio.FLOAT)[..., :3].astype(np.float64)
i1, i2 = img(png1), img(png2)
flow = np.load(flow).astype(np.float64)
d1, d2 = np.load(depth1).astype(np.float64), np.load(depth2).astype(np.float64)
h, w = d1.shape
gy, gx = np.mgrid[0:h, 0:w].astype(np.float64)

def bilinear(image, x, y):
    x0 = np.clip(np.floor(x).astype(int), 0, w - 2)
    y0 = np.clip(np.floor(y).astype(int), 0, h - 2)
    fx, fy = np.clip(x - x0, 0, 1), np.clip(y - y0, 0, 1)
    if image.ndim == 3:
        fx, fy = fx[..., None], fy[..., None]
    top = image[y0, x0] * (1 - fx) + image[y0, x0 + 1] * fx
    bottom = image[y0 + 1, x0] * (1 - fx) + image[y0 + 1, x0 + 1] * fx
    return top * (1 - fy) + bottom * fy

moving = np.hypot(flow[..., 0], flow[..., 1]) >= 1.0

def error(flow2d):
    x, y = gx + flow2d[..., 0], gy + flow2d[..., 1]
    inside = np.isfinite(x) & np.isfinite(y) & (x >= 0) & (x <= w - 1) & (y >= 0) & (y <= h - 1)
    x, y = np.where(inside, x, 0), np.where(inside, y, 0)
    there = bilinear(np.where(np.isfinite(d2), d2, 1e9), x, y)
    expected = d1 + np.nan_to_num(flow[..., 2])
    covisible = moving & inside & np.isfinite(d1) & (np.abs(there - expected) < 0.02 * expected + 0.05)
    e = np.abs(bilinear(i2, x, y) - i1).mean(-1)[covisible]
    return float(e.mean()), int(covisible.sum())

flow2d = flow[..., :2]
(warped, pixels), (still, _), (reversed_, _) = error(flow2d), error(np.zeros_like(flow2d)), error(-flow2d)
print(json.dumps({"warped": warped, "pixels": pixels, "still": still, "reversed": reversed_,
                  "max_flow": float(np.nanmax(np.abs(flow2d)))}))
"#;

/// A fast walk (15 m/s, 90 deg/s) on the default scene at 160x90: every frame's ground
/// truth, two rendered frames and their GIF, and the flow warps frame 2 onto frame 1.
#[test]
fn a_walk_renders_frames_and_its_flow_warps_frame_2_onto_frame_1() {
    let work = scratch("warp");
    // The walk starts where the preset's anchor stands, looking the most open way (the view
    // search's other positions and its content left out): the figures below were measured
    // from there, over open grass.
    let walk = "speed = 15.0\nturn_rate_deg = 90.0\n\n[camera.view]\npositions = 1\ncontent_weight = 0.0\ndepth_variance_weight = 0.0";
    let preset = plain_with(&work, walk);
    let dir = work.join("scene");
    let d = dir.to_str().unwrap();
    let p = preset.to_str().unwrap();
    succeeds(&[
        "generate",
        "--seed",
        "1",
        "--biome",
        p,
        "--out",
        d,
        "--resolution",
        "160x90",
        "--frames",
        "1:4",
        "--no-render",
    ]);
    let root = String::from_utf8(succeeds(&["cat", &format!("{d}/scene.usda")]).stdout).unwrap();
    assert!(root.contains("startTimeCode = 1") && root.contains("endTimeCode = 4"), "{root}");
    for frame in 1..=4 {
        assert!(gt_frame_file(&dir, "Flow3D", frame, "npy").is_file(), "Flow3D of frame {frame}");
    }
    succeeds(&["render", d, "--frames", "1:2"]);
    for name in ["preview_0001.png", "preview_0002.png", "preview.gif"] {
        assert!(dir.join("render").join(name).is_file(), "render/{name}");
    }
    // One exposure for the whole range, metered over its frames: no flicker between them.
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("render/render.json")).unwrap()).unwrap();
    assert_eq!(report["exposure"]["metered"]["frames"], serde_json::json!([1, 2]), "{}", report["exposure"]);
    let luma = |name: &str| {
        let part = &strata_usd::read_image(&dir.join("render").join(name)).unwrap()[0];
        let luma = strata_bench::frame::image_luma(part);
        strata_bench::frame::image_figures(&luma, part.width, part.height).mean_luma
    };
    let (first, second) = (luma("preview_0001.png"), luma("preview_0002.png"));
    assert!((second - first).abs() < 0.05 * first, "frame to frame: {first:.1} -> {second:.1}");
    let file = |f: PathBuf| f.to_str().unwrap().to_owned();
    let output = Command::new(repo().join(".venv/bin/python"))
        .args(["-c", WARP])
        .args([
            file(dir.join("render/preview_0001.png")),
            file(dir.join("render/preview_0002.png")),
            file(gt_frame_file(&dir, "Flow3D", 1, "npy")),
            file(gt_frame_file(&dir, "Depth", 1, "npy")),
            file(gt_frame_file(&dir, "Depth", 2, "npy")),
        ])
        .output()
        .expect("python runs");
    assert!(output.status.success(), "warp failed: {}", String::from_utf8_lossy(&output.stderr));
    let e: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    let (warped, still, reversed) =
        (e["warped"].as_f64().unwrap(), e["still"].as_f64().unwrap(), e["reversed"].as_f64().unwrap());
    // Measured (seed 1): warped 0.0202, still 0.0387, reversed 0.0372 over 6382 pixels moving
    // up to 17.8 px; what remains is render noise and sub-pixel grass (0.0082 against 0.0223
    // and 0.0311 before the plain's grass grew dense).
    assert!(e["pixels"].as_u64().unwrap() >= 2000, "co-visible moving pixels: {e}");
    assert!(warped < 0.03, "photometric error after warping: {e}");
    assert!(warped < 0.6 * still && warped < 0.6 * reversed, "the flow must beat the controls: {e}");
    let _ = std::fs::remove_dir_all(&work);
}

/// A walk that cannot be found (every boulder and tree closer than 500 m is too close, or no
/// tries at all) fails at once with one line of statistics and leaves no camera layer; so do an
/// unknown policy and frame ranges that make no sense.
#[test]
fn an_impossible_walk_fails_in_one_line_and_writes_no_camera_layer() {
    let work = scratch("impossible");
    for (trajectory, expect) in [
        (
            "min_obstacle_distance = 500.0",
            "no random_walk path over 4 frames after 32 tries (32 came too near an obstacle",
        ),
        ("tries = 0", "no random_walk path over 4 frames after 0 tries (none tried"),
        ("policy = \"rrt\"\nmin_obstacle_distance = 500.0", "no rrt path over 4 frames"),
        ("policy = \"sideways\"", "`camera.trajectory.policy`: unknown variant `sideways`, expected one of"),
    ] {
        let preset = plain_with(&work, trajectory);
        let dir = work.join("scene");
        let line = fails_in_one_line(&[
            "generate",
            "--seed",
            "1",
            "--biome",
            preset.to_str().unwrap(),
            "--out",
            dir.to_str().unwrap(),
            "--resolution",
            "160x90",
            "--frames",
            "1:4",
            "--no-render",
            "--no-gt",
        ]);
        assert!(line.contains(expect), "{line}");
        if !trajectory.contains("sideways") {
            assert!(line.contains("the best went"), "{line}");
        } else {
            assert!(line.contains("`go_to`, `rrt`, `bezier`"), "the allowed values: {line}");
        }
        assert!(!dir.join("layers/camera.usda").exists(), "no camera layer");
    }
    let dir = work.join("never");
    for frames in ["4:2", "-1:3", "1:100000"] {
        let line = fails_in_one_line(&[
            "generate",
            "--seed",
            "1",
            "--out",
            dir.to_str().unwrap(),
            &format!("--frames={frames}"),
        ]);
        assert!(line.contains("frames") || line.contains("START"), "{frames}: {line}");
        assert!(!dir.exists(), "{frames}: nothing written");
    }
    let _ = std::fs::remove_dir_all(&work);
}

/// The same seed walks the same way whatever the thread count: byte-identical layers, and a
/// camera layer with one transform sample per frame.
#[test]
fn the_same_seed_walks_the_same_way_at_any_thread_count() {
    let work = scratch("determinism");
    let layers: Vec<Vec<Vec<u8>>> = ["1", "2"]
        .iter()
        .map(|threads| {
            let dir = work.join(format!("threads-{threads}"));
            succeeds(&[
                "generate",
                "--seed",
                "1",
                "--out",
                dir.to_str().unwrap(),
                "--resolution",
                "160x90",
                "--frames",
                "1:4",
                "--no-render",
                "--no-gt",
                "--threads",
                threads,
            ]);
            ["camera.usda", "terrain.usdc", "scatter.usdc", "weather.usdc"]
                .iter()
                .map(|f| std::fs::read(dir.join("layers").join(f)).unwrap())
                .collect()
        })
        .collect();
    assert!(layers[0] == layers[1], "layers differ between 1 and 2 threads");
    let camera = String::from_utf8(layers[0][0].clone()).unwrap();
    assert!(camera.contains("xformOp:translate.timeSamples") && camera.contains("4: ("), "{camera}");
    let _ = std::fs::remove_dir_all(&work);
}
