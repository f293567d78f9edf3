//! Rain, snow, dust and windy leaves as particles that exist only where the camera sees them.
//!
//! Particles fill all of space on a periodic lattice: a cube of side P holds `n` template
//! particles, and every lattice cell holds a copy of each, all moving with their template's
//! steady velocity (the `motion` module has the physics). A particle is (template, cell,
//! generation) and its id a hash of the three, so it keeps its id from frame to frame while
//! it lives; every `lifetime` seconds (staggered per template) it is reborn elsewhere under
//! a new id. A frame lists only the particles inside the view volume, whatever the camera
//! does, and the lattice cost follows the view volume, not the world. Past `max_particles`
//! a frame keeps the particles with the smallest ids (ids are hashes, so a random subset).

mod kinds;
mod motion;
mod view;

use glam::{DQuat, DVec3, Quat, Vec3};
use rand::RngExt;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::Params;

use crate::wind::Wind;
pub use kinds::PrecipitationKind;
use motion::{Sway, Tumble, steady_velocity};
pub use view::ViewVolume;

/// Most particles a frame returns unless a preset says otherwise.
const MAX_PARTICLES_DEFAULT: i64 = 200_000;

/// Template particles per lattice cell: the cell side follows the density.
const PER_CELL: f64 = 256.0;

/// Table 5's particle parameters. Fields a preset leaves out take the defaults of its kind.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(from = "PrecipitationSpec")]
#[params(no_default)]
pub struct PrecipitationParams {
    #[param(skip)]
    pub kind: PrecipitationKind,
    /// particles per cubic metre
    #[param(range = 0.0..=1e6)]
    pub density: f64,
    /// particle diameter or leaf length (m)
    ///
    /// Particle diameter (a leaf's length), m; each particle varies by ±25 %.
    #[param(range = 1e-5..=0.3, unit = "m")]
    pub size: f64,
    /// particle mass (kg)
    #[param(range = 1e-12..=0.05)]
    pub mass: f64,
    /// linear air drag (kg/s): with the mass, fall speed and wind following
    ///
    /// Linear air drag, kg/s: with the mass, how fast a particle falls and follows the wind.
    #[param(range = 1e-12..=1.0)]
    pub drag: f64,
    /// loss of speed relative to the ground (1/s)
    ///
    /// Loss of speed relative to the ground, 1/s (Blender's damping): heavier particles lag
    /// the wind more.
    #[param(range = 0.0..=10.0)]
    pub damping: f64,
    /// seconds before a particle is reborn elsewhere
    ///
    /// Seconds a particle lives before it is reborn elsewhere with a new id.
    #[param(range = 0.1..=1e4)]
    pub lifetime: f64,
    /// radius of the horizontal sway (m)
    ///
    /// Radius of the horizontal sway (snow's flutter, a leaf's swing), m.
    #[param(range = 0.0..=2.0, unit = "m")]
    pub flutter: f64,
    /// most particles in one frame
    ///
    /// Most particles a frame returns; beyond it particles are thinned by id hash.
    #[param(range = 0..=20_000_000)]
    pub max_particles: i64,
}

impl PrecipitationParams {
    /// A kind's realistic defaults (the `kinds` module gives the figures and sources).
    pub fn of(kind: PrecipitationKind) -> Self {
        kind.defaults()
    }

    /// The velocity a particle of the nominal size settles to in `wind`, m/s.
    pub fn steady_velocity(&self, wind: &Wind) -> Vec3 {
        let p = self.clamped();
        let tau = f64::from(p.mass as f32) / f64::from(p.drag as f32);
        steady_velocity(tau, f64::from(p.damping as f32), wind.velocity().as_dvec3()).as_vec3()
    }
}

impl Default for PrecipitationParams {
    fn default() -> Self {
        PrecipitationParams::of(PrecipitationKind::Rain)
    }
}

