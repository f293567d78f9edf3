//! The one skeleton grower shared by trees, bushes, twigs and litter: recursive paths
//! (momentum + a random unit vector + a pull, branching at chosen nodes), then space
//! colonisation toward attractor points, then pipe-model radii and chains for skinning.

use glam::Vec3;
use rand::RngExt;
use strata_core::Rng;
use strata_mesh::TriMesh;

use crate::geom;

/// Parent index of a root node.
pub const NONE: u32 = u32::MAX;

const GOLDEN_ANGLE: f32 = 2.399_963;

/// A branch to grow: parent node, direction, length.
type Sprout = (u32, Vec3, f32);

#[derive(Clone, Debug)]
pub struct Node {
    pub pos: Vec3,
    pub parent: u32,
    pub radius: f32,
}

/// A directed tree graph; a node's parent always has a smaller index.
#[derive(Clone, Debug, Default)]
pub struct Skeleton {
    pub nodes: Vec<Node>,
}

/// How a path grows and where it branches; the first path (level 0) is the trunk.
#[derive(Clone, Copy, Debug)]
pub struct Growth {
    /// Segment length of the trunk (m); branches use finer steps.
    pub step: f32,
    pub trunk_warp: f32,
    pub trunk_pull: Vec3,
    pub branch_warp: f32,
    /// Constant bias of branch steps (phototropism up, gravity down).
    pub pull: Vec3,
    /// Pull of branch steps away from the z axis.
    pub outward: f32,
    /// Fraction of a path before its first branch.
    pub start: f32,
    /// Chance that a node past `start` branches.
    pub density: f32,
    /// Branches per branching node.
    pub whorl: u32,
    /// Angle of a branch from its parent (radians).
    pub angle: f32,
    /// Branch length as a fraction of its parent's.
    pub child_length: f32,
    /// Shortening of branches toward the parent's tip (1: a cone).
    pub outgrowth: f32,
    /// Recursion depth below the trunk.
    pub levels: u32,
    /// Branches stop growing above this height (the crown top) or below this one (the ground).
    pub ceiling: f32,
    pub floor: f32,
    /// No path grows once the skeleton has this many nodes (a bound on any parameters).
    pub max_nodes: usize,
}

pub fn random_unit(rng: &mut Rng) -> Vec3 {
    let z = 2.0 * rng.random::<f32>() - 1.0;
    let phi = std::f32::consts::TAU * rng.random::<f32>();
    let r = (1.0 - z * z).max(0.0).sqrt();
    Vec3::new(r * libm::cosf(phi), r * libm::sinf(phi), z)
}

/// An index in `0..n`, drawn through u32 so that it is the same on 32- and 64-bit targets.
pub fn pick(rng: &mut Rng, n: usize) -> usize {
    rng.random_range(0..n.max(1) as u32) as usize
}

/// Two unit vectors perpendicular to `dir` (and each other), stable for vertical `dir`.
pub fn perpendiculars(dir: Vec3) -> (Vec3, Vec3) {
    let u = Vec3::Z.cross(dir).try_normalize().unwrap_or(Vec3::X);
    (u, dir.cross(u).normalize())
}

/// `dir` turned by `angle` toward the side at `azimuth` around it.
pub fn turned(dir: Vec3, angle: f32, azimuth: f32) -> Vec3 {
    let (u, v) = perpendiculars(dir);
    let side = u * libm::cosf(azimuth) + v * libm::sinf(azimuth);
    (dir * libm::cosf(angle) + side * libm::sinf(angle)).normalize()
}

impl Skeleton {
    pub fn push(&mut self, pos: Vec3, parent: u32) -> u32 {
        self.nodes.push(Node { pos, parent, radius: 0.0 });
        (self.nodes.len() - 1) as u32
    }

    /// Direction of the segment ending at node `i` (up for a root).
    pub fn direction(&self, i: u32) -> Vec3 {
        let node = &self.nodes[i as usize];
        if node.parent == NONE {
            return Vec3::Z;
        }
        (node.pos - self.nodes[node.parent as usize].pos).try_normalize().unwrap_or(Vec3::Z)
    }

