//! Cauliflower coral (genus Pocillopora): a solid grown by Kobayashi's dendritic
//! solidification ([`phase_field`]) from a small column on the sea floor into a noisy
//! temperature field, then meshed where half solid by marching cubes.
//!
//! The grid is 41 x 41 x 31 nodes (x, y in -1..1, z in 0..1.5, 20 nodes per unit), at most
//! [`STEP_BUDGET`] steps. Near meshes at the grid's spacing, Far at 2.25 times it (under a quarter of the faces).

use std::ops::RangeInclusive;

use glam::Vec3;
use rand::RngExt;
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::{Params, Visitor, clamp_count as count, clamp_real as real};
use strata_mesh::{UniformGrid, uniform_marching_cubes};
use strata_plants::{Detail, Plant, Species};

use super::look;
use super::phase_field::{self, Field, Kobayashi};
use super::{noise, sheet};

/// Most phase-field steps, whatever the parameters.
pub const STEP_BUDGET: u32 = 600;
const NODES_PER_UNIT: f32 = 20.0;
const HALF_WIDTH: f32 = 1.0;
const HEIGHT: f32 = 1.5;

const TIMESTEPS: RangeInclusive<i64> = 50..=STEP_BUDGET as i64;
const KILL_RATE: RangeInclusive<f64> = 0.5..=3.0;
const STEP_SIZE: RangeInclusive<f64> = 0.0001..=0.0006;
const TAU: RangeInclusive<f64> = 0.0002..=0.0006;
const EPS: RangeInclusive<f64> = 0.005..=0.02;
const ALPHA: RangeInclusive<f64> = 0.5..=1.0;
const GAMMA: RangeInclusive<f64> = 5.0..=20.0;
const EQUILIBRIUM_TEMPERATURE: RangeInclusive<f64> = 0.5..=1.5;
const SIZE: RangeInclusive<f64> = 0.1..=1.0;

/// Table 7's "Laplacian Coral" parameters and the size.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LaplacianParams {
    pub timesteps: i64,
    pub kill_rate: f64,
    pub step_size: f64,
    pub tau: f64,
    pub eps: f64,
    pub alpha: f64,
    pub gamma: f64,
    pub equilibrium_temperature: f64,
    pub size: f64,
}

impl Default for LaplacianParams {
    fn default() -> Self {
        LaplacianParams {
            timesteps: 300,
            kill_rate: 2.0,
            step_size: 0.0004,
            tau: 0.0003,
            eps: 0.01,
            alpha: 0.9,
            gamma: 10.0,
            equilibrium_temperature: 1.0,
            size: 0.3,
        }
    }
}

impl Params for LaplacianParams {
    fn visit(&self, v: &mut dyn Visitor) {
        v.integer("timesteps", self.timesteps, TIMESTEPS, "phase-field steps (forward Euler)");
        v.number("kill_rate", self.kill_rate, KILL_RATE, "latent heat k released where the solid grows");
        v.number("step_size", self.step_size, STEP_SIZE, "time step (cut where it would be unstable)");
        v.number("tau", self.tau, TAU, "relaxation time of the solid fraction");
        v.number("eps", self.eps, EPS, "interface thickness: the solid front's smoothing");
        v.number("alpha", self.alpha, ALPHA, "strength of the undercooling's drive on the front");
        v.number("gamma", self.gamma, GAMMA, "steepness of that drive in the temperature");
        v.number("equilibrium_temperature", self.equilibrium_temperature, EQUILIBRIUM_TEMPERATURE, "melting point");
        v.number("size", self.size, SIZE, "largest extent of the coral (across or up), metres");
    }
}

pub fn species() -> Species<LaplacianParams> {
    Species {
        name: "cauliflower_coral",
        class: "coral",
        description: "a cauliflower coral: warty lobes grown by dendritic (Laplacian) growth",
        params: LaplacianParams::default(),
        build,
    }
}

/// The starting state: a small column of solid on the floor, at the melting point, in a
/// temperature field of white noise about zero (undercooled).
fn initial(dims: [usize; 3], cell: f32, origin: Vec3, equilibrium: f32, seed: Seed) -> (Vec<f32>, Vec<f32>) {
    let mut rng = seed.rng();
    let (cx, cy) = (0.4 * rng.random::<f32>() - 0.2, 0.4 * rng.random::<f32>() - 0.2);
    let (wx, wy) = (0.5 + 0.5 * rng.random::<f32>(), 0.5 + 0.5 * rng.random::<f32>());
    let wz = 0.1 + 0.1 * rng.random::<f32>();
    let salt = rng.random::<u32>();
    let n = dims.iter().product::<usize>();
    let (mut a, mut b) = (vec![0.0f32; n], vec![0.0f32; n]);
    for i in 0..n {
        let node = [i % dims[0], (i / dims[0]) % dims[1], i / (dims[0] * dims[1])];
        let p = origin + Vec3::new(node[0] as f32, node[1] as f32, node[2] as f32) * cell;
        let inside = wx * (p.x - cx) * (p.x - cx) + wy * (p.y - cy) * (p.y - cy) + wz * p.z * p.z;
        let (u, v, w) = (
            noise::white(salt, 3 * i as u32),
            noise::white(salt, 3 * i as u32 + 1),
            noise::white(salt, 3 * i as u32 + 2),
        );
        a[i] = if inside < 0.04 { 0.9 + 0.1 * v } else { 0.01 * (u + 1.0) };
        b[i] = if inside < 0.06 { equilibrium } else { w };
    }
    (a, b)
}

