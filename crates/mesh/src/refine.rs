//! Putting a mesh's triangles where the cameras see them: hidden triangles culled against a
//! conservative depth buffer, then edges longer than a target on screen split until the
//! visible surface has faces about a pixel wide.
//!
//! Marching cubes spends most of its faces on slivers, on grazing ground and behind ridges;
//! culling those first lets the same triangle budget buy pixel-sized faces where the image
//! needs them. Both steps are deterministic: the buffer is a minimum (order-free), and splits
//! are decided per edge from its two endpoints alone, so neighbouring triangles agree and
//! the result is crack-free (red-green refinement).

use std::collections::HashMap;
use std::sync::atomic::{AtomicU32, Ordering};

use glam::Vec3;
use rayon::prelude::*;

use crate::{TriMesh, View};

/// Where a point lands in a view: pixel coordinates and depth along the view axis, or `None`
/// behind (or nearly at) the eye.
fn project(view: &View, p: Vec3) -> Option<(f32, f32, f32)> {
    let d = p - view.eye;
    let z = d.dot(view.forward);
    if z <= 1e-3 {
        return None;
    }
    let (tx, ty) = ((0.5 * view.hfov).tan(), (0.5 * view.vfov).tan());
    let u = (d.dot(view.right) / (z * tx) + 1.0) * 0.5 * view.width_px as f32;
    let v = (1.0 - d.dot(view.up) / (z * ty)) * 0.5 * view.height_px as f32;
    Some((u, v, z))
}

/// Per pixel, an upper bound of the depth of the nearest surface: the farthest corner depth of
/// the nearest triangle covering the pixel's centre (infinite where none does).
fn depth_bound(mesh: &TriMesh, view: &View) -> Vec<f32> {
    let (w, h) = (view.width_px as usize, view.height_px as usize);
    let buffer: Vec<AtomicU32> = (0..w * h).map(|_| AtomicU32::new(f32::INFINITY.to_bits())).collect();
    mesh.triangles.par_iter().for_each(|t| {
        let Some(c) = corners(mesh, view, t) else { return };
        let far = c[0].2.max(c[1].2).max(c[2].2);
        let area = edge(c[0], c[1], c[2]);
        if area.abs() < 1e-12 {
            return;
        }
        let (x0, x1, y0, y1) = pixel_box(&c, w, h, 0);
        for y in y0..y1 {
            for x in x0..x1 {
                let q = (x as f32 + 0.5, y as f32 + 0.5, 0.0);
                let (a, b, g) = (edge(c[1], c[2], q), edge(c[2], c[0], q), edge(c[0], c[1], q));
                let inside =
                    if area > 0.0 { a >= 0.0 && b >= 0.0 && g >= 0.0 } else { a <= 0.0 && b <= 0.0 && g <= 0.0 };
                if inside {
                    // Positive floats order as their bits do.
                    buffer[y * w + x].fetch_min(far.to_bits(), Ordering::Relaxed);
                }
            }
        }
    });
    buffer.into_iter().map(|b| f32::from_bits(b.into_inner())).collect()
}

fn corners(mesh: &TriMesh, view: &View, t: &[u32; 3]) -> Option<[(f32, f32, f32); 3]> {
    Some([
        project(view, mesh.positions[t[0] as usize])?,
        project(view, mesh.positions[t[1] as usize])?,
        project(view, mesh.positions[t[2] as usize])?,
    ])
}

fn edge(a: (f32, f32, f32), b: (f32, f32, f32), p: (f32, f32, f32)) -> f32 {
    (b.0 - a.0) * (p.1 - a.1) - (b.1 - a.1) * (p.0 - a.0)
}

/// The pixels whose centres the triangle's screen box (grown by `grow` pixels) can contain.
fn pixel_box(c: &[(f32, f32, f32); 3], w: usize, h: usize, grow: i64) -> (usize, usize, usize, usize) {
    let lo = |v: f32| (v - 0.5).floor() as i64 + 1 - grow;
    let hi = |v: f32| (v - 0.5).floor() as i64 + 1 + grow;
    let (xmin, xmax) = (c[0].0.min(c[1].0).min(c[2].0), c[0].0.max(c[1].0).max(c[2].0));
    let (ymin, ymax) = (c[0].1.min(c[1].1).min(c[2].1), c[0].1.max(c[1].1).max(c[2].1));
    let clamp = |v: i64, n: usize| v.clamp(0, n as i64) as usize;
    (clamp(lo(xmin), w), clamp(hi(xmax), w), clamp(lo(ymin), h), clamp(hi(ymax), h))
}

