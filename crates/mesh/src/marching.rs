//! Block-sparse marching cubes over any lattice of sample points (a cartesian grid, or the
//! camera's spherical grid). Each cube is split into six Kuhn tetrahedra along its main
//! diagonal: the split is the same in every cube, so neighbouring cubes agree on every shared
//! face and the surface is watertight and manifold without the ambiguity tables of classic
//! marching cubes.
//!
//! Vertices are keyed by the lattice edge they lie on (lower node, direction), so blocks
//! meshed apart weld exactly: both sides compute the same point from the same two samples.

use std::collections::HashMap;

use glam::Vec3;
use rayon::prelude::*;

use crate::TriMesh;

/// Sample points on a 3D lattice of `dims` nodes per axis.
pub trait Lattice: Sync {
    fn dims(&self) -> [u32; 3];
    fn position(&self, node: [u32; 3]) -> Vec3;
    /// The larger lattice this one is a window of, for edge keys: its dims and this
    /// lattice's offset in it. Windows of one lattice then weld where they touch.
    fn key_space(&self) -> ([u32; 3], [u32; 3]) {
        (self.dims(), [0; 3])
    }
}

/// A cartesian grid: node n sits at `origin + n * cell`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UniformGrid {
    pub origin: Vec3,
    pub cell: f32,
    pub dims: [u32; 3],
}

impl UniformGrid {
    /// The eight corners of cell `c`, in world space.
    pub fn cell_corners(&self, c: [u32; 3]) -> [Vec3; 8] {
        std::array::from_fn(|k| {
            self.position([c[0] + (k as u32 & 1), c[1] + ((k as u32 >> 1) & 1), c[2] + (k as u32 >> 2)])
        })
    }

    /// The blocks of `size` cells per side whose centre passes `keep(centre, side in metres)`,
    /// in x-fastest order.
    pub fn blocks_where(&self, size: u32, keep: impl Fn(Vec3, f32) -> bool) -> Vec<[u32; 3]> {
        let nb = self.dims.map(|d| d.saturating_sub(1).div_ceil(size));
        let side = self.cell * size as f32;
        let mut blocks = Vec::new();
        for z in 0..nb[2] {
            for y in 0..nb[1] {
                for x in 0..nb[0] {
                    let centre = self.origin + (Vec3::new(x as f32, y as f32, z as f32) + 0.5) * side;
                    if keep(centre, side) {
                        blocks.push([x, y, z]);
                    }
                }
            }
        }
        blocks
    }
}

impl Lattice for UniformGrid {
    fn dims(&self) -> [u32; 3] {
        self.dims
    }
    fn position(&self, n: [u32; 3]) -> Vec3 {
        self.origin + Vec3::new(n[0] as f32, n[1] as f32, n[2] as f32) * self.cell
    }
}

/// The output of a mesher: the mesh and, per vertex, the lattice edge it lies on.
#[derive(Clone, Debug, Default)]
pub struct Meshed {
    pub mesh: TriMesh,
    /// `node_index * 8 + direction mask` of each vertex's edge (see [`edge_nodes`]).
    pub edge_keys: Vec<u64>,
    /// Field evaluations spent.
    pub evaluations: u64,
    /// Blocks evaluated densely (not pruned by the distance bound).
    pub dense_blocks: usize,
}

/// What one block found: its part of the mesh and which of its faces the surface crosses
/// (bits: -x, +x, -y, +y, -z, +z), so a caller can follow the surface into unmeshed blocks.
pub struct BlockResult {
    keys: Vec<u64>,
    positions: Vec<Vec3>,
    triangles: Vec<[u32; 3]>,
    pub crossed_faces: u8,
    evaluations: u64,
    dense: bool,
}

const KUHN: [[usize; 4]; 6] = [[0, 1, 3, 7], [0, 1, 5, 7], [0, 2, 3, 7], [0, 2, 6, 7], [0, 4, 5, 7], [0, 4, 6, 7]];

fn corner(c: usize) -> [u32; 3] {
    [(c & 1) as u32, ((c >> 1) & 1) as u32, ((c >> 2) & 1) as u32]
}

/// Linear index of a node in a lattice of `dims`.
pub fn node_index(dims: [u32; 3], n: [u32; 3]) -> u64 {
    u64::from(n[0]) + u64::from(dims[0]) * (u64::from(n[1]) + u64::from(dims[1]) * u64::from(n[2]))
}

