//! Kelp: a tall stem whose heading wanders as a Brownian process drifting up and with the
//! current, carrying wavy blades (planar, bounded by two sinusoids) at fixed intervals, each
//! turned from around the stem toward below the current (current plus gravity); after
//! Infinigen's Kelp (supplement 7.3.7).

use std::f32::consts::{PI, TAU};

use glam::{Quat, Vec3};
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::Params;
use strata_mesh::TriMesh;
use strata_plants::{Detail, Plant, Species, geom};

use crate::assemble::{Measure, part, plant, scale_to};
use crate::current::{self, Current};
use crate::look::{material, painted, painted_along, vary};
use crate::random::{between, gauss, signed, unit};
use crate::surface::strip;

/// The stem's top lies in this range (metres): kelp forests reach toward the surface.
pub const HEIGHT: (f32, f32) = (2.0, 10.0);

/// Steps of the stem's Brownian walk, whatever the detail (Far samples the same walk).
const STEM_STEPS: usize = 64;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
pub struct KelpParams {
    /// horizontal drift of the stem per metre of rise
    #[param(range = current::STRENGTH, default = 0.3)]
    pub ocean_current: f64,
    /// direction the current flows toward, radians from +x
    #[param(range = current::HEADING, default = 0.0)]
    pub current_heading: f64,
    /// drift across the current per metre of rise (side by seed)
    #[param(range = 0.0..=0.5, default = 0.1)]
    pub axis_shift: f64,
    /// stem length, metres
    #[param(range = 2.2..=11.0, default = 5.0, unit = "m")]
    pub axis_length: f64,
    /// wander of the stem's heading per step
    #[param(range = 0.0..=0.5, default = 0.15)]
    pub axis_noise_stddev: f64,
    /// size of every blade, times the blade curve's length and width
    #[param(range = 0.3..=2.0, default = 1.0)]
    pub leaf_scale: f64,
    /// blade length, metres
    #[param(range = 0.2..=1.2, default = 0.6, unit = "m")]
    pub leaf_float_curve_length: f64,
    /// blade width at its widest, metres
    #[param(range = 0.03..=0.3, default = 0.14, unit = "m")]
    pub leaf_float_curve_width: f64,
    /// amplitude of the blade's waves, metres
    #[param(range = 0.0..=0.05, default = 0.015, unit = "m")]
    pub leaf_float_curve_z_displacement: f64,
    /// random turn of each blade, radians
    #[param(range = 0.0..=0.8, default = 0.25, unit = "rad")]
    pub leaf_rotation_perturb: f64,
    /// roll of each blade about its length, radians
    #[param(range = 0.0..=1.5, default = 0.4, unit = "rad")]
    pub leaf_tilt: f64,
    /// chance that a blade grows at each place along the stem
    #[param(range = 0.2..=1.0, default = 0.85)]
    pub leaf_instance_probability: f64,
    /// turn about the stem from one blade to the next, radians
    #[param(range = 0.0..=std::f64::consts::PI, default = 2.4, unit = "rad")]
    pub leaf_instance_rotation_stride: f64,
    /// how far blades turn from around the stem toward below the current
    #[param(range = 0.0..=1.0, default = 0.6)]
    pub leaf_instance_rotation_interpolation_factor: f64,
    /// places along the stem where a blade may grow
    #[param(range = 5..=120, default = 50)]
    pub leaf_instance_count: i64,
}

pub fn species() -> Species<KelpParams> {
    Species {
        name: "kelp",
        class: "kelp",
        description: "a tall kelp stem drifting with the current, with wavy blades hanging below it",
        params: KelpParams::default(),
        build,
    }
}

const BLADE: Vec3 = Vec3::new(0.15, 0.11, 0.025);
const STEM: Vec3 = Vec3::new(0.09, 0.07, 0.025);

/// The blade curve: planar, between two sinusoids, waved out of its plane.
struct Blade {
    length: f32,
    width: f32,
    wave: f32,
}

impl Blade {
    /// Half width at `s` (0 at the stem, 1 at the tip): a narrow stalk, widest a third of
    /// the way, pointed at the tip.
    fn half_width(&self, s: f32) -> f32 {
        0.5 * self.width * (0.06 + 0.94 * libm::sinf(PI * libm::powf(s, 0.7)))
    }

    /// The blade from `root` along the unit directions `heading(s)`, its width across
    /// `side_of(direction)`; its waves start at `phase`.
    fn mesh(
        &self,
        root: Vec3,
        heading: impl Fn(f32) -> Vec3,
        side_of: impl Fn(Vec3) -> Vec3,
        phase: f32,
        detail: Detail,
    ) -> TriMesh {
        let (along, across) = match detail {
            Detail::Near => (12, 5),
            Detail::Far => (4, 2),
        };
        // The midrib, stepped along its curving heading; a blade low on the stem comes to
        // lie along the sea floor instead of reaching into it.
        let floor = 0.5 * self.width + 1.5 * self.wave;
        let step = self.length / (along - 1) as f32;
        let mut spine = vec![root];
        for i in 1..along {
            let s = (i as f32 - 0.5) / (along - 1) as f32;
            let mut next = spine[i - 1] + heading(s) * step;
            if next.z < floor {
                let level = heading(s).with_z(0.0).try_normalize().unwrap_or(Vec3::X);
                next = spine[i - 1] + level * step;
                next.z = next.z.max(floor.min(spine[i - 1].z));
            }
            spine.push(next);
        }
        // Waves run along the blade, strongest at its edges (the ruffled margin).
        let lift = |s: f32, x: f32| {
            self.wave
                * (libm::sinf(TAU * 3.0 * s + phase) * libm::powf(x.abs(), 1.5)
                    + 0.4 * libm::sinf(TAU * 1.3 * s + 2.0 * phase))
        };
        strip(&spine, |_, tangent| side_of(tangent), |s| self.half_width(s), lift, across)
    }
}

