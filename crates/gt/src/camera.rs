//! The pinhole camera of ground truth: intrinsics K and extrinsics in OpenCV's axes (x right,
//! y down, z forward), from a USD camera (x right, y up, looking down -z).

use glam::{DMat4, DVec3};
use strata_usd::StageCamera;

#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    /// Camera-to-world in USD's axes.
    pub to_world: DMat4,
    pub world_to_camera: DMat4,
    pub width: usize,
    pub height: usize,
    pub fx: f64,
    pub fy: f64,
    pub cx: f64,
    pub cy: f64,
    pub near: f64,
}

impl Camera {
    /// Square pixels, the horizontal aperture spanning the image width (USD's convention
    /// when the apertures and the resolution disagree on the aspect ratio).
    pub fn from_stage(cam: &StageCamera, width: usize, height: usize) -> Camera {
        let fx = cam.focal_length_mm / cam.horizontal_aperture_mm * width as f64;
        Camera {
            to_world: cam.to_world,
            world_to_camera: cam.to_world.inverse(),
            width,
            height,
            fx,
            fy: fx,
            cx: width as f64 / 2.0,
            cy: height as f64 / 2.0,
            near: cam.near,
        }
    }

    /// The same camera moved `offset` metres along its own right (+x) axis: a stereo partner.
    pub fn shifted_right(&self, offset: f64) -> Camera {
        let to_world = self.to_world * DMat4::from_translation(DVec3::new(offset, 0.0, 0.0));
        Camera { to_world, world_to_camera: to_world.inverse(), ..self.clone() }
    }

    /// OpenCV intrinsics, row-major.
    pub fn k(&self) -> [[f64; 3]; 3] {
        [[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]]
    }

    /// Camera-to-world with OpenCV axes (USD's y and z flipped), row-major.
    pub fn opencv_to_world(&self) -> [[f64; 4]; 4] {
        let m = self.to_world * DMat4::from_diagonal(glam::DVec4::new(1.0, -1.0, -1.0, 1.0));
        let c = m.to_cols_array_2d();
        std::array::from_fn(|r| std::array::from_fn(|col| c[col][r]))
    }

    /// World point to camera space (USD axes: depth is -z).
    pub fn to_camera(&self, p: DVec3) -> DVec3 {
        self.world_to_camera.transform_point3(p)
    }

    /// Camera-space point (USD axes, z < 0 in front) to continuous pixel coordinates
    /// (x right, y down; pixel (i, j) covers [i, i+1) x [j, j+1)).
    pub fn project(&self, c: DVec3) -> (f64, f64) {
        let depth = -c.z;
        (self.cx + self.fx * c.x / depth, self.cy - self.fy * c.y / depth)
    }

    /// The camera-space direction (USD axes, not normalised, z = -1) through pixel point (x, y).
    pub fn direction(&self, x: f64, y: f64) -> DVec3 {
        DVec3::new((x - self.cx) / self.fx, -(y - self.cy) / self.fy, -1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cam() -> Camera {
        let stage = StageCamera {
            path: "/c".into(),
            to_world: DMat4::from_translation(DVec3::new(1.0, 2.0, 3.0)),
            focal_length_mm: 24.0,
            horizontal_aperture_mm: 36.0,
            vertical_aperture_mm: 20.25,
            near: 0.1,
            far: 100.0,
        };
        Camera::from_stage(&stage, 160, 90)
    }

    #[test]
    fn project_and_direction_agree() {
        let c = cam();
        let p = c.direction(37.25, 61.5) * 7.0;
        let (x, y) = c.project(p);
        assert!((x - 37.25).abs() < 1e-9 && (y - 61.5).abs() < 1e-9);
        assert_eq!(c.project(DVec3::new(0.0, 0.0, -5.0)), (80.0, 45.0));
    }

    #[test]
    fn opencv_axes_flip_y_and_z() {
        let m = cam().opencv_to_world();
        assert_eq!([m[0][3], m[1][3], m[2][3]], [1.0, 2.0, 3.0]);
        assert_eq!([m[1][1], m[2][2]], [-1.0, -1.0]);
        assert!((cam().k()[0][0] - 24.0 / 36.0 * 160.0).abs() < 1e-12);
    }
}