/// What a preset writes: the kind, and any fields that differ from the kind's defaults.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PrecipitationSpec {
    #[serde(default = "rain")]
    kind: PrecipitationKind,
    density: Option<f64>,
    size: Option<f64>,
    mass: Option<f64>,
    drag: Option<f64>,
    damping: Option<f64>,
    lifetime: Option<f64>,
    flutter: Option<f64>,
    max_particles: Option<i64>,
}

fn rain() -> PrecipitationKind {
    PrecipitationKind::Rain
}

impl From<PrecipitationSpec> for PrecipitationParams {
    fn from(spec: PrecipitationSpec) -> Self {
        let defaults = PrecipitationParams::of(spec.kind);
        PrecipitationParams {
            kind: spec.kind,
            density: spec.density.unwrap_or(defaults.density),
            size: spec.size.unwrap_or(defaults.size),
            mass: spec.mass.unwrap_or(defaults.mass),
            drag: spec.drag.unwrap_or(defaults.drag),
            damping: spec.damping.unwrap_or(defaults.damping),
            lifetime: spec.lifetime.unwrap_or(defaults.lifetime),
            flutter: spec.flutter.unwrap_or(defaults.flutter),
            max_particles: spec.max_particles.unwrap_or(defaults.max_particles),
        }
    }
}

/// The particles inside the view at one time, sorted by id. `orientations` is filled for
/// leaves only (empty otherwise).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Frame {
    pub ids: Vec<u64>,
    /// m, world space.
    pub positions: Vec<Vec3>,
    /// m/s, for motion blur.
    pub velocities: Vec<Vec3>,
    /// Particle diameters, m.
    pub widths: Vec<f32>,
    pub orientations: Vec<Quat>,
}

/// One generation of one template particle: where its lattice sits and how it moves.
struct Template {
    offset: DVec3,
    velocity: DVec3,
    width: f32,
    sway: Sway,
    tumble: Option<Tumble>,
}

/// A particle system: parameters, clamped, with the wind and seed that drive it.
pub struct Precipitation {
    kind: PrecipitationKind,
    density: f64,
    size: f64,
    tau: f64,
    damping: f64,
    lifetime: f64,
    flutter: f64,
    max_particles: usize,
    wind: DVec3,
    /// Side of the lattice cell, m.
    period: f64,
    templates: u64,
    seed: Seed,
}

impl Precipitation {
    pub fn new(params: &PrecipitationParams, wind: &Wind, seed: Seed) -> Self {
        let params = &params.clamped();
        let density = f64::from(params.density as f32);
        // The period makes the template count exact: density = templates / period³.
        let templates = if density > 0.0 { PER_CELL as u64 } else { 0 };
        let period = if density > 0.0 { libm::cbrt(PER_CELL / density) } else { 1.0 };
        Precipitation {
            kind: params.kind,
            density,
            size: f64::from(params.size as f32),
            tau: f64::from(params.mass as f32) / f64::from(params.drag as f32),
            damping: f64::from(params.damping as f32),
            lifetime: f64::from(params.lifetime as f32),
            flutter: f64::from(params.flutter as f32),
            max_particles: params.max_particles as u32 as usize,
            wind: wind.velocity().as_dvec3(),
            period,
            templates,
            seed: seed.child("precipitation"),
        }
    }

    /// Expected particles inside `view` before any cap.
    pub fn expected_count(&self, view: &ViewVolume) -> f64 {
        self.density * f64::from(view.volume())
    }