    /// Grows a trunk of `length` from `base` toward `dir`, with its branches.
    /// Grows trunks (base, direction, length) and their branches, one level at a time
    /// over all trunks, so that a node budget cut falls evenly on the finest branches.
    pub fn grow(&mut self, rng: &mut Rng, g: &Growth, trunks: &[(Vec3, Vec3, f32)]) {
        let mut pending: Vec<Sprout> =
            trunks.iter().map(|&(base, dir, length)| (self.push(base, NONE), dir, length)).collect();
        for level in 0..=g.levels {
            let mut next = Vec::new();
            for (from, dir, length) in pending {
                next.extend(self.path(rng, g, from, dir, length, level));
            }
            pending = next;
        }
    }

    /// One path from node `from`; returns the branches sprouting from it.
    fn path(&mut self, rng: &mut Rng, g: &Growth, from: u32, mut dir: Vec3, length: f32, level: u32) -> Vec<Sprout> {
        let step = g.step * libm::powf(0.7, level as f32);
        let steps = ((length / step).round() as u32).clamp(2, 200);
        let step = length.max(1e-3) / steps as f32;
        let (warp, pull) = if level == 0 { (g.trunk_warp, g.trunk_pull) } else { (g.branch_warp, g.pull) };
        let mut at = from;
        let mut azimuth = std::f32::consts::TAU * rng.random::<f32>();
        let mut branches = Vec::new();
        for i in 1..=steps {
            let pos = self.nodes[at as usize].pos;
            let outward = if level == 0 { Vec3::ZERO } else { pos.with_z(0.0).normalize_or_zero() * g.outward };
            dir = (dir + random_unit(rng) * warp + pull + outward).try_normalize().unwrap_or(dir);
            if (level > 0 && !(g.floor..=g.ceiling).contains(&pos.z)) || self.nodes.len() >= g.max_nodes {
                break;
            }
            at = self.push(pos + dir * step, at);
            let t = i as f32 / steps as f32;
            if level < g.levels && t >= g.start && i < steps && rng.random::<f32>() < g.density {
                let shrink = 1.0 - g.outgrowth * (t - g.start) / (1.0 - g.start).max(1e-3);
                let child_length = length * g.child_length * shrink.max(0.08);
                for k in 0..g.whorl {
                    let a = azimuth + std::f32::consts::TAU * k as f32 / g.whorl as f32 + 0.3 * rng.random::<f32>();
                    let angle = g.angle * (0.85 + 0.3 * rng.random::<f32>());
                    branches.push((at, turned(dir, angle, a), child_length * (0.8 + 0.4 * rng.random::<f32>())));
                }
                azimuth += GOLDEN_ANGLE;
            }
        }
        branches
    }

    /// Space colonisation: each attractor pulls its nearest node within `influence`; every
    /// pulled node grows one `step` toward the mean pull; attractors within `kill` of a
    /// node are spent. Runs for at most `steps` rounds, or until there are `max_nodes`.
    pub fn colonize(&mut self, attractors: &mut Vec<Vec3>, steps: u32, step: f32, reach: (f32, f32), max_nodes: usize) {
        let (influence, kill) = reach;
        if attractors.is_empty() || steps == 0 {
            return;
        }
        let mut grid = Grid::around(attractors, influence);
        for (i, n) in self.nodes.iter().enumerate() {
            grid.insert(i as u32, n.pos);
        }
        let mut pull: Vec<Vec3> = Vec::new();
        for _ in 0..steps {
            pull.clear();
            pull.resize(self.nodes.len(), Vec3::ZERO);
            attractors.retain(|&a| match grid.nearest(&self.nodes, a, influence) {
                Some((_, d)) if d < kill => false,
                Some((i, d)) => {
                    pull[i as usize] += (a - self.nodes[i as usize].pos) / d;
                    true
                }
                None => true,
            });
            let mut grown = false;
            for (i, pulled) in pull.iter().enumerate() {
                if self.nodes.len() >= max_nodes {
                    break;
                }
                let Some(dir) = pulled.try_normalize() else { continue };
                let dir = (dir + 0.3 * self.direction(i as u32)).try_normalize().unwrap_or(dir);
                let pos = self.nodes[i].pos + dir * step;
                // A node pulled the same way twice would grow onto its own child.
                if grid.nearest(&self.nodes, pos, 0.4 * step).is_some() {
                    continue;
                }
                let new = self.push(pos, i as u32);
                grid.insert(new, pos);
                grown = true;
            }
            if !grown || attractors.is_empty() {
                break;
            }
        }
    }

