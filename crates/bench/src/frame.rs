//! `strata bench frame`: the figures that track a frame's realism, for any folder of renders.
//!
//! From the image (any PNG or JPEG; a scene folder's `render/preview.png`, where it has one):
//! - brightness and spread: the mean and standard deviation of sRGB luma, 0..255 (Rec. 709
//!   weights on the encoded values);
//! - gradient energy: the mean squared luma gradient (forward differences, levels² per px²);
//! - local contrast: the mean standard deviation of luma in 7x7 px windows, 0..255.
//!
//! From a scene folder's ground truth (`gt/camera_0/*_0001.exr` and `gt/objects.json`):
//! - geometric detail: the median angle between the geometric normals of pixels 1, 4 and 16 px
//!   apart (horizontally and vertically, both on a surface: the sky is left out);
//! - plant cover: the share of the lowest 45 % of the frame whose class is a plant, of all of
//!   it and of its land (water and sky left out);
//! - the sky's share of the frame, and how many classes besides terrain and sky cover at
//!   least 0.1 % of it (the view search's content).

use std::path::{Path, PathBuf};

use crate::write_atomic;

/// Classes counted as plant cover.
pub const PLANT_CLASSES: &[&str] =
    &["tree", "bush", "grass", "flower", "fern", "moss", "cactus", "kelp", "seaweed", "monocot", "ivy"];
/// Pixel distances of the normal-angle figure.
pub const NORMAL_DISTANCES: [usize; 3] = [1, 4, 16];
/// The lowest share of the frame plant cover is measured on.
pub const LOWER_SHARE: f64 = 0.45;
/// The least share of the frame a class covers to count as seen.
pub const SEEN_SHARE: f64 = 0.001;
const CONTRAST_WINDOW: usize = 7;

#[derive(Clone, Debug, PartialEq)]
pub struct ImageFigures {
    pub width: usize,
    pub height: usize,
    pub mean_luma: f64,
    pub luma_spread: f64,
    pub gradient_energy: f64,
    pub local_contrast: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct SceneFigures {
    /// Median normal angle, degrees, at each of [`NORMAL_DISTANCES`] (`None`: no pair).
    pub normal_angle_deg: [Option<f64>; 3],
    /// Plant share of the lower frame, and of its land.
    pub plant_cover: f64,
    pub plant_cover_of_land: Option<f64>,
    /// The sky's share of the whole frame.
    pub sky_share: f64,
    /// Classes besides terrain and sky covering at least [`SEEN_SHARE`] of the frame.
    pub classes_seen: usize,
}

#[derive(Clone, Debug)]
pub struct FrameRow {
    pub name: String,
    /// The image's figures; `None` for a scene folder with ground truth but no render.
    pub figures: Option<ImageFigures>,
    pub scene: Option<SceneFigures>,
}

/// What one row is measured from: an image, a scene folder, or both.
pub struct Frame {
    pub name: String,
    pub image: Option<PathBuf>,
    pub scene: Option<PathBuf>,
}

/// sRGB luma on 0..255 of interleaved pixels with `channels` channels, `full_scale` standing
/// for 1 (grey images are their own luma).
pub fn luma(pixels: &[f64], channels: usize, full_scale: f64) -> Vec<f64> {
    let k = 255.0 / full_scale;
    pixels
        .chunks_exact(channels)
        .map(|p| k * if channels >= 3 { 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2] } else { p[0] })
        .collect()
}

/// The luma of an image file's first part.
pub fn image_luma(part: &strata_usd::ImagePart) -> Vec<f64> {
    luma(&part.pixels, part.channels.len(), part.full_scale)
}

/// The image figures of a luma image `width` x `height`.
pub fn image_figures(luma: &[f64], width: usize, height: usize) -> ImageFigures {
    assert_eq!(luma.len(), width * height, "a luma image of {width}x{height}");
    let n = luma.len().max(1) as f64;
    let mean = luma.iter().sum::<f64>() / n;
    let spread = (luma.iter().map(|y| (y - mean).powi(2)).sum::<f64>() / n).sqrt();
    let at = |x: usize, y: usize| luma[y * width + x];
    let (mut energy, mut pairs) = (0.0, 0usize);
    for y in 0..height.saturating_sub(1) {
        for x in 0..width.saturating_sub(1) {
            let (dx, dy) = (at(x + 1, y) - at(x, y), at(x, y + 1) - at(x, y));
            energy += dx * dx + dy * dy;
            pairs += 1;
        }
    }
    ImageFigures {
        width,
        height,
        mean_luma: mean,
        luma_spread: spread,
        gradient_energy: energy / pairs.max(1) as f64,
        local_contrast: local_contrast(luma, width, height, CONTRAST_WINDOW),
    }
}

