//! A dandelion gone to seed, after Infinigen's `DandelionFactory`: a rosette of toothed
//! leaves, a hollow stalk, and on top the seed head (a small core with pappus rays, each
//! ending in a tuft), some seeds already blown away (`random_dropout`).

use std::f32::consts::{PI, TAU};

use glam::Vec3;
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::Params;
use strata_mesh::TriMesh;
use strata_plants::{Detail, Plant, Species, geom};

use crate::assemble::{Measure, fit, part, plant};
use crate::look::{leaf, painted, painted_along, petal, stem};
use crate::paths::{across, curve, heading, keep_above};
use crate::random::{between, signed, unit};

/// The head's top lies in this range (metres).
pub const HEIGHT: (f32, f32) = (0.06, 0.6);

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct DandelionParams {
    /// stalk height, m
    #[param(range = 0.05..=0.5, unit = "m")]
    pub stem_height: f64,
    /// stalk radius, m
    #[param(range = 0.001..=0.006, unit = "m")]
    pub stem_radius: f64,
    /// seed head radius to the tufts, m
    #[param(range = 0.01..=0.05, unit = "m")]
    pub head_radius: f64,
    /// radius of the core the seeds sit on, m
    #[param(range = 0.002..=0.01, unit = "m")]
    pub core_radius: f64,
    /// seeds on a full head (core segments x rings)
    #[param(range = 8..=400)]
    pub seeds: i64,
    /// share of the seeds blown away
    #[param(range = 0.0..=0.9)]
    pub random_dropout: f64,
    /// leaves in the basal rosette
    #[param(range = 0..=16)]
    pub leaves: i64,
    /// leaf length, m
    #[param(range = 0.03..=0.3, unit = "m")]
    pub leaf_length: f64,
    /// teeth along each leaf edge (runcinate)
    #[param(range = 0..=8)]
    pub teeth: i64,
}

pub fn species() -> Species<DandelionParams> {
    Species {
        name: "dandelion",
        class: "flower",
        description: "a dandelion clock: a rosette of toothed leaves and a stalk with a spherical seed head",
        params: DandelionParams {
            stem_height: 0.25,
            stem_radius: 0.0022,
            head_radius: 0.025,
            core_radius: 0.004,
            seeds: 160,
            random_dropout: 0.15,
            leaves: 7,
            leaf_length: 0.14,
            teeth: 4,
        },
        build,
    }
}

/// A closed ball of `radius` at `centre`: rings between two poles.
fn ball(centre: Vec3, radius: f32, rings: usize, sides: usize) -> TriMesh {
    let all: Vec<Vec<Vec3>> = (1..rings)
        .map(|i| {
            let (s, c) = libm::sincosf(PI * i as f32 / rings as f32);
            (0..sides)
                .map(|k| {
                    let (sa, ca) = libm::sincosf(TAU * k as f32 / sides as f32);
                    centre + radius * Vec3::new(s * ca, s * sa, -c)
                })
                .collect()
        })
        .collect();
    geom::loft(&all, Some(centre - Vec3::Z * radius), Some(centre + Vec3::Z * radius))
}

