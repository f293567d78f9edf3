//! Jellyfish: a bell (an outer dome minus an inner one: one closed body with a surface
//! facing up and one facing down into the bell), long frilled oral arms hanging from under
//! its middle and short thin tentacles from its margin, both ribbons twisted about their
//! length (screw), tapered and displaced; after Infinigen's Jellyfish (supplement 7.5.2).
//! It floats: its origin is the centre of its bounds.

use std::f32::consts::{FRAC_PI_2, TAU};

use glam::{Quat, Vec3};
use serde::{Deserialize, Serialize};
use strata_core::preset::Params;
use strata_core::{Rng, Seed};
use strata_mesh::TriMesh;
use strata_plants::{Detail, Plant, Species, geom};

use crate::assemble::{Measure, centre, part, plant, scale_to};
use crate::look::{drawn, material, painted_along, vary};
use crate::random::{between, signed, unit};
use crate::surface::{loft, strip};

/// The bell's width lies in this range (metres).
pub const SIZE: (f32, f32) = (0.1, 0.4);

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
pub struct JellyfishParams {
    /// bell radius, metres
    #[param(range = 0.05..=0.2, default = 0.1, unit = "m")]
    pub cap_scale: f64,
    /// bell height over its radius
    #[param(range = 0.3..=1.2, default = 0.6)]
    pub cap_height: f64,
    /// lobes and wobble of the bell's margin, over its radius
    #[param(range = 0.0..=0.2, default = 0.06)]
    pub cap_perturbation_scale: f64,
    /// long, more opaque oral arms under the bell
    #[param(range = 1..=8, default = 4)]
    pub long_opaque_tentacle_count: i64,
    /// short, transparent tentacles around the margin
    #[param(range = 4..=64, default = 24)]
    pub short_transparent_tentacle_count: i64,
    /// twist of a ribbon about its length from root to tip, radians
    #[param(range = 0.0..=12.0, default = 4.0, unit = "rad")]
    pub arm_screw_angle: f64,
    /// radius of the helix an arm winds along, over the bell radius
    #[param(range = 0.0..=0.3, default = 0.08)]
    pub arm_screw_offset: f64,
    /// width at a ribbon's tip over its width at the root
    #[param(range = 0.0..=1.0, default = 0.3)]
    pub arm_taper_factor: f64,
    /// sideways waves of the ribbons, over the bell radius
    #[param(range = 0.0..=0.5, default = 0.15)]
    pub arm_displacement_strength: f64,
    /// least distance between two arms' roots, over the bell radius
    #[param(range = 0.05..=0.6, default = 0.2)]
    pub arm_min_distance: f64,
    /// arms hang only where the bell's underside faces within this angle of down, radians
    #[param(range = 0.1..=1.4, default = 0.6, unit = "rad")]
    pub arm_placement_angle_threshold: f64,
    /// colour: pink, violet, blue, amber
    #[param(range = 0.0..=1.0, default = 0.4)]
    pub hue: f64,
}

pub fn species() -> Species<JellyfishParams> {
    Species {
        name: "jellyfish",
        class: "jellyfish",
        description: "a floating jellyfish: a translucent bell with frilled oral arms and fine tentacles",
        params: JellyfishParams::default(),
        build,
    }
}

const HUES: [Vec3; 4] =
    [Vec3::new(0.6, 0.3, 0.4), Vec3::new(0.4, 0.25, 0.6), Vec3::new(0.3, 0.45, 0.65), Vec3::new(0.65, 0.45, 0.2)];

/// The bell in units of its radius: an outer half-ellipsoid of height `height` over an
/// inner one, both lobed at the margin alike.
struct Bell {
    height: f32,
    perturbation: f32,
    phases: [f32; 3],
}

/// The inner dome's width and height over the outer's.
const INNER: (f32, f32) = (0.94, 0.55);
/// How far the inner dome starts below the margin (the margin's thickness).
const MARGIN: f32 = 0.03;

impl Bell {
    /// The margin's lobes at azimuth `phi`: a radial scale, and a height change.
    fn lobes(&self, phi: f32) -> (f32, f32) {
        let [a, b, c] = self.phases;
        let radial = 0.6 * libm::sinf(8.0 * phi + a) + 0.4 * libm::sinf(3.0 * phi + b);
        (1.0 + self.perturbation * radial, 0.5 * self.perturbation * libm::sinf(5.0 * phi + c))
    }

