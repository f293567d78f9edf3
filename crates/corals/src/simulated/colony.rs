//! Differential growth of a colony (after Infinigen's leather and table corals, supplement
//! 7.3.6): a planar mesh, one small disc per colony member, grows as its vertices are pushed by
//! attraction to their graph neighbours, repulsion from every vertex near them in space, a
//! global drag and a smooth noise field. Edges that stretch past a length split in two, so the
//! sheet gains faces where it grows. Growth is carried by a per-vertex weight: interior
//! vertices lose theirs within a few steps (the sheet hardens behind its rim) and sharply
//! folded ones lose it with the inhibit-shell factor, so the rim grows on and ruffles while
//! what it leaves behind stays put.
//!
//! Lengths are in repulsion-radius-free units: the discs have radius 1 and edges split past
//! [`SPLIT_LENGTH`]. Forces are summed in vertex order from a uniform grid whose cells hold
//! vertices in index order, and every vertex moves from the previous step's positions, so the
//! result is a pure function of the settings and the seed.

use std::collections::HashMap;
use std::f32::consts::TAU;

use glam::Vec3;
use rand::RngExt;
use strata_core::{Rng, Seed};

use super::noise;
use super::sheet::{edge_faces, neighbours};

/// Most growth steps a colony takes, whatever its settings.
pub const STEP_BUDGET: u32 = 400;
/// Edge length above which a fully growing edge splits (a decaying weight raises it).
pub const SPLIT_LENGTH: f32 = 0.5;
/// Steps without a new vertex after which growth is taken to have stalled.
const PLATEAU_STEPS: u32 = 40;
/// Spatial frequency of the noise force (per unit length).
const NOISE_FREQUENCY: f32 = 2.0;
/// Rim vertices of each colony member's starting disc.
const DISC_SIDES: usize = 6;
/// Largest move of one vertex in one step, as a fraction of the repulsion radius: no vertex
/// can jump through the sheet it is repelled by.
const MAX_MOVE: f32 = 0.15;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GrowthSettings {
    pub colonies: u32,
    pub max_polygons: u32,
    pub noise_factor: f32,
    /// Time step: a vertex moves by force times its square.
    pub step_size: f32,
    /// Factor on the vertical part of every move (below 1 flattens the colony).
    pub growth_scale: f32,
    /// Constant force on every growing vertex.
    pub drag: Vec3,
    pub repulsion_radius: f32,
    pub inhibit_shell: f32,
}

/// A grown sheet: triangles wound counter-clockwise seen from above at the start.
#[derive(Clone, Debug, PartialEq)]
pub struct Colony {
    pub positions: Vec<Vec3>,
    pub triangles: Vec<[u32; 3]>,
    /// Growth steps taken (at most [`STEP_BUDGET`]).
    pub steps: u32,
}

/// Angles of `n` points round a circle, sorted, no gap under a third of the even spacing.
fn scattered_angles(rng: &mut Rng, n: usize) -> Vec<f32> {
    let start = TAU * rng.random::<f32>();
    let even = TAU / n as f32;
    (0..n).map(|i| start + even * (i as f32 + 0.6 * (rng.random::<f32>() - 0.5))).collect()
}

/// The starting discs: a fan of [`DISC_SIDES`] triangles each, spread round the origin.
fn discs(settings: &GrowthSettings, rng: &mut Rng) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let n = settings.colonies.max(1) as usize;
    let stride = if n > 1 { 1.5 + settings.repulsion_radius } else { 0.0 };
    let centres = scattered_angles(rng, n);
    let (mut positions, mut triangles) = (Vec::new(), Vec::new());
    for &a in &centres {
        let (s, c) = libm::sincosf(a);
        let centre = Vec3::new(c, s, 0.0) * stride;
        let base = positions.len() as u32;
        positions.push(centre);
        for b in scattered_angles(rng, DISC_SIDES) {
            let (s, c) = libm::sincosf(b);
            positions.push(centre + Vec3::new(c, s, 0.0));
        }
        for k in 0..DISC_SIDES as u32 {
            triangles.push([base, base + 1 + k, base + 1 + (k + 1) % DISC_SIDES as u32]);
        }
    }
    (positions, triangles)
}

/// Vertices by grid cell of side `cell`, each cell listing its vertices in index order.
struct Grid {
    cell: f32,
    cells: HashMap<[i32; 3], Vec<u32>>,
}

