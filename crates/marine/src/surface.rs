//! Surfaces from grids of points: open sheets (blades, fronds) and closed lofts through
//! rings (snail whorls, jellyfish bells), turned to face outward; the bend that leans a
//! body toward the current.

use glam::{Vec2, Vec3};
use strata_mesh::TriMesh;

/// An open grid surface of `rows` by `cols` points (both at least 2) at `point(i, j)`, with
/// texture coordinates `uv(i, j)`. Normals follow the winding: `(i, j) -> (i, j + 1) ->
/// (i + 1, j)` is counter-clockwise seen from the front.
pub fn sheet(
    rows: usize,
    cols: usize,
    point: impl Fn(usize, usize) -> Vec3,
    uv: impl Fn(usize, usize) -> Vec2,
) -> TriMesh {
    let (rows, cols) = (rows.max(2), cols.max(2));
    let mut mesh = TriMesh::default();
    for i in 0..rows {
        for j in 0..cols {
            mesh.positions.push(point(i, j));
            mesh.uvs.push(uv(i, j));
        }
    }
    let at = |i: usize, j: usize| (i * cols + j) as u32;
    for i in 0..rows - 1 {
        for j in 0..cols - 1 {
            mesh.triangles.push([at(i, j), at(i, j + 1), at(i + 1, j + 1)]);
            mesh.triangles.push([at(i, j), at(i + 1, j + 1), at(i + 1, j)]);
        }
    }
    finish_open(mesh)
}

/// A strip along the midrib `spine` (at least 2 points): `across` points (at least 2) from
/// edge to edge, `half_width(s)` either side across `side_of(s, tangent)` (s in 0..1 along),
/// each point lifted off the strip's plane by `lift(s, x)` (x in -1..1 across). UVs: u
/// across, v along, both 0..1. Blades, fronds and ribbons are strips.
pub fn strip(
    spine: &[Vec3],
    side_of: impl Fn(f32, Vec3) -> Vec3,
    half_width: impl Fn(f32) -> f32,
    lift: impl Fn(f32, f32) -> f32,
    across: usize,
) -> TriMesh {
    let (along, across) = (spine.len(), across.max(2));
    let last = along.saturating_sub(1).max(1);
    let frame = |i: usize| {
        let (a, b) = (spine[i.saturating_sub(1)], spine[(i + 1).min(last)]);
        let tangent = (b - a).try_normalize().unwrap_or(Vec3::Z);
        let side = side_of(i as f32 / last as f32, tangent);
        (side, side.cross(tangent).try_normalize().unwrap_or(Vec3::Z))
    };
    sheet(
        along,
        across,
        |i, j| {
            let (s, x) = (i as f32 / last as f32, 2.0 * j as f32 / (across - 1) as f32 - 1.0);
            let (side, normal) = frame(i);
            spine[i] + side * (x * half_width(s)) + normal * lift(s, x)
        },
        |i, j| Vec2::new(j as f32 / (across - 1) as f32, i as f32 / last as f32),
    )
}

/// Drops degenerate faces (pointed tips) and computes normals.
fn finish_open(mut mesh: TriMesh) -> TriMesh {
    strata_plants::geom::drop_degenerate(&mut mesh);
    mesh.compute_normals();
    mesh
}

/// A texture coordinate around a closed loop that needs no seam: 0 at the loop's first
/// vertex, 1 half way round, back to 0 (a closed body keeps its vertices shared).
pub fn folded(k: usize, n: usize) -> f32 {
    1.0 - (1.0 - 2.0 * k as f32 / n as f32).abs()
}

