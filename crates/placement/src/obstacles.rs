//! What can block a moving camera: the placements of obstacle-sized generators (trees, bushes,
//! boulders, cacti, corals, crystals, kelp) near a path, each bounded by an upright cylinder.
//!
//! Placements are a pure function of seed, preset and the terrain field, so the camera stage
//! can ask for them before the scatter stage runs, without any mesh. The set is a superset of
//! what the scatter stage keeps: it skips the frustum test and reads every placement within
//! `reach` of the start, and the scatter stage only removes more (clearance around later
//! frames, culling).

use std::collections::BTreeMap;

use glam::{Vec2, Vec3};
use rayon::prelude::*;
use strata_core::Seed;
use strata_plants::Detail;
use strata_sdf::TerrainSdf;

use crate::ScatterParams;
use crate::placement::{self, Eyes, Placed};

/// Generator classes whose instances are large enough to stand in a camera's way.
pub const BLOCKING_CLASSES: &[&str] = &["tree", "bush", "boulder", "cactus", "coral", "crystal", "kelp", "dead_wood"];

/// One instance as an upright cylinder around its bounding box, in world space.
#[derive(Clone, Debug, PartialEq)]
pub struct Obstacle {
    pub entry: String,
    pub id: i64,
    pub centre: Vec2,
    pub radius: f32,
    pub bottom: f32,
    pub top: f32,
}

impl Obstacle {
    /// Distance from a point to the cylinder (0 inside).
    pub fn distance(&self, p: Vec3) -> f32 {
        let across = (p.truncate().distance(self.centre) - self.radius).max(0.0);
        let along = (self.bottom - p.z).max(p.z - self.top).max(0.0);
        across.hypot(along)
    }
}

/// Every blocking instance the scatter stage (seeded by `stage_seed`) may place within `reach`
/// metres (xy) of `eye`, the camera's first position.
pub fn obstacles(params: &ScatterParams, field: &TerrainSdf, stage_seed: Seed, eye: Vec3, reach: f32) -> Vec<Obstacle> {
    let entries = &params.generators;
    let blocking: Vec<&String> =
        entries.iter().filter(|(_, p)| BLOCKING_CLASSES.contains(&p.generator().class())).map(|(n, _)| n).collect();
    // Entries a blocking one is placed near must be placed first (they are never `near`
    // another in the built-in presets; deeper chains are followed all the same).
    let mut needed: Vec<&String> = blocking.clone();
    let mut k = 0;
    while k < needed.len() {
        if let Some(n) = &entries[needed[k]].near
            && let Some((name, _)) = entries.get_key_value(n)
            && !needed.contains(&name)
        {
            needed.push(name);
        }
        k += 1;
    }
    let points = [eye];
    let eyes = Eyes { points: &points, cameras: &[] };
    let mut placed: BTreeMap<&str, Vec<Placed>> = BTreeMap::new();
    while placed.len() < needed.len() {
        let before = placed.len();
        for name in &needed {
            let p = &entries[*name];
            if placed.contains_key(name.as_str()) || p.near.as_ref().is_some_and(|n| !placed.contains_key(n.as_str())) {
                continue;
            }
            let near: Option<Vec<Vec3>> =
                p.near.as_ref().map(|n| placed[n.as_str()].iter().map(|b| b.position).collect());
            // Ids and positions do not depend on the reach: it only bounds the region sampled.
            // The generator's own reach is replaced, so that what later frames bring into
            // reach is here too.
            let mut local = p.clone();
            local.max_distance = f64::from(reach);
            placed.insert(name, placement::place(&local, stage_seed.child(name), field, &eyes, near.as_deref()));
        }
        if placed.len() == before {
            break;
        }
    }
    let variants: Vec<(&str, u32)> = blocking
        .iter()
        .flat_map(|n| {
            let used: std::collections::BTreeSet<u32> = placed[n.as_str()].iter().map(|b| b.variant).collect();
            used.into_iter().map(move |v| (n.as_str(), v))
        })
        .collect();
    // The far detail bounds the same plant as the near one (it is the same growth, coarser).
    let bounds: BTreeMap<(&str, u32), Option<(Vec3, Vec3)>> = variants
        .par_iter()
        .map(|&(n, v)| {
            let g = entries[n].generator();
            ((n, v), g.generate(crate::variant_seed(stage_seed, n, v), Detail::Far).bounds())
        })
        .collect();
    let mut out = Vec::new();
    for name in blocking {
        for b in &placed[name.as_str()] {
            let Some((lo, hi)) = bounds[&(name.as_str(), b.variant)] else { continue };
            let corners = (0..8).map(|c| {
                let pick = |bit: u32, a: f32, z: f32| if c & bit == 0 { a } else { z };
                let local = Vec3::new(pick(1, lo.x, hi.x), pick(2, lo.y, hi.y), pick(4, lo.z, hi.z));
                b.position + b.orientation * (local * b.scale)
            });
            let (mut radius, mut bottom, mut top) = (0.0f32, f32::INFINITY, f32::NEG_INFINITY);
            let centre = b.position.truncate();
            for q in corners {
                radius = radius.max(q.truncate().distance(centre));
                bottom = bottom.min(q.z);
                top = top.max(q.z);
            }
            out.push(Obstacle { entry: name.clone(), id: b.id, centre, radius, bottom, top });
        }
    }
    out
}
