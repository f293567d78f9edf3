//! Whitewater: foam riding the surface and spray thrown off it, as particles with stable ids,
//! after Ihmsen et al.'s potentials (2012) read off the depth-averaged flow: trapped air from
//! the velocity differences between neighbouring cells (wakes, hydraulic jumps, cascades) and
//! kinetic energy. Surface tension and the droplet size decide, through the Weber number, how
//! much of it breaks into spray; the FLIP ratio how much of its own velocity a particle keeps
//! against the flow's.

use glam::{DVec2, DVec3};
use rand::RngExt;
use serde::{Deserialize, Serialize};
use strata_core::Seed;

use crate::Grid;
use crate::surface::FlowFrame;

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct WhitewaterParams {
    /// Particles per square metre per second where both potentials are full.
    pub rate: f64,
    /// N/m (water 0.072): higher keeps droplets whole, so less spray.
    pub surface_tension: f64,
    /// Diameter of a spray droplet, m; foam flecks are twice it.
    pub spray_particle_scale: f64,
    /// 0..1: how much of its own velocity a particle keeps each second against the flow's.
    pub flip_ratio: f64,
    /// Seconds a foam fleck lives.
    pub lifetime: f64,
    /// At most this many particles alive; emission waits while full.
    pub max_particles: usize,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Foam,
    Spray,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Particle {
    pub id: i64,
    pub kind: Kind,
    pub position: DVec3,
    pub velocity: DVec3,
    pub age: f64,
}

/// Velocity differences below / above these give no / full trapped-air potential, m/s.
const TRAPPED_AIR: (f64, f64) = (0.3, 2.0);
/// Kinetic energies per mass giving no / full potential, J/kg.
const KINETIC: (f64, f64) = (0.1, 2.0);
/// Droplets break up above this Weber number (rho u^2 d / sigma).
const CRITICAL_WEBER: f64 = 12.0;
const WATER_DENSITY: f64 = 1000.0;
const GRAVITY: f64 = 9.81;
/// Air drag on a spray droplet, 1/s.
const DRAG: f64 = 0.4;

fn ramp(x: f64, (lo, hi): (f64, f64)) -> f64 {
    ((x - lo) / (hi - lo)).clamp(0.0, 1.0)
}

/// Per cell, 0..1: how white the water is (the product of the two potentials).
pub fn potential(grid: &Grid, frame: &FlowFrame) -> Vec<f32> {
    let (nx, ny) = (grid.nx, grid.ny);
    (0..grid.len())
        .map(|k| {
            if !frame.is_wet(k) {
                return 0.0;
            }
            let (i, j) = (k % nx, k / nx);
            let here = DVec2::new(frame.u[k].into(), frame.v[k].into());
            let mut shear = 0.0f64;
            for (di, dj) in [(-1i64, 0i64), (1, 0), (0, -1), (0, 1)] {
                let (a, b) = (i as i64 + di, j as i64 + dj);
                if a < 0 || b < 0 || a >= nx as i64 || b >= ny as i64 {
                    continue;
                }
                let q = grid.index(a as usize, b as usize);
                // A dry neighbour is a bank or a rock the water runs into.
                let there =
                    if frame.is_wet(q) { DVec2::new(frame.u[q].into(), frame.v[q].into()) } else { DVec2::ZERO };
                shear = shear.max((here - there).length());
            }
            (ramp(shear, TRAPPED_AIR) * ramp(0.5 * here.length_squared(), KINETIC)) as f32
        })
        .collect()
}

pub struct Whitewater {
    pub params: WhitewaterParams,
    pub particles: Vec<Particle>,
    next_id: i64,
    seed: Seed,
    frames: u64,
}

impl Whitewater {
    pub fn new(params: WhitewaterParams, seed: Seed) -> Whitewater {
        Whitewater { params, particles: Vec::new(), next_id: 0, seed, frames: 0 }
    }

    /// Moves the particles `dt` seconds through `frame`'s flow, retires the old and landed
    /// ones, and emits new ones where the water is white. `whiteness` is [`potential`].
    pub fn advance(&mut self, grid: &Grid, bed: &[f64], frame: &FlowFrame, whiteness: &[f32], dt: f64) {
        let level: Vec<f32> = (0..grid.len()).map(|k| (bed[k] + f64::from(frame.h[k])) as f32).collect();
        let p = self.params;
        let keep = libm::pow(p.flip_ratio.clamp(0.0, 1.0), dt);
        let mut landed = Vec::new();
        self.particles.retain_mut(|q| {
            q.age += dt;
            let at = q.position.truncate();
            let Some((i, j)) = grid.cell_at(at) else { return false };
            let surface = f64::from(grid.sample(&level, at));
            match q.kind {
                Kind::Foam => {
                    if q.age > p.lifetime || !frame.is_wet(grid.index(i, j)) {
                        return false;
                    }
                    let flow = DVec3::new(grid.sample(&frame.u, at).into(), grid.sample(&frame.v, at).into(), 0.0);
                    q.velocity = keep * q.velocity + (1.0 - keep) * flow;
                    q.position += dt * q.velocity;
                    q.position.z = f64::from(grid.sample(&level, q.position.truncate())) + 0.01;
                    true
                }
                Kind::Spray => {
                    q.velocity.z -= GRAVITY * dt;
                    q.velocity *= 1.0 - (DRAG * dt).min(1.0);
                    q.position += dt * q.velocity;
                    if q.position.z < surface {
                        landed.push(q.position);
                        return false;
                    }
                    true
                }
            }
        });
        // A droplet that falls back leaves a fleck of foam where it lands.
        for at in landed {
            self.spawn(Kind::Foam, at, DVec3::ZERO);
        }
        self.emit(grid, frame, whiteness, &level, dt);
        self.frames += 1;
    }

    fn spawn(&mut self, kind: Kind, position: DVec3, velocity: DVec3) {
        if self.particles.len() >= self.params.max_particles {
            return;
        }
        self.particles.push(Particle { id: self.next_id, kind, position, velocity, age: 0.0 });
        self.next_id += 1;
    }

    fn emit(&mut self, grid: &Grid, frame: &FlowFrame, whiteness: &[f32], level: &[f32], dt: f64) {
        let p = self.params;
        let area = grid.cell * grid.cell;
        let seed = self.seed.index(self.frames);
        for k in (0..grid.len()).filter(|&k| whiteness[k] > 0.0) {
            let mut rng = seed.index(k as u64).rng();
            let expected = p.rate * f64::from(whiteness[k]) * area * dt;
            let count = expected.floor() as u64 + u64::from(rng.random::<f64>() < expected.fract());
            let flow = DVec3::new(frame.u[k].into(), frame.v[k].into(), 0.0);
            let speed = flow.length();
            let weber = WATER_DENSITY * speed * speed * p.spray_particle_scale / p.surface_tension.max(1e-6);
            let spray_share = f64::from(whiteness[k]) * (1.0 - CRITICAL_WEBER / weber.max(CRITICAL_WEBER));
            let centre = grid.centre(k % grid.nx, k / grid.nx);
            for _ in 0..count {
                let offset = DVec2::new(rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5) * grid.cell;
                let z = f64::from(level[k]) + 0.01;
                let at = (centre + offset).extend(z);
                if rng.random::<f64>() < spray_share {
                    let kick = DVec3::new(
                        0.3 * speed * (rng.random::<f64>() - 0.5),
                        0.3 * speed * (rng.random::<f64>() - 0.5),
                        speed * (0.2 + 0.5 * rng.random::<f64>()),
                    );
                    self.spawn(Kind::Spray, at, flow + kick);
                } else {
                    self.spawn(Kind::Foam, at, flow);
                }
            }
        }
    }

    /// Diameter of a particle of `kind`, m.
    pub fn width(&self, kind: Kind) -> f32 {
        let d = self.params.spray_particle_scale as f32;
        if kind == Kind::Foam { 2.0 * d } else { d }
    }
}
