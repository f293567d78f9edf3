//! The preview of a video: the rendered frames' PNGs as one looping GIF, written in Rust after
//! the render (Blender writes no GIF, and its FFmpeg output would tie the preview to how bpy
//! was built).

use std::path::{Path, PathBuf};

use crate::RenderError;

/// Writes `dir/preview.gif` from the frames Blender's report lists (`outputs[].preview`), at
/// `fps`; nothing for a single frame. Encoded in memory and written beside and renamed, so no
/// half-written GIF stays.
pub fn write_preview_gif(dir: &Path, report: &serde_json::Value) -> Result<Option<PathBuf>, RenderError> {
    let frames: Vec<PathBuf> = report["outputs"]
        .as_array()
        .map(|a| a.iter().filter_map(|o| o["preview"].as_str()).map(|p| dir.join(p)).collect())
        .unwrap_or_default();
    if frames.len() < 2 {
        return Ok(None);
    }
    let fps = report["settings"]["fps"].as_f64().filter(|f| *f > 0.0).unwrap_or(24.0);
    let failed = |what: &Path, e: &dyn std::fmt::Display| RenderError::Failed(format!("{}: {e}", what.display()));
    let path = dir.join("preview.gif");
    let mut encoder: Option<gif::Encoder<Vec<u8>>> = None;
    let mut size = None;
    // GIF delays are in hundredths of a second.
    let delay = (100.0 / fps).round().clamp(1.0, 65535.0) as u16;
    for png in &frames {
        let (width, height, mut rgba) = read_rgba(png).map_err(|e| failed(png, &e))?;
        if *size.get_or_insert((width, height)) != (width, height) {
            return Err(failed(png, &"frames differ in size"));
        }
        let (w, h) = (u16::try_from(width), u16::try_from(height));
        let (Ok(w), Ok(h)) = (w, h) else { return Err(failed(png, &"too large for a GIF")) };
        let encoder = match &mut encoder {
            Some(e) => e,
            None => {
                let mut e = gif::Encoder::new(Vec::new(), w, h, &[]).map_err(|e| failed(&path, &e))?;
                e.set_repeat(gif::Repeat::Infinite).map_err(|e| failed(&path, &e))?;
                encoder.insert(e)
            }
        };
        // Speed 10: NeuQuant's usual trade of palette quality for time.
        let mut frame = gif::Frame::from_rgba_speed(w, h, &mut rgba, 10);
        frame.delay = delay;
        encoder.write_frame(&frame).map_err(|e| failed(&path, &e))?;
    }
    let bytes = encoder.expect("two frames or more").into_inner().map_err(|e| failed(&path, &e))?;
    strata_imagefiles::write_file(&path, &bytes).map_err(|e| RenderError::Failed(e.to_string()))?;
    Ok(Some(path))
}

/// An 8-bit PNG as (width, height, RGBA rows from the top).
pub fn read_rgba(path: &Path) -> Result<(u32, u32, Vec<u8>), String> {
    let file = std::fs::File::open(path).map_err(|e| e.to_string())?;
    let mut decoder = png::Decoder::new(std::io::BufReader::new(file));
    decoder.set_transformations(png::Transformations::normalize_to_color8());
    let mut reader = decoder.read_info().map_err(|e| e.to_string())?;
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).map_err(|e| e.to_string())?;
    buf.truncate(info.buffer_size());
    let rgba = match info.color_type {
        png::ColorType::Rgba => buf,
        png::ColorType::Rgb => buf.chunks_exact(3).flat_map(|p| [p[0], p[1], p[2], 255]).collect(),
        png::ColorType::Grayscale => buf.iter().flat_map(|&g| [g, g, g, 255]).collect(),
        png::ColorType::GrayscaleAlpha => buf.chunks_exact(2).flat_map(|p| [p[0], p[0], p[0], p[1]]).collect(),
        other => return Err(format!("unexpected PNG colour type {other:?}")),
    };
    Ok((info.width, info.height, rgba))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write_png(path: &Path, rgb: [u8; 3]) {
        let file = std::fs::File::create(path).unwrap();
        let mut e = png::Encoder::new(std::io::BufWriter::new(file), 4, 2);
        e.set_color(png::ColorType::Rgb);
        e.set_depth(png::BitDepth::Eight);
        e.write_header().unwrap().write_image_data(&rgb.repeat(8)).unwrap();
    }

    #[test]
    fn frames_become_one_looping_gif() {
        let dir = tempfile::tempdir().unwrap();
        write_png(&dir.path().join("preview_0001.png"), [255, 0, 0]);
        write_png(&dir.path().join("preview_0002.png"), [0, 0, 255]);
        let report = serde_json::json!({
            "settings": {"fps": 24.0},
            "outputs": [{"preview": "preview_0001.png"}, {"preview": "preview_0002.png"}],
        });
        let path = write_preview_gif(dir.path(), &report).unwrap().unwrap();
        let mut decoder = gif::DecodeOptions::new();
        decoder.set_color_output(gif::ColorOutput::RGBA);
        let mut d = decoder.read_info(std::fs::File::open(path).unwrap()).unwrap();
        let mut colours = Vec::new();
        while let Some(frame) = d.read_next_frame().unwrap() {
            assert_eq!((frame.width, frame.height, frame.delay), (4, 2, 4));
            colours.push(frame.buffer[..3].to_vec());
        }
        assert_eq!(colours.len(), 2);
        assert!(colours[0][0] > 200 && colours[0][2] < 50, "{colours:?}");
        assert!(colours[1][2] > 200 && colours[1][0] < 50, "{colours:?}");
        // One frame: no GIF.
        let still = serde_json::json!({"outputs": [{"preview": "preview_0001.png"}]});
        assert!(write_preview_gif(dir.path(), &still).unwrap().is_none());
    }
}
