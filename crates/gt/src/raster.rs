//! The visibility buffer: for every sample, the nearest surface (object, triangle) and its
//! inverse depth. A grid of scale s has s x s samples per pixel, sample (i, j) sitting at
//! pixel coordinates ((i + 0.5) / s, (j + 0.5) / s); scale 1 samples pixel centres.
//!
//! Rows are cut into bands rasterized in parallel, each band owning its rows; triangles are
//! binned to bands first. Ties in depth go to the smaller (object, triangle), so the result
//! never depends on the order of work or the thread count. Instances are expanded band by
//! band from their prototype, never flattened, nearest first; one whose screen box is already
//! covered by nearer surfaces at every sample is skipped unexpanded (occlusion culling: a
//! distant field of rocks or trees hides most of itself).

use glam::{DVec3, Mat4, Vec3};
use rayon::prelude::*;

use crate::camera::Camera;
use crate::scene::{Prototype, Scene, cube_corners};

/// "No surface" in `object` and `triangle`.
pub const NONE: u32 = u32::MAX;
/// Triangle index recorded for exact spheres.
pub const SPHERE_TRIANGLE: u32 = u32::MAX - 1;

/// Pixel rows per band.
const BAND_ROWS: usize = 8;

/// An instance spanning more bands than this is expanded once and its triangles binned like
/// a mesh's; a smaller one is expanded in each band it touches (cheaper than binning its few
/// triangles). Without the split a tree filling the frame was transformed once per band.
const EXPAND_BANDS: usize = 4;

/// Triangles per parallel chunk when binning a mesh.
const BIN_CHUNK: usize = 1 << 16;

pub struct VisBuffer {
    pub width: usize,
    pub height: usize,
    pub scale: usize,
    /// 1 / depth (depth along the view axis); 0 where nothing is hit.
    pub inv_depth: Vec<f32>,
    pub object: Vec<u32>,
    pub triangle: Vec<u32>,
}

impl VisBuffer {
    /// Nothing hit anywhere yet (the bands set `NONE` in their own rows, in parallel).
    fn empty(camera: &Camera, scale: usize) -> VisBuffer {
        let (width, height) = (camera.width * scale, camera.height * scale);
        let n = width * height;
        VisBuffer { width, height, scale, inv_depth: vec![0.0; n], object: vec![0; n], triangle: vec![0; n] }
    }
}

/// A triangle in sample space: (x, y, 1/depth) per vertex.
type ScreenTri = [[f32; 3]; 3];

struct Bins {
    /// Per band: (mesh, triangle) pairs, in mesh then triangle order.
    mesh_tris: Vec<Vec<(u32, u32)>>,
    /// Per band: indices into `clipped`.
    clipped: Vec<Vec<u32>>,
    /// Per band: indices into the small instances, nearest first.
    instances: Vec<Vec<u32>>,
    /// Per band: (expanded instance, triangle) pairs.
    expanded_tris: Vec<Vec<(u32, u32)>>,
    /// Per band: sphere indices.
    spheres: Vec<Vec<u32>>,
}

/// One visibility buffer per entry of `scales`, all from one pass over the geometry (the
/// costly part is per triangle, not per sample).
pub fn rasterize(scene: &Scene, camera: &Camera, scales: &[usize]) -> Vec<VisBuffer> {
    rasterize_with(scene, camera, scales, true).0
}