    /// The particles inside `view` at time `t` s.
    pub fn frame(&self, t: f32, view: &ViewVolume) -> Frame {
        let t = f64::from(t);
        // Thin before enumerating when far too many would be inside: keep ids below a
        // fraction of the hash range (with a margin), then the smallest ids up to the cap.
        let expected = self.expected_count(view);
        let keep = if expected > self.max_particles as f64 { 1.5 * self.max_particles as f64 / expected } else { 1.0 };
        let id_limit = if keep >= 1.0 { u64::MAX } else { (keep * u64::MAX as f64) as u64 };
        let (lo, hi) = view.bounding_box();
        let (lo, hi) = (lo.as_dvec3(), hi.as_dvec3());

        let mut particles: Vec<(u64, Vec3, Vec3, f32, Quat)> = (0..self.templates)
            .into_par_iter()
            .flat_map_iter(|j| {
                let generation = self.generation(j, t);
                let template = self.template(j, generation);
                let anchor = template.offset + template.velocity * t + template.sway.offset(t);
                let velocity = (template.velocity + template.sway.velocity(t)).as_vec3();
                let orientation = template.tumble.map_or(Quat::IDENTITY, |tumble| tumble.orientation(t).as_quat());
                let first = ((lo - anchor) / self.period).ceil();
                let last = ((hi - anchor) / self.period).floor();
                let cells = lattice_range(first, last);
                cells.filter_map(move |cell| {
                    let position = (anchor + cell.as_dvec3() * self.period).as_vec3();
                    if !view.contains(position) {
                        return None;
                    }
                    let id = self.id(j, cell, generation);
                    (id <= id_limit).then_some((id, position, velocity, template.width, orientation))
                })
            })
            .collect();
        if particles.len() > self.max_particles {
            particles.select_nth_unstable_by_key(self.max_particles, |p| p.0);
            particles.truncate(self.max_particles);
        }
        particles.sort_unstable_by_key(|p| p.0);

        let leaves = self.kind == PrecipitationKind::Leaves;
        Frame {
            ids: particles.iter().map(|p| p.0).collect(),
            positions: particles.iter().map(|p| p.1).collect(),
            velocities: particles.iter().map(|p| p.2).collect(),
            widths: particles.iter().map(|p| p.3).collect(),
            orientations: if leaves { particles.iter().map(|p| p.4).collect() } else { Vec::new() },
        }
    }

    /// Which life of template `j` is running at time t: lives are staggered per template.
    fn generation(&self, j: u64, t: f64) -> i64 {
        let phase = self.seed.child("phase").index(j).rng().random::<f64>();
        (t / self.lifetime + phase).floor() as i64
    }

    fn template(&self, j: u64, generation: i64) -> Template {
        let rng = &mut self.seed.child("template").index(j).index(generation as u64).rng();
        let offset = DVec3::new(rng.random(), rng.random(), rng.random()) * self.period;
        // Bigger particles of a kind fall faster: the relaxation time scales with the size.
        let scale = rng.random_range(0.75..1.25);
        let velocity = steady_velocity(self.tau * scale, self.damping, self.wind);
        let sway = Sway {
            radius: self.flutter * scale,
            rate: rng.random_range(0.5..1.5) * std::f64::consts::TAU,
            phase: rng.random_range(0.0..std::f64::consts::TAU),
        };
        let tumble = (self.kind == PrecipitationKind::Leaves).then(|| {
            let start = DQuat::from_xyzw(rng.random(), rng.random(), rng.random(), rng.random::<f64>() + 0.1);
            let axis = DVec3::new(rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5);
            Tumble {
                start: start.normalize(),
                axis: axis.try_normalize().unwrap_or(DVec3::X),
                spin: rng.random_range(2.0..6.0) * if rng.random::<bool>() { 1.0 } else { -1.0 },
            }
        });
        Template { offset, velocity, width: (self.size * scale) as f32, sway, tumble }
    }

    fn id(&self, j: u64, cell: glam::I64Vec3, generation: i64) -> u64 {
        let seed = self.seed.child("id").index(j).index(cell.x as u64).index(cell.y as u64).index(cell.z as u64);
        seed.index(generation as u64).0
    }
}

/// Every integer lattice cell from `first` to `last` inclusive (empty if any axis is).
fn lattice_range(first: DVec3, last: DVec3) -> impl Iterator<Item = glam::I64Vec3> {
    let (a, b) = (first.as_i64vec3(), last.as_i64vec3());
    (a.z..=b.z).flat_map(move |z| (a.y..=b.y).flat_map(move |y| (a.x..=b.x).map(move |x| glam::I64Vec3::new(x, y, z))))
}

#[cfg(test)]
mod tests;
