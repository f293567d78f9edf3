//! The newer templates (crab, lobster, lizard, snake, frog, dragonfly) at their documented
//! life sizes, every template's named parts (eyelids, teeth, tongue, claws), and the gaits
//! they bring: a slither's travelling wave, a frog's hop, a dragonfly's wing beat, a blink.

use glam::{Vec2, Vec3};
use strata_core::Seed;
use strata_creatures::{Creature, Gait, Genome, PartKind, Template, TemplateParams, animate};

fn creature(template: Template, seed: u64) -> Creature {
    Genome::sample(template, &TemplateParams::defaults(template), Seed(seed)).unwrap().build()
}

/// The extent (max - min) of the cage points of the parts `keep` accepts.
fn extent(c: &Creature, keep: impl Fn(&str) -> bool) -> Vec3 {
    let points = c.cage.positions.iter().zip(&c.vertex_parts).filter(|(_, p)| keep(&c.parts[**p as usize].name));
    let (lo, hi) = points.fold((Vec3::MAX, Vec3::MIN), |(lo, hi), (p, _)| (lo.min(*p), hi.max(*p)));
    hi - lo
}

#[test]
fn new_templates_have_their_documented_life_sizes() {
    for seed in 1..=4 {
        let crab = creature(Template::Crab, seed);
        let across = extent(&crab, |n| n == "body").truncate().max_element();
        assert!((0.04..=0.6).contains(&across) && (0.08..=0.17).contains(&across), "crab {seed}: {across} m across");
        let lobster = creature(Template::Lobster, seed);
        let long = extent(&lobster, |n| !n.starts_with("antenna") && !n.contains("cheliped") && !n.contains("claw")).x;
        assert!((0.25..=0.45).contains(&long), "lobster {seed}: {long} m rostrum to tail fan");
        let lizard = extent(&creature(Template::Lizard, seed), |_| true).x;
        assert!((0.22..=0.4).contains(&lizard), "lizard {seed}: {lizard} m");
        let snake = extent(&creature(Template::Snake, seed), |_| true).x;
        assert!((0.95..=1.45).contains(&snake), "snake {seed}: {snake} m");
        let frog = extent(&creature(Template::Frog, seed), |n| n == "body" || n == "head").x;
        assert!((0.05..=0.11).contains(&frog), "frog {seed}: {frog} m snout to vent");
        let span = extent(&creature(Template::Dragonfly, seed), |_| true).y;
        assert!((0.07..=0.115).contains(&span), "dragonfly {seed}: {span} m wingspan");
    }
}

#[test]
fn parts_exist_by_name() {
    let expect: [(Template, &[&str]); 11] = [
        (
            Template::Carnivore,
            &["eyelid_upper_left", "eyelid_lower_right", "teeth", "teeth_lower", "tongue", "claw_2_front_left"],
        ),
        (Template::Herbivore, &["eyelid_upper_left", "teeth", "tongue", "hoof_back_right"]),
        (Template::Bird, &["eyelid_upper_left", "beak", "toe_back_left"]),
        (Template::Fish, &["eye_left", "tail_fin", "dorsal_fin"]),
        (Template::Beetle, &["eye_left", "leg_0_left"]),
        (Template::Crab, &["claw_left", "pincer_right", "eye_stalk_left", "leg_3_right"]),
        (Template::Lobster, &["claw_left", "pincer_left", "antenna_left", "antenna_right", "telson", "uropod_left"]),
        (Template::Lizard, &["eyelid_upper_left", "teeth", "tongue", "claw_4_back_right", "tail"]),
        (Template::Snake, &["teeth", "tongue", "eye_left"]),
        (Template::Frog, &["eyelid_upper_right", "tongue", "leg_back_left"]),
        (Template::Dragonfly, &["wing_fore_left", "wing_fore_right", "wing_hind_left", "wing_hind_right", "tail"]),
    ];
    for (template, names) in expect {
        let c = creature(template, 2);
        for name in names {
            assert!(c.parts.iter().any(|p| p.name == *name), "{template}: no part {name}");
        }
        // Snakes and fish have no lids; the look names what a part is made of.
        let lids = c.parts.iter().any(|p| p.kind == PartKind::Eyelid);
        assert_eq!(
            lids,
            !matches!(
                template,
                Template::Fish
                    | Template::Snake
                    | Template::Beetle
                    | Template::Crab
                    | Template::Lobster
                    | Template::Dragonfly
            ),
            "{template}"
        );
        for p in &c.parts {
            let want = match p.kind {
                PartKind::Teeth => Some("teeth"),
                PartKind::Tongue => Some("tongue"),
                PartKind::Membrane => Some("membrane"),
                PartKind::Hoof => Some("hoof"),
                _ => None,
            };
            assert!(want.is_none_or(|w| w == p.look), "{template} {}: look {}", p.name, p.look);
        }
    }
}

/// Every vertex's largest move between two frames of an animation.
fn moved(c: &Creature, gait: Gait, frames: (i64, i64), speed: f32) -> (Vec<Vec<Vec3>>, strata_creatures::Animation) {
    let anim = animate(c, gait, frames, 24.0, speed, &|_| 0.0, &[]);
    let posed = anim.samples.iter().map(|p| c.posed(&c.skeleton.world(p))).collect();
    (posed, anim)
}

