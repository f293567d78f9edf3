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

/// Gradient bound of FastNoise Lite 3D OpenSimplex2 per unit of frequency (measured by the
/// crate's tests, with margin).
pub const NOISE_SLOPE_3D: f64 = 8.0;

/// Cubic smoothstep of t clamped to 0..1; its slope is at most 1.5.
#[inline]
pub fn smoothstep(t: f32) -> f32 {
    let t = t.clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// Integer hash of a 2D lattice cell and a seed (a murmur-style finaliser): the same bits on
/// every machine.
#[inline]
pub fn hash2(x: i32, y: i32, seed: u32) -> u32 {
    let mut h = (x as u32).wrapping_mul(0x8da6_b343) ^ (y as u32).wrapping_mul(0xd816_3841) ^ seed;
    h ^= h >> 16;
    h = h.wrapping_mul(0x7feb_352d);
    h ^= h >> 15;
    h = h.wrapping_mul(0x846c_a68b);
    h ^ (h >> 16)
}

/// A hash's bits as a number in 0..1 (24 bits).
#[inline]
pub fn unit(h: u32) -> f32 {
    (h >> 8) as f32 * (1.0 / 16_777_216.0)
}

/// 2D Voronoi (cellular) noise in cell units: the distances to the nearest and second-nearest
/// feature points, and the nearest cell's hash. Feature points are jittered by at most a quarter
/// cell from the cell centres, so the 3x3 neighbourhood holds both nearest points exactly and
/// F1 and F2 are 1-Lipschitz (F2 - F1 is 2-Lipschitz and zero on the cell borders).
#[inline]
pub fn voronoi(x: f32, y: f32, seed: u32) -> (f32, f32, u32) {
    let (cx, cy) = (x.floor(), y.floor());
    let (ix, iy) = (cx as i32, cy as i32);
    let (fx, fy) = (x - cx, y - cy);
    let (mut d1, mut d2, mut id) = (f32::INFINITY, f32::INFINITY, 0u32);
    for j in -1..=1 {
        for i in -1..=1 {
            let h = hash2(ix + i, iy + j, seed);
            let px = i as f32 + 0.25 + 0.5 * unit(h);
            let py = j as f32 + 0.25 + 0.5 * unit(h.rotate_left(13).wrapping_mul(0x9e37_79b9));
            let (dx, dy) = (px - fx, py - fy);
            let d = dx * dx + dy * dy;
            if d < d1 {
                d2 = d1;
                d1 = d;
                id = h;
            } else if d < d2 {
                d2 = d;
            }
        }
    }
    (d1.sqrt(), d2.sqrt(), id)
}

/// Distance from p to an axis-aligned box (0 inside): a lower bound of the distance to
/// anything inside the box.
#[inline]
pub fn box_distance(p: Vec3, lo: Vec3, hi: Vec3) -> f32 {
    (lo - p).max(p - hi).max(Vec3::ZERO).length()
}
