//! Part templates: each kind's named parameters (after Table 8 of the Infinigen supplement)
//! and its shape in the part's own frame (+X along the part, +Z its up, +Y its left).
//!
//! A tube is Infinigen's factored representation: a centre line as polar segments and one
//! polar profile of [`RING`] radii per ring, scaled; a sheet (a fin) is an open grid.

use glam::Vec3;
use serde::{Deserialize, Serialize};
use strata_core::preset::{Params, Visitor};

use crate::cage::RING;

mod bodies;
mod limbs;
mod mouth;
mod profile;
mod shape;
mod specs;

pub use shape::shape;

/// Every part template.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PartKind {
    BodyQuadruped,
    BodyBird,
    BodyFish,
    BodyBeetle,
    Head,
    Jaw,
    Eye,
    Nose,
    Ear,
    Horn,
    Beak,
    Neck,
    LegFront,
    LegBack,
    LegBird,
    LegInsect,
    Hoof,
    Claw,
    Tail,
    Wing,
    TailFan,
    Fin,
    Mandible,
    BodyCrustacean,
    BodySerpent,
    BodyFrog,
    Antenna,
    Eyelid,
    Teeth,
    Tongue,
    Membrane,
}

impl PartKind {
    pub const ALL: [PartKind; 31] = [
        PartKind::BodyQuadruped,
        PartKind::BodyBird,
        PartKind::BodyFish,
        PartKind::BodyBeetle,
        PartKind::Head,
        PartKind::Jaw,
        PartKind::Eye,
        PartKind::Nose,
        PartKind::Ear,
        PartKind::Horn,
        PartKind::Beak,
        PartKind::Neck,
        PartKind::LegFront,
        PartKind::LegBack,
        PartKind::LegBird,
        PartKind::LegInsect,
        PartKind::Hoof,
        PartKind::Claw,
        PartKind::Tail,
        PartKind::Wing,
        PartKind::TailFan,
        PartKind::Fin,
        PartKind::Mandible,
        PartKind::BodyCrustacean,
        PartKind::BodySerpent,
        PartKind::BodyFrog,
        PartKind::Antenna,
        PartKind::Eyelid,
        PartKind::Teeth,
        PartKind::Tongue,
        PartKind::Membrane,
    ];

    /// The kind's name as genomes write it (snake case).
    pub fn name(self) -> String {
        let debug = format!("{self:?}");
        let mut out = String::new();
        for (i, c) in debug.chars().enumerate() {
            if c.is_uppercase() && i > 0 {
                out.push('_');
            }
            out.push(c.to_ascii_lowercase());
        }
        out
    }
}

/// Every part kind's parameters at their defaults, one section per kind (for `strata params`).
pub struct PartCatalogue;

struct KindDefaults(PartKind);

impl Params for KindDefaults {
    fn visit(&self, v: &mut dyn Visitor) {
        for s in self.0.specs() {
            v.number(s.name, s.default, s.min..=s.max, "", s.doc);
        }
    }
}

impl Params for PartCatalogue {
    fn visit(&self, v: &mut dyn Visitor) {
        for kind in PartKind::ALL {
            v.section(&kind.name(), &KindDefaults(kind));
        }
    }
}

/// One named parameter of a part: default, allowed range and meaning.
pub struct Spec {
    pub name: &'static str,
    pub default: f64,
    pub min: f64,
    pub max: f64,
    pub doc: &'static str,
}

impl PartKind {
    /// Joint positions along the centre line (fractions of its length); none: the part is
    /// rigid and rides its parent's joint.
    pub fn joints(self) -> &'static [f32] {
        use PartKind::*;
        match self {
            BodyQuadruped => &[0.0, 0.35, 0.7],
            // More joints along a fish, for a smooth travelling wave.
            BodyFish => &[0.0, 0.2, 0.4, 0.6, 0.8],
            BodyBird | BodyBeetle => &[0.0, 0.5],
            Head | Jaw | Ear | Mandible => &[0.0],
            Neck => &[0.0, 0.5],
            Tail => &[0.0, 0.3, 0.6],
            // Legs: the last three joints are the IK chain (hip, knee, ankle); set in `shape`.
            LegFront | LegBack | LegBird | LegInsect => &[],
            Wing => &[0.0, 0.4, 0.75],
            TailFan => &[0.0],
            BodyCrustacean | BodyFrog => &[0.0, 0.5],
            // A joint every twelfth of a snake, for a smooth travelling wave.
            BodySerpent => &[0.0, 0.083, 0.167, 0.25, 0.333, 0.417, 0.5, 0.583, 0.667, 0.75, 0.833, 0.917],
            Antenna => &[0.0, 0.35, 0.7],
            Tongue => &[0.0, 0.5],
            // Sheets with a joint at their root: a lid blinks, a wing flaps about it.
            Eyelid | Membrane => &[0.0],
            Eye | Nose | Horn | Beak | Hoof | Claw | Fin | Teeth => &[],
        }
    }

    /// An open sheet rather than a closed tube.
    pub fn is_sheet(self) -> bool {
        matches!(self, PartKind::Fin | PartKind::Eyelid | PartKind::Membrane)
    }

    pub fn is_leg(self) -> bool {
        matches!(self, PartKind::LegFront | PartKind::LegBack | PartKind::LegBird | PartKind::LegInsect)
    }

    pub fn spec(self, name: &str) -> Option<&'static Spec> {
        self.specs().iter().find(|s| s.name == name)
    }
}

/// A part's value of one parameter, clamped into its range (missing: the default).
pub struct Values<'a> {
    pub kind: PartKind,
    pub map: &'a std::collections::BTreeMap<String, f64>,
    pub scale: f32,
}

impl Values<'_> {
    fn raw(&self, name: &str) -> f32 {
        let spec = self.kind.spec(name).unwrap_or_else(|| panic!("{:?} has no parameter {name}", self.kind));
        let value = self.map.get(name).copied().unwrap_or(spec.default);
        strata_core::preset::clamp_number(value, spec.min..=spec.max) as f32
    }
    /// A length (scaled with the part).
    pub fn m(&self, name: &str) -> f32 {
        self.raw(name) * self.scale
    }
    /// A ratio, angle or count (not scaled).
    pub fn x(&self, name: &str) -> f32 {
        self.raw(name)
    }
}

/// A part's geometry in its own frame.
pub enum Shape {
    Tube {
        centre: Vec<Vec3>,
        /// Per ring: RING radii at the ring angles (a polar profile).
        profiles: Vec<[f32; RING]>,
        /// Joint positions as fractions of the centre line's length.
        joints: Vec<f32>,
    },
    /// An open fin: rows from root to tip of points across the chord.
    Sheet { rows: Vec<Vec<Vec3>> },
}
