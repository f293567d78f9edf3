//! `[camera.exposure]`: how bright the frame is, written as `StrataExposureAPI` on the render
//! settings (schemas/schema.usda), where any stronger layer may override it.

use serde::{Deserialize, Serialize};
use strata_core::preset::{Choice, Params};
use strata_usd::tokens;
use strata_usd::{LayerWriter, UsdError, Value};

use crate::token;

/// How the render chooses the exposure (the schema's `strata:exposure:mode`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, Choice)]
#[serde(rename_all = "snake_case")]
pub enum ExposureMode {
    /// Meter the camera's view for `target_luma`; `strata generate` stores what it metered.
    #[default]
    Auto,
    /// `ev` stops, whatever the lights do.
    Fixed,
    /// A 0.18 grey card facing the sun renders at 0.18.
    Incident,
}

/// Blender's AgX looks, by the schema's tokens.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, Choice)]
#[serde(rename_all = "snake_case")]
pub enum Look {
    #[default]
    None,
    Punchy,
    VeryHighContrast,
    HighContrast,
    MediumHighContrast,
    BaseContrast,
    MediumLowContrast,
    LowContrast,
    VeryLowContrast,
    Greyscale,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields, default)]
pub struct ExposureParams {
    /// auto: meter the view; fixed: ev; incident: a sunlit grey card
    #[param(choice, default = ExposureMode::Auto)]
    pub mode: ExposureMode,
    /// the AgX look of the display transform
    #[param(choice, default = Look::None)]
    pub look: Look,
    /// film exposure in stops when mode = "fixed"
    #[param(range = -16.0..=24.0, default = 0.0)]
    pub ev: f64,
    /// mean sRGB luma (0..255) that mode = "auto" meters to
    #[param(range = 1.0..=254.0, default = 125.0)]
    pub target_luma: f64,
}

impl ExposureParams {
    /// Applies `StrataExposureAPI` with these values to the render settings prim.
    pub fn author(&self, w: &LayerWriter, settings: &str) -> Result<(), UsdError> {
        let attrs = [
            (tokens::exposure::MODE.to_owned(), Value::Token(token(&self.mode))),
            (tokens::exposure::EV.to_owned(), Value::Float(self.ev as f32)),
            (tokens::exposure::TARGET_LUMA.to_owned(), Value::Float(self.target_luma as f32)),
            (tokens::exposure::LOOK.to_owned(), Value::Token(token(&self.look))),
        ];
        w.apply_api(settings, tokens::exposure::API, &attrs, &[])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_are_the_schemas() {
        let schema = include_str!("../../../schemas/schema.usda");
        for name in Look::NAMES.iter().chain(ExposureMode::NAMES) {
            assert!(schema.contains(&format!("\"{name}\"")), "{name} is not a schema token");
        }
        // The listed names are the ones serde reads.
        assert_eq!(token(&Look::MediumHighContrast), Look::MediumHighContrast.name());
        assert_eq!(token(&ExposureMode::Incident), ExposureMode::Incident.name());
    }
}
