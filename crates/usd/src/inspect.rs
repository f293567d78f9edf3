//! Looking at layers as a pipeline engineer does: validation, text dumps and diffs.

use std::path::Path;

use pyo3::prelude::*;

use crate::bridge;
use crate::env::{UsdError, with_module};

/// One UsdValidation result.
#[derive(Clone, Debug, PartialEq, FromPyObject)]
pub struct Finding {
    /// `Error`, `Warn` or `Info`.
    pub severity: String,
    pub message: String,
}

impl Finding {
    pub fn is_error(&self) -> bool {
        self.severity == "Error"
    }
}

/// Runs every registered UsdValidation validator over the composed stage at `path`.
pub fn validate(path: &Path) -> Result<Vec<Finding>, UsdError> {
    readable(path)?;
    with_module(|_, m| Ok(bridge::VALIDATE.call(m, (path.display().to_string(),))?.extract()?))
}

/// A StrataMaterialAPI prim as the composed stage has it: its path, family and parameter
/// values (one float for a number, three for a colour).
#[derive(Clone, Debug, PartialEq)]
pub struct MaterialSpec {
    pub path: String,
    pub family: String,
    pub params: Vec<(String, Vec<f64>)>,
}

/// Every StrataMaterialAPI prim of the composed stage at `path`.
pub fn material_specs(path: &Path) -> Result<Vec<MaterialSpec>, UsdError> {
    readable(path)?;
    with_module(|_, m| {
        let records: Vec<MaterialSpecRecord> =
            bridge::MATERIAL_SPECS.call(m, (path.display().to_string(),))?.extract()?;
        Ok(records
            .into_iter()
            .map(|r| MaterialSpec {
                path: r.path,
                family: r.family,
                params: r.params.into_iter().map(|p| (p.name, p.values)).collect(),
            })
            .collect())
    })
}

/// The text form of any layer, `.usda` or `.usdc`, as `usdcat` prints it.
pub fn cat(path: &Path) -> Result<String, UsdError> {
    readable(path)?;
    with_module(|_, m| Ok(bridge::CAT.call(m, (path.display().to_string(),))?.extract()?))
}

/// A unified diff of two texts (empty when they are equal).
pub fn diff_text(label_a: &str, a: &str, label_b: &str, b: &str) -> Result<String, UsdError> {
    if a == b {
        return Ok(String::new());
    }
    with_module(|_, m| Ok(bridge::DIFF_TEXT.call(m, (label_a, a, label_b, b))?.extract()?))
}

fn readable(path: &Path) -> Result<(), UsdError> {
    std::fs::File::open(path).map(|_| ()).map_err(|e| UsdError::io(path, e))
}

/// Opens every layer the stack at `root` composes (sub-layers, references, payloads) and then
/// the stage. A layer that is missing or does not parse is an error of one line naming it;
/// the result is the opinions that have no effect (an `over` of a prim no layer defines, a
/// property no other layer and no schema has), one line each.
pub fn check_stack(root: &Path) -> Result<Vec<String>, UsdError> {
    with_module(|_, m| {
        let checked = bridge::CHECK_STACK.call(m, (root.display().to_string(), None::<Vec<String>>))?;
        Ok(checked.getattr("warnings")?.extract()?)
    })
}

/// Checks the given layer files and everything they compose, as the bottom of a stack that
/// is still to be written (the user's overrides before the stages run).
pub fn check_layers(layers: &[std::path::PathBuf]) -> Result<(), UsdError> {
    let paths: Vec<String> = layers.iter().map(|p| p.display().to_string()).collect();
    with_module(|_, m| {
        bridge::CHECK_STACK.call(m, (None::<String>, paths))?;
        Ok(())
    })
}

/// USD's own diagnostics since the last call, as (kind, full text): they are captured rather
/// than printed, so that the terminal shows Strata's one-line messages only. With `last`, the
/// capture ends (call it once, as the process finishes with USD).
pub fn take_diagnostics(last: bool) -> Vec<(String, String)> {
    if !crate::env::started() {
        return Vec::new();
    }
    with_module(|_, m| {
        let records: Vec<DiagnosticRecord> = bridge::TAKE_DIAGNOSTICS.call(m, (last,))?.extract()?;
        Ok(records.into_iter().map(|d| (d.kind, d.text)).collect())
    })
    .unwrap_or_default()
}

// The records `strata_usd.inspect` returns, read by field name.

#[derive(FromPyObject)]
struct MaterialSpecRecord {
    path: String,
    family: String,
    params: Vec<MaterialParamRecord>,
}

#[derive(FromPyObject)]
struct MaterialParamRecord {
    name: String,
    values: Vec<f64>,
}

#[derive(FromPyObject)]
struct DiagnosticRecord {
    kind: String,
    text: String,
}
