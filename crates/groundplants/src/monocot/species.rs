//! The eight monocots as values of the one growth model, after Infinigen's factories
//! (`agave.py`, `banana.py`, `grasses.py`, `tussock.py`, `veratrum.py`): the middle of each
//! of its random ranges, with lengths in metres for a plant of typical size.

use strata_core::Seed;
use strata_plants::{Detail, Plant, Species};

use super::ear::EarParams;
use super::{MonocotParams, build};
use crate::assemble::{Measure, fit};

/// One species: its name, ground-truth class, description, height range (m) and values.
struct Entry {
    name: &'static str,
    class: &'static str,
    description: &'static str,
    height: (f32, f32),
    params: fn() -> MonocotParams,
}

const SPECIES: [Entry; 8] = [
    Entry {
        name: "agave",
        class: "monocot",
        description: "a rosette of thick, pointed, stiff leaves on a short stem",
        height: (0.4, 1.5),
        params: agave,
    },
    Entry {
        name: "banana_plant",
        class: "monocot",
        description: "broad, long, arching leaves on a pseudostem of leaf sheaths",
        height: (1.2, 3.5),
        params: banana_plant,
    },
    Entry {
        name: "taro",
        class: "monocot",
        description: "heart-shaped leaves hanging from upright stalks",
        height: (0.4, 1.4),
        params: taro,
    },
    Entry {
        name: "tall_grass",
        class: "grass",
        description: "a tall grass stem with arching leaves and a seed plume",
        height: (0.8, 2.2),
        params: tall_grass,
    },
    Entry {
        name: "maize",
        class: "grass",
        description: "a tall maize stalk with two ranks of broad arching leaves and a tassel",
        height: (1.5, 3.0),
        params: maize,
    },
    Entry {
        name: "wheat",
        class: "grass",
        description: "a thin wheat stalk with narrow leaves and a golden ear",
        height: (0.5, 1.2),
        params: wheat,
    },
    Entry {
        name: "tussock",
        class: "grass",
        description: "a dense tussock of hundreds of fine, drooping, straw-coloured blades",
        height: (0.2, 0.9),
        params: tussock,
    },
    Entry {
        name: "veratrum",
        class: "monocot",
        description: "pleated broad leaves up a stem crowned by a branched flower panicle",
        height: (0.8, 2.0),
        params: veratrum,
    },
];

/// The species' built plant scaled into its height range.
fn build_fitted<const I: usize>(p: &MonocotParams, seed: Seed, detail: Detail) -> Plant {
    let mut plant = build(p, seed, detail);
    let (lo, hi) = SPECIES[I].height;
    fit(&mut plant, Measure::Height, lo, hi);
    // Scaling down can take a blade tip's sliver below the degenerate threshold.
    for part in &mut plant.parts {
        strata_plants::geom::drop_degenerate(&mut part.mesh);
    }
    plant.parts.retain(|part| part.mesh.triangle_count() > 0);
    plant
}

fn entry<const I: usize>() -> Species<MonocotParams> {
    let e = &SPECIES[I];
    Species { name: e.name, class: e.class, description: e.description, params: (e.params)(), build: build_fitted::<I> }
}

/// Every monocot, in a fixed order.
pub fn species() -> Vec<Species<MonocotParams>> {
    vec![entry::<0>(), entry::<1>(), entry::<2>(), entry::<3>(), entry::<4>(), entry::<5>(), entry::<6>(), entry::<7>()]
}

/// The height range of the monocot called `name`.
pub fn height(name: &str) -> Option<(f32, f32)> {
    SPECIES.iter().find(|e| e.name == name).map(|e| e.height)
}

fn agave() -> MonocotParams {
    MonocotParams {
        count: 48,
        angle_deg: 25.0,
        stem_height: 0.2,
        stem_radius: 0.05,
        min_elevation_deg: 22.0,
        max_elevation_deg: 80.0,
        leaf_start: 0.0,
        leaf_end: 1.0,
        scale_base: 0.9,
        scale_top: 0.8,
        leaf_length: 0.9,
        leaf_width: 0.15,
        widest_at: 0.25,
        petiole_length: 0.0,
        bend_deg: 15.0,
        twist_deg: 10.0,
        z_drag: 0.07,
        perturb: 0.05,
        leaf_prob: 0.85,
        hue: 0.22,
        ear: EarParams::NONE,
    }
}

