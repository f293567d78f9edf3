//! Creatures end to end: what Blender poses against Strata's skinning, ground truth against
//! Cycles on a walking close-up, feet on the terrain, bad input. (Skinning and flow against
//! usd-core's BakeSkinning: crates/gt/tests/skinning.rs.)

use std::path::Path;
use std::process::Command;

use glam::DVec3;
use strata_usd::{ComposedStage, SkinnedMesh, read_image};

mod common;

fn strata(args: &[&str]) -> std::process::Output {
    let out = Command::new(env!("CARGO_BIN_EXE_strata")).args(args).output().unwrap();
    assert!(out.status.success(), "strata {args:?}: {}", String::from_utf8_lossy(&out.stderr));
    out
}

fn channel(path: &Path, name: &str) -> Vec<f64> {
    let parts = read_image(path).unwrap();
    parts.iter().find_map(|p| p.channel(name)).unwrap_or_else(|| panic!("{name} in {}", path.display()))
}

fn bodies(stage: &ComposedStage, frame: i64) -> Vec<SkinnedMesh> {
    let found = stage.skinned_meshes_at("/", Some(frame as f64)).unwrap();
    found.into_iter().filter(|m| m.path.ends_with("/Body")).collect()
}

/// Blender's armature, modifier and action pose the mesh as Strata's skinning does.
#[test]
fn blender_poses_a_walking_creature_as_strata_skins_it() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("cat");
    let d = dir.to_str().unwrap();
    strata(&["asset", "carnivore", "--frames", "1:3", "--no-render", "--out", d]);
    let pose = dir.join("pose.json");
    let python = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../.venv-blender/bin/python");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../render/strata_pose.py");
    let out = Command::new(python)
        .arg(script)
        .arg(dir.join("scene.usda"))
        .args(["--frames", "1,3", "--out"])
        .arg(&pose)
        .output()
        .unwrap();
    assert!(out.status.success(), "strata_pose.py: {}", String::from_utf8_lossy(&out.stderr));
    let posed: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&pose).unwrap()).unwrap();
    let stage = ComposedStage::open(&dir.join("scene.usda")).unwrap();
    let mut worst = 0.0f64;
    let mut motion = 0.0f64;
    for frame in [1, 3] {
        let body = bodies(&stage, frame).remove(0);
        let ours = body.posed();
        let theirs = posed["prims"][&body.path]["points"][format!("{frame}.0")].as_array().unwrap_or_else(|| {
            posed["prims"][&body.path]["points"][frame.to_string()].as_array().expect("the body's points")
        });
        assert_eq!(theirs.len(), ours.len());
        for (a, b) in ours.iter().zip(theirs) {
            let b = DVec3::new(b[0].as_f64().unwrap(), b[1].as_f64().unwrap(), b[2].as_f64().unwrap());
            worst = worst.max((*a - b).length());
        }
        if frame == 3 {
            let first = bodies(&stage, 1).remove(0).posed();
            motion = ours.iter().zip(&first).map(|(a, b)| (*a - *b).length()).fold(0.0, f64::max);
        }
    }
    eprintln!("Blender against Strata: {worst:.2e} m; the cat moved up to {motion:.3} m");
    assert!(motion > 0.02, "the walk barely moved the cat ({motion} m)");
    assert!(worst < 1e-4, "Blender's pose is {worst} m from Strata's skinning");
}

/// A walking big cat close up: Cycles' Z pass against the ground truth's depth on the skin, away
/// from every edge (and from the hairs, which Cycles draws and the ground truth leaves out).
#[test]
fn ground_truth_depth_agrees_with_cycles_on_a_walking_creature() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("cat");
    let d = dir.to_str().unwrap();
    strata(&["asset", "carnivore", "--resolution", "320x180", "--samples", "1", "--out", d]);
    strata(&["gt", d]);
    let (w, h) = (320, 180);
    let blender_z = channel(&dir.join("render/passes.exr"), "ViewLayer.Depth.Z");
    let blender_index = channel(&dir.join("render/passes.exr"), "ViewLayer.Object Index.X");
    let depth = channel(&dir.join("gt/camera_0/depth_0001.exr"), "Z");
    let instance = channel(&dir.join("gt/camera_0/segmentation_0001.exr"), "instance");
    let render: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("render/render.json")).unwrap()).unwrap();
    let ids = common::ids_by_prim(&common::gt_objects(&dir.join("gt/objects.json")));
    let (body, id) = ids.iter().find(|(p, _)| p.ends_with("/Body")).expect("the creature's body in objects.json");
    let index = render["objects"][body]["pass_index"].as_f64().expect("the body in render.json");
    let on_body = |i: usize| {
        let (x, y) = (i % w, i / w);
        x > 0
            && y > 0
            && x + 1 < w
            && y + 1 < h
            && (0..9).all(|k| {
                let j = (y + k / 3 - 1) * w + x + k % 3 - 1;
                instance[j] == *id && blender_index[j] == index
            })
    };
    let mut rel: Vec<f64> =
        (0..w * h).filter(|&i| on_body(i)).map(|i| (blender_z[i] - depth[i]).abs() / depth[i]).collect();
    assert!(rel.len() > 300, "{} body pixels away from edges and hairs", rel.len());
    rel.sort_by(f64::total_cmp);
    let median = rel[rel.len() / 2];
    eprintln!("{} body pixels: median relative depth difference {median:.2e}", rel.len());
    assert!(median < 1e-4, "median relative depth difference {median}");
}