/// The two nodes of the edge an edge key names.
pub fn edge_nodes(dims: [u32; 3], key: u64) -> ([u32; 3], [u32; 3]) {
    let (idx, dir) = (key / 8, (key % 8) as usize);
    let x = (idx % u64::from(dims[0])) as u32;
    let y = ((idx / u64::from(dims[0])) % u64::from(dims[1])) as u32;
    let z = (idx / (u64::from(dims[0]) * u64::from(dims[1]))) as u32;
    let d = corner(dir);
    ([x, y, z], [x + d[0], y + d[1], z + d[2]])
}

/// Sign of the lattice's orientation (whether index space and world space agree in
/// handedness), from finite differences at its centre.
fn orientation<L: Lattice>(lattice: &L) -> bool {
    let d = lattice.dims();
    let c = [d[0] / 2, d[1] / 2, d[2] / 2].map(|v| v.max(1) - 1);
    let p = lattice.position(c);
    let ex = lattice.position([c[0] + 1, c[1], c[2]]) - p;
    let ey = lattice.position([c[0], c[1] + 1, c[2]]) - p;
    let ez = lattice.position([c[0], c[1], c[2] + 1]) - p;
    ex.cross(ey).dot(ez) >= 0.0
}

/// Meshes one block of `size` cells per axis at block coordinates `block`, skipping cells
/// that `keep_cell` rejects. A block whose centre lies farther from the surface than any of
/// its points is skipped after one evaluation (the field must not overestimate distance).
pub fn mesh_block<L: Lattice, F: Fn(Vec3) -> f32 + Sync, K: Fn([u32; 3]) -> bool + Sync>(
    lattice: &L,
    size: u32,
    block: [u32; 3],
    field: &F,
    keep_cell: &K,
    thin_features: bool,
) -> BlockResult {
    let dims = lattice.dims();
    let (key_dims, key_off) = lattice.key_space();
    let lo = [0, 1, 2].map(|a| block[a] * size);
    let hi = [0, 1, 2].map(|a| ((block[a] + 1) * size).min(dims[a] - 1));
    let mut out = BlockResult {
        keys: Vec::new(),
        positions: Vec::new(),
        triangles: Vec::new(),
        crossed_faces: 0,
        evaluations: 1,
        dense: false,
    };
    if (0..3).any(|a| lo[a] >= hi[a]) {
        return out;
    }
    let mid = [0, 1, 2].map(|a| (lo[a] + hi[a]) / 2);
    let centre = lattice.position(mid);
    let mut radius = 0.0f32;
    for sx in [lo[0], mid[0], hi[0]] {
        for sy in [lo[1], mid[1], hi[1]] {
            for sz in [lo[2], mid[2], hi[2]] {
                radius = radius.max((lattice.position([sx, sy, sz]) - centre).length());
            }
        }
    }
    // Curved blocks bulge between their samples; the margin covers it.
    if field(centre).abs() > radius * 1.1 + 1e-6 {
        return out;
    }
    out.dense = true;
    let n = [0, 1, 2].map(|a| (hi[a] - lo[a] + 1) as usize);
    let at = |x: usize, y: usize, z: usize| x + n[0] * (y + n[1] * z);
    let mut pos = Vec::with_capacity(n[0] * n[1] * n[2]);
    for z in 0..n[2] {
        for y in 0..n[1] {
            for x in 0..n[0] {
                pos.push(lattice.position([lo[0] + x as u32, lo[1] + y as u32, lo[2] + z as u32]));
            }
        }
    }
    let mut val: Vec<f32> = pos.iter().map(|&p| field(p)).collect();
    out.evaluations += val.len() as u64;
    if thin_features {
        let original = val.clone();
        for z in 0..n[2] {
            for y in 0..n[1] {
                for x in 0..n[0] {
                    let i = at(x, y, z);
                    if original[i] <= 0.0 {
                        continue;
                    }
                    let node = [lo[0] + x as u32, lo[1] + y as u32, lo[2] + z as u32];
                    let (depth, evaluations) = thin_feature_depth(lattice, node, pos[i], original[i], field);
                    out.evaluations += evaluations;
                    if let Some(d) = depth {
                        val[i] = -d;
                    }
                }
            }
        }
    }
    // Faces the surface crosses: a sign change among the face's samples.
    for axis in 0..3 {
        for (side, fixed) in [(0usize, 0usize), (1, n[axis] - 1)] {
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            let (mut neg, mut pos_) = (false, false);
            for a in 0..n[u] {
                for b in 0..n[v] {
                    let mut c = [0usize; 3];
                    c[axis] = fixed;
                    c[u] = a;
                    c[v] = b;
                    if val[at(c[0], c[1], c[2])] < 0.0 {
                        neg = true;
                    } else {
                        pos_ = true;
                    }
                }
            }
            if neg && pos_ {
                out.crossed_faces |= 1 << (2 * axis + side);
            }
        }
    }
    let flip = !orientation(lattice);
    let mut local: HashMap<u64, u32> = HashMap::new();
    for z in 0..n[2] - 1 {
        for y in 0..n[1] - 1 {
            for x in 0..n[0] - 1 {
                let cell = [lo[0] + x as u32, lo[1] + y as u32, lo[2] + z as u32];
                let ids: [usize; 8] = std::array::from_fn(|c| {
                    let o = corner(c);
                    at(x + o[0] as usize, y + o[1] as usize, z + o[2] as usize)
                });
                let inside: [bool; 8] = std::array::from_fn(|c| val[ids[c]] < 0.0);
                if inside.iter().all(|&b| b) || inside.iter().all(|&b| !b) {
                    continue;
                }
                if !keep_cell(cell) {
                    continue;
                }
                for tet in KUHN {
                    let ins = tet.map(|c| inside[c]);
                    let count = ins.iter().filter(|&&b| b).count();
                    if count == 0 || count == 4 {
                        continue;
                    }
                    let mut vert = |a: usize, b: usize| -> u32 {
                        // Tet corners along a Kuhn path are nested bit masks: a < b means a ⊂ b.
                        let (lo_c, hi_c) = if a < b { (a, b) } else { (b, a) };
                        let o = corner(lo_c);
                        let node = [0, 1, 2].map(|a| cell[a] + o[a] + key_off[a]);
                        let key = node_index(key_dims, node) * 8 + (hi_c & !lo_c) as u64;
                        let (va, vb) = (val[ids[lo_c]], val[ids[hi_c]]);
                        let t = va / (va - vb);
                        *local.entry(key).or_insert_with(|| {
                            let (pa, pb) = (pos[ids[lo_c]], pos[ids[hi_c]]);
                            out.keys.push(key);
                            out.positions.push(pa + (pb - pa) * t);
                            (out.positions.len() - 1) as u32
                        })
                    };
                    // Orientation from the tet's corners (never degenerate), not from the
                    // interpolated points: a sliver triangle must still agree with its
                    // neighbours. Central projection from the lone corner, and the midpoint
                    // parallelogram of the quad, keep the sign of the true triangle.
                    let mut i_in = [0usize; 4];
                    let mut i_out = [0usize; 4];
                    let (mut n_in, mut n_out) = (0, 0);
                    for (k, &is_in) in ins.iter().enumerate() {
                        if is_in {
                            i_in[n_in] = k;
                            n_in += 1;
                        } else {
                            i_out[n_out] = k;
                            n_out += 1;
                        }
                    }
                    let cpos = |k: usize| Vec3::from(corner(tet[k]).map(|v| v as f32));
                    let outward = |pts: [Vec3; 3], from: Vec3, to: Vec3| {
                        let nrm = (pts[1] - pts[0]).cross(pts[2] - pts[0]);
                        (nrm.dot(to - from) >= 0.0) != flip
                    };
                    if count == 1 || count == 3 {
                        let (lone, others) = if count == 1 { (i_in[0], i_out) } else { (i_out[0], i_in) };
                        let tri = [0, 1, 2].map(|m| vert(tet[lone], tet[others[m]]));
                        let o = [0, 1, 2].map(|m| cpos(others[m]));
                        let centroid = (o[0] + o[1] + o[2]) / 3.0;
                        let (from, to) = if count == 1 { (cpos(lone), centroid) } else { (centroid, cpos(lone)) };
                        let t = tri;
                        out.triangles.push(if outward(o, from, to) { t } else { [t[0], t[2], t[1]] });
                    } else {
                        let (a, b, c, d) = (i_in[0], i_in[1], i_out[0], i_out[1]);
                        let ac = vert(tet[a], tet[c]);
                        let ad = vert(tet[a], tet[d]);
                        let bd = vert(tet[b], tet[d]);
                        let bc = vert(tet[b], tet[c]);
                        let mid = |x: usize, y: usize| (cpos(x) + cpos(y)) * 0.5;
                        let from = mid(a, b);
                        let to = mid(c, d);
                        if outward([mid(a, c), mid(a, d), mid(b, d)], from, to) {
                            out.triangles.push([ac, ad, bd]);
                            out.triangles.push([ac, bd, bc]);
                        } else {
                            out.triangles.push([ac, bd, ad]);
                            out.triangles.push([ac, bc, bd]);
                        }
                    }
                }
            }
        }
    }
    out
}

