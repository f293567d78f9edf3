//! Fire and smoke on a voxel grid by stable fluids (Stam 1999): semi-Lagrangian advection,
//! buoyancy from temperature against the smoke's weight, a burning fuel that heats the gas and
//! leaves smoke, vorticity confinement (stronger in the flame), wind, a turbulence of
//! seeded noise, and a pressure projection by a fixed number of Jacobi sweeps.
//!
//! Determinism: every pass reads the previous arrays and writes a new one by index, z slabs
//! in parallel; nothing sums across threads. Fields are stored x fastest,
//! `i + nx * (j + ny * k)`, as OpenVDB dense grids are handed over.

use glam::DVec3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use strata_core::Seed;

use crate::FluidError;

/// Table 5's fire and smoke parameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SmokeParams {
    /// Hottest gas, K: the blackbody temperature of temperature 1.
    pub max_temp: f64,
    /// Heat a unit of burnt fuel gives the gas (temperature per unit).
    pub gas_heat: f64,
    /// Upward acceleration per unit temperature, m/s^2.
    pub buoyancy: f64,
    /// Fuel burnt per second, share of what is there.
    pub burn_rate: f64,
    /// Vorticity confinement in the flame and in the smoke.
    pub flame_vorticity: f64,
    pub smoke_vorticity: f64,
    /// Share of the smoke that thins away per second.
    pub dissolve_speed: f64,
    /// Turbulence: the noise's feature size, m, and its acceleration, m/s^2.
    pub noise_scale: f64,
    pub noise_strength: f64,
    /// The horizontal wind the plume leans into, m/s.
    pub wind: (f64, f64),
    /// Emitted per second per emitter cell: fuel (fire) and smoke.
    pub fuel: f64,
    pub smoke: f64,
}

/// The box: `dims` voxels of `cell` m from `origin` (its lower corner).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VoxelBox {
    pub dims: [usize; 3],
    pub cell: f64,
    pub origin: DVec3,
}

impl VoxelBox {
    pub fn len(&self) -> usize {
        self.dims[0] * self.dims[1] * self.dims[2]
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    #[inline]
    fn index(&self, i: usize, j: usize, k: usize) -> usize {
        i + self.dims[0] * (j + self.dims[1] * k)
    }

    /// World position of voxel (i, j, k)'s centre.
    pub fn centre(&self, i: usize, j: usize, k: usize) -> DVec3 {
        self.origin + (DVec3::new(i as f64, j as f64, k as f64) + 0.5) * self.cell
    }

    /// Trilinear sample at a point in voxel coordinates (centres at integers): clean, still
    /// air beyond the sides and the top (the box is open), the ground's own value below.
    fn sample(&self, f: &[f32], q: DVec3) -> f64 {
        let [nx, ny, nz] = self.dims;
        let outside = |v: f64, n: usize| v < -0.5 || v > n as f64 - 0.5;
        if outside(q.x, nx) || outside(q.y, ny) || q.z > nz as f64 - 0.5 {
            return 0.0;
        }
        let c = |v: f64, n: usize| v.clamp(0.0, (n - 1) as f64);
        let (x, y, z) = (c(q.x, nx), c(q.y, ny), c(q.z, nz));
        let (i, j, k) = (x.floor() as usize, y.floor() as usize, z.floor() as usize);
        let (fx, fy, fz) = (x - i as f64, y - j as f64, z - k as f64);
        let (i1, j1, k1) = ((i + 1).min(nx - 1), (j + 1).min(ny - 1), (k + 1).min(nz - 1));
        let at = |a, b, c| f64::from(f[self.index(a, b, c)]);
        let lerp = |a: f64, b: f64, t: f64| a + (b - a) * t;
        let bottom = lerp(lerp(at(i, j, k), at(i1, j, k), fx), lerp(at(i, j1, k), at(i1, j1, k), fx), fy);
        let top = lerp(lerp(at(i, j, k1), at(i1, j, k1), fx), lerp(at(i, j1, k1), at(i1, j1, k1), fx), fy);
        lerp(bottom, top, fz)
    }
}

/// Jacobi sweeps per projection: fixed, so the result never depends on a tolerance reached.
const PRESSURE_SWEEPS: usize = 40;
/// Temperature lost per second (radiative cooling) and flame that dies back per second.
const COOLING: f64 = 0.6;
const FLAME_DECAY: f64 = 6.0;
/// Smoke a unit of burnt fuel leaves, and the smoke's weight against buoyancy, m/s^2.
const SOOT: f64 = 0.6;
const SMOKE_WEIGHT: f64 = 0.02;

pub struct Smoke {
    pub grid: VoxelBox,
    pub params: SmokeParams,
    pub density: Vec<f32>,
    /// 0..1 of `max_temp`.
    pub temperature: Vec<f32>,
    pub fuel: Vec<f32>,
    /// Burning now, 0..1.
    pub flame: Vec<f32>,
    pub velocity: [Vec<f32>; 3],
    /// Emitter voxels.
    pub emitter: Vec<usize>,
    seed: Seed,
    pub time: f64,
}

impl Smoke {
    pub fn new(grid: VoxelBox, params: SmokeParams, emitter: Vec<usize>, seed: Seed) -> Smoke {
        let zero = || vec![0.0f32; grid.len()];
        Smoke {
            grid,
            params,
            density: zero(),
            temperature: zero(),
            fuel: zero(),
            flame: zero(),
            velocity: [zero(), zero(), zero()],
            emitter,
            seed,
            time: 0.0,
        }
    }

