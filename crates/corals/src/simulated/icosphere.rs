//! Icospheres: an icosahedron's faces split in four `levels` times, every vertex pushed onto
//! the unit sphere. The vertices of each level come first in the next, in the same order, so
//! a field on a fine sphere can be read on a coarser one by index.

use std::collections::HashMap;

use glam::Vec3;

pub struct Icosphere {
    pub positions: Vec<Vec3>,
    pub triangles: Vec<[u32; 3]>,
}

/// Vertices of an icosphere with `levels` subdivisions (10 * 4^levels + 2).
pub fn vertex_count(levels: u32) -> usize {
    10 * 4usize.pow(levels) + 2
}

pub fn icosphere(levels: u32) -> Icosphere {
    let t = (1.0 + libm::sqrtf(5.0)) / 2.0;
    let mut positions: Vec<Vec3> = [
        (-1.0, t, 0.0),
        (1.0, t, 0.0),
        (-1.0, -t, 0.0),
        (1.0, -t, 0.0),
        (0.0, -1.0, t),
        (0.0, 1.0, t),
        (0.0, -1.0, -t),
        (0.0, 1.0, -t),
        (t, 0.0, -1.0),
        (t, 0.0, 1.0),
        (-t, 0.0, -1.0),
        (-t, 0.0, 1.0),
    ]
    .map(|(x, y, z)| Vec3::new(x, y, z).normalize())
    .to_vec();
    let mut triangles: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..levels {
        // Midpoints are numbered in the order faces first need them: a pure function of the
        // face list (the map is only looked up, never iterated).
        let mut midpoints: HashMap<(u32, u32), u32> = HashMap::new();
        let mut mid = |a: u32, b: u32, positions: &mut Vec<Vec3>| {
            *midpoints.entry((a.min(b), a.max(b))).or_insert_with(|| {
                positions.push((positions[a as usize] + positions[b as usize]).normalize());
                (positions.len() - 1) as u32
            })
        };
        triangles = triangles
            .iter()
            .flat_map(|&[a, b, c]| {
                let (ab, bc, ca) = (mid(a, b, &mut positions), mid(b, c, &mut positions), mid(c, a, &mut positions));
                [[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]
            })
            .collect();
    }
    Icosphere { positions, triangles }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn levels_nest_and_close() {
        let (coarse, fine) = (icosphere(2), icosphere(3));
        assert_eq!(fine.positions.len(), vertex_count(3));
        assert_eq!(fine.positions[..coarse.positions.len()], coarse.positions[..]);
        let mesh = strata_mesh::TriMesh { positions: fine.positions, triangles: fine.triangles, ..Default::default() };
        mesh.check_manifold().unwrap();
        assert_eq!(mesh.open_edge_count(), 0);
        // Outward winding.
        let [a, b, c] = mesh.triangles[0].map(|i| mesh.positions[i as usize]);
        assert!((b - a).cross(c - a).dot(a) > 0.0);
    }
}
