//! Per-pixel ground truth of one camera at one frame, computed from the visibility buffers:
//! exact depth at each pixel centre from the triangle (or sphere) seen there, normals,
//! segmentation, occlusion boundaries and forward flow.

use glam::{DMat4, DVec3};
use rayon::prelude::*;

use crate::camera::Camera;
use crate::raster::{NONE, SPHERE_TRIANGLE, VisBuffer, rasterize};
use crate::scene::{Scene, Shape, class_id};

#[derive(Clone, Debug)]
pub struct FrameOptions {
    /// Samples per pixel side for occlusion boundaries (2 = 2x2).
    pub supersampling: usize,
    /// Side of the window the depth-fitted normals use, in pixels (odd).
    pub normal_window: usize,
}

impl Default for FrameOptions {
    fn default() -> Self {
        FrameOptions { supersampling: 2, normal_window: 5 }
    }
}

/// What a pixel centre sees.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    pub object: u32,
    pub triangle: u32,
    /// Camera-space point (USD axes).
    pub point: DVec3,
    /// Camera-space unit geometric normal facing the camera (USD axes).
    pub normal: DVec3,
    /// Barycentric coordinates in the triangle (unused for spheres).
    pub bary: [f64; 3],
}

pub struct Frame {
    pub width: usize,
    pub height: usize,
    /// Planar depth (along the view axis), +inf for sky.
    pub depth: Vec<f32>,
    /// Euclidean distance from the camera centre, +inf for sky.
    pub range: Vec<f32>,
    /// Camera-frame unit normals in OpenCV axes; NaN for sky.
    pub normal_geometric: Vec<[f32; 3]>,
    pub normal_fitted: Vec<[f32; 3]>,
    /// Never fitted across an occlusion boundary; NaN with fewer than 3 samples.
    pub normal_fitted_occlusion_aware: Vec<[f32; 3]>,
    pub instance_id: Vec<u32>,
    pub semantic_id: Vec<u32>,
    /// 1 on the near side of every occlusion boundary, else 0.
    pub occlusion_boundary: Vec<u8>,
    /// Object index per pixel (`NONE` for sky), for boxes and matching.
    pub object: Vec<u32>,
    pub hits: Vec<Option<Hit>>,
}

impl Frame {
    pub fn compute(scene: &Scene, camera: &Camera, options: &FrameOptions) -> Frame {
        let shapes = scene.shapes();
        let centres = rasterize(scene, camera, 1);
        let (w, h) = (camera.width, camera.height);
        let hits: Vec<Option<Hit>> =
            (0..w * h).into_par_iter().map(|i| exact_hit(scene, &shapes, camera, &centres, i % w, i / w)).collect();
        let depth: Vec<f32> = hits.iter().map(|h| h.map_or(f32::INFINITY, |h| (-h.point.z) as f32)).collect();
        let range: Vec<f32> = hits.iter().map(|h| h.map_or(f32::INFINITY, |h| h.point.length() as f32)).collect();
        let normal_geometric = hits.iter().map(|h| h.map_or([f32::NAN; 3], |h| opencv(h.normal))).collect();
        let object = centres.object.clone();
        let instance_id = object.iter().map(|&o| if o == NONE { 0 } else { scene.objects[o as usize].id }).collect();
        let semantic_id =
            object.iter().map(|&o| if o == NONE { 0 } else { class_id(&scene.objects[o as usize].class) }).collect();

        let fine =
            if options.supersampling == 1 { None } else { Some(rasterize(scene, camera, options.supersampling)) };
        let occlusion_boundary = boundaries(scene, &shapes, camera, fine.as_ref().unwrap_or(&centres));
        let pixel_edges = PixelEdges::new(scene, &shapes, camera, &centres);
        let normal_fitted = fit_normals(camera, &depth, options.normal_window, None);
        let normal_fitted_occlusion_aware = fit_normals(camera, &depth, options.normal_window, Some(&pixel_edges));
        Frame {
            width: w,
            height: h,
            depth,
            range,
            normal_geometric,
            normal_fitted,
            normal_fitted_occlusion_aware,
            instance_id,
            semantic_id,
            occlusion_boundary,
            object,
            hits,
        }
    }

