//! The exposure layer (`layers/exposure.usda`, owner `render` in `layers/stack.toml`): the EV
//! that a scene's first render metered on its view, stored as `StrataExposureAPI` mode
//! `fixed` on the render settings. Later renders keep it, so a light dimmed in the user's
//! layer darkens the frame instead of being metered away; the user's layer can still set
//! `auto` (meter every render) or an EV of its own. `generate` empties the layer whenever a
//! stage runs, because the view it metered has changed.

use std::path::{Path, PathBuf};
use strata_usd::tokens;

use strata_usd::{LayerWriter, UsdError, Value};

use crate::contract;

const EMPTY: &str = "The exposure Strata's render metered: empty until a render meters the view, \
                     emptied whenever a stage runs again. Override it in overrides.usda.";

/// The exposure layer of the scene in `dir`.
pub fn layer_path(dir: &Path) -> PathBuf {
    dir.join(&contract().exposure_layer().file)
}

/// Empties the layer: the next render meters the view again.
pub fn reset(dir: &Path) -> Result<(), UsdError> {
    strata_usd::write_empty_layer(&layer_path(dir), EMPTY)
}

/// Whether the layer holds a metered EV.
pub fn is_stored(dir: &Path) -> bool {
    std::fs::read_to_string(layer_path(dir)).is_ok_and(|text| text.contains(tokens::exposure::EV))
}

/// Stores `ev` (stops) as the scene's fixed exposure.
pub fn store(dir: &Path, fps: f64, ev: f64) -> Result<(), UsdError> {
    let settings = &contract().render_settings;
    let w = LayerWriter::new(&layer_path(dir), fps)?;
    w.over(settings)?;
    w.set_attrs(
        settings,
        &[
            (tokens::exposure::MODE.to_owned(), Value::Token("fixed".to_owned())),
            (tokens::exposure::EV.to_owned(), Value::Float(ev as f32)),
        ],
    )?;
    w.save()?;
    Ok(())
}