/// Joins `rings` (each the same number of vertices, at least 3) into one surface, closing
/// the first ring with a fan to `start` and the last with a fan to `end` where given (both
/// given: a closed manifold). Texture coordinates: `u[i]` along (one per ring), [`folded`]
/// around. The result faces outward (by its signed volume) and has normals.
pub fn loft(rings: &[Vec<Vec3>], u: &[f32], start: Option<Vec3>, end: Option<Vec3>) -> TriMesh {
    assert_eq!(rings.len(), u.len(), "one u per ring");
    // The plants' loft, whose vertices are the rings in order, then the start and end poles.
    let mut mesh = strata_plants::geom::loft(rings, start, end);
    mesh.uvs = rings
        .iter()
        .zip(u)
        .flat_map(|(ring, &u)| (0..ring.len()).map(move |k| Vec2::new(u, folded(k, ring.len()))))
        .collect();
    if !rings.is_empty() {
        mesh.uvs.extend(start.map(|_| Vec2::new(u[0], 0.5)));
        mesh.uvs.extend(end.map(|_| Vec2::new(u[u.len() - 1], 0.5)));
    }
    face_outward(&mut mesh);
    mesh
}

/// Turns a closed (or nearly closed) mesh inside out when its signed volume is negative,
/// then computes its normals.
pub fn face_outward(mesh: &mut TriMesh) {
    let volume: f32 = mesh
        .triangles
        .iter()
        .map(|&[a, b, c]| {
            let (pa, pb, pc) = (mesh.positions[a as usize], mesh.positions[b as usize], mesh.positions[c as usize]);
            pa.dot(pb.cross(pc))
        })
        .sum();
    if volume < 0.0 {
        flip(mesh);
    }
    mesh.compute_normals();
}

/// Reverses every triangle's winding (a mirrored copy faces the right way again).
pub fn flip(mesh: &mut TriMesh) {
    for t in &mut mesh.triangles {
        t.swap(1, 2);
    }
}

/// Bends `mesh` about the ground toward the horizontal unit `heading` (Blender's simple
/// bend deform): a point at height `height` turns by `angle`, lower points proportionally
/// less, so an upright body curves over into the current along an arc.
pub fn bend_toward(mesh: &mut TriMesh, heading: Vec3, angle: f32, height: f32) {
    if angle.abs() < 1e-4 || height <= 0.0 {
        return;
    }
    let radius = height / angle;
    for p in &mut mesh.positions {
        let along = p.dot(heading);
        let turn = angle * p.z / height;
        let (s, c) = libm::sincosf(turn);
        let bent_along = radius - (radius - along) * c;
        *p += heading * (bent_along - along) + Vec3::Z * ((radius - along) * s - p.z);
    }
    mesh.compute_normals();
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_capped_loft_is_closed_and_faces_outward() {
        let ring = |z: f32, r: f32| -> Vec<Vec3> {
            (0..8).map(|k| Vec3::new(r * libm::cosf(k as f32 * 0.785), r * libm::sinf(k as f32 * 0.785), z)).collect()
        };
        let rings = vec![ring(0.0, 1.0), ring(1.0, 1.0)];
        // Built clockwise on purpose: the loft must turn it outward.
        let rings: Vec<Vec<Vec3>> = rings.into_iter().map(|r| r.into_iter().rev().collect()).collect();
        let mesh = loft(&rings, &[0.0, 1.0], Some(Vec3::new(0.0, 0.0, -0.5)), Some(Vec3::new(0.0, 0.0, 1.5)));
        mesh.check().unwrap();
        mesh.check_manifold().unwrap();
        assert_eq!(mesh.open_edge_count(), 0);
        let n = mesh.normals[0];
        assert!(n.dot(mesh.positions[0].with_z(0.0)) > 0.0, "normals point inward");
    }

    #[test]
    fn a_bend_keeps_the_base_and_leans_the_top() {
        let mut mesh =
            sheet(5, 2, |i, j| Vec3::new(0.1 * j as f32, 0.0, i as f32 * 0.25), |i, j| Vec2::new(j as f32, i as f32));
        bend_toward(&mut mesh, Vec3::X, 0.8, 1.0);
        assert!(mesh.positions[0].abs_diff_eq(Vec3::ZERO, 1e-6));
        let top = mesh.positions[8];
        assert!(top.x > 0.2 && top.z < 1.0, "{top}");
        // An arc keeps lengths along the bend.
        assert!((top.length() - 2.0 * (1.0 / 0.8) * libm::sinf(0.4)).abs() < 1e-3);
    }
}
