//! Carnivores (a big cat) and herbivores (deer, goats): four-legged furred mammals.

use serde::{Deserialize, Serialize};
use strata_core::preset::Params;

use super::face::{Mouth, eyes, mouth as mouth_parts};
use super::{Draw, VARIATION, at, pair};
use crate::genome::PartNode;
use crate::parts::PartKind::*;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct Quadruped {
    /// body length, rump to chest (m)
    #[param(range = 0.3..=3.0, unit = "m")]
    pub body_length: f64,
    /// head length over body length
    #[param(range = 0.1..=0.4)]
    pub head_ratio: f64,
    /// jaw length over head length
    #[param(range = 0.3..=0.9)]
    pub jaw_ratio: f64,
    /// neck length over body length
    #[param(range = 0.1..=0.8)]
    pub neck_ratio: f64,
    /// where the neck leaves the body (along it)
    #[param(range = 0.75..=1.0)]
    pub neck_start: f64,
    /// leg length over body length
    #[param(range = 0.2..=1.2)]
    pub leg_ratio: f64,
    /// front legs' place along the body
    #[param(range = 0.6..=0.95)]
    pub shoulder_dist: f64,
    /// legs' outward splay (degrees)
    #[param(range = 0.0..=20.0, unit = "deg")]
    pub shoulder_splay: f64,
    /// ear length over head length
    #[param(range = 0.1..=0.8)]
    pub ear_ratio: f64,
    /// tail length over body length
    #[param(range = 0.05..=1.2)]
    pub tail_ratio: f64,
    /// chance of horns (include horns)
    #[param(range = 0.0..=1.0)]
    pub horn_chance: f64,
    /// horn length over head length
    #[param(range = 0.2..=3.0)]
    pub horn_ratio: f64,
    /// hooves (herbivore) rather than clawed paws (carnivore)
    #[param]
    pub hooves: bool,
    #[param(range = 0.0..=0.5, doc = VARIATION)]
    pub variation: f64,
}

