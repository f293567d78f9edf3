//! Plain triangle meshes: the data every geometry generator returns and `strata-usd` writes.
//! Nothing here knows about USD or Python.

pub mod marching;
pub mod raycast;
pub mod refine;
pub mod skin;
pub mod spherical;

pub use marching::{Lattice, Meshed, UniformGrid, uniform_marching_cubes};
pub use spherical::{SphericalSettings, View, spherical_marching_cubes};

use glam::{Vec2, Vec3};

/// A triangle mesh with optional per-vertex data. Every per-vertex array is either empty or
/// exactly as long as `positions`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriMesh {
    pub positions: Vec<Vec3>,
    pub triangles: Vec<[u32; 3]>,
    /// Per-vertex unit normals; empty when the consumer should compute them.
    pub normals: Vec<Vec3>,
    /// Per-vertex linear RGB in 0..1.
    pub colors: Vec<Vec3>,
    /// Per-vertex texture coordinates (`primvars:st`), in metres of surface where a generator
    /// says so (bark, stems), so that materials tile at a world scale.
    pub uvs: Vec<Vec2>,
    /// Named per-vertex float attributes (masks, altitude, ...), in authoring order.
    pub attributes: Vec<(String, Vec<f32>)>,
}

impl TriMesh {
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// Area-weighted per-vertex normals from the triangles (counter-clockwise is the front).
    pub fn compute_normals(&mut self) {
        let mut normals = vec![Vec3::ZERO; self.positions.len()];
        for &[a, b, c] in &self.triangles {
            let (pa, pb, pc) = (self.positions[a as usize], self.positions[b as usize], self.positions[c as usize]);
            let n = (pb - pa).cross(pc - pa);
            for i in [a, b, c] {
                normals[i as usize] += n;
            }
        }
        self.normals = normals.into_iter().map(|n| n.try_normalize().unwrap_or(Vec3::Z)).collect();
    }

    /// Axis-aligned bounds, or `None` for an empty mesh.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let first = *self.positions.first()?;
        Some(self.positions.iter().fold((first, first), |(lo, hi), &p| (lo.min(p), hi.max(p))))
    }

    /// Checks the invariants every writer relies on; returns what is wrong.
    pub fn check(&self) -> Result<(), String> {
        let n = self.positions.len();
        if let Some(t) = self.triangles.iter().find(|t| t.iter().any(|&i| i as usize >= n)) {
            return Err(format!("triangle {t:?} indexes past {n} vertices"));
        }
        if self.positions.iter().any(|p| !p.is_finite()) {
            return Err("a vertex position is not finite".into());
        }
        if self.normals.iter().any(|p| !p.is_finite()) || self.uvs.iter().any(|p| !p.is_finite()) {
            return Err("a normal or texture coordinate is not finite".into());
        }
        for (what, len) in [("normals", self.normals.len()), ("colors", self.colors.len()), ("uvs", self.uvs.len())] {
            if len != 0 && len != n {
                return Err(format!("{what} has {len} entries for {n} vertices"));
            }
        }
        if let Some((name, values)) = self.attributes.iter().find(|(_, v)| v.len() != n) {
            return Err(format!("attribute {name} has {} entries for {n} vertices", values.len()));
        }
        Ok(())
    }

    /// Number of edges used by exactly one triangle (zero for a closed surface).
    pub fn open_edge_count(&self) -> usize {
        use std::collections::HashMap;
        let mut uses: HashMap<(u32, u32), u32> = HashMap::new();
        for &[a, b, c] in &self.triangles {
            for (u, v) in [(a, b), (b, c), (c, a)] {
                *uses.entry((u.min(v), u.max(v))).or_default() += 1;
            }
        }
        uses.values().filter(|&&k| k == 1).count()
    }

    /// Edges used by exactly one triangle, as (lower, higher) vertex pairs, sorted. Found by
    /// sorting every edge's key, which stays fast on meshes of millions of triangles.
    pub fn open_edges(&self) -> Vec<(u32, u32)> {
        use rayon::prelude::*;
        let key = |a: u32, b: u32| (u64::from(a.min(b)) << 32) | u64::from(a.max(b));
        let mut keys: Vec<u64> =
            self.triangles.par_iter().flat_map_iter(|&[a, b, c]| [key(a, b), key(b, c), key(c, a)]).collect();
        keys.par_sort_unstable();
        keys.chunk_by(|x, y| x == y)
            .filter(|run| run.len() == 1)
            .map(|run| ((run[0] >> 32) as u32, run[0] as u32))
            .collect()
    }

    /// Checks that the mesh is an oriented 2-manifold (with boundary): every edge has at most
    /// two triangles, used once in each direction, and the triangles around each vertex form
    /// one fan. Returns what is wrong.
    pub fn check_manifold(&self) -> Result<(), String> {
        self.check_manifold_with(false)
    }

    /// [`TriMesh::check_manifold`], optionally accepting vertices where several open fans
    /// meet: pinches on the border of a meshed domain, which the surface crosses there.
    pub fn check_manifold_with(&self, boundary_pinches_allowed: bool) -> Result<(), String> {
        use std::collections::HashMap;
        let mut directed: HashMap<(u32, u32), u32> = HashMap::new();
        for &[a, b, c] in &self.triangles {
            if a == b || b == c || a == c {
                return Err(format!("degenerate triangle {a} {b} {c}"));
            }
            for e in [(a, b), (b, c), (c, a)] {
                let n = directed.entry(e).or_default();
                *n += 1;
                if *n > 1 {
                    return Err(format!("directed edge {e:?} used twice (non-manifold or flipped)"));
                }
            }
        }
        // Vertex fans: the link of each vertex (opposite edges) must be one path or cycle.
        let mut link: HashMap<u32, Vec<(u32, u32)>> = HashMap::new();
        for &[a, b, c] in &self.triangles {
            link.entry(a).or_default().push((b, c));
            link.entry(b).or_default().push((c, a));
            link.entry(c).or_default().push((a, b));
        }
        for (v, edges) in link {
            let next: HashMap<u32, u32> = edges.iter().copied().collect();
            if next.len() != edges.len() {
                return Err(format!("vertex {v} has a pinched fan"));
            }
            let targets: std::collections::HashSet<u32> = edges.iter().map(|e| e.1).collect();
            // Start at a fan end if there is one, walk, and see that the walk covers all.
            let start = edges.iter().map(|e| e.0).find(|s| !targets.contains(s)).unwrap_or(edges[0].0);
            let (mut cur, mut steps) = (start, 0);
            while let Some(&n) = next.get(&cur) {
                steps += 1;
                cur = n;
                if cur == start || steps > edges.len() {
                    break;
                }
            }
            if steps != edges.len() {
                // Several open fans meeting at one vertex can only happen where the meshed
                // domain ends (a ragged boundary pinching the surface); elsewhere it is a fault.
                let open_fan = edges.iter().any(|e| !targets.contains(&e.0));
                if !(open_fan && boundary_pinches_allowed) {
                    return Err(format!(
                        "vertex {v} has {} fans",
                        if steps < edges.len() { "several" } else { "broken" }
                    ));
                }
            }
        }
        Ok(())
    }
}