    /// A point of the bell at profile point (r, z) and azimuth `phi`: the lobes grow
    /// toward the margin.
    fn point(&self, r: f32, z: f32, phi: f32) -> Vec3 {
        let (radial, lift) = self.lobes(phi);
        let w = r * r;
        let r = r * (1.0 + (radial - 1.0) * w);
        Vec3::new(r * libm::cosf(phi), r * libm::sinf(phi), z + lift * w)
    }

    /// The underside's height at radius `r`.
    fn under(&self, r: f32) -> f32 {
        let a = libm::asinf((r / INNER.0).clamp(0.0, 1.0));
        INNER.1 * self.height * libm::cosf(a) - MARGIN
    }

    /// The radius where the underside's normal leans `lean` from straight down (0 under
    /// the middle, toward pi/2 at the margin): on the inner half-ellipse (w sin a, h cos a)
    /// the normal leans by atan(h/w tan a).
    fn leaning(&self, lean: f32) -> f32 {
        let h = INNER.1 * self.height;
        let a = libm::atanf(INNER.0 * libm::tanf(lean.min(1.5)) / h);
        INNER.0 * libm::sinf(a)
    }

    fn mesh(&self, detail: Detail) -> TriMesh {
        let (around, outer, inner) = match detail {
            Detail::Near => (48, 12, 8),
            Detail::Far => (12, 4, 3),
        };
        // Profile from the top down the outside to the margin, back up the inside.
        let mut profile = Vec::new();
        for k in 1..=outer {
            let a = FRAC_PI_2 * k as f32 / outer as f32;
            profile.push((libm::sinf(a), self.height * libm::cosf(a)));
        }
        for k in (1..=inner).rev() {
            let a = FRAC_PI_2 * k as f32 / inner as f32;
            profile.push((INNER.0 * libm::sinf(a), INNER.1 * self.height * libm::cosf(a) - MARGIN));
        }
        let rings: Vec<Vec<Vec3>> = profile
            .iter()
            .map(|&(r, z)| (0..around).map(|k| self.point(r, z, TAU * k as f32 / around as f32)).collect())
            .collect();
        let u: Vec<f32> = (0..rings.len()).map(|i| (i + 1) as f32 / (rings.len() + 1) as f32).collect();
        let top = Vec3::Z * self.height;
        let inside = Vec3::Z * self.under(0.0);
        loft(&rings, &u, Some(top), Some(inside))
    }
}

/// A hanging ribbon: from `root` down by `length`, winding along a helix and waving
/// sideways, twisting by `screw` about its length, tapering to `taper` of `width`.
struct Ribbon {
    root: Vec3,
    length: f32,
    width: f32,
    screw: f32,
    helix: f32,
    taper: f32,
    wave: f32,
    frill: f32,
}

impl Ribbon {
    fn mesh(&self, rng: &mut Rng, along: usize, across: usize) -> TriMesh {
        let (phase, turn) = (TAU * unit(rng), TAU * unit(rng));
        let sway = Quat::from_rotation_z(TAU * unit(rng)) * Vec3::X;
        let spine: Vec<Vec3> = (0..along)
            .map(|i| {
                let t = i as f32 / (along - 1) as f32;
                let spiral =
                    Quat::from_rotation_z(self.screw * t + turn) * Vec3::X - Quat::from_rotation_z(turn) * Vec3::X;
                let wave = sway * (self.wave * t * libm::sinf(TAU * 1.5 * t + phase));
                self.root - Vec3::Z * (self.length * t) + spiral * self.helix + wave
            })
            .collect();
        let side = Quat::from_rotation_z(turn) * Vec3::Y;
        let side_of = |s: f32, t: Vec3| {
            let twisted = Quat::from_axis_angle(t, self.screw * s) * side;
            (twisted - t * twisted.dot(t)).try_normalize().unwrap_or_else(|| t.any_orthonormal_vector())
        };
        let half_width = |s: f32| 0.5 * self.width * (1.0 + (self.taper - 1.0) * s).max(0.02);
        let lift = |s: f32, x: f32| self.frill * half_width(s) * x * x * libm::sinf(TAU * 6.0 * s + 4.0 * x + phase);
        strip(&spine, side_of, half_width, lift, across)
    }
}

