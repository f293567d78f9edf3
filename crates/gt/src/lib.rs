//! Exact ground truth from the composed stage (supplement §3.2), computed from the geometry
//! itself, never from a renderer's passes: depth, normals, instance and semantic
//! segmentation, occlusion boundaries, forward flow, camera intrinsics and extrinsics.
//!
//! Works on any USD stage with a camera: the camera and resolution come from the stage's
//! UsdRenderSettings when it has them.

mod camera;
mod colour;
mod frame;
mod infinigen;
mod jobs;
mod media;
mod output;
mod raster;
mod scene;

use std::path::{Path, PathBuf};
use std::time::Instant;

pub use camera::Camera;
pub use frame::{Flow, Frame, FrameOptions, Hit, plane_normal};
pub use media::{DensityGrid, Media, SKY_RANGE};
pub use raster::{VisBuffer, rasterize, rasterize_with};
pub use scene::{Instance, InstancerObject, MeshObject, Object, Prototype, Scene, Shape, class_id, object_id};

use strata_usd::ComposedStage;

/// The `[gt]` section of a preset: what `strata generate` computes.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize, strata_core::preset::Params)]
#[serde(deny_unknown_fields, default)]
#[params(rules = Self::rules)]
pub struct GtParams {
    /// samples per pixel side for occlusion boundaries
    #[param(range = 1..=8, default = 2)]
    pub supersampling: i64,
    /// window side of the depth-fitted normals, pixels
    #[param(range = 3..=31, default = 5, unit = "px")]
    pub normal_window: i64,
    /// Strata's EXRs uncompressed: about 5x the disk, 0.4 s less CPU per 1080p frame
    #[param(default = false)]
    pub uncompressed_exr: bool,
}

impl GtParams {
    fn rules(&self, v: &mut dyn strata_core::preset::Visitor) {
        v.rule("normal_window", self.normal_window % 2 == 1, "an odd normal_window");
    }
}

impl From<&GtParams> for GtOptions {
    fn from(p: &GtParams) -> GtOptions {
        GtOptions {
            frame: FrameOptions { supersampling: p.supersampling as usize, normal_window: p.normal_window as usize },
            exr_compression: if p.uncompressed_exr {
                strata_imagefiles::ExrCompression::None
            } else {
                strata_imagefiles::ExrCompression::Zip
            },
            ..GtOptions::default()
        }
    }
}

#[derive(Clone, Debug, Default)]
pub struct GtOptions {
    pub frame: FrameOptions,
    /// Camera prim to use when the stage's render settings name none.
    pub camera: Option<String>,
    /// Image size when the stage's render settings give none (or to override them).
    pub resolution: Option<(usize, usize)>,
    /// A second camera this far to the right (metres), written as camera_1: an ad-hoc rig
    /// for stages whose render settings name no partner (an error when they do).
    pub stereo_baseline: Option<f64>,
    /// Frames to compute; `None`: the stage's time range.
    pub frames: Option<(i64, i64)>,
    /// Particles (rain, snow, dust) as objects in depth, normals and segmentation; by default
    /// they are left out there and only their mask is written.
    pub particles: bool,
    /// The folder that gets Infinigen's `frames/` tree (a scene folder, so that it is also an
    /// Infinigen scene folder); `None`: the output folder.
    pub infinigen_root: Option<PathBuf>,
    /// How Strata's EXRs are stored (ZIP unless asked otherwise).
    pub exr_compression: strata_imagefiles::ExrCompression,
}

