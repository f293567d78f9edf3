//! What acts on the water besides pressure and gravity along the bed: inflows, the bed's
//! drag (turbulent Manning friction, a laminar viscous drag and a yield stress), and
//! vorticity confinement. Each treats cells independently, rows in parallel.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::ShallowWater;
use super::flux::{VELOCITY_DEPTH, velocity};

/// An inflow: `discharge` m^3/s shared over cells by weight, entering at `velocity` m/s.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Source {
    /// (cell index, weight); weights need not sum to 1.
    pub cells: Vec<(usize, f64)>,
    pub discharge: f64,
    pub velocity: (f64, f64),
}

pub(super) fn add_sources(sw: &mut ShallowWater, dt: f64) {
    let area = sw.grid.cell * sw.grid.cell;
    for s in &sw.sources {
        let total: f64 = s.cells.iter().map(|c| c.1).sum();
        if total <= 0.0 {
            continue;
        }
        for &(k, w) in &s.cells {
            let dh = s.discharge * dt * w / (total * area);
            sw.state.h[k] += dh;
            sw.state.hu[k] += dh * s.velocity.0;
            sw.state.hv[k] += dh * s.velocity.1;
        }
    }
}

/// Implicit in the velocity, so stable at any step: Manning's `g n^2 |u| / h^(4/3)`, the
/// laminar `3 nu / h^2`, then the yield stress takes `dt tau / h` off the speed (never past 0).
pub(super) fn bed_drag(sw: &mut ShallowWater, dt: f64) {
    let n2 = sw.params.manning * sw.params.manning;
    let nu = sw.params.kinematic_viscosity();
    let tau = sw.params.yield_stress;
    let nx = sw.grid.nx;
    let h = &sw.state.h;
    sw.state.hu.par_chunks_mut(nx).zip(sw.state.hv.par_chunks_mut(nx)).enumerate().for_each(|(j, (hu, hv))| {
        for i in 0..nx {
            let d = h[j * nx + i];
            if d <= VELOCITY_DEPTH {
                continue;
            }
            let (u, v) = (velocity(d, hu[i]), velocity(d, hv[i]));
            let speed = u.hypot(v);
            let rate = super::G * n2 * speed / libm::pow(d, 4.0 / 3.0) + 3.0 * nu / (d * d);
            let mut scale = 1.0 / (1.0 + dt * rate);
            if tau > 0.0 && speed > 0.0 {
                scale *= ((speed * scale - dt * tau / d) / (speed * scale)).max(0.0);
            }
            hu[i] *= scale;
            hv[i] *= scale;
        }
    });
}

/// Vorticity confinement (Fedkiw, Stam & Jensen 2001) on the depth-averaged velocity: a force
/// `eps dx (N x w)` that spins eddies back up where the first-order scheme smears them.
pub(super) fn confine_vorticity(sw: &mut ShallowWater, dt: f64) {
    let g = sw.grid;
    let (nx, ny, dx) = (g.nx, g.ny, g.cell);
    // Eddies need water around them: a shallow film or a shoreline keeps its velocity.
    const MIN_DEPTH: f64 = 0.05;
    let wet = |k: usize| sw.state.h[k] > MIN_DEPTH;
    let vel = |k: usize| sw.velocity(k);
    let curl: Vec<f64> = (0..g.len())
        .into_par_iter()
        .map(|k| {
            let (i, j) = (k % nx, k / nx);
            if i == 0 || j == 0 || i + 1 == nx || j + 1 == ny || !wet(k) {
                return 0.0;
            }
            let dvdx = (vel(k + 1).1 - vel(k - 1).1) / (2.0 * dx);
            let dudy = (vel(k + nx).0 - vel(k - nx).0) / (2.0 * dx);
            dvdx - dudy
        })
        .collect();
    let eps = sw.params.vorticity;
    let push: Vec<(f64, f64)> = (0..g.len())
        .into_par_iter()
        .map(|k| {
            let (i, j) = (k % nx, k / nx);
            if i < 2 || j < 2 || i + 2 >= nx || j + 2 >= ny || !wet(k) {
                return (0.0, 0.0);
            }
            let gx = (curl[k + 1].abs() - curl[k - 1].abs()) / (2.0 * dx);
            let gy = (curl[k + nx].abs() - curl[k - nx].abs()) / (2.0 * dx);
            let len = gx.hypot(gy);
            if len < 1e-9 {
                return (0.0, 0.0);
            }
            let (nxv, nyv) = (gx / len, gy / len);
            let h = sw.state.h[k];
            (dt * h * eps * dx * nyv * curl[k], -dt * h * eps * dx * nxv * curl[k])
        })
        .collect();
    for (k, (fu, fv)) in push.into_iter().enumerate() {
        sw.state.hu[k] += fu;
        sw.state.hv[k] += fv;
    }
}
