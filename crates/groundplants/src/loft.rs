//! Closed bodies from rings of vertices: lofts, sweeps along a path and surfaces of
//! revolution. Every body here is one surface: rings share their seam vertex and ends are
//! closed by a pole, so the mesh is an oriented manifold with no open edge where both poles
//! are given.

use glam::{Vec2, Vec3};
use strata_mesh::TriMesh;
pub use strata_plants::geom::loft;

/// A frame across a path: two unit normals (`side`, and `up = tangent x side`), carried by
/// parallel transport so swept sections do not twist.
#[derive(Clone, Copy, Debug)]
pub struct Frame {
    pub side: Vec3,
    pub up: Vec3,
}

/// Parallel-transport frames along `path`, the first `side` as close to `first_side` as the
/// first tangent allows.
pub fn frames(path: &[Vec3], first_side: Vec3) -> Vec<Frame> {
    let n = path.len();
    let mut side = first_side;
    (0..n)
        .map(|i| {
            let (a, b) = (path[i.saturating_sub(1)], path[(i + 1).min(n - 1)]);
            let tangent = (b - a).try_normalize().unwrap_or(Vec3::Z);
            side = (side - tangent * side.dot(tangent))
                .try_normalize()
                .unwrap_or_else(|| tangent.any_orthonormal_vector());
            Frame { side, up: tangent.cross(side) }
        })
        .collect()
}

/// A closed body swept along `path`: at point `i` a ring of `around` vertices at offsets
/// `section(i, angle)` (x along the frame's side, y along its up; counter-clockwise), with a
/// pole at each end (`start`, `end`). Ring `i`, vertex `k` is vertex `i * around + k`.
pub fn sweep(
    path: &[Vec3],
    first_side: Vec3,
    around: u32,
    section: impl Fn(usize, f32) -> Vec2,
    start: Vec3,
    end: Vec3,
) -> TriMesh {
    let frames = frames(path, first_side);
    let rings: Vec<Vec<Vec3>> = path
        .iter()
        .zip(&frames)
        .enumerate()
        .map(|(i, (&p, f))| {
            (0..around)
                .map(|k| {
                    let angle = std::f32::consts::TAU * k as f32 / around as f32;
                    let o = section(i, angle);
                    p + f.side * o.x + f.up * o.y
                })
                .collect()
        })
        .collect();
    loft(&rings, Some(start), Some(end))
}

/// A surface of revolution about z: `profile` points (radius, height) become rings of
/// `around` vertices, each radius scaled by `shape(ring, angle)` (grooves, lobes, bumps).
/// The profile runs from `bottom` to `top` (poles on the axis at those heights, or an open
/// rim where `None`); ordered so that the surface faces away from the axis.
pub fn revolve(
    profile: &[Vec2],
    around: u32,
    shape: impl Fn(usize, f32) -> f32,
    bottom: Option<f32>,
    top: Option<f32>,
) -> TriMesh {
    let rings: Vec<Vec<Vec3>> = profile
        .iter()
        .enumerate()
        .map(|(i, p)| {
            (0..around)
                .map(|k| {
                    let angle = std::f32::consts::TAU * k as f32 / around as f32;
                    let r = p.x * shape(i, angle);
                    Vec3::new(r * libm::cosf(angle), r * libm::sinf(angle), p.y)
                })
                .collect()
        })
        .collect();
    loft(&rings, bottom.map(|z| Vec3::new(0.0, 0.0, z)), top.map(|z| Vec3::new(0.0, 0.0, z)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_revolved_ball_is_closed_and_faces_out() {
        let profile: Vec<Vec2> = (1..8)
            .map(|i| {
                let a = std::f32::consts::PI * i as f32 / 8.0;
                Vec2::new(libm::sinf(a), -libm::cosf(a))
            })
            .collect();
        let ball = revolve(&profile, 12, |_, _| 1.0, Some(-1.0), Some(1.0));
        ball.check().unwrap();
        ball.check_manifold().unwrap();
        assert_eq!(ball.open_edge_count(), 0);
        let outward = ball.positions.iter().zip(&ball.normals).all(|(p, n)| p.dot(*n) > 0.0);
        assert!(outward, "normals point inward");
    }

    #[test]
    fn a_sweep_is_closed_and_faces_out() {
        let path: Vec<Vec3> = (0..6).map(|i| Vec3::new(0.0, 0.0, i as f32 * 0.2)).collect();
        let body =
            sweep(&path, Vec3::X, 8, |_, a| Vec2::new(libm::cosf(a), libm::sinf(a)) * 0.3, Vec3::ZERO, Vec3::Z * 1.2);
        body.check_manifold().unwrap();
        assert_eq!(body.open_edge_count(), 0);
        let centre = Vec3::new(0.0, 0.0, 0.5);
        let outward = body.positions.iter().zip(&body.normals).filter(|(p, n)| (**p - centre).dot(**n) > 0.0).count();
        assert_eq!(outward, body.positions.len());
    }
}
