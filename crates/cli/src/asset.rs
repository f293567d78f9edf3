//! `strata asset GENERATOR`: one generator's assets alone, for looking at them. K seeds stand
//! in a grid on a neutral grey ground (albedo 0.18) under a sun and a physical sky; the scene
//! is written like any Strata scene (root layer, one studio layer, the asset layers) and
//! rendered with Cycles into a contact sheet.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use glam::{DVec3, Vec3};
use strata_core::Seed;
use strata_plants::Detail;
use strata_usd::{CameraSpec, LayerWriter, PreviewMaterial, Value, Xform};

use crate::render::studio_render;
use crate::{Failure, creature_studio, parse_frames, parse_resolution};

pub const STUDIO: &str = "layers/studio.usda";
const CAMERA: &str = "/World/Camera";
pub const SETTINGS: &str = "/Render/Settings";

#[derive(clap::Args)]
pub(crate) struct Args {
    generator: String,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// How many seeds (seed, seed + 1, ...).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=64))]
    count: u32,
    /// Output folder [default: out/asset-GENERATOR].
    #[arg(long)]
    out: Option<PathBuf>,
    #[arg(long, default_value_t = 32, value_parser = clap::value_parser!(u32).range(1..=65536))]
    samples: u32,
    #[arg(long, value_parser = parse_resolution, default_value = "960x540")]
    resolution: (u32, u32),
    /// Write the layers only.
    #[arg(long)]
    no_render: bool,
    /// Denoise the sheet with OpenImageDenoise.
    #[arg(long)]
    denoise: bool,
    /// Creatures only: frames START:END of their gait (rendered as preview.gif).
    #[arg(long, value_parser = parse_frames)]
    frames: Option<(i64, i64)>,
}

pub(crate) fn run(args: Args) -> Result<ExitCode, Failure> {
    let Args { generator, seed, count, out, samples, resolution, no_render, denoise, frames } = args;
    let templates = creature_studio::templates(&generator);
    if templates.is_none() {
        strata_stage_scatter::find(&generator)
            .map_err(|e| Failure(format!("{e}; or a creature template ({}), or `creatures`", creature_names()), 2))?;
        if frames.is_some() {
            return Err(Failure(format!("--frames: `{generator}` is not a creature"), 2));
        }
    }
    let out = out.unwrap_or_else(|| PathBuf::from(format!("out/asset-{generator}")));
    let request = AssetRequest { generator: &generator, seed, count, out: out.clone(), resolution };
    let made = match &templates {
        Some(t) => creature_studio::write_studio(&request, t, frames.unwrap_or((1, 1))),
        None => write_studio(&request),
    }
    .map_err(|e| Failure(e, 1))?;
    for m in &made {
        println!("asset     {}  {} triangles, {:.2} m tall, {:.3} s", m.layer, m.triangles, m.height, m.seconds);
    }
    if !no_render {
        let report = strata_render::render(&out, &studio_render(samples, resolution, denoise))?;
        // A walk is its frames as preview.gif; a still, preview.png.
        let image = report.get("preview_gif").and_then(|v| v.as_str()).unwrap_or("preview.png");
        let sheet = sheet_path(&out, &generator).with_extension(Path::new(image).extension().unwrap_or_default());
        std::fs::copy(out.join("render").join(image), &sheet)?;
        println!("sheet     {}", sheet.display());
    }
    Ok(ExitCode::SUCCESS)
}

fn creature_names() -> String {
    strata_creatures::Template::ALL.iter().map(|t| t.name()).collect::<Vec<_>>().join(", ")
}

pub struct AssetRequest<'a> {
    pub generator: &'a str,
    pub seed: u64,
    pub count: u32,
    pub out: PathBuf,
    pub resolution: (u32, u32),
}

/// One generated asset: its layer, size and cost.
pub struct Made {
    pub layer: String,
    pub triangles: usize,
    pub seconds: f64,
    pub height: f32,
}

