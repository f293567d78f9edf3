//! The render step: Blender Cycles in its own process (`.venv-blender`, `render/`), never in
//! this one, because Blender's USD and usd-core's cannot share a process. Progress lines
//! from Blender (`progress <fraction> <message>`) are relayed to a progress bar.

use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use strata_core::progress::Progress;

mod preview;
mod vdb;
pub use preview::{read_rgba, write_preview_gif};
pub use vdb::{DenseVdb, VdbGrid, VdbGridInfo, VdbReport, read_vdb_dense, vdb_info, write_vdb};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Device {
    Cpu,
    Cuda,
    Optix,
}

impl Device {
    pub fn name(self) -> &'static str {
        match self {
            Device::Cpu => "cpu",
            Device::Cuda => "cuda",
            Device::Optix => "optix",
        }
    }
}

#[derive(Clone, Debug)]
pub struct RenderOptions {
    /// Samples per pixel; `None` keeps the render program's default.
    pub samples: Option<u32>,
    /// Image size; `None` uses the stage's render settings.
    pub resolution: Option<(u32, u32)>,
    pub device: Device,
    /// Cycles' sampling seed.
    pub seed: u64,
    /// Adaptive sampling noise threshold; `Some(0.0)` turns adaptive sampling off.
    pub adaptive_threshold: Option<f64>,
    /// Denoise with OpenImageDenoise.
    pub denoise: bool,
    /// Frame range; `None`: the stage's.
    pub frames: Option<(i64, i64)>,
    /// Render through the UsdPreviewSurface fallback only, with Strata's shaders off, as a
    /// renderer that does not know Strata sees the stage; written to `render-preview-surface/`.
    pub preview_surface: bool,
    /// Materials (prim paths) to render through their UsdPreviewSurface fallback: those the
    /// library rejects.
    pub fallback_materials: Vec<String>,
    /// Render every camera of the stage's render products (a stereo pair) and write each
    /// into `<scene>/frames/Image/camera_<i>/Image_0_0_<frame>_<i>.png`, Infinigen's layout.
    pub camera_images: bool,
}

/// Where [`RenderOptions::camera_images`] go, under the scene folder.
pub const CAMERA_IMAGES: &str = "frames/Image";

#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error("{0}")]
    Environment(String),
    #[error("render: {0}")]
    Failed(String),
    /// Writing or reading an OpenVDB file (`render/strata_vdb.py`).
    #[error("vdb: {0}")]
    Vdb(String),
}

/// Where the Blender side lives: `STRATA_VENV_BLENDER` or the source tree's `.venv-blender`,
/// and `STRATA_RENDER_DIR` or the source tree's `render/` (a long run can pin a copy of the
/// scripts while the tree changes).
fn locations() -> (PathBuf, PathBuf) {
    let root = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."));
    let from_env =
        |name: &str, default: &str| std::env::var_os(name).map(PathBuf::from).unwrap_or_else(|| root.join(default));
    (from_env("STRATA_VENV_BLENDER", ".venv-blender"), from_env("STRATA_RENDER_DIR", "render"))
}

/// The Blender environment's Python and the path of `render/<program>`, or the error that
/// says to bootstrap.
fn blender_program(program: &str) -> Result<(PathBuf, PathBuf), RenderError> {
    let (venv, render_dir) = locations();
    let python = venv.join("bin/python");
    if !python.is_file() {
        return Err(RenderError::Environment(format!(
            "Python environment {} is missing: run scripts/bootstrap",
            venv.display()
        )));
    }
    Ok((python, render_dir.join(program)))
}

