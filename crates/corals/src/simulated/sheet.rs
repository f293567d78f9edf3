//! Open triangle sheets turned into coral bodies: edge tables, smoothing, Loop subdivision and
//! solidify (two offset shells stitched along the rim into one closed, manifold mesh).

use glam::Vec3;
use strata_mesh::TriMesh;

/// An undirected edge (lower, higher vertex), its faces, and how many there are (1 or 2).
pub type EdgeFaces = ((u32, u32), [u32; 2], u8);

/// Every edge of `triangles` with the faces using it, sorted by edge.
pub fn edge_faces(triangles: &[[u32; 3]]) -> Vec<EdgeFaces> {
    let mut uses: Vec<((u32, u32), u32)> = triangles
        .iter()
        .enumerate()
        .flat_map(|(t, &[a, b, c])| [(a, b), (b, c), (c, a)].map(|(u, v)| ((u.min(v), u.max(v)), t as u32)))
        .collect();
    uses.sort_unstable();
    let mut edges: Vec<EdgeFaces> = Vec::with_capacity(uses.len() / 2 + 1);
    for (e, t) in uses {
        match edges.last_mut() {
            Some((last, faces, n)) if *last == e => {
                faces[1] = t;
                *n += 1;
            }
            _ => edges.push((e, [t, t], 1)),
        }
    }
    edges
}

/// Each vertex's neighbours along edges, and whether it lies on the sheet's rim.
pub fn neighbours(vertices: usize, edges: &[EdgeFaces]) -> (Vec<Vec<u32>>, Vec<bool>) {
    let mut around: Vec<Vec<u32>> = vec![Vec::new(); vertices];
    let mut rim = vec![false; vertices];
    for &((a, b), _, uses) in edges {
        around[a as usize].push(b);
        around[b as usize].push(a);
        if uses == 1 {
            rim[a as usize] = true;
            rim[b as usize] = true;
        }
    }
    (around, rim)
}

/// Rim vertices' neighbours along the rim only (so smoothing slides the rim along itself).
fn rim_neighbours(vertices: usize, edges: &[EdgeFaces]) -> Vec<Vec<u32>> {
    let mut along: Vec<Vec<u32>> = vec![Vec::new(); vertices];
    for &((a, b), _, _) in edges.iter().filter(|e| e.2 == 1) {
        along[a as usize].push(b);
        along[b as usize].push(a);
    }
    along
}

/// `iterations` of Laplacian smoothing by `factor` (0..1); the rim is smoothed along itself.
pub fn smooth(positions: &mut [Vec3], triangles: &[[u32; 3]], iterations: u32, factor: f32) {
    let edges = edge_faces(triangles);
    let (around, rim) = neighbours(positions.len(), &edges);
    let along = rim_neighbours(positions.len(), &edges);
    for _ in 0..iterations {
        let before = positions.to_vec();
        for (i, p) in positions.iter_mut().enumerate() {
            let ring = if rim[i] { &along[i] } else { &around[i] };
            if ring.is_empty() {
                continue;
            }
            let mean = ring.iter().map(|&j| before[j as usize]).sum::<Vec3>() / ring.len() as f32;
            *p += (mean - *p) * factor;
        }
    }
}

/// One level of Loop subdivision (rim edges and vertices by the curve rules): four faces for
/// each, converging to a smooth surface with the rim a smooth curve.
pub fn loop_subdivide(positions: &[Vec3], triangles: &[[u32; 3]]) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let edges = edge_faces(triangles);
    let (around, rim) = neighbours(positions.len(), &edges);
    let along = rim_neighbours(positions.len(), &edges);
    let n = positions.len() as u32;
    let mut out: Vec<Vec3> = positions
        .iter()
        .enumerate()
        .map(|(i, &p)| {
            if rim[i] && along[i].len() == 2 {
                0.75 * p + 0.125 * (positions[along[i][0] as usize] + positions[along[i][1] as usize])
            } else if rim[i] {
                p
            } else {
                let k = around[i].len() as f32;
                let beta = if around[i].len() > 3 { 3.0 / (8.0 * k) } else { 3.0 / 16.0 };
                let sum: Vec3 = around[i].iter().map(|&j| positions[j as usize]).sum();
                (1.0 - k * beta) * p + beta * sum
            }
        })
        .collect();
    let opposite = |t: u32, (a, b): (u32, u32)| {
        let tri = triangles[t as usize];
        tri.into_iter().find(|&v| v != a && v != b).expect("a triangle has three vertices")
    };
    for &((a, b), faces, uses) in &edges {
        let (pa, pb) = (positions[a as usize], positions[b as usize]);
        out.push(if uses == 2 {
            let (c, d) = (opposite(faces[0], (a, b)), opposite(faces[1], (a, b)));
            0.375 * (pa + pb) + 0.125 * (positions[c as usize] + positions[d as usize])
        } else {
            0.5 * (pa + pb)
        });
    }
    let mid = |u: u32, v: u32| {
        let key = (u.min(v), u.max(v));
        n + edges.binary_search_by(|e| e.0.cmp(&key)).expect("every face edge is listed") as u32
    };
    let faces = triangles
        .iter()
        .flat_map(|&[a, b, c]| {
            let (ab, bc, ca) = (mid(a, b), mid(b, c), mid(c, a));
            [[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]
        })
        .collect();
    (out, faces)
}