/// Writes the assets and the studio scene; returns what was made. The caller renders it.
pub fn write_studio(req: &AssetRequest) -> Result<Vec<Made>, String> {
    let g = strata_stage_scatter::find(req.generator)?;
    std::fs::create_dir_all(req.out.join("assets")).map_err(|e| format!("{}: {e}", req.out.display()))?;
    let fail = |e: strata_usd::UsdError| e.to_string();
    let mut made = Vec::new();
    let mut boxes = Vec::new();
    for k in 0..req.count {
        let seed = Seed(req.seed + u64::from(k));
        let start = Instant::now();
        let plant = g.generate(seed, Detail::Near);
        let seconds = start.elapsed().as_secs_f64();
        let (lo, hi) = plant.bounds().ok_or_else(|| format!("{}: seed {} made no geometry", g.name(), seed.0))?;
        let layer = format!("assets/{}_{}.usdc", g.name(), seed.0);
        let w = LayerWriter::new(&req.out.join(&layer), 24.0).map_err(fail)?;
        let files = (req.out.as_path(), std::path::Path::new(&layer));
        let mut bakes = strata_pipeline::looks::BakeStats::default();
        let origin = strata_stage_scatter::AssetOrigin { seed, material: None, preset_section: "" };
        strata_stage_scatter::write_plant_asset(&w, files, g.as_ref(), &plant, &origin, &mut bakes)?;
        w.save().map_err(fail)?;
        made.push(Made { layer, triangles: plant.triangle_count(), seconds, height: hi.z - lo.z });
        boxes.push((lo, hi));
    }

    // A row of cells as wide as the widest asset, seen from the south; more than six make a
    // grid, each row shifted by half a cell so that the rows behind show between.
    let columns = if req.count <= 6 { req.count } else { f64::from(req.count).sqrt().ceil() as u32 }.max(1);
    let rows = req.count.div_ceil(columns);
    let cell = boxes.iter().map(|(lo, hi)| (hi - lo).truncate().max_element()).fold(0.1f32, f32::max) * 1.25;
    let tallest = boxes.iter().map(|(lo, hi)| hi.z - lo.z).fold(0.05f32, f32::max);
    let w = LayerWriter::new(&req.out.join(STUDIO), 24.0).map_err(fail)?;
    w.define("/World", "Xform", None).map_err(fail)?;
    w.define("/World/Assets", "Xform", None).map_err(fail)?;
    for (k, ((lo, hi), m)) in boxes.iter().zip(&made).enumerate() {
        let (col, row) = (k as u32 % columns, k as u32 / columns);
        let centre = 0.5 * (*lo + *hi);
        let shift = if row % 2 == 1 { 0.5 } else { 0.0 };
        let at = DVec3::new(
            f64::from((col as f32 + shift - 0.5 * (columns - 1) as f32) * cell - centre.x),
            f64::from((row as f32 - 0.5 * (rows - 1) as f32) * cell - centre.y),
            f64::from(-lo.z.min(0.0)),
        );
        let path = format!("/World/Assets/{}_{k}", g.name());
        w.define(&path, "Xform", None).map_err(fail)?;
        w.xform(&path, &Xform { translate: at, rotate_xyz_deg: Vec3::ZERO, scale: None }).map_err(fail)?;
        w.reference(&path, &format!("../{}", m.layer), false).map_err(fail)?;
    }
    studio_ground(&w, (columns.max(rows) as f32 + 2.0) * cell * 40.0)?;

    let span = (columns as f32 * cell, rows as f32 * cell);
    studio_view(&w, span, tallest, req.resolution, 25.0)?;
    w.save().map_err(fail)?;
    strata_usd::write_root(&req.out.join("scene.usda"), &[STUDIO.to_owned()], 24.0, (0.0, 0.0), Some(SETTINGS))
        .map_err(fail)?;
    Ok(made)
}

/// Neutral grey ground (albedo 0.18) `extent` metres each way: far past the frame, so the
/// camera sees no edge (and no sky below the horizon).
pub fn studio_ground(w: &LayerWriter, extent: f32) -> Result<(), String> {
    let fail = |e: strata_usd::UsdError| e.to_string();
    let ground = strata_mesh::height_grid((-extent, -extent), (2.0 * extent, 2.0 * extent), (1, 1), |_, _| -0.01);
    w.mesh("/World/Ground", &ground).map_err(fail)?;
    w.semantic_label("/World/Ground", "terrain").map_err(fail)?;
    let grey = PreviewMaterial {
        diffuse: Vec3::splat(0.18),
        roughness: 0.9,
        metallic: 0.0,
        emissive: Vec3::ZERO,
        color_primvar: None,
        textures: None,
    };
    w.define("/World/Looks", "Scope", None).map_err(fail)?;
    w.preview_material("/World/Looks/Grey", &grey).map_err(fail)?;
    w.bind_material("/World/Ground", "/World/Looks/Grey").map_err(fail)
}

