//! Cloud density volumes for the four genera Infinigen makes (cumulus, cumulonimbus,
//! stratocumulus, altocumulus): a smooth shape per genus (the `kinds` module lists the
//! sizes and their sources) carved by fractal and Worley noise, then sampled on a dense
//! voxel grid that the weather stage writes out as a sparse OpenVDB grid.

mod carving;
mod grid;
mod kinds;
mod shape;

use glam::{Vec2, Vec3};
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::Params;

use carving::Carving;
pub use grid::{DenseGrid, voxelize};
pub use kinds::{CloudType, suggested_voxel_size};
use shape::Shape;

/// How deep the noise cuts into the shape (in shape units: 1 at a puff's core).
const EROSION: f32 = 0.8;
/// Shape-value width over which the density rises from 0 to full at a carved edge.
const EDGE_SOFTNESS: f32 = 0.3;

/// Table 5's cloud parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields, default)]
pub struct CloudParams {
    /// density in the cloud's core (factor on extinction)
    #[param(range = 0.0..=10.0, default = 1.0)]
    pub density: f64,
    /// share of the sky the clouds cover
    ///
    /// Share of the sky the clouds cover (heaps: how many; layers: how much of each cell).
    #[param(range = 0.0..=1.0, default = 0.5)]
    pub coverage: f64,
    /// factor on the fractal noise frequency
    #[param(range = 0.1..=10.0, default = 1.0)]
    pub noise_scale: f64,
    /// octaves of the fractal noise
    #[param(range = 1..=8, default = 4)]
    pub noise_detail: i64,
    /// factor on the Worley noise frequency
    #[param(range = 0.1..=10.0, default = 1.0)]
    pub voronoi_scale: f64,
    /// blend of the noises: 0 fractal, 1 Worley
    #[param(range = 0.0..=1.0, default = 0.5)]
    pub mix_factor: f64,
    /// Henyey-Greenstein asymmetry for the render
    ///
    /// Henyey-Greenstein asymmetry of the scattering, for the render (clouds scatter forward).
    #[param(range = -1.0..=1.0, default = 0.6)]
    pub anisotropy: f64,
}

impl CloudParams {
    /// The anisotropy clamped into -1..1, for the render's phase function.
    pub fn anisotropy(&self) -> f32 {
        self.clamped().anisotropy as f32
    }
}

/// The clouds of one genus over a square of the sky, as a density function of position.
pub struct CloudField {
    kind: CloudType,
    density: f32,
    shape: Shape,
    carving: Carving,
}

impl CloudField {
    /// Clouds of `kind` over the `extent` x `extent` m square around `centre` (x, y). Heaps
    /// are centred inside the square and may overhang it by half a cloud; layers fill it.
    /// Parameters are clamped into their ranges.
    pub fn new(kind: CloudType, params: &CloudParams, seed: Seed, centre: Vec2, extent: f32) -> Self {
        let params = &params.clamped();
        let profile = kind.profile();
        let extent = if extent.is_finite() { extent.max(1.0) } else { 1.0 };
        let coverage = params.coverage as f32;
        let frequency = params.noise_scale as f32 / profile.feature;
        let cell_frequency = 2.0 * params.voronoi_scale as f32 / profile.feature;
        let carving = Carving::new(
            seed.child("carving"),
            frequency,
            params.noise_detail as u32,
            cell_frequency,
            params.mix_factor as f32,
        );
        CloudField {
            kind,
            density: params.density as f32,
            shape: Shape::new(&profile, coverage, seed.child("shape"), centre, extent),
            carving,
        }
    }

    pub fn kind(&self) -> CloudType {
        self.kind
    }

    /// The box outside which the density is zero: (min, max) corners, m.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        self.shape.bounds()
    }

    /// Density at `p` (m, Z up): 0 outside the cloud, up to the `density` parameter inside.
    pub fn density(&self, p: Vec3) -> f32 {
        let (lo, hi) = self.bounds();
        if !(p.cmpge(lo).all() && p.cmple(hi).all()) {
            return 0.0;
        }
        let shape = self.shape.value(p);
        // The noise only removes density, so there is nothing to carve where the shape is empty.
        if shape <= 0.0 {
            return 0.0;
        }
        let carved = shape - EROSION * (1.0 - self.carving.detail(p));
        self.density * (carved / EDGE_SOFTNESS).clamp(0.0, 1.0)
    }

    /// The voxel size that puts the longest side of [`bounds`](Self::bounds) `voxels_across`
    /// voxels long.
    pub fn voxel_size_for(&self, voxels_across: usize) -> f32 {
        let (lo, hi) = self.bounds();
        (hi - lo).max_element().max(1e-3) / voxels_across.max(1) as f32
    }
}

#[cfg(test)]
mod tests;
