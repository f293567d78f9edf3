//! Brain and honeycomb corals: Gray-Scott reaction-diffusion ([`gray_scott`]) on an
//! icosphere's vertex graph, read onto a lumpy dome (the same icosphere deformed radially, so
//! each dome vertex lies over the sphere vertex of the same index) and displaced along the
//! dome's normals by the substrate field A: where the catalyst B took hold, A is low and the
//! surface sinks.
//!
//! The kill rate sits on or just inside the saddle-node line of the Gray-Scott system,
//! k = sqrt(f) / 2 - f (the supplement prints it with f and k swapped; Infinigen's code and the
//! Gray-Scott literature have it this way round): on it the pattern grows into meandering
//! grooves (brain coral, genus Diploria); 0.001 inside it, into a net around round pits
//! (honeycomb coral, genera Favia and Mussismilia).

use std::f32::consts::TAU;

use glam::Vec3;
use rand::RngExt;
use serde::{Deserialize, Serialize};
use strata_core::preset::Params;
use strata_core::{Rng, Seed};
use strata_mesh::TriMesh;
use strata_plants::{Detail, Plant, Species};

use super::gray_scott::{self, Graph, Rates};
use super::look;
use super::noise;
use strata_assets::icosphere::{icosphere, vertex_count};

/// Subdivisions of the simulated sphere (10,242 vertices) and of the Near body; Far reads
/// the field on the sphere one level coarser (a quarter of the faces).
const LEVELS: u32 = 5;

/// Table 7's "Reaction Diffusion Coral" parameters, the groove depth and the size.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct ReactionDiffusionParams {
    /// waves whose near-zero sum seeds the catalyst B
    #[param(range = 1..=200)]
    pub bump_count: i64,
    /// how near zero that sum must be (wider seeds)
    #[param(range = 0.005..=0.3)]
    pub bump_stride: f64,
    /// reaction-diffusion steps
    #[param(range = 100..=2000)]
    pub timesteps: i64,
    /// time step of each reaction-diffusion step
    #[param(range = 0.2..=1.0)]
    pub step_size: f64,
    /// diffusion rate of the substrate A
    #[param(range = 0.01..=0.14)]
    pub diffusion_a: f64,
    /// diffusion rate of the catalyst B
    #[param(range = 0.005..=0.07)]
    pub diffusion_b: f64,
    /// feed rate f of the substrate
    #[param(range = 0.02..=0.08)]
    pub feed_rate: f64,
    /// kill rate k of the catalyst
    #[param(range = 0.045..=0.07)]
    pub kill_rate: f64,
    /// relative noise on the field
    #[param(range = 0.0..=0.2)]
    pub perturbation_scale: f64,
    /// smoothing of the field before it displaces
    #[param(range = 0.0..=1.0)]
    pub smooth_scale: f64,
    /// groove depth over the dome's radius
    #[param(range = 0.01..=0.12)]
    pub groove_depth: f64,
    /// largest extent of the coral (across or up), metres
    #[param(range = 0.1..=1.0, unit = "m")]
    pub size: f64,
}

/// The kill rate on the saddle-node line for feed rate `f`.
fn saddle_node_kill(f: f64) -> f64 {
    f.sqrt() / 2.0 - f
}

pub fn brain() -> Species<ReactionDiffusionParams> {
    let feed_rate = 0.055;
    Species {
        name: "brain_coral",
        class: "coral",
        description: "a brain coral: a dome with meandering grooves grown by reaction-diffusion",
        params: ReactionDiffusionParams {
            bump_count: 100,
            bump_stride: 0.06,
            timesteps: 1000,
            step_size: 1.0,
            diffusion_a: 0.04,
            diffusion_b: 0.02,
            feed_rate,
            kill_rate: saddle_node_kill(feed_rate),
            perturbation_scale: 0.05,
            smooth_scale: 0.5,
            groove_depth: 0.05,
            size: 0.4,
        },
        build,
    }
}

pub fn honeycomb() -> Species<ReactionDiffusionParams> {
    let feed_rate = 0.07;
    Species {
        name: "honeycomb_coral",
        class: "coral",
        description: "a honeycomb coral: a dome pitted with a net of cells grown by reaction-diffusion",
        params: ReactionDiffusionParams {
            bump_count: 5,
            bump_stride: 0.1,
            timesteps: 1000,
            step_size: 1.0,
            diffusion_a: 0.02,
            diffusion_b: 0.01,
            feed_rate,
            kill_rate: saddle_node_kill(feed_rate) - 0.001,
            perturbation_scale: 0.05,
            smooth_scale: 0.5,
            groove_depth: 0.06,
            size: 0.35,
        },
        build,
    }
}