/// `rasterize`, with occlusion culling on or off (the buffers are the same either way), and
/// how many (instance, band) draws culling skipped.
pub fn rasterize_with(
    scene: &Scene,
    camera: &Camera,
    scales: &[usize],
    occlusion_culling: bool,
) -> (Vec<VisBuffer>, usize) {
    let bands = camera.height.div_ceil(BAND_ROWS);
    let view = SampleView::new(camera);

    // Mesh vertices projected once; triangles touching the near plane are clipped in camera space.
    let projected: Vec<Vec<[f32; 3]>> =
        scene.meshes.iter().map(|m| m.positions.par_iter().map(|p| view.project_world(*p)).collect()).collect();
    let mut clipped: Vec<(ScreenTri, u32, u32)> = Vec::new();
    let mut bins = Bins {
        mesh_tris: vec![Vec::new(); bands],
        clipped: vec![Vec::new(); bands],
        instances: vec![Vec::new(); bands],
        expanded_tris: vec![Vec::new(); bands],
        spheres: vec![Vec::new(); bands],
    };
    for (mi, mesh) in scene.meshes.iter().enumerate() {
        let verts = &projected[mi];
        // Binned in parallel chunks, each keeping triangle order; chunks are joined in order.
        let chunks: Vec<(Vec<Vec<u32>>, Vec<u32>)> = mesh
            .triangles
            .par_chunks(BIN_CHUNK)
            .enumerate()
            .map(|(c, tris)| {
                let (mut per_band, mut near) = (vec![Vec::new(); bands], Vec::new());
                for (k, t) in tris.iter().enumerate() {
                    let ti = (c * BIN_CHUNK + k) as u32;
                    let v = t.map(|i| verts[i as usize]);
                    if v.iter().any(|p| p[2] <= 0.0) {
                        near.push(ti);
                    } else if let Some((b0, b1)) = view.band_range(&v, bands) {
                        per_band[b0..=b1].iter_mut().for_each(|b: &mut Vec<u32>| b.push(ti));
                    }
                }
                (per_band, near)
            })
            .collect();
        bins.mesh_tris.par_iter_mut().enumerate().for_each(|(band, out)| {
            out.extend(chunks.iter().flat_map(|(per_band, _)| per_band[band].iter().map(|&ti| (mi as u32, ti))));
        });
        for &ti in chunks.iter().flat_map(|(_, near)| near) {
            let world = mesh.triangles[ti as usize].map(|i| mesh.positions[i as usize]);
            for piece in view.clip_world(world) {
                let index = clipped.len() as u32;
                if let Some((b0, b1)) = view.band_range(&piece, bands) {
                    bins.clipped[b0..=b1].iter_mut().for_each(|b| b.push(index));
                }
                clipped.push((piece, mesh.object, ti));
            }
        }
    }
    let mut large: Vec<(u32, u32)> = Vec::new();
    let mut small: Vec<SmallInstance> = Vec::new();
    for (k, inst) in scene.instancers.iter().enumerate() {
        for (i, instance) in inst.instances.iter().enumerate() {
            let (lo, hi) = inst.prototypes[instance.proto as usize].bounds;
            // The same matrix the raster transforms the prototype's vertices with.
            let to_camera = view.world_to_camera * instance.transform;
            let corners = box_corners(lo, hi).map(|c| to_camera.transform_point3(c));
            let Some(screen) = view.screen_box(&corners, bands) else { continue };
            let (b0, b1) = screen.bands;
            if b1 - b0 + 1 > EXPAND_BANDS {
                large.push((k as u32, i as u32));
            } else {
                small.push(SmallInstance { instancer: k as u32, instance: i as u32, screen });
            }
        }
    }
    // Nearest first, so that nearer instances are drawn before the ones they may hide.
    small.par_sort_by(|a, b| {
        b.screen.max_inv.total_cmp(&a.screen.max_inv).then((a.instancer, a.instance).cmp(&(b.instancer, b.instance)))
    });
    for (s, inst) in small.iter().enumerate() {
        let (b0, b1) = inst.screen.bands;
        bins.instances[b0..=b1].iter_mut().for_each(|b| b.push(s as u32));
    }
    // Large instances: every triangle projected (or clipped) once, then binned.
    let expanded: Vec<Expanded> =
        large.par_iter().map(|&(k, i)| expand(&view, &scene.instancers[k as usize], i as usize, bands)).collect();
    for (e, ex) in expanded.iter().enumerate() {
        for &(ti, b0, b1) in &ex.bands {
            bins.expanded_tris[b0 as usize..=b1 as usize].iter_mut().for_each(|b| b.push((e as u32, ti)));
        }
        for (piece, ti) in &ex.clipped {
            let index = clipped.len() as u32;
            if let Some((b0, b1)) = view.band_range(piece, bands) {
                bins.clipped[b0..=b1].iter_mut().for_each(|b| b.push(index));
            }
            clipped.push((*piece, ex.object, *ti));
        }
    }
    for (s, sphere) in scene.spheres.iter().enumerate() {
        let corners = cube_corners(sphere.radius)
            .map(|c| view.world_to_camera.transform_point3(sphere.to_world.transform_point3(c).as_vec3()));
        if let Some(ScreenBox { bands: (b0, b1), .. }) = view.screen_box(&corners, bands) {
            bins.spheres[b0..=b1].iter_mut().for_each(|b| b.push(s as u32));
        }
    }

    // One band per task: bands differ a hundredfold in cost (a horizon of distant instances
    // against empty sky), and rayon would otherwise hand out runs of bands to one thread.
    // Each band draws straight into its own rows of every buffer.
    let mut buffers: Vec<VisBuffer> = scales.iter().map(|&s| VisBuffer::empty(camera, s)).collect();
    let mut per_band: Vec<Vec<Target>> = (0..bands).map(|_| Vec::with_capacity(scales.len())).collect();
    for buffer in &mut buffers {
        let (width, scale) = (buffer.width, buffer.scale);
        let n = width * BAND_ROWS * scale;
        let chunks = buffer.inv_depth.chunks_mut(n).zip(buffer.object.chunks_mut(n)).zip(buffer.triangle.chunks_mut(n));
        for (band, ((depth, object), triangle)) in chunks.enumerate() {
            let (y0, rows) = (band * BAND_ROWS * scale, depth.len() / width);
            per_band[band].push(Target { scale, width, y0, rows, depth, object, triangle });
        }
    }
    let culled = per_band.into_par_iter().with_max_len(1).enumerate().map(|(band, mut targets)| {
        let y0 = band * BAND_ROWS;
        let rows = BAND_ROWS.min(camera.height - y0);
        targets.iter_mut().for_each(|t| {
            t.object.fill(NONE);
            t.triangle.fill(NONE);
        });
        for &(mi, ti) in &bins.mesh_tris[band] {
            let mesh = &scene.meshes[mi as usize];
            let v = mesh.triangles[ti as usize].map(|i| projected[mi as usize][i as usize]);
            draw(&mut targets, &v, mesh.object, ti);
        }
        for &c in &bins.clipped[band] {
            let (v, object, ti) = &clipped[c as usize];
            draw(&mut targets, v, *object, *ti);
        }
        for &(e, ti) in &bins.expanded_tris[band] {
            let ex = &expanded[e as usize];
            let t = ex.triangles[ti as usize];
            draw(&mut targets, &t.map(|i| ex.screen[i as usize]), ex.object, ti);
        }
        let (mut cam, mut screen, mut open, mut culled) = (Vec::new(), Vec::new(), Vec::new(), 0);
        for &s in &bins.instances[band] {
            let SmallInstance { instancer, instance, screen: extent } = &small[s as usize];
            // The scales at which the instance may still win a sample: the others are skipped.
            open.clear();
            open.extend(targets.iter().map(|t| !(occlusion_culling && t.hidden(extent))));
            if !open.contains(&true) {
                culled += 1;
                continue;
            }
            let draw_open = |targets: &mut [Target], v: &ScreenTri, object: u32, triangle: u32| {
                for (target, _) in targets.iter_mut().zip(&open).filter(|(_, open)| **open) {
                    target.triangle(v, object, triangle);
                }
            };
            let inst = &scene.instancers[*instancer as usize];
            let instance = &inst.instances[*instance as usize];
            let proto = &inst.prototypes[instance.proto as usize];
            let to_camera = view.world_to_camera * instance.transform;
            view.instance_vertices(proto, &to_camera, &mut cam, &mut screen);
            let (band_lo, band_hi) = (y0 as f32, (y0 + rows) as f32);
            let front = front_side(proto, &to_camera);
            for (ti, t) in proto.triangles.iter().enumerate() {
                let c = t.map(|i| cam[i as usize]);
                if is_back_face(&c, front) {
                    continue;
                }
                let v = t.map(|i| screen[i as usize]);
                if v.iter().all(|p| p[2] > 0.0) {
                    let (ymin, ymax) = (v[0][1].min(v[1][1]).min(v[2][1]), v[0][1].max(v[1][1]).max(v[2][1]));
                    if ymax >= band_lo && ymin <= band_hi {
                        draw_open(&mut targets, &v, instance.object, ti as u32);
                    }
                } else {
                    for piece in view.clip_camera(c) {
                        draw_open(&mut targets, &piece, instance.object, ti as u32);
                    }
                }
            }
        }
        for &s in &bins.spheres[band] {
            targets.iter_mut().for_each(|t| t.sphere(&view, &scene.spheres[s as usize]));
        }
        culled
    });
    let culled = culled.sum();
    (buffers, culled)
}