fn banana_plant() -> MonocotParams {
    MonocotParams {
        count: 20,
        angle_deg: 52.0,
        stem_height: 1.2,
        stem_radius: 0.06,
        min_elevation_deg: 14.0,
        max_elevation_deg: 63.0,
        leaf_start: 0.6,
        leaf_end: 1.0,
        scale_base: 0.7,
        scale_top: 0.8,
        leaf_length: 1.6,
        leaf_width: 0.45,
        widest_at: 0.5,
        petiole_length: 0.3,
        bend_deg: 50.0,
        twist_deg: 10.0,
        z_drag: 0.15,
        ..agave()
    }
}

fn taro() -> MonocotParams {
    MonocotParams {
        count: 14,
        angle_deg: 52.0,
        stem_height: 0.08,
        stem_radius: 0.03,
        min_elevation_deg: 50.0,
        max_elevation_deg: 75.0,
        scale_base: 0.8,
        scale_top: 1.0,
        leaf_length: 0.5,
        leaf_width: 0.4,
        widest_at: 0.3,
        petiole_length: 0.6,
        bend_deg: 130.0,
        twist_deg: 0.0,
        z_drag: 0.25,
        hue: 0.3,
        ..agave()
    }
}

fn tall_grass() -> MonocotParams {
    MonocotParams {
        count: 40,
        angle_deg: 45.0,
        stem_height: 1.2,
        stem_radius: 0.006,
        min_elevation_deg: 65.0,
        max_elevation_deg: 85.0,
        scale_base: 1.0,
        scale_top: 0.2,
        leaf_length: 0.6,
        leaf_width: 0.025,
        widest_at: 0.2,
        petiole_length: 0.0,
        bend_deg: 90.0,
        twist_deg: 20.0,
        z_drag: 0.1,
        perturb: 0.1,
        hue: 0.22,
        ear: EarParams { length: 0.15, radius: 0.008, branches: 6, branch_angle_deg: 20.0 },
        ..agave()
    }
}

fn maize() -> MonocotParams {
    MonocotParams {
        count: 14,
        angle_deg: 160.0,
        stem_height: 2.2,
        stem_radius: 0.02,
        min_elevation_deg: 40.0,
        max_elevation_deg: 70.0,
        leaf_start: 0.1,
        leaf_end: 0.7,
        scale_base: 1.0,
        scale_top: 0.6,
        leaf_length: 0.9,
        leaf_width: 0.09,
        widest_at: 0.4,
        bend_deg: 80.0,
        z_drag: 0.15,
        hue: 0.25,
        ear: EarParams { length: 0.3, radius: 0.006, branches: 8, branch_angle_deg: 30.0 },
        ..tall_grass()
    }
}

fn wheat() -> MonocotParams {
    MonocotParams {
        count: 8,
        angle_deg: 160.0,
        stem_height: 0.8,
        stem_radius: 0.003,
        min_elevation_deg: 60.0,
        max_elevation_deg: 80.0,
        leaf_start: 0.05,
        leaf_end: 0.6,
        scale_base: 1.0,
        scale_top: 0.6,
        leaf_length: 0.25,
        leaf_width: 0.012,
        widest_at: 0.3,
        bend_deg: 60.0,
        twist_deg: 30.0,
        z_drag: 0.05,
        hue: 0.12,
        ear: EarParams { length: 0.09, radius: 0.007, branches: 0, branch_angle_deg: 30.0 },
        ..tall_grass()
    }
}

fn tussock() -> MonocotParams {
    MonocotParams {
        count: 600,
        angle_deg: 10.0,
        stem_height: 0.1,
        stem_radius: 0.01,
        min_elevation_deg: 40.0,
        max_elevation_deg: 90.0,
        scale_base: 0.8,
        scale_top: 0.8,
        leaf_length: 0.6,
        leaf_width: 0.006,
        widest_at: 0.2,
        bend_deg: 60.0,
        twist_deg: 10.0,
        z_drag: 0.15,
        perturb: 0.3,
        leaf_prob: 0.9,
        hue: 0.14,
        ear: EarParams::NONE,
        ..tall_grass()
    }
}

fn veratrum() -> MonocotParams {
    MonocotParams {
        count: 40,
        angle_deg: 52.0,
        stem_height: 1.2,
        stem_radius: 0.015,
        min_elevation_deg: 45.0,
        max_elevation_deg: 85.0,
        leaf_start: 0.0,
        leaf_end: 0.75,
        scale_base: 0.9,
        scale_top: 0.1,
        leaf_length: 0.35,
        leaf_width: 0.14,
        widest_at: 0.45,
        bend_deg: 45.0,
        twist_deg: 0.0,
        z_drag: 0.2,
        hue: 0.25,
        ear: EarParams { length: 0.45, radius: 0.008, branches: 8, branch_angle_deg: 35.0 },
        ..tall_grass()
    }
}
