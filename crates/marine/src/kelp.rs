//! Kelp: a tall stem whose heading wanders as a Brownian process drifting up and with the
//! current, carrying wavy blades (planar, bounded by two sinusoids) at fixed intervals, each
//! turned from around the stem toward below the current (current plus gravity); after
//! Infinigen's Kelp (supplement 7.3.7).

use std::f32::consts::{PI, TAU};
use std::ops::RangeInclusive;

use glam::{Quat, Vec3};
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::{Params, Visitor, clamp_count as count, clamp_real as real};
use strata_mesh::TriMesh;
use strata_plants::{Detail, Plant, Species, geom};

use crate::assemble::{Measure, part, plant, scale_to};
use crate::current::{self, Current};
use crate::look::{material, painted, painted_along, vary};
use crate::random::{between, gauss, signed, unit};
use crate::surface::strip;

/// The stem's top lies in this range (metres): kelp forests reach toward the surface.
pub const HEIGHT: (f32, f32) = (2.0, 10.0);

const AXIS_SHIFT: RangeInclusive<f64> = 0.0..=0.5;
const AXIS_LENGTH: RangeInclusive<f64> = 2.2..=11.0;
const AXIS_NOISE_STDDEV: RangeInclusive<f64> = 0.0..=0.5;
const LEAF_SCALE: RangeInclusive<f64> = 0.3..=2.0;
const LEAF_LENGTH: RangeInclusive<f64> = 0.2..=1.2;
const LEAF_WIDTH: RangeInclusive<f64> = 0.03..=0.3;
const LEAF_Z_DISPLACEMENT: RangeInclusive<f64> = 0.0..=0.05;
const LEAF_ROTATION_PERTURB: RangeInclusive<f64> = 0.0..=0.8;
const LEAF_TILT: RangeInclusive<f64> = 0.0..=1.5;
const LEAF_PROBABILITY: RangeInclusive<f64> = 0.2..=1.0;
const LEAF_ROTATION_STRIDE: RangeInclusive<f64> = 0.0..=std::f64::consts::PI;
const LEAF_ROTATION_INTERPOLATION: RangeInclusive<f64> = 0.0..=1.0;
const LEAF_COUNT: RangeInclusive<i64> = 5..=120;

/// Steps of the stem's Brownian walk, whatever the detail (Far samples the same walk).
const STEM_STEPS: usize = 64;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KelpParams {
    pub ocean_current: f64,
    pub current_heading: f64,
    pub axis_shift: f64,
    pub axis_length: f64,
    pub axis_noise_stddev: f64,
    pub leaf_scale: f64,
    pub leaf_float_curve_length: f64,
    pub leaf_float_curve_width: f64,
    pub leaf_float_curve_z_displacement: f64,
    pub leaf_rotation_perturb: f64,
    pub leaf_tilt: f64,
    pub leaf_instance_probability: f64,
    pub leaf_instance_rotation_stride: f64,
    pub leaf_instance_rotation_interpolation_factor: f64,
    pub leaf_instance_count: i64,
}

impl Default for KelpParams {
    fn default() -> Self {
        KelpParams {
            ocean_current: 0.3,
            current_heading: 0.0,
            axis_shift: 0.1,
            axis_length: 5.0,
            axis_noise_stddev: 0.15,
            leaf_scale: 1.0,
            leaf_float_curve_length: 0.6,
            leaf_float_curve_width: 0.14,
            leaf_float_curve_z_displacement: 0.015,
            leaf_rotation_perturb: 0.25,
            leaf_tilt: 0.4,
            leaf_instance_probability: 0.85,
            leaf_instance_rotation_stride: 2.4,
            leaf_instance_rotation_interpolation_factor: 0.6,
            leaf_instance_count: 50,
        }
    }
}

impl Params for KelpParams {
    fn visit(&self, v: &mut dyn Visitor) {
        v.number(
            "ocean_current",
            self.ocean_current,
            current::STRENGTH,
            "horizontal drift of the stem per metre of rise",
        );
        v.number(
            "current_heading",
            self.current_heading,
            current::HEADING,
            "direction the current flows toward, radians from +x",
        );
        v.number(
            "axis_shift",
            self.axis_shift,
            AXIS_SHIFT,
            "drift across the current per metre of rise (side by seed)",
        );
        v.number("axis_length", self.axis_length, AXIS_LENGTH, "stem length, metres");
        v.number(
            "axis_noise_stddev",
            self.axis_noise_stddev,
            AXIS_NOISE_STDDEV,
            "wander of the stem's heading per step",
        );
        v.number(
            "leaf_scale",
            self.leaf_scale,
            LEAF_SCALE,
            "size of every blade, times the blade curve's length and width",
        );
        v.number("leaf_float_curve_length", self.leaf_float_curve_length, LEAF_LENGTH, "blade length, metres");
        v.number(
            "leaf_float_curve_width",
            self.leaf_float_curve_width,
            LEAF_WIDTH,
            "blade width at its widest, metres",
        );
        v.number(
            "leaf_float_curve_z_displacement",
            self.leaf_float_curve_z_displacement,
            LEAF_Z_DISPLACEMENT,
            "amplitude of the blade's waves, metres",
        );
        v.number(
            "leaf_rotation_perturb",
            self.leaf_rotation_perturb,
            LEAF_ROTATION_PERTURB,
            "random turn of each blade, radians",
        );
        v.number("leaf_tilt", self.leaf_tilt, LEAF_TILT, "roll of each blade about its length, radians");
        v.number(
            "leaf_instance_probability",
            self.leaf_instance_probability,
            LEAF_PROBABILITY,
            "chance that a blade grows at each place along the stem",
        );
        v.number(
            "leaf_instance_rotation_stride",
            self.leaf_instance_rotation_stride,
            LEAF_ROTATION_STRIDE,
            "turn about the stem from one blade to the next, radians",
        );
        v.number(
            "leaf_instance_rotation_interpolation_factor",
            self.leaf_instance_rotation_interpolation_factor,
            LEAF_ROTATION_INTERPOLATION,
            "how far blades turn from around the stem toward below the current",
        );
        v.integer(
            "leaf_instance_count",
            self.leaf_instance_count,
            LEAF_COUNT,
            "places along the stem where a blade may grow",
        );
    }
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
    let flow = Current::new(real(p.ocean_current, current::STRENGTH), real(p.current_heading, current::HEADING));
    let shift = real(p.axis_shift, AXIS_SHIFT);
    let length = real(p.axis_length, AXIS_LENGTH);
    let noise = real(p.axis_noise_stddev, AXIS_NOISE_STDDEV);
    let leaf_scale = real(p.leaf_scale, LEAF_SCALE);
    let blade_length = real(p.leaf_float_curve_length, LEAF_LENGTH) * leaf_scale;
    let blade_width = real(p.leaf_float_curve_width, LEAF_WIDTH) * leaf_scale;
    let wave = real(p.leaf_float_curve_z_displacement, LEAF_Z_DISPLACEMENT) * leaf_scale;
    let perturb = real(p.leaf_rotation_perturb, LEAF_ROTATION_PERTURB);
    let tilt = real(p.leaf_tilt, LEAF_TILT);
    let probability = real(p.leaf_instance_probability, LEAF_PROBABILITY);
    let stride = real(p.leaf_instance_rotation_stride, LEAF_ROTATION_STRIDE);
    let interpolation = real(p.leaf_instance_rotation_interpolation_factor, LEAF_ROTATION_INTERPOLATION);
    let places = count(p.leaf_instance_count, LEAF_COUNT) as usize;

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
