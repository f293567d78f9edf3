//! The second renderer: Mitsuba 3 in its own process (`.venv-mitsuba`, made by
//! `scripts/bootstrap`), running `render/strata_mitsuba`, which translates the composed stage
//! through usd-core as a USD importer would. Output: `<stage folder>/render-mitsuba/`
//! (`preview.png`, `image.exr`, `depth.exr`, `render.json`).

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::{RenderError, from_env, locations, process, venv_python};

/// Where a Mitsuba render goes, beside the stage.
pub const MITSUBA_DIR: &str = "render-mitsuba";

/// Which Mitsuba variant renders.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MitsubaVariant {
    /// scalar_rgb for stages that instance geometry (Mitsuba's JIT variants trace each
    /// instance), else cuda_ad_rgb where a GPU is present, else llvm_ad_rgb.
    Auto,
    /// The CPU: as `Auto` without the GPU.
    Cpu,
    /// GPU (cuda_ad_rgb).
    Cuda,
}

impl MitsubaVariant {
    fn arg(self) -> &'static str {
        match self {
            MitsubaVariant::Auto => "auto",
            MitsubaVariant::Cpu => "cpu",
            MitsubaVariant::Cuda => "cuda",
        }
    }
}

#[derive(Clone, Debug)]
pub struct MitsubaOptions {
    pub samples: u32,
    /// Image size; `None`: the stage's render settings (else 1920x1080).
    pub resolution: Option<(u32, u32)>,
    pub seed: u64,
    /// The time code rendered; `None`: the stage's start.
    pub frame: Option<i64>,
    pub variant: MitsubaVariant,
}

/// The Mitsuba environment: `STRATA_VENV_MITSUBA` or the source tree's `.venv-mitsuba`.
fn mitsuba_venv() -> PathBuf {
    from_env("STRATA_VENV_MITSUBA", ".venv-mitsuba")
}

/// Renders `stage` into `out` and returns Mitsuba's report (`render.json`) and what it could
/// not translate (its one `mitsuba: untranslated: ...` line, if any).
pub fn render_mitsuba(
    stage: &Path,
    out: &Path,
    options: &MitsubaOptions,
) -> Result<(serde_json::Value, Option<String>), RenderError> {
    let python = venv_python(&mitsuba_venv())?;
    if !stage.is_file() {
        return Err(RenderError::Failed(format!("{}: no such stage", stage.display())));
    }
    let (blender_venv, render_dir) = locations();
    let mut cmd = Command::new(&python);
    cmd.env("PYTHONPATH", &render_dir).args(["-m", "strata_mitsuba"]).arg(stage).arg("--out").arg(out);
    cmd.args(["--samples", &options.samples.to_string(), "--seed", &options.seed.to_string()]);
    cmd.args(["--variant", options.variant.arg()]);
    if let Some((w, h)) = options.resolution {
        cmd.args(["--resolution", &format!("{w}x{h}")]);
    }
    if let Some(frame) = options.frame {
        cmd.args(["--frame", &frame.to_string()]);
    }
    // The physical sky is baked by Blender's sky model (render/strata_sky_bake.py).
    cmd.arg("--blender-python").arg(blender_venv.join("bin/python"));
    cmd.arg("--blender-script").arg(render_dir.join("strata_sky_bake.py"));
    let stderr = process::run(&mut cmd, "mitsuba", "mitsuba: error:")?;
    let untranslated = stderr.lines().find(|l| l.starts_with("mitsuba: untranslated:")).map(str::to_owned);
    let report = out.join("render.json");
    let text =
        std::fs::read_to_string(&report).map_err(|e| RenderError::Failed(format!("{}: {e}", report.display())))?;
    let report = serde_json::from_str(&text).map_err(|e| RenderError::Failed(format!("{}: {e}", report.display())))?;
    Ok((report, untranslated))
}
