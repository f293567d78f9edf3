//! Clouds: the preset's genus over a square of sky centred on the camera, voxelised and written
//! as an OpenVDB fog volume, authored as a `UsdVol.Volume` naming that file.

use glam::Vec2;
use strata_core::Seed;
use strata_pipeline::{StageContext, StageError};
use strata_usd::tokens;
use strata_usd::{LayerWriter, StageCamera, UsdError, Value};
use strata_weather::{CloudField, voxelize};

use crate::CloudsParams;

pub const CLOUDS_PATH: &str = "/World/Weather/Clouds";
/// The one cloud volume (a whole genus over the sky is one field).
pub const CLOUD_NAME: &str = "Cloud_0";
/// Relative to the scene folder; the layer names it relative to `layers/`.
pub const CLOUD_FILE: &str = "assets/weather/cloud_0.vdb";

/// A cloud volume written to its VDB file.
pub struct Made {
    pub active_voxels: u64,
    pub bytes: u64,
    pub voxel_size: f32,
}

/// Voxelises the clouds and writes their VDB (before the layer, so that a failure leaves none).
pub fn write_clouds(
    ctx: &mut StageContext,
    p: &CloudsParams,
    seed: Seed,
    camera: &StageCamera,
) -> Result<Made, StageError> {
    let p = &p.clamped();
    let centre: Vec2 = camera.position().as_vec3().truncate();
    let extent = p.extent as f32;
    let field = CloudField::new(p.kind, &p.params, seed, centre, extent);
    let voxels = p.voxels as u32 as usize;
    let voxel_size = field.voxel_size_for(voxels);
    let grid = voxelize(&field, voxel_size);
    // OpenVDB indexes voxel centres: voxel (0, 0, 0)'s centre is half a voxel in from the corner.
    let origin = (grid.origin + 0.5 * voxel_size).as_dvec3().to_array();
    let path = ctx.output_file(CLOUD_FILE)?;
    let vdb = strata_render::VdbGrid {
        name: "density",
        origin,
        voxel_size: f64::from(voxel_size),
        dims: grid.dims,
        values: &grid.values,
    };
    let report = strata_render::write_vdb(&path, &[vdb]).map_err(|e| ctx.error(format!("{CLOUD_FILE}: {e}")))?;
    Ok(Made { active_voxels: report.active_voxels, bytes: report.bytes, voxel_size })
}

/// The Volume prim: its density field, and the medium's parameters for renderers.
pub fn author(w: &LayerWriter, made: &Made, p: &CloudsParams) -> Result<(), UsdError> {
    let path = format!("{CLOUDS_PATH}/{CLOUD_NAME}");
    w.define(CLOUDS_PATH, "Scope", None)?;
    w.volume(&path, &[("density", &format!("../{CLOUD_FILE}"))])?;
    w.apply_api(
        &path,
        tokens::volume::API,
        &[
            (tokens::volume::DENSITY.to_owned(), Value::Float(CLOUD_EXTINCTION * p.params.density as f32)),
            (tokens::volume::ALBEDO.to_owned(), Value::Color3(glam::Vec3::splat(0.98))),
            (tokens::volume::ANISOTROPY.to_owned(), Value::Float(p.params.anisotropy())),
            (tokens::volume::KIND.to_owned(), Value::Token(p.kind.to_string())),
            (tokens::volume::VOXEL_SIZE.to_owned(), Value::Float(made.voxel_size)),
        ],
        &[],
    )?;
    w.semantic_label(&path, "cloud")
}

/// Extinction of a cloud's core at grid density 1, 1/m. Real cumulus reach 0.02-0.1/m (a mean
/// free path of 10-50 m); a path tracer with a few dozen volume bounces then leaves thick decks
/// nearly black, so the default is a thinner 0.01/m (100 m), which `density` scales.
pub const CLOUD_EXTINCTION: f32 = 0.01;
