//! Crabs and lobsters (Infinigen's `crab` and `lobster`): a carapace on four pairs of
//! walking legs, a pair of claws (an arm, the fixed finger and the movable one that opens),
//! eyes on stalks; a lobster adds a long tail ending in a fan, and antennae.
//!
//! Life sizes: crabs 4-60 cm across the carapace (the European shore crab, Carcinus maenas,
//! 6-9 cm; the edible crab, Cancer pagurus, up to 25 cm; the Tasmanian giant crab,
//! Pseudocarcinus gigas, up to 46 cm: Australian Museum fact sheets); lobsters 15-80 cm from
//! rostrum to tail fan (the European lobster, Homarus gammarus, 25-60 cm; the American
//! lobster, H. americanus, usually 20-60 cm: NOAA Fisheries species profiles).

use serde::{Deserialize, Serialize};
use strata_core::preset::Params;

use super::{Draw, VARIATION, at, pair};
use crate::genome::PartNode;
use crate::parts::PartKind::*;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct Crab {
    /// width across the carapace (m)
    #[param(range = 0.04..=0.6, unit = "m")]
    pub carapace_width: f64,
    /// walking leg length over the carapace width
    #[param(range = 0.5..=3.0)]
    pub leg_ratio: f64,
    /// claw (arm and pincer) length over the carapace width
    #[param(range = 0.3..=2.0)]
    pub claw_ratio: f64,
    /// eye stalk length over the carapace width
    #[param(range = 0.02..=0.4)]
    pub eye_stalk_ratio: f64,
    #[param(range = 0.0..=0.5, doc = VARIATION)]
    pub variation: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct Lobster {
    /// rostrum to tail fan (m)
    #[param(range = 0.15..=0.8, unit = "m")]
    pub body_length: f64,
    /// walking leg length over the body length
    #[param(range = 0.15..=0.8)]
    pub leg_ratio: f64,
    /// claw (arm and pincer) length over the body length
    #[param(range = 0.1..=0.9)]
    pub claw_ratio: f64,
    /// antenna length over the body length
    #[param(range = 0.2..=1.6)]
    pub antenna_ratio: f64,
    /// tail (abdomen) share of the body length
    #[param(range = 0.3..=0.7)]
    pub tail_ratio: f64,
    #[param(range = 0.0..=0.5, doc = VARIATION)]
    pub variation: f64,
}

impl Crab {
    pub fn defaults() -> Crab {
        Crab { carapace_width: 0.12, leg_ratio: 1.1, claw_ratio: 0.9, eye_stalk_ratio: 0.1, variation: 0.12 }
    }
}

impl Lobster {
    pub fn defaults() -> Lobster {
        Lobster {
            body_length: 0.35,
            leg_ratio: 0.32,
            claw_ratio: 0.42,
            antenna_ratio: 0.9,
            tail_ratio: 0.52,
            variation: 0.12,
        }
    }
}

/// What a crab and a lobster differ in: the carapace, the limbs' sizes, a tail.
struct Layout {
    carapace: [(&'static str, f64); 5],
    legs: f64,
    leg_radius: f64,
    claw: f64,
    claw_radius: f64,
    stalk: f64,
    eye: f64,
    /// Where legs, claws and eyes sit along the carapace (u).
    leg_from: f64,
    leg_to: f64,
    front: f64,
}

fn walking_legs(l: &Layout, d: &mut Draw) -> Vec<PartNode> {
    let lift = d.off(35.0, 6.0);
    (0..4)
        .flat_map(|k| {
            let f = k as f64 / 3.0;
            // Front to back: the legs fan from forward-out to backward-out.
            let u = l.leg_to - (l.leg_to - l.leg_from) * f;
            let yaw = 60.0 + 65.0 * f;
            pair(
                &format!("leg_{k}"),
                LegInsect,
                &[
                    ("length", l.legs * (1.0 - 0.12 * (f - 0.4).abs())),
                    ("start_radius", l.leg_radius),
                    ("end_radius", l.leg_radius * 0.35),
                    ("lift", lift),
                    ("drop", 62.0),
                ],
                at(u, 0.3, 0.85, 0.0, 0.0, yaw),
                |_| vec![],
            )
        })
        .collect()
}

/// A claw: the arm (two segments) carrying the fixed finger and the movable one, which
/// opens about its own joint.
fn claws(l: &Layout, d: &mut Draw) -> Vec<PartNode> {
    let (arm, hand) = (0.55 * l.claw, 0.45 * l.claw);
    let gape = d.off(18.0, 5.0);
    pair(
        "cheliped",
        Antenna,
        &[("length", arm), ("start_radius", l.claw_radius * 0.5), ("end_radius", l.claw_radius * 0.6), ("curl", -10.0)],
        at(l.front, 0.28, 0.85, 0.0, -15.0, 45.0),
        |side| {
            vec![
                PartNode::new(
                    &format!("claw_{side}"),
                    Claw,
                    &[("length", hand), ("start_radius", l.claw_radius), ("curl", -12.0)],
                    at(1.0, 0.0, 0.0, 0.0, 0.0, -55.0),
                ),
                PartNode::new(
                    &format!("pincer_{side}"),
                    Mandible,
                    &[
                        ("length", 0.75 * hand),
                        ("start_radius", 0.45 * l.claw_radius),
                        ("curl", -30.0),
                        ("aspect", 0.8),
                    ],
                    at(1.0, 0.0, 0.35, 0.0, -gape, -55.0),
                ),
            ]
        },
    )
}

fn stalked_eyes(l: &Layout) -> Vec<PartNode> {
    pair(
        "eye_stalk",
        Antenna,
        &[("length", l.stalk), ("start_radius", l.eye * 0.45), ("end_radius", l.eye * 0.4), ("curl", 10.0)],
        at(0.97, 0.08, 0.8, 0.0, -70.0, 25.0),
        |side| vec![PartNode::new(&format!("eye_{side}"), Eye, &[("radius", l.eye)], at(1.0, 0.0, 0.0, 0.0, 0.0, 0.0))],
    )
}

fn carapace(l: &Layout, yaw: f64, children: Vec<PartNode>) -> PartNode {
    PartNode::new("body", BodyCrustacean, &l.carapace, at(0.5, 0.0, 0.0, 0.0, 0.0, yaw)).with(children)
}

/// A crab walks sideways: its carapace turned a quarter so that it faces +Y while its gait
/// carries it along +X.
pub(super) fn crab(p: &Crab, d: &mut Draw) -> PartNode {
    let w = d.f(p.carapace_width);
    let l = Layout {
        carapace: [
            ("length", d.f(0.72) * w),
            ("width", 0.5 * w),
            ("aspect", d.f(0.45)),
            ("front", d.f(0.12)),
            ("bluntness", 0.9),
        ],
        legs: d.f(p.leg_ratio) * w,
        leg_radius: 0.05 * w,
        claw: d.f(p.claw_ratio) * w,
        claw_radius: d.f(0.1) * w,
        stalk: d.f(p.eye_stalk_ratio) * w,
        eye: 0.035 * w,
        leg_from: 0.22,
        leg_to: 0.62,
        front: 0.8,
    };
    let mut children = walking_legs(&l, d);
    children.extend(claws(&l, d));
    children.extend(stalked_eyes(&l));
    carapace(&l, 90.0, children)
}

pub(super) fn lobster(p: &Lobster, d: &mut Draw) -> PartNode {
    let total = d.f(p.body_length);
    let tail_l = d.f(p.tail_ratio) * total;
    let body_l = total - tail_l;
    let r = d.f(0.085) * total;
    let l = Layout {
        carapace: [("length", body_l), ("width", r), ("aspect", 0.95), ("front", d.f(0.55)), ("bluntness", 0.35)],
        legs: d.f(p.leg_ratio) * total,
        leg_radius: 0.12 * r,
        claw: d.f(p.claw_ratio) * total,
        claw_radius: d.f(0.7) * r,
        stalk: 0.06 * total,
        eye: 0.16 * r,
        leg_from: 0.15,
        leg_to: 0.55,
        front: 0.78,
    };
    let mut children = walking_legs(&l, d);
    children.extend(claws(&l, d));
    children.extend(stalked_eyes(&l));
    children.extend(pair(
        "antenna",
        Antenna,
        &[
            ("length", d.f(p.antenna_ratio) * total),
            ("start_radius", 0.12 * r),
            ("end_radius", 0.02 * r),
            ("curl", d.off(45.0, 10.0)),
        ],
        at(0.99, 0.12, 0.5, 0.0, -12.0, 22.0),
        |_| vec![],
    ));
    // The tail fan: a telson and two uropods spread at the tail's end.
    let fan = |name: &str, yaw: f64| {
        PartNode::new(
            name,
            Fin,
            &[
                ("length", 0.16 * total),
                ("width", 0.11 * total),
                ("tip_width", 1.1),
                ("sweep", 0.0),
                ("ridge_frequency", 4.0),
                ("ridge_depth", 0.02),
            ],
            at(1.0, 0.0, 0.0, 90.0, 0.0, yaw),
        )
    };
    let tail = PartNode::new(
        "tail",
        Tail,
        &[
            ("length", tail_l),
            ("start_radius", 0.9 * r),
            ("end_radius", 0.45 * r),
            ("curl", d.off(-5.0, 4.0)),
            ("aspect", 0.75),
        ],
        at(0.03, 0.0, 0.2, 0.0, -4.0, 180.0),
    )
    .with(vec![fan("telson", 0.0), fan("uropod_left", 28.0), fan("uropod_right", -28.0)]);
    children.push(tail);
    carapace(&l, 0.0, children)
}
