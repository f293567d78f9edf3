//! Tree corals by branching, after Infinigen's Tree Coral: primary branches rise from the
//! base, each carries secondary branches, each secondary tertiary ones, every branch a
//! closed tube thinning toward its tip. Bush coral (Acropora, staghorn) grows tall and
//! upward; twig coral (Oculina) spreads low and wanders; elkhorn coral (Acropora palmata)
//! spreads broad branches flattened into plates (`flatness`); fan coral (a gorgonian) keeps
//! every branch in one plane (`planarity`), a lattice of thin twigs.

use std::f32::consts::TAU;

use glam::Vec3;
use serde::{Deserialize, Serialize};
use strata_core::preset::Params;
use strata_core::{Rng, Seed};
use strata_mesh::{TriMesh, box_uvs};
use strata_plants::skeleton::{random_unit, turned};
use strata_plants::{Detail, Plant, Species, geom};

use super::look::{coral, fit_size, heading, pick_color, shade_by_height};
use super::random::{between, signed, unit};
use super::sweep::closed_tube;
use super::tentacles::TentacleParams;

/// Path points of a branch at each level, before detail thins them (the same curves at
/// Near and Far); Far keeps every `FAR_STRIDE`-th.
const STEPS: [usize; 3] = [12, 8, 6];
const FAR_STRIDE: [usize; 3] = [3, 4, 3];
const NEAR_SIDES: [u32; 3] = [10, 8, 7];
const FAR_SIDES: [u32; 3] = [5, 4, 3];
/// No branch is thinner than this (metres): coral tips stay blunt.
const THINNEST: f32 = 0.0015;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct TreeCoralParams {
    /// primary branches rising from the base
    #[param(range = 1..=10)]
    pub branch_count: i64,
    /// secondary branches on each primary
    #[param(range = 0..=6)]
    pub secondary_branch_count: i64,
    /// tertiary branches on each secondary
    #[param(range = 0..=5)]
    pub tertiary_branch_count: i64,
    /// horizontal run of a primary branch per unit of rise as it leaves the base
    #[param(range = 0.0..=2.5)]
    pub horizontal_span: f64,
    /// length of a primary branch, metres
    #[param(range = 0.05..=0.6, unit = "m")]
    pub length: f64,
    /// secondary branch length over its parent's
    #[param(range = 0.1..=1.0)]
    pub secondary_length: f64,
    /// tertiary branch length over its parent's
    #[param(range = 0.1..=1.0)]
    pub tertiary_length: f64,
    /// radius of a primary branch at the base, metres
    #[param(range = 0.003..=0.04, unit = "m")]
    pub base_radius: f64,
    /// radius at a branch's tip, and of a child at its fork, over the parent's
    #[param(range = 0.3..=0.95)]
    pub radius_decay_ratio: f64,
    /// how strongly branches turn toward straight up
    #[param(range = 0.0..=1.0)]
    pub upward_pull: f64,
    /// random bending of branches as they grow
    #[param(range = 0.0..=0.8)]
    pub wander: f64,
    /// branches flattened into plates facing up (elkhorn)
    #[param(range = 0.0..=0.85)]
    pub flatness: f64,
    /// branches kept in one upright plane (a fan)
    #[param(range = 0.0..=1.0)]
    pub planarity: f64,
    #[param(section)]
    pub tentacles: TentacleParams,
}

pub fn bush_coral() -> Species<TreeCoralParams> {
    Species {
        name: "bush_coral",
        class: "coral",
        description: "a staghorn-like bush coral (Acropora): tall, upward-reaching branches in three levels",
        params: TreeCoralParams {
            branch_count: 5,
            secondary_branch_count: 3,
            tertiary_branch_count: 2,
            horizontal_span: 0.55,
            length: 0.3,
            secondary_length: 0.55,
            tertiary_length: 0.5,
            base_radius: 0.014,
            radius_decay_ratio: 0.75,
            upward_pull: 0.5,
            wander: 0.15,
            flatness: 0.0,
            planarity: 0.0,
            tentacles: TentacleParams { density: 700.0, ..TentacleParams::default() },
        },
        build,
    }
}

