//! The liquid surface of one frame as a triangle mesh: a vertex at every cell centre of the
//! wet region and its ring, two triangles per 2x2 block of cells with any wet one. The
//! topology follows the water from frame to frame.
//!
//! A dry corner of a wet block sits at the wet neighbours' level where the bed there is above
//! it (the bank hides it), and just under its own bed otherwise, so the surface always meets
//! the ground at the shoreline instead of ending in the air.

use glam::{DVec2, Vec3};
use strata_mesh::TriMesh;

use crate::Grid;

/// Deeper than this a cell is wet, m.
pub const WET_DEPTH: f64 = 0.01;
/// How far under its own bed a dry corner is pulled, m.
const UNDER_BED: f64 = 0.05;

/// One frame of the flow, per cell: depth (m) and velocity (m/s).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FlowFrame {
    pub h: Vec<f32>,
    pub u: Vec<f32>,
    pub v: Vec<f32>,
}

impl FlowFrame {
    pub fn of(sw: &crate::ShallowWater) -> FlowFrame {
        let n = sw.grid.len();
        let (mut u, mut v) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for k in 0..n {
            let (a, b) = sw.velocity(k);
            u.push(a as f32);
            v.push(b as f32);
        }
        FlowFrame { h: sw.state.h.iter().map(|&h| h as f32).collect(), u, v }
    }

    pub fn is_wet(&self, k: usize) -> bool {
        f64::from(self.h[k]) > WET_DEPTH
    }
}

/// The surface mesh, with per-vertex velocities (the water's, m/s, including the vertical
/// motion of a point carried along the sloping surface) and a `foam` attribute in 0..1.
pub struct Surface {
    pub mesh: TriMesh,
    pub velocities: Vec<Vec3>,
}

/// `foam`: per cell, 0..1 (whitewater cover), carried into the mesh's `foam` attribute.
pub fn surface(grid: &Grid, bed: &[f64], frame: &FlowFrame, foam: &[f32]) -> Surface {
    let (nx, ny) = (grid.nx, grid.ny);
    let level = |k: usize| bed[k] + f64::from(frame.h[k]);
    // Which cells are corners of a drawn block.
    let mut used = vec![false; grid.len()];
    let mut blocks = Vec::new();
    for j in 0..ny - 1 {
        for i in 0..nx - 1 {
            let corners = [grid.index(i, j), grid.index(i + 1, j), grid.index(i + 1, j + 1), grid.index(i, j + 1)];
            if corners.iter().any(|&k| frame.is_wet(k)) {
                corners.iter().for_each(|&k| used[k] = true);
                blocks.push(corners);
            }
        }
    }
    let mut vertex = vec![u32::MAX; grid.len()];
    let mut mesh = TriMesh::default();
    let mut velocities = Vec::new();
    let mut foam_attr = Vec::new();
    for k in (0..grid.len()).filter(|&k| used[k]) {
        let (i, j) = (k % nx, k / nx);
        let z = if frame.is_wet(k) { level(k) } else { dry_corner_level(grid, bed, frame, i, j) };
        let c = grid.centre(i, j);
        vertex[k] = mesh.positions.len() as u32;
        mesh.positions.push(Vec3::new(c.x as f32, c.y as f32, z as f32));
        let (u, v) = (frame.u[k], frame.v[k]);
        let slope = surface_slope(grid, bed, frame, i, j);
        let w = (f64::from(u) * slope.x + f64::from(v) * slope.y) as f32;
        velocities.push(if frame.is_wet(k) { Vec3::new(u, v, w) } else { Vec3::ZERO });
        foam_attr.push(foam.get(k).copied().unwrap_or(0.0));
    }
    for [a, b, c, d] in blocks {
        let [a, b, c, d] = [vertex[a], vertex[b], vertex[c], vertex[d]];
        mesh.triangles.push([a, b, c]);
        mesh.triangles.push([a, c, d]);
    }
    mesh.attributes.push(("foam".to_owned(), foam_attr));
    mesh.compute_normals();
    Surface { mesh, velocities }
}

/// A dry corner: at the mean level of its wet neighbours, but never above its own bed less
/// `UNDER_BED` (so it stays out of sight under the bank it lies on).
fn dry_corner_level(grid: &Grid, bed: &[f64], frame: &FlowFrame, i: usize, j: usize) -> f64 {
    let k = grid.index(i, j);
    let (mut sum, mut n) = (0.0, 0);
    for (di, dj) in [(-1i64, -1i64), (0, -1), (1, -1), (-1, 0), (1, 0), (-1, 1), (0, 1), (1, 1)] {
        let (a, b) = (i as i64 + di, j as i64 + dj);
        if a < 0 || b < 0 || a >= grid.nx as i64 || b >= grid.ny as i64 {
            continue;
        }
        let q = grid.index(a as usize, b as usize);
        if frame.is_wet(q) {
            sum += bed[q] + f64::from(frame.h[q]);
            n += 1;
        }
    }
    let own = bed[k] - UNDER_BED;
    if n == 0 { own } else { (sum / f64::from(n)).min(own) }
}

/// The water surface's gradient at a cell (central differences over wet neighbours).
fn surface_slope(grid: &Grid, bed: &[f64], frame: &FlowFrame, i: usize, j: usize) -> DVec2 {
    let eta = |i: usize, j: usize| {
        let k = grid.index(i, j);
        frame.is_wet(k).then(|| bed[k] + f64::from(frame.h[k]))
    };
    let diff = |lo: Option<f64>, hi: Option<f64>, span: f64| match (lo, hi) {
        (Some(a), Some(b)) => (b - a) / span,
        _ => 0.0,
    };
    let dx = grid.cell;
    let gx =
        diff(if i > 0 { eta(i - 1, j) } else { None }, if i + 1 < grid.nx { eta(i + 1, j) } else { None }, 2.0 * dx);
    let gy =
        diff(if j > 0 { eta(i, j - 1) } else { None }, if j + 1 < grid.ny { eta(i, j + 1) } else { None }, 2.0 * dx);
    DVec2::new(gx, gy)
}
