//! Snail shells (conch, auger, volute, nautilus): a cross-section (an ellipse blended with
//! a star for spikes, pressed in where it meets the previous whorl) swept along a growth
//! spiral: each growth step turns it by a constant angle, scales it by a constant ratio and
//! moves it along and away from the axis, so the whole is self-similar; after Infinigen's
//! Snail (supplement 7.5.1). The whorls are bridged into one closed surface: from a pole
//! at the apex, out to the flared lip, and back inside through the opening to a pole
//! within. Texture coordinates: u along growth (apex 0, lip 1), v around the section.

use std::f32::consts::{FRAC_PI_2, TAU};

use glam::{Affine3A, Quat, Vec3};
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::Params;
use strata_plants::{Detail, Plant, Species};

use crate::assemble::{Measure, move_by, part, plant, rest_on_ground, scale_to};
use crate::look::{drawn, material};
use crate::random::{between, signed, unit};
use crate::surface::loft;

/// The shell's longest side lies in this range (metres).
pub const SIZE: (f32, f32) = (0.03, 0.2);

/// Points of the star the section is blended with (ridges running along the whorls).
const STAR_POINTS: f32 = 5.0;
/// The opening's wall: the section inside the lip, as a fraction of the outer section.
const INSIDE: f32 = 0.82;
/// How far (turns) the inner surface runs back into the shell from the lip.
const DEPTH: f32 = 0.3;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct SnailParams {
    /// longest side of the shell, metres
    #[param(range = 0.03..=0.2, unit = "m")]
    pub size: f64,
    /// the section's extent along the axis over its extent across
    #[param(range = 0.4..=1.6)]
    pub cross_section_affine_ratio: f64,
    /// how far the section is blended toward a star: ridges and knobs
    #[param(range = 0.0..=0.6)]
    pub cross_section_spiky_perturbation: f64,
    /// how far the section's inner side is pressed in by the previous whorl
    #[param(range = 0.0..=0.6)]
    pub cross_section_concavity: f64,
    /// distance of the section from the axis, over its radius
    #[param(range = 0.0..=2.0)]
    pub lateral_movement: f64,
    /// move along the axis per turn, over the section's radius
    #[param(range = 0.0..=3.0)]
    pub longitudinal_movement: f64,
    /// growth steps per turn (a knob on the shoulder each step)
    #[param(range = 6..=40)]
    pub rotation_frequency: i64,
    /// section scale kept from one growth step to the one before
    #[param(range = 0.9..=0.995)]
    pub scaling_ratio: f64,
    /// turns from the apex to the lip
    #[param(range = 1.0..=12.0)]
    pub loop_count: f64,
}

pub fn conch() -> Species<SnailParams> {
    Species {
        name: "conch",
        class: "shell",
        description: "a conch shell: a spiky, stout spire over a wide last whorl",
        params: SnailParams {
            size: 0.15,
            cross_section_affine_ratio: 1.3,
            cross_section_spiky_perturbation: 0.35,
            cross_section_concavity: 0.1,
            lateral_movement: 0.7,
            longitudinal_movement: 1.5,
            rotation_frequency: 9,
            scaling_ratio: 0.96,
            loop_count: 5.0,
        },
        build: |p, seed, detail| build(p, seed, detail, &CONCH_COLOURS),
    }
}

pub fn auger() -> Species<SnailParams> {
    Species {
        name: "auger",
        class: "shell",
        description: "an auger shell: a long, thin spire of many slowly growing whorls",
        params: SnailParams {
            size: 0.08,
            cross_section_affine_ratio: 1.0,
            cross_section_spiky_perturbation: 0.03,
            cross_section_concavity: 0.15,
            lateral_movement: 0.75,
            longitudinal_movement: 1.9,
            rotation_frequency: 24,
            scaling_ratio: 0.99,
            loop_count: 10.0,
        },
        build: |p, seed, detail| build(p, seed, detail, &AUGER_COLOURS),
    }
}

