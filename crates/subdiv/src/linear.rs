//! Values attached to face-vertices refined linearly within each face, over OpenSubdiv's refined
//! topology: a child corner takes its parent corner's value, an edge child the mean of the edge's
//! two values, the face child the mean of all. This is how each refined vertex's parametric
//! location on its cage face is tracked (`limit.rs`).

use opensubdiv_petite::Index;

use crate::SubdivError;
use crate::topology::{Role, Uniform};

/// Refines face-varying `values` given at level `from` (`width` floats per face-vertex there)
/// down to the last level.
pub(crate) fn refine_from(
    uniform: &Uniform,
    from: usize,
    width: usize,
    values: &[f32],
) -> Result<Vec<f32>, SubdivError> {
    let mut current = values.to_vec();
    for level in from..uniform.level {
        let here = uniform.at(level)?;
        let mut offsets = Vec::with_capacity(here.face_count());
        let mut sizes = Vec::with_capacity(here.face_count());
        let mut offset = 0;
        for face in 0..here.face_count() {
            let size = here.face_vertices(Index::from(face)).map_or(0, <[Index]>::len);
            offsets.push(offset);
            sizes.push(size);
            offset += size;
        }
        let child_faces = uniform.at(level + 1)?.face_count();
        let mut next = vec![0.0f32; child_faces * 4 * width];
        uniform.for_each_child(level, |parent, child, roles| {
            let n = sizes[parent];
            let value = |corner: usize, k: usize| current[(offsets[parent] + corner % n) * width + k];
            for (j, role) in roles.iter().enumerate() {
                let out = &mut next[(child * 4 + j) * width..(child * 4 + j + 1) * width];
                for (k, slot) in out.iter_mut().enumerate() {
                    *slot = match *role {
                        Role::Corner(i) => value(i, k),
                        Role::Edge(i) => 0.5 * (value(i, k) + value(i + 1, k)),
                        Role::Centre => (0..n).map(|i| value(i, k)).sum::<f32>() / n as f32,
                    };
                }
            }
        })?;
        current = next;
    }
    Ok(current)
}
