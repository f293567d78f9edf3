//! Leather and table corals: a colony grown by differential growth ([`colony`]), smoothed,
//! Loop-subdivided (Near only) and solidified into a thin closed body.
//!
//! Leather coral (genus Sinularia): strong noise and upward drag, so its rims rise and fold
//! over on themselves. Table coral (genus Acropora): one colony, a wide repulsion radius and
//! little vertical growth, so it spreads into a flat plate whose rim alone ruffles.

use std::f32::consts::TAU;

use glam::Vec3;
use rand::RngExt;
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::Params;
use strata_plants::{Detail, Plant, Species};

use super::colony::{self, GrowthSettings};
use super::look;
use super::{noise, sheet};

/// Table 7's "Diff. Growth Coral" parameters (the drag vector as its vertical and horizontal
/// parts), and the coral's size.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct DiffGrowthParams {
    /// starting discs, one per colony member
    #[param(range = 1..=5)]
    pub colony_count: i64,
    /// faces of the grown sheet at which growth stops
    #[param(range = 100..=1500)]
    pub max_polygons: i64,
    /// weight of the smooth noise force
    #[param(range = 0.0..=4.0)]
    pub noise_factor: f64,
    /// time step: a vertex moves by force times its square
    #[param(range = 0.1..=0.4)]
    pub step_size: f64,
    /// factor on vertical moves (low: flat growth)
    #[param(range = 0.05..=1.0)]
    pub growth_scale: f64,
    /// upward part of the drag vector on the rim
    #[param(range = 0.0..=2.0)]
    pub drag_vertical: f64,
    /// sideways part of the drag vector (a lean)
    #[param(range = 0.0..=1.0)]
    pub drag_horizontal: f64,
    /// reach of the repulsion between vertices
    #[param(range = 0.6..=2.5)]
    pub repulsion_radius: f64,
    /// how much sharp folds slow their own growth
    #[param(range = 0.0..=2.0)]
    pub inhibit_shell: f64,
    /// largest extent of the coral (across or up), metres
    #[param(range = 0.1..=1.0, unit = "m")]
    pub size: f64,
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
    let p = &p.clamped();
    let lean = TAU * seed.child("lean").rng().random::<f32>();
    let (s, c) = libm::sincosf(lean);
    let horizontal = p.drag_horizontal as f32;
    GrowthSettings {
        colonies: p.colony_count as u32,
        max_polygons: p.max_polygons as u32,
        noise_factor: p.noise_factor as f32,
        step_size: p.step_size as f32,
        growth_scale: p.growth_scale as f32,
        drag: Vec3::new(c * horizontal, s * horizontal, p.drag_vertical as f32),
        repulsion_radius: p.repulsion_radius as f32,
        inhibit_shell: p.inhibit_shell as f32,
    }
}

fn build(p: &DiffGrowthParams, seed: Seed, detail: Detail, style: &Style) -> Plant {
    let p = &p.clamped();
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
    let size = p.size as f32;
    let mottle: Vec<f32> = mesh.positions.iter().map(|&q| 0.08 * noise::value(salt, q * 1.5)).collect();
    let (low, high) = style.shade;
    look::coral(mesh, size, colour, |i, h| low + (high - low) * h + mottle[i])
}
