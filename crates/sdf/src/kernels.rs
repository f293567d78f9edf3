//! The element kernels: plain functions of a point and plain parameters, no allocation and
//! no dynamic dispatch, so each could be ported line for line to a GPU kernel.

use glam::Vec3;

/// Polynomial smooth maximum of two fields (k: blend width). Its gradient is a convex
/// combination of the two, so it keeps the larger Lipschitz bound of the two.
#[inline]
pub fn smooth_max(a: f32, b: f32, k: f32) -> f32 {
    if k <= 0.0 {
        return a.max(b);
    }
    let h = (k - (a - b).abs()).max(0.0) / k;
    a.max(b) + h * h * k * 0.25
}

/// Polynomial smooth minimum (union with a fillet of width k).
#[inline]
pub fn smooth_min(a: f32, b: f32, k: f32) -> f32 {
    -smooth_max(-a, -b, k)
}

/// Exact distance to a capsule from `a` to `b` of radius `r`.
#[inline]
pub fn capsule(p: Vec3, a: Vec3, b: Vec3, r: f32) -> f32 {
    let (pa, ba) = (p - a, b - a);
    let h = (pa.dot(ba) / ba.dot(ba).max(1e-12)).clamp(0.0, 1.0);
    (pa - ba * h).length() - r
}

/// A tunnel segment: a capsule cut by a flat floor at height `floor` (an intersection, so
/// still 1-Lipschitz). The floor fraction varies per segment, which varies the cross-section.
#[inline]
pub fn tunnel(p: Vec3, a: Vec3, b: Vec3, r: f32, floor: f32) -> f32 {
    capsule(p, a, b, r).max(floor - p.z)
}

/// Height field distance bound: `(z - h) / sqrt(1 + L^2)` never exceeds the true distance
/// to the graph of an L-Lipschitz h.
#[inline]
pub fn height_field(z: f32, h: f32, lipschitz: f32) -> f32 {
    (z - h) / (1.0 + lipschitz * lipschitz).sqrt()
}

/// Sand-dune profile over one period (phase in 0..1): a long windward rise and a short, steep
/// lee face, as wind-built dunes have. Its slope is at most 4 per unit of phase.
#[inline]
pub fn dune_profile(phase: f32) -> f32 {
    let f = phase - phase.floor();
    if f < 0.75 { f / 0.75 } else { (1.0 - f) / 0.25 }
}

/// Gradient bound of FastNoise Lite OpenSimplex2 per unit of frequency (measured by the
/// crate's tests, with margin), and the fractal sum's growth of it.
pub const NOISE_SLOPE: f64 = 8.0;

pub fn fractal_slope(octaves: i64, lacunarity: f64, gain: f64) -> f64 {
    let (mut bound, mut weight, mut total) = (0.0f64, 1.0f64, 0.0f64);
    for i in 0..octaves {
        bound += weight * libm::pow(lacunarity, i as f64);
        total += weight;
        weight *= gain;
    }
    bound / total
}
