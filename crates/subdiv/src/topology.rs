//! Cage validation and the uniformly refined OpenSubdiv hierarchy the other modules read.

use opensubdiv_petite::Index;
use opensubdiv_petite::far::{
    AdaptiveRefinementOptions, BoundaryInterpolation, PrimvarRefiner, TopologyDescriptor, TopologyLevel,
    TopologyRefiner, TopologyRefinerOptions, UniformRefinementOptions,
};

use crate::{ControlMesh, MAX_LEVEL, SubdivError};

/// Checks everything OpenSubdiv would otherwise trip over (or silently accept), so bad input
/// fails with one line naming the face or vertex.
pub(crate) fn validate(mesh: &ControlMesh, level: u32) -> Result<(), SubdivError> {
    if level > MAX_LEVEL {
        return Err(SubdivError::LevelTooHigh { level, max: MAX_LEVEL });
    }
    if mesh.face_vertex_counts.is_empty() {
        return Err(SubdivError::Empty);
    }
    let corners: usize = mesh.face_vertex_counts.iter().map(|&c| c as usize).sum();
    if corners != mesh.face_vertex_indices.len() {
        return Err(SubdivError::CountMismatch {
            what: "face_vertex_indices (the sum of face_vertex_counts)".to_string(),
            expected: corners,
            got: mesh.face_vertex_indices.len(),
        });
    }
    let vertices = mesh.positions.len();
    if let Some(index) = mesh.positions.iter().position(|p| !p.is_finite()) {
        return Err(SubdivError::NotFinite { what: "cage position".to_string(), index });
    }
    let mut used = vec![false; vertices];
    let mut start = 0;
    for (face, &count) in mesh.face_vertex_counts.iter().enumerate() {
        if count < 3 {
            return Err(SubdivError::FaceTooSmall { face, count });
        }
        let corners = &mesh.face_vertex_indices[start..start + count as usize];
        for (corner, &index) in corners.iter().enumerate() {
            if index as usize >= vertices {
                let corner = start + corner;
                return Err(SubdivError::IndexOutOfRange { face, corner, index, vertices });
            }
            if corners[..corner].contains(&index) {
                return Err(SubdivError::RepeatedVertex { face, index });
            }
            used[index as usize] = true;
        }
        start += count as usize;
    }
    if let Some(index) = used.iter().position(|&u| !u) {
        return Err(SubdivError::UnusedVertex { index });
    }
    Ok(())
}

/// What a corner of a refined child face is, relative to its parent face.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Role {
    /// The child of the parent's corner `i`.
    Corner(usize),
    /// The child of the parent's edge `i` (from corner `i` to corner `i + 1`).
    Edge(usize),
    /// The child of the parent face itself.
    Centre,
}

/// The widest tuple OpenSubdiv's C wrapper interpolates (it aborts on more), so wider primvars go
/// through in column blocks.
pub(crate) const MAX_TUPLE: usize = 4;

/// Columns `first..first + block` of rows `width` floats wide.
pub(crate) fn column_block(values: &[f32], width: usize, first: usize, block: usize) -> Vec<f32> {
    values.chunks(width).flat_map(|row| row[first..first + block].iter().copied()).collect()
}

/// A cage refined uniformly to `level`, plus the options every refiner of it must share.
pub(crate) struct Uniform {
    refiner: TopologyRefiner,
    pub(crate) level: usize,
}

fn refiner_options() -> TopologyRefinerOptions {
    TopologyRefinerOptions {
        // Fins and ears: the limit curve interpolates boundary corners, as USD's default.
        boundary_interpolation: Some(BoundaryInterpolation::EdgeAndCorner),
        ..TopologyRefinerOptions::default()
    }
}

fn new_refiner(mesh: &ControlMesh) -> Result<TopologyRefiner, SubdivError> {
    let descriptor = TopologyDescriptor::new(mesh.positions.len(), &mesh.face_vertex_counts, &mesh.face_vertex_indices)
        .map_err(|e| SubdivError::OpenSubdiv(e.to_string()))?;
    TopologyRefiner::new(descriptor, refiner_options()).map_err(|e| SubdivError::OpenSubdiv(e.to_string()))
}

/// A refiner of the cage isolated adaptively around its irregular features, the form
/// OpenSubdiv's limit stencils need (a uniform one would give bilinear patches).
pub(crate) fn adaptive_refiner(mesh: &ControlMesh) -> Result<TopologyRefiner, SubdivError> {
    let mut refiner = new_refiner(mesh)?;
    refiner.refine_adaptive(AdaptiveRefinementOptions::default(), &[]);
    Ok(refiner)
}

fn ffi_none(what: &str) -> SubdivError {
    SubdivError::OpenSubdiv(format!("{what} returned nothing"))
}

