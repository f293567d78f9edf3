//! Spherical marching cubes (Infinigen supplement §6.2.1): a lattice uniform in yaw and pitch
//! about the camera and logarithmic in distance, so that every cell spans about the same
//! number of pixels wherever it is. Only blocks near the visible surface are evaluated densely.
//!
//! Yaw and pitch are taken about the camera's own up axis, so a wide horizontal field of view
//! needs no special case; the view is still cut into frusta of at most [`MAX_FRUSTUM_DEG`] of
//! yaw each, meshed as separate lattices, which keeps each lattice's cells close to cubes.

use std::collections::BTreeSet;

use glam::Vec3;
use rayon::prelude::*;

use crate::marching::{Lattice, Meshed, UniformGrid, merge, mesh_block, mesh_blocks};
use crate::raycast::surface_depth;

pub const MAX_FRUSTUM_DEG: f32 = 80.0;

/// A pinhole view as the mesher needs it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    pub eye: Vec3,
    /// Unit forward, right and up of the camera (orthonormal).
    pub forward: Vec3,
    pub right: Vec3,
    pub up: Vec3,
    /// Full fields of view, radians.
    pub hfov: f32,
    pub vfov: f32,
    pub width_px: u32,
    pub height_px: u32,
}

impl View {
    /// Direction of image point (u, v), each in -1..1, as a perspective camera shoots it.
    pub fn pixel_ray(&self, u: f32, v: f32) -> Vec3 {
        let (tx, ty) = ((0.5 * self.hfov).tan(), (0.5 * self.vfov).tan());
        (self.forward + self.right * (u * tx) + self.up * (v * ty)).normalize()
    }

    /// The ray through the centre of pixel `k` (row-major, top row first).
    pub fn pixel_ray_of(&self, k: usize) -> Vec3 {
        let (w, h) = (self.width_px as usize, self.height_px as usize);
        let u = ((k % w) as f32 + 0.5) / w as f32 * 2.0 - 1.0;
        let v = 1.0 - ((k / w) as f32 + 0.5) / h as f32 * 2.0;
        self.pixel_ray(u, v)
    }

    /// Yaw and pitch, radians, of an offset `d` of length `r` from the eye, about the
    /// camera's own axes.
    pub fn yaw_pitch(&self, d: Vec3, r: f32) -> (f32, f32) {
        let yaw = libm::atan2f(d.dot(self.right), d.dot(self.forward));
        (yaw, libm::asinf((d.dot(self.up) / r).clamp(-1.0, 1.0)))
    }

