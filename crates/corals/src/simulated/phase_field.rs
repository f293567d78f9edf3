//! Kobayashi's phase-field model of dendritic solidification, in 3D, by forward Euler on a
//! uniform grid (the supplement's "Laplacian" coral):
//!
//! ```text
//! m     = alpha / pi * atan(gamma * (T_eq - B))
//! dA/dt = (eps^2 lap(A) + A (1 - A) (A - 1/2 + m)) / tau
//! dB/dt = lap(B) + k dA/dt
//! ```
//!
//! A is the solid fraction, B the temperature: solidifying releases latent heat k, which
//! slows the front where it bulges least, so the front splits into warts. The Laplacian is
//! `4 / h^2 (S f - f)` with S the separable [1 2 1] / 4 blur along each axis: isotropic to
//! second order (no cubic bias in the growth), three cheap passes. Walls reflect (no flux).
//! Every pass fills each z-slice from the previous values alone, so threads change nothing.

use glam::Vec3;
use rayon::prelude::*;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Kobayashi {
    pub steps: u32,
    /// Latent heat released by solidifying (the table's "kill rate").
    pub latent_heat: f32,
    pub step_size: f32,
    pub tau: f32,
    pub eps: f32,
    pub alpha: f32,
    pub gamma: f32,
    pub equilibrium: f32,
}

/// The grid: `dims` nodes, spacing `cell`, node (0, 0, 0) at `origin`.
#[derive(Clone, Debug, PartialEq)]
pub struct Field {
    pub dims: [usize; 3],
    pub cell: f32,
    pub origin: Vec3,
    /// Solid fraction per node, x fastest.
    pub solid: Vec<f32>,
    /// Steps taken, and the time step they took after the stability cut.
    pub steps: u32,
    pub step_size: f32,
}

impl Field {
    /// Trilinear solid fraction at `p`; zero outside the grid (so a mesh of it closes).
    pub fn sample(&self, p: Vec3) -> f32 {
        let g = (p - self.origin) / self.cell;
        let [nx, ny, nz] = self.dims.map(|d| d as i64);
        let base = g.floor();
        let f = g - base;
        let (x0, y0, z0) = (base.x as i64, base.y as i64, base.z as i64);
        let mut sum = 0.0;
        for corner in 0..8 {
            let (dx, dy, dz) = (corner & 1, (corner >> 1) & 1, corner >> 2);
            let (x, y, z) = (x0 + dx, y0 + dy, z0 + dz);
            if x < 0 || y < 0 || z < 0 || x >= nx || y >= ny || z >= nz {
                continue;
            }
            let w = |d: i64, t: f32| if d == 1 { t } else { 1.0 - t };
            sum += w(dx, f.x) * w(dy, f.y) * w(dz, f.z) * self.solid[(x + nx * (y + ny * z)) as usize];
        }
        sum
    }
}

/// One [1 2 1] / 4 blur of `from` along `axis` into `to`, the walls reflecting (an end node
/// stands in for its missing neighbour).
fn blur(dims: [usize; 3], axis: usize, from: &[f32], to: &mut [f32]) {
    let [nx, ny, nz] = dims;
    let slab = nx * ny;
    let mix = |lo: f32, mid: f32, hi: f32| 0.25 * (lo + hi) + 0.5 * mid;
    to.par_chunks_mut(slab).enumerate().for_each(|(z, out)| {
        let here = &from[z * slab..][..slab];
        match axis {
            0 => {
                for (o, r) in out.chunks_exact_mut(nx).zip(here.chunks_exact(nx)) {
                    o[0] = mix(r[0], r[0], r[1.min(nx - 1)]);
                    for x in 1..nx - 1 {
                        o[x] = mix(r[x - 1], r[x], r[x + 1]);
                    }
                    o[nx - 1] = mix(r[nx.saturating_sub(2)], r[nx - 1], r[nx - 1]);
                }
            }
            1 => {
                for y in 0..ny {
                    let (lo, mid, hi) = (
                        &here[y.saturating_sub(1) * nx..][..nx],
                        &here[y * nx..][..nx],
                        &here[(y + 1).min(ny - 1) * nx..][..nx],
                    );
                    for (x, o) in out[y * nx..][..nx].iter_mut().enumerate() {
                        *o = mix(lo[x], mid[x], hi[x]);
                    }
                }
            }
            _ => {
                let below = &from[z.saturating_sub(1) * slab..][..slab];
                let above = &from[(z + 1).min(nz - 1) * slab..][..slab];
                for (k, o) in out.iter_mut().enumerate() {
                    *o = mix(below[k], here[k], above[k]);
                }
            }
        }
    });
}

/// S applied to `f`, through the scratch buffer `tmp`, into `out`.
fn smooth3(dims: [usize; 3], f: &[f32], tmp: &mut [f32], out: &mut [f32]) {
    blur(dims, 0, f, out);
    blur(dims, 1, out, tmp);
    blur(dims, 2, tmp, out);
}

/// Grows the solid from `initial` (solid fraction, temperature per node) for `k.steps` steps.
pub fn grow(k: &Kobayashi, dims: [usize; 3], cell: f32, origin: Vec3, initial: (Vec<f32>, Vec<f32>)) -> Field {
    let (mut a, mut b) = initial;
    let n = a.len();
    let lap = 4.0 / (cell * cell);
    // Explicit Euler is stable while each diffusion and the reaction stay under their limits.
    let diffusion = (k.eps * k.eps / k.tau).max(1.0);
    let dt = k.step_size.min(1.8 / (lap * diffusion)).min(1.5 * k.tau);
    let (mut sa, mut sb, mut tmp) = (vec![0.0f32; n], vec![0.0f32; n], vec![0.0f32; n]);
    let (mut na, mut nb) = (vec![0.0f32; n], vec![0.0f32; n]);
    let slab = dims[0] * dims[1];
    for _ in 0..k.steps {
        smooth3(dims, &a, &mut tmp, &mut sa);
        smooth3(dims, &b, &mut tmp, &mut sb);
        na.par_chunks_mut(slab).zip(nb.par_chunks_mut(slab)).enumerate().for_each(|(z, (out_a, out_b))| {
            for (j, (oa, ob)) in out_a.iter_mut().zip(out_b.iter_mut()).enumerate() {
                let i = z * slab + j;
                let (ai, bi) = (a[i], b[i]);
                let phase = ai * (1.0 - ai);
                // The driving force matters only inside the front, where A is between 0 and 1.
                let m = if phase.abs() > 1e-4 {
                    k.alpha / std::f32::consts::PI * libm::atanf(k.gamma * (k.equilibrium - bi))
                } else {
                    0.0
                };
                let da = (k.eps * k.eps * lap * (sa[i] - ai) + phase * (ai - 0.5 + m)) / k.tau;
                *oa = ai + dt * da;
                *ob = bi + dt * (lap * (sb[i] - bi) + k.latent_heat * da);
            }
        });
        std::mem::swap(&mut a, &mut na);
        std::mem::swap(&mut b, &mut nb);
    }
    // Blurred once, so that the mesh of the thin front does not show the grid's steps.
    smooth3(dims, &a, &mut tmp, &mut sa);
    let a = sa;
    Field { dims, cell, origin, solid: a, steps: k.steps, step_size: dt }
}
