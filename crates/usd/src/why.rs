//! Where a value comes from: every layer's opinion on a prim, a property or one instance of a
//! PointInstancer, and the generator that made it.

use std::path::Path;

use pyo3::prelude::*;
use serde::{Deserialize, Serialize};

use crate::bridge;
use crate::env::{UsdError, with_module};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Why {
    pub prim: String,
    #[serde(rename = "type")]
    pub type_name: String,
    /// The prim's specs, strongest first.
    pub specs: Vec<PrimOpinion>,
    #[serde(default)]
    pub property: Option<PropertyOpinions>,
    #[serde(default)]
    pub instance: Option<InstanceWhy>,
    /// The nearest StrataGeneratorAPI at or above the prim.
    #[serde(default)]
    pub generator: Option<GeneratorInfo>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PrimOpinion {
    /// The layer, relative to the scene folder where it lies inside it.
    pub layer: String,
    /// The spec's path in that layer (another one inside a referenced asset).
    pub path: String,
    /// `Def`, `Over` or `Class`.
    pub specifier: String,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PropertyOpinions {
    pub name: String,
    pub composed: String,
    /// Strongest first.
    pub opinions: Vec<Opinion>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Opinion {
    pub layer: String,
    pub path: String,
    /// The default value, if the layer authors one.
    #[serde(default)]
    pub value: Option<String>,
    /// How many time samples the layer authors, and the value at the first.
    #[serde(default)]
    pub samples: Option<usize>,
    #[serde(default)]
    pub value_at_first_sample: Option<String>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct InstanceWhy {
    pub id: i64,
    /// Its position in the instancer's arrays.
    pub index: usize,
    pub prototype: String,
    /// positions, orientations, scales, protoIndices: each layer's value for this instance.
    pub properties: Vec<PropertyOpinions>,
    #[serde(default)]
    pub prototype_generator: Option<GeneratorInfo>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GeneratorInfo {
    /// The prim that carries StrataGeneratorAPI.
    pub prim: String,
    pub name: String,
    #[serde(default)]
    pub version: Option<i64>,
    #[serde(default)]
    pub seed: Option<u64>,
    /// The preset section its parameters came from ("" when none did).
    pub preset: String,
    /// (dotted parameter path, value).
    pub params: Vec<(String, String)>,
}

/// Where `prim` (and its `property`, or its instance with id `instance`) gets its value in the
/// stage at `root`.
pub fn why(root: &Path, prim: &str, property: Option<&str>, instance: Option<i64>) -> Result<Why, UsdError> {
    let json: String = with_module(|_, m| {
        Ok(bridge::WHY.call(m, (root.display().to_string(), prim, property, instance))?.extract()?)
    })?;
    serde_json::from_str(&json).map_err(|e| UsdError::Python(format!("why returned unreadable JSON: {e}")))
}
