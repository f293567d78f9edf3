//! Images and arrays through OpenImageIO and numpy: EXR with standard channel names, PNG
//! previews, and `.npy`/`.npz` files in the layout loaders of Infinigen data expect. Every
//! file is written beside its destination and renamed, like layers.

use std::path::Path;

use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray3};
use pyo3::prelude::*;
use pyo3::types::PyList;

use crate::env::{UsdError, with_module};
use crate::write::{finish_atomic, temporary_path};

/// Pixel data for a (height, width, channels) image or array, row-major.
pub enum Pixels<'a> {
    F32(&'a [f32]),
    U32(&'a [u32]),
    I64(&'a [i64]),
    U8(&'a [u8]),
}

impl Pixels<'_> {
    fn len(&self) -> usize {
        match self {
            Pixels::F32(v) => v.len(),
            Pixels::U32(v) => v.len(),
            Pixels::I64(v) => v.len(),
            Pixels::U8(v) => v.len(),
        }
    }

    fn to_numpy<'py>(&self, py: Python<'py>, shape: &[usize]) -> PyResult<Bound<'py, PyAny>> {
        Ok(match self {
            Pixels::F32(v) => PyArray1::from_slice(py, v).reshape(shape)?.into_any(),
            Pixels::U32(v) => PyArray1::from_slice(py, v).reshape(shape)?.into_any(),
            Pixels::I64(v) => PyArray1::from_slice(py, v).reshape(shape)?.into_any(),
            Pixels::U8(v) => PyArray1::from_slice(py, v).reshape(shape)?.into_any(),
        })
    }
}

fn atomically(path: &Path, f: impl FnOnce(&str) -> Result<(), UsdError>) -> Result<(), UsdError> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| UsdError::io(dir, e))?;
    }
    let tmp = temporary_path(path);
    let result = f(&tmp.display().to_string());
    finish_atomic(&tmp, path, result)
}

fn check(path: &Path, pixels: &Pixels<'_>, shape: &[usize]) -> Result<(), UsdError> {
    let expected: usize = shape.iter().product();
    if pixels.len() != expected {
        return Err(UsdError::io(path, format!("{} values for shape {shape:?}", pixels.len())));
    }
    Ok(())
}

/// An OpenEXR image of `channels.len()` channels (F32 or U32 pixels, channel-interleaved).
pub fn write_exr(
    path: &Path,
    width: usize,
    height: usize,
    channels: &[&str],
    pixels: Pixels<'_>,
) -> Result<(), UsdError> {
    let shape = [height, width, channels.len()];
    check(path, &pixels, &shape)?;
    let kind = if matches!(pixels, Pixels::U32(_)) { "uint" } else { "float" };
    atomically(path, |tmp| {
        with_module(|py, m| {
            let data = pixels.to_numpy(py, &shape)?;
            m.getattr("write_exr")?.call1((path.display().to_string(), tmp, data, channels.to_vec(), kind))?;
            Ok(())
        })
    })
}

/// An 8-bit PNG of 1, 3 or 4 channels.
pub fn write_png(path: &Path, width: usize, height: usize, channels: usize, pixels: &[u8]) -> Result<(), UsdError> {
    let shape = [height, width, channels];
    check(path, &Pixels::U8(pixels), &shape)?;
    atomically(path, |tmp| {
        with_module(|py, m| {
            let data = Pixels::U8(pixels).to_numpy(py, &shape)?;
            m.getattr("write_png")?.call1((path.display().to_string(), tmp, data))?;
            Ok(())
        })
    })
}

/// A numpy `.npy` file of the given shape.
pub fn write_npy(path: &Path, shape: &[usize], pixels: Pixels<'_>) -> Result<(), UsdError> {
    check(path, &pixels, shape)?;
    atomically(path, |tmp| {
        with_module(|py, m| {
            let data = pixels.to_numpy(py, shape)?;
            m.getattr("write_npy")?.call1((path.display().to_string(), tmp, data))?;
            Ok(())
        })
    })
}

/// A numpy `.npz` archive of named float64 arrays.
pub fn write_npz(path: &Path, arrays: &[(&str, Vec<usize>, Vec<f64>)]) -> Result<(), UsdError> {
    for (_, shape, data) in arrays {
        if shape.iter().product::<usize>() != data.len() {
            return Err(UsdError::io(path, format!("{} values for shape {shape:?}", data.len())));
        }
    }
    atomically(path, |tmp| {
        with_module(|py, m| {
            let names = PyList::new(py, arrays.iter().map(|(n, _, _)| *n))?;
            let values = arrays
                .iter()
                .map(|(_, shape, data)| Ok(PyArray1::from_slice(py, data).reshape(shape.as_slice())?.into_any()))
                .collect::<PyResult<Vec<_>>>()?;
            m.getattr("write_npz")?.call1((path.display().to_string(), tmp, names, values))?;
            Ok(())
        })
    })
}

/// One part of an image file (an EXR part or the single image of other formats).
#[derive(Clone, Debug)]
pub struct ImagePart {
    pub name: String,
    pub channels: Vec<String>,
    pub width: usize,
    pub height: usize,
    /// Channel-interleaved, row-major, as f64 (exact for f32 and u32 data).
    pub pixels: Vec<f64>,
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
            let (name, channels, pixels): (String, Vec<String>, PyReadonlyArray3<'_, f64>) = part?.extract()?;
            let view = pixels.as_array();
            let (height, width, _) = view.dim();
            out.push(ImagePart { name, channels, width, height, pixels: view.iter().copied().collect() });
        }
        Ok(out)
    })
}
