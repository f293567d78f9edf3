//! What ground truth makes of participating media and particles. Depth, normals and
//! segmentation see surfaces only; two channels say what lies in front of them:
//! - optical depth: ∫ extinction along each pixel's centre ray up to its surface (or out to
//!   `SKY_RANGE` through the sky), from height fog (closed form), cloud volumes (their
//!   OpenVDB density, marched at half a voxel) and water below its level (closed form, the
//!   channels' mean extinction);
//! - the precipitation mask: 1 where a particle's disc covers the pixel centre in front of the
//!   surface.

use glam::{DVec3, Vec3};
use rayon::prelude::*;
use strata_usd::{ComposedStage, PointsGeometry, WaterMedium};
use strata_weather::{FogParams, HeightFog};

use crate::GtError;
use crate::camera::Camera;

/// How far a ray through the sky is followed, m: beyond, the sky model owns the atmosphere.
pub const SKY_RANGE: f64 = 100_000.0;

/// A cloud's density on a regular grid in world space.
pub struct DensityGrid {
    /// World position of voxel (0, 0, 0)'s centre.
    pub origin: DVec3,
    pub voxel: f64,
    pub dims: [usize; 3],
    pub values: Vec<f32>,
    /// Extinction per unit of grid value, 1/m (`strata:volume:density`).
    pub scale: f64,
}

impl DensityGrid {
    /// Trilinear density at a world point (0 outside the grid).
    fn sample(&self, p: DVec3) -> f64 {
        let u = (p - self.origin) / self.voxel;
        let base = u.floor();
        let f = u - base;
        let [nx, ny, nz] = self.dims.map(|d| d as i64);
        let (i0, j0, k0) = (base.x as i64, base.y as i64, base.z as i64);
        let mut total = 0.0;
        for (dk, wz) in [(0, 1.0 - f.z), (1, f.z)] {
            for (dj, wy) in [(0, 1.0 - f.y), (1, f.y)] {
                for (di, wx) in [(0, 1.0 - f.x), (1, f.x)] {
                    let (i, j, k) = (i0 + di, j0 + dj, k0 + dk);
                    if i < 0 || j < 0 || k < 0 || i >= nx || j >= ny || k >= nz {
                        continue;
                    }
                    let v = self.values[(i + nx * (j + ny * k)) as usize];
                    total += wx * wy * wz * f64::from(v);
                }
            }
        }
        total
    }

    /// The box the grid's samples reach (half a voxel past the outer centres).
    fn bounds(&self) -> (DVec3, DVec3) {
        let size = DVec3::new(self.dims[0] as f64, self.dims[1] as f64, self.dims[2] as f64) - 1.0;
        (self.origin - 0.5 * self.voxel, self.origin + (size + 0.5) * self.voxel)
    }

    /// ∫ extinction along `o + t d` (unit `d`) for t in 0..t_max, marched at half a voxel.
    fn optical_depth(&self, o: DVec3, d: DVec3, t_max: f64) -> f64 {
        let Some((t0, t1)) = slab(o, d, self.bounds()) else { return 0.0 };
        let (t0, t1) = (t0.max(0.0), t1.min(t_max));
        if t1 <= t0 {
            return 0.0;
        }
        let step = 0.5 * self.voxel;
        let n = ((t1 - t0) / step).ceil().max(1.0) as usize;
        let dt = (t1 - t0) / n as f64;
        let sum: f64 = (0..n).map(|k| self.sample(o + d * (t0 + (k as f64 + 0.5) * dt))).sum();
        sum * dt * self.scale
    }
}

/// The ray's entry and exit distances through a box, if it meets it.
fn slab(o: DVec3, d: DVec3, (lo, hi): (DVec3, DVec3)) -> Option<(f64, f64)> {
    let inv = d.recip();
    let (a, b) = ((lo - o) * inv, (hi - o) * inv);
    let (near, far) = (a.min(b).max_element(), a.max(b).min_element());
    (near <= far && far >= 0.0).then_some((near, far))
}

/// Extinction averaged over the channels, 1/m: what the optical-depth channel integrates.
fn water_extinction(w: &WaterMedium) -> f64 {
    (0..3).map(|k| w.absorption[k] + w.scattering[k]).sum::<f64>() / 3.0
}

/// ∫ extinction along the segment from `a` to `b`: its length below the water's level.
fn water_optical_depth(w: &WaterMedium, a: DVec3, b: DVec3) -> f64 {
    let (za, zb) = (a.z - w.level, b.z - w.level);
    let below = if za <= 0.0 && zb <= 0.0 {
        1.0
    } else if za >= 0.0 && zb >= 0.0 {
        0.0
    } else {
        // It crosses the surface: the share below is the depth of its lower end over its rise.
        -za.min(zb) / (za - zb).abs()
    };
    water_extinction(w) * (b - a).length() * below
}

#[derive(Default)]
pub struct Media {
    pub fogs: Vec<HeightFog>,
    pub clouds: Vec<DensityGrid>,
    pub waters: Vec<WaterMedium>,
    pub particles: Vec<PointsGeometry>,
}