pub fn twig_coral() -> Species<TreeCoralParams> {
    Species {
        name: "twig_coral",
        class: "coral",
        description: "a low, spreading twig coral (Oculina): thin branches wandering in three levels",
        params: TreeCoralParams {
            branch_count: 7,
            secondary_branch_count: 4,
            tertiary_branch_count: 3,
            horizontal_span: 1.6,
            length: 0.16,
            secondary_length: 0.6,
            tertiary_length: 0.55,
            base_radius: 0.011,
            radius_decay_ratio: 0.7,
            upward_pull: 0.08,
            wander: 0.45,
            flatness: 0.0,
            planarity: 0.0,
            tentacles: TentacleParams {
                density: 1200.0,
                min_distance: 0.009,
                branch_length: 0.006,
                color: 1,
                ..TentacleParams::default()
            },
        },
        build,
    }
}

pub fn elkhorn_coral() -> Species<TreeCoralParams> {
    Species {
        name: "elkhorn_coral",
        class: "coral",
        description: "an elkhorn coral (Acropora palmata): broad branches spreading out, flattened into plates",
        params: TreeCoralParams {
            branch_count: 4,
            secondary_branch_count: 3,
            tertiary_branch_count: 2,
            horizontal_span: 1.8,
            length: 0.4,
            secondary_length: 0.6,
            tertiary_length: 0.5,
            base_radius: 0.035,
            radius_decay_ratio: 0.8,
            upward_pull: 0.2,
            wander: 0.2,
            flatness: 0.7,
            planarity: 0.0,
            tentacles: TentacleParams { density: 0.0, ..TentacleParams::default() },
        },
        build,
    }
}

pub fn fan_coral() -> Species<TreeCoralParams> {
    Species {
        name: "fan_coral",
        class: "coral",
        description: "a sea fan (gorgonian): thin branches and twigs spread in one upright plane",
        params: TreeCoralParams {
            branch_count: 4,
            secondary_branch_count: 5,
            tertiary_branch_count: 4,
            horizontal_span: 0.7,
            length: 0.35,
            secondary_length: 0.6,
            tertiary_length: 0.55,
            base_radius: 0.007,
            radius_decay_ratio: 0.7,
            upward_pull: 0.35,
            wander: 0.3,
            flatness: 0.0,
            planarity: 1.0,
            tentacles: TentacleParams { density: 0.0, ..TentacleParams::default() },
        },
        build,
    }
}

/// One branch at full resolution: its level (0 primary), path and radii.
struct Branch {
    level: usize,
    path: Vec<Vec3>,
    radii: Vec<f32>,
}

/// How every branch of one coral grows.
struct Growth {
    upward: f32,
    wander: f32,
    decay: f32,
    /// Share of each heading's y removed: 1 grows in the xz plane.
    planarity: f32,
}

impl Growth {
    /// A branch of `length` from `start` toward `dir`, bending toward up and at random,
    /// never into the ground; its radius falls from `radius` to `radius * decay` at the tip.
    fn branch(&self, rng: &mut Rng, level: usize, start: Vec3, dir: Vec3, length: f32, radius: f32) -> Branch {
        let steps = STEPS[level];
        let step = length / steps as f32;
        let mut path = vec![start];
        let mut dir = self.in_plane(dir);
        for _ in 0..steps {
            let bend = random_unit(rng) * self.wander + Vec3::Z * 0.35 * self.upward;
            dir = self.in_plane((dir + bend * 0.5).try_normalize().unwrap_or(dir));
            let mut next = *path.last().unwrap() + dir * step;
            if next.z < radius {
                next.z = radius;
                dir.z = dir.z.abs();
            }
            path.push(next);
        }
        let radii = (0..=steps)
            .map(|i| (radius * (1.0 - (1.0 - self.decay) * i as f32 / steps as f32)).max(THINNEST))
            .collect();
        Branch { level, path, radii }
    }

    /// `dir` turned toward the growth plane by the planarity (up where it lies across it).
    fn in_plane(&self, dir: Vec3) -> Vec3 {
        Vec3::new(dir.x, dir.y * (1.0 - self.planarity), dir.z).try_normalize().unwrap_or(Vec3::Z)
    }

