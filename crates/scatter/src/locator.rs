//! Vertical ray casts onto a triangle mesh.
//!
//! Scatter places instances on the terrain as it was written to the stage (read back as a
//! mesh), not on the SDF it came from, so that nothing floats above or sinks into the surface
//! a renderer actually sees.

use glam::{DVec2, DVec3, Vec2, Vec3};
use strata_mesh::TriMesh;

/// Where a vertical line meets the surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceHit {
    pub position: Vec3,
    /// Unit geometric normal of the hit triangle, flipped to face the +z side.
    pub normal: Vec3,
    /// Index of the hit triangle in the mesh.
    pub triangle: u32,
}

/// A uniform 2D grid over the triangles' xy bounds; each cell lists the triangles whose xy
/// bounding box overlaps it, in ascending order (compressed rows, built in two counting passes
/// so the layout depends on the mesh alone).
pub struct SurfaceLocator {
    origin: Vec2,
    inv_cell: Vec2,
    dims: (usize, usize),
    extent: (Vec2, Vec2),
    cell_start: Vec<u32>,
    /// Indices into `corners`, not into the mesh: kept triangles only.
    cell_triangles: Vec<u32>,
    corners: Vec<[Vec3; 3]>,
    /// The mesh's index of each kept triangle.
    triangle_ids: Vec<u32>,
}

/// Barycentric slack, so that a line through a shared edge or vertex hits one of the
/// triangles around it even after rounding.
const SLACK: f64 = 1e-9;

impl SurfaceLocator {
    /// Triangles with no xy area (vertical walls) or non-finite corners are left out: a
    /// vertical line cannot meet them at a single point.
    pub fn new(mesh: &TriMesh) -> SurfaceLocator {
        SurfaceLocator::within(mesh, Vec2::MIN, Vec2::MAX)
    }

    /// A locator for the part of the mesh over the rectangle `region_lo`..`region_hi`: a
    /// terrain that reaches the horizon need not be indexed where nothing will be placed.
    pub fn within(mesh: &TriMesh, region_lo: Vec2, region_hi: Vec2) -> SurfaceLocator {
        let mut corners = Vec::with_capacity(mesh.triangles.len());
        let mut ids = Vec::with_capacity(mesh.triangles.len());
        let (mut lo, mut hi) = (Vec2::MAX, Vec2::MIN);
        for (t, tri) in mesh.triangles.iter().enumerate() {
            let c = tri.map(|i| mesh.positions[i as usize]);
            if !c.iter().all(|p| p.is_finite()) || xy_area2(&c) == 0.0 {
                continue;
            }
            let (t_lo, t_hi) =
                c.iter().fold((Vec2::MAX, Vec2::MIN), |(l, h), p| (l.min(p.truncate()), h.max(p.truncate())));
            if t_hi.x < region_lo.x || t_hi.y < region_lo.y || t_lo.x > region_hi.x || t_lo.y > region_hi.y {
                continue;
            }
            for p in &c {
                lo = lo.min(p.truncate());
                hi = hi.max(p.truncate());
            }
            corners.push(c);
            ids.push(t as u32);
        }
        if corners.is_empty() {
            return SurfaceLocator {
                origin: Vec2::ZERO,
                inv_cell: Vec2::ZERO,
                dims: (0, 0),
                extent: (Vec2::ONE, Vec2::ZERO),
                cell_start: vec![0],
                cell_triangles: Vec::new(),
                corners: Vec::new(),
                triangle_ids: Vec::new(),
            };
        }

        // About one cell per triangle: on a regular terrain grid each query then tests a
        // handful of triangles, and each triangle lands in a few cells.
        let size = (hi - lo).max(Vec2::splat(f32::MIN_POSITIVE));
        let cell = ((size.x as f64 * size.y as f64) / corners.len() as f64).sqrt().max(1e-30);
        let dims = |extent: f32| ((extent as f64 / cell).ceil() as usize).clamp(1, 1 << 14);
        let (nx, ny) = (dims(size.x), dims(size.y));
        let inv_cell = Vec2::new(nx as f32 / size.x, ny as f32 / size.y);

        let mut locator = SurfaceLocator {
            origin: lo,
            inv_cell,
            dims: (nx, ny),
            extent: (lo, hi),
            cell_start: vec![0; nx * ny + 1],
            cell_triangles: Vec::new(),
            corners: Vec::new(),
            triangle_ids: Vec::new(),
        };
        let ranges: Vec<_> = corners.iter().map(|c| locator.cell_range(c)).collect();
        for &((x0, y0), (x1, y1)) in &ranges {
            for y in y0..=y1 {
                for x in x0..=x1 {
                    locator.cell_start[y * nx + x + 1] += 1;
                }
            }
        }
        for i in 0..nx * ny {
            locator.cell_start[i + 1] += locator.cell_start[i];
        }
        let mut fill = locator.cell_start.clone();
        locator.cell_triangles = vec![0; locator.cell_start[nx * ny] as usize];
        for (k, &((x0, y0), (x1, y1))) in ranges.iter().enumerate() {
            for y in y0..=y1 {
                for x in x0..=x1 {
                    let slot = &mut fill[y * nx + x];
                    locator.cell_triangles[*slot as usize] = k as u32;
                    *slot += 1;
                }
            }
        }
        locator.corners = corners;
        locator.triangle_ids = ids;
        locator
    }

