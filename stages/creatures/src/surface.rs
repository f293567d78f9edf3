//! A creature's surface as the render and the ground truth see it: the cage refined by
//! OpenSubdiv (positions and normals on the limit surface, UVs and skin weights refined with
//! them), plus the rigid feathers, and each foot's sole on that surface.

use glam::{Vec2, Vec3};
use strata_creatures::Creature;
use strata_mesh::skin::Influences;

/// The refined surface of one creature, creature space, bind pose.
pub struct Surface {
    pub positions: Vec<Vec3>,
    pub normals: Vec<Vec3>,
    pub face_vertex_counts: Vec<u32>,
    pub face_vertex_indices: Vec<u32>,
    pub uvs: Vec<Vec2>,
    pub face_parts: Vec<u16>,
    pub influences: Influences,
    /// Each foot's lowest point on the refined surface (creature space, bind pose).
    pub soles: Vec<Vec3>,
}

impl Surface {
    pub fn refine(creature: &Creature, level: u32) -> Result<Surface, String> {
        let cage = &creature.cage;
        let uvs: Vec<f32> = creature.uvs.iter().flat_map(|t| t.to_array()).collect();
        let refined = strata_subdiv::refine(cage, level, &[], &[(2, &uvs)]).map_err(|e| e.to_string())?;
        let skin = &creature.skin;
        let skin = strata_subdiv::refine_skin(cage, level, skin.per_point, &skin.joints, &skin.weights)
            .map_err(|e| e.to_string())?;
        let mut s = Surface {
            face_parts: refined.face_parent.iter().map(|&f| creature.face_parts[f as usize]).collect(),
            uvs: refined.face_varying[0].chunks_exact(2).map(|c| Vec2::new(c[0], c[1])).collect(),
            positions: refined.positions,
            normals: refined.normals,
            face_vertex_counts: refined.face_vertex_counts,
            face_vertex_indices: refined.face_vertex_indices,
            influences: skin,
            soles: Vec::new(),
        };
        s.soles = creature
            .feet
            .iter()
            .map(|foot| {
                // The lowest refined point that the foot's joint moves most.
                let k = s.influences.per_point;
                (0..s.positions.len())
                    .filter(|&v| s.influences.joints[v * k] as usize == foot.joint)
                    .map(|v| s.positions[v])
                    .min_by(|a, b| a.z.total_cmp(&b.z))
                    .unwrap_or(foot.sole)
            })
            .collect();
        for feather in &creature.feathers {
            s.append_rigid(&feather.mesh, &feather.uvs, feather.part, feather.joint as u32);
        }
        Ok(s)
    }

    /// Adds a rigid piece (a feather) bound wholly to `joint`.
    fn append_rigid(&mut self, mesh: &strata_subdiv::ControlMesh, uvs: &[Vec2], part: u16, joint: u32) {
        let base = self.positions.len() as u32;
        let k = self.influences.per_point;
        self.normals.extend(strata_subdiv::polygon_normals(
            &mesh.positions,
            &mesh.face_vertex_counts,
            &mesh.face_vertex_indices,
        ));
        self.positions.extend(&mesh.positions);
        for _ in &mesh.positions {
            self.influences.joints.push(joint);
            self.influences.weights.push(1.0);
            self.influences.joints.extend(std::iter::repeat_n(0, k - 1));
            self.influences.weights.extend(std::iter::repeat_n(0.0, k - 1));
        }
        self.face_vertex_counts.extend(&mesh.face_vertex_counts);
        self.face_vertex_indices.extend(mesh.face_vertex_indices.iter().map(|i| i + base));
        self.face_parts.extend(std::iter::repeat_n(part, mesh.face_vertex_counts.len()));
        self.uvs.extend(uvs);
    }

    pub fn triangle_count(&self) -> usize {
        self.face_vertex_counts.iter().map(|&c| c as usize - 2).sum()
    }
}