fn build(p: &DandelionParams, seed: Seed, detail: Detail) -> Plant {
    let p = &p.clamped();
    let stem_height = p.stem_height as f32;
    let stem_radius = p.stem_radius as f32;
    let core_radius = p.core_radius as f32;
    let head_radius = (p.head_radius as f32).max(2.0 * core_radius);
    let seeds = p.seeds as u32;
    let dropout = p.random_dropout as f32;
    let leaves = p.leaves as u32;
    let leaf_length = p.leaf_length as f32;
    let teeth = p.teeth as u32 as f32;
    let near = detail == Detail::Near;
    let mut rng = seed.rng();

    // The stalk bows a little; the head sits at its tip.
    let lean = 0.15 * signed(&mut rng);
    let azimuth = TAU * unit(&mut rng);
    let segments = if near { 6 } else { 2 };
    let stalk = curve(Vec3::ZERO, stem_height, segments, |t| heading(azimuth, lean * t));
    let top = *stalk.last().expect("a stalk");
    let green = Vec3::new(0.06, 0.15, 0.04);
    let stalk_mesh = geom::tube(&stalk, &vec![stem_radius; stalk.len()], if near { 8 } else { 4 }, false);

    let (rings, sides) = if near { (6, 8) } else { (3, 4) };
    let core = painted(ball(top, core_radius, rings, sides), Vec3::new(0.35, 0.28, 0.15));

    // Seeds on a Fibonacci sphere (all but the bottom, where the stalk is); Far keeps a
    // quarter of them, rays twice as wide and without tufts.
    let white = Vec3::new(0.82, 0.82, 0.78);
    let mut pappus = TriMesh::default();
    let step = if near { 1 } else { 4 };
    let widen = if near { 1.0 } else { 2.0 };
    for i in (0..seeds).step_by(step) {
        let mut r = seed.child("seed").index(i as u64).rng();
        if unit(&mut r) < dropout {
            continue;
        }
        let z = 1.0 - 1.85 * (i as f32 + 0.5) / seeds as f32;
        let ring = libm::sqrtf((1.0 - z * z).max(0.0));
        let (s, c) = libm::sincosf(2.399_963 * i as f32);
        let dir = Vec3::new(ring * c, ring * s, z);
        let from = top + dir * core_radius;
        let tip = top + dir * head_radius;
        let side = dir.any_orthonormal_vector();
        let width = 0.0005 * widen;
        geom::append(&mut pappus, &geom::ribbon(&[from, tip], |_| width, |_| side, 0.0, 1));
        if near {
            // The tuft: short hairs fanned out from the ray's tip.
            for h in 0..3 {
                let out = (dir
                    + 0.8
                        * (side * libm::cosf(TAU * h as f32 / 3.0)
                            + dir.cross(side) * libm::sinf(TAU * h as f32 / 3.0)))
                .normalize();
                let hair = [tip, tip + out * 0.25 * head_radius];
                geom::append(
                    &mut pappus,
                    &geom::ribbon(&hair, |t| 0.0008 * (1.0 - 0.5 * t), |_| dir.cross(out).normalize_or(side), 0.0, 1),
                );
            }
        }
    }
    let pappus = painted(pappus, white);

    // The rosette: toothed leaves lying out from the base.
    let mut blades = TriMesh::default();
    let leaf_step = if near { 1 } else { 2 };
    let (leaf_segments, leaf_across) = if near { (12, 2) } else { (3, 1) };
    for l in (0..leaves).step_by(leaf_step) {
        let mut r = seed.child("leaf").index(l as u64).rng();
        let a = TAU * (l as f32 + 0.4 * signed(&mut r)) / leaves.max(1) as f32;
        let length = leaf_length * between(&mut r, 0.7, 1.15);
        let rise = between(&mut r, 0.25, 0.6);
        let mut path =
            curve(Vec3::ZERO, length, leaf_segments, |t| heading(a, std::f32::consts::FRAC_PI_2 - rise * (1.0 - t)));
        keep_above(&mut path, 0.0);
        let width = 0.22 * length * if near { 1.0 } else { 1.6 };
        let profile = |t: f32| {
            let body = libm::sinf(PI * libm::powf(t, 0.8));
            let tooth = if near && teeth > 0.0 { 0.55 + 0.45 * libm::fabsf(libm::sinf(teeth * PI * t)) } else { 1.0 };
            width * body * tooth
        };
        let blade = geom::ribbon(&path, profile, |_| across(a), 0.2, leaf_across);
        geom::append(&mut blades, &painted_along(blade, green * 0.8, green * 1.2));
    }
    let mut plant = plant([
        part("Stem", stem(green), false, painted(stalk_mesh, green)),
        part("Leaves", leaf(green), true, blades),
        part("Center", stem(Vec3::new(0.35, 0.28, 0.15)), false, core),
        part("Pappus", petal(white), true, pappus),
    ]);
    fit(&mut plant, Measure::Height, HEIGHT.0, HEIGHT.1);
    plant
}
