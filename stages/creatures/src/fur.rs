//! Fur: hair curves rooted on a mammal's furred parts, groomed per part (length, density and
//! combing: a short face, legs combed down, a longer neck and mane, a full tail), guard hairs
//! gathered in clumps over a short, darker undercoat, shaded in a pattern that follows the
//! body (countershading), each hair skinned with the joints of its root so that it follows
//! every pose.
//!
//! The render draws them as Cycles curves. The ground truth leaves them out: a hair is far
//! thinner than a pixel, so depth, normals and segmentation describe the skin under the coat.

use std::collections::BTreeMap;

use glam::{Vec2, Vec3};
use rand::RngExt;
use strata_core::Seed;
use strata_mesh::skin::Influences;

use strata_creatures::{Creature, PartKind, Template};

use crate::surface::Surface;

/// Control points per hair (a linear curve: root, two bends, tip).
pub const POINTS_PER_HAIR: usize = 4;

/// A coat of hairs in creature space (bind pose).
pub struct Fur {
    pub points: Vec<Vec3>,
    /// `widths` per point, m.
    pub widths: Vec<f32>,
    pub curve_vertex_counts: Vec<u32>,
    /// The root vertex's influences, repeated for each point of its hair.
    pub influences: Influences,
    /// Per hair, a factor on the coat's colour: the pattern over the body (a lighter belly, a
    /// darker line down the back, darker legs and undercoat) and each hair's own variation.
    pub shades: Vec<f32>,
}

/// What a coat looks like.
#[derive(Clone, Copy, Debug)]
pub struct Coat {
    /// Hairs at most (the budget: roots are spread by area and each part's density).
    pub hairs: usize,
    /// The guard hairs' length on the body, m (other parts scale it: [`groom`]).
    pub length: f32,
    /// Width at the root, m (tapering to a fifth at the tip).
    pub width: f32,
    /// How far hairs lie down along the body (0: straight out, 1: flat).
    pub lie: f32,
    /// The share of hairs in the undercoat: short, fine, flat and darker, under the guard hairs.
    pub undercoat: f32,
    /// How far a guard hair's tip is drawn to its clump's (0: apart, 1: onto it).
    pub clump: f32,
}

/// The coat of a template that has one: a big cat's short dense fur, a deer's a little longer.
pub fn coat_for(template: Template) -> Option<Coat> {
    match template {
        Template::Carnivore => {
            Some(Coat { hairs: 0, length: 0.025, width: 0.0006, lie: 0.8, undercoat: 0.35, clump: 0.35 })
        }
        Template::Herbivore => {
            Some(Coat { hairs: 0, length: 0.03, width: 0.0007, lie: 0.75, undercoat: 0.35, clump: 0.45 })
        }
        _ => None,
    }
}

/// How a part wears the coat: hair length and density relative to the body's, and the way it
/// is combed (a short face and legs combed down, a longer neck, a full tail).
pub fn groom(kind: PartKind) -> (f32, f32, Vec3) {
    let back = Vec3::new(-1.0, 0.0, -0.6);
    match kind {
        PartKind::Head | PartKind::Jaw | PartKind::Nose => (0.4, 1.3, back),
        PartKind::Ear => (0.35, 1.0, Vec3::new(0.0, 0.0, 1.0)),
        PartKind::Neck => (1.25, 1.0, back),
        PartKind::LegFront | PartKind::LegBack => (0.5, 1.2, Vec3::NEG_Z),
        PartKind::Tail => (1.6, 1.0, Vec3::NEG_X),
        _ => (1.0, 1.0, back),
    }
}

