//! Ground truth against Cycles on the default scene (opaque, no volumes): Blender 5.0's Z pass
//! is one-sample planar depth and its Object Index pass is not filtered, so away from edges
//! both must agree with the geometry-exact ground truth.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

use strata_usd::read_image;

mod common;

fn strata(args: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_strata")).args(args).output().unwrap();
    assert!(out.status.success(), "strata {args:?}: {}", String::from_utf8_lossy(&out.stderr));
}

fn channel(path: &Path, name: &str) -> Vec<f64> {
    let parts = read_image(path).unwrap();
    parts.iter().find_map(|p| p.channel(name)).unwrap_or_else(|| panic!("{name} in {}", path.display()))
}

/// Pixels whose 3x3 neighbourhood sees one instance: away from every edge.
fn interior(instance: &[f64], w: usize, h: usize) -> Vec<bool> {
    (0..w * h)
        .map(|i| {
            let (x, y) = (i % w, i / w);
            x > 0
                && y > 0
                && x + 1 < w
                && y + 1 < h
                && (0..9).all(|k| instance[(y + k / 3 - 1) * w + x + k % 3 - 1] == instance[i])
        })
        .collect()
}

/// The median over `interior` pixels of |Blender's Z - the ground truth's depth| / depth, in
/// a scene rendered and ground-truthed at frame 1.
fn median_relative_depth_difference(dir: &Path, interior: &[bool]) -> f64 {
    let blender_z = channel(&dir.join("render/passes.exr"), "ViewLayer.Depth.Z");
    let depth = channel(&dir.join("gt/camera_0/depth_0001.exr"), "Z");
    let mut rel: Vec<f64> = (0..depth.len())
        .filter(|&i| interior[i] && depth[i].is_finite())
        .map(|i| (blender_z[i] - depth[i]).abs() / depth[i])
        .collect();
    // Grass leaves few pixels away from every edge; a thousand give a firm median.
    assert!(rel.len() > 1000, "{} interior pixels", rel.len());
    rel.sort_by(f64::total_cmp);
    rel[rel.len() / 2]
}

#[test]
fn depth_and_object_masks_agree_with_blenders_passes() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("s");
    let d = dir.to_str().unwrap();
    // 320x180: the plain's ground is dense grass, which leaves few pixels of one object at 160x90.
    strata(&["generate", "--seed", "1", "--out", d, "--resolution", "320x180", "--no-render", "--no-gt"]);
    strata(&["render", d, "--samples", "2"]);
    strata(&["gt", d]);

    let (w, h) = (320, 180);
    let blender_index = channel(&dir.join("render/passes.exr"), "ViewLayer.Object Index.X");
    let depth = channel(&dir.join("gt/camera_0/depth_0001.exr"), "Z");
    let instance = channel(&dir.join("gt/camera_0/segmentation_0001.exr"), "instance");
    assert_eq!(depth.len(), w * h);
    // A static scene has zero flow wherever there is a surface.
    let flow_x = channel(&dir.join("gt/camera_0/flow_0001.exr"), "flow.X");
    let moving = (0..w * h).filter(|&i| depth[i].is_finite() && flow_x[i] != 0.0).count();
    assert_eq!(moving, 0, "pixels with flow in a static scene");
    let interior = interior(&instance, w, h);
    let median = median_relative_depth_difference(&dir, &interior);
    assert!(median < 1e-4, "median relative depth difference {median}");

    // Instance id -> prim path (objects.json), prim path -> pass index (render.json).
    let objects = common::gt_objects(&dir.join("gt/objects.json"));
    let prim_of: BTreeMap<u64, String> = objects["objects"]
        .as_array()
        .unwrap()
        .iter()
        .map(|o| (o["id"].as_u64().unwrap(), o["prim_path"].as_str().unwrap().to_owned()))
        .collect();
    let render: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("render/render.json")).unwrap()).unwrap();
    let mut compared = 0;
    for (prim, entry) in render["objects"].as_object().unwrap() {
        if !prim_of.values().any(|p| p == prim) {
            continue;
        }
        let index = entry["pass_index"].as_f64().unwrap();
        let ours = |i: usize| prim_of.get(&(instance[i] as u64)).is_some_and(|p| p == prim);
        let theirs = |i: usize| blender_index[i] == index;
        let (mut both, mut either) = (0usize, 0usize);
        for i in (0..w * h).filter(|&i| interior[i]) {
            both += usize::from(ours(i) && theirs(i));
            either += usize::from(ours(i) || theirs(i));
        }
        if either < 20 {
            continue;
        }
        let iou = both as f64 / either as f64;
        assert!(iou > 0.98, "{prim}: IoU {iou} over {either} pixels");
        compared += 1;
    }
    assert!(compared >= 2, "terrain and boulders both compared");
}

