//! The render step: Blender Cycles in its own process (`.venv-blender`, `render/`), never in
//! this one, because Blender's USD and usd-core's cannot share a process; Mitsuba 3, the
//! second renderer, likewise (`.venv-mitsuba`, `render/strata_mitsuba`, [`mitsuba`]). Progress
//! lines from either (`progress <fraction> <message>`) are relayed to a progress bar.

use std::path::{Path, PathBuf};
use std::process::Command;

pub mod mitsuba;
mod preview;
mod process;
mod vdb;
pub use mitsuba::{MITSUBA_DIR, MitsubaOptions, MitsubaVariant, render_mitsuba};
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
    (from_env("STRATA_VENV_BLENDER", ".venv-blender"), from_env("STRATA_RENDER_DIR", "render"))
}

/// `name`'s path from the environment, else `default` under the source tree.
fn from_env(name: &str, default: &str) -> PathBuf {
    let root = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."));
    std::env::var_os(name).map(PathBuf::from).unwrap_or_else(|| root.join(default))
}

/// `venv`'s Python, or the error that says to bootstrap.
fn venv_python(venv: &Path) -> Result<PathBuf, RenderError> {
    let python = venv.join("bin/python");
    if !python.is_file() {
        return Err(RenderError::Environment(format!(
            "Python environment {} is missing: run scripts/bootstrap",
            venv.display()
        )));
    }
    Ok(python)
}

/// The Blender environment's Python and the path of `render/<program>`, or the error that
/// says to bootstrap.
fn blender_program(program: &str) -> Result<(PathBuf, PathBuf), RenderError> {
    let (venv, render_dir) = locations();
    Ok((venv_python(&venv)?, render_dir.join(program)))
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
    process::run(&mut cmd, "render", "render: error:")?;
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
