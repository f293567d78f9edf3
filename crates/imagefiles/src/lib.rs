//! Image and array files in pure Rust, so that writing them needs no Python and no lock:
//! OpenEXR with named f32/u32 channels (`exr` for the header, blocks deflated here), 8-bit PNG (`png`), NumPy `.npy` and `.npz`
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
    /// Lossless ZIP of 16 scan lines, OpenImageIO's default: about a sixth of the size at
    /// about 0.3 s of CPU per 9-channel 1080p image.
    #[default]
    Zip,
    /// Raw scan lines: about 0.03 s for the same image.
    None,
}

/// Deflate level of the ZIP blocks. Level 1 makes files about 12 % larger than the `exr`
/// crate's fixed level 4, in a quarter of its time (a 9-channel 1080p image of normals:
/// 24.8 MB in 0.28 s of one core against 22.1 MB in 1.0 s).
const ZIP_LEVEL: u8 = 1;
/// Scan lines per block of ZIP (the format's fixed number for its ZIP16 mode).
const ZIP_LINES: usize = 16;

/// An OpenEXR image (one part, scan lines) of named channels; the file keeps them in name
/// order, as the format asks.
pub fn write_exr(
    path: &Path,
    width: usize,
    height: usize,
    mut channels: Vec<(&str, Plane)>,
    compression: ExrCompression,
) -> Result<(), FileError> {
    if channels.is_empty() {
        return Err(FileError::new(path, "no channels"));
    }
    if let Some((name, plane)) = channels.iter().find(|(_, p)| p.len() != width * height) {
        return Err(FileError::new(path, format!("channel {name}: {} values for {width}x{height}", plane.len())));
    }
    channels.sort_by(|a, b| a.0.cmp(b.0));
    atomically(path, |out| exr_scan_lines(out, width, height, &channels, compression).map_err(|e| e.to_string()))
}

/// The file's blocks are compressed here, in parallel, rather than by `exr`, whose deflate
/// level cannot be chosen; `exr` writes the header and the offset table.
fn exr_scan_lines(
    out: &mut BufWriter<File>,
    width: usize,
    height: usize,
    channels: &[(&str, Plane)],
    compression: ExrCompression,
) -> exr::error::UnitResult {
    use exr::block::chunk::{Chunk, CompressedBlock, CompressedScanLineBlock};
    use exr::compression::Compression;
    use exr::meta::BlockDescription;
    use exr::meta::attribute::{ChannelDescription, LineOrder, SampleType};
    use exr::meta::header::{Header, LayerAttributes};
    use rayon::prelude::*;

    let descriptions = channels
        .iter()
        .map(|(name, plane)| {
            let kind = match plane {
                Plane::F32(_) => SampleType::F32,
                Plane::U32(_) => SampleType::U32,
            };
            ChannelDescription::named(*name, kind)
        })
        .collect();
    let (mode, lines) = match compression {
        ExrCompression::Zip => (Compression::ZIP16, ZIP_LINES),
        ExrCompression::None => (Compression::Uncompressed, 1),
    };
    let header = Header::new("".into(), (width, height), descriptions)
        .with_encoding(mode, BlockDescription::ScanLines, LineOrder::Increasing)
        .with_attributes(LayerAttributes::default());
    let blocks: Vec<Vec<u8>> = (0..height.div_ceil(lines))
        .into_par_iter()
        .map(|b| {
            let raw = scan_line_bytes(channels, width, b * lines..((b + 1) * lines).min(height));
            match compression {
                ExrCompression::Zip => zip_block(raw),
                ExrCompression::None => raw,
            }
        })
        .collect();
    exr::block::write(out, smallvec::smallvec![header], true, |_, writer| {
        use exr::block::writer::ChunksWriter as _;
        for (index, bytes) in blocks.into_iter().enumerate() {
            let block = CompressedScanLineBlock { y_coordinate: (index * lines) as i32, compressed_pixels_le: bytes };
            writer.write_chunk(index, Chunk { layer_index: 0, compressed_block: CompressedBlock::ScanLine(block) })?;
        }
        Ok(())
    })
}