    /// Simulates `seconds` in steps of at most `max_dt`; a non-finite field is an error.
    pub fn advance(&mut self, seconds: f64, max_dt: f64) -> Result<(), FluidError> {
        let steps = (seconds / max_dt).ceil().max(1.0) as usize;
        let dt = seconds / steps as f64;
        for _ in 0..steps {
            self.step(dt);
            self.time += dt;
            if self.density.par_iter().chain(self.velocity[2].par_iter()).any(|v| !v.is_finite()) {
                let c = self.grid.centre(self.grid.dims[0] / 2, self.grid.dims[1] / 2, 0);
                return Err(FluidError::BlowUp {
                    time: self.time,
                    x: c.x,
                    y: c.y,
                    what: "smoke went non-finite".into(),
                });
            }
        }
        Ok(())
    }

    fn step(&mut self, dt: f64) {
        let p = self.params;
        for &k in &self.emitter {
            self.fuel[k] += (p.fuel * dt) as f32;
            self.density[k] += (p.smoke * dt) as f32;
            self.temperature[k] = self.temperature[k].max((0.3 * p.smoke.min(1.0)) as f32);
        }
        self.burn(dt);
        self.forces(dt);
        self.project();
        let v = self.velocity.clone();
        for field in [&mut self.density, &mut self.temperature, &mut self.fuel, &mut self.flame] {
            *field = advect(&self.grid, field, &v, dt);
        }
        self.velocity = std::array::from_fn(|a| advect(&self.grid, &v[a], &v, dt));
        let (thin, cool, fade) =
            ((1.0 - p.dissolve_speed * dt).max(0.0), libm::exp(-COOLING * dt), libm::exp(-FLAME_DECAY * dt));
        self.density.par_iter_mut().for_each(|d| *d *= thin as f32);
        self.temperature.par_iter_mut().for_each(|t| *t *= cool as f32);
        self.flame.par_iter_mut().for_each(|f| *f *= fade as f32);
    }

    /// Fuel burns where it is hot or fresh: heat, flame and soot.
    fn burn(&mut self, dt: f64) {
        let p = self.params;
        let share = (1.0 - libm::exp(-p.burn_rate * dt)) as f32;
        let (fuel, t, flame, density) = (&mut self.fuel, &mut self.temperature, &mut self.flame, &mut self.density);
        fuel.par_iter_mut().zip(t.par_iter_mut()).zip(flame.par_iter_mut()).zip(density.par_iter_mut()).for_each(
            |(((f, t), fl), d)| {
                let burnt = *f * share;
                *f -= burnt;
                *t = (*t + burnt * p.gas_heat as f32).min(1.0);
                *fl = (*fl + burnt * 4.0).min(1.0);
                *d += burnt * SOOT as f32;
            },
        );
    }

