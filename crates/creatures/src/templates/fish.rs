//! Fish: a laterally compressed body with fins on rays.

use serde::{Deserialize, Serialize};
use strata_core::preset::Params;

use super::{Draw, VARIATION, at, pair};
use crate::genome::{Attachment, PartNode};
use crate::parts::PartKind::*;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct Fish {
    /// body length without the tail fin (m)
    #[param(range = 0.05..=3.0, unit = "m")]
    pub body_length: f64,
    /// body depth over length
    #[param(range = 0.08..=0.6)]
    pub depth_ratio: f64,
    /// dorsal fin height over body length (0: none)
    #[param(range = 0.0..=0.5)]
    pub dorsal_fin_ratio: f64,
    /// pelvic fin length over body length (0: none)
    #[param(range = 0.0..=0.3)]
    pub pelvic_fin_ratio: f64,
    /// pectoral fin length over body length (0: none)
    #[param(range = 0.0..=0.4)]
    pub pectoral_fin_ratio: f64,
    /// anal (hind) fin height over body length (0: none)
    #[param(range = 0.0..=0.3)]
    pub hind_fin_ratio: f64,
    /// tail fin span over body length
    #[param(range = 0.05..=0.6)]
    pub tail_fin_ratio: f64,
    #[param(range = 0.0..=0.5, doc = VARIATION)]
    pub variation: f64,
}

pub(super) fn fish(p: &Fish, d: &mut Draw) -> PartNode {
    let l = d.f(p.body_length);
    let r = 0.5 * d.f(p.depth_ratio) * l;
    let fin = |name: &str, len_ratio: f64, width: f64, tip: f64, sweep: f64, fork: f64, a: Attachment| {
        PartNode::new(
            name,
            Fin,
            &[
                ("length", len_ratio * l),
                ("width", width * l),
                ("tip_width", tip),
                ("sweep", sweep),
                ("fork", fork),
                ("ridge_frequency", 7.0),
                ("ridge_depth", 0.03),
            ],
            a,
        )
    };
    let mut children = vec![fin(
        "tail_fin",
        d.f(p.tail_fin_ratio),
        r / l * 0.9,
        2.2,
        0.0,
        d.f(0.35),
        at(0.0, 0.0, 0.0, 0.0, 0.0, 180.0),
    )];
    if p.dorsal_fin_ratio > 0.0 {
        children.push(fin(
            "dorsal_fin",
            d.f(p.dorsal_fin_ratio),
            0.3,
            0.45,
            0.9,
            0.0,
            at(0.55, 0.0, 0.85, 0.0, -80.0, 180.0),
        ));
    }
    if p.hind_fin_ratio > 0.0 {
        children.push(fin(
            "anal_fin",
            d.f(p.hind_fin_ratio),
            0.16,
            0.5,
            0.8,
            0.0,
            at(0.3, 0.5, 0.85, 180.0, 80.0, 180.0),
        ));
    }
    if p.pectoral_fin_ratio > 0.0 {
        children.extend(pair(
            "pectoral_fin",
            Fin,
            &[
                ("length", d.f(p.pectoral_fin_ratio) * l),
                ("width", 0.07 * l),
                ("tip_width", 0.6),
                ("sweep", 0.6),
                ("ridge_frequency", 6.0),
                ("ridge_depth", 0.03),
            ],
            at(0.72, 0.32, 0.9, 0.0, 25.0, 135.0),
            |_| vec![],
        ));
    }
    if p.pelvic_fin_ratio > 0.0 {
        children.extend(pair(
            "pelvic_fin",
            Fin,
            &[
                ("length", d.f(p.pelvic_fin_ratio) * l),
                ("width", 0.05 * l),
                ("tip_width", 0.5),
                ("sweep", 0.5),
                ("ridge_frequency", 5.0),
                ("ridge_depth", 0.03),
            ],
            at(0.55, 0.44, 0.9, 0.0, 45.0, 160.0),
            |_| vec![],
        ));
    }
    children.extend(pair("eye", Eye, &[("radius", r * 0.16)], at(0.88, 0.2, 0.78, 0.0, 0.0, 80.0), |_| vec![]));
    PartNode::new(
        "body",
        BodyFish,
        &[("length", l), ("radius", r), ("aspect", d.f(2.0)), ("peak", d.off(0.38, 0.05)), ("peduncle", d.f(0.14))],
        at(0.5, 0.0, 0.0, 0.0, 0.0, 0.0),
    )
    .with(children)
}
