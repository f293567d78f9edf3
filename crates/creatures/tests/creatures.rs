use glam::{DVec3, Vec2, Vec3};
use strata_core::Seed;
use strata_core::preset::{describe, violations};
use strata_creatures::{Creature, Gait, Genome, PartKind, Template, TemplateParams, animate};

fn creature(template: Template, seed: u64) -> Creature {
    genome(template, seed).build()
}

fn genome(template: Template, seed: u64) -> Genome {
    Genome::sample(template, &TemplateParams::defaults(template), Seed(seed)).expect("defaults fit their template")
}

fn extent(c: &Creature) -> Vec3 {
    let (lo, hi) = c
        .cage
        .positions
        .iter()
        .fold((Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)), |(lo, hi), p| (lo.min(*p), hi.max(*p)));
    hi - lo
}

#[test]
fn same_seed_gives_the_same_creature_on_any_thread() {
    for template in Template::ALL {
        let here = creature(template, 7);
        let there: Vec<Creature> = std::thread::scope(|s| {
            (0..3)
                .map(|_| s.spawn(|| creature(template, 7)))
                .collect::<Vec<_>>()
                .into_iter()
                .map(|h| h.join().unwrap())
                .collect()
        });
        assert!(there.iter().all(|c| *c == here), "{template}");
        assert_ne!(
            creature(template, 8).cage.positions,
            here.cage.positions,
            "{template}: another seed, another creature"
        );
    }
}

#[test]
fn sizes_are_realistic_and_creatures_stand_on_the_ground() {
    for (template, lo, hi) in [
        (Template::Carnivore, 2.0, 4.0),
        (Template::Herbivore, 1.5, 3.5),
        (Template::Bird, 0.2, 0.5),
        (Template::Fish, 0.3, 0.6),
        (Template::Beetle, 0.02, 0.09),
        (Template::Lizard, 0.2, 0.4),
        (Template::Snake, 0.9, 1.5),
        (Template::Lobster, 0.25, 0.75),
        (Template::Crab, 0.08, 0.4),
        (Template::Frog, 0.05, 0.2),
        (Template::Dragonfly, 0.04, 0.12),
    ] {
        for seed in 1..=3 {
            let c = creature(template, seed);
            let length = extent(&c).x;
            assert!((lo..=hi).contains(&length), "{template} {seed}: {length} m nose to tail");
            let low =
                (0..c.cage.positions.len()).min_by(|&a, &b| c.cage.positions[a].z.total_cmp(&c.cage.positions[b].z));
            let low = low.unwrap();
            let (lowest, part) = (c.cage.positions[low].z, &c.parts[c.vertex_parts[low] as usize].name);
            assert!(lowest.abs() < 1e-6, "{template} {seed}: lowest point at {lowest} m ({part})");
            let body = c.parts.iter().position(|p| p.name == "body").unwrap() as u16;
            let body_x: Vec<f32> =
                c.cage.positions.iter().zip(&c.vertex_parts).filter(|(_, p)| **p == body).map(|(p, _)| p.x).collect();
            let mid = (body_x.iter().cloned().fold(f32::MAX, f32::min)
                + body_x.iter().cloned().fold(f32::MIN, f32::max))
                / 2.0;
            assert!(mid.abs() < 0.01 * length, "{template}: the origin is under the body's centre ({mid})");
        }
    }
}

#[test]
fn closed_parts_wind_outward() {
    for template in Template::ALL {
        let c = creature(template, 3);
        for (i, label) in c.parts.iter().enumerate().filter(|(_, l)| !l.kind.is_sheet()) {
            let faces = (0..c.face_parts.len()).filter(|&f| c.face_parts[f] as usize == i);
            let volume = strata_creatures::cage::signed_volume(&c.cage, faces);
            assert!(volume > 0.0, "{template} {}: signed volume {volume}", label.name);
        }
        assert!(c.cage.face_vertex_counts.iter().all(|&n| n == 4), "{template}: an all-quad cage");
        assert_eq!(c.uvs.len(), c.cage.face_vertex_indices.len());
        assert_eq!(c.face_parts.len(), c.cage.face_vertex_counts.len());
    }
}

