//! The stem every flower stands on, and the leaves along it (Infinigen's Flower Stem names).

use std::f32::consts::{PI, TAU};

use glam::Vec3;
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::Params;
use strata_mesh::TriMesh;
use strata_plants::{Detail, Part, geom};

use crate::assemble::part;
use crate::look::{leaf, painted, painted_along, stem as stem_material, vary};
use crate::paths::{across, curve, heading, keep_above, point_at};
use crate::random::{between, gauss, signed, unit};

/// The `stem` section of every flower's parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct StemParams {
    /// stem length to the flower head, metres
    #[param(range = 0.2..=0.7, unit = "m")]
    pub height: f64,
    /// stem radius at the ground, metres
    #[param(range = 0.001..=0.006, unit = "m")]
    pub stem_radius: f64,
    /// lean and sway of the stem, radians
    #[param(range = 0.0..=0.6, unit = "rad")]
    pub stem_rotation_coeff: f64,
    /// leaves along the stem
    #[param(range = 0..=6)]
    pub stem_leaf_instance: i64,
    /// leaf angle from the stem, radians
    #[param(range = 0.2..=1.3, unit = "rad")]
    pub stem_leaf_rotation: f64,
    /// stem leaf length, metres
    #[param(range = 0.03..=0.2, unit = "m")]
    pub leaf_length: f64,
    /// stem leaf width as a fraction of its length
    #[param(range = 0.08..=0.4)]
    pub leaf_width: f64,
}

impl StemParams {
    pub fn new(height: f64, stem_leaf_instance: i64, leaf_length: f64, leaf_width: f64) -> StemParams {
        StemParams {
            height,
            stem_radius: 0.0025,
            stem_rotation_coeff: 0.2,
            stem_leaf_instance,
            stem_leaf_rotation: 0.6,
            leaf_length,
            leaf_width,
        }
    }
}

/// A grown stem: its centre line (the head sits at the last point) and radius.
pub struct Stem {
    pub path: Vec<Vec3>,
    pub radius: f32,
    pub detail: Detail,
}

impl Stem {
    /// A stem of the section's height; `arch` bends its top over (a bellflower's nodding
    /// tip), in radians of extra tilt reached at the tip.
    pub fn grow(p: &StemParams, seed: Seed, detail: Detail, arch: f32) -> Stem {
        let p = &p.clamped();
        let height = p.height as f32;
        let sway = p.stem_rotation_coeff as f32;
        let mut rng = seed.child("stem").rng();
        let azimuth = TAU * unit(&mut rng);
        let lean = sway * unit(&mut rng);
        let (wave, phase) = (sway * 0.5 * signed(&mut rng), TAU * unit(&mut rng));
        let segments = match detail {
            Detail::Near => 12,
            Detail::Far => 4,
        };
        let path = curve(Vec3::ZERO, height, segments, |t| {
            let tilt = lean * t + wave * libm::sinf(PI * 2.0 * t + phase) * t + arch * t * t * t;
            heading(azimuth, tilt)
        });
        Stem { path, radius: p.stem_radius as f32, detail }
    }

    pub fn tip(&self) -> Vec3 {
        *self.path.last().expect("a stem has points")
    }

    /// The stem's direction at its tip.
    pub fn forward(&self) -> Vec3 {
        point_at(&self.path, 1.0).1
    }

    /// The point `t` (0..1) along the stem.
    pub fn at(&self, t: f32) -> Vec3 {
        point_at(&self.path, t).0
    }

    /// The stem as a tube tapering to 60 % at the head, closed at the tip.
    pub fn tube(&self) -> TriMesh {
        let n = self.path.len();
        let radii: Vec<f32> = (0..n).map(|i| self.radius * (1.0 - 0.4 * i as f32 / (n - 1) as f32)).collect();
        let sides = match self.detail {
            Detail::Near => 7,
            Detail::Far => 4,
        };
        geom::tube(&self.path, &radii, sides, true)
    }
}

/// The `Stem` part (the main stem plus any `extra` stalks, such as pedicels) and the `Leaves`
/// part of lanceolate leaves along the lower stem.
pub fn stem_parts(p: &StemParams, stem: &Stem, extra: &TriMesh, seed: Seed) -> [Option<Part>; 2] {
    let green = Vec3::new(0.07, 0.17, 0.04);
    let mut rng = seed.child("stem colour").rng();
    let mut tube = painted(stem.tube(), vary(&mut rng, green * 0.9, 0.1));
    if !extra.triangles.is_empty() {
        geom::append(&mut tube, &painted(extra.clone(), vary(&mut rng, green * 0.9, 0.1)));
    }
    let leaves = stem_leaves(p, stem, seed);
    [part("Stem", stem_material(green * 0.9), false, tube), part("Leaves", leaf(green), true, leaves)]
}

fn stem_leaves(p: &StemParams, stem: &Stem, seed: Seed) -> TriMesh {
    let p = &p.clamped();
    let leaves = p.stem_leaf_instance as u32;
    let rotation = p.stem_leaf_rotation as f32;
    let length = p.leaf_length as f32;
    let width = p.leaf_width as f32 * length;
    let (segments, across_quads) = match stem.detail {
        Detail::Near => (8, 2),
        Detail::Far => (3, 1),
    };
    let green = Vec3::new(0.06, 0.16, 0.035);
    let mut mesh = TriMesh::default();
    for i in 0..leaves {
        let mut rng = seed.child("stem leaf").index(i as u64).rng();
        // Alternate sides up the lower half of the stem, low leaves the longest.
        let t = 0.05 + 0.5 * (i as f32 + 0.5 * unit(&mut rng)) / leaves.max(1) as f32;
        let azimuth = PI * i as f32 + 0.6 * signed(&mut rng) + TAU * 0.13 * i as f32;
        let tilt = rotation * (1.0 + 0.15 * gauss(&mut rng));
        let droop = between(&mut rng, 0.3, 1.0);
        let leaf_length = length * (1.0 - 0.4 * t) * between(&mut rng, 0.8, 1.1);
        let mut path = curve(stem.at(t), leaf_length, segments, |s| heading(azimuth, tilt + droop * s * s));
        keep_above(&mut path, 0.0);
        let side = across(azimuth);
        let blade =
            geom::ribbon(&path, |s| width * libm::powf(libm::sinf(PI * s).max(0.0), 0.7), |_| side, 0.3, across_quads);
        let colour = vary(&mut rng, green, 0.12);
        geom::append(&mut mesh, &painted_along(blade, colour * 0.8, colour * 1.1));
    }
    mesh
}