/// One triangle into the band's target at every scale.
fn draw(targets: &mut [Target], v: &ScreenTri, object: u32, triangle: u32) {
    targets.iter_mut().for_each(|t| t.triangle(v, object, triangle));
}

/// For a closed prototype seen from outside its box: the sign that makes its front faces'
/// normals point toward the eye (back faces are then never visible and are skipped).
fn front_side(proto: &Prototype, to_camera: &Mat4) -> Option<f32> {
    let cull = proto.closed_winding.filter(|_| {
        let eye = to_camera.inverse().transform_point3(Vec3::ZERO);
        let (lo, hi) = proto.bounds;
        let margin = (hi - lo).max_element() * 0.01;
        !(eye.cmpge(lo - margin).all() && eye.cmple(hi + margin).all())
    });
    cull.map(|w| w * to_camera.determinant().signum())
}

/// Counter-clockwise seen from outside: on back faces the normal points away from the eye
/// (at the camera-space origin).
fn is_back_face(cam: &[Vec3; 3], front: Option<f32>) -> bool {
    front.is_some_and(|front| (cam[1] - cam[0]).cross(cam[2] - cam[0]).dot(cam[0]) * front >= 0.0)
}

/// A large instance's triangles in sample space: the vertices projected, the bands of each
/// visible triangle, and the pieces of those crossing the near plane.
struct Expanded<'a> {
    object: u32,
    triangles: &'a [[u32; 3]],
    screen: Vec<[f32; 3]>,
    /// (triangle, first band, last band).
    bands: Vec<(u32, u32, u32)>,
    clipped: Vec<(ScreenTri, u32)>,
}