    pub fn children(&self) -> Vec<Vec<u32>> {
        let mut children = vec![Vec::new(); self.nodes.len()];
        for (i, n) in self.nodes.iter().enumerate() {
            if n.parent != NONE {
                children[n.parent as usize].push(i as u32);
            }
        }
        children
    }

    /// Pipe-model radii: a node's radius^exponent is the sum over its children's, grown by
    /// `taper` per segment toward the root; each root is then scaled to `root_radius` and
    /// no radius falls below `min_radius`.
    pub fn assign_radii(&mut self, root_radius: f32, min_radius: f32, exponent: f32, taper: f32) {
        let n = self.nodes.len();
        let mut sum = vec![0.0f32; n];
        let mut raw = vec![1.0f32; n];
        for i in (0..n).rev() {
            if sum[i] > 0.0 {
                raw[i] = libm::powf(sum[i], 1.0 / exponent).max(1.0);
            }
            let parent = self.nodes[i].parent;
            if parent != NONE {
                sum[parent as usize] += libm::powf(raw[i] * (1.0 + taper), exponent);
            }
        }
        let mut scale = vec![1.0f32; n];
        for i in 0..n {
            let parent = self.nodes[i].parent;
            scale[i] = if parent == NONE { root_radius / raw[i] } else { scale[parent as usize] };
            self.nodes[i].radius = (raw[i] * scale[i]).max(min_radius);
        }
    }

    /// Node chains to skin: from each root follow the thickest child; every other child
    /// starts a chain of its own at its parent node (so the tubes overlap at the joint).
    pub fn chains(&self) -> Vec<Vec<u32>> {
        let children = self.children();
        let mut stack: Vec<(u32, u32)> = (0..self.nodes.len() as u32)
            .rev()
            .filter(|&i| self.nodes[i as usize].parent == NONE)
            .map(|i| (NONE, i))
            .collect();
        let mut out = Vec::new();
        while let Some((from, first)) = stack.pop() {
            let mut chain = if from == NONE { vec![] } else { vec![from] };
            let mut at = first;
            loop {
                chain.push(at);
                let kids = &children[at as usize];
                let Some(&main) = kids.iter().max_by(|&&a, &&b| {
                    self.nodes[a as usize].radius.total_cmp(&self.nodes[b as usize].radius).then(b.cmp(&a))
                }) else {
                    break;
                };
                stack.extend(kids.iter().rev().filter(|&&k| k != main).map(|&k| (at, k)));
                at = main;
            }
            if chain.len() >= 2 {
                out.push(chain);
            }
        }
        out
    }

    /// Tubes around every chain. `sides(radius)` picks the ring resolution; `stride` > 1
    /// keeps every stride-th node (and the ends), and chains thinner than `thinnest` are
    /// left out, for far detail.
    pub fn skin(&self, sides: impl Fn(f32) -> u32, stride: usize, thinnest: f32) -> TriMesh {
        let mut mesh = TriMesh::default();
        for chain in self.chains() {
            if chain.iter().all(|&i| self.nodes[i as usize].radius < thinnest) {
                continue;
            }
            let last = chain.len() - 1;
            let kept: Vec<u32> = chain
                .iter()
                .enumerate()
                .filter(|&(k, _)| k == 0 || k == last || k % stride == 0)
                .map(|(_, &i)| i)
                .collect();
            let path: Vec<Vec3> = kept.iter().map(|&i| self.nodes[i as usize].pos).collect();
            // The joint node carries the parent's radius; the branch starts at its own.
            let mut radii: Vec<f32> = kept.iter().map(|&i| self.nodes[i as usize].radius).collect();
            radii[0] = radii[0].min(radii[1]);
            let tube = geom::tube(&path, &radii, sides(radii[0]), true);
            geom::append(&mut mesh, &tube);
        }
        mesh
    }
}

/// A uniform grid of node indices over the attractors' box (plus a margin of one cell), for
/// nearest-node queries within one cell size. Nodes outside the box are never near an
/// attractor, so they are left out.
struct Grid {
    lo: Vec3,
    cell: f32,
    dims: [i32; 3],
    cells: Vec<Vec<u32>>,
}

