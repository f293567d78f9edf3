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
        let scales: &[usize] = if options.supersampling == 1 { &[1] } else { &[1, options.supersampling] };
        let mut buffers = rasterize(scene, camera, scales).into_iter();
        let centres = buffers.next().expect("the centre grid");
        let fine = buffers.next();
        let (w, h) = (camera.width, camera.height);
        let hits: Vec<Option<Hit>> =
            (0..w * h).into_par_iter().map(|i| exact_hit(scene, &shapes, camera, &centres, i % w, i / w)).collect();
        let depth: Vec<f32> = hits.par_iter().map(|h| h.map_or(f32::INFINITY, |h| (-h.point.z) as f32)).collect();
        let range: Vec<f32> = hits.par_iter().map(|h| h.map_or(f32::INFINITY, |h| h.point.length() as f32)).collect();
        let normal_geometric = hits.par_iter().map(|h| h.map_or([f32::NAN; 3], |h| opencv(h.normal))).collect();
        let object = centres.object.clone();
        let ids: Vec<(u32, u32)> = scene.objects.par_iter().map(|o| (o.id, class_id(&o.class))).collect();
        let id_of = |o: u32| if o == NONE { (0, 0) } else { ids[o as usize] };
        let instance_id = object.par_iter().map(|&o| id_of(o).0).collect();
        let semantic_id = object.par_iter().map(|&o| id_of(o).1).collect();

        let occlusion_boundary = boundaries(scene, &shapes, camera, fine.as_ref().unwrap_or(&centres));
        let pixel_edges = PixelEdges::new(scene, &shapes, camera, &centres);
        let (normal_fitted, normal_fitted_occlusion_aware) =
            fit_normals(camera, &depth, options.normal_window, &pixel_edges);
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

    /// The flow of a stage where nothing moves: exactly zero on every surface, NaN for sky.
    pub fn still(&self) -> Flow {
        let value = |h: &Option<Hit>| if h.is_some() { [0.0; 3] } else { [f32::NAN; 3] };
        Flow { pixels: self.hits.iter().map(value).collect(), scene: self.hits.iter().map(value).collect() }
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

/// Where a surface point of frame t is at frame t+1: carried by its mesh's velocities where it
/// has them (a liquid's points stay while its water moves), else the same barycentric point of
/// the same triangle (meshes and instances), or the same local point (spheres).
fn follow(scene: &Scene, shape: Shape, next: &Scene, next_shape: Shape, hit: &Hit, world: DVec3) -> Option<DVec3> {
    if let Shape::Mesh(m) = shape
        && let Some(velocities) = scene.mesh_velocities.get(&m)
    {
        let tri = scene.meshes[m as usize].triangles.get(hit.triangle as usize)?;
        let v = tri.iter().zip(hit.bary).map(|(&i, b)| velocities[i as usize].as_dvec3() * b).sum::<DVec3>();
        return Some(world + v);
    }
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
/// window around each pixel: every valid point of the window (`plain`), and only the points
/// reachable from the centre without crossing an occlusion (`aware`; fewer than 3 leave the
/// pixel invalid, NaN). Window moments come from summed-area tables, so the cost per pixel
/// does not grow with the window; the flood fill runs only where an occlusion is near.
fn fit_normals(camera: &Camera, depth: &[f32], window: usize, edges: &PixelEdges) -> (Vec<[f32; 3]>, Vec<[f32; 3]>) {
    let (w, h) = (camera.width, camera.height);
    let r = window / 2;
    let points: Vec<Option<DVec3>> = (0..w * h)
        .into_par_iter()
        .map(|i| {
            let d = f64::from(depth[i]);
            d.is_finite().then(|| camera.direction((i % w) as f64 + 0.5, (i / w) as f64 + 0.5) * d)
        })
        .collect();
    let moments = SummedArea::new(w, h, |i| points[i].map_or([0.0; 10], Moments::of));
    let blocked = SummedArea::new(w, h, |i| [f64::from(u8::from(edges.right[i] || edges.down[i]))]);
    let results: Vec<([f32; 3], [f32; 3])> = (0..w * h)
        .into_par_iter()
        .map_init(Flood::default, |flood, i| {
            let nan = [f32::NAN; 3];
            let Some(centre) = points[i] else { return (nan, nan) };
            let (x, y) = (i % w, i / w);
            let (x0, y0, x1, y1) = (x.saturating_sub(r), y.saturating_sub(r), (x + r + 1).min(w), (y + r + 1).min(h));
            let orient = |n: DVec3| opencv(if n.dot(centre) > 0.0 { -n } else { n });
            let plain = Moments(moments.sum(x0, y0, x1, y1)).normal().map_or(nan, orient);
            // Window edges touching its border may lead outside; only those inside matter, and
            // a window with none at all is fitted the same both ways.
            if blocked.sum(x0, y0, x1, y1)[0] == 0.0 {
                return (plain, plain);
            }
            let m = flood.moments(&points, edges, (x, y), (x0, y0, x1, y1));
            let aware = if m.0[0] < 3.0 { nan } else { m.normal().map_or(nan, orient) };
            (plain, aware)
        })
        .collect();
    (results.iter().map(|r| r.0).collect(), results.iter().map(|r| r.1).collect())
}

/// A flood fill's buffers, reused from pixel to pixel.
#[derive(Default)]
struct Flood {
    seen: Vec<bool>,
    stack: Vec<(usize, usize)>,
}

impl Flood {
    /// The moments of the valid points reachable from `start` inside the window without
    /// crossing an occlusion.
    fn moments(
        &mut self,
        points: &[Option<DVec3>],
        edges: &PixelEdges,
        start: (usize, usize),
        window: (usize, usize, usize, usize),
    ) -> Moments {
        let (x0, y0, x1, y1) = window;
        let (side_x, w) = (x1 - x0, edges.width);
        let (seen, stack) = (&mut self.seen, &mut self.stack);
        seen.clear();
        seen.resize(side_x * (y1 - y0), false);
        stack.clear();
        stack.push(start);
        seen[(start.1 - y0) * side_x + start.0 - x0] = true;
        let mut out = Moments::default();
        while let Some((x, y)) = stack.pop() {
            let Some(p) = points[y * w + x] else { continue };
            out.add(p);
            let mut visit = |nx: usize, ny: usize| {
                let k = (ny - y0) * side_x + nx - x0;
                if !seen[k] && !edges.blocked((x, y), (nx, ny)) {
                    seen[k] = true;
                    stack.push((nx, ny));
                }
            };
            if x > x0 {
                visit(x - 1, y);
            }
            if x + 1 < x1 {
                visit(x + 1, y);
            }
            if y > y0 {
                visit(x, y - 1);
            }
            if y + 1 < y1 {
                visit(x, y + 1);
            }
        }
        out
    }
}

/// Zeroth, first and second moments of a point set: n, sum of x, y, z, and of xx, xy, xz,
/// yy, yz, zz.
#[derive(Default)]
struct Moments([f64; 10]);

impl Moments {
    fn of(p: DVec3) -> [f64; 10] {
        [1.0, p.x, p.y, p.z, p.x * p.x, p.x * p.y, p.x * p.z, p.y * p.y, p.y * p.z, p.z * p.z]
    }

    fn add(&mut self, p: DVec3) {
        for (a, b) in self.0.iter_mut().zip(Moments::of(p)) {
            *a += b;
        }
    }

    /// The least-squares plane's normal, or `None` for fewer than 3 or collinear points.
    fn normal(&self) -> Option<DVec3> {
        let m = &self.0;
        let n = m[0];
        if n < 3.0 {
            return None;
        }
        let mean = DVec3::new(m[1], m[2], m[3]) / n;
        let cov = [
            [m[4] / n - mean.x * mean.x, m[5] / n - mean.x * mean.y, m[6] / n - mean.x * mean.z],
            [m[5] / n - mean.x * mean.y, m[7] / n - mean.y * mean.y, m[8] / n - mean.y * mean.z],
            [m[6] / n - mean.x * mean.z, m[8] / n - mean.y * mean.z, m[9] / n - mean.z * mean.z],
        ];
        smallest_eigenvector(cov)
    }
}

/// Summed-area tables of N channels: window sums in constant time.
struct SummedArea<const N: usize> {
    width: usize,
    table: Vec<[f64; N]>,
}

impl<const N: usize> SummedArea<N> {
    /// Each row's running sums in parallel, then the rows added down the columns (the same
    /// additions, in the same order, as one pass).
    fn new(w: usize, h: usize, value: impl Fn(usize) -> [f64; N] + Sync) -> SummedArea<N> {
        let stride = w + 1;
        let mut table = vec![[0.0; N]; stride * (h + 1)];
        table.par_chunks_mut(stride).skip(1).enumerate().for_each(|(y, out)| {
            let mut row = [0.0; N];
            for x in 0..w {
                let v = value(y * w + x);
                for k in 0..N {
                    row[k] += v[k];
                }
                out[x + 1] = row;
            }
        });
        for y in 1..h {
            let (above, rest) = table.split_at_mut((y + 1) * stride);
            let above = &above[y * stride..];
            for (cell, up) in rest[..stride].iter_mut().zip(above) {
                for k in 0..N {
                    cell[k] += up[k];
                }
            }
        }
        SummedArea { width: stride, table }
    }

    /// Sum over pixels [x0, x1) x [y0, y1).
    fn sum(&self, x0: usize, y0: usize, x1: usize, y1: usize) -> [f64; N] {
        let at = |x: usize, y: usize| &self.table[y * self.width + x];
        let (a, b, c, d) = (at(x1, y1), at(x0, y1), at(x1, y0), at(x0, y0));
        std::array::from_fn(|k| a[k] - b[k] - c[k] + d[k])
    }
}

/// The unit normal of the least-squares plane through points, or `None` when they are
/// collinear or fewer than 3.
pub fn plane_normal(points: &[DVec3]) -> Option<DVec3> {
    let mut m = Moments::default();
    for p in points {
        m.add(*p);
    }
    m.normal()
}

/// The eigenvector of the smallest eigenvalue of a symmetric 3x3 matrix (closed-form
/// eigenvalues, vector from cross products of the shifted rows), or `None` when the two
/// smallest eigenvalues are both zero (points on a line) or the matrix is isotropic.
fn smallest_eigenvector(c: [[f64; 3]; 3]) -> Option<DVec3> {
    let p1 = c[0][1] * c[0][1] + c[0][2] * c[0][2] + c[1][2] * c[1][2];
    let q = (c[0][0] + c[1][1] + c[2][2]) / 3.0;
    let p2 = (c[0][0] - q).powi(2) + (c[1][1] - q).powi(2) + (c[2][2] - q).powi(2) + 2.0 * p1;
    if p2 <= 0.0 {
        return None;
    }
    let p = (p2 / 6.0).sqrt();
    let b = |i: usize, j: usize| (c[i][j] - if i == j { q } else { 0.0 }) / p;
    let det = b(0, 0) * (b(1, 1) * b(2, 2) - b(1, 2) * b(2, 1)) - b(0, 1) * (b(1, 0) * b(2, 2) - b(1, 2) * b(2, 0))
        + b(0, 2) * (b(1, 0) * b(2, 1) - b(1, 1) * b(2, 0));
    let phi = (det / 2.0).clamp(-1.0, 1.0).acos() / 3.0;
    let largest = q + 2.0 * p * phi.cos();
    let smallest = q + 2.0 * p * (phi + 2.0 * std::f64::consts::FRAC_PI_3).cos();
    let middle = 3.0 * q - largest - smallest;
    // acos is ill-conditioned near 1, so "zero" is judged coarsely.
    if middle <= 1e-6 * largest.abs() {
        return None;
    }
    let rows = [0, 1, 2].map(|i| DVec3::new(c[i][0], c[i][1], c[i][2]) - DVec3::AXES[i] * smallest);
    let candidates = [rows[0].cross(rows[1]), rows[0].cross(rows[2]), rows[1].cross(rows[2])];
    let best = candidates.into_iter().max_by(|a, b| a.length_squared().total_cmp(&b.length_squared()))?;
    (best.length_squared() > 0.0).then(|| best.normalize())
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
        let collinear = plane_normal(&[DVec3::ZERO, DVec3::X, DVec3::X * 2.0]);
        assert!(collinear.is_none(), "collinear: {collinear:?}");
        assert!(plane_normal(&[DVec3::ZERO, DVec3::X]).is_none(), "too few");
    }

    #[test]
    fn smallest_eigenvector_of_a_known_matrix() {
        let v = smallest_eigenvector([[3.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 2.0]]).unwrap();
        assert!((v.y.abs() - 1.0).abs() < 1e-12, "{v:?}");
        // A rotated case: eigenvalues 5, 2, 0.5 along known axes.
        let axes = [DVec3::new(1.0, 1.0, 0.0).normalize(), DVec3::new(-1.0, 1.0, 1.0).normalize()];
        let third = axes[0].cross(axes[1]);
        let m = |i: usize, j: usize| {
            5.0 * axes[0][i] * axes[0][j] + 2.0 * axes[1][i] * axes[1][j] + 0.5 * third[i] * third[j]
        };
        let v = smallest_eigenvector(std::array::from_fn(|i| std::array::from_fn(|j| m(i, j)))).unwrap();
        assert!(v.dot(third).abs() > 1.0 - 1e-12, "{v:?}");
    }
}
