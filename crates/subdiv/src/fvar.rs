//! Face-varying primvars through OpenSubdiv's own face-varying rules ("linear boundaries": smooth
//! inside a UV island, linear along its seams and the mesh's open boundaries).
//!
//! `opensubdiv-petite` 0.3.1 cannot describe face-varying channels to a refiner, so this module
//! builds one refiner per primvar through `opensubdiv-petite-sys` directly. Its vertex topology is
//! the main refiner's, so its refined faces and their corners come in the same order.

use std::collections::HashMap;

use opensubdiv_petite::far::{
    BoundaryInterpolation, CreasingMethod, FaceVaryingLinearInterpolation, Scheme, TriangleSubdivision,
};
use opensubdiv_petite_sys as sys;

use crate::topology::{MAX_TUPLE, column_block};
use crate::{ControlMesh, SubdivError};

/// Owns a C++ `TopologyRefiner` and a `PrimvarRefiner` over it.
struct Refiners {
    topology: sys::far::topology_refiner::TopologyRefinerPtr,
    primvars: sys::far::PrimvarRefinerPtr,
}

impl Drop for Refiners {
    fn drop(&mut self) {
        // SAFETY: both pointers were created non-null by this module and are destroyed once, the
        // primvar refiner (which reads the topology refiner) first.
        unsafe {
            if !self.primvars.is_null() {
                sys::far::PrimvarRefiner_destroy(self.primvars);
            }
            sys::far::topology_refiner::TopologyRefiner_destroy(self.topology);
        }
    }
}

/// Shares one value between the corners that meet at a cage vertex with bit-identical values, so
/// that OpenSubdiv sees UV islands (not one island per face); returns the value of each index and
/// the index of each face-vertex.
fn weld(mesh: &ControlMesh, width: usize, values: &[f32]) -> (Vec<f32>, Vec<i32>) {
    let mut index_of: HashMap<(u32, Vec<u32>), i32> = HashMap::new();
    let mut unique = Vec::new();
    let mut indices = Vec::with_capacity(mesh.face_vertex_indices.len());
    for (corner, &vertex) in mesh.face_vertex_indices.iter().enumerate() {
        let value = &values[corner * width..(corner + 1) * width];
        let key = (vertex, value.iter().map(|v| v.to_bits()).collect());
        // Indices follow first appearance, so the result never depends on the map's order.
        let next = (unique.len() / width) as i32;
        let index = *index_of.entry(key).or_insert_with(|| {
            unique.extend_from_slice(value);
            next
        });
        indices.push(index);
    }
    (unique, indices)
}

/// Refines face-varying `values` (`width` floats per face-vertex of the cage) to `level`, one
/// value-block per face-vertex of the refined faces.
pub(crate) fn refine_face_varying(
    mesh: &ControlMesh,
    level: usize,
    width: usize,
    values: &[f32],
) -> Result<Vec<f32>, SubdivError> {
    if level == 0 {
        return Ok(values.to_vec());
    }
    let (unique, indices) = weld(mesh, width, values);
    let refiners = new_refiners(mesh, level, (unique.len() / width) as i32, &indices)?;
    // SAFETY: the refiners are live for this block; every level up to `level` exists after
    // uniform refinement; destination buffers are sized from OpenSubdiv's own value counts and
    // read only after it has filled them; source buffers hold the previous level's values.
    unsafe {
        let level_at = |l: usize| sys::far::topology_refiner::TopologyRefiner_GetLevel(refiners.topology, l as i32);
        let last = level_at(level);
        let faces = sys::far::TopologyLevel_GetNumFaces(last) as usize;
        let mut out = vec![0f32; faces * 4 * width];
        for first in (0..width).step_by(MAX_TUPLE) {
            let block = (width - first).min(MAX_TUPLE);
            let mut current = column_block(&unique, width, first, block);
            for l in 1..=level {
                let count = sys::far::TopologyLevel_GetNumFVarValues(level_at(l), 0) as usize;
                let mut next = vec![0f32; count * block];
                sys::far::PrimvarRefiner_InterpolateFaceVarying(
                    refiners.primvars,
                    block as i32,
                    l as i32,
                    current.as_ptr(),
                    next.as_mut_ptr(),
                );
                current = next;
            }
            for face in 0..faces {
                let corners = sys::far::TopologyLevel_GetFaceFVarValues(last, face as u32, 0);
                if corners.size() != 4 || corners.begin().is_null() {
                    return Err(SubdivError::OpenSubdiv(format!("refined face {face} has no 4 face-varying values")));
                }
                let corners = std::slice::from_raw_parts(corners.begin(), 4);
                for (j, &value) in corners.iter().enumerate() {
                    let (to, from) = ((face * 4 + j) * width + first, value as usize * block);
                    out[to..to + block].copy_from_slice(&current[from..from + block]);
                }
            }
        }
        Ok(out)
    }
}

fn new_refiners(mesh: &ControlMesh, level: usize, values: i32, indices: &[i32]) -> Result<Refiners, SubdivError> {
    let channel =
        sys::OpenSubdiv_v3_7_0_Far_TopologyDescriptor_FVarChannel { numValues: values, valueIndices: indices.as_ptr() };
    // SAFETY: the descriptor only borrows the mesh's arrays and `channel` for the factory call,
    // which copies them; u32 and i32 share a layout and validation keeps every index in range.
    unsafe {
        let mut descriptor = sys::OpenSubdiv_v3_7_0_Far_TopologyDescriptor::new();
        descriptor.numVertices = mesh.positions.len() as i32;
        descriptor.numFaces = mesh.face_vertex_counts.len() as i32;
        descriptor.numVertsPerFace = mesh.face_vertex_counts.as_ptr() as *const i32;
        descriptor.vertIndicesPerFace = mesh.face_vertex_indices.as_ptr() as *const i32;
        descriptor.numFVarChannels = 1;
        descriptor.fvarChannels = &channel;

        let mut options: sys::far::topology_refiner::TopologyRefinerFactoryOptions = std::mem::zeroed();
        options.schemeType = Scheme::CatmullClark as _;
        options.schemeOptions = sys::sdc::Options {
            _vtxBoundInterp: BoundaryInterpolation::EdgeAndCorner as _,
            _fvarLinInterp: FaceVaryingLinearInterpolation::Boundaries as _,
            _creasingMethod: CreasingMethod::Uniform as _,
            _triangleSub: TriangleSubdivision::CatmullClark as _,
        };
        let topology =
            sys::far::topology_refiner::TopologyRefinerFactory_TopologyDescriptor_Create(&descriptor, options);
        if topology.is_null() {
            return Err(SubdivError::OpenSubdiv("the face-varying refiner could not be created".to_string()));
        }
        let mut refiners = Refiners { topology, primvars: std::ptr::null_mut() };
        let mut uniform: sys::far::topology_refiner::UniformRefinementOptions = std::mem::zeroed();
        uniform._bitfield_1 =
            sys::far::topology_refiner::UniformRefinementOptions::new_bitfield_1(level as u32, false as _, true as _);
        (*topology).RefineUniform(uniform);
        refiners.primvars = sys::far::PrimvarRefiner_create(topology);
        if refiners.primvars.is_null() {
            return Err(SubdivError::OpenSubdiv("PrimvarRefiner_create returned null".to_string()));
        }
        Ok(refiners)
    }
}