/// Mean standard deviation of `luma` over every `window` x `window` block that fits, through
/// summed-area tables of the values and their squares.
fn local_contrast(luma: &[f64], width: usize, height: usize, window: usize) -> f64 {
    if width < window || height < window {
        return 0.0;
    }
    let stride = width + 1;
    let mut sum = vec![0.0; stride * (height + 1)];
    let mut sq = vec![0.0; stride * (height + 1)];
    for y in 0..height {
        for x in 0..width {
            let v = luma[y * width + x];
            let i = (y + 1) * stride + x + 1;
            sum[i] = v + sum[i - 1] + sum[i - stride] - sum[i - stride - 1];
            sq[i] = v * v + sq[i - 1] + sq[i - stride] - sq[i - stride - 1];
        }
    }
    let area = (window * window) as f64;
    let block = |t: &[f64], x: usize, y: usize| {
        t[(y + window) * stride + x + window] - t[y * stride + x + window] - t[(y + window) * stride + x]
            + t[y * stride + x]
    };
    let (mut total, mut count) = (0.0, 0usize);
    for y in 0..=height - window {
        for x in 0..=width - window {
            let m = block(&sum, x, y) / area;
            total += (block(&sq, x, y) / area - m * m).max(0.0).sqrt();
            count += 1;
        }
    }
    total / count as f64
}

/// Median angle (degrees) between unit normals `k` px apart, horizontally and vertically, over
/// pairs where both pixels see a surface (a normal of length about 1; the sky's is 0).
pub fn median_normal_angle(normals: &[[f64; 3]], width: usize, height: usize, k: usize) -> Option<f64> {
    let surface = |n: &[f64; 3]| (n[0] * n[0] + n[1] * n[1] + n[2] * n[2] - 1.0).abs() < 0.1;
    let angle =
        |a: &[f64; 3], b: &[f64; 3]| (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]).clamp(-1.0, 1.0).acos().to_degrees();
    let mut angles = Vec::new();
    for y in 0..height {
        for x in 0..width {
            let a = &normals[y * width + x];
            if !surface(a) {
                continue;
            }
            for (bx, by) in [(x + k, y), (x, y + k)] {
                if bx < width && by < height && surface(&normals[by * width + bx]) {
                    angles.push(angle(a, &normals[by * width + bx]));
                }
            }
        }
    }
    if angles.is_empty() {
        return None;
    }
    let mid = angles.len() / 2;
    Some(*angles.select_nth_unstable_by(mid, f64::total_cmp).1)
}

/// The scene figures from `dir/gt` (camera 0, frame 1), or `None` without ground truth.
pub fn scene_figures(dir: &Path) -> Result<Option<SceneFigures>, String> {
    let gt = dir.join("gt");
    let (normal_file, segmentation_file) =
        (gt.join("camera_0/normal_0001.exr"), gt.join("camera_0/segmentation_0001.exr"));
    if !normal_file.is_file() || !segmentation_file.is_file() {
        return Ok(None);
    }
    let read = |path: &Path| strata_usd::read_image(path).map_err(|e| format!("{}: {e}", path.display()));
    let normal = read(&normal_file)?.remove(0);
    let channel = |part: &strata_usd::ImagePart, name: &str, path: &Path| {
        part.channel(name).ok_or_else(|| format!("{}: no channel {name}", path.display()))
    };
    let axes: Vec<Vec<f64>> = ["geometric.X", "geometric.Y", "geometric.Z"]
        .iter()
        .map(|c| channel(&normal, c, &normal_file))
        .collect::<Result<_, _>>()?;
    let normals: Vec<[f64; 3]> = (0..axes[0].len()).map(|i| [axes[0][i], axes[1][i], axes[2][i]]).collect();
    let (width, height) = (normal.width, normal.height);
    let normal_angle_deg = NORMAL_DISTANCES.map(|k| median_normal_angle(&normals, width, height, k));

    let segmentation = read(&segmentation_file)?.remove(0);
    let semantic = channel(&segmentation, "semantic", &segmentation_file)?;
    let objects_file = gt.join("objects.json");
    let text = std::fs::read_to_string(&objects_file).map_err(|e| format!("{}: {e}", objects_file.display()))?;
    let objects: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", objects_file.display()))?;
    let classes = objects["classes"].as_object().ok_or_else(|| format!("{}: no classes", objects_file.display()))?;
    let ids = |names: &[&str]| -> Vec<f64> { names.iter().filter_map(|n| classes.get(*n)?.as_f64()).collect() };
    let (plants, water) = (ids(PLANT_CLASSES), ids(&["water"]));
    let background = objects["background_id"].as_f64().unwrap_or(0.0);
    let first_row = ((1.0 - LOWER_SHARE) * segmentation.height as f64).round() as usize;
    let lower = &semantic[first_row * segmentation.width..];
    let count = |keep: &dyn Fn(f64) -> bool| lower.iter().filter(|&&c| keep(c)).count() as f64;
    let plant = count(&|c| plants.contains(&c));
    let land = count(&|c| c != background && !water.contains(&c));
    let share = |id: f64| semantic.iter().filter(|&&c| c == id).count() as f64 / semantic.len().max(1) as f64;
    let terrain = ids(&["terrain"]);
    let classes_seen = classes
        .values()
        .filter_map(|id| id.as_f64())
        .filter(|id| !terrain.contains(id) && *id != background && share(*id) >= SEEN_SHARE)
        .count();
    Ok(Some(SceneFigures {
        normal_angle_deg,
        plant_cover: plant / lower.len().max(1) as f64,
        plant_cover_of_land: (land > 0.0).then(|| plant / land),
        sky_share: share(background),
        classes_seen,
    }))
}

