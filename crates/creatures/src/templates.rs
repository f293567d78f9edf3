//! The five templates (carnivore, herbivore, bird, fish, beetle): each one's genome
//! parameters (after Table 8's genome rows) and the distribution a genome is drawn from.

use rand::RngExt;
use serde::{Deserialize, Serialize};
use strata_core::preset::{Params, Visitor};
use strata_core::{Rng, Seed};

use crate::Template;
use crate::genome::{Attachment, Genome, PartNode};
use crate::parts::PartKind::{self, *};

/// The genome parameters of one template; sizes in metres, ratios of the body length.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum TemplateParams {
    Carnivore(Quadruped),
    Herbivore(Quadruped),
    Bird(Bird),
    Fish(Fish),
    Beetle(Beetle),
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Quadruped {
    pub body_length: f64,
    pub head_ratio: f64,
    pub jaw_ratio: f64,
    pub neck_ratio: f64,
    pub neck_start: f64,
    pub leg_ratio: f64,
    pub shoulder_dist: f64,
    pub shoulder_splay: f64,
    pub ear_ratio: f64,
    pub tail_ratio: f64,
    pub horn_chance: f64,
    pub horn_ratio: f64,
    pub hooves: bool,
    pub variation: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bird {
    pub body_length: f64,
    pub head_ratio: f64,
    pub beak_ratio: f64,
    pub beak_hook: f64,
    pub leg_length_ratio: f64,
    pub foot_size_ratio: f64,
    pub wing_length_ratio: f64,
    pub tail_ratio: f64,
    pub variation: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fish {
    pub body_length: f64,
    pub depth_ratio: f64,
    pub dorsal_fin_ratio: f64,
    pub pelvic_fin_ratio: f64,
    pub pectoral_fin_ratio: f64,
    pub hind_fin_ratio: f64,
    pub tail_fin_ratio: f64,
    pub variation: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Beetle {
    pub body_length: f64,
    pub leg_pairs_min: i64,
    pub leg_pairs_max: i64,
    pub leg_splay: f64,
    pub leg_length_ratio: f64,
    pub mandible_chance: f64,
    pub mandible_ratio: f64,
    pub variation: f64,
}

const VARIATION: &str = "spread of every drawn part parameter around its mean (relative)";

impl Params for Quadruped {
    fn visit(&self, v: &mut dyn Visitor) {
        v.number("body_length", self.body_length, 0.3..=3.0, "body length, rump to chest (m)");
        v.number("head_ratio", self.head_ratio, 0.1..=0.4, "head length over body length");
        v.number("jaw_ratio", self.jaw_ratio, 0.3..=0.9, "jaw length over head length");
        v.number("neck_ratio", self.neck_ratio, 0.1..=0.8, "neck length over body length");
        v.number("neck_start", self.neck_start, 0.75..=1.0, "where the neck leaves the body (along it)");
        v.number("leg_ratio", self.leg_ratio, 0.2..=1.2, "leg length over body length");
        v.number("shoulder_dist", self.shoulder_dist, 0.6..=0.95, "front legs' place along the body");
        v.number("shoulder_splay", self.shoulder_splay, 0.0..=20.0, "legs' outward splay (degrees)");
        v.number("ear_ratio", self.ear_ratio, 0.1..=0.8, "ear length over head length");
        v.number("tail_ratio", self.tail_ratio, 0.05..=1.2, "tail length over body length");
        v.number("horn_chance", self.horn_chance, 0.0..=1.0, "chance of horns (include horns)");
        v.number("horn_ratio", self.horn_ratio, 0.2..=3.0, "horn length over head length");
        v.flag("hooves", self.hooves, "hooves (herbivore) rather than clawed paws (carnivore)");
        v.number("variation", self.variation, 0.0..=0.5, VARIATION);
    }
}

impl Params for Bird {
    fn visit(&self, v: &mut dyn Visitor) {
        v.number("body_length", self.body_length, 0.05..=1.0, "body length (m); the whole bird is about 1.6 times it");
        v.number("head_ratio", self.head_ratio, 0.15..=0.6, "head length over body length");
        v.number("beak_ratio", self.beak_ratio, 0.1..=1.5, "beak length over head length");
        v.number("beak_hook", self.beak_hook, -20.0..=90.0, "downward hook of the beak tip (degrees)");
        v.number("leg_length_ratio", self.leg_length_ratio, 0.2..=2.5, "leg length over body length");
        v.number("foot_size_ratio", self.foot_size_ratio, 0.05..=0.6, "toe length over leg length");
        v.number("wing_length_ratio", self.wing_length_ratio, 0.5..=4.0, "wing span (one wing) over body length");
        v.number("tail_ratio", self.tail_ratio, 0.1..=1.5, "tail feather length over body length");
        v.number("variation", self.variation, 0.0..=0.5, VARIATION);
    }
}

impl Params for Fish {
    fn visit(&self, v: &mut dyn Visitor) {
        v.number("body_length", self.body_length, 0.05..=3.0, "body length without the tail fin (m)");
        v.number("depth_ratio", self.depth_ratio, 0.08..=0.6, "body depth over length");
        v.number("dorsal_fin_ratio", self.dorsal_fin_ratio, 0.0..=0.5, "dorsal fin height over body length (0: none)");
        v.number("pelvic_fin_ratio", self.pelvic_fin_ratio, 0.0..=0.3, "pelvic fin length over body length (0: none)");
        v.number(
            "pectoral_fin_ratio",
            self.pectoral_fin_ratio,
            0.0..=0.4,
            "pectoral fin length over body length (0: none)",
        );
        v.number("hind_fin_ratio", self.hind_fin_ratio, 0.0..=0.3, "anal (hind) fin height over body length (0: none)");
        v.number("tail_fin_ratio", self.tail_fin_ratio, 0.05..=0.6, "tail fin span over body length");
        v.number("variation", self.variation, 0.0..=0.5, VARIATION);
    }
}

impl Params for Beetle {
    fn visit(&self, v: &mut dyn Visitor) {
        v.number("body_length", self.body_length, 0.005..=0.15, "body length (m)");
        v.integer("leg_pairs_min", self.leg_pairs_min, 2..=5, "fewest leg pairs drawn");
        v.integer("leg_pairs_max", self.leg_pairs_max, 2..=5, "most leg pairs drawn");
        v.rule("leg_pairs_min", self.leg_pairs_min <= self.leg_pairs_max, "leg_pairs_min <= leg_pairs_max");
        v.number("leg_splay", self.leg_splay, 0.0..=40.0, "spread of the legs fore and aft (degrees)");
        v.number("leg_length_ratio", self.leg_length_ratio, 0.3..=2.0, "leg length over body length");
        v.number("mandible_chance", self.mandible_chance, 0.0..=1.0, "chance of mandibles (include mandibles)");
        v.number("mandible_ratio", self.mandible_ratio, 0.05..=0.6, "mandible length over body length");
        v.number("variation", self.variation, 0.0..=0.5, VARIATION);
    }
}

impl Params for TemplateParams {
    fn visit(&self, v: &mut dyn Visitor) {
        match self {
            TemplateParams::Carnivore(p) | TemplateParams::Herbivore(p) => p.visit(v),
            TemplateParams::Bird(p) => p.visit(v),
            TemplateParams::Fish(p) => p.visit(v),
            TemplateParams::Beetle(p) => p.visit(v),
        }
    }
}

impl TemplateParams {
    pub fn template(&self) -> Template {
        match self {
            TemplateParams::Carnivore(_) => Template::Carnivore,
            TemplateParams::Herbivore(_) => Template::Herbivore,
            TemplateParams::Bird(_) => Template::Bird,
            TemplateParams::Fish(_) => Template::Fish,
            TemplateParams::Beetle(_) => Template::Beetle,
        }
    }

    /// The template's defaults with a preset's `shape` fields set over them; an unknown or
    /// mistyped field is an error naming it.
    pub fn with_overrides(template: Template, shape: &toml::Table) -> Result<TemplateParams, String> {
        let wrapped = toml::Table::from_iter([(template.name().to_owned(), toml::Value::Table(shape.clone()))]);
        strata_core::preset::overridden(&TemplateParams::defaults(template), &wrapped)
            .map_err(|e| e.strip_prefix(&format!("{}.", template.name())).map_or(e.clone(), str::to_owned))
    }

    /// The template's defaults: a big cat, a deer, a songbird-sized bird, a perch, a beetle.
    pub fn defaults(template: Template) -> TemplateParams {
        match template {
            Template::Carnivore => TemplateParams::Carnivore(Quadruped {
                body_length: 1.6,
                head_ratio: 0.22,
                jaw_ratio: 0.65,
                neck_ratio: 0.2,
                neck_start: 0.93,
                leg_ratio: 0.45,
                shoulder_dist: 0.8,
                shoulder_splay: 4.0,
                ear_ratio: 0.25,
                tail_ratio: 0.6,
                horn_chance: 0.0,
                horn_ratio: 1.0,
                hooves: false,
                variation: 0.12,
            }),
            Template::Herbivore => TemplateParams::Herbivore(Quadruped {
                body_length: 1.4,
                head_ratio: 0.22,
                jaw_ratio: 0.6,
                neck_ratio: 0.42,
                neck_start: 0.92,
                leg_ratio: 0.68,
                shoulder_dist: 0.82,
                shoulder_splay: 2.0,
                ear_ratio: 0.45,
                tail_ratio: 0.12,
                horn_chance: 0.6,
                horn_ratio: 1.3,
                hooves: true,
                variation: 0.12,
            }),
            Template::Bird => TemplateParams::Bird(Bird {
                body_length: 0.18,
                head_ratio: 0.32,
                beak_ratio: 0.6,
                beak_hook: 10.0,
                leg_length_ratio: 0.5,
                foot_size_ratio: 0.3,
                wing_length_ratio: 1.2,
                tail_ratio: 0.55,
                variation: 0.12,
            }),
            Template::Fish => TemplateParams::Fish(Fish {
                body_length: 0.36,
                depth_ratio: 0.28,
                dorsal_fin_ratio: 0.14,
                pelvic_fin_ratio: 0.08,
                pectoral_fin_ratio: 0.12,
                hind_fin_ratio: 0.08,
                tail_fin_ratio: 0.22,
                variation: 0.12,
            }),
            Template::Beetle => TemplateParams::Beetle(Beetle {
                body_length: 0.035,
                leg_pairs_min: 3,
                leg_pairs_max: 3,
                leg_splay: 40.0,
                leg_length_ratio: 1.0,
                mandible_chance: 0.5,
                mandible_ratio: 0.2,
                variation: 0.15,
            }),
        }
    }
}

fn at(u: f64, v: f64, r: f64, roll: f64, pitch: f64, yaw: f64) -> Attachment {
    Attachment { u, v, r, rotation: [roll, pitch, yaw] }
}

/// Draws around means: every value `x` becomes `x * (1 + variation * g)`, g in -1..1.
struct Draw {
    rng: Rng,
    variation: f64,
}

impl Draw {
    fn f(&mut self, x: f64) -> f64 {
        x * (1.0 + self.variation * self.rng.random_range(-1.0..1.0))
    }
    /// An offset (an angle, a place) that may cross zero: `x + spread * g`.
    fn off(&mut self, x: f64, spread: f64) -> f64 {
        x + spread * self.variation / 0.12 * self.rng.random_range(-1.0..1.0)
    }
    fn chance(&mut self, p: f64) -> bool {
        self.rng.random::<f64>() < p
    }
}

/// A left and right copy of a part: the right one mirrored across the creature's midplane
/// (v -> 1 - v, roll and yaw negated). Draws happen once, so both sides match.
fn pair(
    name: &str,
    kind: PartKind,
    params: &[(&str, f64)],
    a: Attachment,
    children: impl Fn(&str) -> Vec<PartNode>,
) -> Vec<PartNode> {
    let left = PartNode::new(&format!("{name}_left"), kind, params, a).with(children("left"));
    let mirrored =
        Attachment { v: (1.0 - a.v).rem_euclid(1.0), rotation: [-a.rotation[0], a.rotation[1], -a.rotation[2]], ..a };
    let mut right = PartNode::new(&format!("{name}_right"), kind, params, mirrored).with(children("right"));
    if let Some(splay) = right.params.get_mut("splay") {
        *splay = -*splay;
    }
    vec![left, right]
}

impl Genome {
    /// A genome drawn from a template's distribution. The parameters must be this
    /// template's (else an error naming both).
    pub fn sample(template: Template, params: &TemplateParams, seed: Seed) -> Result<Genome, String> {
        if params.template() != template {
            return Err(format!("{} parameters given for a {} genome", params.template(), template));
        }
        let variation = match params {
            TemplateParams::Carnivore(p) | TemplateParams::Herbivore(p) => p.variation,
            TemplateParams::Bird(p) => p.variation,
            TemplateParams::Fish(p) => p.variation,
            TemplateParams::Beetle(p) => p.variation,
        };
        let mut d = Draw {
            rng: seed.child("creature").child(&template.to_string()).rng(),
            variation: variation.clamp(0.0, 0.5),
        };
        let root = match params {
            TemplateParams::Carnivore(p) | TemplateParams::Herbivore(p) => quadruped(p, &mut d),
            TemplateParams::Bird(p) => bird(p, &mut d),
            TemplateParams::Fish(p) => fish(p, &mut d),
            TemplateParams::Beetle(p) => beetle(p, &mut d),
        };
        Ok(Genome { template, root })
    }
}

fn quadruped(p: &Quadruped, d: &mut Draw) -> PartNode {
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
        ],
        at(0.5, 0.0, 0.0, 0.0, 0.0, 0.0),
    );
    let head_l = d.f(p.head_ratio) * l;
    let head_r = head_l * if cat { 0.4 } else { 0.27 };
    let neck_l = d.f(p.neck_ratio) * l;
    let neck_pitch = if cat { -d.off(30.0, 6.0) } else { -d.off(55.0, 8.0) };
    let eye_r = head_r * if cat { 0.16 } else { 0.17 };
    let ear_l = d.f(p.ear_ratio) * head_l;
    let mut head_children = vec![PartNode::new(
        "jaw",
        Jaw,
        &[
            ("length", p.jaw_ratio * head_l),
            ("start_radius", head_r * 0.5),
            ("end_radius", head_r * 0.28),
            ("aspect", 0.45),
            ("open", 4.0),
        ],
        at(0.25, 0.5, 0.55, 0.0, 4.0, 0.0),
    )];
    head_children.extend(pair("eye", Eye, &[("radius", eye_r)], at(0.52, 0.16, 0.82, 0.0, 0.0, 55.0), |_| vec![]));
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

fn bird(p: &Bird, d: &mut Draw) -> PartNode {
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
    head_children.extend(pair(
        "eye",
        Eye,
        &[("radius", head_r * 0.22)],
        at(0.45, 0.2, 0.8, 0.0, 0.0, 70.0),
        |_| vec![],
    ));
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

fn fish(p: &Fish, d: &mut Draw) -> PartNode {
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

fn beetle(p: &Beetle, d: &mut Draw) -> PartNode {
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
