//! What changed between two versions of a layer, spec by spec, with arrays summarised so that
//! the size of a diff follows the change and not the data.

use std::path::Path;

use pyo3::prelude::*;
use serde::{Deserialize, Serialize};

use crate::bridge;
use crate::env::{UsdError, with_module};

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LayerDiff {
    /// Layer metadata (`defaultPrim`, `upAxis`, time codes, sub-layers...).
    pub metadata: Vec<FieldChange>,
    pub added: Vec<PrimEntry>,
    pub removed: Vec<PrimEntry>,
    pub changed: Vec<PrimChange>,
}

impl LayerDiff {
    pub fn is_empty(&self) -> bool {
        self.metadata.is_empty() && self.added.is_empty() && self.removed.is_empty() && self.changed.is_empty()
    }
}

/// A prim spec added or removed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PrimEntry {
    pub path: String,
    #[serde(rename = "type")]
    pub type_name: String,
    /// The generator that made it (nearest StrataGeneratorAPI ancestor), "" if none.
    pub generator: String,
    /// For an added prim, the properties it authors (as `Added` changes).
    #[serde(default)]
    pub fields: Vec<FieldChange>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PrimChange {
    pub path: String,
    pub generator: String,
    pub fields: Vec<FieldChange>,
}

/// One field of a spec: a property's value (`points`), its time samples
/// (`points.timeSamples`), targets (`rel.targets`), metadata (`points [interpolation]`) or
/// the prim's own metadata (`[kind]`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FieldChange {
    pub name: String,
    #[serde(flatten)]
    pub change: Change,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Change {
    Added(String),
    Removed(String),
    Value { old: String, new: String },
    Array(ArrayChange),
    Samples(SamplesChange),
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ArrayChange {
    #[serde(rename = "type")]
    pub type_name: String,
    pub old_len: usize,
    pub new_len: usize,
    /// Elements changed among those both versions have.
    pub changed: usize,
    /// The largest absolute change of a component, for numeric arrays of equal shape.
    #[serde(default)]
    pub largest: Option<f64>,
    /// The first few changed elements: (index, old, new).
    pub first: Vec<(usize, String, String)>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SamplesChange {
    /// Time samples of the new version.
    pub times: usize,
    /// The first few times added, removed and changed.
    pub added: Vec<f64>,
    pub removed: Vec<f64>,
    pub changed: Vec<f64>,
    pub changed_count: usize,
    /// The value change at the first changed time.
    #[serde(default)]
    pub first: Option<Box<Change>>,
}

/// The spec-by-spec diff of two versions of one layer; `None` for a side where the layer does
/// not exist. Floats within `tolerance` of each other count as equal.
pub fn diff_layers(a: Option<&Path>, b: Option<&Path>, tolerance: f64) -> Result<LayerDiff, UsdError> {
    let arg = |p: Option<&Path>| p.map(|p| p.display().to_string());
    let json: String = with_module(|_, m| Ok(bridge::DIFF_LAYERS.call(m, (arg(a), arg(b), tolerance))?.extract()?))?;
    serde_json::from_str(&json).map_err(|e| UsdError::Python(format!("diff_layers returned unreadable JSON: {e}")))
}

/// The composed values of `properties` (`/prim.name`) in the stages at `a` and `b`, where they
/// differ: what an override changes as a renderer sees it, element by element.
pub fn diff_composed(a: &Path, b: &Path, properties: &[String], tolerance: f64) -> Result<Vec<FieldChange>, UsdError> {
    let json: String = with_module(|_, m| {
        let args = (a.display().to_string(), b.display().to_string(), properties.to_vec(), tolerance);
        Ok(bridge::DIFF_COMPOSED.call(m, args)?.extract()?)
    })?;
    serde_json::from_str(&json).map_err(|e| UsdError::Python(format!("diff_composed returned unreadable JSON: {e}")))
}