impl Grid {
    fn around(points: &[Vec3], cell: f32) -> Grid {
        let (lo, hi) = points.iter().fold((Vec3::MAX, Vec3::MIN), |(lo, hi), &p| (lo.min(p), hi.max(p)));
        let cell = cell.max(1e-3);
        let lo = lo - Vec3::splat(cell);
        let size = (hi + Vec3::splat(cell) - lo) / cell;
        let dims = [size.x, size.y, size.z].map(|s| (s.ceil() as i32).clamp(1, 256));
        Grid { lo, cell, dims, cells: vec![Vec::new(); (dims[0] * dims[1] * dims[2]) as usize] }
    }

    fn coords(&self, p: Vec3) -> [i32; 3] {
        let c = (p - self.lo) / self.cell;
        [c.x, c.y, c.z].map(|v| libm::floorf(v.clamp(-2.0, 1e6)) as i32)
    }

    fn index(&self, c: [i32; 3]) -> Option<usize> {
        let inside = (0..3).all(|k| c[k] >= 0 && c[k] < self.dims[k]);
        inside.then(|| ((c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]) as usize)
    }

    fn insert(&mut self, i: u32, p: Vec3) {
        if let Some(k) = self.index(self.coords(p)) {
            self.cells[k].push(i);
        }
    }

    /// The nearest node within `radius` (at most one cell) and its distance; ties go to
    /// the lower index, so the answer does not depend on the scan order.
    fn nearest(&self, nodes: &[Node], p: Vec3, radius: f32) -> Option<(u32, f32)> {
        let c = self.coords(p);
        let mut best: Option<(u32, f32)> = None;
        for dz in -1..=1 {
            for dy in -1..=1 {
                for dx in -1..=1 {
                    let Some(k) = self.index([c[0] + dx, c[1] + dy, c[2] + dz]) else { continue };
                    for &i in &self.cells[k] {
                        let d = nodes[i as usize].pos.distance(p);
                        let better = match best {
                            None => true,
                            Some((j, e)) => d < e || (d == e && i < j),
                        };
                        if d < radius && better {
                            best = Some((i, d));
                        }
                    }
                }
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use strata_core::Seed;

    fn tree() -> Skeleton {
        let growth = Growth {
            step: 0.5,
            trunk_warp: 0.1,
            trunk_pull: Vec3::Z * 0.1,
            branch_warp: 0.2,
            pull: Vec3::ZERO,
            outward: 0.1,
            start: 0.3,
            density: 0.5,
            whorl: 2,
            angle: 0.8,
            child_length: 0.5,
            outgrowth: 0.5,
            levels: 2,
            ceiling: 12.0,
            floor: 0.0,
            max_nodes: 5000,
        };
        let mut rng = Seed(3).rng();
        let mut skeleton = Skeleton::default();
        skeleton.grow(&mut rng, &growth, &[(Vec3::ZERO, Vec3::Z, 10.0)]);
        let mut attractors: Vec<Vec3> =
            (0..400).map(|_| Vec3::new(0.0, 0.0, 8.0) + random_unit(&mut rng) * 3.0 * rng.random::<f32>()).collect();
        skeleton.colonize(&mut attractors, 20, 0.25, (1.5, 0.3), 10_000);
        skeleton.assign_radii(0.3, 0.005, 2.0, 0.01);
        skeleton
    }

    #[test]
    fn colonisation_grows_and_radii_thin_toward_the_tips() {
        let skeleton = tree();
        assert!(skeleton.nodes.len() > 200, "{} nodes", skeleton.nodes.len());
        assert_eq!(skeleton.nodes[0].radius, 0.3);
        for node in &skeleton.nodes[1..] {
            let parent = &skeleton.nodes[node.parent as usize];
            assert!(node.radius <= parent.radius + 1e-6 && node.radius >= 0.005);
            assert!(node.pos.distance(parent.pos) > 1e-3, "a zero-length segment");
        }
    }

    #[test]
    fn chains_cover_every_node_once_and_skin_is_manifold() {
        let skeleton = tree();
        let mut seen = vec![0; skeleton.nodes.len()];
        for chain in skeleton.chains() {
            // A chain's first node is its joint on the parent chain, except at the root.
            let own = if skeleton.nodes[chain[0] as usize].parent == NONE { &chain[..] } else { &chain[1..] };
            own.iter().for_each(|&i| seen[i as usize] += 1);
        }
        assert!(seen.iter().all(|&n| n == 1));
        let mesh = skeleton.skin(|_| 6, 1, 0.0);
        mesh.check().unwrap();
        mesh.check_manifold().unwrap();
    }
}
