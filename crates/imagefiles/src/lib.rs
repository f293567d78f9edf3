//! Image and array files in pure Rust, so that writing them needs no Python and no lock:
//! OpenEXR with named f32/u32 channels (`exr`, uncompressed), 8-bit PNG (`png`), NumPy `.npy` and `.npz`
//! (an `np.savez` archive is a stored zip of `.npy` members). Every file is written beside its
//! destination and renamed, so a reader never sees half a file.

mod npy;
mod zip;

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

pub use npy::{Array, npy_bytes};

/// What went wrong with which file.
#[derive(Debug, thiserror::Error)]
#[error("{}: {message}", path.display())]
pub struct FileError {
    pub path: PathBuf,
    pub message: String,
}

impl FileError {
    fn new(path: &Path, message: impl ToString) -> FileError {
        FileError { path: path.to_owned(), message: message.to_string() }
    }
}

/// One channel of an image: its samples, row-major.
pub enum Plane {
    F32(Vec<f32>),
    U32(Vec<u32>),
}

impl Plane {
    fn len(&self) -> usize {
        match self {
            Plane::F32(v) => v.len(),
            Plane::U32(v) => v.len(),
        }
    }
}

/// `.name.tmp.ext` beside `path` (the layers' convention), renamed over `path` once `write`
/// succeeded; removed otherwise.
fn atomically(path: &Path, write: impl FnOnce(&mut BufWriter<File>) -> Result<(), String>) -> Result<(), FileError> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| FileError::new(dir, e))?;
    }
    let name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let ext = path.extension().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.tmp.{ext}"));
    let result = File::create(&tmp).map_err(|e| e.to_string()).and_then(|file| {
        let mut out = BufWriter::with_capacity(1 << 20, file);
        write(&mut out)?;
        out.flush().map_err(|e| e.to_string())
    });
    let result = result.and_then(|()| std::fs::rename(&tmp, path).map_err(|e| e.to_string()));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(|m| FileError::new(path, m))
}

/// How an OpenEXR file's scan lines are stored: the choice between disk and CPU.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ExrCompression {
    /// Lossless ZIP of 16 scan lines, OpenImageIO's default: about a sixth of the size, but
    /// `exr`'s deflate costs about 1 s of CPU per 9-channel 1080p image.
    #[default]
    Zip,
    /// Raw scan lines: about 0.03 s for the same image.
    None,
}

/// An OpenEXR image (one part, scan lines) of named channels; the file keeps them in name
/// order, as the format asks.
pub fn write_exr(
    path: &Path,
    width: usize,
    height: usize,
    channels: Vec<(&str, Plane)>,
    compression: ExrCompression,
) -> Result<(), FileError> {
    use exr::prelude::*;
    if channels.is_empty() {
        return Err(FileError::new(path, "no channels"));
    }
    if let Some((name, plane)) = channels.iter().find(|(_, p)| p.len() != width * height) {
        return Err(FileError::new(path, format!("channel {name}: {} values for {width}x{height}", plane.len())));
    }
    let list: SmallVec<[AnyChannel<FlatSamples>; 4]> = channels
        .into_iter()
        .map(|(name, plane)| {
            let samples = match plane {
                Plane::F32(v) => FlatSamples::F32(v),
                Plane::U32(v) => FlatSamples::U32(v),
            };
            AnyChannel::new(name, samples)
        })
        .collect();
    let encoding = match compression {
        ExrCompression::Zip => Encoding::SMALL_LOSSLESS,
        ExrCompression::None => Encoding::UNCOMPRESSED,
    };
    let layer = Layer::new((width, height), LayerAttributes::default(), encoding, AnyChannels::sort(list));
    let image = Image::from_layer(layer);
    atomically(path, |out| {
        // Blocks are compressed on exr's own pool, so that one large file (nine channels of
        // normals) does not become the single-threaded tail of a frame's parallel writes.
        image.write().to_buffered(out).map_err(|e| e.to_string())
    })
}

/// An 8-bit PNG of 1 (grey), 3 (RGB) or 4 (RGBA) channels.
pub fn write_png(path: &Path, width: usize, height: usize, channels: usize, pixels: &[u8]) -> Result<(), FileError> {
    let colour = match channels {
        1 => png::ColorType::Grayscale,
        3 => png::ColorType::Rgb,
        4 => png::ColorType::Rgba,
        _ => return Err(FileError::new(path, format!("{channels} channels (1, 3 or 4 allowed)"))),
    };
    if pixels.len() != width * height * channels {
        return Err(FileError::new(path, format!("{} values for {width}x{height}x{channels}", pixels.len())));
    }
    atomically(path, |out| {
        let mut encoder = png::Encoder::new(out, width as u32, height as u32);
        encoder.set_color(colour);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_compression(png::Compression::Fast);
        let mut writer = encoder.write_header().map_err(|e| e.to_string())?;
        writer.write_image_data(pixels).map_err(|e| e.to_string())?;
        writer.finish().map_err(|e| e.to_string())
    })
}

/// Any bytes (a JSON document, say), written the same way.
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<(), FileError> {
    atomically(path, |out| out.write_all(bytes).map_err(|e| e.to_string()))
}

/// A NumPy `.npy` file.
pub fn write_npy(path: &Path, array: &Array<'_>) -> Result<(), FileError> {
    let bytes = npy_bytes(array).map_err(|m| FileError::new(path, m))?;
    atomically(path, |out| out.write_all(&bytes).map_err(|e| e.to_string()))
}

/// A NumPy `.npz` archive as `np.savez` writes it: a stored (uncompressed) zip with one
/// `<name>.npy` member per array.
pub fn write_npz(path: &Path, arrays: &[(&str, Array<'_>)]) -> Result<(), FileError> {
    let members = arrays
        .iter()
        .map(|(name, a)| Ok((format!("{name}.npy"), npy_bytes(a)?)))
        .collect::<Result<Vec<_>, String>>()
        .map_err(|m| FileError::new(path, m))?;
    atomically(path, |out| zip::write_stored(out, &members).map_err(|e| e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_write_leaves_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.png");
        assert!(write_png(&path, 2, 2, 3, &[0; 11]).is_err());
        assert!(write_png(&path, 2, 2, 2, &[0; 8]).is_err());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
        write_png(&path, 2, 2, 3, &[7; 12]).unwrap();
        let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names, ["a.png"]);
        assert_eq!(&std::fs::read(&path).unwrap()[..8], b"\x89PNG\r\n\x1a\n");
    }

    #[test]
    fn exr_rejects_a_wrong_pixel_count() {
        let dir = tempfile::tempdir().unwrap();
        let err =
            write_exr(&dir.path().join("x.exr"), 4, 2, vec![("Y", Plane::F32(vec![0.0; 7]))], ExrCompression::Zip)
                .unwrap_err();
        assert!(err.to_string().contains("channel Y: 7 values for 4x2"), "{err}");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
        write_exr(
            &dir.path().join("x.exr"),
            4,
            2,
            vec![("Y", Plane::U32(vec![3; 8])), ("A", Plane::U32(vec![1; 8]))],
            ExrCompression::None,
        )
        .unwrap();
        assert_eq!(&std::fs::read(dir.path().join("x.exr")).unwrap()[..4], &[0x76, 0x2f, 0x31, 0x01]);
    }
}
