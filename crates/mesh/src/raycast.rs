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
            let (x, y) = (k % w, k / w);
            let u = (x as f32 + 0.5) / w as f32 * 2.0 - 1.0;
            let v = 1.0 - (y as f32 + 0.5) / h as f32 * 2.0;
            let dir = view.pixel_ray(u, v);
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

/// Depth error of a mesh against reference depths (same layout), in pixels: the depth
/// difference over the pixel footprint at that depth. Returns (mean, 95th percentile, share
/// of reference hits the mesh misses).
pub fn depth_error_px(mesh_depth: &[Option<f32>], reference: &[Option<f32>], pixel_angle: f32) -> (f32, f32, f32) {
    let mut errors = Vec::new();
    let (mut refs, mut missed) = (0usize, 0usize);
    for (m, r) in mesh_depth.iter().zip(reference) {
        let Some(r) = r else { continue };
        refs += 1;
        match m {
            Some(m) => errors.push((m - r).abs() / (r * pixel_angle)),
            None => missed += 1,
        }
    }
    if errors.is_empty() {
        return (0.0, 0.0, if refs == 0 { 0.0 } else { 1.0 });
    }
    errors.sort_by(f32::total_cmp);
    let mean = errors.iter().sum::<f32>() / errors.len() as f32;
    let p95 = errors[(errors.len() * 95 / 100).min(errors.len() - 1)];
    (mean, p95, missed as f32 / refs.max(1) as f32)
}
