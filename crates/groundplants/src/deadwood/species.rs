//! The four dead-wood species as values of the one trunk solid, after Infinigen's
//! `deformed_trees`: the middle of each of its random ranges (`fallen.py`: a cut 0.6-1.2 m up
//! with its normal tilted 0.1-0.2, noise 0.3-0.5; `truncated.py`: a cut 0.8-1.5 m up tilted
//! up to 0.4, noise 0.6-1.0; `rotten.py`: a notch 0.4-0.9 radii deep, 0.8-1.6 m up;
//! `hollow.py`: a cavity at threshold 0.36-0.4), lengths for a trunk of 0.3 m radius.

use strata_plants::Species;

use super::{DeadWoodParams, build};
use crate::assemble::Measure;

/// Every dead-wood species, in a fixed order.
pub fn species() -> Vec<Species<DeadWoodParams>> {
    let entry = |name, description, params| Species { name, class: "dead_wood", description, params, build };
    vec![
        entry("fallen_tree", "a broken-off trunk lying on the ground, splintered at both ends", fallen_tree()),
        entry("hollow_tree", "a standing dead trunk hollowed into an open cavity", hollow_tree()),
        entry("rotten_tree", "a snapped, rotting snag with a notch eaten into its side", rotten_tree()),
        entry("stump", "a tree stump cut near the ground, its roots flaring", stump()),
    ]
}

/// The extent the size of the dead wood called `name` is measured by, and its bounds in
/// metres: what the parameters' ranges allow (a trunk up to 20 m, 1.5 m thick).
pub fn height(name: &str) -> Option<(Measure, (f32, f32))> {
    match name {
        "fallen_tree" => Some((Measure::Across, (0.1, 24.0))),
        "hollow_tree" | "rotten_tree" | "stump" => Some((Measure::Height, (0.05, 24.0))),
        _ => None,
    }
}

fn stump() -> DeadWoodParams {
    DeadWoodParams {
        radius: 0.3,
        length: 0.45,
        taper: 0.05,
        cut_tilt_deg: 12.0,
        noise_strength: 0.15,
        noise_scale: 12.0,
        hollow: 0.0,
        rot_depth: 0.0,
        rot_height: 0.5,
        roots: 5,
        root_flare: 0.6,
        lean_deg: 0.0,
        furrows: 0.06,
        base_hue: 0.05,
    }
}

fn fallen_tree() -> DeadWoodParams {
    DeadWoodParams {
        length: 6.0,
        taper: 0.35,
        cut_tilt_deg: 8.0,
        noise_strength: 0.4,
        roots: 0,
        lean_deg: 90.0,
        ..stump()
    }
}

fn rotten_tree() -> DeadWoodParams {
    DeadWoodParams {
        length: 1.6,
        taper: 0.15,
        cut_tilt_deg: 20.0,
        noise_strength: 0.9,
        rot_depth: 0.65,
        rot_height: 0.55,
        roots: 4,
        root_flare: 0.4,
        ..stump()
    }
}

fn hollow_tree() -> DeadWoodParams {
    DeadWoodParams {
        length: 2.5,
        taper: 0.15,
        cut_tilt_deg: 25.0,
        noise_strength: 0.6,
        hollow: 0.62,
        roots: 5,
        root_flare: 0.5,
        ..stump()
    }
}
