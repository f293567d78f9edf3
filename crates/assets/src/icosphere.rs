//! Unit icospheres with a vertex and face order fixed by the subdivision level alone. The
//! vertices of each level come first in the next, in the same order, so a field on a fine
//! sphere can be read on a coarser one by index. Boulders, corals and urchins start from one.

use std::collections::HashMap;

use glam::Vec3;

/// Vertices on the unit sphere and counter-clockwise, outward-facing triangles.
pub struct Icosphere {
    pub directions: Vec<Vec3>,
    pub triangles: Vec<[u32; 3]>,
}

/// Vertices of an icosphere of `level` subdivisions.
pub fn vertex_count(level: u32) -> usize {
    10 * 4usize.pow(level) + 2
}

/// An icosahedron subdivided `level` times (`20 * 4^level` triangles, `10 * 4^level + 2`
/// vertices).
///
/// Midpoints are appended in the order the faces first reach them, so the output never depends
/// on the midpoint cache's iteration order: the map is only ever looked up, never walked.
pub fn icosphere(level: u32) -> Icosphere {
    let t = (1.0 + 5.0f32.sqrt()) / 2.0;
    let mut directions: Vec<Vec3> = [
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
    .into_iter()
    .map(|(x, y, z)| Vec3::new(x, y, z).normalize())
    .collect();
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

    for _ in 0..level {
        let mut midpoints: HashMap<(u32, u32), u32> = HashMap::with_capacity(triangles.len() * 3 / 2);
        let mut midpoint = |a: u32, b: u32, directions: &mut Vec<Vec3>| -> u32 {
            *midpoints.entry((a.min(b), a.max(b))).or_insert_with(|| {
                let m = (directions[a as usize] + directions[b as usize]).normalize();
                directions.push(m);
                (directions.len() - 1) as u32
            })
        };
        let mut next = Vec::with_capacity(triangles.len() * 4);
        for &[a, b, c] in &triangles {
            let ab = midpoint(a, b, &mut directions);
            let bc = midpoint(b, c, &mut directions);
            let ca = midpoint(c, a, &mut directions);
            next.extend_from_slice(&[[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        triangles = next;
    }
    Icosphere { directions, triangles }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_and_orientation() {
        for level in 0..4 {
            let s = icosphere(level);
            let f = 20 * 4usize.pow(level);
            assert_eq!(s.triangles.len(), f);
            assert_eq!(s.directions.len(), f / 2 + 2);
            for &[a, b, c] in &s.triangles {
                let (pa, pb, pc) = (s.directions[a as usize], s.directions[b as usize], s.directions[c as usize]);
                assert!(pa.dot(pb.cross(pc)) > 0.0, "triangle faces inward");
            }
            assert!(s.directions.iter().all(|d| (d.length() - 1.0).abs() < 1e-6));
            assert_eq!(s.directions.len(), vertex_count(level));
            // A level's vertices lead the next level's, in order (fields read across levels).
            let finer = icosphere(level + 1);
            assert_eq!(finer.directions[..s.directions.len()], s.directions[..]);
        }
    }
}
