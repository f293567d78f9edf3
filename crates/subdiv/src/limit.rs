//! Limit-surface positions and normals at the refined vertices, through OpenSubdiv's limit
//! stencils.
//!
//! Each refined vertex is located on the cage's ptex parameterisation (one ptex face per cage
//! quad, one per corner of any other polygon, as OpenSubdiv numbers them): the location is
//! tracked through the refinement as a linear face-varying value, so no index convention of the
//! refiner is assumed. The stencils (weights on the cage vertices, with u and v derivatives)
//! then give the limit point and its tangents.

use glam::{DVec3, Vec3};
use opensubdiv_petite::far::{LimitStencilTable, LimitStencilTableOptions, LocationArray};

use crate::topology::{self, Role, Uniform};
use crate::{ControlMesh, SubdivError, linear};

/// A point of the cage's ptex parameterisation.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Location {
    ptex: u32,
    s: f32,
    t: f32,
}

/// Locations per limit stencil table.
const BATCH_LOCATIONS: usize = 1 << 16;

const QUAD_CORNERS: [(f32, f32); 4] = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)];

/// The first ptex face of each cage face, and the total.
fn ptex_bases(mesh: &ControlMesh) -> (Vec<u32>, usize) {
    let mut bases = Vec::with_capacity(mesh.face_vertex_counts.len());
    let mut next = 0u32;
    for &count in &mesh.face_vertex_counts {
        bases.push(next);
        next += if count == 4 { 1 } else { count };
    }
    (bases, next as usize)
}

/// The location of every vertex of the last level.
fn vertex_locations(mesh: &ControlMesh, uniform: &Uniform, bases: &[u32]) -> Result<Vec<Location>, SubdivError> {
    let vertices = uniform.at(uniform.level)?.vertex_count();
    let mut locations: Vec<Option<Location>> = vec![None; vertices];
    let mut place = |vertex: u32, location: Location| {
        locations[vertex as usize].get_or_insert(location);
    };
    if uniform.level == 0 {
        let mut start = 0;
        for (face, &count) in mesh.face_vertex_counts.iter().enumerate() {
            let corners = &mesh.face_vertex_indices[start..start + count as usize];
            for (corner, &vertex) in corners.iter().enumerate() {
                let location = if count == 4 {
                    let (s, t) = QUAD_CORNERS[corner];
                    Location { ptex: bases[face], s, t }
                } else {
                    Location { ptex: bases[face] + corner as u32, s: 0.0, t: 0.0 }
                };
                place(vertex, location);
            }
            start += count as usize;
        }
    } else {
        // Level 1 is where every polygon has become quads, each on one ptex face; below it the
        // (s, t) pairs refine linearly like any face-varying value.
        let level_one = uniform.at(1)?.face_count();
        let mut ptex_one = vec![0u32; level_one];
        let mut st_one = vec![0f32; level_one * 8];
        uniform.for_each_child(0, |parent, child, roles| {
            let count = mesh.face_vertex_counts[parent] as usize;
            let corner = roles.iter().find_map(|r| match r {
                Role::Corner(i) => Some(*i),
                _ => None,
            });
            let corner = corner.unwrap_or(0);
            ptex_one[child] = bases[parent] + if count == 4 { 0 } else { corner as u32 };
            for (j, role) in roles.iter().enumerate() {
                let (s, t) = if count == 4 {
                    let mid = |a: (f32, f32), b: (f32, f32)| (0.5 * (a.0 + b.0), 0.5 * (a.1 + b.1));
                    match *role {
                        Role::Corner(i) => QUAD_CORNERS[i],
                        Role::Edge(i) => mid(QUAD_CORNERS[i], QUAD_CORNERS[(i + 1) % 4]),
                        Role::Centre => (0.5, 0.5),
                    }
                } else {
                    // A sub-face runs from its corner (0, 0) along the next edge (s) and the
                    // previous edge (t) to the face centre (1, 1).
                    match *role {
                        Role::Corner(_) => (0.0, 0.0),
                        Role::Edge(i) if i == corner => (1.0, 0.0),
                        Role::Edge(_) => (0.0, 1.0),
                        Role::Centre => (1.0, 1.0),
                    }
                };
                st_one[(child * 4 + j) * 2] = s;
                st_one[(child * 4 + j) * 2 + 1] = t;
            }
        })?;
        let st = linear::refine_from(uniform, 1, 2, &st_one)?;
        let ancestors = uniform.ancestors(1);
        let (_, indices) = uniform.last_faces();
        for (corner, &vertex) in indices.iter().enumerate() {
            let ptex = ptex_one[ancestors[corner / 4] as usize];
            place(vertex, Location { ptex, s: st[corner * 2], t: st[corner * 2 + 1] });
        }
    }
    locations
        .into_iter()
        .enumerate()
        .map(|(vertex, l)| l.ok_or_else(|| SubdivError::OpenSubdiv(format!("refined vertex {vertex} lies on no face"))))
        .collect()
}