/// Removes the triangles no view can see: those whose nearest corner lies farther than
/// `1 + tolerance` times the depth bound of every pixel their screen box (grown by a pixel)
/// touches. Triangles off screen in some view, or reaching behind an eye, are kept. Returns how
/// many were removed; unused vertices are dropped.
pub fn cull_hidden(mesh: &mut TriMesh, views: &[View], tolerance: f32) -> usize {
    let buffers: Vec<Vec<f32>> = views.iter().map(|v| depth_bound(mesh, v)).collect();
    let keep: Vec<bool> = mesh
        .triangles
        .par_iter()
        .map(|t| {
            views.iter().zip(&buffers).any(|(view, buffer)| {
                let (w, h) = (view.width_px as usize, view.height_px as usize);
                let Some(c) = corners(mesh, view, t) else { return true };
                let near = c[0].2.min(c[1].2).min(c[2].2);
                let (x0, x1, y0, y1) = pixel_box(&c, w, h, 1);
                if x0 >= x1 || y0 >= y1 {
                    // Off screen: this view cannot hide it.
                    return true;
                }
                (y0..y1).any(|y| (x0..x1).any(|x| near <= buffer[y * w + x] * (1.0 + tolerance)))
            })
        })
        .collect();
    let removed = keep.iter().filter(|k| !**k).count();
    let triangles: Vec<[u32; 3]> = mesh.triangles.iter().zip(&keep).filter(|(_, k)| **k).map(|(t, _)| *t).collect();
    mesh.triangles = triangles;
    compact(mesh);
    removed
}

/// Merges vertices that fall in one cell of `cell_px` pixels (and as deep, relatively) in
/// `view`, each onto the cluster's first vertex, and drops the triangles that collapse:
/// marching cubes leaves many slivers a fraction of a pixel wide, which cost faces and
/// show nothing. Vertices off screen are left alone. Returns the triangles removed.
pub fn weld_slivers(mesh: &mut TriMesh, view: &View, cell_px: f32) -> usize {
    let depth_cell = cell_px * view.pixel_angle();
    let keys: Vec<Option<(i64, i64, i64)>> = mesh
        .positions
        .par_iter()
        .map(|&p| {
            let (u, v, z) = project(view, p)?;
            let on_screen = u >= 0.0 && v >= 0.0 && u <= view.width_px as f32 && v <= view.height_px as f32;
            on_screen.then(|| {
                let r = (p - view.eye).length();
                (
                    (u / cell_px).floor() as i64,
                    (v / cell_px).floor() as i64,
                    (libm::logf(r.max(z)) / depth_cell).floor() as i64,
                )
            })
        })
        .collect();
    let mut first: HashMap<(i64, i64, i64), u32> = HashMap::new();
    let target: Vec<u32> = keys
        .iter()
        .enumerate()
        .map(|(i, k)| match k {
            Some(k) => *first.entry(*k).or_insert(i as u32),
            None => i as u32,
        })
        .collect();
    let before = mesh.triangles.len();
    let triangles: Vec<[u32; 3]> = mesh
        .triangles
        .iter()
        .map(|t| t.map(|i| target[i as usize]))
        .filter(|t| t[0] != t[1] && t[1] != t[2] && t[2] != t[0])
        .collect();
    mesh.triangles = triangles;
    compact(mesh);
    before - mesh.triangles.len()
}

/// Drops vertices no triangle uses (positions only: call before any per-vertex data exists).
fn compact(mesh: &mut TriMesh) {
    let mut index = vec![u32::MAX; mesh.positions.len()];
    let mut positions = Vec::new();
    for t in &mut mesh.triangles {
        for i in t.iter_mut() {
            if index[*i as usize] == u32::MAX {
                index[*i as usize] = positions.len() as u32;
                positions.push(mesh.positions[*i as usize]);
            }
            *i = index[*i as usize];
        }
    }
    mesh.positions = positions;
}

/// The longest an edge looks in any of the views, pixels (0 where it reaches behind every eye).
fn screen_length(views: &[View], a: Vec3, b: Vec3) -> f32 {
    views
        .iter()
        .filter_map(|v| {
            let (pa, pb) = (project(v, a)?, project(v, b)?);
            let (w, h) = (v.width_px as f32, v.height_px as f32);
            let off = (pa.0.max(pb.0) < -2.0 || pa.0.min(pb.0) > w + 2.0)
                || (pa.1.max(pb.1) < -2.0 || pa.1.min(pb.1) > h + 2.0);
            (!off).then(|| libm::hypotf(pa.0 - pb.0, pa.1 - pb.1))
        })
        .fold(0.0, f32::max)
}

