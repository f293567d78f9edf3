//! Frogs (Infinigen's `frog`): a squat body sitting nose up, a wide flat head with big lidded
//! eyes on top, short front legs and long folded hind legs with long feet, for hopping.
//!
//! Life sizes, snout to vent: 2 cm (small tree frogs and leaf-litter frogs) to 35 cm (the
//! goliath frog, Conraua goliath, up to 32 cm); the common frog, Rana temporaria, 6-9 cm:
//! AmphibiaWeb species accounts.

use serde::{Deserialize, Serialize};
use strata_core::preset::Params;

use super::face::{Mouth, eyes, mouth};
use super::{Draw, VARIATION, at, pair};
use crate::genome::PartNode;
use crate::parts::PartKind::*;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct Frog {
    /// snout to vent (m)
    #[param(range = 0.02..=0.35, unit = "m")]
    pub body_length: f64,
    /// head length over the body length
    #[param(range = 0.2..=0.5)]
    pub head_ratio: f64,
    /// hind leg length (hip to ankle) over the body length
    #[param(range = 0.3..=2.0)]
    pub hind_leg_ratio: f64,
    /// front leg length over the body length
    #[param(range = 0.2..=0.8)]
    pub front_leg_ratio: f64,
    /// eye radius over the body length
    #[param(range = 0.05..=0.2)]
    pub eye_ratio: f64,
    #[param(range = 0.0..=0.5, doc = VARIATION)]
    pub variation: f64,
}

impl Frog {
    pub fn defaults() -> Frog {
        Frog {
            body_length: 0.08,
            head_ratio: 0.34,
            hind_leg_ratio: 0.5,
            front_leg_ratio: 0.28,
            eye_ratio: 0.085,
            variation: 0.12,
        }
    }
}

pub(super) fn frog(p: &Frog, d: &mut Draw) -> PartNode {
    let s = d.f(p.body_length);
    let head_l = d.f(p.head_ratio) * s;
    let trunk = s - 0.75 * head_l;
    let r = d.f(0.24) * s;
    let head_r = 0.62 * r;
    let m = Mouth {
        jaw_length: 0.85 * head_l,
        jaw_radius: 0.8 * head_r,
        jaw_aspect: 0.3,
        teeth: 0.0,
        tooth_height: 0.0,
        fang: 1.0,
        tongue: 0.8,
    };
    let (jaw, _) = mouth(&m, at(0.1, 0.5, 0.5, 0.0, 2.0, 0.0), at(0.5, 0.5, 0.5, 180.0, 0.0, 0.0));
    let mut head_children = vec![jaw];
    head_children.extend(eyes(d.f(p.eye_ratio) * s, at(0.5, 0.13, 0.85, 0.0, -20.0, 60.0), Some(45.0)));
    let head = PartNode::new(
        "head",
        Head,
        &[("length", head_l), ("radius", head_r), ("snout", 0.7), ("aspect", 0.55), ("snout_drop", 0.0)],
        at(0.97, 0.0, 0.1, 0.0, 12.0, 0.0),
    )
    .with(head_children);
    let hind = d.f(p.hind_leg_ratio) * s;
    let front = d.f(p.front_leg_ratio) * s;
    let mut children = vec![head];
    children.extend(pair(
        "leg_back",
        LegBack,
        &[
            ("length", hind),
            ("start_radius", 0.45 * r),
            ("end_radius", 0.12 * r),
            ("aspect", 0.9),
            ("bend", 1.6),
            ("foot", 2.0),
            ("splay", 30.0),
        ],
        at(0.22, 0.36, 0.85, 0.0, 90.0, 0.0),
        |_| vec![],
    ));
    children.extend(pair(
        "leg_front",
        LegFront,
        &[
            ("length", front),
            ("start_radius", 0.22 * r),
            ("end_radius", 0.12 * r),
            ("aspect", 0.9),
            ("bend", 0.8),
            ("foot", 1.4),
            ("splay", 20.0),
        ],
        at(0.78, 0.4, 0.8, 0.0, 90.0, 0.0),
        |_| vec![],
    ));
    // A sitting frog: the body rises toward the head.
    PartNode::new(
        "body",
        BodyFrog,
        &[("length", trunk), ("radius", r), ("aspect", d.f(0.62)), ("haunch", d.f(0.3))],
        at(0.5, 0.0, 0.0, 0.0, -12.0, 0.0),
    )
    .with(children)
}
