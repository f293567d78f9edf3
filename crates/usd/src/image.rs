//! Reading images through OpenImageIO: every part and channel of an EXR (or any format it
//! reads) in its own type, for tests and tools. Writing is pure Rust (`strata-imagefiles`).

use std::path::Path;

use numpy::PyReadonlyArray3;
use pyo3::prelude::*;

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
        let parts = m.getattr("read_image")?.call1((path.display().to_string(),))?;
        let mut out = Vec::new();
        for part in parts.try_iter()? {
            let (name, channels, pixels, full_scale): (String, Vec<String>, PyReadonlyArray3<'_, f64>, f64) =
                part?.extract()?;
            let view = pixels.as_array();
            let (height, width, _) = view.dim();
            out.push(ImagePart { name, channels, width, height, pixels: view.iter().copied().collect(), full_scale });
        }
        Ok(out)
    })
}
