//! Catmull-Clark refinement of control cages through Pixar's OpenSubdiv (`opensubdiv-petite`).
//!
//! A creature is modelled as a coarse control cage; the stages author the refined surface as
//! realized geometry (`subdivisionScheme = "none"`) so that Cycles and the ground truth see the
//! same triangles. [`refine`] refines a cage uniformly to a level, with its vertex and
//! face-varying primvars, and puts the refined vertices on the limit surface; [`refine_skin`]
//! carries skin weights through the same refinement; [`level_for`] picks the level from the
//! cage's pixel footprint.
//!
//! Boundaries (fins, ears) follow OpenSubdiv's edge-and-corner rule. Everything is
//! single-threaded and deterministic: the same cage gives the same bits.

mod fvar;
mod limit;
mod linear;
mod skin;
mod topology;

use glam::Vec3;

pub use skin::refine_skin;

/// The highest uniform level accepted: each level multiplies the face count by 4, so level 6
/// turns a 2k-face cage into 8M faces, already more than any close-up needs.
pub const MAX_LEVEL: u32 = 6;

/// A Catmull-Clark control cage: polygons (triangles, quads, n-gons) over shared points,
/// counter-clockwise seen from outside (USD's right-handed orientation).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ControlMesh {
    pub positions: Vec<Vec3>,
    pub face_vertex_counts: Vec<u32>,
    pub face_vertex_indices: Vec<u32>,
}

/// A cage refined to a uniform level.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Refined {
    /// Refined vertices on the limit surface.
    pub positions: Vec<Vec3>,
    /// All 4 after level >= 1 (the cage's own counts at level 0).
    pub face_vertex_counts: Vec<u32>,
    pub face_vertex_indices: Vec<u32>,
    /// Each vertex primvar, refined with the vertex rules, in the order and width given.
    pub vertex: Vec<Vec<f32>>,
    /// Each face-varying primvar: one value-block per face-vertex of the refined faces.
    pub face_varying: Vec<Vec<f32>>,
    /// The cage face each refined face comes from.
    pub face_parent: Vec<u32>,
    /// Limit-surface normals per refined vertex (unit length, outward for a
    /// counter-clockwise cage).
    pub normals: Vec<Vec3>,
}

/// Why a cage or its primvars cannot be refined; each names what and where.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SubdivError {
    #[error("subdiv: level {level} is over the maximum {max}")]
    LevelTooHigh { level: u32, max: u32 },
    #[error("subdiv: the cage has no faces")]
    Empty,
    #[error("subdiv: face {face} has {count} vertices (at least 3 needed)")]
    FaceTooSmall { face: usize, count: u32 },
    #[error("subdiv: face-vertex {corner} (face {face}) indexes vertex {index}, but the cage has {vertices}")]
    IndexOutOfRange { face: usize, corner: usize, index: u32, vertices: usize },
    #[error("subdiv: face {face} uses vertex {index} twice")]
    RepeatedVertex { face: usize, index: u32 },
    #[error("subdiv: cage vertex {index} is used by no face")]
    UnusedVertex { index: usize },
    #[error("subdiv: {what} has {got} values, expected {expected}")]
    CountMismatch { what: String, expected: usize, got: usize },
    #[error("subdiv: {what} has a width of 0")]
    ZeroWidth { what: String },
    #[error("subdiv: {what} value {index} is not finite")]
    NotFinite { what: String, index: usize },
    #[error("subdiv: {what}")]
    Invalid { what: String },
    #[error("subdiv: OpenSubdiv failed: {0}")]
    OpenSubdiv(String),
}