/// The frames of `folder`: the folder itself when it is a scene (its `render/preview.png`
/// and ground truth), else each scene folder in it and each PNG or JPEG in it, by name. A
/// scene with ground truth but no render gives its geometry figures alone.
pub fn frames_in(folder: &Path) -> Result<Vec<Frame>, String> {
    let preview = |dir: &Path| Some(dir.join("render/preview.png")).filter(|p| p.is_file());
    let has_gt = |dir: &Path| dir.join("gt/camera_0/normal_0001.exr").is_file();
    let name = |p: &Path| p.file_stem().map_or_else(String::new, |s| s.to_string_lossy().into_owned());
    let scene = |dir: &Path| {
        (preview(dir).is_some() || has_gt(dir)).then(|| Frame {
            name: name(dir),
            image: preview(dir),
            scene: Some(dir.to_owned()),
        })
    };
    if let Some(frame) = scene(folder) {
        return Ok(vec![frame]);
    }
    let entries = std::fs::read_dir(folder).map_err(|e| format!("{}: {e}", folder.display()))?;
    let mut paths: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
    paths.sort();
    let image = |p: &Path| {
        p.extension().is_some_and(|e| ["png", "jpg", "jpeg"].contains(&e.to_string_lossy().to_lowercase().as_str()))
    };
    let frames: Vec<Frame> = paths
        .into_iter()
        .filter_map(|p| {
            if p.is_dir() {
                scene(&p)
            } else if p.is_file() && image(&p) {
                Some(Frame { name: name(&p), image: Some(p), scene: None })
            } else {
                None
            }
        })
        .collect();
    if frames.is_empty() {
        return Err(format!(
            "{}: nothing to measure (no scene folders with render/preview.png or gt/, no PNG or JPEG)",
            folder.display()
        ));
    }
    Ok(frames)
}

/// Measures every frame of `folder` and writes `csv`.
pub fn run(folder: &Path, csv: &Path, log: &mut dyn FnMut(&str)) -> Result<Vec<FrameRow>, String> {
    let mut rows = Vec::new();
    for frame in frames_in(folder)? {
        let figures = match &frame.image {
            Some(image) => {
                let parts = strata_usd::read_image(image).map_err(|e| format!("{}: {e}", image.display()))?;
                let part = parts.first().ok_or_else(|| format!("{}: no image", image.display()))?;
                Some(image_figures(&image_luma(part), part.width, part.height))
            }
            None => None,
        };
        let scene = match &frame.scene {
            Some(dir) => scene_figures(dir)?,
            None => None,
        };
        let row = FrameRow { name: frame.name, figures, scene };
        log(&table_line(&row));
        rows.push(row);
    }
    if let Some(dir) = csv.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    write_atomic(csv, csv_text(&rows).as_bytes())?;
    Ok(rows)
}

fn optional(v: Option<f64>, digits: usize) -> String {
    v.map_or(String::new(), |v| format!("{v:.digits$}"))
}