#[test]
fn skeleton_and_skin_are_consistent() {
    for template in Template::ALL {
        let c = creature(template, 2);
        let joints = &c.skeleton.joints;
        assert_eq!(joints[0].name, "root");
        let mut names = std::collections::BTreeSet::new();
        for (i, j) in joints.iter().enumerate() {
            assert!(names.insert(j.name.clone()), "{template}: {} twice", j.name);
            if let Some(p) = j.parent {
                assert!(p < i, "{template}: parent after child");
                assert!(j.name.starts_with(&format!("{}/", joints[p].name)), "{}", j.name);
                let back = joints[p].bind_world * j.rest_local;
                assert!(back.abs_diff_eq(j.bind_world, 1e-9), "{template} {}", j.name);
            }
        }
        let k = c.skin.per_point;
        assert_eq!(k, 4);
        assert_eq!(c.skin.weights.len(), c.cage.positions.len() * k);
        for v in 0..c.cage.positions.len() {
            let w = &c.skin.weights[v * k..v * k + k];
            assert!((w.iter().sum::<f32>() - 1.0).abs() < 1e-5, "{template}: vertex {v} weights {w:?}");
            assert!(w.iter().all(|&x| (0.0..=1.0).contains(&x)));
            assert!(c.skin.joints[v * k..v * k + k].iter().all(|&j| (j as usize) < joints.len()));
        }
        // The rest pose reproduces the bind pose and leaves the cage where it is.
        let world = c.skeleton.world(&c.skeleton.rest_pose(0.0));
        for (w, j) in world.iter().zip(joints) {
            assert!(w.abs_diff_eq(j.bind_world, 1e-5), "{template} {}", j.name);
        }
        let posed = c.posed(&world);
        let moved = posed.iter().zip(&c.cage.positions).map(|(a, b)| a.distance(*b)).fold(0.0, f32::max);
        assert!(moved < 1e-5, "{template}: rest pose moved a vertex {moved} m");
    }
}

#[test]
fn a_leg_bends_its_own_vertices_not_the_body() {
    let c = creature(Template::Carnivore, 1);
    let knee = c.feet[0].chain[1];
    let leg = c.parts.iter().position(|p| p.name == c.feet[0].name).unwrap() as u16;
    let body = c.parts.iter().position(|p| p.name == "body").unwrap() as u16;
    let k = c.skin.per_point;
    let weight_on = |part: u16| {
        (0..c.cage.positions.len())
            .filter(|&v| c.vertex_parts[v] == part)
            .map(|v| {
                (0..k)
                    .filter(|&i| c.skin.joints[v * k + i] as usize == knee)
                    .map(|i| c.skin.weights[v * k + i])
                    .sum::<f32>()
            })
            .fold(0.0f32, f32::max)
    };
    assert!(weight_on(leg) > 0.5, "the knee moves the leg");
    assert_eq!(weight_on(body), 0.0, "the knee leaves the body alone");
}

#[test]
fn interpolation_is_continuous_and_exact_at_its_ends() {
    for template in Template::ALL {
        let (a, b) = (genome(template, 1), genome(template, 2));
        assert_eq!(a.interpolate(&b, 0.0).unwrap(), a, "{template}");
        assert_eq!(a.interpolate(&b, 1.0).unwrap(), b, "{template}");
        let at = |t: f64| a.interpolate(&b, t).unwrap().build().cage.positions;
        let span = |p: &[Vec3], q: &[Vec3]| p.iter().zip(q).map(|(x, y)| x.distance(*y)).fold(0.0f32, f32::max);
        let (p0, p1) = (at(0.4), at(0.6));
        let (q0, q1) = (at(0.5), at(0.5005));
        assert_eq!(p0.len(), q0.len(), "{template}: one topology inside (0, 1)");
        let (big, small) = (span(&p0, &p1), span(&q0, &q1));
        assert!(big > 1e-4, "{template}: seeds 1 and 2 differ");
        assert!(small < big * 0.02, "{template}: dt 5e-4 moved a point {small} m, dt 0.2 moved {big} m");
    }
}