pub(super) fn quadruped(p: &Quadruped, d: &mut Draw) -> PartNode {
    let l = d.f(p.body_length);
    let r = d.f(0.13) * l;
    let cat = !p.hooves;
    let body = PartNode::new(
        "body",
        BodyQuadruped,
        &[
            ("length", l),
            ("start_radius", r * if cat { 0.85 } else { 0.95 }),
            ("end_radius", r * d.f(1.0)),
            ("ribcage", d.f(if cat { 0.3 } else { 0.22 })),
            ("flank", d.off(if cat { -0.12 } else { 0.12 }, 0.05)),
            ("aspect", d.f(if cat { 1.15 } else { 1.25 })),
            ("spine_arch", d.off(0.02, 0.015)),
            ("shoulder", d.f(if cat { 0.16 } else { 0.1 })),
            ("haunch", d.f(if cat { 0.14 } else { 0.12 })),
            ("belly", d.f(if cat { 0.05 } else { 0.12 })),
        ],
        at(0.5, 0.0, 0.0, 0.0, 0.0, 0.0),
    );
    let head_l = d.f(p.head_ratio) * l;
    let head_r = head_l * if cat { 0.4 } else { 0.27 };
    let neck_l = d.f(p.neck_ratio) * l;
    let neck_pitch = if cat { -d.off(30.0, 6.0) } else { -d.off(55.0, 8.0) };
    let eye_r = head_r * if cat { 0.16 } else { 0.17 };
    let ear_l = d.f(p.ear_ratio) * head_l;
    let mouth = Mouth {
        jaw_length: p.jaw_ratio * head_l,
        jaw_radius: head_r * 0.5,
        jaw_aspect: 0.45,
        teeth: if cat { 10.0 } else { 12.0 },
        tooth_height: head_r * if cat { 0.09 } else { 0.05 },
        fang: if cat { 2.6 } else { 1.0 },
        tongue: 0.85,
    };
    let (jaw, teeth) = mouth_parts(&mouth, at(0.25, 0.5, 0.55, 0.0, 4.0, 0.0), at(0.5, 0.5, 0.62, 180.0, 4.0, 0.0));
    let mut head_children: Vec<PartNode> = vec![jaw];
    head_children.extend(teeth);
    head_children.extend(eyes(eye_r, at(0.52, 0.16, 0.82, 0.0, 0.0, 55.0), Some(35.0)));
    head_children.push(PartNode::new(
        "nose",
        Nose,
        &[("radius", head_r * if cat { 0.2 } else { 0.17 }), ("flatness", 0.7)],
        at(0.99, 0.05, 0.6, 0.0, 0.0, 0.0),
    ));
    head_children.extend(pair(
        "ear",
        Ear,
        &[
            ("length", ear_l),
            ("width", ear_l * if cat { 0.45 } else { 0.3 }),
            ("thickness", 0.3),
            ("curl", if cat { 10.0 } else { 25.0 }),
        ],
        at(0.2, 0.11, 0.85, 0.0, if cat { -80.0 } else { -125.0 }, 20.0),
        |_| vec![],
    ));
    if d.chance(p.horn_chance) {
        let horn_l = d.f(p.horn_ratio) * head_l;
        let curl = d.off(80.0, 30.0);
        head_children.extend(pair(
            "horn",
            Horn,
            &[
                ("length", horn_l),
                ("start_radius", head_r * 0.3),
                ("end_radius", head_r * 0.06),
                ("curl", curl),
                ("ridge_density", d.f(8.0)),
                ("ridge_depth", 0.1),
            ],
            at(0.32, 0.06, 0.9, -25.0, -100.0, 0.0),
            |_| vec![],
        ));
    }
    let head = PartNode::new(
        "head",
        Head,
        &[
            ("length", head_l),
            ("radius", head_r),
            ("snout", d.f(if cat { 0.55 } else { 0.42 })),
            ("aspect", if cat { 0.92 } else { 1.0 }),
            ("snout_drop", d.off(0.12, 0.05)),
        ],
        at(1.0, 0.0, 0.0, 0.0, -neck_pitch + d.off(if cat { 8.0 } else { 15.0 }, 5.0), 0.0),
    )
    .with(head_children);
    let neck = PartNode::new(
        "neck",
        Neck,
        &[("length", neck_l), ("start_radius", r * 0.75), ("end_radius", head_r * 0.85), ("curl", 0.0)],
        at(p.neck_start, 0.0, 0.3, 0.0, neck_pitch, 0.0),
    )
    .with(vec![head]);
    let leg_l = d.f(p.leg_ratio) * l;
    let splay = p.shoulder_splay;
    let bend = d.f(1.0);
    let leg_params = |front: bool| {
        let top = if front { r * if cat { 0.5 } else { 0.42 } } else { r * if cat { 0.6 } else { 0.5 } };
        vec![
            ("length", leg_l),
            ("start_radius", top),
            ("end_radius", top * if cat { 0.42 } else { 0.28 }),
            ("aspect", if cat { 0.85 } else { 0.75 }),
            ("bend", bend),
            ("foot", if cat { 1.3 } else { 0.3 }),
            ("splay", splay),
        ]
    };
    let foot_r = r * if cat { 0.2 } else { 0.12 };
    let foot = |side: &str| -> Vec<PartNode> {
        if p.hooves {
            vec![PartNode::new(
                &format!("hoof_{side}"),
                Hoof,
                &[("radius", foot_r), ("height", foot_r * 1.6), ("flare", 1.2)],
                at(0.95, 0.0, 0.0, 0.0, 90.0, 0.0),
            )]
        } else {
            (0..3)
                .map(|k| {
                    let v = [0.62, 0.5, 0.38][k];
                    PartNode::new(
                        &format!("claw_{k}_{side}"),
                        Claw,
                        &[("length", foot_r * 0.9), ("start_radius", foot_r * 0.25), ("curl", -70.0)],
                        at(1.0, v, 0.6, 0.0, -5.0, 0.0),
                    )
                })
                .collect()
        }
    };
    let mut legs = Vec::new();
    for (name, kind, u, params) in
        [("leg_front", LegFront, p.shoulder_dist, leg_params(true)), ("leg_back", LegBack, 0.16, leg_params(false))]
    {
        let tag = name.trim_start_matches("leg_");
        legs.extend(pair(name, kind, &params, at(u, 0.4, 0.55, 0.0, 90.0, 0.0), |side| foot(&format!("{tag}_{side}"))));
    }
    let tail_l = d.f(p.tail_ratio) * l;
    let tail = PartNode::new(
        "tail",
        Tail,
        &[
            ("length", tail_l),
            ("start_radius", r * if cat { 0.22 } else { 0.3 }),
            ("end_radius", r * if cat { 0.13 } else { 0.12 }),
            ("curl", if cat { d.off(60.0, 20.0) } else { 10.0 }),
            ("aspect", if cat { 1.0 } else { 0.6 }),
        ],
        at(0.04, 0.0, 0.6, 0.0, if cat { 55.0 } else { 40.0 }, 180.0),
    );
    let mut children = vec![neck, tail];
    children.extend(legs);
    body.with(children)
}
