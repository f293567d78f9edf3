//! The `[creatures]` preset section: groups of creatures by name, each of one template.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use strata_core::preset::{Params, Visitor, name_rule};
use strata_creatures::{Gait, Template, TemplateParams};

use crate::boids::BoidsParams;

/// Where a template's creatures live, and so how they are placed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Habitat {
    /// Open ground clear of trees and boulders (carnivores, herbivores).
    Ground,
    /// The sky above the ground (birds).
    Sky,
    /// Under water, between the floor and the surface (fish).
    Water,
    /// On the ground close to the camera (beetles).
    NearCamera,
    /// Dry ground just above the water's edge (crabs on coasts, frogs by rivers).
    Shore,
    /// On the floor under water (lobsters).
    Seabed,
    /// Low in the air over open water (dragonflies).
    OverWater,
}

impl Habitat {
    pub fn of(template: Template) -> Habitat {
        match template {
            Template::Carnivore | Template::Herbivore | Template::Lizard | Template::Snake => Habitat::Ground,
            Template::Bird => Habitat::Sky,
            Template::Fish => Habitat::Water,
            Template::Beetle => Habitat::NearCamera,
            Template::Crab | Template::Frog => Habitat::Shore,
            Template::Lobster => Habitat::Seabed,
            Template::Dragonfly => Habitat::OverWater,
        }
    }
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CreaturesParams {
    /// One entry per group, by name.
    #[serde(default)]
    pub groups: BTreeMap<String, CreatureGroup>,
}

/// One group of creatures of one template (`[creatures.groups.<name>]`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields, try_from = "RawGroup")]
#[params(rules = Self::rules, no_default)]
pub struct CreatureGroup {
    #[param(skip)]
    pub template: Template,
    /// creatures in the group
    ///
    /// How many to place (fewer when the habitat has no room for them).
    #[param(range = 0..=64)]
    pub count: i64,
    #[param(skip)]
    pub gait: Gait,
    /// nearest to the first frame's camera, m
    #[param(range = 0.2..=1000.0, unit = "m")]
    pub min_distance: f64,
    /// farthest from the first frame's camera, m
    #[param(range = 0.2..=1000.0, unit = "m")]
    pub max_distance: f64,
    /// room from trees, boulders and other obstacles, m
    ///
    /// Room kept from trees, boulders and other obstacles, m (beyond the creature's own size).
    #[param(range = 0.0..=50.0, unit = "m")]
    pub clearance: f64,
    /// room between creatures, m
    ///
    /// Room kept between creatures, m (beyond their sizes).
    #[param(range = 0.0..=50.0, unit = "m")]
    pub spacing: f64,
    /// steepest ground walked on
    ///
    /// Steepest ground a walker stands or walks on.
    #[param(range = 0.0..=60.0, unit = "deg")]
    pub max_slope_deg: f64,
    /// flying: lowest height above the ground, m
    #[param(range = 0.5..=500.0, unit = "m")]
    pub altitude_min: f64,
    /// flying: highest height above the ground, m
    #[param(range = 0.5..=500.0, unit = "m")]
    pub altitude_max: f64,
    /// swimming: water kept above and below, m
    #[param(range = 0.0..=20.0, unit = "m")]
    pub depth_margin: f64,
    /// m/s (default: the gait's for the creature's length)
    ///
    /// Speed along the ground or through water or air, m/s; by default the gait's for the
    /// creature's length.
    #[param(range = 0.0..=40.0, unit = "m/s")]
    pub speed: Option<f64>,
    /// hair curves on mammals
    #[param]
    pub fur: bool,
    /// hairs on one creature at most
    #[param(range = 0..=500_000)]
    pub fur_hairs: i64,
    /// The template's genome parameters: its defaults with the preset's `shape` over them.
    #[param(section, unclamped)]
    pub shape: TemplateParams,
    /// A template to cross each genome with (one that `template` crosses with), at its defaults.
    #[param(skip)]
    pub hybrid: Option<Template>,
    /// hybrid: the share of the other template (0: none, 1: all but the template's name)
    #[param(range = 0.0..=1.0, when = self.hybrid.is_some())]
    pub hybrid_blend: f64,
    /// Whether and how the group moves as one.
    #[param(section)]
    pub boids: BoidsParams,
}

/// A group as written: defaults filled in, the template and gait by name, `shape` as the
/// fields to change.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawGroup {
    template: String,
    count: i64,
    #[serde(default)]
    gait: Option<String>,
    #[serde(default = "default_min_distance")]
    min_distance: f64,
    #[serde(default = "default_max_distance")]
    max_distance: f64,
    #[serde(default = "one")]
    clearance: f64,
    #[serde(default = "one")]
    spacing: f64,
    #[serde(default = "default_slope")]
    max_slope_deg: f64,
    #[serde(default = "default_altitude_min")]
    altitude_min: f64,
    #[serde(default = "default_altitude_max")]
    altitude_max: f64,
    #[serde(default = "default_depth_margin")]
    depth_margin: f64,
    #[serde(default)]
    speed: Option<f64>,
    #[serde(default = "yes")]
    fur: bool,
    #[serde(default = "default_hairs")]
    fur_hairs: i64,
    #[serde(default)]
    shape: toml::Table,
    #[serde(default)]
    hybrid: Option<String>,
    #[serde(default = "half")]
    hybrid_blend: f64,
    #[serde(default)]
    boids: BoidsParams,
}

