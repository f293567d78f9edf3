//! Per-pixel depth of a mesh seen by a [`View`], for measuring mesh error against the field.
//! Triangles are binned by their pixel bounds, so each ray tests only its own bin.

use glam::Vec3;
use rayon::prelude::*;

use crate::TriMesh;
use crate::spherical::View;

/// Distance along each pixel's centre ray to the nearest triangle (row-major, top row first),
/// `None` where the ray hits nothing. Triangles with a vertex closer than `near` to the image
/// plane are skipped.
pub fn depth_image(mesh: &TriMesh, view: &View, near: f32) -> Vec<Option<f32>> {
    let (w, h) = (view.width_px as usize, view.height_px as usize);
    let (tx, ty) = ((0.5 * view.hfov).tan(), (0.5 * view.vfov).tan());
    let project = |p: Vec3| -> Option<(f32, f32)> {
        let d = p - view.eye;
        let z = d.dot(view.forward);
        if z < near {
            return None;
        }
        let (u, v) = (d.dot(view.right) / z / tx, d.dot(view.up) / z / ty);
        Some(((u + 1.0) * 0.5 * w as f32, (1.0 - v) * 0.5 * h as f32))
    };
    let mut bins: Vec<Vec<u32>> = vec![Vec::new(); w * h];
    for (ti, t) in mesh.triangles.iter().enumerate() {
        let Some(ps) = t.iter().map(|&i| project(mesh.positions[i as usize])).collect::<Option<Vec<_>>>() else {
            continue;
        };
        let (x0, x1) = ps.iter().fold((f32::INFINITY, f32::NEG_INFINITY), |a, p| (a.0.min(p.0), a.1.max(p.0)));
        let (y0, y1) = ps.iter().fold((f32::INFINITY, f32::NEG_INFINITY), |a, p| (a.0.min(p.1), a.1.max(p.1)));
        if x1 < 0.0 || y1 < 0.0 || x0 > w as f32 || y0 > h as f32 {
            continue;
        }
        let (xa, xb) = ((x0 - 0.5).floor().max(0.0) as usize, ((x1 - 0.5).ceil() as usize).min(w - 1));
        let (ya, yb) = ((y0 - 0.5).floor().max(0.0) as usize, ((y1 - 0.5).ceil() as usize).min(h - 1));
        for y in ya..=yb {
            for x in xa..=xb {
                bins[y * w + x].push(ti as u32);
            }
        }
    }
    (0..w * h)
        .into_par_iter()
        .map(|k| {
            let dir = view.pixel_ray_of(k);
            let mut best: Option<f32> = None;
            for &ti in &bins[k] {
                let t = mesh.triangles[ti as usize].map(|i| mesh.positions[i as usize]);
                if let Some(d) = ray_triangle(view.eye, dir, t) {
                    best = Some(best.map_or(d, |b: f32| b.min(d)));
                }
            }
            best
        })
        .collect()
}

/// Möller-Trumbore, both faces.
pub fn ray_triangle(o: Vec3, d: Vec3, [a, b, c]: [Vec3; 3]) -> Option<f32> {
    let (e1, e2) = (b - a, c - a);
    let p = d.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-12 {
        return None;
    }
    let inv = 1.0 / det;
    let s = o - a;
    let u = s.dot(p) * inv;
    if !(-1e-6..=1.0 + 1e-6).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = d.dot(q) * inv;
    if v < -1e-6 || u + v > 1.0 + 1e-6 {
        return None;
    }
    let t = e2.dot(q) * inv;
    (t > 0.0).then_some(t)
}

/// Distance along the unit `dir` to the field's first sign change, from `t_min` up to
/// `t_max`. Steps are the field's own value (safe: it never overestimates distance) but no
/// shorter than `min_step * t`, and the crossing is bisected, so the result sits on the zero
/// set itself rather than wherever a tolerance happened to stop the march.
pub fn surface_depth<F: Fn(Vec3) -> f32>(
    field: &F,
    eye: Vec3,
    dir: Vec3,
    (t_min, t_max): (f32, f32),
    min_step: f32,
) -> Option<f32> {
    let (mut before, mut t) = (t_min, t_min);
    for _ in 0..200_000 {
        let d = field(eye + dir * t);
        if d < 0.0 {
            if t == t_min {
                return Some(t);
            }
            let (mut a, mut b) = (before, t);
            for _ in 0..40 {
                let m = 0.5 * (a + b);
                if field(eye + dir * m) < 0.0 { b = m } else { a = m }
            }
            return Some(0.5 * (a + b));
        }
        if t > t_max {
            return None;
        }
        before = t;
        t += d.max(min_step * t).max(1e-6);
    }
    None
}

