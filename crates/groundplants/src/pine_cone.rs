//! A fallen pine cone: woody scales on a golden-angle (phyllotaxis) spiral around a spindle,
//! opening away from the axis, lying on its side; after Infinigen's Pinecone parameters.

use std::f32::consts::{FRAC_PI_2, PI, TAU};

use glam::{Affine3A, Quat, Vec2, Vec3};
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::Params;
use strata_mesh::TriMesh;
use strata_plants::{Detail, Plant, Species, geom};

use crate::assemble::{Measure, fit, part, plant, rest_on_ground};
use crate::loft::{loft, revolve};
use crate::look::{bark, painted, vary};
use crate::paths::heading;
use crate::random::{gauss, unit};

/// The cone's length (its largest extent, lying down) lies in this range (metres).
pub const LENGTH: (f32, f32) = (0.05, 0.12);

/// The divergence angle between successive scales, 2 pi (1 - 1 / phi).
const GOLDEN_ANGLE: f32 = 2.399_963;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
pub struct PineConeParams {
    /// cone length, metres
    #[param(range = 0.05..=0.12, default = 0.08, unit = "m")]
    pub length: f64,
    /// widest radius over the length
    #[param(range = 0.2..=0.45, default = 0.3)]
    pub profile_curve_radius: f64,
    /// scales on the spiral
    #[param(range = 40..=160, default = 90)]
    pub bud_instance_count: i64,
    /// scale angle from the axis (opening), radians
    #[param(range = 0.3..=1.3, default = 0.8, unit = "rad")]
    pub max_bud_rotation: f64,
    /// random turn of each scale, radians
    #[param(range = 0.0..=0.3, default = 0.1, unit = "rad")]
    pub bud_instance_rotation_perturbation: f64,
    /// scale size multiplier
    #[param(range = 0.7..=1.4, default = 1.0)]
    pub bud_float_curve_scales: f64,
    /// stalk left at the base, metres
    #[param(range = 0.0..=0.02, default = 0.008, unit = "m")]
    pub stem_height: f64,
}

pub fn species() -> Species<PineConeParams> {
    Species {
        name: "pine_cone",
        class: "pine_cone",
        description: "a fallen pine cone: woody scales on a golden-angle spiral, lying on its side",
        params: PineConeParams::default(),
        build,
    }
}

const BROWN: Vec3 = Vec3::new(0.16, 0.085, 0.04);

fn build(p: &PineConeParams, seed: Seed, detail: Detail) -> Plant {
    let p = &p.clamped();
    let length = p.length as f32;
    let radius = length * p.profile_curve_radius as f32;
    let scales = p.bud_instance_count as u32;
    let opening = p.max_bud_rotation as f32;
    let perturbation = p.bud_instance_rotation_perturbation as f32;
    let size = p.bud_float_curve_scales as f32;
    let stalk = p.stem_height as f32;
    // The envelope the scale tips reach, and the thinner spindle they grow from.
    let envelope = |u: f32| radius * libm::powf(libm::sinf(PI * libm::powf(u, 0.85)).max(0.0), 0.8);
    let spindle = |u: f32| 0.35 * envelope(u) + 0.02 * radius;

    let mut mesh = core(length, &spindle, detail);
    let tone = vary(&mut seed.child("colour").rng(), BROWN, 0.15);
    mesh = painted(mesh, tone * 0.8);
    for i in 0..scales {
        let mut rng = seed.child("scale").index(i as u64).rng();
        let u = 0.04 + 0.92 * (i as f32 + 0.5) / scales as f32;
        let azimuth = GOLDEN_ANGLE * i as f32 + 0.5 * perturbation * gauss(&mut rng);
        // Scales near the tip stay closer to the axis; all open by about `opening`.
        let tilt = (opening * (1.0 - 0.35 * u) + perturbation * gauss(&mut rng)).clamp(0.1, 1.5);
        let root = heading(azimuth, FRAC_PI_2) * spindle(u) * 0.7 + Vec3::Z * length * u;
        let dir = heading(azimuth, tilt);
        let reach = ((envelope(u) - spindle(u) * 0.7).max(0.1 * radius) / libm::sinf(tilt).max(0.3)).min(0.35 * length);
        let scale = scale_mesh(root, dir, reach * size, detail);
        geom::append(&mut mesh, &painted(scale, vary(&mut rng, tone, 0.1) * (0.8 + 0.4 * u)));
    }
    let stalk_mesh = (stalk > 0.0005).then(|| {
        let path = [Vec3::Z * 0.3 * length * 0.04, -Vec3::Z * stalk];
        painted(geom::tube(&path, &[0.06 * radius, 0.05 * radius], 5, true), tone * 0.7)
    });

    // Lay it down: the axis horizontal, turned to a random heading, centred on the origin.
    let mut rng = seed.child("pose").rng();
    let pose = Affine3A::from_quat(
        Quat::from_rotation_z(TAU * unit(&mut rng)) * Quat::from_rotation_y(FRAC_PI_2 + 0.15 * gauss(&mut rng)),
    ) * Affine3A::from_translation(-Vec3::Z * 0.5 * length);
    let mut plant = plant([
        part("Scales", bark(tone), false, geom::transformed(&mesh, pose)),
        stalk_mesh.and_then(|m| part("Stem", bark(tone * 0.7), false, geom::transformed(&m, pose))),
    ]);
    fit(&mut plant, Measure::Across, LENGTH.0, LENGTH.1);
    rest_on_ground(&mut plant);
    plant
}

/// The spindle the scales grow from: a closed body of revolution along z.
fn core(length: f32, spindle: &impl Fn(f32) -> f32, detail: Detail) -> TriMesh {
    let (around, rings) = match detail {
        Detail::Near => (10, 8),
        Detail::Far => (5, 3),
    };
    let profile: Vec<Vec2> =
        (1..=rings).map(|i| i as f32 / (rings + 1) as f32).map(|u| Vec2::new(spindle(u), u * length)).collect();
    revolve(&profile, around, |_, _| 1.0, Some(0.0), Some(length))
}

/// One woody scale: a closed, flattened spatula from `root` along `dir`, wide across the
/// spiral (tangentially), thickest towards its tip.
fn scale_mesh(root: Vec3, dir: Vec3, reach: f32, detail: Detail) -> TriMesh {
    let side = Vec3::Z.cross(dir.with_z(0.0)).try_normalize().unwrap_or_else(|| dir.any_orthonormal_vector());
    let side = (side - dir * side.dot(dir)).normalize();
    let up = dir.cross(side);
    let (stations, around): (&[(f32, f32)], u32) = match detail {
        // (fraction along, half-width over reach)
        Detail::Near => (&[(0.3, 0.22), (0.65, 0.38), (0.88, 0.33)], 6),
        Detail::Far => (&[(0.6, 0.38)], 4),
    };
    let rings: Vec<Vec<Vec3>> = stations
        .iter()
        .map(|&(s, w)| {
            let centre = root + dir * reach * s;
            let (half_width, half_thickness) = (w * reach, (0.06 + 0.1 * s) * reach);
            (0..around)
                .map(|k| {
                    let a = TAU * k as f32 / around as f32;
                    centre + side * libm::cosf(a) * half_width + up * libm::sinf(a) * half_thickness
                })
                .collect()
        })
        .collect();
    loft(&rings, Some(root), Some(root + dir * reach))
}