impl TryFrom<RawGroup> for CreatureGroup {
    type Error = String;
    fn try_from(r: RawGroup) -> Result<CreatureGroup, String> {
        let template: Template = r.template.parse()?;
        let gait = match &r.gait {
            Some(g) => g.parse()?,
            None => default_gait(template),
        };
        let shape = TemplateParams::with_overrides(template, &r.shape).map_err(|e| format!("shape.{e}"))?;
        let hybrid = r.hybrid.as_deref().map(|name| hybrid_of(template, name)).transpose()?;
        Ok(CreatureGroup {
            template,
            count: r.count,
            gait,
            min_distance: r.min_distance,
            max_distance: r.max_distance,
            clearance: r.clearance,
            spacing: r.spacing,
            max_slope_deg: r.max_slope_deg,
            altitude_min: r.altitude_min,
            altitude_max: r.altitude_max,
            depth_margin: r.depth_margin,
            speed: r.speed,
            fur: r.fur,
            fur_hairs: r.fur_hairs,
            shape,
            hybrid,
            hybrid_blend: r.hybrid_blend,
            boids: r.boids,
        })
    }
}

/// The template named `name`, which `template` must cross with.
fn hybrid_of(template: Template, name: &str) -> Result<Template, String> {
    let other: Template = name.parse().map_err(|e| format!("hybrid: {e}"))?;
    if !template.crosses_with().contains(&other) {
        let with: Vec<&str> = template.crosses_with().iter().map(|t| t.name()).collect();
        let with = if with.is_empty() { "none".to_owned() } else { with.join(", ") };
        return Err(format!(
            "hybrid: a {template} cannot be crossed with a {other} (a {template} crosses with: {with})"
        ));
    }
    Ok(other)
}

/// How a template moves unless the preset says otherwise.
pub fn default_gait(template: Template) -> Gait {
    match template {
        Template::Snake => Gait::Slither,
        Template::Frog => Gait::Hop,
        _ => match Habitat::of(template) {
            Habitat::Sky => Gait::Fly,
            Habitat::OverWater => Gait::Hover,
            Habitat::Water => Gait::Swim,
            Habitat::Ground | Habitat::NearCamera | Habitat::Shore | Habitat::Seabed => Gait::Walk,
        },
    }
}

fn one() -> f64 {
    1.0
}
fn half() -> f64 {
    0.5
}
fn yes() -> bool {
    true
}
fn default_min_distance() -> f64 {
    4.0
}
fn default_max_distance() -> f64 {
    30.0
}
fn default_slope() -> f64 {
    25.0
}
fn default_altitude_min() -> f64 {
    4.0
}
fn default_altitude_max() -> f64 {
    20.0
}
fn default_depth_margin() -> f64 {
    0.3
}
fn default_hairs() -> i64 {
    20_000
}

impl CreatureGroup {
    pub fn habitat(&self) -> Habitat {
        Habitat::of(self.template)
    }
}

impl Params for CreaturesParams {
    fn visit(&self, v: &mut dyn Visitor) {
        for (name, g) in &self.groups {
            name_rule(v, name);
            v.section(&format!("groups.{name}"), g);
        }
    }
}

impl CreatureGroup {
    fn rules(&self, v: &mut dyn Visitor) {
        v.rule("max_distance", self.min_distance <= self.max_distance, "min_distance <= max_distance");
        v.rule("altitude_max", self.altitude_min <= self.altitude_max, "altitude_min <= altitude_max");
    }
}