#[derive(Debug, thiserror::Error)]
pub enum GtError {
    #[error(transparent)]
    Usd(#[from] strata_usd::UsdError),
    #[error(transparent)]
    File(#[from] strata_imagefiles::FileError),
    #[error("{0}")]
    Input(String),
}

/// What a run did, for the manifest and the CLI.
#[derive(Clone, Debug, serde::Serialize)]
pub struct GtReport {
    pub camera: String,
    pub resolution: (usize, usize),
    pub frames: Vec<i64>,
    pub cameras: usize,
    pub objects: usize,
    pub triangles: usize,
    pub load_seconds: f64,
    pub compute_seconds: f64,
    pub write_seconds: f64,
    pub supersampling: usize,
}

/// Computes ground truth for the stage at `stage_path` into `out` (Strata's files) and
/// `options.infinigen_root` (Infinigen's `frames/`).
pub fn run(stage_path: &Path, out: &Path, options: &GtOptions) -> Result<GtReport, GtError> {
    let started = Instant::now();
    let stage = ComposedStage::open(stage_path)?;
    let settings = stage.render_resolution()?;
    let cameras = stage.cameras()?;
    let camera_path = options
        .camera
        .clone()
        .or_else(|| settings.as_ref().map(|s| s.camera.clone()).filter(|c| !c.is_empty()))
        .or_else(|| cameras.first().map(|c| c.path.clone()))
        .ok_or_else(|| GtError::Input(format!("{}: the stage has no camera", stage_path.display())))?;
    // The stage's own rig: its render products' cameras after the main one (a stereo partner).
    let partners: Vec<String> = settings
        .as_ref()
        .filter(|s| s.camera == camera_path || s.product_cameras.first() == Some(&camera_path))
        .map(|s| s.product_cameras.iter().filter(|c| **c != camera_path).cloned().collect())
        .unwrap_or_default();
    if let (Some(b), Some(partner)) = (options.stereo_baseline, partners.first()) {
        return Err(GtError::Input(format!(
            "{}: --stereo-baseline {b}: the stage already has a stereo partner ({partner}); leave the flag out",
            stage_path.display()
        )));
    }
    let rig_paths: Vec<String> = std::iter::once(camera_path.clone()).chain(partners).collect();
    if let Some(missing) = rig_paths.iter().find(|p| !cameras.iter().any(|c| &c.path == *p)) {
        return Err(GtError::Input(format!("{}: no camera at {missing}", stage_path.display())));
    }
    let resolution =
        options.resolution.or(settings.map(|s| (s.width as usize, s.height as usize))).ok_or_else(|| {
            GtError::Input(format!(
                "{}: the stage has no UsdRenderSettings resolution; pass --resolution WxH",
                stage_path.display()
            ))
        })?;
    let frames: Vec<i64> = match options.frames {
        Some((a, b)) => (a..=b).collect(),
        None => {
            let (a, b) = stage.time_range()?;
            (a.round() as i64..=b.round() as i64).collect()
        }
    };

    let mut report = GtReport {
        camera: camera_path.clone(),
        resolution,
        frames: frames.clone(),
        cameras: rig_paths.len() + usize::from(options.stereo_baseline.is_some()),
        objects: 0,
        triangles: 0,
        load_seconds: 0.0,
        compute_seconds: 0.0,
        write_seconds: 0.0,
        supersampling: options.frame.supersampling,
    };
    let load = |t: f64| -> Result<(Scene, Vec<Camera>), GtError> {
        let scene = Scene::load(&stage, t, options.particles)?;
        let at_t = stage.cameras_at(Some(t))?;
        let mut rig: Vec<Camera> = rig_paths
            .iter()
            .map(|path| {
                let cam = at_t.iter().find(|c| &c.path == path).expect("checked above");
                Camera::from_stage(cam, resolution.0, resolution.1)
            })
            .collect();
        if let Some(b) = options.stereo_baseline {
            rig.push(rig[0].shifted_right(b));
        }
        Ok((scene, rig))
    };
    let mut writer =
        output::Writer::new(out, options.infinigen_root.as_deref().unwrap_or(out), options.exr_compression);
    let mut current = load(frames[0] as f64)?;
    // A stage without time samples looks the same at every frame: flow is zero, and the
    // frames need loading only once.
    let animated = stage.is_animated()?;
    report.load_seconds += started.elapsed().as_secs_f64();
    for (k, &frame) in frames.iter().enumerate() {
        let t0 = Instant::now();
        // Flow looks one frame ahead, also past the last frame of the range.
        let next = if animated { Some(load(frame as f64 + 1.0)?) } else { None };
        // Once per frame, for every camera of the rig: cloud grids are read from their files.
        let media = media::Media::load(&stage, frame as f64)?;
        let has_media = media.has_volumes() || !media.particles.is_empty();
        report.load_seconds += t0.elapsed().as_secs_f64();
        let (scene, rig) = &current;

        report.objects = report.objects.max(scene.objects.len());
        report.triangles = report.triangles.max(scene.triangle_count());
        let t1 = Instant::now();
        let mut views = Vec::with_capacity(rig.len());
        for (c, camera) in rig.iter().enumerate() {
            let gt = Frame::compute(scene, camera, &options.frame);
            let flow = match &next {
                Some((next_scene, next_rig)) => gt.flow(scene, camera, next_scene, &next_rig[c]),
                None => gt.still(),
            };
            let channels = has_media
                .then(|| (media.optical_depth(camera, &gt.range), media.precipitation_mask(camera, &gt.depth)));
            views.push((camera, gt, flow, channels));
        }
        report.compute_seconds += t1.elapsed().as_secs_f64();
        let t2 = Instant::now();
        let files: Vec<_> = views.iter().map(|(camera, gt, flow, _)| (*camera, gt, flow)).collect();
        writer.frame(scene, &files, frame)?;
        for (c, (_, gt, _, channels)) in views.iter().enumerate() {
            if let Some((optical_depth, mask)) = channels {
                writer.media(c, frame, gt.width, gt.height, optical_depth, mask)?;
            }
        }
        report.write_seconds += t2.elapsed().as_secs_f64();
        if let Some(next) = next.filter(|_| k + 1 < frames.len()) {
            current = next;
        }
    }
    let t3 = Instant::now();
    writer.finish(&relative_to(stage_path, out))?;
    report.write_seconds += t3.elapsed().as_secs_f64();
    Ok(report)
}

/// `path` as seen from folder `from` when they share a parent (`../scene.usda`), so that the
/// output names its stage without an absolute path; otherwise `path` as given.
fn relative_to(path: &Path, from: &Path) -> String {
    match (path.parent(), from.parent(), path.file_name()) {
        (Some(a), Some(b), Some(name)) if a == b => format!("../{}", name.to_string_lossy()),
        _ => path.display().to_string(),
    }
}

/// The scene folder of a scene folder or a stage file: where Infinigen's `frames/` goes.
pub fn scene_folder(target: &Path) -> PathBuf {
    if target.is_dir() { target.to_owned() } else { target.parent().unwrap_or(Path::new(".")).to_owned() }
}

/// Where `strata gt` writes Strata's own files for a scene folder or a stage file.
pub fn default_output(target: &Path) -> PathBuf {
    scene_folder(target).join("gt")
}