fn expand<'a>(view: &SampleView, inst: &'a crate::scene::InstancerObject, i: usize, bands: usize) -> Expanded<'a> {
    let instance = &inst.instances[i];
    let proto = &inst.prototypes[instance.proto as usize];
    let to_camera = view.world_to_camera * instance.transform;
    let (mut cam, mut screen) = (Vec::new(), Vec::new());
    view.instance_vertices(proto, &to_camera, &mut cam, &mut screen);
    let front = front_side(proto, &to_camera);
    let mut out = Expanded {
        object: instance.object,
        triangles: &proto.triangles,
        screen,
        bands: Vec::new(),
        clipped: Vec::new(),
    };
    for (ti, t) in proto.triangles.iter().enumerate() {
        let c = t.map(|k| cam[k as usize]);
        if is_back_face(&c, front) {
            continue;
        }
        let v = t.map(|k| out.screen[k as usize]);
        if v.iter().all(|p| p[2] > 0.0) {
            if let Some((b0, b1)) = view.band_range(&v, bands) {
                out.bands.push((ti as u32, b0 as u32, b1 as u32));
            }
        } else {
            out.clipped.extend(view.clip_camera(c).into_iter().map(|piece| (piece, ti as u32)));
        }
    }
    out
}

/// The camera in pixel space, in f32 for the raster's inner loops.
struct SampleView {
    world_to_camera: Mat4,
    fx: f32,
    fy: f32,
    cx: f32,
    cy: f32,
    near: f32,
    width: f32,
    height: f32,
    camera: Camera,
}