/// The studio's camera (framing `span` metres of ground and `tallest` metres of height from
/// the south, `pitch_deg` down, a 40 degree lens), its render settings, and a sun from the
/// south-west 40 degrees up under a physical sky that agrees with it.
pub fn studio_view(
    w: &LayerWriter,
    span: (f32, f32),
    tallest: f32,
    (width, height): (u32, u32),
    pitch_deg: f64,
) -> Result<(), String> {
    let fail = |e: strata_usd::UsdError| e.to_string();
    let hfov = 40f64.to_radians();
    let vfov = 2.0 * ((0.5 * hfov).tan() * f64::from(height) / f64::from(width)).atan();
    let pitch = pitch_deg.to_radians();
    let (span_x, span_y) = (f64::from(span.0), f64::from(span.1));
    let fit_w = 0.5 * span_x / (0.5 * hfov).tan();
    let fit_h = 0.5 * (f64::from(tallest) * pitch.cos() + span_y * pitch.sin()) / (0.5 * vfov).tan();
    let distance = 1.15 * fit_w.max(fit_h) + 0.5 * span_y;
    let target = DVec3::new(0.0, 0.0, 0.45 * f64::from(tallest));
    let eye = target + DVec3::new(0.0, -pitch.cos(), pitch.sin()) * distance;
    let sensor = 36.0;
    let camera = CameraSpec {
        focal_length_mm: sensor / (2.0 * (0.5 * hfov).tan()),
        horizontal_aperture_mm: sensor,
        vertical_aperture_mm: sensor * f64::from(height) / f64::from(width),
        near: 0.01,
        far: 10_000.0,
        focus_distance: 0.0,
    };
    w.define(CAMERA, "Camera", None).map_err(fail)?;
    w.camera(CAMERA, &camera).map_err(fail)?;
    let rotate = Vec3::new(90.0 - pitch_deg as f32, 0.0, 0.0);
    w.xform(CAMERA, &Xform { translate: eye, rotate_xyz_deg: rotate, scale: None }).map_err(fail)?;
    w.define("/Render", "Scope", None).map_err(fail)?;
    w.render_settings(SETTINGS, CAMERA, width, height).map_err(fail)?;

    let (elevation, azimuth) = (40.0f32, 240.0f32);
    let sun = "/World/Sun";
    w.define(sun, "DistantLight", None).map_err(fail)?;
    w.distant_light(sun, 3.0, 0.53, Vec3::ONE).map_err(fail)?;
    let turn = Vec3::new(90.0 - elevation, 0.0, azimuth + 90.0);
    w.xform(sun, &Xform { translate: DVec3::ZERO, rotate_xyz_deg: turn, scale: None }).map_err(fail)?;
    let sky_path = "/World/Sky";
    w.define(sky_path, "DomeLight", None).map_err(fail)?;
    w.dome_light(sky_path, 1.0, Vec3::ONE).map_err(fail)?;
    let sky = [
        ("strata:sky:model".to_owned(), Value::Token("multipleScattering".into())),
        ("strata:sky:sunElevation".to_owned(), Value::Float(elevation)),
        ("strata:sky:sunAzimuth".to_owned(), Value::Float(azimuth)),
        ("strata:sky:sunAngularDiameter".to_owned(), Value::Float(0.53)),
        ("strata:sky:sunIntensity".to_owned(), Value::Float(1.0)),
        ("strata:sky:sunDisc".to_owned(), Value::Bool(false)),
    ];
    w.apply_api(sky_path, "StrataSkyAPI", &sky, &[("strata:sky:sun", sun)]).map_err(fail)
}

/// Where the contact sheet ends up.
pub fn sheet_path(out: &Path, generator: &str) -> PathBuf {
    out.join(format!("{generator}.png"))
}
