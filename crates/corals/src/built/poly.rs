//! Polygon meshes for the tube coral: an icosphere and its dual (five- and six-sided faces),
//! Catmull-Clark subdivision (open borders kept as curves), solidify (an open surface given
//! a wall thickness, closed at its borders) and triangulation.

use std::collections::BTreeMap;

use glam::Vec3;
use strata_mesh::TriMesh;

/// Faces are vertex loops, counter-clockwise seen from outside.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PolyMesh {
    pub positions: Vec<Vec3>,
    pub faces: Vec<Vec<u32>>,
}

impl PolyMesh {
    /// The unit icosphere: an icosahedron split `level` times into four, on the sphere.
    pub fn icosphere(level: u32) -> PolyMesh {
        let sphere = strata_assets::icosphere::icosphere(level);
        PolyMesh { positions: sphere.directions, faces: sphere.triangles.into_iter().map(Vec::from).collect() }
    }

    /// The dual of a closed mesh: a vertex at each face's centroid, a face around each
    /// vertex (its faces in order around it, so counter-clockwise seen from outside).
    pub fn dual(&self) -> PolyMesh {
        // Corner (v, next) of a face -> (face, previous): the face after it around v is
        // the one whose corner at v starts with `previous`.
        let mut corners: BTreeMap<(u32, u32), (usize, u32)> = BTreeMap::new();
        let mut first: Vec<Option<(usize, u32)>> = vec![None; self.positions.len()];
        for (f, face) in self.faces.iter().enumerate() {
            let n = face.len();
            for k in 0..n {
                let (prev, v, next) = (face[(k + n - 1) % n], face[k], face[(k + 1) % n]);
                corners.insert((v, next), (f, prev));
                first[v as usize].get_or_insert((f, prev));
            }
        }
        let positions = (0..self.faces.len()).map(|f| self.centroid(f)).collect();
        let faces = first
            .iter()
            .enumerate()
            .filter_map(|(v, start)| {
                let (start_face, mut prev) = (*start)?;
                let mut ring = vec![start_face as u32];
                while let Some(&(f, p)) = corners.get(&(v as u32, prev)) {
                    if f == start_face || ring.len() > self.faces.len() {
                        break;
                    }
                    ring.push(f as u32);
                    prev = p;
                }
                Some(ring)
            })
            .collect();
        PolyMesh { positions, faces }
    }

    pub fn centroid(&self, f: usize) -> Vec3 {
        self.loop_centroid(&self.faces[f])
    }

    /// Newell's normal of face `f`, with its length twice the face's area.
    pub fn area_normal(&self, f: usize) -> Vec3 {
        self.loop_normal(&self.faces[f])
    }

    /// The mean of a loop of vertices.
    pub fn loop_centroid(&self, vertices: &[u32]) -> Vec3 {
        vertices.iter().map(|&i| self.positions[i as usize]).sum::<Vec3>() / vertices.len() as f32
    }

    /// Newell's normal of a loop of vertices (twice its area, for a planar loop).
    pub fn loop_normal(&self, vertices: &[u32]) -> Vec3 {
        let n = vertices.len();
        (0..n).map(|k| self.positions[vertices[k] as usize].cross(self.positions[vertices[(k + 1) % n] as usize])).sum()
    }

    /// Adds `ring` as new vertices joined to the vertex loop `below` (in the same order) by
    /// a band of quads wound like the faces `below` bounded: an inset or an extrusion.
    /// Returns the new loop.
    pub fn join(&mut self, below: &[u32], ring: &[Vec3]) -> Vec<u32> {
        let first = self.positions.len() as u32;
        self.positions.extend_from_slice(ring);
        let n = below.len();
        let above: Vec<u32> = (0..n as u32).map(|k| first + k).collect();
        for k in 0..n {
            let next = (k + 1) % n;
            self.faces.push(vec![below[k], below[next], above[next], above[k]]);
        }
        above
    }