/// Grows `coat` on the faces of `surface` whose part is furred.
pub fn grow(surface: &Surface, creature: &Creature, coat: &Coat, seed: Seed) -> Fur {
    let furred: Vec<bool> = creature.parts.iter().map(|p| p.look == "fur").collect();
    // Triangles of furred faces and their running area (times density), for sampling.
    let mut triangles: Vec<([u32; 3], PartKind)> = Vec::new();
    let mut cumulative: Vec<f32> = Vec::new();
    let mut total = 0.0;
    let mut start = 0;
    for (f, &count) in surface.face_vertex_counts.iter().enumerate() {
        let face = &surface.face_vertex_indices[start..start + count as usize];
        start += count as usize;
        let part = surface.face_parts[f] as usize;
        if !furred.get(part).copied().unwrap_or(false) {
            continue;
        }
        let kind = creature.parts[part].kind;
        for k in 1..face.len() - 1 {
            let t = [face[0], face[k], face[k + 1]];
            let [a, b, c] = t.map(|i| surface.positions[i as usize]);
            total += 0.5 * (b - a).cross(c - a).length() * groom(kind).1;
            triangles.push((t, kind));
            cumulative.push(total);
        }
    }
    let k = surface.influences.per_point;
    let mut fur = Fur {
        points: Vec::new(),
        widths: Vec::new(),
        curve_vertex_counts: Vec::new(),
        influences: Influences { per_point: k, joints: Vec::new(), weights: Vec::new() },
        shades: Vec::new(),
    };
    if triangles.is_empty() || coat.hairs == 0 {
        return fur;
    }
    let mut rng = seed.child("fur").rng();
    // The first guard hair rooted in a cell guides the others there: their tips gather to its.
    let cell = coat.length * 1.2;
    let mut guides: BTreeMap<[i32; 3], usize> = BTreeMap::new();
    for hair in 0..coat.hairs {
        let pick = rng.random::<f32>() * total;
        let (t, kind) = triangles[cumulative.partition_point(|&c| c < pick).min(triangles.len() - 1)];
        let (mut u, mut v) = (rng.random::<f32>(), rng.random::<f32>());
        if u + v > 1.0 {
            (u, v) = (1.0 - u, 1.0 - v);
        }
        let [a, b, c] = t.map(|i| surface.positions[i as usize]);
        let [na, nb, nc] = t.map(|i| surface.normals[i as usize]);
        let root = a + (b - a) * u + (c - a) * v;
        let normal = (na * (1.0 - u - v) + nb * u + nc * v).normalize_or(Vec3::Z);
        let (part_length, _, comb) = groom(kind);
        let under = (hair as f32 + 0.5) / coat.hairs as f32 <= coat.undercoat;
        // Longer along the top of the neck and back: a mane, where the coat is thickest.
        let mane = if matches!(kind, PartKind::Neck | PartKind::BodyQuadruped) {
            1.0 + 0.3 * ramp(normal.z, 0.6, 0.95)
        } else {
            1.0
        };
        let (length, width, lie) = if under {
            (0.45 * coat.length * part_length, 0.7 * coat.width, 0.92)
        } else {
            (coat.length * part_length * mane, coat.width, coat.lie)
        };
        let length = length * (0.7 + 0.6 * rng.random::<f32>());
        let along = (comb - normal * comb.dot(normal)).normalize_or(normal);
        let jitter = Vec2::new(rng.random::<f32>() - 0.5, rng.random::<f32>() - 0.5) * 0.3;
        let side = normal.cross(along).normalize_or(Vec3::Y);
        let first = fur.points.len();
        let mut p = root;
        for s in 0..POINTS_PER_HAIR {
            let f = s as f32 / (POINTS_PER_HAIR - 1) as f32;
            if s > 0 {
                // Out of the skin first, then lying down along the comb.
                let bend = lie * f;
                let dir = (normal * (1.0 - bend) + along * bend + side * jitter.x + normal * jitter.y).normalize();
                p += dir * length / (POINTS_PER_HAIR - 1) as f32;
            }
            fur.points.push(p);
            fur.widths.push(width * (1.0 - 0.8 * f));
        }
        if !under {
            let key = (root / cell).floor().as_ivec3().to_array();
            let guide = *guides.entry(key).or_insert(first);
            if guide != first {
                for s in 1..POINTS_PER_HAIR {
                    let f = s as f32 / (POINTS_PER_HAIR - 1) as f32;
                    let to = fur.points[guide + s];
                    fur.points[first + s] = fur.points[first + s].lerp(to, coat.clump * f);
                }
            }
        }
        // Countershading: lighter underneath, darker along the spine and down the legs.
        let pattern = 1.0 + 0.35 * ramp(-normal.z, 0.2, 0.8) - 0.18 * ramp(normal.z, 0.6, 0.95);
        let legs = if matches!(kind, PartKind::LegFront | PartKind::LegBack) { 0.85 } else { 1.0 };
        let depth = if under { 0.8 } else { 1.0 };
        fur.shades.push(pattern * legs * depth * (0.92 + 0.16 * rng.random::<f32>()));
        fur.curve_vertex_counts.push(POINTS_PER_HAIR as u32);
        // The root corner nearest the sample lends its influences to the whole hair.
        let nearest = t[if u + v < 0.5 {
            0
        } else if u > v {
            1
        } else {
            2
        }] as usize;
        for _ in 0..POINTS_PER_HAIR {
            fur.influences.joints.extend_from_slice(&surface.influences.joints[nearest * k..(nearest + 1) * k]);
            fur.influences.weights.extend_from_slice(&surface.influences.weights[nearest * k..(nearest + 1) * k]);
        }
    }
    fur
}