#[test]
fn a_part_only_one_genome_has_shrinks_away() {
    let seeds: Vec<u64> = (1..40).collect();
    let horned = |s: &u64| genome(Template::Herbivore, *s).root.walk().iter().any(|n| n.kind == PartKind::Horn);
    let (with, without) = (seeds.iter().find(|s| horned(s)).unwrap(), seeds.iter().find(|s| !horned(s)).unwrap());
    let (a, b) = (genome(Template::Herbivore, *with), genome(Template::Herbivore, *without));
    assert_eq!(a.interpolate(&b, 1.0).unwrap(), b);
    let mid = a.interpolate(&b, 0.75).unwrap();
    let horn = mid.root.walk().into_iter().find(|n| n.kind == PartKind::Horn).expect("still there before t = 1").scale;
    assert!((horn - 0.25).abs() < 1e-12, "horn scale {horn}");
    let size = |t: f64| {
        let c = a.interpolate(&b, t).unwrap().build();
        let horn = c.parts.iter().position(|p| p.kind == PartKind::Horn).unwrap() as u16;
        let z: Vec<f32> =
            c.cage.positions.iter().zip(&c.vertex_parts).filter(|(_, p)| **p == horn).map(|(p, _)| p.z).collect();
        z.iter().cloned().fold(f32::MIN, f32::max) - z.iter().cloned().fold(f32::MAX, f32::min)
    };
    assert!(size(0.99) < 0.05 * size(0.0), "the horn shrinks toward nothing: {} -> {}", size(0.0), size(0.99));
}

#[test]
fn beetles_with_different_leg_counts_interpolate_continuously() {
    let mut params = TemplateParams::defaults(Template::Beetle);
    if let TemplateParams::Beetle(b) = &mut params {
        (b.leg_pairs_min, b.leg_pairs_max) = (2, 4);
    }
    let draw = |s: u64| Genome::sample(Template::Beetle, &params, Seed(s)).unwrap();
    let legs = |g: &Genome| g.root.walk().iter().filter(|n| n.kind == PartKind::LegInsect).count();
    let a = draw(1);
    let b = (2..60).map(draw).find(|b| legs(b) != legs(&a)).expect("another leg count");
    let at = |t: f64| a.interpolate(&b, t).unwrap().build();
    let (p, q) = (at(0.5), at(0.5005));
    assert_eq!(p.feet.len(), legs(&a).min(legs(&b)), "vanishing legs are no feet");
    let moved = p.cage.positions.iter().zip(&q.cage.positions).map(|(x, y)| x.distance(*y)).fold(0.0f32, f32::max);
    assert!(moved < 1e-4, "dt 5e-4 moved a point {moved} m");
    assert_eq!(at(1.0).cage.positions, b.build().cage.positions);
}

/// Hybrids: every compatible pair blends into a creature of the first's template whose parts
/// lie between the parents' (its body length between theirs), continuous in the blend; an
/// incompatible pair is refused naming the compatible ones.
#[test]
fn compatible_templates_cross_into_hybrids() {
    let length = |g: &Genome| {
        let c = g.build();
        let xs = c.cage.positions.iter().map(|p| p.x);
        xs.clone().fold(f32::MIN, f32::max) - xs.fold(f32::MAX, f32::min)
    };
    for template in Template::ALL {
        for &other in template.crosses_with() {
            let (a, b) = (genome(template, 1), genome(other, 1));
            let mid = a.interpolate(&b, 0.5).unwrap_or_else(|e| panic!("{template} x {other}: {e}"));
            assert_eq!(mid.template, template);
            let (la, lb, lm) = (length(&a), length(&b), length(&mid));
            assert!((la.min(lb) - 0.02..=la.max(lb) + 0.02).contains(&lm), "{template} x {other}: {la} {lm} {lb}");
            let step = |t: f64| a.interpolate(&b, t).unwrap().build().cage.positions;
            let (p, q) = (step(0.5), step(0.5005));
            let moved = p.iter().zip(&q).map(|(x, y)| x.distance(*y)).fold(0.0f32, f32::max);
            assert!(p.len() == q.len() && moved < 0.01, "{template} x {other}: dt 5e-4 moved a point {moved} m");
        }
    }
    let err = genome(Template::Herbivore, 1).interpolate(&genome(Template::Fish, 1), 0.5).unwrap_err();
    assert!(err.contains("crosses with: carnivore"), "{err}");
}

