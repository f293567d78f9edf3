//! Coral tentacles (polyps): small, low-poly branching tubes scattered over a coral body's
//! top-facing or outermost faces at a minimum distance from each other, each grown outward
//! along the surface normal. Any coral's body can carry them.

use std::collections::BTreeMap;
use std::f32::consts::TAU;

use glam::{Quat, Vec3};
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::Params;
use strata_mesh::TriMesh;
use strata_plants::skeleton::perpendiculars;
use strata_plants::{Detail, geom};

use super::random::{between, signed, unit};
use super::sweep::closed_tube;

/// Most tentacles on one coral at Near (a bound on any density); Far keeps one in four.
const MOST: usize = 240;

/// Tentacle colours (linear albedo): cream, fluorescent green, lavender, pale pink.
const COLORS: [Vec3; 4] =
    [Vec3::new(0.66, 0.58, 0.42), Vec3::new(0.28, 0.52, 0.2), Vec3::new(0.42, 0.3, 0.52), Vec3::new(0.68, 0.36, 0.4)];

/// The `tentacles` section of a coral's parameters, after Infinigen's Coral Tentacles.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
pub struct TentacleParams {
    /// least distance between two tentacles' roots, metres
    #[param(range = 0.004..=0.05, default = 0.012, unit = "m")]
    pub min_distance: f64,
    /// faces within this angle of straight up carry tentacles, radians
    #[param(range = 0.0..=3.2, default = 0.9, unit = "rad")]
    pub z_angle_threshold: f64,
    /// faces at least this fraction of the body's reach from its axis carry tentacles
    #[param(range = 0.0..=1.0, default = 0.7)]
    pub radius_threshold: f64,
    /// tentacles per square metre of eligible surface (0: none)
    #[param(range = 0.0..=4000.0, default = 900.0)]
    pub density: f64,
    /// side branches of each tentacle (none at Far)
    #[param(range = 0..=4, default = 2)]
    pub branch_count: i64,
    /// length of a tentacle's stem, metres
    #[param(range = 0.002..=0.03, default = 0.008, unit = "m")]
    pub branch_length: f64,
    /// tentacle colour: cream, green, lavender, pale pink
    #[param(range = 0..=3, default = 0)]
    pub color: i64,
}

impl TentacleParams {
    /// No tentacles at all.
    pub fn none() -> TentacleParams {
        TentacleParams { density: 0.0, ..TentacleParams::default() }
    }
}

/// Where a tentacle grows: a point on the body's surface and the face's outward normal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Site {
    pub at: Vec3,
    pub normal: Vec3,
}

/// The roots of the tentacles over `body`: points on eligible faces (top-facing, or far
/// from the body's vertical axis), thrown at random by area and kept only at least
/// `min_distance` from every root kept before. Far keeps the first quarter.
pub fn sites(body: &TriMesh, p: &TentacleParams, seed: Seed, detail: Detail) -> Vec<Site> {
    let p = &p.clamped();
    let min_distance = p.min_distance as f32;
    let min_cos = libm::cosf(p.z_angle_threshold as f32);
    let radius_threshold = p.radius_threshold as f32;
    let reach = body.positions.iter().map(|q| q.truncate().length()).fold(0.0f32, f32::max);
    // Eligible faces with their cumulative area, for draws proportional to area.
    let mut faces: Vec<(usize, Vec3, f32)> = Vec::new();
    let mut total = 0.0f32;
    for (f, &[a, b, c]) in body.triangles.iter().enumerate() {
        let (pa, pb, pc) = (body.positions[a as usize], body.positions[b as usize], body.positions[c as usize]);
        let cross = (pb - pa).cross(pc - pa);
        let (Some(normal), area) = (cross.try_normalize(), 0.5 * cross.length()) else { continue };
        let centre = (pa + pb + pc) / 3.0;
        if normal.z >= min_cos || centre.truncate().length() >= radius_threshold * reach {
            total += area;
            faces.push((f, normal, total));
        }
    }
    let wanted = ((p.density as f32 * total) as usize).min(MOST);
    let mut rng = seed.child("sites").rng();
    let mut kept: Vec<Site> = Vec::new();
    // Roots by cell of side `min_distance`: a rival can only be in the 27 cells around.
    let cell = |q: Vec3| (q / min_distance).floor().as_ivec3();
    let mut grid: BTreeMap<[i32; 3], Vec<usize>> = BTreeMap::new();
    for _ in 0..wanted * 10 {
        if kept.len() >= wanted {
            break;
        }
        let pick = unit(&mut rng) * total;
        let k = faces.partition_point(|&(_, _, upto)| upto < pick).min(faces.len() - 1);
        let (f, normal, _) = faces[k];
        let [a, b, c] = body.triangles[f].map(|i| body.positions[i as usize]);
        let (mut u, mut v) = (unit(&mut rng), unit(&mut rng));
        if u + v > 1.0 {
            (u, v) = (1.0 - u, 1.0 - v);
        }
        let at = a + (b - a) * u + (c - a) * v;
        let home = cell(at);
        let crowded = (-1..=1).any(|dx| {
            (-1..=1).any(|dy| {
                (-1..=1).any(|dz| {
                    let near = grid.get(&[home.x + dx, home.y + dy, home.z + dz]);
                    near.is_some_and(|ids| ids.iter().any(|&i| kept[i].at.distance(at) < min_distance))
                })
            })
        });
        if !crowded {
            grid.entry(home.to_array()).or_default().push(kept.len());
            kept.push(Site { at, normal });
        }
    }
    if detail == Detail::Far {
        kept.truncate(kept.len().div_ceil(4));
    }
    kept
}

