//! Birds: a feathered body on two legs, wings with rigid feathers, a fanned tail.

use serde::{Deserialize, Serialize};
use strata_core::preset::Params;

use super::face::eyes;
use super::{Draw, VARIATION, at, pair};
use crate::genome::PartNode;
use crate::parts::PartKind::*;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct Bird {
    /// body length (m); the whole bird is about 1.6 times it
    #[param(range = 0.05..=1.0, unit = "m")]
    pub body_length: f64,
    /// head length over body length
    #[param(range = 0.15..=0.6)]
    pub head_ratio: f64,
    /// beak length over head length
    #[param(range = 0.1..=1.5)]
    pub beak_ratio: f64,
    /// downward hook of the beak tip (degrees)
    #[param(range = -20.0..=90.0, unit = "deg")]
    pub beak_hook: f64,
    /// leg length over body length
    #[param(range = 0.2..=2.5)]
    pub leg_length_ratio: f64,
    /// toe length over leg length
    #[param(range = 0.05..=0.6)]
    pub foot_size_ratio: f64,
    /// wing span (one wing) over body length
    #[param(range = 0.5..=4.0)]
    pub wing_length_ratio: f64,
    /// tail feather length over body length
    #[param(range = 0.1..=1.5)]
    pub tail_ratio: f64,
    #[param(range = 0.0..=0.5, doc = VARIATION)]
    pub variation: f64,
}

pub(super) fn bird(p: &Bird, d: &mut Draw) -> PartNode {
    let l = d.f(p.body_length);
    let r = l * d.f(0.27);
    let head_l = d.f(p.head_ratio) * l;
    let head_r = head_l * 0.45;
    let beak_l = d.f(p.beak_ratio) * head_l;
    let mut head_children = vec![PartNode::new(
        "beak",
        Beak,
        &[("length", beak_l), ("start_radius", head_r * 0.42), ("aspect", 0.85), ("hook", d.off(p.beak_hook, 6.0))],
        at(0.93, 0.5, 0.25, 0.0, 6.0, 0.0),
    )];
    head_children.extend(eyes(head_r * 0.22, at(0.45, 0.2, 0.8, 0.0, 0.0, 70.0), Some(30.0)));
    let head = PartNode::new(
        "head",
        Head,
        &[("length", head_l), ("radius", head_r), ("snout", 0.7), ("aspect", 1.0), ("snout_drop", 0.0)],
        at(1.0, 0.0, 0.0, 0.0, 50.0, 0.0),
    )
    .with(head_children);
    let neck = PartNode::new(
        "neck",
        Neck,
        &[("length", l * 0.18), ("start_radius", r * 0.55), ("end_radius", head_r * 0.8), ("curl", 0.0)],
        at(0.86, 0.02, 0.45, 0.0, -50.0, 0.0),
    )
    .with(vec![head]);
    let leg_l = d.f(p.leg_length_ratio) * l;
    let toe_l = d.f(p.foot_size_ratio) * leg_l;
    let toes = |side: &str| -> Vec<PartNode> {
        let mut t: Vec<PartNode> = (0..3)
            .map(|k| {
                let (pitch, yaw) = [(-65.0, -90.0), (-84.0, 0.0), (-65.0, 90.0)][k];
                PartNode::new(
                    &format!("toe_{k}_{side}"),
                    Claw,
                    &[("length", toe_l), ("start_radius", leg_l * 0.035), ("curl", -25.0)],
                    at(1.0, 0.0, 0.0, 0.0, pitch, yaw),
                )
            })
            .collect();
        t.push(PartNode::new(
            &format!("toe_back_{side}"),
            Claw,
            &[("length", toe_l * 0.6), ("start_radius", leg_l * 0.035), ("curl", 25.0)],
            at(1.0, 0.0, 0.0, 0.0, 80.0, 0.0),
        ));
        t
    };
    let legs = pair(
        "leg",
        LegBird,
        &[
            ("length", leg_l),
            ("start_radius", r * 0.28),
            ("end_radius", leg_l * 0.035),
            ("aspect", 1.0),
            ("bend", d.f(1.0)),
            ("foot", 1.0),
            ("splay", 3.0),
        ],
        at(0.45, 0.42, 0.55, 0.0, 90.0, 0.0),
        toes,
    );
    let span = d.f(p.wing_length_ratio) * l;
    let wings = pair(
        "wing",
        Wing,
        &[
            ("length", span),
            ("start_radius", r * 0.22),
            ("feather_length", d.f(0.42)),
            ("feather_count", 14.0),
            ("sweep", d.off(18.0, 6.0)),
        ],
        at(0.68, 0.22, 0.75, -90.0, 0.0, 90.0),
        |_| vec![],
    );
    let tail = PartNode::new(
        "tail",
        TailFan,
        &[
            ("length", l * 0.12),
            ("start_radius", r * 0.25),
            ("feather_length", d.f(p.tail_ratio) * l),
            ("feather_count", 9.0),
            ("spread", d.off(35.0, 10.0)),
        ],
        at(0.06, 0.0, 0.5, 0.0, -10.0, 180.0),
    );
    let body = PartNode::new(
        "body",
        BodyBird,
        &[("length", l), ("radius", r), ("aspect", d.f(1.0)), ("fullness", d.f(0.7))],
        at(0.5, 0.0, 0.0, 0.0, -8.0, 0.0),
    );
    let mut children = vec![neck, tail];
    children.extend(legs);
    children.extend(wings);
    body.with(children)
}