pub fn volute() -> Species<SnailParams> {
    Species {
        name: "volute",
        class: "shell",
        description: "a volute shell: a smooth, swollen last whorl under a low spire",
        params: SnailParams {
            size: 0.1,
            cross_section_affine_ratio: 1.6,
            cross_section_spiky_perturbation: 0.08,
            cross_section_concavity: 0.2,
            lateral_movement: 0.6,
            longitudinal_movement: 0.7,
            rotation_frequency: 12,
            scaling_ratio: 0.96,
            loop_count: 4.0,
        },
        build: |p, seed, detail| build(p, seed, detail, &VOLUTE_COLOURS),
    }
}

pub fn nautilus() -> Species<SnailParams> {
    Species {
        name: "nautilus",
        class: "shell",
        description: "a nautilus shell: a flat spiral whose fast-growing last whorl hides the others",
        params: SnailParams {
            size: 0.15,
            cross_section_affine_ratio: 1.2,
            cross_section_spiky_perturbation: 0.01,
            cross_section_concavity: 0.45,
            lateral_movement: 1.1,
            longitudinal_movement: 0.0,
            rotation_frequency: 30,
            scaling_ratio: 0.96,
            loop_count: 2.5,
        },
        build: |p, seed, detail| build(p, seed, detail, &NAUTILUS_COLOURS),
    }
}

/// Colour ramps (linear albedo) a shell's colour is drawn from.
const CONCH_COLOURS: [Vec3; 3] = [Vec3::new(0.7, 0.55, 0.45), Vec3::new(0.65, 0.45, 0.35), Vec3::new(0.6, 0.5, 0.4)];
const AUGER_COLOURS: [Vec3; 3] = [Vec3::new(0.6, 0.5, 0.35), Vec3::new(0.45, 0.3, 0.18), Vec3::new(0.65, 0.6, 0.5)];
const VOLUTE_COLOURS: [Vec3; 3] = [Vec3::new(0.55, 0.35, 0.2), Vec3::new(0.6, 0.45, 0.3), Vec3::new(0.4, 0.22, 0.12)];
const NAUTILUS_COLOURS: [Vec3; 2] = [Vec3::new(0.75, 0.68, 0.55), Vec3::new(0.68, 0.55, 0.42)];

/// The growth law, in units of the lip's section radius; the apex is at the origin and the
/// shell grows down the z axis.
struct Spiral {
    affine: f32,
    spiky: f32,
    concavity: f32,
    lateral: f32,
    longitudinal: f32,
    steps_per_turn: f32,
    /// Section scale gained per turn (the inverse scaling ratio to the power of the steps).
    growth: f32,
    loops: f32,
}

impl Spiral {
    /// Section scale at `t` turns from the apex: 1 at the lip.
    fn scale(&self, t: f32) -> f32 {
        libm::powf(self.growth, t - self.loops)
    }

    /// The section's centre and its outward radial direction at `t`. Moving each step in
    /// proportion to its scale sums to positions in proportion to the scale: the axial
    /// drop per turn `longitudinal * scale` integrates to `longitudinal / ln(growth) * scale`.
    fn centre(&self, t: f32) -> (Vec3, Vec3) {
        let (s, c) = libm::sincosf(-TAU * t);
        let radial = Vec3::new(c, s, 0.0);
        let scale = self.scale(t);
        let drop = self.longitudinal / libm::logf(self.growth).max(1e-3);
        (scale * (radial * self.lateral - Vec3::Z * drop), radial)
    }

    /// Section radius at angle `phi` (0 outward, pi/2 toward the apex, pi toward the axis),
    /// `knobs` (0..1) how far the star's points swell at this growth step.
    fn section(&self, phi: f32, knobs: f32) -> f32 {
        let star = libm::powf(libm::cosf(STAR_POINTS * (phi - 0.6)).max(0.0), 6.0);
        let pressed = libm::powf((-libm::cosf(phi)).max(0.0), 2.0);
        (1.0 + self.spiky * star * knobs) * (1.0 - self.concavity * pressed)
    }