    /// One step of Catmull-Clark subdivision: every n-sided face becomes n quads. Border
    /// edges (used by one face) stay border and are smoothed as curves.
    pub fn subdivided(&self) -> PolyMesh {
        let nv = self.positions.len();
        let mut edges: BTreeMap<(u32, u32), Vec<usize>> = BTreeMap::new();
        for (f, face) in self.faces.iter().enumerate() {
            for k in 0..face.len() {
                let (a, b) = (face[k], face[(k + 1) % face.len()]);
                edges.entry((a.min(b), a.max(b))).or_default().push(f);
            }
        }
        let face_points: Vec<Vec3> = (0..self.faces.len()).map(|f| self.centroid(f)).collect();
        let edge_index: BTreeMap<(u32, u32), u32> =
            edges.keys().enumerate().map(|(i, &e)| (e, (nv + i) as u32)).collect();
        // Per vertex: sums of adjacent face points and edge midpoints, and border neighbours.
        let mut face_sum = vec![(Vec3::ZERO, 0u32); nv];
        let mut edge_sum = vec![(Vec3::ZERO, 0u32); nv];
        let mut border: Vec<Vec<u32>> = vec![Vec::new(); nv];
        let mut positions = self.positions.clone();
        for (&(a, b), faces) in &edges {
            let (pa, pb) = (self.positions[a as usize], self.positions[b as usize]);
            for (v, other) in [(a, b), (b, a)] {
                let sum = &mut edge_sum[v as usize];
                *sum = (sum.0 + 0.5 * (pa + pb), sum.1 + 1);
                if faces.len() == 1 {
                    border[v as usize].push(other);
                }
            }
            positions.push(if faces.len() == 2 {
                (pa + pb + face_points[faces[0]] + face_points[faces[1]]) / 4.0
            } else {
                0.5 * (pa + pb)
            });
        }
        for (f, face) in self.faces.iter().enumerate() {
            for &v in face {
                let sum = &mut face_sum[v as usize];
                *sum = (sum.0 + face_points[f], sum.1 + 1);
            }
        }
        for v in 0..nv {
            let p = self.positions[v];
            positions[v] = match border[v].as_slice() {
                [] if face_sum[v].1 >= 3 => {
                    let n = face_sum[v].1 as f32;
                    let (f, r) = (face_sum[v].0 / n, edge_sum[v].0 / edge_sum[v].1 as f32);
                    (f + 2.0 * r + (n - 3.0) * p) / n
                }
                &[a, b] => 0.75 * p + 0.125 * (self.positions[a as usize] + self.positions[b as usize]),
                _ => p,
            };
        }
        let first_face_point = positions.len() as u32;
        positions.extend_from_slice(&face_points);
        let edge_point = |a: u32, b: u32| edge_index[&(a.min(b), a.max(b))];
        let faces = self
            .faces
            .iter()
            .enumerate()
            .flat_map(|(f, face)| {
                let n = face.len();
                let centre = first_face_point + f as u32;
                (0..n)
                    .map(|k| {
                        let (prev, v, next) = (face[(k + n - 1) % n], face[k], face[(k + 1) % n]);
                        vec![v, edge_point(v, next), centre, edge_point(prev, v)]
                    })
                    .collect::<Vec<_>>()
            })
            .collect();
        PolyMesh { positions, faces }
    }

    /// Area-weighted vertex normals.
    pub fn vertex_normals(&self) -> Vec<Vec3> {
        let mut normals = vec![Vec3::ZERO; self.positions.len()];
        for (f, face) in self.faces.iter().enumerate() {
            let n = self.area_normal(f);
            for &v in face {
                normals[v as usize] += n;
            }
        }
        normals.into_iter().map(|n| n.normalize_or(Vec3::Z)).collect()
    }

    /// The surface given a wall: an inner copy moved `thickness` against the normals and
    /// turned inside out, joined to the outer surface by a strip along every border.
    pub fn solidified(&self, thickness: f32) -> PolyMesh {
        let nv = self.positions.len() as u32;
        let normals = self.vertex_normals();
        let mut positions = self.positions.clone();
        positions.extend(self.positions.iter().zip(&normals).map(|(&p, &n)| p - n * thickness));
        let mut directed: BTreeMap<(u32, u32), ()> = BTreeMap::new();
        for face in &self.faces {
            for k in 0..face.len() {
                directed.insert((face[k], face[(k + 1) % face.len()]), ());
            }
        }
        let mut faces = self.faces.clone();
        faces.extend(self.faces.iter().map(|face| face.iter().rev().map(|&v| v + nv).collect()));
        for &(a, b) in directed.keys() {
            if !directed.contains_key(&(b, a)) {
                faces.push(vec![b, a, a + nv, b + nv]);
            }
        }
        PolyMesh { positions, faces }
    }

    /// Triangles fanned from each face's first vertex.
    pub fn triangulated(&self) -> TriMesh {
        let triangles = self
            .faces
            .iter()
            .flat_map(|face| (1..face.len() - 1).map(move |k| [face[0], face[k], face[k + 1]]))
            .collect();
        TriMesh { positions: self.positions.clone(), triangles, ..TriMesh::default() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_icosphere_and_its_dual_are_closed_and_outward() {
        for level in 0..3 {
            let sphere = PolyMesh::icosphere(level);
            let dual = sphere.dual();
            assert_eq!(dual.faces.len(), sphere.positions.len());
            assert!(dual.faces.iter().all(|f| (5..=6).contains(&f.len())), "five- and six-sided faces");
            for mesh in [&sphere, &dual] {
                let tris = mesh.triangulated();
                tris.check_manifold().unwrap();
                assert_eq!(tris.open_edge_count(), 0);
                for f in 0..mesh.faces.len() {
                    assert!(mesh.area_normal(f).dot(mesh.centroid(f)) > 0.0, "face {f} faces inward");
                }
            }
        }
    }

    #[test]
    fn subdividing_and_solidifying_an_open_surface_closes_it() {
        let mut sphere = PolyMesh::icosphere(1).dual();
        sphere.faces.retain(|f| {
            let c: Vec3 = f.iter().map(|&i| sphere.positions[i as usize]).sum();
            c.z < 0.8 * f.len() as f32
        });
        let open = sphere.subdivided();
        assert!(open.faces.iter().all(|f| f.len() == 4));
        assert!(open.triangulated().open_edge_count() > 0);
        let solid = open.solidified(0.05).triangulated();
        solid.check().unwrap();
        solid.check_manifold().unwrap();
        assert_eq!(solid.open_edge_count(), 0);
        // Subdivision keeps the shape: every vertex stays near the unit sphere.
        assert!(open.positions.iter().all(|p| (0.8..=1.01).contains(&p.length())));
    }
}