impl SampleView {
    fn new(camera: &Camera) -> SampleView {
        SampleView {
            world_to_camera: camera.world_to_camera.as_mat4(),
            fx: camera.fx as f32,
            fy: camera.fy as f32,
            cx: camera.cx as f32,
            cy: camera.cy as f32,
            near: camera.near as f32,
            width: camera.width as f32,
            height: camera.height as f32,
            camera: camera.clone(),
        }
    }

    fn project_camera(&self, c: Vec3) -> [f32; 3] {
        let inv = 1.0 / -c.z;
        [self.cx + self.fx * c.x * inv, self.cy - self.fy * c.y * inv, inv]
    }

    /// A prototype's vertices in camera space and projected (inverse depth -1 for those in
    /// front of the near plane), into reused buffers.
    fn instance_vertices(&self, proto: &Prototype, to_camera: &Mat4, cam: &mut Vec<Vec3>, screen: &mut Vec<[f32; 3]>) {
        cam.clear();
        cam.extend(proto.positions.iter().map(|p| to_camera.transform_point3(*p)));
        screen.clear();
        screen.extend(cam.iter().map(|&c| if -c.z >= self.near { self.project_camera(c) } else { [0.0, 0.0, -1.0] }));
    }

    /// Sample-space vertex, or inverse depth -1 when in front of the near plane.
    fn project_world(&self, p: Vec3) -> [f32; 3] {
        let c = self.world_to_camera.transform_point3(p);
        if -c.z < self.near { [0.0, 0.0, -1.0] } else { self.project_camera(c) }
    }

    /// Bands a projected triangle's rows touch, or `None` when it lies off screen.
    fn band_range(&self, v: &ScreenTri, bands: usize) -> Option<(usize, usize)> {
        let (xmin, xmax) = (v[0][0].min(v[1][0]).min(v[2][0]), v[0][0].max(v[1][0]).max(v[2][0]));
        let (ymin, ymax) = (v[0][1].min(v[1][1]).min(v[2][1]), v[0][1].max(v[1][1]).max(v[2][1]));
        if !(xmax >= 0.0 && xmin <= self.width && ymax >= 0.0 && ymin <= self.height) {
            return None;
        }
        let b0 = (ymin.max(0.0) as usize / BAND_ROWS).min(bands - 1);
        let b1 = (ymax.min(self.height - 1.0).max(0.0) as usize / BAND_ROWS).min(bands - 1);
        Some((b0, b1))
    }