impl Grid {
    fn new(positions: &[Vec3], cell: f32) -> Grid {
        let mut cells: HashMap<[i32; 3], Vec<u32>> = HashMap::new();
        for (i, &p) in positions.iter().enumerate() {
            cells.entry(Self::key(p, cell)).or_default().push(i as u32);
        }
        Grid { cell, cells }
    }

    fn key(p: Vec3, cell: f32) -> [i32; 3] {
        (p / cell).floor().as_ivec3().to_array()
    }

    /// Calls `visit` with every vertex in the 27 cells around `p` (a fixed order).
    fn near(&self, p: Vec3, mut visit: impl FnMut(u32)) {
        let [x, y, z] = Self::key(p, self.cell);
        for dz in -1..=1 {
            for dy in -1..=1 {
                for dx in -1..=1 {
                    if let Some(list) = self.cells.get(&[x + dx, y + dy, z + dz]) {
                        list.iter().copied().for_each(&mut visit);
                    }
                }
            }
        }
    }
}

/// Where segment `p`-`q` crosses triangle `t` (Moller-Trumbore, ends included).
pub fn segment_hits(p: Vec3, q: Vec3, [a, b, c]: [Vec3; 3]) -> bool {
    let (d, e1, e2) = (q - p, b - a, c - a);
    let h = d.cross(e2);
    let det = e1.dot(h);
    if det.abs() < 1e-12 {
        return false;
    }
    let s = p - a;
    let u = s.dot(h) / det;
    let qv = s.cross(e1);
    let v = d.dot(qv) / det;
    let t = e2.dot(qv) / det;
    (0.0..=1.0).contains(&u) && v >= 0.0 && u + v <= 1.0 && (0.0..=1.0).contains(&t)
}

/// Whether triangles `a` and `b` (sharing no vertex) cross: an edge of one through the other.
pub fn triangles_cross(a: [Vec3; 3], b: [Vec3; 3]) -> bool {
    let edge_through = |s: [Vec3; 3], t: [Vec3; 3]| (0..3).any(|k| segment_hits(s[k], s[(k + 1) % 3], t));
    edge_through(a, b) || edge_through(b, a)
}

/// Triangles (sharing no vertex, at least one of them touching a `moved` vertex) that cross,
/// as a sorted list of the triangles involved. Candidates come from a grid of `cell`.
fn crossing_triangles(positions: &[Vec3], triangles: &[[u32; 3]], moved: &[bool], cell: f32) -> Vec<u32> {
    let mut cells: HashMap<[i32; 3], Vec<u32>> = HashMap::new();
    let corners = |t: &[u32; 3]| t.map(|i| positions[i as usize]);
    for (i, t) in triangles.iter().enumerate() {
        let [a, b, c] = corners(t);
        let (lo, hi) = (Grid::key(a.min(b).min(c), cell), Grid::key(a.max(b).max(c), cell));
        for z in lo[2]..=hi[2] {
            for y in lo[1]..=hi[1] {
                for x in lo[0]..=hi[0] {
                    cells.entry([x, y, z]).or_default().push(i as u32);
                }
            }
        }
    }
    let mut pairs: Vec<(u32, u32)> = Vec::new();
    for list in cells.values() {
        for (k, &i) in list.iter().enumerate() {
            for &j in &list[k + 1..] {
                let (ti, tj) = (triangles[i as usize], triangles[j as usize]);
                let touched = ti.iter().chain(&tj).any(|&v| moved[v as usize]);
                if touched && !ti.iter().any(|v| tj.contains(v)) {
                    pairs.push((i.min(j), i.max(j)));
                }
            }
        }
    }
    // The map was iterated: sort so that what follows does not depend on its order.
    pairs.sort_unstable();
    pairs.dedup();
    let mut hit: Vec<u32> = pairs
        .into_iter()
        .filter(|&(i, j)| triangles_cross(corners(&triangles[i as usize]), corners(&triangles[j as usize])))
        .flat_map(|(i, j)| [i, j])
        .collect();
    hit.sort_unstable();
    hit.dedup();
    hit
}

