//! Dead wood: one closed trunk solid, four species (`species.rs`), after Infinigen's
//! `deformed_trees` (fallen, hollow, rotten and truncated trees): a trunk of rings between two
//! broken ends (each a tilted cut plane made jagged by noise: Infinigen's `cut_normal`,
//! `noise_strength`, `noise_scale`), hollowed to a cavity (`hollow.py`'s threshold), eaten
//! into by a rotten notch (`rotten.py`'s cutter depth), flared into roots, and laid on the
//! ground when fallen. Every piece is one closed manifold: the cavity's wall continues the
//! outer wall over the rim, so the loft stays a single closed surface.

mod species;

pub use species::{height, species};

use std::f32::consts::{PI, TAU};

use glam::{Quat, Vec3};
use serde::{Deserialize, Serialize};
use strata_core::preset::Params;
use strata_core::{Rng, Seed};
use strata_mesh::TriMesh;

use strata_plants::{Detail, Plant, geom};

use crate::assemble::{part, plant};
use crate::look::bark;
use crate::random::{between, signed};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct DeadWoodParams {
    /// trunk radius at its base, m
    #[param(range = 0.05..=1.5, unit = "m")]
    pub radius: f64,
    /// trunk length from end to end, m
    #[param(range = 0.1..=20.0, unit = "m")]
    pub length: f64,
    /// share of the radius lost from base to top
    #[param(range = 0.0..=0.8)]
    pub taper: f64,
    /// tilt of the broken ends' planes (cut_normal)
    #[param(range = 0.0..=60.0, unit = "deg")]
    pub cut_tilt_deg: f64,
    /// jaggedness of the broken ends, radii
    #[param(range = 0.0..=1.5)]
    pub noise_strength: f64,
    /// splinters around a broken end (noise_scale)
    #[param(range = 1.0..=20.0)]
    pub noise_scale: f64,
    /// cavity radius, share of the trunk's (0: solid; threshold)
    #[param(range = 0.0..=0.85)]
    pub hollow: f64,
    /// depth of the rotten notch, share of the radius
    #[param(range = 0.0..=0.9)]
    pub rot_depth: f64,
    // A notch's place and a flare's size mean nothing without a notch or a root.
    /// where along the trunk the notch is
    #[param(range = 0.0..=1.0, when = self.rot_depth > 0.0)]
    pub rot_height: f64,
    /// root flares at the base
    #[param(range = 0..=12)]
    pub roots: i64,
    /// how far a root flare swells the base, radii
    #[param(range = 0.0..=1.5, when = self.roots > 0)]
    pub root_flare: f64,
    /// lean from upright (90: lying on the ground)
    #[param(range = 0.0..=90.0, unit = "deg")]
    pub lean_deg: f64,
    /// depth of the bark's furrows, share of the radius
    #[param(range = 0.0..=0.2)]
    pub furrows: f64,
    /// hue of the wood and bark (base_hue)
    #[param(range = 0.0..=0.15)]
    pub base_hue: f64,
}

/// A periodic noise around a ring: a few sines of random phase, in -1..1.
struct RingNoise {
    waves: Vec<(f32, f32, f32)>,
}

impl RingNoise {
    fn new(rng: &mut Rng, scale: f32) -> RingNoise {
        let octaves = 4;
        let waves = (0..octaves)
            .map(|o| {
                let frequency = (scale * libm::powf(1.9, o as f32) / 4.0).round().max(1.0);
                (frequency, TAU * between(rng, 0.0, 1.0), libm::powf(0.55, o as f32))
            })
            .collect::<Vec<_>>();
        RingNoise { waves }
    }

    fn at(&self, angle: f32) -> f32 {
        let total: f32 = self.waves.iter().map(|w| w.2).sum();
        self.waves.iter().map(|&(f, phase, a)| a * libm::sinf(f * angle + phase)).sum::<f32>() / total
    }
}

/// Values clamped into range, angles in radians.
struct Shape {
    radius: f32,
    length: f32,
    taper: f32,
    tilt: f32,
    noise_strength: f32,
    hollow: f32,
    rot_depth: f32,
    rot_height: f32,
    roots: u32,
    root_flare: f32,
    lean: f32,
    furrows: f32,
    hue: f32,
}

impl Shape {
    fn of(p: &DeadWoodParams) -> Shape {
        let p = &p.clamped();
        Shape {
            radius: p.radius as f32,
            length: p.length as f32,
            taper: p.taper as f32,
            tilt: (p.cut_tilt_deg as f32).to_radians(),
            noise_strength: p.noise_strength as f32,
            hollow: p.hollow as f32,
            rot_depth: p.rot_depth as f32,
            rot_height: p.rot_height as f32,
            roots: p.roots as u32,
            root_flare: p.root_flare as f32,
            lean: (p.lean_deg as f32).to_radians(),
            furrows: p.furrows as f32,
            hue: p.base_hue as f32,
        }
    }
}