    /// The ring of `around` section points at `t`, `wall` times the section's size.
    fn ring(&self, t: f32, around: usize, wall: f32, knobbed: bool) -> Vec<Vec3> {
        let (centre, radial) = self.centre(t);
        let scale = self.scale(t) * wall;
        let knobs = if knobbed {
            0.35 + 0.65 * libm::powf(libm::cosf(TAU * self.steps_per_turn * t).max(0.0), 3.0)
        } else {
            0.6
        };
        (0..around)
            .map(|k| {
                let phi = TAU * k as f32 / around as f32;
                let (s, c) = libm::sincosf(phi);
                let r = self.section(phi, knobs) * scale;
                centre + radial * (r * c) + Vec3::Z * (r * s * self.affine)
            })
            .collect()
    }
}

fn build(p: &SnailParams, seed: Seed, detail: Detail, colours: &[Vec3]) -> Plant {
    let p = &p.clamped();
    let size = p.size as f32;
    let steps = p.rotation_frequency as u32 as f32;
    let ratio = p.scaling_ratio as f32;
    let spiral = Spiral {
        affine: p.cross_section_affine_ratio as f32,
        spiky: p.cross_section_spiky_perturbation as f32,
        concavity: p.cross_section_concavity as f32,
        lateral: p.lateral_movement as f32,
        longitudinal: p.longitudinal_movement as f32,
        steps_per_turn: steps,
        growth: libm::powf(ratio, -steps),
        loops: p.loop_count as f32,
    };
    // Knobs are detail: Far keeps the whorls' outline with the star's mean swelling.
    let (rings_per_turn, around, inner_rings, knobbed) = match detail {
        Detail::Near => (28.0, 24, 6, true),
        Detail::Far => (8.0, 8, 2, false),
    };
    // Whorls below a fortieth of the lip's size are a point at any scale the shell is
    // seen at (and smaller ones degenerate in single precision): the sweep starts there.
    let first = (spiral.loops - libm::logf(40.0) / libm::logf(spiral.growth)).max(0.0);
    let outer = ((spiral.loops - first) * rings_per_turn).ceil().max(2.0) as usize;
    let mut rings = Vec::new();
    let mut u = Vec::new();
    for i in 0..=outer {
        let t = first + (spiral.loops - first) * i as f32 / outer as f32;
        rings.push(spiral.ring(t, around, 1.0, knobbed));
        u.push(t / spiral.loops);
    }
    // The lip flares out, then the wall turns back in through the opening.
    rings.push(spiral.ring(spiral.loops, around, 1.04, knobbed));
    u.push(1.0);
    for i in 0..=inner_rings {
        let t = spiral.loops - DEPTH * i as f32 / inner_rings as f32;
        rings.push(spiral.ring(t, around, INSIDE, knobbed));
        u.push(1.0);
    }
    let apex = spiral.centre(first).0;
    let inside = spiral.centre(spiral.loops - DEPTH).0;
    let mut mesh = loft(&rings, &u, Some(apex), Some(inside));

    let mut rng = seed.child("snail").rng();
    let colour = drawn(&mut rng, colours, 0.5, 0.5, 0.1);
    // The apex is the oldest growth: worn paler.
    mesh.colors = mesh.uvs.iter().map(|uv| colour.lerp(Vec3::splat(0.7), 0.3 * (1.0 - uv.x))).collect();
    let mut snail = plant([part("Shell", material("shell", colour, 0.35, 0.05), false, mesh)]);

    // A tall shell rests on its side, a flat spiral on its face; either turned any way.
    let (lo, hi) = snail.bounds().unwrap_or((Vec3::ZERO, Vec3::ONE));
    let extent = hi - lo;
    let roll = Quat::from_rotation_z(TAU * unit(&mut rng));
    let lay = if extent.z > 0.8 * extent.x.max(extent.y) {
        Quat::from_rotation_x(FRAC_PI_2 + 0.15 * signed(&mut rng))
    } else {
        Quat::from_rotation_x(0.1 * signed(&mut rng))
    };
    let turn = Quat::from_rotation_z(TAU * unit(&mut rng)) * lay * roll;
    move_by(&mut snail, Affine3A::from_quat(turn));
    scale_to(&mut snail, Measure::Longest, (size * between(&mut rng, 0.85, 1.15)).clamp(SIZE.0, SIZE.1));
    rest_on_ground(&mut snail);
    snail
}