/// The tentacles over `body`, painted in their colour: each a stem along its site's normal
/// (bent a little at random) with side branches at Near; empty when the density is zero.
pub fn tentacles(body: &TriMesh, p: &TentacleParams, seed: Seed, detail: Detail) -> TriMesh {
    let p = &p.clamped();
    let length = p.branch_length as f32;
    let branches = if detail == Detail::Near { p.branch_count as u32 } else { 0 };
    let color = COLORS[p.color as u32 as usize];
    let (sides, stem_points) = match detail {
        Detail::Near => (4, 3),
        Detail::Far => (3, 2),
    };
    let mut mesh = TriMesh::default();
    for (i, site) in sites(body, p, seed, detail).iter().enumerate() {
        let mut rng = seed.child("tentacle").index(i as u64).rng();
        let random = Vec3::new(signed(&mut rng), signed(&mut rng), signed(&mut rng));
        let dir = (site.normal + 0.35 * random).try_normalize().unwrap_or(site.normal);
        let size = length * between(&mut rng, 0.75, 1.25);
        let radius = 0.12 * size;
        // The root sinks a little so the stem's base is hidden in the body.
        let root = site.at - site.normal * 0.5 * radius;
        let stem: Vec<Vec3> =
            (0..stem_points).map(|k| root + dir * size * k as f32 / (stem_points - 1) as f32).collect();
        let radii: Vec<f32> =
            (0..stem_points).map(|k| radius * (1.0 - 0.5 * k as f32 / (stem_points - 1) as f32)).collect();
        geom::append(&mut mesh, &closed_tube(&stem, &radii, sides));
        let (side, _) = perpendiculars(dir);
        for b in 0..branches {
            let from = root + dir * size * between(&mut rng, 0.35, 0.8);
            let around = Quat::from_axis_angle(dir, TAU * (b as f32 + unit(&mut rng)) / branches as f32);
            let out = (dir + around * side * 1.2).normalize();
            let twig = [from, from + out * 0.5 * size];
            geom::append(&mut mesh, &closed_tube(&twig, &[0.6 * radius, 0.35 * radius], sides));
        }
        let shade = color * between(&mut rng, 0.85, 1.1);
        mesh.colors.resize(mesh.positions.len(), shade.min(Vec3::ONE));
    }
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A squat cylinder standing on the origin: top-facing and outermost faces both.
    fn body() -> TriMesh {
        let path: Vec<Vec3> = (0..6).map(|i| Vec3::Z * 0.03 * i as f32).collect();
        let mut mesh = closed_tube(&path, &[0.08; 6], 24);
        mesh.compute_normals();
        mesh
    }

    /// Distance from `q` to triangle `abc` (Ericson's closest-point test).
    fn distance_to_triangle(q: Vec3, a: Vec3, b: Vec3, c: Vec3) -> f32 {
        let (ab, ac, ap) = (b - a, c - a, q - a);
        let (d1, d2) = (ab.dot(ap), ac.dot(ap));
        if d1 <= 0.0 && d2 <= 0.0 {
            return q.distance(a);
        }
        let bp = q - b;
        let (d3, d4) = (ab.dot(bp), ac.dot(bp));
        if d3 >= 0.0 && d4 <= d3 {
            return q.distance(b);
        }
        let vc = d1 * d4 - d3 * d2;
        if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
            return q.distance(a + ab * (d1 / (d1 - d3)));
        }
        let cp = q - c;
        let (d5, d6) = (ab.dot(cp), ac.dot(cp));
        if d6 >= 0.0 && d5 <= d6 {
            return q.distance(c);
        }
        let vb = d5 * d2 - d1 * d6;
        if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
            return q.distance(a + ac * (d2 / (d2 - d6)));
        }
        let va = d3 * d6 - d5 * d4;
        if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
            return q.distance(b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))));
        }
        let denom = 1.0 / (va + vb + vc);
        q.distance(a + ab * (vb * denom) + ac * (vc * denom))
    }

    fn distance_to_surface(q: Vec3, mesh: &TriMesh) -> f32 {
        mesh.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
                distance_to_triangle(q, a, b, c)
            })
            .fold(f32::INFINITY, f32::min)
    }

    #[test]
    fn tentacles_sit_on_the_body_and_keep_their_distance() {
        let body = body();
        for (seed, min_distance) in [(1, 0.008), (2, 0.015), (3, 0.03)] {
            let p = TentacleParams { min_distance, density: 3000.0, ..TentacleParams::default() };
            let roots = sites(&body, &p, Seed(seed), Detail::Near);
            assert!(roots.len() > 10, "{} roots", roots.len());
            for (i, a) in roots.iter().enumerate() {
                assert!(distance_to_surface(a.at, &body) < 1e-5, "root {i} off the surface");
                for b in &roots[i + 1..] {
                    assert!(a.at.distance(b.at) >= min_distance as f32, "roots closer than {min_distance}");
                }
            }
            // Every tentacle vertex is near a root: the tentacles grow from the roots.
            let mesh = tentacles(&body, &p, Seed(seed), Detail::Near);
            // A stem reaches at most 1.25 lengths; a branch starts at most 0.8 up it and is half a stem long.
            let reach = (1.25 * (0.8 + 0.5) + 0.2) * p.branch_length as f32;
            assert!(mesh.positions.iter().all(|q| roots.iter().any(|r| r.at.distance(*q) < reach)));
        }
    }

    #[test]
    fn tentacles_are_valid_closed_and_deterministic() {
        let body = body();
        let p = TentacleParams::default();
        for detail in Detail::ALL {
            let mesh = tentacles(&body, &p, Seed(4), detail);
            mesh.check().unwrap();
            mesh.check_manifold().unwrap();
            assert_eq!(mesh.open_edge_count(), 0);
            assert_eq!(mesh.colors.len(), mesh.positions.len());
            assert_eq!(mesh, tentacles(&body, &p, Seed(4), detail));
            assert_ne!(mesh, tentacles(&body, &p, Seed(5), detail));
        }
        let near = tentacles(&body, &p, Seed(4), Detail::Near).triangle_count();
        let far = tentacles(&body, &p, Seed(4), Detail::Far).triangle_count();
        assert!(far * 4 <= near, "far {far} near {near}");
    }

    #[test]
    fn thresholds_choose_the_faces() {
        let body = body();
        // Only faces near straight up: every root on the top cap.
        let top = TentacleParams { z_angle_threshold: 0.5, radius_threshold: 1.0, ..TentacleParams::default() };
        let roots = sites(&body, &top, Seed(7), Detail::Near);
        assert!(!roots.is_empty() && roots.iter().all(|s| s.normal.z >= libm::cosf(0.5)));
        // Only the outermost faces: the cylinder's side, nothing on top.
        let side = TentacleParams { z_angle_threshold: 0.0, radius_threshold: 0.99, ..TentacleParams::default() };
        let roots = sites(&body, &side, Seed(7), Detail::Near);
        assert!(!roots.is_empty() && roots.iter().all(|s| s.normal.z.abs() < 0.5));
        // Density zero: none.
        assert!(tentacles(&body, &TentacleParams::none(), Seed(7), Detail::Near).positions.is_empty());
    }
}