impl Uniform {
    pub(crate) fn new(mesh: &ControlMesh, level: u32) -> Result<Self, SubdivError> {
        let mut refiner = new_refiner(mesh)?;
        if level > 0 {
            refiner.refine_uniform(UniformRefinementOptions {
                refinement_level: level as usize,
                order_vertices_from_faces_first: false,
                full_topology_in_last_level: true,
            });
        }
        Ok(Self { refiner, level: level as usize })
    }

    pub(crate) fn at(&self, level: usize) -> Result<TopologyLevel<'_>, SubdivError> {
        self.refiner.level(level).ok_or_else(|| ffi_none("TopologyRefiner::level"))
    }

    /// Refines a per-vertex primvar of `width` floats level by level with the vertex rules.
    pub(crate) fn refine_vertex_primvar(&self, width: usize, values: &[f32]) -> Result<Vec<f32>, SubdivError> {
        if self.level == 0 {
            return Ok(values.to_vec());
        }
        let primvars = PrimvarRefiner::new(&self.refiner).map_err(|e| SubdivError::OpenSubdiv(e.to_string()))?;
        let vertices = self.at(self.level)?.vertex_count();
        let mut refined = vec![0f32; vertices * width];
        for first in (0..width).step_by(MAX_TUPLE) {
            let block = (width - first).min(MAX_TUPLE);
            let mut current = column_block(values, width, first, block);
            for level in 1..=self.level {
                current = primvars
                    .interpolate(level, block, &current)
                    .ok_or_else(|| ffi_none("PrimvarRefiner::interpolate"))?;
            }
            for (row, part) in refined.chunks_mut(width).zip(current.chunks(block)) {
                row[first..first + block].copy_from_slice(part);
            }
        }
        Ok(refined)
    }

    /// The faces of the last level, as USD counts and indices.
    pub(crate) fn last_faces(&self) -> (Vec<u32>, Vec<u32>) {
        let last = self.refiner.level(self.level).expect("the last level exists");
        let mut counts = Vec::with_capacity(last.face_count());
        let mut indices = Vec::with_capacity(last.face_vertex_count());
        for face in 0..last.face_count() {
            let corners = last.face_vertices(Index::from(face)).unwrap_or(&[]);
            counts.push(corners.len() as u32);
            indices.extend(corners.iter().map(|&i| u32::from(i)));
        }
        (counts, indices)
    }

    /// For each face of the last level, its ancestor at level `at` (0: the cage face).
    pub(crate) fn ancestors(&self, at: usize) -> Vec<u32> {
        let last = self.refiner.level(self.level).expect("the last level exists");
        let mut faces: Vec<u32> = (0..last.face_count() as u32).collect();
        for level in (at + 1..=self.level).rev() {
            let here = self.refiner.level(level).expect("every level up to the last exists");
            for face in &mut faces {
                *face = here.face_parent_face(Index(*face)).into();
            }
        }
        faces
    }

    pub(crate) fn face_parents(&self) -> Vec<u32> {
        self.ancestors(0)
    }

    /// Calls `visit(parent, child, roles)` for every child face of every face at `level`, with
    /// what each of the child's four corners is relative to the parent.
    pub(crate) fn for_each_child(
        &self,
        level: usize,
        mut visit: impl FnMut(usize, usize, [Role; 4]),
    ) -> Result<(), SubdivError> {
        let parents = self.at(level)?;
        let children = self.at(level + 1)?;
        for parent in 0..parents.face_count() {
            let p = Index::from(parent);
            let corners = parents.face_vertices(p).ok_or_else(|| ffi_none("face_vertices"))?;
            let edges = parents.face_edges(p).ok_or_else(|| ffi_none("face_edges"))?;
            let centre = parents.face_child_vertex(p);
            let corner_children: Vec<Index> = corners.iter().map(|&v| parents.vertex_child_vertex(v)).collect();
            let edge_children: Vec<Index> = edges.iter().map(|&e| parents.edge_child_vertex(e)).collect();
            for &child in parents.face_child_faces(p).unwrap_or(&[]) {
                let child_corners = children.face_vertices(child).ok_or_else(|| ffi_none("face_vertices"))?;
                let mut roles = [Role::Centre; 4];
                for (role, &vertex) in roles.iter_mut().zip(child_corners) {
                    *role = if vertex == centre {
                        Role::Centre
                    } else if let Some(i) = corner_children.iter().position(|&c| c == vertex) {
                        Role::Corner(i)
                    } else if let Some(i) = edge_children.iter().position(|&c| c == vertex) {
                        Role::Edge(i)
                    } else {
                        return Err(SubdivError::OpenSubdiv(format!(
                            "child face {} of face {parent} at level {level} has a vertex of no parent component",
                            u32::from(child)
                        )));
                    };
                }
                visit(parent, u32::from(child) as usize, roles);
            }
        }
        Ok(())
    }
}