#[test]
fn interpolation_refuses_other_templates_and_out_of_range_t() {
    let err = genome(Template::Carnivore, 1).interpolate(&genome(Template::Fish, 1), 0.5).unwrap_err();
    assert!(err.contains("carnivore") && err.contains("fish"), "{err}");
    assert!(genome(Template::Fish, 1).interpolate(&genome(Template::Fish, 2), 1.5).is_err());
    let err = Genome::sample(Template::Bird, &TemplateParams::defaults(Template::Fish), Seed(1)).unwrap_err();
    assert!(err.contains("fish") && err.contains("bird"), "{err}");
}

#[test]
fn unknown_template_is_one_line_listing_the_names() {
    let err = "lion".parse::<Template>().unwrap_err();
    let known = "carnivore, herbivore, bird, fish, beetle, crab, lobster, lizard, snake, frog, dragonfly";
    assert!(err.contains("\"lion\"") && err.contains(known), "{err}");
    assert!(!err.contains('\n'));
    assert_eq!("beetle".parse::<Template>(), Ok(Template::Beetle));
}

#[test]
fn parameters_are_listed_and_range_checked() {
    for template in Template::ALL {
        let params = TemplateParams::defaults(template);
        assert!(violations(&params).0.is_empty(), "{template}: {:?}", violations(&params).0);
        let listed = describe(&params);
        let sizes = ["body_length", "carapace_width", "total_length", "wingspan"];
        assert!(listed.iter().any(|p| sizes.contains(&p.path.as_str())), "{template}");
        let g = genome(template, 4);
        assert!(violations(&g).0.is_empty(), "{template}: a drawn genome is in range: {:?}", violations(&g).0);
        assert!(describe(&g).iter().any(|p| p.path == "body.length"), "{template}");
    }
    let mut params = TemplateParams::defaults(Template::Carnivore);
    if let TemplateParams::Carnivore(q) = &mut params {
        q.leg_ratio = 5.0;
    }
    let v = violations(&params);
    assert_eq!(v.0.len(), 1);
    assert_eq!(v.0[0].0, "leg_ratio");
    let mut g = genome(Template::Fish, 1);
    g.root.params.insert("length".into(), 9.0);
    assert_eq!(violations(&g).0[0].0, "body.length");
    // Every part kind's parameters are listed, with serde's names, and its defaults fit.
    let parts = describe(&strata_creatures::parts::PartCatalogue);
    assert!(parts.iter().any(|p| p.path == "leg_insect.lift"), "{:?}", &parts[..3]);
    assert!(parts.iter().any(|p| p.path == "tail_fan.feather_count"));
    assert!(violations(&strata_creatures::parts::PartCatalogue).0.is_empty());
    let json = serde_json::to_string(&PartKind::LegInsect).unwrap();
    assert_eq!(json, format!("\"{}\"", PartKind::LegInsect.name()));
}

#[test]
fn given_soles_are_the_points_held_on_the_ground() {
    let c = creature(Template::Herbivore, 1);
    let soles: Vec<Vec3> = c.feet.iter().map(|f| f.sole + Vec3::new(0.0, 0.0, 0.01)).collect();
    let anim = animate(&c, Gait::Walk, (0, 23), 24.0, 1.0, &hills, &soles);
    for (pose, contacts) in anim.samples.iter().zip(&anim.contacts) {
        let world = c.skeleton.world(pose);
        for (foot, f) in c.feet.iter().enumerate().filter(|(i, _)| contacts[*i]) {
            let s = (world[f.joint] * c.skeleton.joints[f.joint].bind_world.inverse())
                .transform_point3(soles[foot].as_dvec3());
            let gap = s.z - f64::from(hills(Vec2::new(s.x as f32, s.y as f32)));
            assert!(gap.abs() < 1e-3, "the given sole is {gap} m off the ground");
        }
    }
}

