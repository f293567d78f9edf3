//! Lizards and snakes (Infinigen's `lizard` and `snake`): scaled bodies with a lidded (lizard)
//! or lidless (snake) eye, small teeth and a tongue. A lizard sprawls on four legs of five
//! toes and drags a long tail; a snake is a body of twelve joints that slithers.
//!
//! Life sizes, snout to tail tip: lizards 8 cm (small geckos and skinks) to 1.8 m (the Nile
//! monitor, Varanus niloticus, commonly 1.2-2 m); snakes 0.3 m to 4 m (the western
//! diamondback rattlesnake about 1.2 m; the king cobra 3-4 m, the longest venomous snake):
//! Smithsonian National Zoo and San Diego Zoo Wildlife Alliance species pages.

use serde::{Deserialize, Serialize};
use strata_core::preset::Params;

use super::face::{Mouth, eyes, mouth};
use super::{Draw, VARIATION, at, pair};
use crate::genome::PartNode;
use crate::parts::PartKind::*;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct Lizard {
    /// snout to tail tip (m)
    #[param(range = 0.08..=1.8, unit = "m")]
    pub total_length: f64,
    /// tail share of the total length
    #[param(range = 0.3..=0.7)]
    pub tail_ratio: f64,
    /// head length over the total length
    #[param(range = 0.05..=0.2)]
    pub head_ratio: f64,
    /// leg length over the total length
    #[param(range = 0.05..=0.3)]
    pub leg_ratio: f64,
    /// trunk radius over the total length
    #[param(range = 0.02..=0.12)]
    pub girth_ratio: f64,
    #[param(range = 0.0..=0.5, doc = VARIATION)]
    pub variation: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct Snake {
    /// snout to tail tip (m)
    #[param(range = 0.3..=4.0, unit = "m")]
    pub total_length: f64,
    /// largest radius over the total length
    #[param(range = 0.005..=0.04)]
    pub girth_ratio: f64,
    /// head length over the total length
    #[param(range = 0.02..=0.08)]
    pub head_ratio: f64,
    /// share of the length over which the tail tapers
    #[param(range = 0.05..=0.4)]
    pub tail_ratio: f64,
    #[param(range = 0.0..=0.5, doc = VARIATION)]
    pub variation: f64,
}

impl Lizard {
    pub fn defaults() -> Lizard {
        Lizard {
            total_length: 0.3,
            tail_ratio: 0.58,
            head_ratio: 0.1,
            leg_ratio: 0.12,
            girth_ratio: 0.045,
            variation: 0.12,
        }
    }
}

impl Snake {
    pub fn defaults() -> Snake {
        Snake { total_length: 1.2, girth_ratio: 0.016, head_ratio: 0.035, tail_ratio: 0.18, variation: 0.12 }
    }
}

/// A reptile's head: flat, with the eyes high on its sides, a wide jaw, small even teeth and
/// a tongue; lidless for a snake.
fn head(length: f64, radius: f64, lids: bool, attach: crate::genome::Attachment) -> PartNode {
    let m = Mouth {
        jaw_length: 0.8 * length,
        jaw_radius: 0.55 * radius,
        jaw_aspect: 0.35,
        teeth: 14.0,
        tooth_height: 0.05 * radius,
        fang: 1.0,
        tongue: 0.9,
    };
    let (jaw, teeth) = mouth(&m, at(0.12, 0.5, 0.5, 0.0, 3.0, 0.0), at(0.45, 0.5, 0.55, 180.0, 3.0, 0.0));
    let mut children = vec![jaw];
    children.extend(teeth);
    children.extend(eyes(0.2 * radius, at(0.45, 0.18, 0.78, 0.0, 0.0, 70.0), lids.then_some(40.0)));
    PartNode::new(
        "head",
        Head,
        &[("length", length), ("radius", radius), ("snout", 0.62), ("aspect", 0.6), ("snout_drop", 0.0)],
        attach,
    )
    .with(children)
}

pub(super) fn lizard(p: &Lizard, d: &mut Draw) -> PartNode {
    let total = d.f(p.total_length);
    let tail_l = d.f(p.tail_ratio) * total;
    let head_l = d.f(p.head_ratio) * total;
    let body_l = (total - tail_l - head_l).max(0.2 * total);
    let r = d.f(p.girth_ratio) * total;
    let leg_l = d.f(p.leg_ratio) * total;
    // Sprawling legs: the upper limb out to the side, the lower one down, five toes forward.
    let toes = |side: &str, front: bool| -> Vec<PartNode> {
        (0..5)
            .map(|k| {
                let spread = if front { -50.0 } else { -30.0 } + 25.0 * k as f64;
                PartNode::new(
                    &format!("claw_{k}_{}_{side}", if front { "front" } else { "back" }),
                    Claw,
                    &[
                        ("length", 0.35 * leg_l * (1.0 - 0.15 * (k as f64 - 2.5).abs())),
                        ("start_radius", 0.05 * leg_l),
                        ("curl", -20.0),
                    ],
                    at(1.0, 0.0, 0.0, 0.0, -70.0, spread),
                )
            })
            .collect()
    };
    let mut children = Vec::new();
    for (name, u, yaw, front) in [("leg_front", 0.84, 65.0, true), ("leg_back", 0.14, 115.0, false)] {
        children.extend(pair(
            name,
            LegInsect,
            &[
                ("length", leg_l * if front { 1.0 } else { 1.15 }),
                ("start_radius", 0.42 * r),
                ("end_radius", 0.2 * r),
                ("lift", d.off(8.0, 4.0)),
                ("drop", 62.0),
            ],
            at(u, 0.32, 0.75, 0.0, 0.0, yaw),
            |side| toes(side, front),
        ));
    }
    let neck = PartNode::new(
        "neck",
        Neck,
        &[("length", 0.25 * head_l), ("start_radius", 0.85 * r), ("end_radius", 0.75 * r), ("curl", 0.0)],
        at(0.96, 0.0, 0.1, 0.0, -4.0, 0.0),
    )
    .with(vec![head(head_l, d.f(0.38) * head_l, true, at(1.0, 0.0, 0.0, 0.0, 6.0, 0.0))]);
    let tail = PartNode::new(
        "tail",
        Tail,
        &[
            ("length", tail_l),
            ("start_radius", 0.8 * r),
            ("end_radius", 0.06 * r),
            ("curl", d.off(6.0, 3.0)),
            ("aspect", 0.85),
        ],
        at(0.03, 0.0, 0.1, 0.0, 0.0, 180.0),
    );
    children.push(neck);
    children.push(tail);
    PartNode::new(
        "body",
        BodyQuadruped,
        &[
            ("length", body_l),
            ("start_radius", 0.85 * r),
            ("end_radius", r),
            ("ribcage", d.f(0.12)),
            ("flank", d.off(0.15, 0.05)),
            ("aspect", d.f(0.7)),
            ("spine_arch", 0.0),
            ("shoulder", d.f(0.08)),
            ("haunch", d.f(0.12)),
            ("belly", d.f(0.1)),
        ],
        at(0.5, 0.0, 0.0, 0.0, 0.0, 0.0),
    )
    .with(children)
}

pub(super) fn snake(p: &Snake, d: &mut Draw) -> PartNode {
    let total = d.f(p.total_length);
    let r = d.f(p.girth_ratio) * total;
    let head_l = d.f(p.head_ratio) * total;
    let body = PartNode::new(
        "body",
        BodySerpent,
        &[
            ("length", total - 0.8 * head_l),
            ("radius", r),
            ("aspect", 0.85),
            ("tail", d.f(p.tail_ratio)),
            ("neck", d.f(0.72)),
        ],
        at(0.5, 0.0, 0.0, 0.0, 0.0, 0.0),
    );
    // The head sits on the body's front end, a little wider than the neck behind it.
    body.with(vec![head(head_l, d.f(0.95) * r, false, at(0.995, 0.0, 0.0, 0.0, 0.0, 0.0))])
}