    /// Forward flow to the next frame: pixel displacement (x, y), the change of planar depth,
    /// and the scene flow (the point's camera-frame position at t+1 minus at t, OpenCV axes).
    /// NaN where the surface has no counterpart in the next frame (or for sky).
    pub fn flow(&self, scene: &Scene, camera: &Camera, next: &Scene, next_camera: &Camera) -> Flow {
        let index = next.index();
        let next_shapes = next.shapes();
        let shapes = scene.shapes();
        let out: Vec<([f32; 3], [f32; 3])> = self
            .hits
            .par_iter()
            .enumerate()
            .map(|(i, hit)| {
                let nan = ([f32::NAN; 3], [f32::NAN; 3]);
                let Some(hit) = hit else { return nan };
                let o = &scene.objects[hit.object as usize];
                let Some(&n) = index.get(&(o.path.as_str(), o.instance)) else { return nan };
                let world = camera.to_world.transform_point3(hit.point);
                let Some(moved) = follow(scene, shapes[hit.object as usize], next, next_shapes[n as usize], hit, world)
                else {
                    return nan;
                };
                let c1 = next_camera.to_camera(moved);
                if c1.z >= 0.0 {
                    return nan;
                }
                let (x1, y1) = next_camera.project(c1);
                let (x0, y0) = ((i % self.width) as f64 + 0.5, (i / self.width) as f64 + 0.5);
                let dz = -c1.z - (-hit.point.z);
                let scene_flow = opencv(c1 - hit.point);
                ([(x1 - x0) as f32, (y1 - y0) as f32, dz as f32], scene_flow)
            })
            .collect();
        Flow { pixels: out.iter().map(|p| p.0).collect(), scene: out.iter().map(|p| p.1).collect() }
    }
}

pub struct Flow {
    /// (dx, dy) in pixels and the change of planar depth in metres.
    pub pixels: Vec<[f32; 3]>,
    /// Camera-frame displacement in metres (OpenCV axes).
    pub scene: Vec<[f32; 3]>,
}

/// Where a surface point of frame t is at frame t+1: the same barycentric point of the same
/// triangle (meshes and instances), or the same local point (spheres).
fn follow(scene: &Scene, shape: Shape, next: &Scene, next_shape: Shape, hit: &Hit, world: DVec3) -> Option<DVec3> {
    match (shape, next_shape) {
        (Shape::Sphere(a), Shape::Sphere(b)) => {
            let local = scene.spheres[a as usize].to_world.inverse().transform_point3(world);
            Some(next.spheres[b as usize].to_world.transform_point3(local))
        }
        (Shape::Sphere(_), _) | (_, Shape::Sphere(_)) => None,
        _ => {
            let tri = next.world_triangle(next_shape, hit.triangle)?;
            Some(tri[0] * hit.bary[0] + tri[1] * hit.bary[1] + tri[2] * hit.bary[2])
        }
    }
}

fn opencv(v: DVec3) -> [f32; 3] {
    [v.x as f32, -v.y as f32, -v.z as f32]
}