    /// Where a camera-space box (by its corners) may appear: its bands, its screen box and
    /// the largest inverse depth of any point inside it, both padded for the rounding of the
    /// vertices' own projection; unbounded when it reaches behind the near plane.
    fn screen_box(&self, corners: &[Vec3; 8], bands: usize) -> Option<ScreenBox> {
        if corners.iter().all(|c| -c.z < self.near) {
            return None;
        }
        // f32 transforms of points within the box agree with its corners to a few ulps of the
        // coordinates' magnitude.
        let magnitude = corners.iter().map(|c| c.abs().max_element()).fold(0.0, f32::max);
        let pad = 1e-5 * magnitude;
        let nearest = corners.iter().map(|c| -c.z).fold(f32::MAX, f32::min) - pad;
        if nearest < self.near {
            let everywhere = [[f32::MIN; 2], [f32::MAX; 2]];
            return Some(ScreenBox { bands: (0, bands - 1), bounds: everywhere, max_inv: f32::INFINITY });
        }
        let pts = corners.map(|c| self.project_camera(c));
        let (mut lo, mut hi) = ([f32::MAX; 2], [f32::MIN; 2]);
        for p in pts {
            lo = [lo[0].min(p[0]), lo[1].min(p[1])];
            hi = [hi[0].max(p[0]), hi[1].max(p[1])];
        }
        let bbox = [[lo[0], lo[1], 1.0], [hi[0], lo[1], 1.0], [hi[0], hi[1], 1.0]];
        // Interpolated inverse depths may exceed the vertices' by the barycentric weights' rounding.
        let max_inv = (1.0 + 1e-4) / nearest;
        self.band_range(&bbox, bands).map(|bands| ScreenBox { bands, bounds: [lo, hi], max_inv })
    }

    fn clip_world(&self, world: [Vec3; 3]) -> Vec<ScreenTri> {
        self.clip_camera(world.map(|p| self.world_to_camera.transform_point3(p)))
    }

    /// Sutherland-Hodgman against the near plane (-z >= near), then fan-triangulated.
    fn clip_camera(&self, cam: [Vec3; 3]) -> Vec<ScreenTri> {
        let inside = |c: Vec3| -c.z >= self.near;
        let mut poly: Vec<Vec3> = Vec::with_capacity(4);
        for k in 0..3 {
            let (a, b) = (cam[k], cam[(k + 1) % 3]);
            if inside(a) {
                poly.push(a);
            }
            if inside(a) != inside(b) {
                // Always from the inside end, so a shared edge clips to the same point in
                // both triangles.
                let (i, o) = if inside(a) { (a, b) } else { (b, a) };
                let t = (-self.near - i.z) / (o.z - i.z);
                poly.push(i + (o - i) * t);
            }
        }
        (1..poly.len().saturating_sub(1))
            .map(|k| [poly[0], poly[k], poly[k + 1]].map(|c| self.project_camera(c)))
            .collect()
    }
}

/// A box's extent on screen, in pixel coordinates, and its nearest possible inverse depth.
struct ScreenBox {
    bands: (usize, usize),
    bounds: [[f32; 2]; 2],
    max_inv: f32,
}

/// An instance expanded in each band it touches.
struct SmallInstance {
    instancer: u32,
    instance: u32,
    screen: ScreenBox,
}

fn box_corners(lo: Vec3, hi: Vec3) -> [Vec3; 8] {
    std::array::from_fn(|k| {
        Vec3::new(
            if k & 1 == 0 { lo.x } else { hi.x },
            if k & 2 == 0 { lo.y } else { hi.y },
            if k & 4 == 0 { lo.z } else { hi.z },
        )
    })
}

/// The samples of one band at one scale: sample (i, j) of the band's grid sits at pixel
/// coordinates ((i + 0.5) / scale, (y0 + j + 0.5) / scale).
struct Target<'a> {
    scale: usize,
    width: usize,
    y0: usize,
    rows: usize,
    depth: &'a mut [f32],
    object: &'a mut [u32],
    triangle: &'a mut [u32],
}

