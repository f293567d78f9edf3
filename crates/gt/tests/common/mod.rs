//! What the skinning tests share: a camera, creatures written as the creatures stage writes
//! them, and usd-core's `UsdSkel.BakeSkinning` (run in the `.venv` python) as the reference.

#![allow(dead_code)]

use std::path::{Path, PathBuf};

use glam::{DVec3, Vec3};
use strata_creatures::{Animation, Creature, Genome, Template};
use strata_stage_creatures::{CreatureGroup, Origin, Spot, Surface, asset, default_gait, placement};
use strata_usd::{CameraSpec, LayerWriter, Xform};

/// `/World` with a 24 mm camera at `eye` looking along +Y, and render settings for it.
pub fn side_camera(w: &LayerWriter, eye: DVec3, (width, height): (u32, u32)) {
    w.define("/World", "Xform", None).unwrap();
    w.define("/World/Camera", "Camera", None).unwrap();
    let camera = CameraSpec {
        focal_length_mm: 24.0,
        horizontal_aperture_mm: 36.0,
        vertical_aperture_mm: 20.25,
        near: 0.1,
        far: 100.0,
        focus_distance: 0.0,
    };
    w.camera("/World/Camera", &camera).unwrap();
    let view = Xform { translate: eye, rotate_xyz_deg: Vec3::new(90.0, 0.0, 0.0), scale: None };
    w.xform("/World/Camera", &view).unwrap();
    w.render_settings("/Render/Settings", "/World/Camera", width, height).unwrap();
}

/// One creature of a stage: its template, seed and where it stands.
pub struct Cast {
    pub prim: String,
    pub template: Template,
    pub seed: u64,
    pub spot: Spot,
}

/// Each creature as the creatures stage writes it (its asset with the refined, skinned
/// surface at `level`; its prim with its template's gait over `frames`) in one layer,
/// `layers/creatures.usda` under `dir`, seen by a side camera at `eye`. Returns the layer.
pub fn creature_stage(
    dir: &Path,
    cast: &[Cast],
    level: u32,
    frames: (i64, i64),
    eye: DVec3,
    size: (u32, u32),
) -> PathBuf {
    std::fs::create_dir_all(dir.join("assets")).unwrap();
    std::fs::create_dir_all(dir.join("layers")).unwrap();
    let path = dir.join("layers/creatures.usda");
    let w = LayerWriter::new(&path, 24.0).unwrap();
    side_camera(&w, eye, size);
    for (k, c) in cast.iter().enumerate() {
        let (creature, animation) = written(dir, &format!("assets/creature_{k}.usdc"), c, level, frames);
        placement(&w, &c.prim, &format!("assets/creature_{k}.usdc"), (&c.spot, None), &creature, &animation).unwrap();
    }
    w.save().unwrap();
    path
}

fn written(dir: &Path, file: &str, c: &Cast, level: u32, frames: (i64, i64)) -> (Creature, Animation) {
    let group: CreatureGroup = toml::from_str(&format!("template = \"{}\"\ncount = 1", c.template)).unwrap();
    let seed = strata_core::Seed(c.seed);
    let creature = Genome::sample(c.template, &group.shape, seed).unwrap().build();
    let surface = Surface::refine(&creature, level).unwrap();
    let aw = LayerWriter::new(&dir.join(file), 24.0).unwrap();
    let origin = Origin { seed, look_seed: seed, group: &group, group_name: "cast" };
    let mut bakes = strata_pipeline::looks::BakeStats::default();
    asset(&aw, (dir, file), &creature, &surface, None, &origin, &mut bakes).unwrap();
    aw.save().unwrap();
    let (lo, hi) = creature.bounds();
    let gait = default_gait(c.template);
    let animation =
        strata_creatures::animate(&creature, gait, frames, 24.0, gait.speed(hi.x - lo.x), &|_| 0.0, &surface.soles);
    (creature, animation)
}

/// usd-core in its own process: `UsdSkel.BakeSkinning` over the frames; with an output
/// file, the baked world points of the listed meshes (f64, per frame, per mesh, in order);
/// with `--save`, the bake written into the stage's root layer (as a pipeline that bakes
/// before a renderer without UsdSkel does).
const BAKE: &str = r#"
import sys
import numpy as np
from pxr import Gf, Usd, UsdGeom, UsdSkel
path, first, last, out = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
prims = sys.argv[5:]
stage = Usd.Stage.Open(path)
if not UsdSkel.BakeSkinning(stage.Traverse(), Gf.Interval(first, last)):
    sys.exit("UsdSkel.BakeSkinning failed")
if out == "--save":
    stage.GetRootLayer().Save()
    sys.exit(0)
values = []
for t in range(first, last + 1):
    for body in prims:
        prim = stage.GetPrimAtPath(body)
        p = np.asarray(UsdGeom.Mesh(prim).GetPointsAttr().Get(t), dtype=np.float64)
        m = np.asarray(UsdGeom.XformCache(t).GetLocalToWorldTransform(prim), dtype=np.float64)
        values.append(p @ m[:3, :3] + m[3, :3])
np.concatenate(values).astype("<f8").tofile(out)
"#;

fn run_bake(stage: &Path, frames: (i64, i64), out: &str, prims: &[&str]) {
    let python = strata_usd::environment().venv.join("bin/python");
    let status = std::process::Command::new(python)
        .args(["-c", BAKE])
        .arg(stage)
        .args([frames.0.to_string(), frames.1.to_string(), out.to_owned()])
        .args(prims)
        .status()
        .unwrap();
    assert!(status.success(), "the usd-core bake failed");
}

/// Bakes the stage's skinning into its root layer, in place.
pub fn bake_in_place(stage: &Path, frames: (i64, i64)) {
    run_bake(stage, frames, "--save", &[]);
}

/// usd-core's skinned world points: per frame, per prim of `prims`, one point per vertex.
pub fn baked_points(stage: &Path, frames: (i64, i64), prims: &[&str], sizes: &[usize]) -> Vec<Vec<Vec<DVec3>>> {
    let out = stage.with_extension("baked.f64");
    run_bake(stage, frames, out.to_str().unwrap(), prims);
    let bytes = std::fs::read(&out).unwrap();
    let values: Vec<f64> = bytes.chunks_exact(8).map(|b| f64::from_le_bytes(b.try_into().unwrap())).collect();
    let per_frame: usize = sizes.iter().sum::<usize>() * 3;
    assert_eq!(values.len(), per_frame * (frames.1 - frames.0 + 1) as usize, "baked values");
    values
        .chunks(per_frame)
        .map(|frame| {
            let mut at = 0;
            sizes
                .iter()
                .map(|&n| {
                    let points = frame[at..at + 3 * n].chunks(3).map(|p| DVec3::new(p[0], p[1], p[2])).collect();
                    at += 3 * n;
                    points
                })
                .collect()
        })
        .collect()
}