/// How sharply the sheet folds at each vertex: the mean of 1 / cos of the angle between the
/// vertex normal and each face normal around it (1 where flat; Blender's shell factor).
fn shell_factors(positions: &[Vec3], triangles: &[[u32; 3]]) -> Vec<f32> {
    let face_normals: Vec<Vec3> = triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| positions[i as usize]);
            (b - a).cross(c - a)
        })
        .collect();
    let mut vertex_normals = vec![Vec3::ZERO; positions.len()];
    for (t, n) in triangles.iter().zip(&face_normals) {
        for &i in t {
            vertex_normals[i as usize] += *n;
        }
    }
    let mut sum = vec![0.0f32; positions.len()];
    let mut count = vec![0u32; positions.len()];
    for (t, n) in triangles.iter().zip(&face_normals) {
        let n = n.normalize_or_zero();
        for &i in t {
            let cos = vertex_normals[i as usize].normalize_or_zero().dot(n);
            sum[i as usize] += 1.0 / cos.max(0.1);
            count[i as usize] += 1;
        }
    }
    sum.iter().zip(&count).map(|(&s, &c)| if c == 0 { 1.0 } else { s / c as f32 }).collect()
}

/// Grows a colony until it has `max_polygons` faces (splitting stops there, mid-step), stalls,
/// or spends [`STEP_BUDGET`].
pub fn grow(settings: &GrowthSettings, seed: Seed) -> Colony {
    let mut rng = seed.child("discs").rng();
    let (mut positions, mut triangles) = discs(settings, &mut rng);
    let mut weights = vec![1.0f32; positions.len()];
    let radius = settings.repulsion_radius.max(0.05);
    let dt2 = settings.step_size * settings.step_size;
    let axis_scale = Vec3::new(1.0, 1.0, settings.growth_scale);
    let mut noise_rng = seed.child("noise").rng();
    let (mut steps, mut stalled) = (0, 0);
    while steps < STEP_BUDGET && (triangles.len() as u32) < settings.max_polygons && stalled < PLATEAU_STEPS {
        steps += 1;
        let edges = edge_faces(&triangles);
        let (around, rim) = neighbours(positions.len(), &edges);

        // Move every growing vertex from the previous positions.
        let grid = Grid::new(&positions, radius);
        let salt = noise_rng.random::<u32>();
        let moved: Vec<Vec3> = positions
            .iter()
            .enumerate()
            .map(|(i, &p)| {
                if weights[i] <= 0.0 {
                    return p;
                }
                let attraction: Vec3 = around[i].iter().map(|&j| positions[j as usize] - p).sum();
                let mut repulsion = Vec3::ZERO;
                grid.near(p, |j| {
                    let d = p - positions[j as usize];
                    let dist = d.length();
                    if j as usize != i && dist < radius && dist > 1e-9 {
                        repulsion += d / dist * (libm::expf(1.0 - dist / radius) - 1.0);
                    }
                });
                let wander = noise::vector(salt, p * NOISE_FREQUENCY);
                let force = attraction + repulsion + wander * settings.noise_factor + settings.drag;
                p + (force * dt2 * weights[i] * axis_scale).clamp_length_max(MAX_MOVE * radius)
            })
            .collect();
        // A move that would take the sheet through itself is undone, with every move of the
        // faces it would cross, until nothing crosses (the previous step's sheet did not).
        let mut moving: Vec<bool> = moved.iter().zip(&positions).map(|(a, b)| a != b).collect();
        let mut next = moved;
        loop {
            let crossing = crossing_triangles(&next, &triangles, &moving, radius);
            if crossing.is_empty() {
                break;
            }
            for t in crossing {
                for v in triangles[t as usize] {
                    next[v as usize] = positions[v as usize];
                    moving[v as usize] = false;
                }
            }
        }
        positions = next;

        // Interior vertices harden; sharp folds slow down.
        let shells = (settings.inhibit_shell > 0.0).then(|| shell_factors(&positions, &triangles));
        for (i, w) in weights.iter_mut().enumerate() {
            if *w <= 0.0 {
                continue;
            }
            if !rim[i] {
                *w = *w * *w - 0.01;
            }
            if let Some(shells) = &shells {
                *w *= libm::powf(shells[i], -settings.inhibit_shell);
            }
        }

        // Split stretched edges; edges sharing a face wait for the next step.
        let before = positions.len();
        let mut touched = vec![false; triangles.len()];
        for &((a, b), faces, uses) in &edges {
            if triangles.len() as u32 >= settings.max_polygons {
                break;
            }
            let w = 0.5 * (weights[a as usize] + weights[b as usize]);
            let faces = &faces[..uses as usize];
            if w <= 0.0
                || positions[a as usize].distance(positions[b as usize]) * w <= SPLIT_LENGTH
                || faces.iter().any(|&t| touched[t as usize])
            {
                continue;
            }
            let m = positions.len() as u32;
            positions.push(0.5 * (positions[a as usize] + positions[b as usize]));
            weights.push(w);
            for &t in faces {
                touched[t as usize] = true;
                let tri = triangles[t as usize];
                // Rotate so the split edge is the triangle's first, keeping the winding.
                let k = (0..3).find(|&k| [tri[k], tri[(k + 1) % 3]] == [a, b] || [tri[k], tri[(k + 1) % 3]] == [b, a]);
                let k = k.expect("edge belongs to its face");
                let (u, v, w) = (tri[k], tri[(k + 1) % 3], tri[(k + 2) % 3]);
                triangles[t as usize] = [u, m, w];
                triangles.push([m, v, w]);
                touched.push(true);
            }
        }
        stalled = if positions.len() == before { stalled + 1 } else { 0 };
    }
    Colony { positions, triangles, steps }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simulated::diff_growth;

    /// Pairs of triangles sharing no vertex whose surfaces cross (an edge of one through the
    /// other), over every such pair whose bounding boxes overlap.
    fn crossings(colony: &Colony) -> usize {
        let tris: Vec<[Vec3; 3]> = colony.triangles.iter().map(|t| t.map(|i| colony.positions[i as usize])).collect();
        let boxes: Vec<(Vec3, Vec3)> =
            tris.iter().map(|t| (t[0].min(t[1]).min(t[2]), t[0].max(t[1]).max(t[2]))).collect();
        let mut count = 0;
        for i in 0..tris.len() {
            for j in i + 1..tris.len() {
                let (ti, tj) = (colony.triangles[i], colony.triangles[j]);
                if ti.iter().any(|v| tj.contains(v)) {
                    continue;
                }
                let ((lo_i, hi_i), (lo_j, hi_j)) = (boxes[i], boxes[j]);
                if lo_i.cmpgt(hi_j).any() || lo_j.cmpgt(hi_i).any() {
                    continue;
                }
                if triangles_cross(tris[i], tris[j]) {
                    count += 1;
                }
            }
        }
        count
    }

    #[test]
    fn the_crossing_test_sees_a_crossing() {
        let positions = vec![
            Vec3::ZERO,
            Vec3::X,
            Vec3::Y,
            Vec3::new(0.2, 0.2, -1.0),
            Vec3::new(0.2, 0.2, 1.0),
            Vec3::new(0.3, 0.2, 1.0),
        ];
        let crossed = Colony { positions, triangles: vec![[0, 1, 2], [3, 4, 5]], steps: 0 };
        assert_eq!(crossings(&crossed), 1);
    }

    #[test]
    fn colonies_stop_at_their_face_budget_within_the_step_budget_and_never_cross_themselves() {
        for species in [diff_growth::leather(), diff_growth::table()] {
            for seed in 0..3 {
                let settings = diff_growth::settings(&species.params, Seed(seed));
                let colony = grow(&settings, Seed(seed).child("growth"));
                let what =
                    format!("{} seed {seed}: {} steps, {} faces", species.name, colony.steps, colony.triangles.len());
                assert!(colony.steps <= STEP_BUDGET && colony.steps > 5, "{what}");
                assert!(colony.triangles.len() as u32 >= settings.max_polygons, "{what}");
                let sheet = strata_mesh::TriMesh {
                    positions: colony.positions.clone(),
                    triangles: colony.triangles.clone(),
                    ..Default::default()
                };
                sheet.check_manifold().unwrap_or_else(|e| panic!("{what}: {e}"));
                assert_eq!(crossings(&colony), 0, "{what}: the grown sheet crosses itself");
            }
        }
    }

    #[test]
    fn a_stalled_or_slow_colony_still_stops_at_the_step_budget() {
        // No force outward to speak of: the colony barely grows, and the budget ends it.
        let settings = GrowthSettings {
            colonies: 1,
            max_polygons: 100_000,
            noise_factor: 0.0,
            step_size: 0.1,
            growth_scale: 1.0,
            drag: Vec3::ZERO,
            repulsion_radius: 0.6,
            inhibit_shell: 0.0,
        };
        let colony = grow(&settings, Seed(1));
        assert!(colony.steps <= STEP_BUDGET, "{} steps", colony.steps);
        assert!((colony.triangles.len() as u32) < settings.max_polygons);
    }
}