/// The exact surface point seen through the centre of pixel (x, y).
fn exact_hit(scene: &Scene, shapes: &[Shape], camera: &Camera, centres: &VisBuffer, x: usize, y: usize) -> Option<Hit> {
    let i = y * centres.width + x;
    let object = centres.object[i];
    if object == NONE {
        return None;
    }
    let triangle = centres.triangle[i];
    let dir = camera.direction(x as f64 + 0.5, y as f64 + 0.5);
    let shape = shapes[object as usize];
    if triangle == SPHERE_TRIANGLE {
        let Shape::Sphere(s) = shape else { return None };
        let sphere = &scene.spheres[s as usize];
        let to_camera = camera.world_to_camera * sphere.to_world;
        let to_local: DMat4 = to_camera.inverse();
        let origin = to_local.transform_point3(DVec3::ZERO);
        let t = crate::raster::ray_sphere(origin, to_local.transform_vector3(dir), sphere.radius)?;
        let local = origin + to_local.transform_vector3(dir) * t;
        // Normals transform by the inverse transpose.
        let normal = to_local.transpose().transform_vector3(local).normalize();
        let normal = if normal.dot(dir) > 0.0 { -normal } else { normal };
        return Some(Hit { object, triangle, point: dir * t, normal, bary: [0.0; 3] });
    }
    let tri = scene.world_triangle(shape, triangle)?.map(|p| camera.to_camera(p));
    let n = (tri[1] - tri[0]).cross(tri[2] - tri[0]);
    let denom = n.dot(dir);
    if denom == 0.0 {
        return None;
    }
    let t = n.dot(tri[0]) / denom;
    let point = dir * t;
    let area = n.length_squared();
    let bary = [
        (tri[2] - tri[1]).cross(point - tri[1]).dot(n) / area,
        (tri[0] - tri[2]).cross(point - tri[2]).dot(n) / area,
        (tri[1] - tri[0]).cross(point - tri[0]).dot(n) / area,
    ];
    let normal = n.normalize();
    let normal = if normal.dot(dir) > 0.0 { -normal } else { normal };
    Some(Hit { object, triangle, point, normal, bary })
}

/// Whether two neighbouring samples see across an occlusion: different objects (or one sees
/// nothing), or the same object with a depth jump that neither sample's surface plane
/// explains (a fold keeps depth continuous; an occlusion does not).
struct Discontinuity<'a> {
    scene: &'a Scene,
    shapes: &'a [Shape],
    camera: &'a Camera,
    buffer: &'a VisBuffer,
}

/// Relative depth mismatch beyond which a jump is an occlusion.
const JUMP: f64 = 0.02;

impl Discontinuity<'_> {
    fn direction(&self, i: usize) -> DVec3 {
        let s = self.buffer.scale as f64;
        let (x, y) = ((i % self.buffer.width) as f64 + 0.5, (i / self.buffer.width) as f64 + 0.5);
        self.camera.direction(x / s, y / s)
    }

    /// Depth along the ray of sample `at` of the plane of the surface seen by sample `from`.
    fn plane_depth(&self, from: usize, at: usize) -> Option<f64> {
        let (o, t) = (self.buffer.object[from], self.buffer.triangle[from]);
        if t == SPHERE_TRIANGLE {
            return None;
        }
        let tri = self.scene.world_triangle(self.shapes[o as usize], t)?.map(|p| self.camera.to_camera(p));
        let n = (tri[1] - tri[0]).cross(tri[2] - tri[0]);
        let d = self.direction(at);
        let denom = n.dot(d);
        (denom != 0.0).then(|| n.dot(tri[0]) / denom)
    }

    fn between(&self, a: usize, b: usize) -> bool {
        let buf = self.buffer;
        let (oa, ob) = (buf.object[a], buf.object[b]);
        if oa != ob {
            return true;
        }
        if oa == NONE || buf.triangle[a] == buf.triangle[b] {
            return false;
        }
        let (da, db) = (1.0 / f64::from(buf.inv_depth[a]), 1.0 / f64::from(buf.inv_depth[b]));
        if (da - db).abs() <= JUMP * da.min(db) {
            return false;
        }
        let explained = |from: usize, at: usize, actual: f64| {
            self.plane_depth(from, at).is_some_and(|p| (p - actual).abs() <= JUMP * actual)
        };
        !(explained(a, b, db) || explained(b, a, da))
    }

    /// The nearer of two samples (the occluder).
    fn nearer(&self, a: usize, b: usize) -> usize {
        if self.buffer.inv_depth[a] >= self.buffer.inv_depth[b] { a } else { b }
    }
}