/// On the default scene's terrain, every frame of the walk keeps at least two feet of each
/// walking herbivore on the ground (the lowest point the foot's joint moves within 2 cm of the
/// terrain field the feet are planted on), no foot sinks deeper than that, and the walking
/// camera never comes near a creature.
#[test]
fn walking_feet_stay_on_the_terrain() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("plain");
    let d = dir.to_str().unwrap();
    strata(&[
        "generate",
        "--seed",
        "1",
        "--out",
        d,
        "--resolution",
        "160x90",
        "--frames",
        "1:6",
        "--no-render",
        "--no-gt",
    ]);
    let preset = strata_biomes::load("plain").unwrap();
    let field = strata_sdf::TerrainSdf::for_scene(&preset.terrain.shape, strata_core::Seed(1));
    let stage = ComposedStage::open(&dir.join("scene.usda")).unwrap();
    let mut checked = 0;
    for frame in 1..=6 {
        // The walking camera passes clear of every creature.
        let eye = stage.cameras_at(Some(frame as f64)).unwrap()[0].position();
        for body in bodies(&stage, frame) {
            let nearest = body.posed().iter().map(|p| p.distance(eye)).fold(f64::INFINITY, f64::min);
            assert!(nearest > 0.3, "{} comes {nearest} m from the camera at frame {frame}", body.path);
        }
        for body in bodies(&stage, frame).iter().filter(|b| b.class == "herbivore") {
            let posed = body.posed();
            let k = body.influences.per_point;
            // Feet: the last joint of each leg chain, and the points it moves most.
            let feet: Vec<usize> = (0..body.skeleton.joints.len())
                .filter(|&j| {
                    let name = body.skeleton.joints[j].rsplit('/').next().unwrap();
                    name.starts_with("leg_") && !body.skeleton.parents.contains(&Some(j))
                })
                .collect();
            assert_eq!(feet.len(), 4, "{} has {} feet", body.path, feet.len());
            let gaps: Vec<f64> = feet
                .iter()
                .map(|&foot| {
                    let lowest = (0..posed.len())
                        .filter(|&v| body.influences.joints[v * k] as usize == foot)
                        .map(|v| posed[v])
                        .min_by(|a, b| a.z.total_cmp(&b.z))
                        .expect("points on the foot");
                    lowest.z - f64::from(field.height(lowest.x as f32, lowest.y as f32))
                })
                .collect();
            let planted = gaps.iter().filter(|g| g.abs() < 0.02).count();
            assert!(planted >= 2, "{} frame {frame}: feet {gaps:?} m above the terrain", body.path);
            assert!(gaps.iter().all(|&g| g > -0.02), "{} frame {frame}: a foot sinks {gaps:?}", body.path);
            checked += 1;
        }
    }
    assert!(checked >= 6, "only {checked} herbivore frames checked");
}

/// The reef's school swims as one: at least 8 fish, their motion between two frames aligned
/// (the mean of their unit directions at least 0.9 long), each body's long axis along its
/// motion, every fish under the water's surface and over the floor at every frame.
#[test]
fn a_reef_school_swims_as_one_under_the_water() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("reef");
    let d = dir.to_str().unwrap();
    let args = ["generate", "--seed", "1", "--biome", "coral_reef", "--out", d, "--resolution", "160x90"];
    strata(&[&args[..], &["--frames", "1:12", "--no-render", "--no-gt"]].concat());
    let preset = strata_biomes::load("coral_reef").unwrap();
    let field = strata_sdf::TerrainSdf::for_scene(&preset.terrain.shape, strata_core::Seed(1));
    let level = f64::from(field.water_level().expect("the reef is under water"));
    let stage = ComposedStage::open(&dir.join("scene.usda")).unwrap();
    let members: Vec<String> = (0..30)
        .map(|k| format!("/World/Creatures/school_{k}"))
        .filter(|p| stage.world_position_at(p, Some(1.0)).unwrap().is_some())
        .collect();
    assert!(members.len() >= 8, "only {} fish in the school", members.len());
    let at = |p: &str, f: f64| stage.world_position_at(p, Some(f)).unwrap().unwrap();
    let motion: Vec<glam::Vec3> = members.iter().map(|p| (at(p, 7.0) - at(p, 6.0)).as_vec3()).collect();
    let alignment = strata_stage_creatures::alignment(&motion);
    assert!(alignment >= 0.9, "the school's headings align to {alignment}");
    let school: Vec<SkinnedMesh> = bodies(&stage, 6).into_iter().filter(|b| b.path.contains("/school_")).collect();
    assert_eq!(school.len(), members.len());
    for body in &school {
        let k = members.iter().position(|m| body.path.starts_with(&format!("{m}/"))).expect("a member's body");
        let step = motion[k];
        let axis = long_axis(&body.posed());
        let along = axis.dot(step.as_dvec3().normalize()).abs();
        assert!(along > 0.8, "{} swims at {along} along its body", body.path);
    }
    for frame in 1..=12 {
        for body in bodies(&stage, frame).iter().filter(|b| b.path.contains("/school_")) {
            for p in body.posed() {
                assert!(p.z < level, "{} breaks the surface at frame {frame}", body.path);
                assert!(p.z > f64::from(field.height(p.x as f32, p.y as f32)) - 0.05, "{} in the floor", body.path);
            }
        }
    }
}