/// Area-weighted vertex normals of a sheet (zero where a vertex has no face).
pub fn vertex_normals(positions: &[Vec3], triangles: &[[u32; 3]]) -> Vec<Vec3> {
    let mut normals = vec![Vec3::ZERO; positions.len()];
    for t in triangles {
        let [a, b, c] = t.map(|i| positions[i as usize]);
        let n = (b - a).cross(c - a);
        for &i in t {
            normals[i as usize] += n;
        }
    }
    normals.into_iter().map(|n| n.normalize_or_zero()).collect()
}

/// The sheet given `thickness(vertex)` about its middle: a front shell along the normals, a
/// back shell (reversed), and a band of quads along every rim edge joining them. The result
/// is closed and manifold wherever the sheet is (vertices `i` and `i + n` are the front and
/// back of sheet vertex `i`).
pub fn solidify(positions: &[Vec3], triangles: &[[u32; 3]], thickness: impl Fn(usize) -> f32) -> TriMesh {
    let normals = vertex_normals(positions, triangles);
    let n = positions.len() as u32;
    let mut mesh = TriMesh::default();
    for side in [0.5f32, -0.5] {
        mesh.positions
            .extend(positions.iter().zip(&normals).enumerate().map(|(i, (&p, &q))| p + q * thickness(i) * side));
    }
    mesh.triangles.extend_from_slice(triangles);
    mesh.triangles.extend(triangles.iter().map(|&[a, b, c]| [a + n, c + n, b + n]));
    for &((a, b), faces, uses) in &edge_faces(triangles) {
        if uses != 1 {
            continue;
        }
        // Walk the rim edge against its face's direction, so the band winds outward.
        let tri = triangles[faces[0] as usize];
        let forward = (0..3).any(|k| tri[k] == a && tri[(k + 1) % 3] == b);
        let (u, v) = if forward { (a, b) } else { (b, a) };
        mesh.triangles.push([v, u, u + n]);
        mesh.triangles.push([v, u + n, v + n]);
    }
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A square of 2 x 2 cells, split into triangles, counter-clockwise from above.
    fn square() -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let positions = (0..9).map(|i| Vec3::new((i % 3) as f32, (i / 3) as f32, 0.0)).collect();
        let mut triangles = Vec::new();
        for y in 0..2 {
            for x in 0..2 {
                let a = y * 3 + x;
                triangles.push([a, a + 1, a + 4]);
                triangles.push([a, a + 4, a + 3]);
            }
        }
        (positions, triangles)
    }

    #[test]
    fn subdivision_quadruples_and_stays_manifold() {
        let (p, t) = square();
        let (p2, t2) = loop_subdivide(&p, &t);
        assert_eq!(t2.len(), 4 * t.len());
        let mesh = TriMesh { positions: p2, triangles: t2, ..Default::default() };
        mesh.check_manifold().unwrap();
        assert_eq!(mesh.open_edge_count(), 16);
    }

    #[test]
    fn a_solidified_sheet_is_closed_and_faces_out() {
        let (p, t) = square();
        let mut mesh = solidify(&p, &t, |_| 0.2);
        mesh.check_manifold().unwrap();
        assert_eq!(mesh.open_edge_count(), 0);
        // Outward: the signed volume of a closed mesh wound outward is positive.
        let volume: f32 = mesh
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
                a.dot(b.cross(c)) / 6.0
            })
            .sum();
        assert!((volume - 4.0 * 0.2).abs() < 1e-4, "volume {volume}");
        mesh.compute_normals();
        assert!(mesh.normals[4].z > 0.9);
    }
}
