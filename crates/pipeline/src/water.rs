//! The flat water the terrain stage wrote, as the stages that move water (waves, rivers) read it
//! back from the composed stage.

use serde::{Deserialize, Serialize};
use strata_usd::ComposedStage;

use crate::paths::WATER_PATH;

/// The terrain's flat water surface: its level, the square it covers and the material bound to it.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct TerrainWater {
    pub level: f32,
    pub lo: [f32; 2],
    pub hi: [f32; 2],
    pub material: Option<String>,
}

impl TerrainWater {
    /// The water at `WATER_PATH`, or None when the scene has none.
    pub fn read(stage: &ComposedStage) -> Result<Option<TerrainWater>, strata_usd::UsdError> {
        let material = stage.bound_material(WATER_PATH)?;
        Ok(stage.meshes(WATER_PATH)?.first().and_then(|m| {
            let (lo, hi) = m.mesh.bounds()?;
            Some(TerrainWater { level: 0.5 * (lo.z + hi.z), lo: [lo.x, lo.y], hi: [hi.x, hi.y], material })
        }))
    }
}
