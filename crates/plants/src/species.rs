//! A named generator with its typed parameters: what the scatter stage, `strata params` and
//! `strata asset` see of every plant generator, whichever crate builds its geometry.

use serde::Serialize;
use serde::de::DeserializeOwned;
use strata_core::Seed;
use strata_core::preset::Params;

use crate::{Detail, Plant};

/// A plant generator as the rest of Strata sees it: a name, a ground-truth class, its
/// parameters (for listing, provenance and preset overrides), and the geometry.
pub trait PlantGenerator: Send + Sync {
    /// Generator name: prim and asset file names (`/World/Scatter/<name>`, `assets/<name>_<i>.usdc`).
    fn name(&self) -> &'static str;
    /// Semantic class for ground truth: `tree`, `bush`, `grass`, `flower`, `fern`, ...
    fn class(&self) -> &'static str;
    fn description(&self) -> &'static str;
    /// The parameter values this generator builds with.
    fn params(&self) -> &dyn Params;
    /// The same generator with some parameters replaced (a TOML table of the fields to
    /// change); an unknown field or a wrong type is an error naming the field. Ranges are
    /// checked where presets are, through [`PlantGenerator::params`].
    fn with_overrides(&self, overrides: &toml::Table) -> Result<Box<dyn PlantGenerator>, String>;
    fn generate(&self, seed: Seed, detail: Detail) -> Plant;
}

/// A generator from a parameter struct and a geometry function: the one implementation of
/// [`PlantGenerator`], shared by every species of every plant crate.
pub struct Species<P> {
    pub name: &'static str,
    pub class: &'static str,
    pub description: &'static str,
    pub params: P,
    pub build: fn(&P, Seed, Detail) -> Plant,
}

impl<P> PlantGenerator for Species<P>
where
    P: Params + Serialize + DeserializeOwned + Clone + Send + Sync + 'static,
{
    fn name(&self) -> &'static str {
        self.name
    }

    fn class(&self) -> &'static str {
        self.class
    }

    fn description(&self) -> &'static str {
        self.description
    }

    fn params(&self) -> &dyn Params {
        &self.params
    }

    fn with_overrides(&self, overrides: &toml::Table) -> Result<Box<dyn PlantGenerator>, String> {
        let params: P = strata_core::preset::overridden(&self.params, overrides)?;
        Ok(Box::new(Species { params, ..*self }))
    }

    fn generate(&self, seed: Seed, detail: Detail) -> Plant {
        (self.build)(&self.params, seed, detail)
    }
}
