//! A stage baked by usd-core's `UsdSkel.BakeSkinning` (SkelRoots turned into Xforms, the
//! posed points written as time samples) reads as plain posed meshes, and its ground truth
//! equals the live stage's on every creature pixel.

mod common;

use common::{Cast, bake_in_place, creature_stage};
use glam::{DVec3, Vec3};
use strata_creatures::Template;
use strata_gt::{Camera, Frame, FrameOptions, GtOptions, Scene};
use strata_stage_creatures::Spot;
use strata_usd::ComposedStage;

const FRAMES: (i64, i64) = (1, 3);
const SIZE: (u32, u32) = (320, 180);

fn cast() -> Vec<Cast> {
    let at = |x: f32, y: f32| Spot { position: Vec3::new(x, y, 0.0), heading: 0.0, travel: 0.0 };
    vec![
        Cast { prim: "/World/Cat".into(), template: Template::Carnivore, seed: 3, spot: at(-1.2, 0.0) },
        Cast { prim: "/World/Bird".into(), template: Template::Bird, seed: 2, spot: at(1.4, -1.0) },
    ]
}

fn is_creature(path: &str) -> bool {
    path.starts_with("/World/Cat/") || path.starts_with("/World/Bird/")
}

#[test]
fn a_baked_stage_has_the_live_stages_ground_truth_on_every_creature_pixel() {
    let (live_dir, baked_dir) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let eye = DVec3::new(0.0, -5.5, 0.7);
    let live = creature_stage(live_dir.path(), &cast(), 1, FRAMES, eye, SIZE);
    let baked = creature_stage(baked_dir.path(), &cast(), 1, FRAMES, eye, SIZE);
    bake_in_place(&baked, FRAMES);
    let (live_stage, baked_stage) = (ComposedStage::open(&live).unwrap(), ComposedStage::open(&baked).unwrap());
    // The baked stage has no skinned meshes left: every reader sees its points as authored.
    assert!(baked_stage.skinned_meshes_at("/", Some(1.0)).unwrap().is_empty());
    assert!(baked_stage.meshes_at("/", Some(1.0)).unwrap().iter().any(|m| m.path == "/World/Cat/Body"));
    let camera = |stage: &ComposedStage, t: f64| Camera::from_stage(&stage.cameras_at(Some(t)).unwrap()[0], 320, 180);
    let (mut pixels, mut worst_depth, mut worst_flow) = (0usize, 0.0f64, 0.0f64);
    for frame in FRAMES.0..FRAMES.1 {
        let t = frame as f64;
        let truth = |stage: &ComposedStage| {
            let (scene, next) = (Scene::load(stage, t, false).unwrap(), Scene::load(stage, t + 1.0, false).unwrap());
            let gt = Frame::compute(&scene, &camera(stage, t), &FrameOptions::default());
            let flow = gt.flow(&scene, &camera(stage, t), &next, &camera(stage, t + 1.0));
            let paths: Vec<Option<String>> =
                gt.hits.iter().map(|h| h.map(|h| scene.objects[h.object as usize].path.clone())).collect();
            (gt, flow, paths)
        };
        let (a, a_flow, a_paths) = truth(&live_stage);
        let (b, b_flow, b_paths) = truth(&baked_stage);
        for i in 0..a.depth.len() {
            let creature = |p: &Option<String>| p.as_deref().is_some_and(is_creature);
            if !creature(&a_paths[i]) && !creature(&b_paths[i]) {
                continue;
            }
            pixels += 1;
            assert_eq!(a_paths[i], b_paths[i], "frame {frame} pixel {i}");
            assert_eq!(a.instance_id[i], b.instance_id[i], "frame {frame} pixel {i}");
            assert_eq!(a.semantic_id[i], b.semantic_id[i], "frame {frame} pixel {i}");
            let depth = f64::from((a.depth[i] - b.depth[i]).abs() / a.depth[i]);
            worst_depth = worst_depth.max(depth);
            let flow = (0..2).map(|c| f64::from((a_flow.pixels[i][c] - b_flow.pixels[i][c]).abs())).fold(0.0, f64::max);
            worst_flow = worst_flow.max(flow);
        }
    }
    eprintln!("{pixels} creature pixels: depth within {worst_depth:.2e} (relative), flow within {worst_flow:.2e} px");
    assert!(pixels > 1500, "the creatures cover only {pixels} pixels");
    assert!(worst_depth < 1e-5, "depth differs by {worst_depth} (relative)");
    assert!(worst_flow < 1e-3, "flow differs by {worst_flow} px");
    // And `strata gt`'s own run reads the baked stage through.
    let options = GtOptions { frames: Some((1, 1)), ..GtOptions::default() };
    strata_gt::run(&baked, &baked_dir.path().join("gt"), &options).unwrap();
}