/// Limit positions and unit normals of the last level's vertices.
pub(crate) fn evaluate(mesh: &ControlMesh, uniform: &Uniform) -> Result<(Vec<Vec3>, Vec<Vec3>), SubdivError> {
    let (bases, ptex_count) = ptex_bases(mesh);
    let locations = vertex_locations(mesh, uniform, &bases)?;

    // OpenSubdiv takes locations grouped by ptex face; `order` maps each stencil to its vertex.
    let mut by_ptex: Vec<Vec<u32>> = vec![Vec::new(); ptex_count];
    for (vertex, location) in locations.iter().enumerate() {
        by_ptex[location.ptex as usize].push(vertex as u32);
    }
    let order: Vec<u32> = by_ptex.iter().flatten().copied().collect();
    let s: Vec<f32> = order.iter().map(|&v| locations[v as usize].s).collect();
    let t: Vec<f32> = order.iter().map(|&v| locations[v as usize].t).collect();
    let refiner = topology::adaptive_refiner(mesh)?;
    let cage: Vec<DVec3> = mesh.positions.iter().map(|p| p.as_dvec3()).collect();
    let (low, high) = cage.iter().fold((DVec3::MAX, DVec3::MIN), |(l, h), &p| (l.min(p), h.max(p)));
    let mut positions = vec![Vec3::ZERO; order.len()];
    let mut normals = vec![Vec3::ZERO; order.len()];
    let mut degenerate = false;
    // Stencils cost a few hundred bytes a vertex, so a 2k-face cage at level 6 (8M vertices) would
    // need gigabytes at once: whole ptex faces go through in batches of bounded size instead.
    let mut batch = Vec::new();
    let (mut first, mut end) = (0, 0);
    for (ptex, group) in by_ptex.iter().enumerate() {
        if !group.is_empty() {
            let range = end..end + group.len();
            batch.push(LocationArray { ptex_index: ptex, s: &s[range.clone()], t: &t[range] });
            end += group.len();
        }
        if end - first >= BATCH_LOCATIONS || (ptex + 1 == ptex_count && end > first) {
            let table = LimitStencilTable::new(&refiner, &batch, None, None, LimitStencilTableOptions::default())
                .map_err(|e| SubdivError::OpenSubdiv(e.to_string()))?;
            let vertices = &order[first..end];
            degenerate |= apply(&table, vertices, &cage, (high - low).length(), &mut positions, &mut normals)?;
            batch.clear();
            first = end;
        }
    }
    if degenerate {
        fill_degenerate_normals(uniform, &positions, &mut normals);
    }
    Ok((positions, normals))
}

/// Evaluates `table`'s stencils on the cage for `vertices` (one per stencil, in order); says
/// whether any tangent pair was degenerate (its normal left zero). `size` is the cage's extent.
fn apply(
    table: &LimitStencilTable,
    vertices: &[u32],
    cage: &[DVec3],
    size: f64,
    positions: &mut [Vec3],
    normals: &mut [Vec3],
) -> Result<bool, SubdivError> {
    if table.len() != vertices.len() {
        let (got, expected) = (table.len(), vertices.len());
        return Err(SubdivError::OpenSubdiv(format!("{got} limit stencils for {expected} locations")));
    }
    let (sizes, offsets, controls) = (table.sizes(), table.offsets(), table.control_indices());
    let (weights, du, dv) = (table.weights(), table.du_weights(), table.dv_weights());
    let mut degenerate = false;
    for (stencil, &vertex) in vertices.iter().enumerate() {
        let start = u32::from(offsets[stencil]) as usize;
        let (mut p, mut pu, mut pv) = (DVec3::ZERO, DVec3::ZERO, DVec3::ZERO);
        for k in start..start + sizes[stencil] as usize {
            let control = u32::from(controls[k]) as usize;
            let point = *cage
                .get(control)
                .ok_or_else(|| SubdivError::OpenSubdiv(format!("a limit stencil names control vertex {control}")))?;
            p += point * weights[k] as f64;
            pu += point * du[k] as f64;
            pv += point * dv[k] as f64;
        }
        positions[vertex as usize] = p.as_vec3();
        // A tangent that is rounding noise (a cage tip collapsed to one point) or two nearly
        // parallel tangents give no trustworthy direction.
        let n = pu.cross(pv);
        let tiny = 1e-5 * size;
        if pu.length() > tiny
            && pv.length() > tiny
            && n.length_squared() > 1e-10 * pu.length_squared() * pv.length_squared()
        {
            normals[vertex as usize] = n.normalize().as_vec3();
        } else {
            degenerate = true;
        }
    }
    Ok(degenerate)
}

/// Where the limit tangents vanish (a collapsed cage corner), the refined faces around the vertex
/// still say which way is out.
fn fill_degenerate_normals(uniform: &Uniform, positions: &[Vec3], normals: &mut [Vec3]) {
    let (counts, indices) = uniform.last_faces();
    let around = crate::polygon_normals(positions, &counts, &indices);
    for (normal, fallback) in normals.iter_mut().zip(around) {
        if *normal == Vec3::ZERO {
            *normal = fallback;
        }
    }
}