/// Refines `mesh` uniformly to `level` (0 keeps the cage's topology), with its vertex primvars
/// and face-varying primvars, each given as `(width, values)`.
///
/// Positions and normals are evaluated on the limit surface at the refined vertices, so the
/// geometry at level N lies on the surface OpenSubdiv converges to. Vertex primvars are refined
/// (not limited) with the vertex rules. Face-varying primvars follow OpenSubdiv's "linear
/// boundaries" rule: corners that meet at a vertex with identical values share one value and
/// are smoothed together; seams (differing values) and open boundaries are interpolated
/// linearly, so they stay where the cage puts them.
pub fn refine(
    mesh: &ControlMesh,
    level: u32,
    vertex: &[(usize, &[f32])],
    face_varying: &[(usize, &[f32])],
) -> Result<Refined, SubdivError> {
    topology::validate(mesh, level)?;
    for (i, &(width, values)) in vertex.iter().enumerate() {
        check_primvar(&format!("vertex primvar {i}"), width, values, mesh.positions.len())?;
    }
    for (i, &(width, values)) in face_varying.iter().enumerate() {
        let what = format!("face-varying primvar {i}");
        check_primvar(&what, width, values, mesh.face_vertex_indices.len())?;
    }

    let uniform = topology::Uniform::new(mesh, level)?;
    let vertex = vertex
        .iter()
        .map(|&(width, values)| uniform.refine_vertex_primvar(width, values))
        .collect::<Result<Vec<_>, _>>()?;
    let face_varying = face_varying
        .iter()
        .map(|&(width, values)| fvar::refine_face_varying(mesh, uniform.level, width, values))
        .collect::<Result<Vec<_>, _>>()?;
    let (positions, normals) = limit::evaluate(mesh, &uniform)?;
    let (face_vertex_counts, face_vertex_indices) = uniform.last_faces();
    Ok(Refined {
        positions,
        face_vertex_counts,
        face_vertex_indices,
        vertex,
        face_varying,
        face_parent: uniform.face_parents(),
        normals,
    })
}

/// Area-weighted vertex normals of a polygon mesh: each face's Newell normal (exact for planar
/// polygons, a fair average for warped ones) summed at its corners; `Z` where nothing says.
pub fn polygon_normals(positions: &[Vec3], face_vertex_counts: &[u32], face_vertex_indices: &[u32]) -> Vec<Vec3> {
    let mut sums = vec![Vec3::ZERO; positions.len()];
    let mut start = 0;
    for &count in face_vertex_counts {
        let face = &face_vertex_indices[start..start + count as usize];
        let mut n = Vec3::ZERO;
        for (j, &a) in face.iter().enumerate() {
            let (a, b) = (positions[a as usize], positions[face[(j + 1) % face.len()] as usize]);
            n += Vec3::new((a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x), (a.x - b.x) * (a.y + b.y));
        }
        for &v in face {
            sums[v as usize] += n;
        }
        start += count as usize;
    }
    sums.into_iter().map(|n| n.normalize_or(Vec3::Z)).collect()
}

/// The uniform level at which a cage edge of `edge_m` metres, seen at `distance_m` by a camera
/// of focal length `focal_px` pixels, shrinks to at most `target_px` pixels, clamped to
/// `0..=max`. Each level halves the edge. A camera at or behind the edge, or inputs that are not
/// finite, ask for `max`: refining too much is only slower, too little is visible.
pub fn level_for(edge_m: f32, distance_m: f32, focal_px: f32, target_px: f32, max: u32) -> u32 {
    if !(distance_m > 0.0 && target_px > 0.0) {
        return max;
    }
    let mut edge_px = edge_m * focal_px / distance_m;
    if !edge_px.is_finite() {
        return max;
    }
    // Halving is exact in binary floating point, so no logarithm (and no platform libm) decides
    // the level.
    let mut level = 0;
    while edge_px > target_px && level < max {
        edge_px *= 0.5;
        level += 1;
    }
    level
}

fn check_primvar(what: &str, width: usize, values: &[f32], elements: usize) -> Result<(), SubdivError> {
    if width == 0 {
        return Err(SubdivError::ZeroWidth { what: what.to_string() });
    }
    if values.len() != width * elements {
        return Err(SubdivError::CountMismatch {
            what: format!("{what} (width {width})"),
            expected: width * elements,
            got: values.len(),
        });
    }
    if let Some(index) = values.iter().position(|v| !v.is_finite()) {
        return Err(SubdivError::NotFinite { what: what.to_string(), index });
    }
    Ok(())
}