/// Splits edges longer than `target_px` on screen, in passes that halve them, until none is
/// or `max_triangles` would be passed (the longest edges go first). Each new vertex is the
/// edge's midpoint moved by `place` (to project it onto the true surface). Returns the passes
/// made.
pub fn refine_to_pixels<P: Fn(Vec3) -> Vec3 + Sync>(
    mesh: &mut TriMesh,
    views: &[View],
    target_px: f32,
    max_triangles: usize,
    max_passes: u32,
    place: &P,
) -> u32 {
    for pass in 0..max_passes {
        // Every edge once, with its screen length, in first-seen order.
        let mut edges: HashMap<(u32, u32), usize> = HashMap::new();
        let mut list: Vec<(u32, u32)> = Vec::new();
        for t in &mesh.triangles {
            for k in 0..3 {
                let key = ordered(t[k], t[(k + 1) % 3]);
                edges.entry(key).or_insert_with(|| {
                    list.push(key);
                    list.len() - 1
                });
            }
        }
        let lengths: Vec<f32> = list
            .par_iter()
            .map(|&(a, b)| screen_length(views, mesh.positions[a as usize], mesh.positions[b as usize]))
            .collect();
        let mut long: Vec<usize> = (0..list.len()).filter(|&e| lengths[e] > target_px).collect();
        if long.is_empty() {
            return pass;
        }
        // A split edge adds a triangle on each side.
        let room = max_triangles.saturating_sub(mesh.triangles.len()) / 2;
        if long.len() > room {
            long.sort_by(|&x, &y| lengths[y].total_cmp(&lengths[x]).then(x.cmp(&y)));
            long.truncate(room);
            long.sort_unstable();
        }
        if long.is_empty() {
            return pass;
        }
        let base = mesh.positions.len() as u32;
        let midpoints: Vec<Vec3> = long
            .par_iter()
            .map(|&e| {
                let (a, b) = list[e];
                place(0.5 * (mesh.positions[a as usize] + mesh.positions[b as usize]))
            })
            .collect();
        let mut split: HashMap<(u32, u32), u32> = HashMap::with_capacity(long.len());
        for (k, &e) in long.iter().enumerate() {
            split.insert(list[e], base + k as u32);
        }
        mesh.positions.extend(midpoints);
        let positions = &mesh.positions;
        let triangles: Vec<[u32; 3]> =
            mesh.triangles.iter().flat_map(|t| split_triangle(*t, &split, positions)).collect();
        mesh.triangles = triangles;
        if long.len() == room {
            return pass + 1;
        }
    }
    max_passes
}

fn ordered(a: u32, b: u32) -> (u32, u32) {
    if a < b { (a, b) } else { (b, a) }
}

