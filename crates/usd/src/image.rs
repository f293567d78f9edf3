//! Reading images through OpenImageIO: every part and channel of an EXR (or any format it
//! reads) in its own type, for tests and tools. Writing is pure Rust (`strata-imagefiles`).

use std::path::Path;

use numpy::PyReadonlyArray3;
use pyo3::prelude::*;

use crate::bridge;
use crate::env::{UsdError, with_module};

/// One part of an image file (an EXR part or the single image of other formats).
#[derive(Clone, Debug)]
pub struct ImagePart {
    pub name: String,
    pub channels: Vec<String>,
    pub width: usize,
    pub height: usize,
    /// Channel-interleaved, row-major, as f64 (exact for f32 and u32 data).
    pub pixels: Vec<f64>,
    /// The value that stands for 1 in the file's own type: 255 for 8-bit data, 65535 for
    /// 16-bit, 1 for floating point.
    pub full_scale: f64,
}

impl ImagePart {
    pub fn channel(&self, name: &str) -> Option<Vec<f64>> {
        let c = self.channels.iter().position(|n| n == name)?;
        let n = self.channels.len();
        Some(self.pixels.iter().skip(c).step_by(n).copied().collect())
    }
}

/// Every part and channel of an image file, as f64.
pub fn read_image(path: &Path) -> Result<Vec<ImagePart>, UsdError> {
    std::fs::File::open(path).map_err(|e| UsdError::io(path, e))?;
    with_module(|_, m| {
        let records: Vec<ImagePartRecord<'_>> = bridge::READ_IMAGE.call(m, (path.display().to_string(),))?.extract()?;
        Ok(records
            .into_iter()
            .map(|r| {
                let view = r.pixels.as_array();
                let (height, width, _) = view.dim();
                let pixels = view.iter().copied().collect();
                ImagePart { name: r.name, channels: r.channels, width, height, pixels, full_scale: r.full_scale }
            })
            .collect())
    })
}

/// What `strata_usd.image.read_image` returns per part, read by field name.
#[derive(FromPyObject)]
struct ImagePartRecord<'py> {
    name: String,
    channels: Vec<String>,
    pixels: PyReadonlyArray3<'py, f64>,
    full_scale: f64,
}