impl Target<'_> {
    #[inline]
    fn write(&mut self, index: usize, inv: f32, object: u32, triangle: u32) {
        let current = self.depth[index];
        if inv > current || (inv == current && (object, triangle) < (self.object[index], self.triangle[index])) {
            self.depth[index] = inv;
            self.object[index] = object;
            self.triangle[index] = triangle;
        }
    }

    /// Whether every sample of this band that a box could cover already holds a surface
    /// strictly nearer than any point of the box: nothing in it could win a sample, not even
    /// a tie.
    fn hidden(&self, screen: &ScreenBox) -> bool {
        if screen.max_inv == f32::INFINITY {
            return false;
        }
        let s = self.scale as f32;
        let [lo, hi] = screen.bounds;
        // Samples at pixel coordinates within the box, grown by far more than the rounding
        // between its corners' projection and its vertices'.
        const MARGIN: f32 = 0.01;
        let first = |v: f32| (((v - MARGIN) * s - 0.5).ceil() as i64).max(0);
        let last = |v: f32, end: usize| (((v + MARGIN) * s - 0.5).floor() as i64).min(end as i64 - 1);
        let (x0, x1) = (first(lo[0]), last(hi[0], self.width));
        let (y0, y1) = (first(lo[1]).max(self.y0 as i64), last(hi[1], self.y0 + self.rows));
        for y in y0..=y1 {
            let row = (y as usize - self.y0) * self.width;
            for x in x0..=x1 {
                if self.depth[row + x as usize] <= screen.max_inv {
                    return false;
                }
            }
        }
        true
    }

    /// Every sample inside the (pixel-space) triangle or on its edges (so shared edges leave
    /// no gap; a sample claimed twice goes to the nearer, then to the smaller key).
    fn triangle(&mut self, v: &ScreenTri, object: u32, triangle: u32) {
        // Most triangles of a distant surface cover no sample: their box is tested first.
        let s = self.scale as f32;
        let (xmin, xmax) = (v[0][0].min(v[1][0]).min(v[2][0]) * s, v[0][0].max(v[1][0]).max(v[2][0]) * s);
        let x0 = ceil(xmin - 0.5).max(0);
        let x1 = floor(xmax - 0.5).min(self.width as i64 - 1);
        if x1 < x0 {
            return;
        }
        let (ymin, ymax) = (v[0][1].min(v[1][1]).min(v[2][1]) * s, v[0][1].max(v[1][1]).max(v[2][1]) * s);
        let y_lo = ceil(ymin - 0.5).max(self.y0 as i64);
        let y_hi = floor(ymax - 0.5).min((self.y0 + self.rows) as i64 - 1);
        if y_hi < y_lo {
            return;
        }
        let edges = [Edge::new(&v[1], &v[2]), Edge::new(&v[2], &v[0]), Edge::new(&v[0], &v[1])];
        let area = edges[2].at_row(v[2][1]).at(v[2][0]);
        if area == 0.0 || !area.is_finite() {
            return;
        }
        let (x0, y_lo) = (x0 as usize, y_lo as usize);
        let inv_area = 1.0 / area;
        for y in y_lo..=y_hi as usize {
            let py = (y as f32 + 0.5) / s;
            let row = (y - self.y0) * self.width;
            let rows = edges.each_ref().map(|e| e.at_row(py));
            for x in x0..=x1 as usize {
                let px = (x as f32 + 0.5) / s;
                let w0 = rows[0].at(px) * inv_area;
                let w1 = rows[1].at(px) * inv_area;
                let w2 = rows[2].at(px) * inv_area;
                if w0 >= 0.0 && w1 >= 0.0 && w2 >= 0.0 {
                    let inv = w0 * v[0][2] + w1 * v[1][2] + w2 * v[2][2];
                    self.write(row + x, inv, object, triangle);
                }
            }
        }
    }

    /// An exact sphere: the ray through each sample of its screen box, in f64.
    fn sphere(&mut self, view: &SampleView, sphere: &crate::scene::SphereObject) {
        let camera = &view.camera;
        let s = self.scale as f64;
        let to_local = (camera.world_to_camera * sphere.to_world).inverse();
        let corners = cube_corners(sphere.radius).map(|c| camera.to_camera(sphere.to_world.transform_point3(c)));
        let (x_range, y_range) = if corners.iter().all(|c| -c.z >= camera.near) {
            let pts = corners.map(|c| camera.project(c));
            let lo = pts.iter().fold((f64::MAX, f64::MAX), |a, p| (a.0.min(p.0), a.1.min(p.1)));
            let hi = pts.iter().fold((f64::MIN, f64::MIN), |a, p| (a.0.max(p.0), a.1.max(p.1)));
            ((lo.0 * s, hi.0 * s), (lo.1 * s, hi.1 * s))
        } else {
            ((0.0, self.width as f64), (0.0, f64::MAX))
        };
        let x0 = x_range.0.max(0.0).floor() as usize;
        let x1 = (x_range.1.ceil().max(0.0) as usize).min(self.width);
        let y0 = (y_range.0.max(self.y0 as f64).floor() as usize).max(self.y0);
        let y1 = (y_range.1.min((self.y0 + self.rows) as f64).ceil().max(0.0) as usize).min(self.y0 + self.rows);
        let origin = to_local.transform_point3(DVec3::ZERO);
        for y in y0..y1 {
            for x in x0..x1 {
                let dir_cam = camera.direction((x as f64 + 0.5) / s, (y as f64 + 0.5) / s);
                let dir = to_local.transform_vector3(dir_cam);
                if let Some(t) = ray_sphere(origin, dir, sphere.radius) {
                    // dir_cam has z = -1, so t is the depth along the view axis.
                    if t >= camera.near {
                        self.write((y - self.y0) * self.width + x, (1.0 / t) as f32, sphere.object, SPHERE_TRIANGLE);
                    }
                }
            }
        }
    }
}

