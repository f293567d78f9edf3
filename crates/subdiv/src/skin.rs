//! Skin weights carried through the refinement.

use strata_mesh::skin::Influences;

use crate::topology::{self, Uniform};
use crate::{ControlMesh, SubdivError};

/// Refines the cage's skin influences (`influences` per cage vertex) to `level`.
///
/// Each joint actually used becomes one column of a dense vertex primvar, refined with the vertex
/// rules (positive stencil weights summing to 1, so a refined column stays within the range of
/// the cage weights it mixes). A refined vertex may then feel more than `influences` joints; the
/// largest `influences` are kept (ties to the lower joint index) and renormalised to sum 1. The
/// truncation only drops the smallest weights, and it is harmless for agreement: the render
/// (UsdSkel on the realized mesh) and the ground truth both skin with these refined, truncated
/// weights, never with the dense ones. Unused slots get joint 0 with weight 0.
pub fn refine_skin(
    mesh: &ControlMesh,
    level: u32,
    influences: usize,
    joint_indices: &[u32],
    joint_weights: &[f32],
) -> Result<Influences, SubdivError> {
    topology::validate(mesh, level)?;
    check_skin(mesh.positions.len(), influences, joint_indices, joint_weights)?;

    let mut used: Vec<u32> =
        joint_indices.iter().zip(joint_weights).filter(|&(_, &w)| w > 0.0).map(|(&j, _)| j).collect();
    used.sort_unstable();
    used.dedup();
    let columns = used.len();
    let mut dense = vec![0f32; mesh.positions.len() * columns];
    for (slot, (&joint, &weight)) in joint_indices.iter().zip(joint_weights).enumerate() {
        if weight > 0.0 {
            let column = used.binary_search(&joint).expect("every weighted joint is a column");
            dense[(slot / influences) * columns + column] += weight;
        }
    }

    let refined = Uniform::new(mesh, level)?.refine_vertex_primvar(columns, &dense)?;
    let vertices = refined.len() / columns;
    let mut out = Influences {
        per_point: influences,
        joints: Vec::with_capacity(vertices * influences),
        weights: Vec::with_capacity(vertices * influences),
    };
    let mut row: Vec<(u32, f32)> = Vec::with_capacity(columns);
    for vertex in 0..vertices {
        row.clear();
        let weights = &refined[vertex * columns..(vertex + 1) * columns];
        row.extend(used.iter().zip(weights).filter(|&(_, &w)| w > 0.0).map(|(&j, &w)| (j, w)));
        row.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
        row.truncate(influences);
        let total: f32 = row.iter().map(|&(_, w)| w).sum();
        for k in 0..influences {
            let (joint, weight) = row.get(k).map_or((0, 0.0), |&(j, w)| (j, w / total));
            out.joints.push(joint);
            out.weights.push(weight);
        }
    }
    Ok(out)
}

fn check_skin(vertices: usize, influences: usize, indices: &[u32], weights: &[f32]) -> Result<(), SubdivError> {
    if influences == 0 {
        return Err(SubdivError::ZeroWidth { what: "skin influences".to_string() });
    }
    for (what, got) in [("joint_indices", indices.len()), ("joint_weights", weights.len())] {
        if got != vertices * influences {
            return Err(SubdivError::CountMismatch {
                what: format!("{what} ({influences} per vertex)"),
                expected: vertices * influences,
                got,
            });
        }
    }
    if let Some(index) = weights.iter().position(|w| !(w.is_finite() && *w >= 0.0)) {
        return Err(SubdivError::Invalid {
            what: format!("joint weight {index} is {}, not finite and >= 0", weights[index]),
        });
    }
    for (vertex, row) in weights.chunks(influences).enumerate() {
        if row.iter().sum::<f32>() <= 0.0 {
            return Err(SubdivError::Invalid { what: format!("cage vertex {vertex} has no skin weight") });
        }
    }
    Ok(())
}
