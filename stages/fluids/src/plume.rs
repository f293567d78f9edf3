//! Fire and smoke: a plume from a disc of ground in front of the camera, simulated on a voxel
//! box for its `age` and written as an OpenVDB file (`density`, `temperature`, `flame`)
//! under a `UsdVol.Volume`, as the clouds are; the renderer's Principled Volume glows by
//! blackbody where the volume says so, and ground truth marches its density.

use glam::{DVec3, Vec3};
use strata_core::Seed;
use strata_fluids::{Smoke, VoxelBox};
use strata_pipeline::{StageContext, StageError};
use strata_sdf::TerrainSdf;
use strata_usd::tokens;
use strata_usd::{LayerWriter, UsdError, Value};

use crate::params::{PlumeChoice, PlumeKind};

/// A plume written to its VDB file.
pub struct Made {
    pub name: &'static str,
    pub file: String,
    pub active_voxels: u64,
    pub voxel_size: f32,
    /// Densest voxel and hottest flame.
    pub max_density: f32,
    pub max_flame: f32,
}

/// Simulates the plume named `name` (`Fire` or `Smoke`) and writes its VDB, before the layer.
pub fn write_plume(
    ctx: &mut StageContext,
    name: &'static str,
    p: &PlumeChoice<impl PlumeKind>,
    field: &TerrainSdf,
    eye: Vec3,
    forward: Vec3,
    seed: Seed,
) -> Result<Made, StageError> {
    let look = forward.truncate().try_normalize().unwrap_or(glam::Vec2::X).as_dvec2();
    let at = eye.truncate().as_dvec2() + look * p.distance + look.perp() * p.offset;
    let ground = f64::from(field.height(at.x as f32, at.y as f32));
    let voxels = p.voxels.max(8) as usize;
    let cell = 2.0 * p.extent / voxels as f64;
    let dims = [voxels / 2, voxels / 2, voxels];
    let half = 0.5 * dims[0] as f64 * cell;
    // One voxel of ground under the emitter, which sits in the layer above it.
    let grid = VoxelBox { dims, cell, origin: DVec3::new(at.x - half, at.y - half, ground - cell) };
    let emitter: Vec<usize> = (0..dims[0] * dims[1])
        .filter(|&n| {
            let c = grid.centre(n % dims[0], n / dims[0], 1);
            (c.truncate() - at).length() < p.radius
        })
        .map(|n| n + dims[0] * dims[1])
        .collect();
    let mut smoke = Smoke::new(grid, p.params(), emitter, seed);
    smoke.advance(p.age, 1.0 / 48.0).map_err(|e| ctx.error(format!("{e}; no layer written")))?;
    let file = format!("assets/fluids/{}.vdb", name.to_lowercase());
    let path = ctx.output_file(&file)?;
    // OpenVDB indexes voxel centres.
    let origin = (grid.origin + 0.5 * cell).to_array();
    let grids = [("density", &smoke.density), ("temperature", &smoke.temperature), ("flame", &smoke.flame)].map(
        |(name, values)| strata_render::VdbGrid { name, origin, voxel_size: cell, dims, values: values.as_slice() },
    );
    let report = strata_render::write_vdb(&path, &grids).map_err(|e| ctx.error(format!("{file}: {e}")))?;
    let max = |v: &[f32]| v.iter().copied().fold(0.0f32, f32::max);
    Ok(Made {
        name,
        file,
        active_voxels: report.active_voxels,
        voxel_size: cell as f32,
        max_density: max(&smoke.density),
        max_flame: max(&smoke.flame),
    })
}

/// The Volume prim: its three fields, and the medium's parameters for renderers.
pub fn author(w: &LayerWriter, root: &str, made: &Made, p: &PlumeChoice<impl PlumeKind>) -> Result<(), UsdError> {
    let path = format!("{root}/{}", made.name);
    let file = format!("../{}", made.file);
    w.volume(&path, &[("density", &file), ("temperature", &file), ("flame", &file)])?;
    w.apply_api(
        &path,
        tokens::volume::API,
        &[
            (tokens::volume::DENSITY.to_owned(), Value::Float(p.extinction as f32)),
            (tokens::volume::ALBEDO.to_owned(), Value::Color3(Vec3::splat(p.albedo as f32))),
            (tokens::volume::ANISOTROPY.to_owned(), Value::Float(0.0)),
            (tokens::volume::BLACKBODY.to_owned(), Value::Float(p.surface_emission as f32)),
            (tokens::volume::MAX_TEMPERATURE.to_owned(), Value::Float(p.max_temp as f32)),
            (tokens::volume::VOXEL_SIZE.to_owned(), Value::Float(made.voxel_size)),
        ],
        &[],
    )?;
    w.semantic_label(&path, &made.name.to_lowercase())
}
