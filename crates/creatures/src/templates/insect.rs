//! Beetles: wing cases over two to five leg pairs, mandibles by chance.

use rand::RngExt;
use serde::{Deserialize, Serialize};
use strata_core::preset::{Params, Visitor};

use super::{Draw, VARIATION, at, pair};
use crate::genome::PartNode;
use crate::parts::PartKind::*;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(rules = Self::rules, no_default)]
pub struct Beetle {
    /// body length (m)
    #[param(range = 0.005..=0.15, unit = "m")]
    pub body_length: f64,
    /// fewest leg pairs drawn
    #[param(range = 2..=5)]
    pub leg_pairs_min: i64,
    /// most leg pairs drawn
    #[param(range = 2..=5)]
    pub leg_pairs_max: i64,
    /// spread of the legs fore and aft (degrees)
    #[param(range = 0.0..=40.0, unit = "deg")]
    pub leg_splay: f64,
    /// leg length over body length
    #[param(range = 0.3..=2.0)]
    pub leg_length_ratio: f64,
    /// chance of mandibles (include mandibles)
    #[param(range = 0.0..=1.0)]
    pub mandible_chance: f64,
    /// mandible length over body length
    #[param(range = 0.05..=0.6)]
    pub mandible_ratio: f64,
    #[param(range = 0.0..=0.5, doc = VARIATION)]
    pub variation: f64,
}

impl Beetle {
    fn rules(&self, v: &mut dyn Visitor) {
        v.rule("leg_pairs_min", self.leg_pairs_min <= self.leg_pairs_max, "leg_pairs_min <= leg_pairs_max");
    }
}

pub(super) fn beetle(p: &Beetle, d: &mut Draw) -> PartNode {
    let l = d.f(p.body_length);
    let r = l * d.f(0.3);
    let (lo, hi) = (p.leg_pairs_min.clamp(2, 5), p.leg_pairs_max.clamp(2, 5));
    let pairs = d.rng.random_range(lo.min(hi)..=hi.max(lo));
    let leg_l = d.f(p.leg_length_ratio) * l;
    let mut children = Vec::new();
    let lift = d.off(35.0, 8.0);
    for k in 0..pairs {
        // From the front of the abdomen to the back of the thorax, splayed fore and aft.
        let f = if pairs == 1 { 0.5 } else { k as f64 / (pairs - 1) as f64 };
        let u = 0.38 + 0.36 * f;
        let yaw = 90.0 + p.leg_splay * (2.0 * f - 1.0);
        children.extend(pair(
            &format!("leg_{k}"),
            LegInsect,
            &[
                ("length", leg_l * (0.9 + 0.2 * f)),
                ("start_radius", r * 0.16),
                ("end_radius", r * 0.07),
                ("lift", lift),
                ("drop", 58.0),
            ],
            at(u, 0.32, 0.85, 0.0, 0.0, yaw),
            |_| vec![],
        ));
    }
    let head_l = l * 0.22;
    let head_r = r * 0.55;
    let mut head_children =
        pair("eye", Eye, &[("radius", head_r * 0.3)], at(0.45, 0.22, 0.75, 0.0, 0.0, 75.0), |_| vec![]);
    if d.chance(p.mandible_chance) {
        head_children.extend(pair(
            "mandible",
            Mandible,
            &[
                ("length", d.f(p.mandible_ratio) * l),
                ("start_radius", head_r * 0.3),
                ("curl", d.off(60.0, 15.0)),
                ("aspect", 0.5),
            ],
            at(0.85, 0.35, 0.5, 90.0, 0.0, 25.0),
            |_| vec![],
        ));
    }
    let head = PartNode::new(
        "head",
        Head,
        &[("length", head_l), ("radius", head_r), ("snout", 0.75), ("aspect", 0.7), ("snout_drop", 0.1)],
        at(0.97, 0.0, 0.0, 0.0, 12.0, 0.0),
    )
    .with(head_children);
    children.push(head);
    PartNode::new(
        "body",
        BodyBeetle,
        &[("length", l), ("radius", r), ("aspect", d.f(0.62)), ("thorax", d.f(0.32)), ("waist", d.f(0.75))],
        at(0.5, 0.0, 0.0, 0.0, 0.0, 0.0),
    )
    .with(children)
}

