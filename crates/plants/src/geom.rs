//! Shared building blocks of plant geometry: tubes swept along paths (branches, stems,
//! stalks), ribbons (blades, leaves folded along a midrib), closed lofts through rings, meshes
//! merged and moved.

use glam::{Affine3A, Vec2, Vec3};
use strata_mesh::TriMesh;

/// A frame perpendicular to `tangent`, carried from `previous` by the smallest rotation
/// (parallel transport), so swept tubes do not twist.
fn transport(previous: Vec3, tangent: Vec3) -> Vec3 {
    let side = previous - tangent * previous.dot(tangent);
    side.try_normalize().unwrap_or_else(|| tangent.any_orthonormal_vector())
}

/// Unit tangents along a polyline (central differences; ends one-sided).
fn tangents(path: &[Vec3]) -> Vec<Vec3> {
    let n = path.len();
    (0..n)
        .map(|i| {
            let (a, b) = (path[i.saturating_sub(1)], path[(i + 1).min(n - 1)]);
            (b - a).try_normalize().unwrap_or(Vec3::Z)
        })
        .collect()
}

/// A tube swept along `path` with radius `radii[i]` at each point and `sides` vertices per
/// ring, closed by a cap at the tip when `cap_tip` (the base is left open: it sits in a
/// parent or in the ground). UVs are in metres: u around the circumference, v along the
/// path, so bark tiles at one world scale on thick and thin branches alike. Vertex normals
/// point outward. Paths with fewer than two points give an empty mesh.
pub fn tube(path: &[Vec3], radii: &[f32], sides: u32, cap_tip: bool) -> TriMesh {
    assert_eq!(path.len(), radii.len(), "one radius per path point");
    let mut mesh = TriMesh::default();
    if path.len() < 2 {
        return mesh;
    }
    let sides = sides.max(3);
    let tangents = tangents(path);
    let mut side = tangents[0].any_orthonormal_vector();
    let mut along = 0.0f32;
    for (i, (&p, &t)) in path.iter().zip(&tangents).enumerate() {
        side = transport(side, t);
        let up = t.cross(side);
        if i > 0 {
            along += p.distance(path[i - 1]);
        }
        let r = radii[i].max(1e-5);
        for k in 0..=sides {
            let a = std::f32::consts::TAU * k as f32 / sides as f32;
            let (s, c) = libm::sincosf(a);
            let n = side * c + up * s;
            mesh.positions.push(p + n * r);
            mesh.normals.push(n);
            mesh.uvs.push(Vec2::new(a * r, along));
        }
    }
    let ring = sides + 1;
    for i in 0..path.len() as u32 - 1 {
        for k in 0..sides {
            let (a, b) = (i * ring + k, i * ring + k + 1);
            let (c, d) = (a + ring, b + ring);
            mesh.triangles.push([a, b, d]);
            mesh.triangles.push([a, d, c]);
        }
    }
    if cap_tip {
        let last = path.len() - 1;
        let centre = mesh.positions.len() as u32;
        mesh.positions.push(path[last] + tangents[last] * radii[last].max(1e-5) * 0.5);
        mesh.normals.push(tangents[last]);
        mesh.uvs.push(Vec2::new(0.0, along));
        let base = last as u32 * ring;
        for k in 0..sides {
            mesh.triangles.push([base + k, base + k + 1, centre]);
        }
    }
    mesh
}

