//! Closed tubes: the shared swept tube with its texture seam welded and its base capped, so
//! that a branch is a closed, manifold solid however its tubes overlap.

use glam::Vec3;
use strata_mesh::TriMesh;
use strata_plants::geom;

/// A tube along `path` (radius `radii[i]` at each point, `sides` around), capped at both
/// ends and closed along its seam. Fewer than two path points give an empty mesh.
pub fn closed_tube(path: &[Vec3], radii: &[f32], sides: u32) -> TriMesh {
    let mut mesh = TriMesh::default();
    if path.len() < 2 {
        return mesh;
    }
    let sides = sides.max(3);
    let open = geom::tube(path, radii, sides, true);
    let (ring, rings) = (sides + 1, path.len() as u32);
    // Each ring repeats its first vertex as its last (a texture seam); drop the repeat.
    let welded = |i: u32| if i < rings * ring { i / ring * sides + i % ring % sides } else { i - rings };
    for (i, (&p, &n)) in open.positions.iter().zip(&open.normals).enumerate() {
        let i = i as u32;
        if i >= rings * ring || i % ring != sides {
            mesh.positions.push(p);
            mesh.normals.push(n);
        }
    }
    mesh.triangles = open.triangles.iter().map(|t| t.map(welded)).collect();
    let back = (path[0] - path[1]).try_normalize().unwrap_or(-Vec3::Z);
    let centre = mesh.positions.len() as u32;
    mesh.positions.push(path[0] + back * 0.5 * radii[0].max(1e-5));
    mesh.normals.push(back);
    for k in 0..sides {
        mesh.triangles.push([centre, (k + 1) % sides, k]);
    }
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_closed_tube_is_closed_and_manifold() {
        let path: Vec<Vec3> = (0..5).map(|i| Vec3::new(0.02 * i as f32, 0.0, 0.1 * i as f32)).collect();
        let tube = closed_tube(&path, &[0.05, 0.045, 0.04, 0.03, 0.02], 7);
        tube.check().unwrap();
        tube.check_manifold().unwrap();
        assert_eq!(tube.open_edge_count(), 0);
        assert_eq!(tube.positions.len(), 5 * 7 + 2);
    }
}