/// Pixels holding the near side of a discontinuity between any two neighbouring samples.
fn boundaries(scene: &Scene, shapes: &[Shape], camera: &Camera, buffer: &VisBuffer) -> Vec<u8> {
    let d = Discontinuity { scene, shapes, camera, buffer };
    let (w, h, s) = (buffer.width, buffer.height, buffer.scale);
    let marks: Vec<Vec<usize>> = (0..h)
        .into_par_iter()
        .map(|y| {
            let mut near = Vec::new();
            for x in 0..w {
                let a = y * w + x;
                for b in [(x + 1 < w).then(|| a + 1), (y + 1 < h).then(|| a + w)].into_iter().flatten() {
                    if d.between(a, b) {
                        near.push(d.nearer(a, b));
                    }
                }
            }
            near
        })
        .collect();
    let mut out = vec![0u8; camera.width * camera.height];
    for sample in marks.into_iter().flatten() {
        let (x, y) = ((sample % w) / s, (sample / w) / s);
        out[y * camera.width + x] = 1;
    }
    out
}

/// Which pairs of neighbouring pixel centres an occlusion separates.
struct PixelEdges {
    width: usize,
    /// Between (x, y) and (x + 1, y).
    right: Vec<bool>,
    /// Between (x, y) and (x, y + 1).
    down: Vec<bool>,
}

impl PixelEdges {
    fn new(scene: &Scene, shapes: &[Shape], camera: &Camera, centres: &VisBuffer) -> PixelEdges {
        let d = Discontinuity { scene, shapes, camera, buffer: centres };
        let (w, h) = (centres.width, centres.height);
        let right = (0..w * h).into_par_iter().map(|i| i % w + 1 < w && d.between(i, i + 1)).collect();
        let down = (0..w * h).into_par_iter().map(|i| i / w + 1 < h && d.between(i, i + w)).collect();
        PixelEdges { width: w, right, down }
    }

    fn blocked(&self, a: (usize, usize), b: (usize, usize)) -> bool {
        let (lo, horizontal) =
            if a.1 == b.1 { (a.0.min(b.0) + a.1 * self.width, true) } else { (a.0 + a.1.min(b.1) * self.width, false) };
        if horizontal { self.right[lo] } else { self.down[lo] }
    }
}

/// Normals of planes fitted (least squares) to the camera-space points of the depth map in a
/// window around each pixel. With `edges`, only points reachable from the centre without
/// crossing an occlusion count, and fewer than 3 leave the pixel invalid (NaN).
fn fit_normals(camera: &Camera, depth: &[f32], window: usize, edges: Option<&PixelEdges>) -> Vec<[f32; 3]> {
    let (w, h) = (camera.width, camera.height);
    let r = (window / 2) as i64;
    let point = |x: usize, y: usize| {
        let d = f64::from(depth[y * w + x]);
        d.is_finite().then(|| camera.direction(x as f64 + 0.5, y as f64 + 0.5) * d)
    };
    (0..w * h)
        .into_par_iter()
        .map(|i| {
            let (cx, cy) = (i % w, i / w);
            let Some(centre) = point(cx, cy) else { return [f32::NAN; 3] };
            let mut pts = Vec::with_capacity(window * window);
            match edges {
                None => {
                    for dy in -r..=r {
                        for dx in -r..=r {
                            let (x, y) = (cx as i64 + dx, cy as i64 + dy);
                            if x >= 0 && y >= 0 && (x as usize) < w && (y as usize) < h {
                                if let Some(p) = point(x as usize, y as usize) {
                                    pts.push(p);
                                }
                            }
                        }
                    }
                }
                Some(edges) => {
                    // Flood fill inside the window, never across an occlusion.
                    let side = (2 * r + 1) as usize;
                    let mut seen = vec![false; side * side];
                    let mut stack = vec![(cx, cy)];
                    seen[(r as usize) * side + r as usize] = true;
                    while let Some((x, y)) = stack.pop() {
                        if let Some(p) = point(x, y) {
                            pts.push(p);
                        } else {
                            continue;
                        }
                        let neighbours = [
                            (x as i64 - 1, y as i64),
                            (x as i64 + 1, y as i64),
                            (x as i64, y as i64 - 1),
                            (x as i64, y as i64 + 1),
                        ];
                        for (nx, ny) in neighbours {
                            let (lx, ly) = (nx - cx as i64 + r, ny - cy as i64 + r);
                            if nx < 0
                                || ny < 0
                                || nx as usize >= w
                                || ny as usize >= h
                                || lx < 0
                                || ly < 0
                                || lx >= side as i64
                                || ly >= side as i64
                            {
                                continue;
                            }
                            let k = ly as usize * side + lx as usize;
                            if seen[k] || edges.blocked((x, y), (nx as usize, ny as usize)) {
                                continue;
                            }
                            seen[k] = true;
                            stack.push((nx as usize, ny as usize));
                        }
                    }
                }
            }
            if pts.len() < 3 {
                return [f32::NAN; 3];
            }
            match plane_normal(&pts) {
                Some(n) => {
                    let n = if n.dot(centre) > 0.0 { -n } else { n };
                    opencv(n)
                }
                None => [f32::NAN; 3],
            }
        })
        .collect()
}

