//! The templates (carnivore, herbivore, bird, fish, beetle, crab, lobster, lizard, snake,
//! frog, dragonfly): each one's genome parameters (after Table 8's genome rows) and the
//! distribution a genome is drawn from, one module per family of templates; the face every
//! vertebrate shares (eyes with lids, teeth, tongue) is `face`.

mod bird;
mod crustacean;
mod face;
mod fish;
mod frog;
mod insect;
mod mammal;
mod reptile;

pub use bird::Bird;
pub use crustacean::{Crab, Lobster};
pub use fish::Fish;
pub use frog::Frog;
pub use insect::{Beetle, Dragonfly};
pub use mammal::Quadruped;
pub use reptile::{Lizard, Snake};

use rand::RngExt;
use serde::{Deserialize, Serialize};
use strata_core::preset::{Params, Visitor};
use strata_core::{Rng, Seed};

use crate::Template;
use crate::genome::{Attachment, Genome, PartNode};
use crate::parts::PartKind;

/// The genome parameters of one template; sizes in metres, ratios of the body length.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum TemplateParams {
    Carnivore(Quadruped),
    Herbivore(Quadruped),
    Bird(Bird),
    Fish(Fish),
    Beetle(Beetle),
    Crab(Crab),
    Lobster(Lobster),
    Lizard(Lizard),
    Snake(Snake),
    Frog(Frog),
    Dragonfly(Dragonfly),
}

/// Every template's parameters by variant: `$f` applied to the inner struct.
macro_rules! each {
    ($params:expr, $p:ident => $e:expr) => {
        match $params {
            TemplateParams::Carnivore($p) | TemplateParams::Herbivore($p) => $e,
            TemplateParams::Bird($p) => $e,
            TemplateParams::Fish($p) => $e,
            TemplateParams::Beetle($p) => $e,
            TemplateParams::Crab($p) => $e,
            TemplateParams::Lobster($p) => $e,
            TemplateParams::Lizard($p) => $e,
            TemplateParams::Snake($p) => $e,
            TemplateParams::Frog($p) => $e,
            TemplateParams::Dragonfly($p) => $e,
        }
    };
}

pub(super) const VARIATION: &str = "spread of every drawn part parameter around its mean (relative)";

impl Params for TemplateParams {
    fn visit(&self, v: &mut dyn Visitor) {
        each!(self, p => p.visit(v))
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
            TemplateParams::Crab(_) => Template::Crab,
            TemplateParams::Lobster(_) => Template::Lobster,
            TemplateParams::Lizard(_) => Template::Lizard,
            TemplateParams::Snake(_) => Template::Snake,
            TemplateParams::Frog(_) => Template::Frog,
            TemplateParams::Dragonfly(_) => Template::Dragonfly,
        }
    }

    /// The template's defaults with a preset's `shape` fields set over them; an unknown or
    /// mistyped field is an error naming it.
    pub fn with_overrides(template: Template, shape: &toml::Table) -> Result<TemplateParams, String> {
        let wrapped = toml::Table::from_iter([(template.name().to_owned(), toml::Value::Table(shape.clone()))]);
        strata_core::preset::overridden(&TemplateParams::defaults(template), &wrapped)
            .map_err(|e| e.strip_prefix(&format!("{}.", template.name())).map_or(e.clone(), str::to_owned))
    }

    /// The template's defaults: a big cat, a deer, a songbird-sized bird, a perch, a beetle,
    /// an edible crab, a European lobster, a green lizard, a rattlesnake, a common frog, an
    /// emperor dragonfly.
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
            Template::Crab => TemplateParams::Crab(Crab::defaults()),
            Template::Lobster => TemplateParams::Lobster(Lobster::defaults()),
            Template::Lizard => TemplateParams::Lizard(Lizard::defaults()),
            Template::Snake => TemplateParams::Snake(Snake::defaults()),
            Template::Frog => TemplateParams::Frog(Frog::defaults()),
            Template::Dragonfly => TemplateParams::Dragonfly(Dragonfly::defaults()),
        }
    }
}

pub(super) fn at(u: f64, v: f64, r: f64, roll: f64, pitch: f64, yaw: f64) -> Attachment {
    Attachment { u, v, r, rotation: [roll, pitch, yaw] }
}

/// Draws around means: every value `x` becomes `x * (1 + variation * g)`, g in -1..1.
pub(super) struct Draw {
    pub(super) rng: Rng,
    variation: f64,
}

impl Draw {
    pub(super) fn f(&mut self, x: f64) -> f64 {
        x * (1.0 + self.variation * self.rng.random_range(-1.0..1.0))
    }
    /// An offset (an angle, a place) that may cross zero: `x + spread * g`.
    pub(super) fn off(&mut self, x: f64, spread: f64) -> f64 {
        x + spread * self.variation / 0.12 * self.rng.random_range(-1.0..1.0)
    }
    pub(super) fn chance(&mut self, p: f64) -> bool {
        self.rng.random::<f64>() < p
    }
}

/// A left and right copy of a part: the right one mirrored across the creature's midplane
/// (v -> 1 - v, roll and yaw negated). Draws happen once, so both sides match.
pub(super) fn pair(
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
        let variation = each!(params, p => p.variation);
        let mut d = Draw {
            rng: seed.child("creature").child(&template.to_string()).rng(),
            variation: variation.clamp(0.0, 0.5),
        };
        let root = match params {
            TemplateParams::Carnivore(p) | TemplateParams::Herbivore(p) => mammal::quadruped(p, &mut d),
            TemplateParams::Bird(p) => bird::bird(p, &mut d),
            TemplateParams::Fish(p) => fish::fish(p, &mut d),
            TemplateParams::Beetle(p) => insect::beetle(p, &mut d),
            TemplateParams::Crab(p) => crustacean::crab(p, &mut d),
            TemplateParams::Lobster(p) => crustacean::lobster(p, &mut d),
            TemplateParams::Lizard(p) => reptile::lizard(p, &mut d),
            TemplateParams::Snake(p) => reptile::snake(p, &mut d),
            TemplateParams::Frog(p) => frog::frog(p, &mut d),
            TemplateParams::Dragonfly(p) => insect::dragonfly(p, &mut d),
        };
        Ok(Genome { template, root })
    }
}