/// The catalyst's seeds: 1 where a sum of `count` plane waves over the sphere (random
/// directions and frequencies) is within `stride` of zero, else 0: thin curves for many waves
/// and a small stride, broad patches for few waves and a wide one.
fn seeds(sphere: &[Vec3], count: u32, stride: f32, rng: &mut Rng) -> Vec<f32> {
    let waves: Vec<(Vec3, f32)> = (0..count)
        .map(|_| {
            let z = 2.0 * rng.random::<f32>() - 1.0;
            let (s, c) = libm::sincosf(TAU * rng.random::<f32>());
            let r = libm::sqrtf((1.0 - z * z).max(0.0));
            (Vec3::new(r * c, r * s, z) * (8.0 + 24.0 * rng.random::<f32>()), TAU * rng.random::<f32>())
        })
        .collect();
    let norm = 1.0 / libm::sqrtf(count as f32);
    sphere
        .iter()
        .map(|&p| {
            let sum: f32 = waves.iter().map(|&(k, phase)| libm::cosf(k.dot(p) + phase)).sum();
            if (sum * norm).abs() < stride { 1.0 } else { 0.0 }
        })
        .collect()
}

/// The dome over unit direction `d`: lumpy in radius, lower than wide, with a flattened base.
fn dome(d: Vec3, salt: u32, squash: f32) -> Vec3 {
    let r = 1.0 + 0.1 * noise::value(salt, d * 1.3) + 0.03 * noise::value(salt ^ 7, d * 3.1);
    let p = d * r;
    Vec3::new(p.x, p.y, if p.z > 0.0 { p.z * squash } else { p.z * 0.15 })
}

/// The grown field A on the simulated sphere's vertices, normalised to 0 (deepest groove)
/// to 1 (crest), and the steps spent.
pub fn grown_field(p: &ReactionDiffusionParams, seed: Seed) -> (Vec<f32>, u32) {
    let p = &p.clamped();
    let sphere = icosphere(LEVELS);
    let graph = Graph::of_triangles(sphere.directions.len(), &sphere.triangles);
    let rates = Rates {
        diffusion_a: p.diffusion_a as f32,
        diffusion_b: p.diffusion_b as f32,
        feed: p.feed_rate as f32,
        kill: p.kill_rate as f32,
        step_size: p.step_size as f32,
    };
    let steps = p.timesteps as u32;
    let mut rng = seed.child("seeds").rng();
    let b = seeds(&sphere.directions, p.bump_count as u32, p.bump_stride as f32, &mut rng);
    let (mut a, _) = gray_scott::simulate(&graph, &rates, b, steps);
    let perturbation = p.perturbation_scale as f32;
    let salt = seed.child("perturbation").0 as u32;
    for (i, v) in a.iter_mut().enumerate() {
        *v *= 1.0 + perturbation * noise::white(salt, i as u32);
    }
    let smooth = p.smooth_scale as f32;
    for _ in 0..2 {
        a = graph.smoothed(&a, smooth);
    }
    let (lo, hi) = a.iter().fold((f32::MAX, f32::MIN), |(lo, hi), &v| (lo.min(v), hi.max(v)));
    let span = (hi - lo).max(1e-6);
    (a.into_iter().map(|v| (v - lo) / span).collect(), steps)
}

fn build(p: &ReactionDiffusionParams, seed: Seed, detail: Detail) -> Plant {
    let p = &p.clamped();
    let (field, _) = grown_field(p, seed);
    let levels = if detail == Detail::Near { LEVELS } else { LEVELS - 1 };
    let sphere = icosphere(levels);
    debug_assert_eq!(sphere.directions.len(), vertex_count(levels));
    let salt = seed.child("dome").0 as u32;
    let squash = 0.55 + 0.25 * seed.child("squash").rng().random::<f32>();
    let body: Vec<Vec3> = sphere.directions.iter().map(|&d| dome(d, salt, squash)).collect();
    let normals = super::sheet::vertex_normals(&body, &sphere.triangles);
    let depth = p.groove_depth as f32;
    // Grooves fade out towards the base, which stays smooth and flat.
    let positions = body
        .iter()
        .zip(&normals)
        .zip(&sphere.directions)
        .enumerate()
        .map(|(i, ((&q, &n), &d))| {
            let fade = ((d.z + 0.15) / 0.3).clamp(0.0, 1.0);
            q + n * depth * (field[i] - 1.0) * fade
        })
        .collect();
    let mesh = TriMesh { positions, triangles: sphere.triangles, ..Default::default() };
    let colour = look::pick_colour(&mut seed.child("colour").rng());
    let size = p.size as f32;
    look::coral(mesh, size, colour, |i, h| 0.7 + 0.3 * field[i] + 0.1 * h)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_pattern_runs_its_steps_and_forms() {
        for species in [brain(), honeycomb()] {
            let (field, steps) = grown_field(&species.params, Seed(2));
            assert_eq!(steps as i64, species.params.timesteps);
            assert!(steps <= *ReactionDiffusionParams::TIMESTEPS.end() as u32);
            // A pattern, not a uniform state: a good share of the sphere on either side.
            let low = field.iter().filter(|&&v| v < 0.5).count() as f32 / field.len() as f32;
            assert!((0.1..=0.9).contains(&low), "{}: {low} of the sphere in the grooves", species.name);
        }
    }
}