/// A reference hit: depth along the pixel ray and |cos| of the angle between the ray and the
/// surface normal there (small where the ray grazes the surface).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    pub depth: f32,
    pub cos: f32,
}

/// The field's own depth at every pixel centre (row-major, top row first), with the surface
/// normal's slant from the field's gradient.
pub fn reference_depths<F: Fn(Vec3) -> f32 + Sync>(
    field: &F,
    view: &View,
    (t_min, t_max): (f32, f32),
) -> Vec<Option<Hit>> {
    let alpha = view.pixel_angle();
    (0..view.width_px as usize * view.height_px as usize)
        .into_par_iter()
        .map(|k| {
            let dir = view.pixel_ray_of(k);
            let depth = surface_depth(field, view.eye, dir, (t_min, t_max), 0.01 * alpha)?;
            let p = view.eye + dir * depth;
            let e = (0.1 * alpha * depth).max(1e-4);
            let g = Vec3::new(
                field(p + Vec3::X * e) - field(p - Vec3::X * e),
                field(p + Vec3::Y * e) - field(p - Vec3::Y * e),
                field(p + Vec3::Z * e) - field(p - Vec3::Z * e),
            );
            let cos = g.try_normalize().map_or(1.0, |n| n.dot(dir).abs());
            Some(Hit { depth, cos })
        })
        .collect()
}

/// A mesh's depth error against the field, in pixels at each pixel's own depth.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DepthError {
    /// Mean and 95th percentile of the image-space error: depth error times the ray's slant
    /// to the surface, over the pixel footprint (how far the surface's image moves, in px).
    pub mean_px: f32,
    pub p95_px: f32,
    /// Mean raw depth error over the pixel footprint (large where rays graze the surface).
    pub mean_depth_px: f32,
    /// Share of the field's pixels on a depth edge (a neighbour misses, or its depth jumps
    /// by more than [`EDGE_JUMP`]); they are left out of the means, where a sub-pixel shift
    /// of a silhouette would count as the whole depth jump.
    pub edge_share: f32,
    /// Share of the field's non-edge pixels where the mesh shows nothing.
    pub missed: f32,
}

/// Relative depth jump between neighbouring pixels that marks a depth edge.
pub const EDGE_JUMP: f32 = 0.05;

/// Compares pixels whose reference depth is at most `max_depth` (the meshed range).
pub fn depth_error(mesh_depth: &[Option<f32>], reference: &[Option<Hit>], view: &View, max_depth: f32) -> DepthError {
    let (w, h) = (view.width_px as usize, view.height_px as usize);
    let alpha = view.pixel_angle();
    let edge = |x: usize, y: usize, r: f32| {
        let near = [(x.wrapping_sub(1), y), (x + 1, y), (x, y.wrapping_sub(1)), (x, y + 1)];
        near.iter()
            .filter(|(a, b)| *a < w && *b < h)
            .any(|&(a, b)| reference[b * w + a].is_none_or(|n| (n.depth - r).abs() > EDGE_JUMP * r.min(n.depth)))
    };
    let (mut image, mut raw) = (Vec::new(), 0.0f64);
    let (mut hits, mut edges, mut missed) = (0usize, 0usize, 0usize);
    for (k, (m, r)) in mesh_depth.iter().zip(reference).enumerate() {
        let Some(r) = r.filter(|r| r.depth <= max_depth) else { continue };
        hits += 1;
        if edge(k % w, k / w, r.depth) {
            edges += 1;
            continue;
        }
        let Some(m) = m else {
            missed += 1;
            continue;
        };
        let px = (m - r.depth).abs() / (r.depth * alpha);
        raw += f64::from(px);
        image.push(px * r.cos);
    }
    let inner = hits - edges;
    let mut e = DepthError {
        edge_share: edges as f32 / hits.max(1) as f32,
        missed: missed as f32 / inner.max(1) as f32,
        ..DepthError::default()
    };
    if !image.is_empty() {
        e.mean_depth_px = (raw / image.len() as f64) as f32;
        e.mean_px = (image.iter().map(|&x| f64::from(x)).sum::<f64>() / image.len() as f64) as f32;
        image.sort_by(f32::total_cmp);
        e.p95_px = image[(image.len() * 95 / 100).min(image.len() - 1)];
    }
    e
}