    /// `count` children along `parent`, spread from a third of the way up to near its tip,
    /// each `ratio` of the parent's length (shorter toward the tip) and turned out from it.
    fn children(&self, rng: &mut Rng, parent: &Branch, count: u32, ratio: f32) -> Vec<Branch> {
        let length = parent.path.windows(2).map(|w| w[0].distance(w[1])).sum::<f32>();
        let last = parent.path.len() - 1;
        let mut azimuth = TAU * unit(rng);
        (0..count)
            .map(|c| {
                let t = 0.3 + 0.62 * (c as f32 + unit(rng)) / count as f32;
                let i = ((t * last as f32) as usize).clamp(1, last - 1);
                let along = (parent.path[i + 1] - parent.path[i - 1]).normalize_or(Vec3::Z);
                azimuth += 2.4 + 0.5 * signed(rng);
                let dir = turned(along, between(rng, 0.5, 0.9), azimuth);
                let child_length = length * ratio * between(rng, 0.75, 1.2) * (1.0 - 0.35 * t);
                let radius = parent.radii[i] * self.decay;
                self.branch(rng, parent.level + 1, parent.path[i], dir, child_length, radius)
            })
            .collect()
    }
}

fn build(p: &TreeCoralParams, seed: Seed, detail: Detail) -> Plant {
    let p = &p.clamped();
    let primaries = p.branch_count as u32;
    let secondaries = p.secondary_branch_count as u32;
    let tertiaries = p.tertiary_branch_count as u32;
    let span = p.horizontal_span as f32;
    let length = p.length as f32;
    let (secondary_length, tertiary_length) = (p.secondary_length as f32, p.tertiary_length as f32);
    let base_radius = p.base_radius as f32;
    let growth = Growth {
        upward: p.upward_pull as f32,
        wander: p.wander as f32,
        decay: p.radius_decay_ratio as f32,
        planarity: p.planarity as f32,
    };
    let flatness = p.flatness as f32;

    let mut rng = seed.child("branches").rng();
    let mut branches = Vec::new();
    let offset = TAU * unit(&mut rng);
    for b in 0..primaries {
        // Primaries fan out evenly around the base, each leaning by about `span`.
        let azimuth = offset + TAU * (b as f32 + 0.6 * signed(&mut rng)) / primaries as f32;
        let lean = libm::atanf(span * between(&mut rng, 0.7, 1.3));
        let foot = heading(azimuth, std::f32::consts::FRAC_PI_2) * base_radius * 1.5 * unit(&mut rng);
        let primary_length = length * between(&mut rng, 0.8, 1.2);
        let primary = growth.branch(&mut rng, 0, foot, heading(azimuth, lean), primary_length, base_radius);
        for secondary in growth.children(&mut rng, &primary, secondaries, secondary_length) {
            branches.extend(growth.children(&mut rng, &secondary, tertiaries, tertiary_length));
            branches.push(secondary);
        }
        branches.push(primary);
    }

    let mut body = TriMesh::default();
    for branch in &branches {
        let (stride, sides) = match detail {
            Detail::Near => (1, NEAR_SIDES[branch.level]),
            Detail::Far => (FAR_STRIDE[branch.level], FAR_SIDES[branch.level]),
        };
        let last = branch.path.len() - 1;
        let kept: Vec<usize> = (0..=last).filter(|&i| i % stride == 0 || i == last).collect();
        let path: Vec<Vec3> = kept.iter().map(|&i| branch.path[i]).collect();
        let radii: Vec<f32> = kept.iter().map(|&i| branch.radii[i]).collect();
        let mut tube = closed_tube(&path, &radii, sides);
        flatten(&mut tube, &path, flatness);
        geom::append(&mut body, &tube);
    }
    fit_size(&mut body);
    body.uvs = box_uvs(&body.positions, &body.normals);
    let color = pick_color(seed);
    shade_by_height(&mut body, color, 0.5);
    coral(body, color, &p.tentacles, seed, detail)
}

/// Squashes a branch's tube toward the plate through its path that faces up: each vertex's
/// offset from the nearest path point loses `flatness` of its part across that plate.
fn flatten(tube: &mut TriMesh, path: &[Vec3], flatness: f32) {
    if flatness <= 0.0 || path.len() < 2 {
        return;
    }
    for (v, n) in tube.positions.iter_mut().zip(tube.normals.iter_mut()) {
        let i = (0..path.len()).min_by(|&a, &b| path[a].distance(*v).total_cmp(&path[b].distance(*v))).unwrap_or(0);
        let tangent = (path[(i + 1).min(path.len() - 1)] - path[i.saturating_sub(1)]).normalize_or(Vec3::X);
        let across = (Vec3::Z - tangent * tangent.z).normalize_or(Vec3::Z);
        let offset = *v - path[i];
        *v -= across * offset.dot(across) * flatness;
        *n = (*n + across * n.dot(across) * (1.0 / (1.0 - flatness) - 1.0)).normalize_or(*n);
    }
}