/// Rolling ground: a slope with bumps.
fn hills(p: Vec2) -> f32 {
    0.06 * p.x + 0.03 * (1.7 * p.x).sin() * (2.3 * p.y).cos()
}

fn sole_world(c: &Creature, world: &[glam::DMat4], foot: usize) -> DVec3 {
    let f = &c.feet[foot];
    (world[f.joint] * c.skeleton.joints[f.joint].bind_world.inverse()).transform_point3(f.sole.as_dvec3())
}

#[test]
fn planted_feet_stay_on_the_ground_and_do_not_slide() {
    for (template, speed) in
        [(Template::Carnivore, 1.2), (Template::Herbivore, 1.0), (Template::Bird, 0.3), (Template::Beetle, 0.03)]
    {
        let c = creature(template, 5);
        for gait in [Gait::Walk, Gait::Run, Gait::Idle] {
            let speed = if gait == Gait::Run { speed * 2.5 } else { speed };
            let anim = animate(&c, gait, (0, 47), 24.0, speed, &hills, &[]);
            assert_eq!(anim.samples.len(), 48);
            let mut last: Vec<Option<DVec3>> = vec![None; c.feet.len()];
            let (mut planted, mut swinging) = (0, 0);
            for (pose, contacts) in anim.samples.iter().zip(&anim.contacts) {
                let world = c.skeleton.world(pose);
                for foot in 0..c.feet.len() {
                    let s = sole_world(&c, &world, foot);
                    if contacts[foot] {
                        planted += 1;
                        let gap = s.z - f64::from(hills(Vec2::new(s.x as f32, s.y as f32)));
                        assert!(gap.abs() < 0.01, "{template} {gait:?}: planted sole {gap} m off the ground");
                        if let Some(prev) = last[foot] {
                            assert!(
                                prev.distance(s) < 0.01,
                                "{template} {gait:?}: a planted foot slid {} m",
                                prev.distance(s)
                            );
                        }
                        last[foot] = Some(s);
                    } else {
                        swinging += 1;
                        last[foot] = None;
                    }
                }
            }
            if gait == Gait::Idle {
                assert_eq!(swinging, 0);
            } else {
                assert!(planted > 0 && swinging > 0, "{template} {gait:?}: {planted} planted, {swinging} swinging");
            }
            // Root motion along +X at the asked speed.
            let x = |i: usize| f64::from(anim.samples[i].translations[0].x);
            if gait != Gait::Idle {
                assert!((x(47) - x(0) - f64::from(speed) * 47.0 / 24.0).abs() < 1e-3, "{template} {gait:?}");
            }
        }
    }
}

#[test]
fn animation_is_a_pure_function_of_time() {
    let c = creature(Template::Herbivore, 2);
    let whole = animate(&c, Gait::Walk, (0, 20), 24.0, 1.0, &hills, &[]);
    let tail = animate(&c, Gait::Walk, (10, 20), 24.0, 1.0, &hills, &[]);
    assert_eq!(whole.samples[10..], tail.samples[..]);
    assert_eq!(whole.contacts[10..], tail.contacts[..]);
    for pose in &whole.samples {
        assert!(pose.rotations.iter().all(|q| (q.length() - 1.0).abs() < 1e-4));
        assert_eq!(pose.translations.len(), c.skeleton.joints.len());
    }
}