/// A sheet or spike thinner than a cell can pass between two lattice nodes that both lie
/// outside the solid, where marching cubes never sees it. Along each of the node's six edges
/// whose ends' distance bounds leave room for surface between them, the field is marched
/// from the edge's lower-indexed end; where it dips below zero, the end nearer the dip is
/// pushed a quarter edge into the solid, so the feature is kept as a blob about a cell
/// thick. The rule reads only the node, its edges and the field, so every block that holds
/// the node agrees and the mesh stays watertight. Returns that depth, if any, and the
/// evaluations spent.
fn thin_feature_depth<L: Lattice, F: Fn(Vec3) -> f32>(
    lattice: &L,
    node: [u32; 3],
    p: Vec3,
    v: f32,
    field: &F,
) -> (Option<f32>, u64) {
    let dims = lattice.dims();
    let (mut depth, mut evaluations) = (None::<f32>, 0u64);
    for axis in 0..3 {
        for up in [false, true] {
            if (!up && node[axis] == 0) || (up && node[axis] + 1 >= dims[axis]) {
                continue;
            }
            let mut other = node;
            other[axis] = if up { other[axis] + 1 } else { other[axis] - 1 };
            let q = lattice.position(other);
            let len = (q - p).length();
            if v >= len {
                continue;
            }
            let vq = field(q);
            evaluations += 1;
            if vq <= 0.0 || v + vq >= len {
                continue;
            }
            // Both nodes of the edge run this same march, from the lower-indexed end.
            let (a, b, mut t) = if up { (p, q, v) } else { (q, p, vq) };
            let dir = (b - a) / len;
            let mut dip = None;
            while t < len {
                let d = field(a + dir * t);
                evaluations += 1;
                if d < 0.0 {
                    dip = Some(t);
                    break;
                }
                t += d.max(len / 16.0);
            }
            let Some(t) = dip else { continue };
            // The lower end takes a dip at the very middle.
            let nearer = if up { t <= 0.5 * len } else { t > 0.5 * len };
            if nearer {
                depth = Some(depth.map_or(0.25 * len, |d| d.max(0.25 * len)));
            }
        }
    }
    (depth, evaluations)
}

