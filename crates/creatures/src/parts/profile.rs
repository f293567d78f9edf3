//! The small shapes every part is made of: polar profiles, centre lines, tubes.

use glam::Vec3;

use super::Shape;
use crate::cage::{RING, ring_angle};

/// An elliptic polar profile: `up` radius along +Z, `side` along +Y.
pub fn ellipse(up: f32, side: f32) -> [f32; RING] {
    std::array::from_fn(|j| {
        let a = ring_angle(j);
        let (c, s) = (libm::cosf(a) / up.max(1e-6), libm::sinf(a) / side.max(1e-6));
        1.0 / libm::sqrtf(c * c + s * s)
    })
}

/// A profile that is fuller below (a belly) or above: `k` > 0 widens the bottom.
pub fn bellied(mut p: [f32; RING], k: f32) -> [f32; RING] {
    for (j, r) in p.iter_mut().enumerate() {
        *r *= 1.0 - k * libm::cosf(ring_angle(j));
    }
    p
}

/// 1 in the middle of a part, falling to `pinch` at its ends over `zone` of its length, round.
pub fn rounding(t: f32, zone: f32, pinch: f32) -> f32 {
    let e = (t.min(1.0 - t) / zone).clamp(0.0, 1.0);
    pinch + (1.0 - pinch) * libm::sqrtf(1.0 - (1.0 - e) * (1.0 - e))
}

/// A centre line from polar segments (length, angle from +X toward +Z in degrees), each cut
/// into `per` pieces; returns the points and the fractions of length at the segment ends.
pub fn polyline(segments: &[(f32, f32)], per: usize) -> (Vec<Vec3>, Vec<f32>) {
    let total: f32 = segments.iter().map(|s| s.0).sum();
    let mut points = vec![Vec3::ZERO];
    let mut corners = vec![0.0];
    let mut at = Vec3::ZERO;
    let mut run = 0.0;
    for &(len, deg) in segments {
        let dir = Vec3::new(libm::cosf(deg.to_radians()), 0.0, libm::sinf(deg.to_radians()));
        for k in 1..=per {
            points.push(at + dir * len * k as f32 / per as f32);
        }
        at += dir * len;
        run += len;
        corners.push(run / total.max(1e-9));
    }
    (points, corners)
}

/// A smoothly bending centre line: `n` points over `length`, turning `curl` degrees in total
/// toward +Z, starting at `x0` (a fraction of the length behind the origin).
pub fn arc(length: f32, curl: f32, n: usize, x0: f32) -> Vec<Vec3> {
    let step = length / (n - 1) as f32;
    let mut at = Vec3::new(-x0 * length, 0.0, 0.0);
    let mut out = vec![at];
    for k in 1..n {
        let a = (curl * (k as f32 - 0.5) / (n - 1) as f32).to_radians();
        at += Vec3::new(libm::cosf(a), 0.0, libm::sinf(a)) * step;
        out.push(at);
    }
    out
}

pub fn tube(centre: Vec<Vec3>, radius: impl Fn(f32) -> [f32; RING], joints: &[f32]) -> Shape {
    let n = centre.len();
    let profiles = (0..n).map(|i| radius(i as f32 / (n - 1) as f32)).collect();
    Shape::Tube { centre, profiles, joints: joints.to_vec() }
}

pub fn lerp(a: f32, b: f32, t: f32) -> f32 {
    a + (b - a) * t
}

pub fn smoothstep(a: f32, b: f32, x: f32) -> f32 {
    let t = ((x - a) / (b - a)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}