    /// Buoyancy, wind, turbulence and vorticity confinement.
    fn forces(&mut self, dt: f64) {
        let g = self.grid;
        let p = self.params;
        let [nx, ny, _] = g.dims;
        let noise = Turbulence::new(self.seed, p.noise_scale, self.time);
        let curl = self.curl();
        let v = &self.velocity;
        let updated: Vec<[f32; 3]> = (0..g.len())
            .into_par_iter()
            .map(|n| {
                let (i, j, k) = (n % nx, (n / nx) % ny, n / (nx * ny));
                let mut a = DVec3::new(0.0, 0.0, p.buoyancy * f64::from(self.temperature[n]))
                    - DVec3::Z * SMOKE_WEIGHT * f64::from(self.density[n]);
                let here = DVec3::new(v[0][n].into(), v[1][n].into(), v[2][n].into());
                // The wind drags the warm gas along over about a second.
                a += DVec3::new(p.wind.0 - here.x, p.wind.1 - here.y, 0.0);
                if self.density[n] > 1e-3 || self.temperature[n] > 1e-3 {
                    a += p.noise_strength * noise.at(g.centre(i, j, k));
                }
                let eps = p.smoke_vorticity + p.flame_vorticity * f64::from(self.flame[n]);
                a += eps * confinement(&g, &curl, i, j, k);
                let next = here + dt * a;
                [next.x as f32, next.y as f32, next.z as f32]
            })
            .collect();
        for (n, u) in updated.into_iter().enumerate() {
            for (component, value) in self.velocity.iter_mut().zip(u) {
                component[n] = value;
            }
        }
    }

    /// The velocity's curl at every voxel (central differences, zero on the box's faces).
    fn curl(&self) -> Vec<DVec3> {
        let g = self.grid;
        let [nx, ny, nz] = g.dims;
        let v = &self.velocity;
        let h = 2.0 * g.cell;
        (0..g.len())
            .into_par_iter()
            .map(|n| {
                let (i, j, k) = (n % nx, (n / nx) % ny, n / (nx * ny));
                if i == 0 || j == 0 || k == 0 || i + 1 == nx || j + 1 == ny || k + 1 == nz {
                    return DVec3::ZERO;
                }
                let d = |axis: usize, di: usize, dj: usize, dk: usize| {
                    let (a, b) = (g.index(i + di, j + dj, k + dk), g.index(i - di, j - dj, k - dk));
                    f64::from(v[axis][a] - v[axis][b]) / h
                };
                DVec3::new(d(2, 0, 1, 0) - d(1, 0, 0, 1), d(0, 0, 0, 1) - d(2, 1, 0, 0), d(1, 1, 0, 0) - d(0, 0, 1, 0))
            })
            .collect()
    }