/// A triangle's children once its split edges have midpoints (winding kept).
fn split_triangle(t: [u32; 3], split: &HashMap<(u32, u32), u32>, positions: &[Vec3]) -> Vec<[u32; 3]> {
    let mid: [Option<u32>; 3] = std::array::from_fn(|k| split.get(&ordered(t[k], t[(k + 1) % 3])).copied());
    match mid.iter().filter(|m| m.is_some()).count() {
        0 => vec![t],
        3 => {
            let [ab, bc, ca] = mid.map(Option::unwrap);
            vec![[t[0], ab, ca], [ab, t[1], bc], [ca, bc, t[2]], [ab, bc, ca]]
        }
        1 => {
            // Rotate so the split edge is (a, b).
            let k = mid.iter().position(Option::is_some).unwrap();
            let (a, b, c, m) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3], mid[k].unwrap());
            vec![[a, m, c], [m, b, c]]
        }
        _ => {
            // Rotate so the unsplit edge is (c, a): edges (a, b) and (b, c) are split.
            let k = (mid.iter().position(Option::is_none).unwrap() + 1) % 3;
            let (a, b, c) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
            let (ab, bc) = (mid[k].unwrap(), mid[(k + 1) % 3].unwrap());
            // The quad (a, ab, bc, c) by its shorter diagonal.
            let p = |i: u32| positions[i as usize];
            if p(a).distance_squared(p(bc)) <= p(ab).distance_squared(p(c)) {
                vec![[ab, b, bc], [a, ab, bc], [a, bc, c]]
            } else {
                vec![[ab, b, bc], [a, ab, c], [ab, bc, c]]
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::height_grid;

    fn view() -> View {
        let eye = Vec3::new(0.0, 0.0, 2.0);
        let forward = Vec3::new(1.0, 0.0, -0.3).normalize();
        let right = forward.cross(Vec3::Z).normalize();
        View { eye, forward, right, up: right.cross(forward), hfov: 1.2, vfov: 0.7, width_px: 96, height_px: 54 }
    }

    /// A ground plane with a wall across it: the ground behind the wall is hidden.
    fn walled() -> TriMesh {
        let mut ground = height_grid((0.0, -5.0), (60.0, 10.0), (60, 10), |_, _| 0.0);
        let wall = height_grid((-20.0, 0.0), (40.0, 30.0), (20, 15), |_, _| 0.0);
        let base = ground.positions.len() as u32;
        // Stand the wall up at x = 10, facing the camera (-x).
        ground.positions.extend(wall.positions.iter().map(|p| Vec3::new(10.0, p.x, p.y - 10.0)));
        ground.triangles.extend(wall.triangles.iter().map(|t| [t[0] + base, t[2] + base, t[1] + base]));
        ground
    }

    #[test]
    fn culling_removes_what_the_wall_hides_and_keeps_what_shows() {
        let mut mesh = walled();
        let before = depth_bound(&mesh, &view());
        let removed = cull_hidden(&mut mesh, &[view()], 0.02);
        mesh.check().unwrap();
        assert!(removed > 0, "nothing culled");
        assert!(mesh.positions.iter().all(|p| p.x <= 11.5), "ground behind the wall survived");
        // Every pixel that saw a surface still sees one at the same depth.
        let after = depth_bound(&mesh, &view());
        for (b, a) in before.iter().zip(&after) {
            assert!(b.is_infinite() == a.is_infinite() && (b.is_infinite() || (a - b).abs() < 1e-4), "{b} -> {a}");
        }
    }

    #[test]
    fn refinement_brings_edges_under_the_target_without_cracks() {
        let mut mesh = height_grid((1.0, -4.0), (12.0, 8.0), (4, 4), |_, _| 0.0);
        let open_before = mesh.open_edge_count();
        let passes = refine_to_pixels(&mut mesh, &[view()], 2.0, usize::MAX, 24, &|p| p);
        mesh.check().unwrap();
        mesh.check_manifold().unwrap();
        assert!(passes > 2, "{passes} passes");
        // No crack: the open boundary grows only by the splits along it.
        let longest = mesh
            .triangles
            .iter()
            .flat_map(|t| (0..3).map(move |k| (t[k], t[(k + 1) % 3])))
            .map(|(a, b)| screen_length(&[view()], mesh.positions[a as usize], mesh.positions[b as usize]))
            .fold(0.0, f32::max);
        assert!(longest <= 2.0, "an edge of {longest} px is left");
        assert!(mesh.open_edge_count() >= open_before);
        let area: f32 = mesh
            .triangles
            .iter()
            .map(|t| {
                let p = t.map(|i| mesh.positions[i as usize]);
                (p[1] - p[0]).cross(p[2] - p[0]).z
            })
            .sum();
        assert!((area.abs() - 2.0 * 96.0).abs() < 1e-2, "the refined grid covers {area} / 2 m², not 96");
    }

    #[test]
    fn refinement_stops_at_the_triangle_budget() {
        let mut mesh = height_grid((1.0, -4.0), (12.0, 8.0), (4, 4), |_, _| 0.0);
        refine_to_pixels(&mut mesh, &[view()], 0.5, 400, 12, &|p| p);
        mesh.check_manifold().unwrap();
        assert!(mesh.triangle_count() <= 400, "{} triangles", mesh.triangle_count());
        assert!(mesh.triangle_count() > 200, "{} triangles", mesh.triangle_count());
    }

    #[test]
    fn refinement_places_new_vertices() {
        let mut mesh = height_grid((1.0, -4.0), (12.0, 8.0), (2, 2), |_, _| 0.0);
        refine_to_pixels(&mut mesh, &[view()], 4.0, usize::MAX, 8, &|p| p + Vec3::Z);
        assert!(mesh.positions.iter().any(|p| p.z > 0.5));
    }
}