/// Scan lines `rows` as the format stores them: per line, each channel's samples in turn,
/// little-endian.
fn scan_line_bytes(channels: &[(&str, Plane)], width: usize, rows: std::ops::Range<usize>) -> Vec<u8> {
    let mut bytes = Vec::with_capacity(rows.len() * width * 4 * channels.len());
    for y in rows {
        let line = y * width..(y + 1) * width;
        for (_, plane) in channels {
            match plane {
                Plane::F32(v) => v[line.clone()].iter().for_each(|s| bytes.extend_from_slice(&s.to_le_bytes())),
                Plane::U32(v) => v[line.clone()].iter().for_each(|s| bytes.extend_from_slice(&s.to_le_bytes())),
            }
        }
    }
    bytes
}

/// OpenEXR's ZIP block: the bytes split into those at even and at odd positions, each then
/// stored as its difference to the one before plus 128, and deflated with zlib framing. A
/// block that would not shrink is stored raw (readers tell by its size).
fn zip_block(raw: Vec<u8>) -> Vec<u8> {
    let half = raw.len().div_ceil(2);
    let mut split = vec![0u8; raw.len()];
    for (k, pair) in raw.chunks(2).enumerate() {
        split[k] = pair[0];
        if let Some(&odd) = pair.get(1) {
            split[half + k] = odd;
        }
    }
    for i in (1..split.len()).rev() {
        split[i] = split[i].wrapping_sub(split[i - 1]).wrapping_add(128);
    }
    let packed = miniz_oxide::deflate::compress_to_vec_zlib(&split, ZIP_LEVEL);
    if packed.len() < raw.len() { packed } else { raw }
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

    /// Written by our blocks, read back by `exr`'s own decoder: exact values, names in order,
    /// a last block shorter than 16 lines, and a block of noise too random to shrink (stored raw).
    #[test]
    fn zip_exr_reads_back_exactly() {
        use exr::prelude::*;
        let dir = tempfile::tempdir().unwrap();
        let (w, h) = (37, 35);
        let mut state = 0x9e37_79b9_u32;
        let mut noise = || {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            state
        };
        let smooth: Vec<f32> = (0..w * h).map(|i| (i % w) as f32 * 0.25 + (i / w) as f32).collect();
        let random: Vec<u32> = (0..w * h).map(|_| noise()).collect();
        let bits: Vec<f32> = (0..w * h).map(|_| f32::from_bits(noise() & 0x3fff_ffff)).collect();
        for compression in [ExrCompression::Zip, ExrCompression::None] {
            let path = dir.path().join(format!("{compression:?}.exr"));
            let channels = vec![
                ("Z", Plane::F32(smooth.clone())),
                ("id", Plane::U32(random.clone())),
                ("A", Plane::F32(bits.clone())),
            ];
            write_exr(&path, w, h, channels, compression).unwrap();
            let image = read_all_flat_layers_from_file(&path).unwrap();
            let layer = &image.layer_data[0];
            assert_eq!((layer.size.0, layer.size.1), (w, h));
            let names: Vec<String> = layer.channel_data.list.iter().map(|c| c.name.to_string()).collect();
            assert_eq!(names, ["A", "Z", "id"]);
            let samples = |k: usize| &layer.channel_data.list[k].sample_data;
            assert!(
                matches!(samples(0), FlatSamples::F32(v) if v.iter().zip(&bits).all(|(a, b)| a.to_bits() == b.to_bits()))
            );
            assert!(matches!(samples(1), FlatSamples::F32(v) if *v == smooth));
            assert!(matches!(samples(2), FlatSamples::U32(v) if *v == random));
        }
        let size = |name: &str| std::fs::metadata(dir.path().join(name)).unwrap().len();
        assert!(size("Zip.exr") < size("None.exr"), "the smooth channel compresses");
        // A block of pure noise does not shrink and is kept as it was.
        let raw: Vec<u8> = random.iter().flat_map(|v| v.to_le_bytes()).collect();
        assert_eq!(zip_block(raw.clone()), raw);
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
