//! Cauliflower coral (genus Pocillopora): a solid grown by Kobayashi's dendritic
//! solidification ([`phase_field`]) from a small column on the sea floor into a noisy
//! temperature field, then meshed where half solid by marching cubes.
//!
//! The grid is 41 x 41 x 31 nodes (x, y in -1..1, z in 0..1.5, 20 nodes per unit), at most
//! [`STEP_BUDGET`] steps. Near meshes at the grid's spacing, Far at 2.25 times it (under a quarter of the faces).

use glam::Vec3;
use rand::RngExt;
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::Params;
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

/// Table 7's "Laplacian Coral" parameters and the size.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
pub struct LaplacianParams {
    /// phase-field steps (forward Euler)
    #[param(range = 50..=STEP_BUDGET as i64, default = 300)]
    pub timesteps: i64,
    /// latent heat k released where the solid grows
    #[param(range = 0.5..=3.0, default = 2.0)]
    pub kill_rate: f64,
    /// time step (cut where it would be unstable)
    #[param(range = 0.0001..=0.0006, default = 0.0004)]
    pub step_size: f64,
    /// relaxation time of the solid fraction
    #[param(range = 0.0002..=0.0006, default = 0.0003)]
    pub tau: f64,
    /// interface thickness: the solid front's smoothing
    #[param(range = 0.005..=0.02, default = 0.01)]
    pub eps: f64,
    /// strength of the undercooling's drive on the front
    #[param(range = 0.5..=1.0, default = 0.9)]
    pub alpha: f64,
    /// steepness of that drive in the temperature
    #[param(range = 5.0..=20.0, default = 10.0)]
    pub gamma: f64,
    /// melting point
    #[param(range = 0.5..=1.5, default = 1.0)]
    pub equilibrium_temperature: f64,
    /// largest extent of the coral (across or up), metres
    #[param(range = 0.1..=1.0, default = 0.3, unit = "m")]
    pub size: f64,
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
    let p = &p.clamped();
    let model = Kobayashi {
        steps: p.timesteps as u32,
        latent_heat: p.kill_rate as f32,
        step_size: p.step_size as f32,
        tau: p.tau as f32,
        eps: p.eps as f32,
        alpha: p.alpha as f32,
        gamma: p.gamma as f32,
        equilibrium: p.equilibrium_temperature as f32,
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
    let p = &p.clamped();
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
    look::coral(mesh, p.size as f32, colour, |i, h| 0.75 + 0.3 * h + mottle[i])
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
        assert!(field.step_size <= *LaplacianParams::STEP_SIZE.end() as f32);
        assert!(field.solid.iter().all(|v| v.is_finite() && (-0.1..=1.1).contains(v)));
        let solid = field.solid.iter().filter(|&&v| v > 0.5).count();
        let seed_nodes = 400; // about the starting column's nodes
        assert!(solid > 10 * seed_nodes, "{solid} solid nodes");
        assert!(solid < field.solid.len() / 2, "{solid} of {} nodes solid", field.solid.len());
    }
}
