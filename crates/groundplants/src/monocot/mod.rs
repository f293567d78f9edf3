//! Monocots: one growth model, eight species. Leaves spiral up a stem (a rosette when the stem
//! is short), each a tapering ribbon that bends and droops, after Infinigen's
//! `MonocotGrowthFactory` and its named parameters (`count`, `angle`, `stem_offset`,
//! `min_y_angle`/`max_y_angle`, `leaf_range`, `scale_curve`, `bend_angle`, `twist_angle`,
//! `z_drag`, `leaf_prob`, `base_hue`); the species differ only in their values
//! (`species.rs`) and in an ear on top (wheat's, maize's tassel, veratrum's panicle: `ear.rs`).

mod ear;
mod species;

pub use species::{height, species};

use std::f32::consts::FRAC_PI_2;

use glam::{Quat, Vec3};
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::{Params, Visitor};
use strata_mesh::TriMesh;
use strata_plants::{Detail, Plant, geom};

use crate::assemble::{part, plant};
use crate::look::{leaf, painted, painted_along, stem, vary};
use crate::paths::{across, curve, heading, keep_above};
use crate::random::{between, signed, unit};

/// One monocot species' values. Angles in degrees, lengths in metres.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(rules = Self::rules, no_default)]
pub struct MonocotParams {
    /// leaves (Infinigen's count; half of them at Far)
    #[param(range = 3..=1024)]
    pub count: i64,
    /// turn about the stem from one leaf to the next
    #[param(range = 0.0..=180.0, unit = "deg")]
    pub angle_deg: f64,
    /// stem the leaves grow along (stem_offset), m
    #[param(range = 0.03..=3.0, unit = "m")]
    pub stem_height: f64,
    /// stem radius at the ground, m
    #[param(range = 0.002..=0.1, unit = "m")]
    pub stem_radius: f64,
    /// lowest leaf's angle above level
    #[param(range = -60.0..=90.0, unit = "deg")]
    pub min_elevation_deg: f64,
    /// highest leaf's angle above level
    #[param(range = -60.0..=90.0, unit = "deg")]
    pub max_elevation_deg: f64,
    /// where along the stem leaves begin (leaf_range)
    #[param(range = 0.0..=1.0)]
    pub leaf_start: f64,
    /// where along the stem leaves end (leaf_range)
    #[param(range = 0.0..=1.0)]
    pub leaf_end: f64,
    /// size of the lowest leaf (scale_curve)
    #[param(range = 0.05..=1.0)]
    pub scale_base: f64,
    /// size of the highest leaf (scale_curve)
    #[param(range = 0.05..=1.0)]
    pub scale_top: f64,
    /// leaf blade length at scale 1, m
    #[param(range = 0.02..=3.0, unit = "m")]
    pub leaf_length: f64,
    /// leaf blade width at its widest, m
    #[param(range = 0.002..=0.8, unit = "m")]
    pub leaf_width: f64,
    /// where along the blade it is widest
    #[param(range = 0.05..=0.9)]
    pub widest_at: f64,
    /// bare stalk before the blade, m
    #[param(range = 0.0..=1.5, unit = "m")]
    pub petiole_length: f64,
    /// bend of a leaf from base to tip (bend_angle)
    #[param(range = 0.0..=180.0, unit = "deg")]
    pub bend_deg: f64,
    /// twist of a leaf about its midrib (twist_angle)
    #[param(range = 0.0..=180.0, unit = "deg")]
    pub twist_deg: f64,
    /// tip pulled down by this share of its length
    #[param(range = 0.0..=0.6)]
    pub z_drag: f64,
    /// random spread of the leaves' angles, radians
    #[param(range = 0.0..=0.5, unit = "rad")]
    pub perturb: f64,
    /// chance that each leaf grows
    #[param(range = 0.1..=1.0)]
    pub leaf_prob: f64,
    /// leaf hue (base_hue: 0.25 yellow-green, 0.33 green)
    #[param(range = 0.0..=1.0)]
    pub hue: f64,
    #[param(section)]
    pub ear: ear::EarParams,
}

impl MonocotParams {
    fn rules(&self, v: &mut dyn Visitor) {
        v.rule("leaf_end", self.leaf_start <= self.leaf_end, "leaf_start <= leaf_end");
    }
}

/// The stem's centre line: straight up, `segments` steps.
fn stem_line(height: f32, segments: u32) -> Vec<Vec3> {
    (0..=segments).map(|i| Vec3::Z * height * i as f32 / segments as f32).collect()
}

/// A leaf's colour: saturated green of `hue`, darker and lighter leaves mixed.
fn leaf_colour(hue: f32, rng: &mut strata_core::Rng) -> Vec3 {
    let value = between(rng, 0.09, 0.2);
    let saturation = between(rng, 0.6, 0.85);
    vary(rng, hsv(hue, saturation, value), 0.1)
}

/// HSV (all 0..1) to linear RGB.
fn hsv(h: f32, s: f32, v: f32) -> Vec3 {
    let k = |n: f32| {
        let k = (n + h * 6.0) % 6.0;
        v - v * s * k.min(4.0 - k).clamp(0.0, 1.0)
    };
    Vec3::new(k(5.0), k(3.0), k(1.0))
}