/// A ribbon along `path`: at each point a cross-section of `width(t)` (t in 0..1 along the
/// path) across `side_of(t)`, folded up by `fold` (radians, each half turned up about the
/// midrib: a V-section), with `across` quads from edge to edge. UVs: u across 0..1, v along
/// 0..1. Normals follow the surface (up = the side's cross with the tangent). A zero width
/// at an end gives a pointed tip.
pub fn ribbon(
    path: &[Vec3],
    width: impl Fn(f32) -> f32,
    side_of: impl Fn(f32) -> Vec3,
    fold: f32,
    across: u32,
) -> TriMesh {
    let mut mesh = TriMesh::default();
    if path.len() < 2 {
        return mesh;
    }
    let across = across.max(1);
    let tangents = tangents(path);
    let last = (path.len() - 1) as f32;
    for (i, (&p, &t)) in path.iter().zip(&tangents).enumerate() {
        let f = i as f32 / last;
        let side = transport(side_of(f), t);
        let normal = t.cross(side).try_normalize().unwrap_or(Vec3::Z);
        let half = 0.5 * width(f).max(0.0);
        for k in 0..=across {
            let s = k as f32 / across as f32 * 2.0 - 1.0;
            // Each half rises by |s| * sin(fold): the midrib stays lowest.
            let lift = s.abs() * half * libm::sinf(fold);
            let reach = s * half * libm::cosf(fold);
            mesh.positions.push(p + side * reach + normal * lift);
            mesh.uvs.push(Vec2::new((s + 1.0) * 0.5, f));
        }
    }
    let row = across + 1;
    for i in 0..path.len() as u32 - 1 {
        for k in 0..across {
            let (a, b) = (i * row + k, i * row + k + 1);
            let (c, d) = (a + row, b + row);
            mesh.triangles.push([a, b, d]);
            mesh.triangles.push([a, d, c]);
        }
    }
    drop_degenerate(&mut mesh);
    mesh.compute_normals();
    mesh
}

/// Removes triangles with a repeated vertex or (near) zero area, such as those at a
/// ribbon's pointed tip. Vertices stay, so indices into them stay valid.
pub fn drop_degenerate(mesh: &mut TriMesh) {
    let positions = &mesh.positions;
    mesh.triangles.retain(|&[a, b, c]| {
        let (pa, pb, pc) = (positions[a as usize], positions[b as usize], positions[c as usize]);
        a != b && b != c && a != c && (pb - pa).cross(pc - pa).length_squared() > 1e-18
    });
}

/// Appends `other` to `mesh`. Per-vertex arrays are kept where both meshes have them (or
/// `mesh` is still empty), and dropped otherwise, so the result always passes `check`.
pub fn append(mesh: &mut TriMesh, other: &TriMesh) {
    // An empty mesh adds nothing, and must not make the arrays it lacks look missing.
    if other.positions.is_empty() {
        return;
    }
    let offset = mesh.positions.len() as u32;
    let fresh = mesh.positions.is_empty();
    let keep = |mine: usize, theirs: usize| fresh || (mine > 0 && theirs > 0);
    let (normals, colors, uvs) = (
        keep(mesh.normals.len(), other.normals.len()),
        keep(mesh.colors.len(), other.colors.len()),
        keep(mesh.uvs.len(), other.uvs.len()),
    );
    mesh.positions.extend_from_slice(&other.positions);
    mesh.triangles.extend(other.triangles.iter().map(|t| t.map(|i| i + offset)));
    if normals {
        mesh.normals.extend_from_slice(&other.normals)
    } else {
        mesh.normals.clear()
    }
    if colors {
        mesh.colors.extend_from_slice(&other.colors)
    } else {
        mesh.colors.clear()
    }
    if uvs {
        mesh.uvs.extend_from_slice(&other.uvs)
    } else {
        mesh.uvs.clear()
    }
    if fresh {
        mesh.attributes = other.attributes.clone();
    } else if mesh.attributes.iter().map(|(n, _)| n).eq(other.attributes.iter().map(|(n, _)| n)) {
        for ((_, mine), (_, theirs)) in mesh.attributes.iter_mut().zip(&other.attributes) {
            mine.extend_from_slice(theirs);
        }
    } else {
        mesh.attributes.clear();
    }
}

/// `mesh` moved by `to`: positions transformed, normals rotated (and renormalised).
pub fn transformed(mesh: &TriMesh, to: Affine3A) -> TriMesh {
    let mut out = mesh.clone();
    for p in &mut out.positions {
        *p = to.transform_point3(*p);
    }
    let normal_matrix = to.matrix3.inverse().transpose();
    for n in &mut out.normals {
        *n = Vec3::from(normal_matrix * glam::Vec3A::from(*n)).try_normalize().unwrap_or(Vec3::Z);
    }
    out
}

