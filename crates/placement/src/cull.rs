//! What the cameras can see of an instance: its bounding sphere against each camera's frustum
//! (grown by a margin for shadows) and against the terrain in front of it, and how many pixels
//! tall it is (for its level of detail).
//!
//! Occlusion uses a depth grid per camera: the terrain field traced along a fixed grid of rays
//! (a function of the camera alone, not of the output resolution). An instance is hidden only
//! if, over every grid ray its sphere (grown by its shadow's reach) could cover, plus one ray
//! around, the terrain stands nearer than the sphere's nearest point. The grid rays bound the
//! terrain between them through that one-ray dilation, so the test is conservative in practice:
//! a culled instance touches no pixel. `--no-cull` style runs (`cull_occluded = false`) check it.

use glam::{DVec3, Vec3};
use rayon::prelude::*;
use strata_sdf::TerrainSdf;
use strata_usd::StageCamera;

/// Rays across the width of the depth grid.
const GRID_WIDTH: usize = 320;

pub struct CameraView {
    camera: StageCamera,
    world_to_camera: glam::DMat4,
    /// Pixels per unit of tangent (image width / (2 tan(hfov/2))), at the output resolution.
    pixels_per_tangent: f64,
    grid: Option<DepthGrid>,
}

struct DepthGrid {
    width: usize,
    height: usize,
    /// Distance along each ray to the terrain (infinity where it sees the sky).
    depth: Vec<f32>,
}

/// A bounding sphere in world space.
#[derive(Clone, Copy, Debug)]
pub struct Sphere {
    pub centre: Vec3,
    pub radius: f32,
}

impl CameraView {
    /// A camera's view; `occlusion` traces its depth grid (out to `reach` metres).
    pub fn new(camera: &StageCamera, image_width: u32, field: Option<&TerrainSdf>, reach: f32) -> CameraView {
        let half_w = 0.5 * camera.horizontal_aperture_mm / camera.focal_length_mm;
        let grid = field.map(|f| DepthGrid::trace(camera, f, reach));
        CameraView {
            camera: camera.clone(),
            world_to_camera: camera.to_world.inverse(),
            pixels_per_tangent: f64::from(image_width) / (2.0 * half_w),
            grid,
        }
    }

    /// Whether the sphere is in the frustum grown by `margin`, and not behind terrain (with
    /// `shadow` metres more around it, for the shadow it may cast into view).
    pub fn may_see(&self, s: Sphere, margin: f32, shadow: f32) -> bool {
        let centre = s.centre.as_dvec3();
        if !self.camera.sees(centre, f64::from(s.radius + margin)) {
            return false;
        }
        match &self.grid {
            Some(g) => g.may_see(self, centre, f64::from(s.radius + shadow)),
            None => true,
        }
    }

    /// How many pixels tall a sphere looks from this camera (its diameter over its distance).
    pub fn pixels(&self, s: Sphere) -> f64 {
        let d = (s.centre.as_dvec3() - self.camera.position()).length().max(1e-3);
        2.0 * f64::from(s.radius) / d * self.pixels_per_tangent
    }

    /// Camera-space (right, up, depth) of a world point.
    fn local(&self, p: DVec3) -> DVec3 {
        let l = self.world_to_camera.transform_point3(p);
        DVec3::new(l.x, l.y, -l.z)
    }
}

impl DepthGrid {
    fn trace(camera: &StageCamera, field: &TerrainSdf, reach: f32) -> DepthGrid {
        let aspect = camera.vertical_aperture_mm / camera.horizontal_aperture_mm;
        let width = GRID_WIDTH;
        let height = ((GRID_WIDTH as f64 * aspect).round() as usize).max(1);
        let eye = camera.position().as_vec3();
        let depth = (0..width * height)
            .into_par_iter()
            .map(|k| {
                let (i, j) = (k % width, k / width);
                let u = (i as f64 + 0.5) / width as f64 * 2.0 - 1.0;
                let v = 1.0 - (j as f64 + 0.5) / height as f64 * 2.0;
                let dir = camera.ray(u, v).as_vec3();
                match field.trace(eye, dir, reach) {
                    Ok(Some(t)) => t,
                    Ok(None) => f32::INFINITY,
                    // A camera inside rock sees nothing to cull against.
                    Err(_) => f32::INFINITY,
                }
            })
            .collect();
        DepthGrid { width, height, depth }
    }

    /// Whether any grid ray the sphere may cover (plus one around) reaches past its nearest point.
    fn may_see(&self, view: &CameraView, centre: DVec3, radius: f64) -> bool {
        let l = view.local(centre);
        let distance = l.length();
        if distance <= radius || l.z <= radius {
            // Around or beside the eye: too close to judge by the grid.
            return true;
        }
        let near = (distance - radius) as f32;
        let cam = &view.camera;
        let half_w = 0.5 * cam.horizontal_aperture_mm / cam.focal_length_mm;
        let half_h = 0.5 * cam.vertical_aperture_mm / cam.focal_length_mm;
        // The sphere's angular half-size in tangent units, as seen from the eye (bounded).
        let spread = radius / (l.z - radius).max(1e-6);
        let (tx, ty) = (l.x / l.z, l.y / l.z);
        let col = |t: f64| (t / half_w * 0.5 + 0.5) * self.width as f64;
        let row = |t: f64| (0.5 - t / half_h * 0.5) * self.height as f64;
        let clamp_c = |c: f64| (c.floor() as i64).clamp(0, self.width as i64 - 1) as usize;
        let clamp_r = |r: f64| (r.floor() as i64).clamp(0, self.height as i64 - 1) as usize;
        let (c0, c1) = (clamp_c(col(tx - spread) - 1.0), clamp_c(col(tx + spread) + 1.0));
        let (r0, r1) = (clamp_r(row(ty + spread) - 1.0), clamp_r(row(ty - spread) + 1.0));
        (r0..=r1).any(|r| (c0..=c1).any(|c| self.depth[r * self.width + c] >= near))
    }
}