fn build(p: &JellyfishParams, seed: Seed, detail: Detail) -> Plant {
    let p = &p.clamped();
    let radius = p.cap_scale as f32;
    let height = p.cap_height as f32;
    let perturbation = p.cap_perturbation_scale as f32;
    let arms = p.long_opaque_tentacle_count as u32;
    let tentacles = p.short_transparent_tentacle_count as u32;
    let screw = p.arm_screw_angle as f32;
    let helix = p.arm_screw_offset as f32;
    let taper = p.arm_taper_factor as f32;
    let wave = p.arm_displacement_strength as f32;
    let min_distance = p.arm_min_distance as f32;
    let threshold = p.arm_placement_angle_threshold as f32;
    let hue = p.hue as f32;
    let ((arm_rows, arm_across), tentacle_rows) = match detail {
        Detail::Near => ((24, 5), 16),
        Detail::Far => ((8, 2), 4),
    };

    let mut rng = seed.child("jellyfish").rng();
    let bell = Bell {
        height: height * between(&mut rng, 0.9, 1.1),
        perturbation,
        phases: [TAU * unit(&mut rng), TAU * unit(&mut rng), TAU * unit(&mut rng)],
    };
    let colour = drawn(&mut rng, &HUES, hue, 0.08, 0.1);
    let cap = bell.mesh(detail);

    // Arms root on the underside where it faces down enough, apart from one another.
    let mut roots: Vec<Vec3> = Vec::new();
    let mut place = seed.child("roots").rng();
    for _ in 0..arms {
        let mut candidate = Vec3::ZERO;
        for _ in 0..40 {
            let r = 0.97 * bell.leaning(threshold * libm::sqrtf(unit(&mut place)));
            let phi = TAU * unit(&mut place);
            candidate = Vec3::new(r * libm::cosf(phi), r * libm::sinf(phi), bell.under(r));
            if roots.iter().all(|q| q.with_z(0.0).distance(candidate.with_z(0.0)) >= min_distance) {
                break;
            }
        }
        roots.push(candidate);
    }
    let mut arm_mesh = TriMesh::default();
    for (k, &root) in roots.iter().enumerate() {
        let mut rng = seed.child("arm").index(k as u64).rng();
        let arm = Ribbon {
            root,
            length: between(&mut rng, 2.0, 3.5),
            width: between(&mut rng, 0.18, 0.28),
            screw: screw * between(&mut rng, 0.8, 1.2),
            helix,
            taper,
            wave,
            frill: 0.6,
        };
        geom::append(&mut arm_mesh, &arm.mesh(&mut rng, arm_rows, arm_across));
    }
    // Tentacles hang from just inside the margin, evenly round with a little jitter.
    let mut tentacle_mesh = TriMesh::default();
    for k in 0..tentacles {
        let mut rng = seed.child("tentacle").index(k as u64).rng();
        let phi = TAU * (k as f32 + 0.3 * signed(&mut rng)) / tentacles as f32;
        let root = bell.point(0.95, -0.5 * MARGIN, phi);
        let tentacle = Ribbon {
            root,
            length: between(&mut rng, 0.8, 1.6),
            width: 0.03,
            screw: 0.5 * screw,
            helix: 0.3 * helix,
            taper: 0.3,
            wave: 0.5 * wave + 0.05,
            frill: 0.0,
        };
        geom::append(&mut tentacle_mesh, &tentacle.mesh(&mut rng, tentacle_rows, 2));
    }

    let arm_colour = vary(&mut rng, colour * 0.85, 0.08);
    let tentacle_colour = colour.lerp(Vec3::splat(0.8), 0.4);
    let mut cap = cap;
    // Paler on top, deeper toward the margin and inside, where the gonads show through.
    cap.colors = cap.uvs.iter().map(|uv| colour.lerp(colour * 0.6, uv.x)).collect();
    let mut jellyfish = plant([
        part("Cap", material("jellyfish", colour, 0.15, 0.7), false, cap),
        part(
            "Arms",
            material("jellyfish", arm_colour, 0.25, 0.45),
            true,
            painted_along(arm_mesh, arm_colour, arm_colour * 0.7),
        ),
        part(
            "Tentacles",
            material("jellyfish", tentacle_colour, 0.2, 0.9),
            true,
            painted_along(tentacle_mesh, tentacle_colour, tentacle_colour),
        ),
    ]);
    let target = (2.0 * radius * between(&mut rng, 0.85, 1.15)).clamp(SIZE.0, SIZE.1);
    scale_to(&mut jellyfish, Measure::PartAcross("Cap"), target);
    centre(&mut jellyfish);
    jellyfish
}
