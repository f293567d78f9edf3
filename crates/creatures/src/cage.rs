//! The Catmull-Clark control cage: swept tubes pinched closed with quads, open sheets.

use glam::{Vec2, Vec3};

pub use strata_subdiv::ControlMesh;

/// Points around every ring of a tube (even, so that each end caps with quads only).
pub const RING: usize = 8;

/// The angle of ring point `j`: measured from the ring's up axis toward its left axis.
pub fn ring_angle(j: usize) -> f32 {
    std::f32::consts::TAU * j as f32 / RING as f32
}

/// A cage being assembled part by part, with its face-varying UVs and a part index per face.
#[derive(Default)]
pub struct CageBuilder {
    pub mesh: ControlMesh,
    pub uvs: Vec<Vec2>,
    pub face_parts: Vec<u16>,
    /// The part each vertex belongs to (for skinning).
    pub vertex_parts: Vec<u16>,
}

impl CageBuilder {
    fn quad(&mut self, part: u16, v: [u32; 4], uv: [Vec2; 4]) {
        self.mesh.face_vertex_counts.push(4);
        self.mesh.face_vertex_indices.extend_from_slice(&v);
        self.uvs.extend_from_slice(&uv);
        self.face_parts.push(part);
    }

    fn vertex(&mut self, part: u16, p: Vec3) -> u32 {
        self.mesh.positions.push(p);
        self.vertex_parts.push(part);
        (self.mesh.positions.len() - 1) as u32
    }

    /// A closed tube through `rings` (each RING points, in increasing ring angle, around a
    /// tangent that runs from ring 0 to the last), capped at both ends by a pole vertex and
    /// RING/2 quads. Faces wind counter-clockwise seen from outside.
    pub fn tube(&mut self, part: u16, rings: &[[Vec3; RING]], start_pole: Vec3, end_pole: Vec3) {
        let base = self.mesh.positions.len() as u32;
        for ring in rings {
            for &p in ring {
                self.vertex(part, p);
            }
        }
        let n = rings.len();
        let id = |i: usize, j: usize| base + (i * RING + j % RING) as u32;
        let uv = |i: usize, j: usize| Vec2::new(j as f32 / RING as f32, i as f32 / (n - 1) as f32);
        for i in 0..n - 1 {
            for j in 0..RING {
                self.quad(
                    part,
                    [id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)],
                    [uv(i, j), uv(i + 1, j), uv(i + 1, j + 1), uv(i, j + 1)],
                );
            }
        }
        // The ring angle turns clockwise about the tangent, so increasing order faces -tangent.
        let start = self.vertex(part, start_pole);
        let end = self.vertex(part, end_pole);
        let pole_uv = |v: f32| Vec2::new(0.5, v);
        for k in 0..RING / 2 {
            let j = 2 * k;
            self.quad(
                part,
                [start, id(0, j), id(0, j + 1), id(0, j + 2)],
                [pole_uv(0.0), uv(0, j), uv(0, j + 1), uv(0, j + 2)],
            );
            let last = n - 1;
            self.quad(
                part,
                [end, id(last, j + 2), id(last, j + 1), id(last, j)],
                [pole_uv(1.0), uv(last, j + 2), uv(last, j + 1), uv(last, j)],
            );
        }
    }

    /// An open sheet (a fin): rows of points, quads between neighbouring rows and columns.
    pub fn sheet(&mut self, part: u16, rows: &[Vec<Vec3>]) {
        let base = self.mesh.positions.len() as u32;
        let cols = rows[0].len();
        for row in rows {
            for &p in row {
                self.vertex(part, p);
            }
        }
        let id = |i: usize, j: usize| base + (i * cols + j) as u32;
        let uv = |i: usize, j: usize| Vec2::new(j as f32 / (cols - 1) as f32, i as f32 / (rows.len() - 1) as f32);
        for i in 0..rows.len() - 1 {
            for j in 0..cols - 1 {
                self.quad(
                    part,
                    [id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)],
                    [uv(i, j), uv(i + 1, j), uv(i + 1, j + 1), uv(i, j + 1)],
                );
            }
        }
    }
}

/// The faces of a cage as vertex index slices. (Free functions, not methods, so that the
/// lead can swap in `strata_subdiv::ControlMesh` without touching them.)
pub fn faces(mesh: &ControlMesh) -> impl Iterator<Item = &[u32]> + '_ {
    let mut at = 0usize;
    mesh.face_vertex_counts.iter().map(move |&c| {
        let face = &mesh.face_vertex_indices[at..at + c as usize];
        at += c as usize;
        face
    })
}

/// Signed volume enclosed by some faces (positive when they wind outward), by fan triangles.
pub fn signed_volume(mesh: &ControlMesh, which: impl Iterator<Item = usize>) -> f64 {
    let all: Vec<&[u32]> = faces(mesh).collect();
    let mut volume = 0.0f64;
    for f in which {
        let face = all[f];
        let p = |i: usize| mesh.positions[face[i] as usize].as_dvec3();
        for i in 1..face.len() - 1 {
            volume += p(0).dot(p(i).cross(p(i + 1))) / 6.0;
        }
    }
    volume
}