    /// Mean angle a pixel subtends horizontally, radians.
    pub fn pixel_angle(&self) -> f32 {
        self.hfov / self.width_px as f32
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SphericalSettings {
    /// Cell size in pixels (1 gives about two triangles per pixel on a facing surface).
    pub pixels_per_cell: f32,
    pub d_min: f32,
    pub d_max: f32,
    /// Cells per block side.
    pub block: u32,
    /// Rays of the visible-block search, one every this many cells.
    pub ray_spacing: u32,
    /// Passes that follow the surface out of meshed blocks into unmarked neighbours.
    pub recheck_passes: u32,
    /// Radial cell length over lateral cell width. Above 1 a grazing surface crosses fewer
    /// cells per pixel (fewer triangles); the depth of a plane stays exact at any stretch.
    pub radial_stretch: f32,
    /// Keep sheets and spikes thinner than a cell (as blobs about a cell thick), at the cost
    /// of marching the field along the edges near the surface.
    pub thin_features: bool,
}

impl Default for SphericalSettings {
    fn default() -> Self {
        SphericalSettings {
            pixels_per_cell: 1.0,
            d_min: 0.1,
            d_max: 1000.0,
            block: 8,
            ray_spacing: 4,
            recheck_passes: 2,
            radial_stretch: 1.0,
            thin_features: false,
        }
    }
}

/// The origin of a ray lies inside the solid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InsideSolid {
    pub point: Vec3,
    pub distance: f32,
}

/// One frustum's lattice: node (i, j, k) at `eye + dir(i, j) * radius(k)`.
pub struct SphericalLattice {
    pub eye: Vec3,
    pub dirs: Vec<Vec3>,
    pub radii: Vec<f32>,
    pub n_yaw: u32,
    pub n_pitch: u32,
    /// Cell angle, radians.
    pub step: f32,
    /// Ratio of consecutive radii.
    pub q: f64,
    /// First global yaw column and the number of global columns (for welding frusta).
    pub col0: u32,
    pub columns: u32,
}

impl Lattice for SphericalLattice {
    fn dims(&self) -> [u32; 3] {
        [self.n_yaw, self.n_pitch, self.radii.len() as u32]
    }
    fn position(&self, n: [u32; 3]) -> Vec3 {
        self.eye + self.dirs[(n[0] + self.n_yaw * n[1]) as usize] * self.radii[n[2] as usize]
    }
    fn key_space(&self) -> ([u32; 3], [u32; 3]) {
        ([self.columns + 1, self.n_pitch, self.radii.len() as u32], [self.col0, 0, 0])
    }
}

impl SphericalLattice {
    /// The lattice over `count` yaw columns from global column `col0` (column g at yaw
    /// `start + g * yaw_step`, of `columns` in all) and pitch range `pitch` (radians).
    pub fn new(
        view: &View,
        (start, yaw_step, col0, count, columns): (f32, f32, u32, u32, u32),
        pitch: (f32, f32),
        step: f32,
        stretch: f32,
        (d_min, d_max): (f32, f32),
    ) -> Self {
        let n_yaw = count + 1;
        let n_pitch = (((pitch.1 - pitch.0) / step).ceil() as u32).max(1) + 1;
        let mut dirs = Vec::with_capacity((n_yaw * n_pitch) as usize);
        for j in 0..n_pitch {
            let ph = f64::from(pitch.0) + f64::from(j) * f64::from(step);
            for i in 0..n_yaw {
                let th = f64::from(start) + f64::from(col0 + i) * f64::from(yaw_step);
                let (st, ct, sp, cp) = (libm::sin(th), libm::cos(th), libm::sin(ph), libm::cos(ph));
                let d = view.right * (cp * st) as f32 + view.up * sp as f32 + view.forward * (cp * ct) as f32;
                dirs.push(d.normalize());
            }
        }
        let q = 1.0 + f64::from(step) * f64::from(stretch);
        let layers = (libm::log(f64::from(d_max / d_min)) / libm::log(q)).ceil().max(1.0) as u32 + 1;
        let radii = (0..layers).map(|k| (f64::from(d_min) * libm::pow(q, f64::from(k))) as f32).collect();
        SphericalLattice { eye: view.eye, dirs, radii, n_yaw, n_pitch, step, q, col0, columns }
    }