/// Meshes the listed blocks in parallel and welds them in the listed order: the result does
/// not depend on the thread count.
pub fn mesh_blocks<L: Lattice, F: Fn(Vec3) -> f32 + Sync, K: Fn([u32; 3]) -> bool + Sync>(
    lattice: &L,
    size: u32,
    blocks: &[[u32; 3]],
    field: &F,
    keep_cell: &K,
) -> (Meshed, Vec<u8>) {
    let results: Vec<BlockResult> =
        blocks.par_iter().map(|&b| mesh_block(lattice, size, b, field, keep_cell, false)).collect();
    let crossed = results.iter().map(|r| r.crossed_faces).collect();
    let mut out = Meshed::default();
    merge(&mut out, results);
    (out, crossed)
}

/// Appends block results to a mesh, welding vertices by edge key, in the given order.
pub fn merge(out: &mut Meshed, results: Vec<BlockResult>) {
    let mut global: HashMap<u64, u32> = out.edge_keys.iter().enumerate().map(|(i, &k)| (k, i as u32)).collect();
    for r in results {
        out.evaluations += r.evaluations;
        out.dense_blocks += usize::from(r.dense);
        let remap: Vec<u32> = r
            .keys
            .iter()
            .zip(&r.positions)
            .map(|(&k, &p)| {
                *global.entry(k).or_insert_with(|| {
                    out.edge_keys.push(k);
                    out.mesh.positions.push(p);
                    (out.mesh.positions.len() - 1) as u32
                })
            })
            .collect();
        out.mesh.triangles.extend(r.triangles.iter().map(|t| t.map(|i| remap[i as usize])));
    }
}

/// Uniform marching cubes over a whole grid, the reference mesher. Blocks of `block` cells
/// far from the surface cost one evaluation each.
pub fn uniform_marching_cubes<F: Fn(Vec3) -> f32 + Sync>(grid: &UniformGrid, block: u32, field: &F) -> Meshed {
    mesh_blocks(grid, block, &grid.blocks_where(block, |_, _| true), field, &|_| true).0
}
