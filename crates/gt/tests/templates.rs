//! Every creature template, written as the creatures stage writes it and played in its own
//! gait, rigs and skins as usd-core's `UsdSkel.BakeSkinning` poses it (within 1e-6 m), and
//! names its parts: each part is a GeomSubset of the body (`.../Body/teeth`).

mod common;

use common::{Cast, baked_points, creature_stage};
use glam::{DVec3, Vec3};
use strata_creatures::Template;
use strata_stage_creatures::Spot;
use strata_usd::ComposedStage;

/// Frames where every gait moves (a frog leaves the ground at frame 11).
const FRAMES: (i64, i64) = (9, 12);

/// Names of the `part` GeomSubsets under each mesh, by usd-core.
const PARTS: &str = r#"
import sys
from pxr import Usd, UsdGeom
stage = Usd.Stage.Open(sys.argv[1])
for body in sys.argv[2:]:
    mesh = UsdGeom.Imageable(stage.GetPrimAtPath(body))
    names = [s.GetPrim().GetName() for s in UsdGeom.Subset.GetGeomSubsets(mesh, "face", "part")]
    print(body, " ".join(names))
"#;

#[test]
fn every_template_skins_as_usd_bakes_it_and_names_its_parts() {
    let dir = tempfile::tempdir().unwrap();
    let cast: Vec<Cast> = Template::ALL
        .iter()
        .enumerate()
        .map(|(k, &template)| Cast {
            prim: format!("/World/{template}"),
            template,
            seed: 1,
            // Near the origin, so that float32 points resolve micrometres (they overlap; no
            // image is made of them).
            spot: Spot { position: Vec3::new(0.1 * k as f32, 0.0, 0.0), heading: 0.3, travel: 0.0 },
        })
        .collect();
    let path = creature_stage(dir.path(), &cast, 1, FRAMES, DVec3::new(0.5, -6.0, 1.0), (160, 90));
    let bodies: Vec<String> = cast.iter().map(|c| format!("{}/Body", c.prim)).collect();
    let names: Vec<&str> = bodies.iter().map(String::as_str).collect();
    let stage = ComposedStage::open(&path).unwrap();
    let posed = |frame: i64| {
        let found = stage.skinned_meshes_at("/", Some(frame as f64)).unwrap();
        names.iter().map(|b| found.iter().find(|m| m.path == *b).expect("skinned").posed()).collect::<Vec<_>>()
    };
    let first = posed(FRAMES.0);
    let sizes: Vec<usize> = first.iter().map(Vec::len).collect();
    let reference = baked_points(&path, FRAMES, &names, &sizes);
    let mut worst = vec![0.0f64; cast.len()];
    let mut motion = vec![0.0f64; cast.len()];
    for (k, frame) in (FRAMES.0..=FRAMES.1).enumerate() {
        let ours = posed(frame);
        for c in 0..cast.len() {
            let error = ours[c].iter().zip(&reference[k][c]).map(|(a, b)| a.distance(*b)).fold(0.0, f64::max);
            worst[c] = worst[c].max(error);
            let moved = ours[c].iter().zip(&first[c]).map(|(a, b)| a.distance(*b)).fold(0.0, f64::max);
            motion[c] = motion[c].max(moved);
        }
    }
    for (c, cast) in cast.iter().enumerate() {
        eprintln!(
            "{:<10} {:>7} points: {:.2e} m from UsdSkel.BakeSkinning, moves {:.3} m",
            cast.template, sizes[c], worst[c], motion[c]
        );
        assert!(worst[c] < 1e-6, "{}: {} m from UsdSkel.BakeSkinning", cast.template, worst[c]);
        assert!(motion[c] > 1e-3, "{} does not move ({} m)", cast.template, motion[c]);
    }

    let python = strata_usd::environment().venv.join("bin/python");
    let out = std::process::Command::new(python).args(["-c", PARTS]).arg(&path).args(&names).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let listed = String::from_utf8(out.stdout).unwrap();
    let parts = |template: Template| -> Vec<String> {
        let line = listed.lines().find(|l| l.starts_with(&format!("/World/{template}/Body "))).unwrap_or_default();
        line.split_whitespace().skip(1).map(str::to_owned).collect()
    };
    for (template, wanted) in [
        (
            Template::Carnivore,
            &["eyelid_upper_left", "teeth", "teeth_lower", "tongue", "claw_2_front_left", "eye_right"][..],
        ),
        (Template::Herbivore, &["eyelid_lower_right", "teeth", "tongue", "hoof_front_left"][..]),
        (Template::Crab, &["claw_left", "pincer_right", "eye_stalk_left"][..]),
        (Template::Lobster, &["antenna_left", "claw_right", "telson"][..]),
        (Template::Lizard, &["eyelid_upper_right", "teeth", "tongue", "claw_0_front_left"][..]),
        (Template::Snake, &["teeth", "tongue", "head"][..]),
        (Template::Frog, &["eyelid_upper_left", "tongue", "leg_back_right"][..]),
        (Template::Dragonfly, &["wing_fore_left", "wing_hind_right", "tail"][..]),
    ] {
        let have = parts(template);
        for name in wanted {
            assert!(have.iter().any(|h| h == name), "{template}: no subset {name} in {have:?}");
        }
    }
    // The stage validates with its part subsets.
    let errors: Vec<_> = strata_usd::validate(&path).unwrap().into_iter().filter(|f| f.is_error()).collect();
    assert!(errors.is_empty(), "{errors:?}");
}