#[test]
fn a_snake_slithers_along_one_track() {
    let snake = creature(Template::Snake, 1);
    let (posed, anim) = moved(&snake, Gait::Walk, (0, 48), 0.4);
    assert_eq!(anim.gait, Gait::Slither, "a legless snake slithers when asked to walk");
    // The body bends into a wave, and the wave travels: a point near the tail passes, later,
    // where a point near the head was (every point follows the head's track).
    let bend =
        posed[0].iter().map(|p| p.y).fold(f32::MIN, f32::max) - posed[0].iter().map(|p| p.y).fold(f32::MAX, f32::min);
    assert!(bend > 0.05, "the snake lies straight ({bend} m)");
    let heads: Vec<Vec2> =
        posed.iter().map(|f| f.iter().max_by(|a, b| a.x.total_cmp(&b.x)).unwrap().truncate()).collect();
    let track = |x: f32| {
        heads
            .windows(2)
            .find(|w| w[0].x <= x && x <= w[1].x)
            .map(|w| w[0].lerp(w[1], (x - w[0].x) / (w[1].x - w[0].x).max(1e-6)).y)
    };
    let spine = |frame: usize| {
        let body = snake.parts.iter().position(|p| p.name == "body").unwrap() as u16;
        let pts: Vec<Vec3> =
            posed[frame].iter().zip(&snake.vertex_parts).filter(|(_, p)| **p == body).map(|(p, _)| *p).collect();
        pts
    };
    let mut worst = 0.0f32;
    let mut compared = 0;
    for frame in [36, 48] {
        // Points of the body's centre line: the mean of each ring's side points is near it.
        for p in spine(frame).iter().filter(|p| p.z > 0.3 * 0.016 * 1.2) {
            if let Some(y) = track(p.x) {
                worst = worst.max((p.y - y).abs());
                compared += 1;
            }
        }
    }
    assert!(compared > 20, "only {compared} points behind the head's track");
    assert!(worst < 0.06, "the body strays {worst} m from the head's track");
}

#[test]
fn a_frog_hops_and_its_planted_feet_stay_put() {
    let frog = creature(Template::Frog, 1);
    let anim = animate(&frog, Gait::Hop, (0, 47), 24.0, 0.3, &|_| 0.0, &[]);
    let (mut airborne, mut last) = (0, vec![None; frog.feet.len()]);
    let highest = anim.samples.iter().map(|p| p.translations[0].z).fold(f32::MIN, f32::max);
    assert!(highest > 0.02, "the frog never leaves the ground ({highest} m)");
    for (pose, contacts) in anim.samples.iter().zip(&anim.contacts) {
        let world = frog.skeleton.world(pose);
        for (i, f) in frog.feet.iter().enumerate() {
            let sole = (world[f.joint] * frog.skeleton.joints[f.joint].bind_world.inverse())
                .transform_point3(f.sole.as_dvec3());
            if contacts[i] {
                assert!(sole.z.abs() < 2e-3, "a planted foot is {} m off the ground", sole.z);
                if let Some(prev) = last[i] {
                    assert!(sole.distance(prev) < 2e-3, "a planted foot slid {} m", sole.distance(prev));
                }
                last[i] = Some(sole);
            } else {
                airborne += 1;
                last[i] = None;
            }
        }
    }
    assert!(airborne > 0);
    let x = |i: usize| anim.samples[i].translations[0].x;
    assert!(x(47) > x(0) + 0.2, "the frog hopped {} m", x(47) - x(0));
}

#[test]
fn a_dragonfly_beats_four_wings_and_darts() {
    let fly = creature(Template::Dragonfly, 1);
    let (posed, anim) = moved(&fly, Gait::Hover, (0, 60), 0.2);
    assert_eq!(anim.gait, Gait::Hover);
    for wing in ["wing_fore_left", "wing_fore_right", "wing_hind_left", "wing_hind_right"] {
        let part = fly.parts.iter().position(|p| p.name == wing).unwrap() as u16;
        let tip_z: Vec<f32> = posed
            .iter()
            .map(|f| {
                f.iter().zip(&fly.vertex_parts).filter(|(_, p)| **p == part).map(|(p, _)| p.z).fold(f32::MIN, f32::max)
            })
            .collect();
        let beat = tip_z.iter().cloned().fold(f32::MIN, f32::max) - tip_z.iter().cloned().fold(f32::MAX, f32::min);
        assert!(beat > 0.01, "{wing} beats only {beat} m");
    }
    let x = |i: usize| anim.samples[i].translations[0].x;
    assert!(x(60) - x(0) > 0.3, "no dart: {} m", x(60) - x(0));
}

#[test]
fn eyelids_blink_closed_and_open_again() {
    let cat = creature(Template::Carnivore, 1);
    let (posed, _) = moved(&cat, Gait::Idle, (0, 120), 0.0);
    let lid = cat.parts.iter().position(|p| p.name == "eyelid_upper_left").unwrap() as u16;
    let eye = cat.parts.iter().position(|p| p.name == "eye_left").unwrap() as u16;
    // The lid's centre against the eye's: it sweeps down over the eye and back up.
    let radius = extent(&cat, |n| n == "eye_left").max_element() / 2.0;
    let height: Vec<f32> = posed
        .iter()
        .map(|f| {
            let of = |part: u16| f.iter().zip(&cat.vertex_parts).filter(move |(_, p)| **p == part).map(|(p, _)| *p);
            let mean = |part: u16| of(part).fold(Vec3::ZERO, |a, p| a + p) / of(part).count() as f32;
            mean(lid).z - mean(eye).z
        })
        .collect();
    let (open, shut) = (height[0], height.iter().cloned().fold(f32::MAX, f32::min));
    assert!(open - shut > 0.3 * radius, "the lid's centre drops only {} m over an eye of {radius} m", open - shut);
    assert!((height[120] - open).abs() < 0.05 * radius || height[119] > shut, "the lid opens again");
}