/// The direction of most spread of `points` (a body's nose-to-tail line), by power iteration.
fn long_axis(points: &[DVec3]) -> DVec3 {
    let mean = points.iter().copied().sum::<DVec3>() / points.len() as f64;
    let mut cov = glam::DMat3::ZERO;
    for p in points {
        let d = *p - mean;
        cov += glam::DMat3::from_cols(d * d.x, d * d.y, d * d.z);
    }
    (0..50).fold(DVec3::new(1.0, 0.7, 0.3), |v, _| (cov * v).normalize())
}

/// An unknown template or an out-of-range count is one line naming the field, exit status 2,
/// and no scene.
#[test]
fn bad_creature_presets_are_one_line_and_write_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let base = strata_biomes::source("plain").unwrap();
    for (bad, expect) in [
        ("[creatures.groups.x]\ntemplate = \"dragon\"\ncount = 1\n", "unknown creature template"),
        ("[creatures.groups.x]\ntemplate = \"fish\"\ncount = 500\n", "creatures.groups.x.count"),
        ("[creatures.groups.x]\ntemplate = \"bird\"\ncount = 1\nshape = { tusk_length = 3.0 }\n", "tusk_length"),
        (
            "[creatures.groups.x]\ntemplate = \"fish\"\ncount = 1\nshape = { body_length = 50.0 }\n",
            "creatures.groups.x.shape.body_length",
        ),
        ("[creatures.groups.x]\ntemplate = \"herbivore\"\ncount = 1\nhybrid = \"fish\"\n", "crosses with: carnivore"),
        ("[creatures.groups.x]\ntemplate = \"crab\"\ncount = 1\nhybrid = \"dragon\"\n", "unknown creature template"),
        (
            "[creatures.groups.x]\ntemplate = \"herbivore\"\ncount = 1\nhybrid = \"carnivore\"\nhybrid_blend = 2.0\n",
            "creatures.groups.x.hybrid_blend",
        ),
        (
            "[creatures.groups.x]\ntemplate = \"bird\"\ncount = 1\n[creatures.groups.x.boids]\nenabled = true\nreach = 0.0\n",
            "boids.reach",
        ),
    ] {
        let preset = tmp.path().join("bad.toml");
        std::fs::write(&preset, format!("{base}\n{bad}")).unwrap();
        let out_dir = tmp.path().join("scene");
        let out = Command::new(env!("CARGO_BIN_EXE_strata"))
            .args(["generate", "--seed", "1", "--biome", preset.to_str().unwrap(), "--out", out_dir.to_str().unwrap()])
            .arg("--no-render")
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{bad}: {stderr}");
        assert_eq!(stderr.trim().lines().count(), 1, "{bad}: {stderr}");
        assert!(stderr.contains(expect), "{bad}: {stderr}");
        assert!(!out_dir.join("layers").exists(), "{bad}: wrote a scene");
    }
    let listed = String::from_utf8(strata(&["params", "creatures"]).stdout).unwrap();
    assert!(listed.contains("creatures.groups.deer.shape.body_length"), "{listed}");
}

#[test]
fn every_template_is_listed_and_an_unknown_one_is_one_line_naming_them() {
    let known = "carnivore, herbivore, bird, fish, beetle, crab, lobster, lizard, snake, frog, dragonfly";
    let tmp = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_strata"))
        .args(["asset", "lion", "--no-render", "--out", tmp.path().join("a").to_str().unwrap()])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(stderr.contains("lion") && stderr.contains(known), "{stderr}");
    let listed = String::from_utf8(strata(&["params", "creatures"]).stdout).unwrap();
    for size in ["crab.carapace_width", "lobster.body_length", "lizard.total_length", "snake.total_length"] {
        assert!(listed.contains(&format!("templates.{size}")), "{size} not in {listed}");
    }
    let frog = String::from_utf8(strata(&["params", "frog"]).stdout).unwrap();
    assert!(frog.contains("templates.frog.hind_leg_ratio") && !frog.contains("templates.crab"), "{frog}");
}