    /// The highest point where the vertical line through `xy` meets the mesh, or `None` where
    /// it misses (outside the mesh's xy bounds or over a hole). Among equally high hits (a
    /// line through a shared edge), the lowest triangle index wins.
    pub fn locate(&self, xy: Vec2) -> Option<SurfaceHit> {
        let (lo, hi) = self.extent;
        if !(xy.x >= lo.x && xy.x <= hi.x && xy.y >= lo.y && xy.y <= hi.y) {
            return None;
        }
        let (x, y) = self.cell_of(xy);
        let cell = y * self.dims.0 + x;
        let range = self.cell_start[cell] as usize..self.cell_start[cell + 1] as usize;
        let p = xy.as_dvec2();
        let mut best: Option<(f64, usize)> = None;
        for &k in &self.cell_triangles[range] {
            let k = k as usize;
            let [a, b, c] = self.corners[k].map(|v| v.as_dvec3());
            let area = cross(b.truncate() - a.truncate(), c.truncate() - a.truncate());
            let wa = cross(b.truncate() - p, c.truncate() - p) / area;
            let wb = cross(c.truncate() - p, a.truncate() - p) / area;
            let wc = 1.0 - wa - wb;
            if wa < -SLACK || wb < -SLACK || wc < -SLACK {
                continue;
            }
            let z = wa * a.z + wb * b.z + wc * c.z;
            if best.is_none_or(|(bz, _)| z > bz) {
                best = Some((z, k));
            }
        }
        let (z, k) = best?;
        let [a, b, c] = self.corners[k].map(|v| v.as_dvec3());
        let mut normal: DVec3 = (b - a).cross(c - a).normalize();
        if normal.z < 0.0 {
            normal = -normal;
        }
        Some(SurfaceHit {
            position: Vec3::new(xy.x, xy.y, z as f32),
            normal: normal.as_vec3(),
            triangle: self.triangle_ids[k],
        })
    }

    fn cell_of(&self, p: Vec2) -> (usize, usize) {
        let c = (p - self.origin) * self.inv_cell;
        let x = (c.x.max(0.0) as usize).min(self.dims.0 - 1);
        let y = (c.y.max(0.0) as usize).min(self.dims.1 - 1);
        (x, y)
    }

    /// The cells a triangle's xy bounding box covers, by the same mapping `locate` uses, so a
    /// point inside the triangle always finds it in its own cell.
    fn cell_range(&self, c: &[Vec3; 3]) -> ((usize, usize), (usize, usize)) {
        let lo = c[0].truncate().min(c[1].truncate()).min(c[2].truncate());
        let hi = c[0].truncate().max(c[1].truncate()).max(c[2].truncate());
        (self.cell_of(lo), self.cell_of(hi))
    }
}

fn cross(a: DVec2, b: DVec2) -> f64 {
    a.x * b.y - a.y * b.x
}

fn xy_area2(c: &[Vec3; 3]) -> f64 {
    let [a, b, c] = c.map(|v| v.truncate().as_dvec2());
    cross(b - a, c - a)
}