pub fn csv_text(rows: &[FrameRow]) -> String {
    let mut text = String::from(
        "frame,width,height,mean_luma,luma_spread,gradient_energy,local_contrast,\
         normal_angle_1px_deg,normal_angle_4px_deg,normal_angle_16px_deg,plant_cover_lower,plant_cover_lower_land,\
         sky_share,classes_seen\n",
    );
    for r in rows {
        let f = r.figures.as_ref();
        let angles = r.scene.as_ref().map_or([None; 3], |s| s.normal_angle_deg);
        let size = |v: fn(&ImageFigures) -> usize| f.map_or(String::new(), |f| v(f).to_string());
        let figure = |v: fn(&ImageFigures) -> f64, digits| optional(f.map(v), digits);
        text += &format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
            r.name,
            size(|f| f.width),
            size(|f| f.height),
            figure(|f| f.mean_luma, 1),
            figure(|f| f.luma_spread, 1),
            figure(|f| f.gradient_energy, 1),
            figure(|f| f.local_contrast, 2),
            optional(angles[0], 2),
            optional(angles[1], 2),
            optional(angles[2], 2),
            optional(r.scene.as_ref().map(|s| s.plant_cover), 3),
            optional(r.scene.as_ref().and_then(|s| s.plant_cover_of_land), 3),
            optional(r.scene.as_ref().map(|s| s.sky_share), 3),
            r.scene.as_ref().map_or(String::new(), |s| s.classes_seen.to_string()),
        );
    }
    text
}

fn table_line(r: &FrameRow) -> String {
    let mut line = format!("{:<22}", r.name);
    if let Some(f) = &r.figures {
        line += &format!(
            " {:>4}x{:<4} luma {:6.1} ± {:5.1}  gradient {:7.1}  local contrast {:5.2}",
            f.width, f.height, f.mean_luma, f.luma_spread, f.gradient_energy, f.local_contrast
        );
    }
    if let Some(s) = &r.scene {
        let a = s.normal_angle_deg.map(|a| optional(a, 1));
        line += &format!(
            "  normals {}°/{}°/{}°  plants {:.0} %  sky {:.0} %  classes {}",
            a[0],
            a[1],
            a[2],
            100.0 * s.plant_cover,
            100.0 * s.sky_share,
            s.classes_seen
        );
    }
    line
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_flat_image_has_no_spread_gradient_or_contrast() {
        let f = image_figures(&[100.0; 64 * 36], 64, 36);
        assert!((f.mean_luma - 100.0).abs() < 1e-9);
        assert_eq!((f.luma_spread, f.gradient_energy, f.local_contrast), (0.0, 0.0, 0.0));
    }

    #[test]
    fn stripes_have_the_spread_and_gradient_they_were_drawn_with() {
        // Columns alternating 50 and 150: spread 50, every horizontal step 100 (energy 100^2 /
        // pixel pair, vertical steps 0), and a 7x7 window holds 3 or 4 of each.
        let (w, h) = (32, 16);
        let img: Vec<f64> = (0..w * h).map(|i| if (i % w) % 2 == 0 { 50.0 } else { 150.0 }).collect();
        let f = image_figures(&img, w, h);
        assert!((f.mean_luma - 100.0).abs() < 1e-9 && (f.luma_spread - 50.0).abs() < 1e-9, "{f:?}");
        assert!((f.gradient_energy - 10_000.0).abs() < 1e-6, "{f:?}");
        let expected = 50.0 * (48.0f64 / 49.0).sqrt();
        assert!((f.local_contrast - expected).abs() < 1e-6, "{f:?}");
    }

    #[test]
    fn normal_angles_see_a_crease_and_skip_the_sky() {
        // Left half faces +z, right half is tilted 30 degrees; the top row is sky.
        let (w, h) = (40, 10);
        let tilted = [30f64.to_radians().sin(), 0.0, 30f64.to_radians().cos()];
        let normals: Vec<[f64; 3]> = (0..w * h)
            .map(|i| match (i % w, i / w) {
                (_, 0) => [0.0; 3],
                (x, _) if x < w / 2 => [0.0, 0.0, 1.0],
                _ => tilted,
            })
            .collect();
        assert_eq!(median_normal_angle(&normals, w, h, 1), Some(0.0), "most pairs lie on one plane");
        // 16 px apart horizontally, 16 of the 24 pairs per row that fit cross the crease; no
        // vertical pair fits in 10 rows.
        let a = median_normal_angle(&normals, w, h, 16).unwrap();
        assert!((a - 30.0).abs() < 1e-6, "{a}");
        assert_eq!(median_normal_angle(&vec![[0.0; 3]; 16], 4, 4, 1), None, "all sky");
    }
}