/// A triangle's edge function, always evaluated from the lexicographically smaller end, so
/// that the two triangles sharing an edge get exactly opposite values: a sample on it is
/// never missed by both.
struct Edge {
    /// The smaller end.
    from: [f32; 2],
    delta: [f32; 2],
    /// -1 when the edge runs from its larger end.
    sign: f32,
}

/// An edge's function along one row of samples.
struct EdgeRow<'a> {
    edge: &'a Edge,
    /// delta.x * (y - from.y), which the whole row shares.
    across: f32,
}

impl Edge {
    fn new(a: &[f32; 3], b: &[f32; 3]) -> Edge {
        let (from, to, sign) = if (a[0], a[1]) <= (b[0], b[1]) { (a, b, 1.0) } else { (b, a, -1.0) };
        Edge { from: [from[0], from[1]], delta: [to[0] - from[0], to[1] - from[1]], sign }
    }

    fn at_row(&self, y: f32) -> EdgeRow<'_> {
        EdgeRow { edge: self, across: self.delta[0] * (y - self.from[1]) }
    }
}

impl EdgeRow<'_> {
    fn at(&self, x: f32) -> f32 {
        let e = self.edge;
        e.sign * (self.across - e.delta[1] * (x - e.from[0]))
    }
}

/// `v.floor()` as an integer, without the libm call that `f32::floor` compiles to on
/// baseline x86-64 (NaN gives 0; infinities saturate).
fn floor(v: f32) -> i64 {
    let i = v as i64;
    if (i as f32) > v { i.saturating_sub(1) } else { i }
}

/// `v.ceil()` as an integer, likewise.
fn ceil(v: f32) -> i64 {
    let i = v as i64;
    if (i as f32) < v { i.saturating_add(1) } else { i }
}

/// The nearest t >= 0 with |origin + t dir| = radius (dir not normalised).
pub fn ray_sphere(origin: DVec3, dir: DVec3, radius: f64) -> Option<f64> {
    let a = dir.length_squared();
    let b = origin.dot(dir);
    let c = origin.length_squared() - radius * radius;
    let disc = b * b - a * c;
    if disc < 0.0 {
        return None;
    }
    let root = disc.sqrt();
    // The numerically stable pair of roots.
    let q = if b > 0.0 { -(b + root) } else { -b + root };
    let (t0, t1) = (q / a, c / q);
    let (near, far) = (t0.min(t1), t0.max(t1));
    if near >= 0.0 {
        Some(near)
    } else if far >= 0.0 {
        Some(far)
    } else {
        None
    }
}