/// The stem's path: a heading that drifts toward `drift` and wanders by `noise` per step.
fn stem_path(seed: Seed, length: f32, drift: Vec3, noise: f32) -> Vec<Vec3> {
    let mut rng = seed.child("stem").rng();
    let step = length / STEM_STEPS as f32;
    let mut heading = Vec3::Z;
    let mut path = vec![Vec3::ZERO];
    for _ in 0..STEM_STEPS {
        let kick = Vec3::new(gauss(&mut rng), gauss(&mut rng), 0.3 * gauss(&mut rng)) * noise;
        // Pulled back toward the drift each step, so the wander stays a wander.
        heading = (heading + kick + (drift - heading) * 0.25).try_normalize().unwrap_or(Vec3::Z);
        heading.z = heading.z.max(0.2);
        let last = *path.last().unwrap();
        path.push(last + heading.normalize() * step);
    }
    path
}

fn build(p: &KelpParams, seed: Seed, detail: Detail) -> Plant {
    let p = &p.clamped();
    let flow = Current::new(p.ocean_current as f32, p.current_heading as f32);
    let shift = p.axis_shift as f32;
    let length = p.axis_length as f32;
    let noise = p.axis_noise_stddev as f32;
    let leaf_scale = p.leaf_scale as f32;
    let blade_length = p.leaf_float_curve_length as f32 * leaf_scale;
    let blade_width = p.leaf_float_curve_width as f32 * leaf_scale;
    let wave = p.leaf_float_curve_z_displacement as f32 * leaf_scale;
    let perturb = p.leaf_rotation_perturb as f32;
    let tilt = p.leaf_tilt as f32;
    let probability = p.leaf_instance_probability as f32;
    let stride = p.leaf_instance_rotation_stride as f32;
    let interpolation = p.leaf_instance_rotation_interpolation_factor as f32;
    let places = p.leaf_instance_count as u32 as usize;

    let mut rng = seed.child("kelp").rng();
    let side_sign = if unit(&mut rng) < 0.5 { -1.0 } else { 1.0 };
    let drift = (Vec3::Z + flow.vector() + flow.across() * shift * side_sign).normalize();
    let length = length * between(&mut rng, 0.85, 1.15);
    let path = stem_path(seed, length, drift, noise);
    let blade_colour = vary(&mut rng, BLADE, 0.15);
    let stem_colour = vary(&mut rng, STEM, 0.1);

    // Far samples every fourth point of the same walk: the same stem, coarser.
    let (every, sides) = match detail {
        Detail::Near => (1, 8),
        Detail::Far => (4, 4),
    };
    let coarse: Vec<Vec3> = path.iter().step_by(every).copied().collect();
    let radii: Vec<f32> = (0..coarse.len()).map(|i| 0.014 - 0.007 * i as f32 / (coarse.len() - 1) as f32).collect();
    let stem = painted(geom::tube(&coarse, &radii, sides, true), stem_colour);

    // Blades hang toward below the current: the current plus gravity.
    let below = (flow.vector() - Vec3::Z * 0.5).normalize();
    let mut blades = TriMesh::default();
    let mut grown = 0;
    for k in 0..places {
        let mut rng = seed.child("blade").index(k as u64).rng();
        let chance = unit(&mut rng);
        // The topmost place always carries a blade: no stem ends bare.
        if chance > probability && !(k + 1 == places && grown == 0) {
            continue;
        }
        grown += 1;
        let t = 0.06 + 0.92 * (k as f32 + 0.5) / places as f32;
        let at = ((t * STEM_STEPS as f32) as usize).min(STEM_STEPS - 1);
        let (root, tangent) = (path[at], (path[at + 1] - path[at]).normalize());
        let around = Quat::from_axis_angle(tangent, stride * k as f32);
        let outward = around * tangent.any_orthonormal_vector();
        let jolt = Quat::from_axis_angle(
            Vec3::new(signed(&mut rng), signed(&mut rng), signed(&mut rng)).try_normalize().unwrap_or(Vec3::X),
            perturb * gauss(&mut rng),
        );
        let start = jolt * outward.lerp(below, interpolation).try_normalize().unwrap_or(below);
        // Blades near the holdfast and the tip are younger and smaller.
        let size = (0.55 + 0.45 * libm::sinf(PI * t)) * between(&mut rng, 0.85, 1.15);
        let blade = Blade { length: blade_length * size, width: blade_width * size, wave };
        let roll = tilt * (1.0 + 0.3 * signed(&mut rng));
        let heading = |s: f32| start.lerp(below, 0.6 * s).try_normalize().unwrap_or(below);
        let side_of = |direction: Vec3| {
            let side = direction.cross(tangent).try_normalize().unwrap_or_else(|| direction.any_orthonormal_vector());
            Quat::from_axis_angle(direction, roll) * side
        };
        let mesh = blade.mesh(root, heading, side_of, TAU * unit(&mut rng), detail);
        let tip = vary(&mut rng, blade_colour * 1.3, 0.08);
        geom::append(&mut blades, &painted_along(mesh, blade_colour, tip));
    }

    let mut kelp = plant([
        part("Stem", material("kelp", stem_colour, 0.55, 0.1), false, stem),
        part("Leaves", material("kelp", blade_colour, 0.45, 0.35), true, blades),
    ]);
    let height = Measure::Height.of(&kelp);
    scale_to(&mut kelp, Measure::Height, height.clamp(HEIGHT.0, HEIGHT.1));
    kelp
}