/// 0 at or below `lo`, 1 at or above `hi`, smooth between.
fn ramp(x: f32, lo: f32, hi: f32) -> f32 {
    let t = ((x - lo) / (hi - lo)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

#[cfg(test)]
mod tests {
    use strata_creatures::Genome;

    use super::*;

    fn deer() -> (Creature, Surface) {
        let template = Template::Herbivore;
        let params = strata_creatures::TemplateParams::defaults(template);
        let creature = Genome::sample(template, &params, Seed(4)).unwrap().build();
        let surface = Surface::refine(&creature, 2).unwrap();
        (creature, surface)
    }

    fn hair_lengths(fur: &Fur) -> Vec<f32> {
        fur.points.chunks(POINTS_PER_HAIR).map(|h| h.windows(2).map(|w| w[0].distance(w[1])).sum()).collect()
    }

    #[test]
    fn the_coat_is_groomed_by_part_with_an_undercoat_clumps_and_countershading() {
        let (creature, surface) = deer();
        let coat = Coat { hairs: 6000, ..coat_for(Template::Herbivore).unwrap() };
        let fur = grow(&surface, &creature, &coat, Seed(1));
        assert_eq!(fur.shades.len(), fur.curve_vertex_counts.len());
        let lengths = hair_lengths(&fur);
        // The undercoat's hairs are the finer ones.
        let is_guard =
            |f: &Fur| -> Vec<bool> { f.widths.chunks(POINTS_PER_HAIR).map(|w| w[0] > 0.85 * coat.width).collect() };
        let guard = is_guard(&fur);
        let under = guard.iter().filter(|g| !**g).count() as f32 / guard.len() as f32;
        assert!((0.3..0.4).contains(&under), "undercoat share {under}");
        // Roots: below the knee is leg, the top of the back is body.
        let roots: Vec<Vec3> = fur.points.chunks(POINTS_PER_HAIR).map(|h| h[0]).collect();
        let (lo, hi) = creature.bounds();
        let low = |p: &Vec3| p.z < lo.z + 0.2 * (hi.z - lo.z);
        let mean = |pick: &dyn Fn(usize) -> bool, of: &[f32]| {
            let v: Vec<f32> = (0..of.len()).filter(|&i| pick(i)).map(|i| of[i]).collect();
            v.iter().sum::<f32>() / v.len().max(1) as f32
        };
        let (legs, back) =
            (mean(&|i| low(&roots[i]), &lengths), mean(&|i| roots[i].z > hi.z - 0.3 * (hi.z - lo.z), &lengths));
        assert!(legs < 0.7 * back, "legs {legs} m, back {back} m");
        // The belly is lighter than the back (countershading): across the middle of the trunk,
        // above the legs, the lowest roots against the highest.
        let middle = |p: &Vec3| (p.x - 0.5 * (lo.x + hi.x)).abs() < 0.15 * (hi.x - lo.x);
        let top = roots.iter().filter(|p| middle(p)).map(|p| p.z).fold(f32::MIN, f32::max);
        let trunk = |p: &Vec3| middle(p) && p.z > 0.6 * top;
        let bottom = roots.iter().filter(|p| trunk(p)).map(|p| p.z).fold(f32::MAX, f32::min);
        let band = top - bottom;
        let belly = mean(&|i| trunk(&roots[i]) && roots[i].z < bottom + 0.15 * band, &fur.shades);
        let spine = mean(&|i| trunk(&roots[i]) && roots[i].z > top - 0.1 * band, &fur.shades);
        assert!(belly > spine * 1.2, "belly {belly}, spine {spine}");
        // Clumps: guard tips gather closer than their roots stand.
        let apart = grow(&surface, &creature, &Coat { clump: 0.0, ..coat }, Seed(1));
        // The median distance from a guard hair's tip to the nearest other guard tip.
        let nearest_tip = |f: &Fur| {
            let guard = is_guard(f);
            let tips: Vec<Vec3> = f
                .points
                .chunks(POINTS_PER_HAIR)
                .zip(&guard)
                .filter(|(_, g)| **g)
                .map(|(h, _)| h[POINTS_PER_HAIR - 1])
                .collect();
            let mut d: Vec<f32> = (0..tips.len())
                .map(|i| {
                    (0..tips.len()).filter(|&j| j != i).map(|j| tips[i].distance(tips[j])).fold(f32::MAX, f32::min)
                })
                .collect();
            d.sort_by(f32::total_cmp);
            d[d.len() / 2]
        };
        let (gathered, loose) = (nearest_tip(&fur), nearest_tip(&apart));
        assert!(gathered < 0.8 * loose, "clumped tips {gathered} m apart, loose {loose} m");
    }
}