/// A regular grid of `nx` by `ny` cells over `[x0, x0 + width] x [y0, y0 + depth]`, each cell
/// split into two triangles, with heights from `height(x, y)`. Rows are y-major so the
/// vertex order is fixed by the arguments alone.
/// Texture coordinates in metres by box projection: each vertex takes the two coordinates
/// across its normal's dominant axis (x and y where there are no normals). Seams where the
/// axis changes are the price of needing no unwrap.
pub fn box_uvs(positions: &[Vec3], normals: &[Vec3]) -> Vec<Vec2> {
    positions
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let n = normals.get(i).copied().unwrap_or(Vec3::Z).abs();
            if n.z >= n.x && n.z >= n.y {
                Vec2::new(p.x, p.y)
            } else if n.x >= n.y {
                Vec2::new(p.y, p.z)
            } else {
                Vec2::new(p.x, p.z)
            }
        })
        .collect()
}

pub fn height_grid(
    origin: (f32, f32),
    size: (f32, f32),
    cells: (u32, u32),
    height: impl Fn(f32, f32) -> f32,
) -> TriMesh {
    let (nx, ny) = cells;
    let heights: Vec<f32> = (0..=ny)
        .flat_map(|j| (0..=nx).map(move |i| (i, j)))
        .map(|(i, j)| {
            let (x, y) = grid_point(origin, size, cells, i, j);
            height(x, y)
        })
        .collect();
    grid_from_heights(origin, size, cells, &heights)
}

/// The xy position of grid vertex (i, j), computed the one way every caller must use.
pub fn grid_point(origin: (f32, f32), size: (f32, f32), cells: (u32, u32), i: u32, j: u32) -> (f32, f32) {
    (origin.0 + i as f32 * (size.0 / cells.0 as f32), origin.1 + j as f32 * (size.1 / cells.1 as f32))
}

/// The grid mesh of [`height_grid`] from precomputed heights, row by row (y-major), so that
/// callers may compute the heights in parallel.
pub fn grid_from_heights(origin: (f32, f32), size: (f32, f32), cells: (u32, u32), heights: &[f32]) -> TriMesh {
    let (nx, ny) = cells;
    assert_eq!(heights.len(), ((nx + 1) * (ny + 1)) as usize, "one height per grid vertex");
    let positions = heights
        .iter()
        .enumerate()
        .map(|(k, &z)| {
            let (x, y) = grid_point(origin, size, cells, k as u32 % (nx + 1), k as u32 / (nx + 1));
            Vec3::new(x, y, z)
        })
        .collect();
    let row = nx + 1;
    let mut triangles = Vec::with_capacity((2 * nx * ny) as usize);
    for j in 0..ny {
        for i in 0..nx {
            let v00 = j * row + i;
            let (v10, v01, v11) = (v00 + 1, v00 + row, v00 + row + 1);
            triangles.push([v00, v10, v11]);
            triangles.push([v00, v11, v01]);
        }
    }
    TriMesh { positions, triangles, ..TriMesh::default() }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_counts_and_boundary() {
        let m = height_grid((0.0, 0.0), (4.0, 2.0), (4, 2), |x, y| x + y);
        assert_eq!(m.positions.len(), 15);
        assert_eq!(m.triangle_count(), 16);
        assert_eq!(m.open_edge_count(), 12);
        assert!(m.check().is_ok());
        assert_eq!(m.bounds(), Some((Vec3::ZERO, Vec3::new(4.0, 2.0, 6.0))));
    }

    #[test]
    fn flat_grid_faces_up() {
        let mut m = height_grid((0.0, 0.0), (1.0, 1.0), (3, 3), |_, _| 0.0);
        m.compute_normals();
        assert!(m.normals.iter().all(|n| (*n - Vec3::Z).length() < 1e-6));
    }

    #[test]
    fn check_catches_bad_index() {
        let m = TriMesh { positions: vec![Vec3::ZERO; 2], triangles: vec![[0, 1, 2]], ..TriMesh::default() };
        assert!(m.check().is_err());
    }
}