/// The desert's sand ripples and sandstone ledges move the terrain mesh itself, so the ground
/// truth still sees what Cycles renders.
#[test]
fn ground_truth_agrees_with_cycles_on_displaced_terrain() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("desert");
    let d = dir.to_str().unwrap();
    strata(&[
        "generate",
        "--seed",
        "1",
        "--biome",
        "desert",
        "--out",
        d,
        "--resolution",
        "160x90",
        "--no-render",
        "--no-gt",
    ]);
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap();
    let relief = manifest["stages"]["terrain"]["report"]["relief_max_m"].as_f64().unwrap();
    assert!(relief > 1e-3, "the desert's sand did not move the ground ({relief} m)");
    strata(&["render", d, "--samples", "2"]);
    strata(&["gt", d]);
    let instance = channel(&dir.join("gt/camera_0/segmentation_0001.exr"), "instance");
    let median = median_relative_depth_difference(&dir, &interior(&instance, 160, 90));
    assert!(median < 1e-4, "median relative depth difference {median}");
}

/// Thin geometry close up: a grass tuft and fallen leaves in `strata asset` studio scenes. On pixels
/// away from every edge (a 3x3 neighbourhood of one object in both images), each part's mask
/// in the ground truth matches its mask in Cycles' Object Index pass.
#[test]
fn thin_plant_parts_agree_with_cycles_close_up() {
    let tmp = tempfile::tempdir().unwrap();
    for generator in ["grass", "leaf_litter"] {
        let dir = tmp.path().join(generator);
        let d = dir.to_str().unwrap();
        strata(&["asset", generator, "--out", d, "--resolution", "480x270", "--samples", "1"]);
        strata(&["gt", d]);
        let (w, h) = (480, 270);
        let blender_index = channel(&dir.join("render/passes.exr"), "ViewLayer.Object Index.X");
        let instance = channel(&dir.join("gt/camera_0/segmentation_0000.exr"), "instance");
        assert_eq!(instance.len(), w * h);
        let render: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("render/render.json")).unwrap()).unwrap();
        // Our id and Blender's pass index of every part, by prim path.
        let ours = common::ids_by_prim(&common::gt_objects(&dir.join("gt/objects.json")));
        let theirs: BTreeMap<String, f64> = render["objects"]
            .as_object()
            .unwrap()
            .iter()
            .map(|(p, e)| (p.clone(), e["pass_index"].as_f64().unwrap()))
            .collect();
        let same_around = |img: &[f64], i: usize| {
            let (x, y) = (i % w, i / w);
            x > 0
                && y > 0
                && x + 1 < w
                && y + 1 < h
                && (0..9).all(|k| img[(y + k / 3 - 1) * w + x + k % 3 - 1] == img[i])
        };
        let interior: Vec<bool> =
            (0..w * h).map(|i| same_around(&instance, i) && same_around(&blender_index, i)).collect();
        let mut compared = Vec::new();
        for (prim, id) in &ours {
            let Some(index) = theirs.get(prim) else { continue };
            let (mut both, mut either) = (0usize, 0usize);
            for i in (0..w * h).filter(|&i| interior[i]) {
                let (a, b) = (instance[i] == *id, blender_index[i] == *index);
                both += usize::from(a && b);
                either += usize::from(a || b);
            }
            if either < 30 {
                continue;
            }
            let iou = both as f64 / either as f64;
            assert!(iou > 0.95, "{generator} {prim}: IoU {iou} over {either} pixels");
            compared.push(prim.as_str());
        }
        assert!(compared.iter().any(|p| p.starts_with("/World/Assets/")), "{generator}: only {compared:?} compared");
    }
}