/// The unit normal of the least-squares plane through points (the eigenvector of the
/// smallest eigenvalue of their covariance), or `None` when they are collinear.
pub fn plane_normal(points: &[DVec3]) -> Option<DVec3> {
    let mean = points.iter().copied().sum::<DVec3>() / points.len() as f64;
    let mut c = [[0.0f64; 3]; 3];
    for p in points {
        let d = (*p - mean).to_array();
        for (r, row) in c.iter_mut().enumerate() {
            for (k, v) in row.iter_mut().enumerate() {
                *v += d[r] * d[k];
            }
        }
    }
    let (values, vectors) = jacobi_eigen(c);
    let (small, mid) = {
        let mut order = [0, 1, 2];
        order.sort_by(|&a, &b| values[a].total_cmp(&values[b]));
        (order[0], order[1])
    };
    if values[mid] <= 1e-18 * values.iter().fold(0.0f64, |a, v| a.max(v.abs())).max(1e-300) {
        return None;
    }
    Some(DVec3::new(vectors[0][small], vectors[1][small], vectors[2][small]).normalize())
}

/// Eigenvalues and eigenvectors (columns) of a symmetric 3x3 matrix by Jacobi rotations.
fn jacobi_eigen(mut a: [[f64; 3]; 3]) -> ([f64; 3], [[f64; 3]; 3]) {
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for _ in 0..32 {
        let off = a[0][1].abs() + a[0][2].abs() + a[1][2].abs();
        if off < 1e-30 {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q].abs() < 1e-300 {
                continue;
            }
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            for k in 0..3 {
                let (akp, akq) = (a[k][p], a[k][q]);
                a[k][p] = c * akp - s * akq;
                a[k][q] = s * akp + c * akq;
            }
            for k in 0..3 {
                let (apk, aqk) = (a[p][k], a[q][k]);
                a[p][k] = c * apk - s * aqk;
                a[q][k] = s * apk + c * aqk;
            }
            for row in v.iter_mut() {
                let (vkp, vkq) = (row[p], row[q]);
                row[p] = c * vkp - s * vkq;
                row[q] = s * vkp + c * vkq;
            }
        }
    }
    ([a[0][0], a[1][1], a[2][2]], v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plane_fit_recovers_a_tilted_plane() {
        let n = DVec3::new(0.3, -0.5, 0.8).normalize();
        let u = n.any_orthonormal_vector();
        let v = n.cross(u);
        let pts: Vec<DVec3> = (0..25).map(|k| u * (k % 5) as f64 + v * (k / 5) as f64 * 0.7 + n * 2.0).collect();
        let fit = plane_normal(&pts).unwrap();
        assert!(fit.dot(n).abs() > 1.0 - 1e-12, "{fit:?}");
        assert!(plane_normal(&[DVec3::ZERO, DVec3::X, DVec3::X * 2.0]).is_none(), "collinear");
    }
}