/// Renders `scene_dir/scene.usda` into `scene_dir/render/` and returns Blender's report
/// (`render/render.json`: settings, timings, peak memory, passes).
pub fn render(scene_dir: &Path, options: &RenderOptions) -> Result<serde_json::Value, RenderError> {
    let (python, program) = blender_program("strata_render.py")?;
    let scene = scene_dir.join("scene.usda");
    if !scene.is_file() {
        return Err(RenderError::Failed(format!("{}: no such scene", scene.display())));
    }
    let out = scene_dir.join(if options.preview_surface { "render-preview-surface" } else { "render" });
    let mut cmd = Command::new(&python);
    cmd.arg(&program).arg(&scene).arg("--out").arg(&out);
    cmd.args(["--device", options.device.name(), "--seed", &options.seed.to_string()]);
    if let Some(samples) = options.samples {
        cmd.args(["--samples", &samples.to_string()]);
    }
    if let Some((w, h)) = options.resolution {
        cmd.args(["--resolution", &format!("{w}x{h}")]);
    }
    if let Some(t) = options.adaptive_threshold {
        cmd.args(["--adaptive-threshold", &t.to_string()]);
    }
    cmd.args(["--denoiser", if options.denoise { "oidn" } else { "none" }]);
    if let Some((a, b)) = options.frames {
        cmd.args(["--frames", &format!("{a}:{b}")]);
    }
    if options.preview_surface {
        cmd.arg("--preview-surface");
    }
    for prim in &options.fallback_materials {
        cmd.args(["--fallback", prim]);
    }
    if options.camera_images && !options.preview_surface {
        cmd.arg("--image-dir").arg(scene_dir.join(CAMERA_IMAGES));
    }
    let mut child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| RenderError::Failed(format!("cannot start {}: {e}", python.display())))?;

    // Drain stderr on its own thread so a chatty Blender cannot block on a full pipe.
    let mut stderr = child.stderr.take().expect("piped");
    let errors = std::thread::spawn(move || {
        let mut text = String::new();
        let _ = stderr.read_to_string(&mut text);
        text
    });
    let progress = Progress::new("render", 1000);
    for line in BufReader::new(child.stdout.take().expect("piped")).lines().map_while(Result::ok) {
        match parse_progress(&line) {
            Some((fraction, message)) => {
                progress.set(fraction, message);
            }
            None => println!("{line}"),
        }
    }
    progress.finish();
    let status = child.wait().map_err(|e| RenderError::Failed(e.to_string()))?;
    let errors = errors.join().unwrap_or_default();
    if !status.success() {
        return Err(RenderError::Failed(failure_line(&errors)));
    }
    let report = out.join("render.json");
    let text =
        std::fs::read_to_string(&report).map_err(|e| RenderError::Failed(format!("{}: {e}", report.display())))?;
    let mut report: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| RenderError::Failed(format!("{}: {e}", report.display())))?;
    if let Some(gif) = write_preview_gif(&out, &report)? {
        report["preview_gif"] = gif.file_name().map(|n| n.to_string_lossy().into_owned()).into();
    }
    Ok(report)
}

/// `progress 0.25 rendering` -> (0.25, "rendering").
fn parse_progress(line: &str) -> Option<(f64, &str)> {
    let rest = line.strip_prefix("progress ")?;
    let (fraction, message) = rest.split_once(' ').unwrap_or((rest, ""));
    fraction.parse::<f64>().ok().filter(|f| (0.0..=1.0).contains(f)).map(|f| (f, message))
}

/// The one line that says what went wrong: Blender's own `render: error:` line if it wrote
/// one, else the last line it printed.
fn failure_line(stderr: &str) -> String {
    error_line(stderr, "render: error:")
}

/// The last line of `stderr` that starts with `prefix`, without it, else the last line.
fn error_line(stderr: &str, prefix: &str) -> String {
    let lines: Vec<&str> = stderr.lines().map(str::trim).filter(|l| !l.is_empty()).collect();
    let chosen = lines.iter().rev().find(|l| l.starts_with(prefix)).or(lines.last());
    chosen.map_or("Blender exited with an error and said nothing".to_owned(), |l| {
        l.trim_start_matches(prefix).trim().to_owned()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn progress_lines_parse() {
        assert_eq!(parse_progress("progress 0.5 rendering sample 4/8"), Some((0.5, "rendering sample 4/8")));
        assert_eq!(parse_progress("progress 1"), Some((1.0, "")));
        assert_eq!(parse_progress("progress 1.5 no"), None);
        assert_eq!(parse_progress("Fra:1 Mem:12M"), None);
    }

    #[test]
    fn failure_prefers_blenders_own_error_line() {
        let text = "Read blend\nrender: error: scene.usda: no camera\nwarning: something\n";
        assert_eq!(failure_line(text), "scene.usda: no camera");
        assert_eq!(failure_line("a\nlast words\n"), "last words");
        assert!(failure_line("").contains("said nothing"));
    }
}
