//! Procedural creatures as plain Rust data (no USD, no files): genomes of parts attached on
//! their parents' surfaces, built into a Catmull-Clark control cage with a UsdSkel-shaped
//! skeleton, smooth skin weights, feet and rigid feathers, and animated by gaits.
//!
//! Creature space is UsdSkel's skeleton space: metres, +Z up, facing +X, its left +Y, the
//! origin on the ground under the body's centre.

pub mod animate;
pub mod build;
pub mod cage;
pub mod genome;
pub mod parts;
pub mod skeleton;
pub mod templates;

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

pub use animate::{Animation, Gait, animate};
pub use build::{Creature, Feather, Foot, PartLabel, Side};
pub use cage::ControlMesh;
pub use genome::{Attachment, Genome, PartNode};
pub use parts::PartKind;
pub use skeleton::{Joint, Pose, Skeleton};
pub use templates::TemplateParams;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Template {
    Carnivore,
    Herbivore,
    Bird,
    Fish,
    Beetle,
    Crab,
    Lobster,
    Lizard,
    Snake,
    Frog,
    Dragonfly,
}

impl Template {
    pub const ALL: [Template; 11] = [
        Template::Carnivore,
        Template::Herbivore,
        Template::Bird,
        Template::Fish,
        Template::Beetle,
        Template::Crab,
        Template::Lobster,
        Template::Lizard,
        Template::Snake,
        Template::Frog,
        Template::Dragonfly,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Template::Carnivore => "carnivore",
            Template::Herbivore => "herbivore",
            Template::Bird => "bird",
            Template::Fish => "fish",
            Template::Beetle => "beetle",
            Template::Crab => "crab",
            Template::Lobster => "lobster",
            Template::Lizard => "lizard",
            Template::Snake => "snake",
            Template::Frog => "frog",
            Template::Dragonfly => "dragonfly",
        }
    }
}

impl Template {
    /// The templates a genome of this one may be crossed with (a hybrid, as the paper's
    /// Figure 8 blends a carnivore into a herbivore): those built on the same body plan, whose
    /// parts of one name are of one kind.
    pub fn crosses_with(self) -> &'static [Template] {
        use Template::*;
        match self {
            Carnivore => &[Herbivore],
            Herbivore => &[Carnivore],
            Crab => &[Lobster],
            Lobster => &[Crab],
            // A snake's serpent body is another part kind than a lizard's.
            Bird | Fish | Beetle | Lizard | Snake | Frog | Dragonfly => &[],
        }
    }
}

impl fmt::Display for Template {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Template {
    type Err = String;
    fn from_str(s: &str) -> Result<Template, String> {
        Template::ALL.into_iter().find(|t| t.name() == s).ok_or_else(|| {
            let names: Vec<&str> = Template::ALL.iter().map(|t| t.name()).collect();
            format!("unknown creature template {s:?} (known: {})", names.join(", "))
        })
    }
}