/// Sets every vertex's colour to `color` (the base albedo a part is varied from).
pub fn paint(mesh: &mut TriMesh, color: Vec3) {
    mesh.colors = vec![color; mesh.positions.len()];
}

/// Joins `rings` (each the same number of vertices, counter-clockwise about the direction
/// from one ring to the next) into a surface facing outward, closing the first ring with a
/// fan to `start` and the last with a fan to `end` where given.
pub fn loft(rings: &[Vec<Vec3>], start: Option<Vec3>, end: Option<Vec3>) -> TriMesh {
    let mut mesh = TriMesh::default();
    let Some(first) = rings.first() else { return mesh };
    let n = first.len() as u32;
    assert!(n >= 3 && rings.iter().all(|r| r.len() as u32 == n), "rings of one length, at least 3");
    for ring in rings {
        mesh.positions.extend_from_slice(ring);
    }
    let next = |k: u32| (k + 1) % n;
    for i in 0..rings.len() as u32 - 1 {
        for k in 0..n {
            let (a, b) = (i * n + k, i * n + next(k));
            let (c, d) = (a + n, b + n);
            mesh.triangles.push([a, b, d]);
            mesh.triangles.push([a, d, c]);
        }
    }
    if let Some(pole) = start {
        let p = mesh.positions.len() as u32;
        mesh.positions.push(pole);
        mesh.triangles.extend((0..n).map(|k| [p, next(k), k]));
    }
    if let Some(pole) = end {
        let p = mesh.positions.len() as u32;
        mesh.positions.push(pole);
        let base = (rings.len() as u32 - 1) * n;
        mesh.triangles.extend((0..n).map(|k| [base + k, base + next(k), p]));
    }
    mesh.compute_normals();
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_tube_is_valid_and_its_radius_holds() {
        let path: Vec<Vec3> = (0..6).map(|i| Vec3::new(0.1 * i as f32, 0.0, i as f32)).collect();
        let radii: Vec<f32> = (0..6).map(|i| 0.5 - 0.05 * i as f32).collect();
        let tube = tube(&path, &radii, 8, true);
        tube.check().unwrap();
        tube.check_manifold().unwrap();
        // Every ring vertex lies at its radius from its path point.
        for (i, p) in path.iter().enumerate() {
            for k in 0..9 {
                let v = tube.positions[i * 9 + k];
                assert!((v.distance(*p) - radii[i]).abs() < 1e-4);
            }
        }
        // Outward normals: the first triangle faces away from the axis.
        let [a, b, c] = tube.triangles[0].map(|i| tube.positions[i as usize]);
        let n = (b - a).cross(c - a);
        assert!(n.dot(a - path[0]) > 0.0, "inward winding");
    }

    #[test]
    fn a_pointed_ribbon_has_no_degenerate_faces() {
        let path: Vec<Vec3> = (0..8).map(|i| Vec3::new(0.0, 0.0, 0.1 * i as f32)).collect();
        let blade = ribbon(&path, |t| 0.02 * (1.0 - t), |_| Vec3::X, 0.3, 2);
        blade.check().unwrap();
        blade.check_manifold().unwrap();
        assert!(blade.triangles.len() < 7 * 4, "the tip row is dropped");
        assert_eq!(blade.uvs.len(), blade.positions.len());
    }

    #[test]
    fn append_keeps_indices_and_shared_arrays() {
        let a = tube(&[Vec3::ZERO, Vec3::Z], &[0.1, 0.1], 4, false);
        let mut m = a.clone();
        append(&mut m, &a);
        m.check().unwrap();
        assert_eq!(m.triangles.len(), 2 * a.triangles.len());
        assert_eq!(m.uvs.len(), m.positions.len());
    }
}
