//! The parts of a face every vertebrate template shares: eyes with lids, and a mouth with
//! teeth and a tongue. Each template gives its sizes and places; the layout is here once.

use super::{at, pair};
use crate::genome::{Attachment, PartNode};
use crate::parts::PartKind::*;

/// A pair of eyes of radius `r` at `a` (the left one), each with an upper and a lower lid
/// that open `reach` degrees over the eye, or lidless (`None`: fish, snakes).
pub fn eyes(r: f64, a: Attachment, lids: Option<f64>) -> Vec<PartNode> {
    pair("eye", Eye, &[("radius", r)], a, |side| match lids {
        Some(reach) => [("upper", 0.0), ("lower", 1.0)]
            .map(|(which, lower)| {
                PartNode::new(
                    &format!("eyelid_{which}_{side}"),
                    Eyelid,
                    &[("radius", r), ("reach", reach), ("lower", lower)],
                    at(0.5, 0.0, 0.0, 0.0, 0.0, 0.0),
                )
            })
            .to_vec(),
        None => vec![],
    })
}

/// A mouth's sizes: the jaw's length and radius at its hinge, the tooth row's size.
pub struct Mouth {
    pub jaw_length: f64,
    pub jaw_radius: f64,
    pub jaw_aspect: f64,
    /// Teeth per row (0: none), their height and how much taller the canines are.
    pub teeth: f64,
    pub tooth_height: f64,
    pub fang: f64,
    /// Tongue length over the jaw's.
    pub tongue: f64,
}

/// The lower jaw (hung from the head at `a`, with the lower teeth and the tongue) and the
/// upper teeth, set into the head's underside at `upper`.
pub fn mouth(m: &Mouth, a: Attachment, upper: Attachment) -> (PartNode, Option<PartNode>) {
    let (l, r) = (m.jaw_length, m.jaw_radius);
    let row = |name: &str, width: f64, a: Attachment| {
        PartNode::new(
            name,
            Teeth,
            &[
                ("length", 0.8 * l),
                ("width", width),
                ("radius", 0.09 * r),
                ("height", m.tooth_height),
                ("count", m.teeth),
                ("fang", m.fang),
            ],
            a,
        )
    };
    let mut inside = vec![PartNode::new(
        "tongue",
        Tongue,
        &[("length", m.tongue * l), ("width", 0.5 * r), ("thickness", 0.35), ("curl", 0.0)],
        at(0.08, 0.0, 0.3, 0.0, 0.0, 0.0),
    )];
    let teeth = m.teeth >= 3.0;
    if teeth {
        inside.push(row("teeth_lower", 0.7 * r, at(0.04, 0.0, 0.75, 0.0, 0.0, 0.0)));
    }
    let jaw = PartNode::new(
        "jaw",
        Jaw,
        &[("length", l), ("start_radius", r), ("end_radius", r * 0.56), ("aspect", m.jaw_aspect), ("open", 4.0)],
        a,
    )
    .with(inside);
    (jaw, teeth.then(|| row("teeth", 0.75 * r, upper)))
}