fn build(p: &MonocotParams, seed: Seed, detail: Detail) -> Plant {
    let p = &p.clamped();
    let leaves = p.count as u32;
    let angle = (p.angle_deg as f32).to_radians();
    let stem_height = p.stem_height as f32;
    let stem_radius = p.stem_radius as f32;
    let (lo_e, hi_e) = (p.min_elevation_deg as f32, p.max_elevation_deg as f32);
    let (start, end) = (p.leaf_start as f32, p.leaf_end as f32);
    let (scale_base, scale_top) = (p.scale_base as f32, p.scale_top as f32);
    let length = p.leaf_length as f32;
    let width = p.leaf_width as f32;
    let widest = p.widest_at as f32;
    let petiole = p.petiole_length as f32;
    let bend = (p.bend_deg as f32).to_radians();
    let twist = (p.twist_deg as f32).to_radians();
    let drag = p.z_drag as f32;
    let perturb = p.perturb as f32;
    let leaf_prob = p.leaf_prob as f32;
    let hue = p.hue as f32;

    // Far keeps every other leaf, wider by as much: the same leaf area.
    let (step, segments, across_quads, widen) = match detail {
        Detail::Near => (1, 8, 2, 1.0),
        Detail::Far => (2, 3, 1, 2.0),
    };
    // The blade is widest at `widest`: sin(pi s) with s = t^k puts s = 1/2 there.
    let k = libm::logf(0.5) / libm::logf(widest);
    let profile = move |t: f32| libm::sinf(std::f32::consts::PI * libm::powf(t.clamp(0.0, 1.0), k));

    let mut blades = TriMesh::default();
    let mut stalks = TriMesh::default();
    for i in (0..leaves).step_by(step) {
        let mut rng = seed.child("leaf").index(i as u64).rng();
        let grows = unit(&mut rng) < leaf_prob;
        let (jitter_a, jitter_e, jitter_s) = (signed(&mut rng), signed(&mut rng), signed(&mut rng));
        let colour = leaf_colour(hue, &mut rng);
        if !grows {
            continue;
        }
        let u = if leaves > 1 { i as f32 / (leaves - 1) as f32 } else { 0.0 };
        let base = Vec3::Z * stem_height * (start + (end - start) * u);
        let azimuth = angle * i as f32 + perturb * jitter_a;
        let elevation = (lo_e + (hi_e - lo_e) * u).to_radians() + perturb * jitter_e;
        let scale = (scale_base + (scale_top - scale_base) * u) * (1.0 + 0.3 * perturb * jitter_s);
        let leaf_length = length * scale;
        let tilt = FRAC_PI_2 - elevation;
        let mut stalk_end = base + heading(azimuth, tilt) * petiole * scale;
        stalk_end.z = stalk_end.z.max(base.z.min(0.02));
        if petiole > 0.0 {
            let line = [base, stalk_end];
            let r = (0.25 * width * scale).clamp(0.002, 0.02);
            let mut stalk = geom::tube(&line, &[r, 0.7 * r], 4, false);
            keep_above(&mut stalk.positions, 0.0);
            geom::append(&mut stalks, &painted(stalk, colour));
        }
        let mut path = curve(stalk_end, leaf_length, segments, |t| heading(azimuth, (tilt + bend * t).min(3.0)));
        for (j, q) in path.iter_mut().enumerate() {
            let t = j as f32 / segments as f32;
            q.z -= drag * leaf_length * t * t;
        }
        // A leaf bent past the level lies on the ground.
        keep_above(&mut path, 0.0);
        // The blade's side turns about its first direction by the twist along it.
        let axis = heading(azimuth, tilt);
        let side = across(azimuth);
        let blade_width = width * scale * widen;
        let mut blade = geom::ribbon(
            &path,
            |t| blade_width * profile(t),
            |t| Quat::from_axis_angle(axis, twist * t) * side,
            0.3,
            across_quads,
        );
        // A wide or twisted blade whose edge dips into the ground is lifted out of it whole
        // (flattening its edge would fold the surface).
        let lowest = blade.positions.iter().map(|q| q.z).fold(0.0f32, f32::min);
        for q in &mut blade.positions {
            q.z -= lowest;
        }
        blade = painted_along(blade, colour * 0.7, colour * 1.15);
        geom::append(&mut blades, &blade);
    }
    let stem_colour = hsv(hue, 0.5, 0.12);
    let segments = if detail == Detail::Near { 6 } else { 2 };
    let line = stem_line(stem_height, segments);
    let radii: Vec<f32> = (0..=segments).map(|i| stem_radius * (1.0 - 0.4 * i as f32 / segments as f32)).collect();
    let sides = if detail == Detail::Near { 8 } else { 4 };
    let mut stem_mesh = painted(geom::tube(&line, &radii, sides, true), stem_colour);
    geom::append(&mut stem_mesh, &stalks);
    let ear = ear::build(&p.ear, Vec3::Z * stem_height, seed.child("ear"), detail);
    let leaf_material = leaf(hsv(hue, 0.7, 0.14));
    plant([
        part("Leaves", leaf_material, true, blades),
        part("Stem", stem(stem_colour), false, stem_mesh),
        ear.and_then(|(mesh, colour)| part("Ear", stem(colour), false, mesh)),
    ])
}

#[cfg(test)]
mod tests {
    use super::hsv;
    use glam::Vec3;

    #[test]
    fn hsv_primaries() {
        assert!((hsv(0.0, 1.0, 1.0) - Vec3::X).length() < 1e-6);
        assert!((hsv(1.0 / 3.0, 1.0, 1.0) - Vec3::Y).length() < 1e-6);
        assert!((hsv(0.5, 0.0, 0.4) - Vec3::splat(0.4)).length() < 1e-6);
    }
}