    /// Makes the velocity divergence-free: Jacobi sweeps of the pressure Poisson equation, the
    /// air beyond the box at rest pressure (open), then the pressure gradient taken off.
    fn project(&mut self) {
        let g = self.grid;
        let [nx, ny, nz] = g.dims;
        let h = g.cell;
        let v = &self.velocity;
        let vel = |axis: usize, i: i64, j: i64, k: i64| -> f64 {
            if i < 0 || j < 0 || k < 0 || i >= nx as i64 || j >= ny as i64 || k >= nz as i64 {
                return 0.0;
            }
            f64::from(v[axis][g.index(i as usize, j as usize, k as usize)])
        };
        let divergence: Vec<f64> = (0..g.len())
            .into_par_iter()
            .map(|n| {
                let (i, j, k) = ((n % nx) as i64, ((n / nx) % ny) as i64, (n / (nx * ny)) as i64);
                // The ground under the box is solid: nothing flows through it.
                let below = if k == 0 { 0.0 } else { vel(2, i, j, k - 1) };
                (vel(0, i + 1, j, k) - vel(0, i - 1, j, k) + vel(1, i, j + 1, k) - vel(1, i, j - 1, k)
                    + vel(2, i, j, k + 1)
                    - below)
                    / (2.0 * h)
            })
            .collect();
        let mut pressure = vec![0.0f64; g.len()];
        for _ in 0..PRESSURE_SWEEPS {
            let old = &pressure;
            let at = |i: i64, j: i64, k: i64, own: f64| -> f64 {
                if k < 0 {
                    return own; // the ground: no pressure gradient through it
                }
                if i < 0 || j < 0 || i >= nx as i64 || j >= ny as i64 || k >= nz as i64 {
                    return 0.0;
                }
                old[g.index(i as usize, j as usize, k as usize)]
            };
            pressure = (0..g.len())
                .into_par_iter()
                .map(|n| {
                    let (i, j, k) = ((n % nx) as i64, ((n / nx) % ny) as i64, (n / (nx * ny)) as i64);
                    let own = old[n];
                    let sum = at(i - 1, j, k, own)
                        + at(i + 1, j, k, own)
                        + at(i, j - 1, k, own)
                        + at(i, j + 1, k, own)
                        + at(i, j, k - 1, own)
                        + at(i, j, k + 1, own);
                    (sum - h * h * divergence[n]) / 6.0
                })
                .collect();
        }
        let p = &pressure;
        let grad = |n: usize| -> DVec3 {
            let (i, j, k) = (n % nx, (n / nx) % ny, n / (nx * ny));
            let at = |a: usize, b: usize, c: usize| p[g.index(a, b, c)];
            let d = |lo: f64, hi: f64| (hi - lo) / (2.0 * h);
            let x = d(if i > 0 { at(i - 1, j, k) } else { 0.0 }, if i + 1 < nx { at(i + 1, j, k) } else { 0.0 });
            let y = d(if j > 0 { at(i, j - 1, k) } else { 0.0 }, if j + 1 < ny { at(i, j + 1, k) } else { 0.0 });
            let z = d(if k > 0 { at(i, j, k - 1) } else { p[n] }, if k + 1 < nz { at(i, j, k + 1) } else { 0.0 });
            DVec3::new(x, y, z)
        };
        let gradients: Vec<DVec3> = (0..g.len()).into_par_iter().map(grad).collect();
        for (n, gr) in gradients.iter().enumerate() {
            self.velocity[0][n] -= gr.x as f32;
            self.velocity[1][n] -= gr.y as f32;
            self.velocity[2][n] -= gr.z as f32;
            if n < nx * ny {
                self.velocity[2][n] = self.velocity[2][n].max(0.0);
            }
        }
    }
}

/// Moves `field` along `v` for `dt`: each voxel takes the value found back along its velocity.
fn advect(g: &VoxelBox, field: &[f32], v: &[Vec<f32>; 3], dt: f64) -> Vec<f32> {
    let [nx, ny, _] = g.dims;
    (0..g.len())
        .into_par_iter()
        .map(|n| {
            let (i, j, k) = (n % nx, (n / nx) % ny, n / (nx * ny));
            let here = DVec3::new(v[0][n].into(), v[1][n].into(), v[2][n].into());
            let back = DVec3::new(i as f64, j as f64, k as f64) - here * (dt / g.cell);
            g.sample(field, back) as f32
        })
        .collect()
}

/// `N x w`, with N the unit gradient of |curl|: spins eddies back up.
fn confinement(g: &VoxelBox, curl: &[DVec3], i: usize, j: usize, k: usize) -> DVec3 {
    let [nx, ny, nz] = g.dims;
    if i < 2 || j < 2 || k < 2 || i + 2 >= nx || j + 2 >= ny || k + 2 >= nz {
        return DVec3::ZERO;
    }
    let m = |a: usize, b: usize, c: usize| curl[g.index(a, b, c)].length();
    let grad =
        DVec3::new(m(i + 1, j, k) - m(i - 1, j, k), m(i, j + 1, k) - m(i, j - 1, k), m(i, j, k + 1) - m(i, j, k - 1));
    match grad.try_normalize() {
        Some(n) => g.cell * n.cross(curl[g.index(i, j, k)]),
        None => DVec3::ZERO,
    }
}

/// A smooth, seeded, slowly drifting vector noise: sums of sines with random directions.
struct Turbulence {
    waves: Vec<(DVec3, DVec3, f64)>,
    time: f64,
}

impl Turbulence {
    fn new(seed: Seed, scale: f64, time: f64) -> Turbulence {
        use rand::RngExt;
        let mut rng = seed.child("turbulence").rng();
        let mut unit = || DVec3::new(rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5);
        let waves = (0..6)
            .map(|n| {
                let k = unit().normalize_or(DVec3::X) * (std::f64::consts::TAU / scale.max(0.05));
                (k, unit().normalize_or(DVec3::Y), 1.3 * f64::from(n))
            })
            .collect();
        Turbulence { waves, time }
    }

    fn at(&self, p: DVec3) -> DVec3 {
        self.waves.iter().map(|(k, d, phase)| *d * libm::sin(k.dot(p) + phase + 0.7 * self.time)).sum::<DVec3>() / 6.0
    }
}
