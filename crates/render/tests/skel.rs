//! UsdSkel skeletons and BasisCurves hair through Blender's import (render/strata_skel.py):
//! a small skinned stage authored with usd-core (`skel_stage.py` beside this file) is posed by
//! Blender (`render/strata_pose.py`) as UsdSkel.BakeSkinning poses it, and Cycles renders its
//! hair and its bent tube.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;
use strata_render::{Device, RenderOptions};

/// The image size and the camera of skel_stage.py: at CAMERA looking down -X, image right
/// = +Y, up = +Z, focal length 35 mm on a 36 mm horizontal aperture.
const W: usize = 64;
const H: usize = 48;
const CAMERA: [f64; 3] = [3.0, 0.3, 0.9];
const FOCAL_PX: f64 = W as f64 * 35.0 / 36.0;
/// Tube vertices per ring (skel_stage.py's SEGMENTS), rings from the bottom up.
const SEGMENTS: usize = 16;
const TUBE: &str = "/World/Creature/Tube";

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Runs `program` (relative to the repository) and panics with its output when it fails.
fn run(program: &str, args: &[&str]) {
    let output = Command::new(root().join(program))
        .args(args)
        .current_dir(root())
        .output()
        .unwrap_or_else(|e| panic!("{program}: {e} (scripts/bootstrap makes the environments)"));
    assert!(
        output.status.success(),
        "{program} {args:?}:\n{}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
}

/// The skinned stage and its baked reference at `frames`, in a fresh folder.
fn author(frames: &[&str]) -> tempfile::TempDir {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut args = vec!["crates/render/tests/skel_stage.py", dir.path().to_str().unwrap()];
    args.extend_from_slice(frames);
    run(".venv/bin/python", &args);
    dir
}

fn read_json(path: &Path) -> Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn points(v: &Value) -> Vec<[f64; 3]> {
    let as_f64 = |c: &Value| c.as_f64().expect("a coordinate");
    v.as_array()
        .expect("points")
        .iter()
        .map(|p| {
            let p = p.as_array().expect("a point");
            [as_f64(&p[0]), as_f64(&p[1]), as_f64(&p[2])]
        })
        .collect()
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>().sqrt()
}

#[test]
fn blender_poses_skinned_meshes_and_curves_as_usdskel_bakes_them() {
    let dir = author(&["2", "4"]);
    let pose = dir.path().join("pose.json");
    let scene = dir.path().join("scene.usda");
    run(
        ".venv-blender/bin/python",
        &["render/strata_pose.py", scene.to_str().unwrap(), "--frames", "2,4", "--out", pose.to_str().unwrap()],
    );
    let baked = read_json(&dir.path().join("baked.json"));
    let posed = read_json(&pose);
    let skinned = baked.as_object().expect("baked prims");
    assert_eq!(skinned.len(), 3, "the tube, the rigid eye and the fur");
    for (path, frames) in skinned {
        let prim = &posed["prims"][path];
        match prim["type"].as_str() {
            Some("mesh") => assert_eq!(prim["armature"], "Skel", "{path}: the skeleton's armature deforms it"),
            _ => assert_eq!(prim["modifiers"], serde_json::json!(["strata_skin"]), "{path}: skinned curves"),
        }
        for frame in ["2", "4"] {
            let want = points(&frames[frame]);
            let got = points(&prim["points"][frame]);
            assert_eq!(want.len(), got.len(), "{path} frame {frame}: vertex count");
            let worst = want.iter().zip(&got).map(|(a, b)| distance(*a, *b)).fold(0.0, f64::max);
            assert!(worst < 1e-4, "{path} frame {frame}: Blender is {worst} m from BakeSkinning");
        }
        // The frames differ, so agreeing at both means following the animation.
        let moved =
            points(&frames["2"]).iter().zip(points(&frames["4"])).map(|(a, b)| distance(*a, b)).fold(0.0, f64::max);
        assert!(moved > 0.1, "{path} moves {moved} m between frames 2 and 4");
    }
    // Skinning keeps the GeomSubsets' material bindings: 184 faces each.
    let tube = &posed["prims"][TUBE];
    assert_eq!(tube["materials"], serde_json::json!(["Red", "Blue"]));
    assert_eq!(tube["faces_per_material"], serde_json::json!([184, 184]));
    assert_eq!(tube["vertex_groups"], serde_json::json!(["root", "j1", "j2"]));
}

/// Renders `scene_dir/scene.usda` over `frames` (64x48, 4 samples) through
/// strata_render::render and returns each frame's preview as RGB, 0..1, rows from the top.
fn render(scene_dir: &Path, frames: (i64, i64)) -> Vec<Vec<[f32; 3]>> {
    let options = RenderOptions {
        samples: Some(4),
        resolution: Some((W as u32, H as u32)),
        device: Device::Cpu,
        seed: 0,
        adaptive_threshold: None,
        denoise: false,
        frames: Some(frames),
        preview_surface: false,
        fallback_materials: Vec::new(),
        camera_images: false,
    };
    strata_render::render(scene_dir, &options).unwrap_or_else(|e| panic!("{}: {e}", scene_dir.display()));
    (frames.0..=frames.1)
        .map(|frame| {
            let name = if frames.0 == frames.1 { "preview.png".to_owned() } else { format!("preview_{frame:04}.png") };
            let (width, height, rgba) =
                strata_render::read_rgba(&scene_dir.join("render").join(&name)).expect("a preview");
            assert_eq!((width as usize, height as usize), (W, H), "{name}");
            rgba.chunks(4).map(|p| [p[0], p[1], p[2]].map(|c| f32::from(c) / 255.0)).collect()
        })
        .collect()
}

/// The pixel (column, row) a world point falls in.
fn project(p: [f64; 3]) -> (f64, f64) {
    let depth = CAMERA[0] - p[0];
    (W as f64 / 2.0 + FOCAL_PX * (p[1] - CAMERA[1]) / depth, H as f64 / 2.0 - FOCAL_PX * (p[2] - CAMERA[2]) / depth)
}

/// The tube's axis at a frame: each ring's centre, projected.
fn axis(baked: &Value, frame: &str) -> Vec<(f64, f64)> {
    points(&baked[TUBE][frame])
        .chunks(SEGMENTS)
        .map(|ring| {
            let n = ring.len() as f64;
            project([0, 1, 2].map(|k| ring.iter().map(|p| p[k]).sum::<f64>() / n))
        })
        .collect()
}

fn pixel(image: &[[f32; 3]], (col, row): (f64, f64)) -> [f32; 3] {
    image[row.floor() as usize * W + col.floor() as usize]
}

fn differs(a: [f32; 3], b: [f32; 3]) -> bool {
    a.iter().zip(b).any(|(x, y)| (x - y).abs() > 0.03)
}

#[test]
fn cycles_renders_the_hair_and_the_pose_of_each_frame() {
    let dir = author(&["1", "4"]);
    let baked = read_json(&dir.path().join("baked.json"));
    let with_fur = render(dir.path(), (4, 4)).remove(0);
    let without = render(&dir.path().join("nofur"), (1, 4));
    let (frame_1, frame_4) = (&without[0], &without[3]);

    // The hair: 300 curves 12 mm wide cover a patch of pixels that differ without them.
    let fur_pixels = with_fur.iter().zip(frame_4).filter(|(a, b)| differs(**a, **b)).count();
    assert!(fur_pixels >= 40, "the curves change only {fur_pixels} pixels");

    // The pose: where the tube's axis lies at one frame and is at least 5 px from the other
    // frame's axis, the two renders differ (tube against background).
    let (axis_1, axis_4) = (axis(&baked, "1"), axis(&baked, "4"));
    let mut apart = 0;
    let mut changed = 0;
    for (here, there) in [(&axis_1, &axis_4), (&axis_4, &axis_1)] {
        for &p in here {
            let gap = there.iter().map(|q| (p.0 - q.0).hypot(p.1 - q.1)).fold(f64::INFINITY, f64::min);
            let inside = p.0 >= 0.0 && p.1 >= 0.0 && p.0 < W as f64 && p.1 < H as f64;
            if gap >= 5.0 && inside {
                apart += 1;
                changed += usize::from(differs(pixel(frame_1, p), pixel(frame_4, p)));
            }
        }
    }
    assert!(apart >= 10, "the bend moves only {apart} axis points 5 px");
    assert!(changed * 10 >= apart * 9, "only {changed} of {apart} moved axis pixels change");

    // The parts keep their materials on the bent tube: the lower subset red, the upper blue.
    let lower = axis_4[1..10].iter().filter(|&&p| {
        let [r, _, b] = pixel(frame_4, p);
        r > b
    });
    let upper = axis_4[14..21].iter().filter(|&&p| {
        let [r, _, b] = pixel(frame_4, p);
        b > r
    });
    let (red, blue) = (lower.count(), upper.count());
    assert!(red >= 7 && blue >= 5, "{red} of 9 lower axis pixels red, {blue} of 7 upper blue");
}