    fn layer_of(&self, t: f32) -> f32 {
        (libm::log(f64::from(t / self.radii[0])) / libm::log(self.q)).max(0.0) as f32
    }
}

/// What the spherical mesher did, for reports and benchmarks.
#[derive(Clone, Debug, Default)]
pub struct SphericalStats {
    pub frusta: usize,
    pub rays: usize,
    pub marked_blocks: usize,
    pub recheck_blocks: usize,
}

/// Meshes the surface of `field` seen by `view`. Errors if the eye is inside the solid.
pub fn spherical_marching_cubes<F: Fn(Vec3) -> f32 + Sync>(
    view: &View,
    settings: &SphericalSettings,
    field: &F,
) -> Result<(Meshed, SphericalStats), InsideSolid> {
    let d0 = field(view.eye);
    if d0 < 0.0 {
        return Err(InsideSolid { point: view.eye, distance: d0 });
    }
    let (step, yaw_half, pitch_half) = domain(view, settings);
    let frusta = ((2.0 * yaw_half) / MAX_FRUSTUM_DEG.to_radians()).ceil().max(1.0) as u32;
    // Columns are numbered across all frusta so seam nodes are the same samples in both.
    let columns = ((2.0 * yaw_half / step).ceil() as u32).max(frusta);
    let per = columns.div_ceil(frusta);
    let columns = per * frusta;
    let yaw_step = 2.0 * yaw_half / columns as f32;
    let mut out = Meshed::default();
    let mut stats = SphericalStats { frusta: frusta as usize, ..SphericalStats::default() };
    for f in 0..frusta {
        let lattice = SphericalLattice::new(
            view,
            (-yaw_half, yaw_step, f * per, per, columns),
            (-pitch_half, pitch_half),
            step,
            settings.radial_stretch,
            (settings.d_min, settings.d_max),
        );
        mesh_frustum(&lattice, settings, field, &mut stats, &mut out);
    }
    Ok((out, stats))
}

fn mesh_frustum<F: Fn(Vec3) -> f32 + Sync>(
    lattice: &SphericalLattice,
    s: &SphericalSettings,
    field: &F,
    stats: &mut SphericalStats,
    out: &mut Meshed,
) {
    let [ni, nj, nk] = lattice.dims();
    let b = s.block;
    let nb = [ni - 1, nj - 1, nk - 1].map(|c| c.div_ceil(b));
    // Visible-block search: rays every few cells, traced to the first surface.
    let sp = s.ray_spacing.max(1);
    let ray_nodes: Vec<(u32, u32)> = (0..nj)
        .filter(|j| j.is_multiple_of(sp) || *j == nj - 1)
        .flat_map(|j| (0..ni).filter(move |i| i.is_multiple_of(sp) || *i == ni - 1).map(move |i| (i, j)))
        .collect();
    // With thin features asked for, the search steps finer so it does not step over them.
    let cone = if s.thin_features { 0.0625 } else { 0.5 } * lattice.step;
    let hits: Vec<Option<f32>> = ray_nodes
        .par_iter()
        .map(|&(i, j)| {
            let dir = lattice.dirs[(i + ni * j) as usize];
            // The first sign change, not merely where the field falls under the cone: a
            // distance bound shrinks well below the true gap on steep ground, and a ray
            // stopped there would mark blocks short of the surface it grazes.
            surface_depth(field, lattice.eye, dir, (s.d_min, s.d_max), cone)
        })
        .collect();
    stats.rays += hits.len();
    // Per block column, the range of hit layers of the rays that touch it: the visible
    // surface between neighbouring rays lies (nearly always) between their depths.
    let cols = (nb[0] * nb[1]) as usize;
    let mut range = vec![(u32::MAX, 0u32); cols];
    let mut any_hit = vec![false; cols];
    let touch = |n: u32, nblocks: u32| -> [Option<u32>; 2] {
        let a = (n / b).min(nblocks - 1);
        let below = if n.is_multiple_of(b) && n > 0 { Some(n / b - 1) } else { None };
        [Some(a), below]
    };
    for (&(i, j), hit) in ray_nodes.iter().zip(&hits) {
        // A ray that escapes may pass over surface its neighbours do not see (behind a
        // crest, towards the horizon): its columns reach out to d_max.
        let k = hit.map_or((nk - 1) as f32, |t| lattice.layer_of(t));
        let (k0, k1) = ((k - 2.0).max(0.0) as u32, ((k + 2.0) as u32).min(nk - 2));
        for bi in touch(i, nb[0]).into_iter().flatten() {
            for bj in touch(j, nb[1]).into_iter().flatten() {
                let c = (bi + nb[0] * bj) as usize;
                any_hit[c] |= hit.is_some();
                let r = &mut range[c];
                if hit.is_some() {
                    r.0 = r.0.min(k0 / b);
                }
                r.1 = r.1.max(k1 / b);
            }
        }
    }
    let mut marked: BTreeSet<[u32; 3]> = BTreeSet::new();
    for bj in 0..nb[1] {
        for bi in 0..nb[0] {
            let c = (bi + nb[0] * bj) as usize;
            let (lo, hi) = range[c];
            if any_hit[c] && lo <= hi {
                for bk in lo..=hi.min(nb[2] - 1) {
                    marked.insert([bi, bj, bk]);
                }
            }
        }
    }
    stats.marked_blocks += marked.len();
    let blocks: Vec<[u32; 3]> = marked.iter().copied().collect();
    let results: Vec<_> = blocks
        .par_iter()
        .map(|&blk| mesh_block(lattice, b, blk, field, &|_: [u32; 3]| true, s.thin_features))
        .collect();
    let crossed: Vec<u8> = results.iter().map(|r| r.crossed_faces).collect();
    merge(out, results);
    // Re-check for holes: follow the surface across block faces into unmarked blocks.
    let mut frontier: Vec<([u32; 3], u8)> = blocks.iter().copied().zip(crossed).collect();
    for _ in 0..s.recheck_passes {
        let mut next: BTreeSet<[u32; 3]> = BTreeSet::new();
        for (blk, faces) in &frontier {
            for bit in 0..6 {
                if faces & (1 << bit) == 0 {
                    continue;
                }
                let (axis, up) = (bit / 2, bit % 2 == 1);
                let mut nbk = *blk;
                if up {
                    if nbk[axis] + 1 >= nb[axis] {
                        continue;
                    }
                    nbk[axis] += 1;
                } else {
                    if nbk[axis] == 0 {
                        continue;
                    }
                    nbk[axis] -= 1;
                }
                if !marked.contains(&nbk) {
                    next.insert(nbk);
                }
            }
        }
        if next.is_empty() {
            break;
        }
        let blocks: Vec<[u32; 3]> = next.iter().copied().collect();
        stats.recheck_blocks += blocks.len();
        marked.extend(blocks.iter().copied());
        let results: Vec<_> = blocks
            .par_iter()
            .map(|&blk| mesh_block(lattice, b, blk, field, &|_: [u32; 3]| true, s.thin_features))
            .collect();
        frontier = blocks.iter().copied().zip(results.iter().map(|r| r.crossed_faces)).collect();
        merge(out, results);
    }
}

/// Whether a world point lies inside the lattice's domain (the view's yaw/pitch box between
/// d_min and d_max), so a coarse mesher can leave that part to the fine one.
pub fn in_view_domain(view: &View, settings: &SphericalSettings, p: Vec3) -> bool {
    let d = p - view.eye;
    let r = d.length();
    if r < settings.d_min || r > settings.d_max {
        return false;
    }
    let (_, yaw_half, pitch_half) = domain(view, settings);
    let (yaw, pitch) = view.yaw_pitch(d, r);
    yaw.abs() <= yaw_half && pitch.abs() <= pitch_half
}

/// The lattice's cell angle and the half extents (yaw, pitch) of its domain: the view with
/// one cell of margin, so the image edge lies inside the lattice.
fn domain(view: &View, settings: &SphericalSettings) -> (f32, f32, f32) {
    let step = view.pixel_angle() * settings.pixels_per_cell;
    (step, 0.5 * view.hfov + step, (0.5 * view.vfov + step).min(89f32.to_radians()))
}

/// Uniform marching cubes (the reference mesher) over the view's domain only: the blocks of
/// a grid of `cell`-metre cells that reach into the yaw/pitch box between d_min and d_max, and
/// between heights `z_range`. Cells wholly outside the domain are left out, so the triangle
/// count is what a uniform mesher needs for this view, not for a whole box around it.
pub fn uniform_marching_cubes_in_view<F: Fn(Vec3) -> f32 + Sync>(
    view: &View,
    settings: &SphericalSettings,
    cell: f32,
    z_range: (f32, f32),
    field: &F,
) -> Meshed {
    let (_, yaw_half, pitch_half) = domain(view, settings);
    // The domain's bounding box: the eye and its corner rays out to d_max (and the yaw/pitch
    // extremes, which a wide view reaches between the corners).
    let (mut lo, mut hi) = (view.eye, view.eye);
    for yaw in [-yaw_half, 0.0, yaw_half] {
        for pitch in [-pitch_half, 0.0, pitch_half] {
            let dir = view.right * (pitch.cos() * yaw.sin())
                + view.up * pitch.sin()
                + view.forward * (pitch.cos() * yaw.cos());
            let p = view.eye + dir * settings.d_max;
            (lo, hi) = (lo.min(p), hi.max(p));
        }
    }
    lo.z = lo.z.max(z_range.0);
    hi.z = hi.z.min(z_range.1);
    if lo.z >= hi.z {
        return Meshed::default();
    }
    let dims = ((hi - lo) / cell).ceil().as_uvec3() + 1;
    let grid = UniformGrid { origin: lo, cell, dims: dims.to_array() };
    let block = 8u32;
    let radius = 0.5 * cell * block as f32 * 3f32.sqrt();
    // A block is kept when its bounding sphere can reach the domain (a conservative cone test).
    let reaches = |c: Vec3, _side: f32| {
        let d = c - view.eye;
        let r = d.length();
        if r <= radius {
            return true;
        }
        if r - radius > settings.d_max || r + radius < settings.d_min {
            return false;
        }
        let margin = (radius / r).min(1.0).asin();
        let (yaw, pitch) = view.yaw_pitch(d, r);
        yaw.abs() <= yaw_half + margin && pitch.abs() <= pitch_half + margin
    };
    let blocks = grid.blocks_where(block, reaches);
    let keep = |c: [u32; 3]| grid.cell_corners(c).iter().any(|&q| in_view_domain(view, settings, q));
    mesh_blocks(&grid, block, &blocks, field, &keep).0
}
