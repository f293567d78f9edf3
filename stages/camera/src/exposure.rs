//! `[camera.exposure]`: how bright the frame is, written as `StrataExposureAPI` on the render
//! settings (schemas/schema.usda), where any stronger layer may override it.

use serde::{Deserialize, Serialize};
use strata_core::preset::{Params, Visitor};
use strata_usd::tokens;
use strata_usd::{LayerWriter, UsdError, Value};

use crate::token;

/// How the render chooses the exposure (the schema's `strata:exposure:mode`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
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
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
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

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ExposureParams {
    pub mode: ExposureMode,
    /// Stops of film exposure, for `fixed`.
    pub ev: f64,
    /// Mean sRGB luma (0..255) that `auto` meters the view to.
    pub target_luma: f64,
    pub look: Look,
}

impl Default for ExposureParams {
    fn default() -> Self {
        ExposureParams { mode: ExposureMode::Auto, ev: 0.0, target_luma: 125.0, look: Look::None }
    }
}

const MODES: [ExposureMode; 3] = [ExposureMode::Auto, ExposureMode::Fixed, ExposureMode::Incident];
const LOOKS: [Look; 10] = [
    Look::None,
    Look::Punchy,
    Look::VeryHighContrast,
    Look::HighContrast,
    Look::MediumHighContrast,
    Look::BaseContrast,
    Look::MediumLowContrast,
    Look::LowContrast,
    Look::VeryLowContrast,
    Look::Greyscale,
];

impl Params for ExposureParams {
    fn visit(&self, v: &mut dyn Visitor) {
        let modes: Vec<String> = MODES.iter().map(token).collect();
        let looks: Vec<String> = LOOKS.iter().map(token).collect();
        let modes: Vec<&str> = modes.iter().map(String::as_str).collect();
        let looks: Vec<&str> = looks.iter().map(String::as_str).collect();
        v.choice("mode", &token(&self.mode), &modes, "auto: meter the view; fixed: ev; incident: a sunlit grey card");
        v.choice("look", &token(&self.look), &looks, "the AgX look of the display transform");
        v.number("ev", self.ev, -16.0..=24.0, "film exposure in stops when mode = \"fixed\"");
        v.number(
            "target_luma",
            self.target_luma,
            1.0..=254.0,
            "mean sRGB luma (0..255) that mode = \"auto\" meters to",
        );
    }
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
        for look in LOOKS {
            assert!(schema.contains(&format!("\"{}\"", token(&look))), "{look:?} is not a schema token");
        }
        for mode in MODES {
            assert!(schema.contains(&format!("\"{}\"", token(&mode))), "{mode:?} is not a schema token");
        }
        assert_eq!(token(&Look::MediumHighContrast), "medium_high_contrast");
    }
}