/// Dragonflies (Infinigen's `dragonfly`): a stout thorax with four membrane wings that beat
/// about their roots, a long slender abdomen, a head of two great compound eyes, six small
/// legs held under the thorax.
///
/// Life sizes, wingspan 2-20 cm: the scarlet dwarf, Nannophya pygmaea, about 2 cm; the
/// emperor, Anax imperator, about 10.5 cm (body 7.8 cm); the giant petaltail, Petalura
/// ingentissima, about 16 cm; the helicopter damselfly, Megaloprepus caerulatus, up to 19 cm
/// (British Dragonfly Society and Australian Museum species pages).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct Dragonfly {
    /// tip to tip of the forewings (m)
    #[param(range = 0.02..=0.2, unit = "m")]
    pub wingspan: f64,
    /// body length over the wingspan
    #[param(range = 0.5..=1.2)]
    pub body_ratio: f64,
    /// abdomen share of the body length
    #[param(range = 0.4..=0.8)]
    pub abdomen_ratio: f64,
    /// compound eye radius over the body length
    #[param(range = 0.03..=0.1)]
    pub eye_ratio: f64,
    #[param(range = 0.0..=0.5, doc = VARIATION)]
    pub variation: f64,
}

impl Dragonfly {
    pub fn defaults() -> Dragonfly {
        Dragonfly { wingspan: 0.09, body_ratio: 0.75, abdomen_ratio: 0.64, eye_ratio: 0.06, variation: 0.1 }
    }
}

pub(super) fn dragonfly(p: &Dragonfly, d: &mut Draw) -> PartNode {
    let span = d.f(p.wingspan);
    let body = d.f(p.body_ratio) * span;
    let abdomen = d.f(p.abdomen_ratio) * body;
    let thorax = 0.22 * body;
    let r = 0.07 * body;
    let wing = |name: &str, u: f64, length: f64, chord: f64, sweep: f64, yaw: f64| {
        // Rolled and turned so that the span runs out to the side and the chord fore and aft.
        pair(
            name,
            Membrane,
            &[
                ("length", length),
                ("width", chord),
                ("tip_width", 0.7),
                ("sweep", sweep),
                ("ridge_frequency", 12.0),
                ("ridge_depth", 0.01),
            ],
            at(u, 0.08, 0.9, 90.0, -4.0, yaw),
            |_| vec![],
        )
    };
    let half = 0.47 * span;
    // Fore wings lean forward, hind wings back, so that the pairs spread apart.
    let mut children = wing("wing_fore", 0.75, half, 0.17 * half, 0.15, 82.0);
    children.extend(wing("wing_hind", 0.3, 0.95 * half, 0.21 * half, 0.2, 102.0));
    for k in 0..3 {
        let f = k as f64 / 2.0;
        children.extend(pair(
            &format!("leg_{k}"),
            LegInsect,
            &[
                ("length", 0.3 * body),
                ("start_radius", 0.12 * r),
                ("end_radius", 0.05 * r),
                ("lift", 5.0),
                ("drop", 80.0),
            ],
            at(0.75 - 0.35 * f, 0.38, 0.8, 0.0, 0.0, 70.0 + 40.0 * f),
            |_| vec![],
        ));
    }
    let eye_r = d.f(p.eye_ratio) * body;
    let head = PartNode::new(
        "head",
        Head,
        &[("length", 0.09 * body), ("radius", 0.85 * r), ("snout", 0.8), ("aspect", 0.9), ("snout_drop", 0.2)],
        at(0.97, 0.0, 0.0, 0.0, 6.0, 0.0),
    )
    .with(pair("eye", Eye, &[("radius", eye_r)], at(0.5, 0.17, 0.55, 0.0, -15.0, 60.0), |_| vec![]));
    let tail = PartNode::new(
        "tail",
        Tail,
        &[
            ("length", abdomen),
            ("start_radius", 0.5 * r),
            ("end_radius", 0.32 * r),
            ("curl", d.off(-4.0, 4.0)),
            ("aspect", 1.0),
        ],
        at(0.04, 0.0, 0.1, 0.0, 2.0, 180.0),
    );
    children.push(head);
    children.push(tail);
    PartNode::new(
        "body",
        BodyBeetle,
        &[("length", thorax), ("radius", r), ("aspect", 1.1), ("thorax", 0.45), ("waist", 0.9)],
        at(0.5, 0.0, 0.0, 0.0, 0.0, 0.0),
    )
    .with(children)
}