fn build(p: &DeadWoodParams, seed: Seed, detail: Detail) -> Plant {
    let p = &p.clamped();
    let s = Shape::of(p);
    let mut rng = seed.rng();
    let noise_scale = p.noise_scale as f32;
    let (top_noise, bottom_noise) = (RingNoise::new(&mut rng, noise_scale), RingNoise::new(&mut rng, noise_scale));
    let bark_noise = RingNoise::new(&mut rng, 24.0);
    let rot_angle = TAU * between(&mut rng, 0.0, 1.0);
    let (tilt_top, tilt_bottom) = (TAU * between(&mut rng, 0.0, 1.0), TAU * between(&mut rng, 0.0, 1.0));
    let root_phase = TAU * between(&mut rng, 0.0, 1.0);
    let bend = 0.05 * signed(&mut rng);

    let (sides, rings) = match detail {
        Detail::Near => (32usize, 24usize),
        Detail::Far => (8, 6),
    };
    let radius_at = |t: f32, angle: f32| {
        let mut r = s.radius * (1.0 - s.taper * t);
        // Furrows: ridges along the trunk; Far keeps the silhouette only.
        if detail == Detail::Near {
            r *= 1.0 - s.furrows * (0.5 + 0.5 * bark_noise.at(angle));
        }
        if s.roots > 0 {
            let lobes = libm::powf((0.5 + 0.5 * libm::cosf(s.roots as f32 * angle + root_phase)).max(0.0), 3.0);
            r *= 1.0 + s.root_flare * lobes * libm::expf(-t * s.length / (0.8 * s.radius));
        }
        let gap = angle_between(angle, rot_angle);
        let band = (t - s.rot_height) * s.length / (1.5 * s.radius);
        r * (1.0 - s.rot_depth * libm::expf(-band * band) * libm::expf(-4.0 * gap * gap))
    };
    // Each end: the tilted plane's offset along the axis plus splinters, at an angle.
    let jag = |noise: &RingNoise, tilt_dir: f32, angle: f32, r: f32| {
        libm::tanf(s.tilt) * r * libm::cosf(angle - tilt_dir) + s.noise_strength * r * (0.5 + 0.5 * noise.at(angle))
    };
    let ring_at = |f: f32, inner: bool| -> Vec<Vec3> {
        (0..sides)
            .map(|k| {
                let angle = TAU * k as f32 / sides as f32;
                let r_end = radius_at(f.clamp(0.0, 1.0), angle);
                let bottom = -jag(&bottom_noise, tilt_bottom, angle, s.radius) * 0.3;
                let top = s.length - jag(&top_noise, tilt_top, angle, r_end);
                let z = bottom + (top - bottom) * f;
                let r = if inner { s.hollow * r_end } else { radius_at(z.max(0.0) / s.length, angle) };
                let (sa, ca) = libm::sincosf(angle);
                Vec3::new(r * ca + bend * z * z / s.length, r * sa, z)
            })
            .collect()
    };
    let mut all: Vec<Vec<Vec3>> = (0..=rings).map(|i| ring_at(i as f32 / rings as f32, false)).collect();
    let top_centre = Vec3::new(bend * s.length, 0.0, s.length - 0.5 * s.noise_strength * s.radius);
    let end = if s.hollow > 0.05 {
        // The cavity: down from the rim to a floor a third of the way up.
        let floor = 0.35;
        let inner_rings = (rings / 2).max(2);
        all.extend((0..=inner_rings).map(|i| ring_at(1.0 - (1.0 - floor) * i as f32 / inner_rings as f32, true)));
        Vec3::new(0.0, 0.0, floor * s.length - 0.1 * s.radius)
    } else {
        top_centre
    };
    let mut mesh = geom::loft(&all, Some(Vec3::new(0.0, 0.0, -0.1 * s.radius)), Some(end));
    texture_by_position(&mut mesh);
    let bark_colour = Vec3::new(0.16, 0.12, 0.08) * (1.0 + 0.4 * s.hue);
    let wood = Vec3::new(0.42, 0.30, 0.18);
    mesh.colors = mesh
        .positions
        .iter()
        .map(|q| {
            let r = q.truncate().length() / s.radius;
            let near_end = q.z > s.length - (s.noise_strength + libm::tanf(s.tilt) + 0.1) * s.radius;
            if near_end && r < 0.85 { wood } else { bark_colour * (0.85 + 0.3 * (0.5 + 0.5 * libm::sinf(7.0 * q.z))) }
        })
        .collect();
    lay_down(&mut mesh, &s);
    plant([part("Bark", bark(bark_colour), false, mesh)])
}

/// Texture coordinates in metres: around the trunk and along it, as `geom::tube` gives bark.
fn texture_by_position(mesh: &mut TriMesh) {
    mesh.uvs = mesh
        .positions
        .iter()
        .map(|q| glam::Vec2::new(libm::atan2f(q.y, q.x) / PI * 0.5 * q.truncate().length().max(0.05) * PI, q.z))
        .collect();
}

/// Leans the trunk about the y axis and rests its lowest point on the ground.
fn lay_down(mesh: &mut TriMesh, s: &Shape) {
    if s.lean > 0.0 {
        let turn = Quat::from_rotation_y(s.lean);
        for q in &mut mesh.positions {
            *q = turn * *q;
        }
        for n in &mut mesh.normals {
            *n = turn * *n;
        }
    }
    let lowest = mesh.positions.iter().map(|q| q.z).fold(f32::INFINITY, f32::min);
    // Lying wood settles a little into the ground; standing wood stands on its base.
    let settle = if s.lean > 0.5 { 0.1 * s.radius } else { 0.0 };
    for q in &mut mesh.positions {
        q.z -= lowest + settle;
    }
}

/// The smallest angle between two directions, radians (0..pi).
fn angle_between(a: f32, b: f32) -> f32 {
    let d = (a - b).rem_euclid(TAU);
    d.min(TAU - d)
}