/// The grown solid for clamped parameters.
pub fn grown(p: &LaplacianParams, seed: Seed) -> Field {
    let model = Kobayashi {
        steps: count(p.timesteps, TIMESTEPS),
        latent_heat: real(p.kill_rate, KILL_RATE),
        step_size: real(p.step_size, STEP_SIZE),
        tau: real(p.tau, TAU),
        eps: real(p.eps, EPS),
        alpha: real(p.alpha, ALPHA),
        gamma: real(p.gamma, GAMMA),
        equilibrium: real(p.equilibrium_temperature, EQUILIBRIUM_TEMPERATURE),
    };
    let cell = 1.0 / NODES_PER_UNIT;
    let across = (2.0 * HALF_WIDTH * NODES_PER_UNIT) as usize + 1;
    let dims = [across, across, (HEIGHT * NODES_PER_UNIT) as usize + 1];
    let origin = Vec3::new(-HALF_WIDTH, -HALF_WIDTH, 0.0);
    let start = initial(dims, cell, origin, model.equilibrium, seed.child("initial"));
    let column = start.0.clone();
    let mut field = phase_field::grow(&model, dims, cell, origin, start);
    // A solid that melted away entirely (too warm a sea) leaves its starting column.
    if field.solid.iter().all(|&v| v < 0.55) {
        field.solid = column;
    }
    field
}

fn build(p: &LaplacianParams, seed: Seed, detail: Detail) -> Plant {
    let field = grown(p, seed);
    let cell = field.cell * if detail == Detail::Near { 1.0 } else { 2.25 };
    // One cell of margin past the grid on every side, where the solid is zero: closed.
    let low = field.origin - Vec3::splat(cell);
    let high = field.origin + Vec3::new(2.0 * HALF_WIDTH, 2.0 * HALF_WIDTH, HEIGHT) + Vec3::splat(cell);
    let dims = ((high - low) / cell).ceil().as_uvec3().to_array().map(|d| d + 1);
    let grid = UniformGrid { origin: low, cell, dims };
    // Scaled under a cell so that no block is ever skipped as far from the surface; kept off
    // zero so that no mesh vertex lands exactly on a grid node.
    let level = |q: Vec3| {
        let v = (0.5 - field.sample(q)) * 0.5 * cell;
        if v.abs() < 1e-4 * cell { 1e-4 * cell * if v < 0.0 { -1.0 } else { 1.0 } } else { v }
    };
    let mut mesh = uniform_marching_cubes(&grid, 8, &level).mesh;
    // A few smoothing passes take the grid's terraces off the lobes (the mesh is closed, so
    // every vertex is smoothed over all its neighbours).
    sheet::smooth(&mut mesh.positions, &mesh.triangles, 3, 0.5);
    let colour = look::pick_colour(&mut seed.child("colour").rng());
    let salt = seed.child("mottle").0 as u32;
    let mottle: Vec<f32> = mesh.positions.iter().map(|&q| 0.06 * noise::value(salt, q * 6.0)).collect();
    look::coral(mesh, real(p.size, SIZE), colour, |i, h| 0.75 + 0.3 * h + mottle[i])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn growth_keeps_to_its_budget_and_grows_a_solid() {
        let p = LaplacianParams { timesteps: 10_000, step_size: 1.0, ..LaplacianParams::default() };
        let field = grown(&p, Seed(3));
        assert_eq!(field.steps, STEP_BUDGET);
        // The time step was cut to a stable one; the solid stayed bounded.
        assert!(field.step_size <= *STEP_SIZE.end() as f32);
        assert!(field.solid.iter().all(|v| v.is_finite() && (-0.1..=1.1).contains(v)));
        let solid = field.solid.iter().filter(|&&v| v > 0.5).count();
        let seed_nodes = 400; // about the starting column's nodes
        assert!(solid > 10 * seed_nodes, "{solid} solid nodes");
        assert!(solid < field.solid.len() / 2, "{solid} of {} nodes solid", field.solid.len());
    }
}