#[test]
fn fish_swim_with_a_travelling_wave_and_birds_flap() {
    let fish = creature(Template::Fish, 1);
    let anim = animate(&fish, Gait::Walk, (0, 24), 24.0, 0.5, &|_| 0.0, &[]);
    assert_eq!(anim.gait, Gait::Swim, "a fish swims when asked to walk");
    let rearmost = (0..fish.cage.positions.len())
        .min_by(|&a, &b| fish.cage.positions[a].x.total_cmp(&fish.cage.positions[b].x))
        .unwrap();
    let tail_y: Vec<f32> = anim.samples.iter().map(|p| fish.posed(&fish.skeleton.world(p))[rearmost].y).collect();
    let sway = tail_y.iter().cloned().fold(f32::MIN, f32::max) - tail_y.iter().cloned().fold(f32::MAX, f32::min);
    assert!(sway > 0.005, "the body bends side to side ({sway} m)");
    let bird = creature(Template::Bird, 1);
    let fly = animate(&bird, Gait::Fly, (0, 12), 24.0, 3.0, &|_| 0.0, &[]);
    let tip_z: Vec<f32> = fly
        .samples
        .iter()
        .map(|p| bird.posed(&bird.skeleton.world(p)).iter().map(|v| v.z).fold(f32::MIN, f32::max))
        .collect();
    let flap = tip_z.iter().cloned().fold(f32::MIN, f32::max) - tip_z.iter().cloned().fold(f32::MAX, f32::min);
    assert!(flap > 0.05, "the wings flap ({flap} m)");
    assert!(fly.contacts.iter().flatten().all(|c| !c));
}

#[test]
fn genomes_round_trip_through_json() {
    let g = genome(Template::Herbivore, 3);
    let text = serde_json::to_string(&g).unwrap();
    assert!(text.contains("\"template\":\"herbivore\"") && text.contains("\"leg_front_left\""));
    // serde_json parses floats to within an ulp (exact needs its float_roundtrip feature).
    let back: Genome = serde_json::from_str(&text).unwrap();
    let names = |g: &Genome| g.root.walk().iter().map(|n| (n.name.clone(), n.kind)).collect::<Vec<_>>();
    assert_eq!(names(&back), names(&g));
    let (p, q) = (back.build().cage.positions, g.build().cage.positions);
    assert!(p.iter().zip(&q).all(|(a, b)| a.distance(*b) < 1e-6));
}

#[test]
fn parameters_far_out_of_range_still_build_finite_creatures() {
    // Validation reports such values; the build clamps every part parameter, so it never
    // produces NaNs or panics whatever it is given.
    for template in Template::ALL {
        for extreme in [-5.0, 0.0, 50.0] {
            let mut table = serde_json::to_value(TemplateParams::defaults(template)).unwrap();
            for (_, fields) in table.as_object_mut().unwrap() {
                for (_, v) in fields.as_object_mut().unwrap() {
                    if v.is_f64() {
                        *v = serde_json::json!(extreme);
                    }
                }
            }
            let params: TemplateParams = serde_json::from_value(table).unwrap();
            assert!(!violations(&params).0.is_empty());
            let c = Genome::sample(template, &params, Seed(1)).unwrap().build();
            assert!(c.cage.positions.iter().all(|p| p.is_finite()), "{template} at {extreme}");
            assert!(c.skin.weights.iter().all(|w| w.is_finite()), "{template} at {extreme}");
            let anim = animate(&c, Gait::Walk, (0, 3), 24.0, 1.0, &|_| 0.0, &[]);
            assert!(anim.samples.iter().all(|p| p.rotations.iter().all(|q| q.is_finite())), "{template} at {extreme}");
        }
    }
}

/// Blender names bones by a joint path's last element: those must differ within a skeleton.
#[test]
fn joint_names_end_uniquely() {
    for template in Template::ALL {
        for seed in 0..4 {
            let c = Genome::sample(template, &TemplateParams::defaults(template), Seed(seed)).unwrap().build();
            let mut tails: Vec<&str> = c.skeleton.joints.iter().map(|j| j.name.rsplit('/').next().unwrap()).collect();
            tails.sort_unstable();
            let n = tails.len();
            tails.dedup();
            assert_eq!(tails.len(), n, "{template:?} seed {seed}: repeated joint names");
        }
    }
}