impl Media {
    /// The media and particles of the stage at time code `time`; cloud grids are read from
    /// their OpenVDB files.
    pub fn load(stage: &ComposedStage, time: f64) -> Result<Media, GtError> {
        let fogs = stage
            .fogs("/")?
            .into_iter()
            .map(|(_, density, falloff_height, base_altitude)| {
                FogParams { density, falloff_height, base_altitude, ..FogParams::default() }.fog()
            })
            .collect();
        let mut clouds = Vec::new();
        for v in stage.volumes_at("/", Some(time))? {
            let Some(field) = v.fields.iter().find(|f| f.name == "density") else { continue };
            let dense = strata_render::read_vdb_dense(&field.file, &field.grid)
                .map_err(|e| GtError::Input(format!("{}: {e}", v.path)))?;
            // The grid's own transform places it; the Volume's may move and scale it (a
            // rotated Volume is not supported).
            let m = v.to_world;
            clouds.push(DensityGrid {
                origin: m.transform_point3(DVec3::from(dense.origin)),
                voxel: dense.voxel_size * m.x_axis.truncate().length(),
                dims: dense.dims,
                values: dense.values,
                scale: v.params.get("density").copied().unwrap_or(1.0),
            });
        }
        let waters = stage.waters("/")?;
        let particles = stage.points_at("/", Some(time))?;
        Ok(Media { fogs, clouds, waters, particles })
    }

    pub fn has_volumes(&self) -> bool {
        !self.fogs.is_empty() || !self.clouds.is_empty() || !self.waters.is_empty()
    }

    /// Per pixel, the optical depth in front of the surface (`range`: distance to it, +inf
    /// for sky).
    pub fn optical_depth(&self, camera: &Camera, range: &[f32]) -> Vec<f32> {
        let origin = camera.to_world.transform_point3(DVec3::ZERO);
        (0..camera.width * camera.height)
            .into_par_iter()
            .map(|i| {
                let (x, y) = ((i % camera.width) as f64 + 0.5, (i / camera.width) as f64 + 0.5);
                let d = camera.to_world.transform_vector3(camera.direction(x, y)).normalize();
                let t_max = if range[i].is_finite() { f64::from(range[i]) } else { SKY_RANGE };
                let end = origin + d * t_max;
                let fog: f64 =
                    self.fogs.iter().map(|f| f64::from(f.optical_depth(origin.as_vec3(), end.as_vec3()))).sum();
                let clouds: f64 = self.clouds.iter().map(|c| c.optical_depth(origin, d, t_max)).sum();
                let water: f64 = self.waters.iter().map(|w| water_optical_depth(w, origin, end)).sum();
                (fog + clouds + water) as f32
            })
            .collect()
    }

    /// Per pixel, 1 where a particle covers the pixel centre nearer than the surface (`depth`:
    /// planar depth, +inf for sky), else 0. A particle covers at least the pixel it falls in.
    pub fn precipitation_mask(&self, camera: &Camera, depth: &[f32]) -> Vec<u8> {
        let mut mask = vec![0u8; camera.width * camera.height];
        for set in &self.particles {
            for (&p, &w) in set.positions.iter().zip(&set.widths) {
                cover(&mut mask, camera, depth, p, w);
            }
        }
        mask
    }
}

fn cover(mask: &mut [u8], camera: &Camera, depth: &[f32], p: Vec3, width: f32) {
    let c = camera.to_camera(p.as_dvec3());
    let z = -c.z;
    if z <= camera.near {
        return;
    }
    let (px, py) = camera.project(c);
    let radius = (camera.fx * 0.5 * f64::from(width) / z).max(0.5);
    let (x0, x1) = ((px - radius).floor().max(0.0) as i64, (px + radius).ceil() as i64);
    let (y0, y1) = ((py - radius).floor().max(0.0) as i64, (py + radius).ceil() as i64);
    for y in y0..y1.min(camera.height as i64) {
        for x in x0..x1.min(camera.width as i64) {
            let (dx, dy) = (x as f64 + 0.5 - px, y as f64 + 0.5 - py);
            let inside = dx * dx + dy * dy <= radius * radius || (dx.abs() <= 0.5 && dy.abs() <= 0.5);
            let i = y as usize * camera.width + x as usize;
            if inside && z < f64::from(depth[i]) {
                mask[i] = 1;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid() -> DensityGrid {
        DensityGrid { origin: DVec3::ZERO, voxel: 1.0, dims: [10, 10, 10], values: vec![1.0; 1000], scale: 0.5 }
    }

    #[test]
    fn water_counts_only_the_length_below_its_surface() {
        let w = WaterMedium {
            path: "/W".into(),
            level: 10.0,
            absorption: [0.3, 0.06, 0.03],
            scattering: [0.03, 0.03, 0.03],
        };
        let k = water_extinction(&w);
        assert!((k - 0.16).abs() < 1e-12);
        let at = |x: f64, z: f64| DVec3::new(x, 0.0, z);
        assert!((water_optical_depth(&w, at(0.0, 2.0), at(10.0, 2.0)) - 10.0 * k).abs() < 1e-12, "all below");
        assert_eq!(water_optical_depth(&w, at(0.0, 12.0), at(10.0, 14.0)), 0.0, "all above");
        // From 2 m below to 2 m above along a 4 m rise: half of its length is under water.
        let half = water_optical_depth(&w, at(0.0, 8.0), at(3.0, 12.0));
        assert!((half - 0.5 * 5.0 * k).abs() < 1e-12, "{half}");
    }

    #[test]
    fn a_ray_through_a_uniform_grid_sums_its_length_times_the_extinction() {
        let g = grid();
        // Between the outer voxel centres (0..9) the density is 1; in the half voxel beyond
        // each, trilinear weights fall from 1 to 0.5: 9 + 2 * 0.375 voxels of density.
        let od = g.optical_depth(DVec3::new(-20.0, 4.5, 4.5), DVec3::X, 1e9);
        assert!((od - 0.5 * 9.75).abs() < 0.01, "{od}");
        assert_eq!(g.optical_depth(DVec3::new(-20.0, 40.0, 4.5), DVec3::X, 1e9), 0.0, "a miss");
        let short = g.optical_depth(DVec3::new(2.0, 4.5, 4.5), DVec3::X, 3.0);
        assert!((short - 1.5).abs() < 1e-9, "stopped at the surface: {short}");
    }
}
