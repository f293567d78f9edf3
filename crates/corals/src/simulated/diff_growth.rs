//! Leather and table corals: a colony grown by differential growth ([`colony`]), smoothed,
//! Loop-subdivided (Near only) and solidified into a thin closed body.
//!
//! Leather coral (genus Sinularia): strong noise and upward drag, so its rims rise and fold
//! over on themselves. Table coral (genus Acropora): one colony, a wide repulsion radius and
//! little vertical growth, so it spreads into a flat plate whose rim alone ruffles.

use std::f32::consts::TAU;
use std::ops::RangeInclusive;

use glam::Vec3;
use rand::RngExt;
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::{Params, Visitor, clamp_count as count, clamp_real as real};
use strata_plants::{Detail, Plant, Species};

use super::colony::{self, GrowthSettings};
use super::look;
use super::{noise, sheet};

const COLONY_COUNT: RangeInclusive<i64> = 1..=5;
const MAX_POLYGONS: RangeInclusive<i64> = 100..=1500;
const NOISE_FACTOR: RangeInclusive<f64> = 0.0..=4.0;
const STEP_SIZE: RangeInclusive<f64> = 0.1..=0.4;
const GROWTH_SCALE: RangeInclusive<f64> = 0.05..=1.0;
const DRAG_VERTICAL: RangeInclusive<f64> = 0.0..=2.0;
const DRAG_HORIZONTAL: RangeInclusive<f64> = 0.0..=1.0;
const REPULSION_RADIUS: RangeInclusive<f64> = 0.6..=2.5;
const INHIBIT_SHELL: RangeInclusive<f64> = 0.0..=2.0;
const SIZE: RangeInclusive<f64> = 0.1..=1.0;

/// Table 7's "Diff. Growth Coral" parameters (the drag vector as its vertical and horizontal
/// parts), and the coral's size.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DiffGrowthParams {
    pub colony_count: i64,
    pub max_polygons: i64,
    pub noise_factor: f64,
    pub step_size: f64,
    pub growth_scale: f64,
    pub drag_vertical: f64,
    pub drag_horizontal: f64,
    pub repulsion_radius: f64,
    pub inhibit_shell: f64,
    pub size: f64,
}

impl Params for DiffGrowthParams {
    fn visit(&self, v: &mut dyn Visitor) {
        v.integer("colony_count", self.colony_count, COLONY_COUNT, "starting discs, one per colony member");
        v.integer("max_polygons", self.max_polygons, MAX_POLYGONS, "faces of the grown sheet at which growth stops");
        v.number("noise_factor", self.noise_factor, NOISE_FACTOR, "weight of the smooth noise force");
        v.number("step_size", self.step_size, STEP_SIZE, "time step: a vertex moves by force times its square");
        v.number("growth_scale", self.growth_scale, GROWTH_SCALE, "factor on vertical moves (low: flat growth)");
        v.number("drag_vertical", self.drag_vertical, DRAG_VERTICAL, "upward part of the drag vector on the rim");
        v.number("drag_horizontal", self.drag_horizontal, DRAG_HORIZONTAL, "sideways part of the drag vector (a lean)");
        v.number(
            "repulsion_radius",
            self.repulsion_radius,
            REPULSION_RADIUS,
            "reach of the repulsion between vertices",
        );
        v.number("inhibit_shell", self.inhibit_shell, INHIBIT_SHELL, "how much sharp folds slow their own growth");
        v.number("size", self.size, SIZE, "largest extent of the coral (across or up), metres");
    }
}

/// What tells the two species apart besides their parameters.
struct Style {
    /// Sheet thickness, in units of the starting disc radius.
    thickness: f32,
    /// Colour from the base (first) to the rim (second), as factors on the base colour.
    shade: (f32, f32),
}

const LEATHER: Style = Style { thickness: 0.22, shade: (0.7, 1.1) };
const TABLE: Style = Style { thickness: 0.3, shade: (0.8, 1.05) };

pub fn leather() -> Species<DiffGrowthParams> {
    Species {
        name: "leather_coral",
        class: "coral",
        description: "a leather coral: folded, ruffled sheets grown by differential growth",
        params: DiffGrowthParams {
            colony_count: 2,
            max_polygons: 1000,
            noise_factor: 2.0,
            step_size: 0.25,
            growth_scale: 0.9,
            drag_vertical: 1.6,
            drag_horizontal: 0.1,
            repulsion_radius: 1.0,
            inhibit_shell: 0.0,
            size: 0.35,
        },
        build: |p, seed, detail| build(p, seed, detail, &LEATHER),
    }
}

pub fn table() -> Species<DiffGrowthParams> {
    Species {
        name: "table_coral",
        class: "coral",
        description: "a table coral: a flat plate with a curvy rim, grown by differential growth",
        params: DiffGrowthParams {
            colony_count: 1,
            max_polygons: 400,
            noise_factor: 2.0,
            step_size: 0.25,
            growth_scale: 0.6,
            drag_vertical: 0.3,
            drag_horizontal: 0.0,
            repulsion_radius: 2.0,
            inhibit_shell: 1.0,
            size: 0.7,
        },
        build: |p, seed, detail| build(p, seed, detail, &TABLE),
    }
}

/// The growth settings of clamped parameters; the lean's direction comes from the seed.
pub fn settings(p: &DiffGrowthParams, seed: Seed) -> GrowthSettings {
    let lean = TAU * seed.child("lean").rng().random::<f32>();
    let (s, c) = libm::sincosf(lean);
    let horizontal = real(p.drag_horizontal, DRAG_HORIZONTAL);
    GrowthSettings {
        colonies: count(p.colony_count, COLONY_COUNT),
        max_polygons: count(p.max_polygons, MAX_POLYGONS),
        noise_factor: real(p.noise_factor, NOISE_FACTOR),
        step_size: real(p.step_size, STEP_SIZE),
        growth_scale: real(p.growth_scale, GROWTH_SCALE),
        drag: Vec3::new(c * horizontal, s * horizontal, real(p.drag_vertical, DRAG_VERTICAL)),
        repulsion_radius: real(p.repulsion_radius, REPULSION_RADIUS),
        inhibit_shell: real(p.inhibit_shell, INHIBIT_SHELL),
    }
}

fn build(p: &DiffGrowthParams, seed: Seed, detail: Detail, style: &Style) -> Plant {
    let grown = colony::grow(&settings(p, seed), seed.child("growth"));
    let (mut positions, mut triangles) = (grown.positions, grown.triangles);
    sheet::smooth(&mut positions, &triangles, 2, 0.5);
    if detail == Detail::Near {
        for _ in 0..2 {
            (positions, triangles) = sheet::loop_subdivide(&positions, &triangles);
        }
    }
    // Older (lower) tissue is a little thicker than the fresh rim.
    let top = positions.iter().map(|p| p.z).fold(f32::MIN, f32::max);
    let base = positions.iter().map(|p| p.z).fold(f32::MAX, f32::min);
    let rise = |i: usize| (positions[i].z - base) / (top - base).max(1e-3);
    let mesh = sheet::solidify(&positions, &triangles, |i| style.thickness * (1.2 - 0.4 * rise(i)));
    let colour = look::pick_colour(&mut seed.child("colour").rng());
    let salt = seed.child("mottle").0 as u32;
    let size = real(p.size, SIZE);
    let mottle: Vec<f32> = mesh.positions.iter().map(|&q| 0.08 * noise::value(salt, q * 1.5)).collect();
    let (low, high) = style.shade;
    look::coral(mesh, size, colour, |i, h| low + (high - low) * h + mottle[i])
}
