//! Curved centre lines for blades, stems, fronds and arms, built by stepping along a heading
//! that turns with the distance travelled.

use glam::Vec3;

/// A unit direction `tilt` radians from vertical towards the horizontal azimuth `azimuth`;
/// tilts past a right angle point downward (drooping tips).
pub fn heading(azimuth: f32, tilt: f32) -> Vec3 {
    let (st, ct) = libm::sincosf(tilt);
    let (sa, ca) = libm::sincosf(azimuth);
    Vec3::new(st * ca, st * sa, ct)
}

/// `segments + 1` points from `origin`, each step of `length / segments` along
/// `direction(t)` sampled at the step's middle (t in 0..1 along the path).
pub fn curve(origin: Vec3, length: f32, segments: u32, direction: impl Fn(f32) -> Vec3) -> Vec<Vec3> {
    let segments = segments.max(1);
    let step = length / segments as f32;
    let mut points = Vec::with_capacity(segments as usize + 1);
    let mut p = origin;
    points.push(p);
    for i in 0..segments {
        let t = (i as f32 + 0.5) / segments as f32;
        p += direction(t).normalize_or(Vec3::Z) * step;
        points.push(p);
    }
    points
}

/// A horizontal unit vector perpendicular to the azimuth's heading (a blade's or frond's
/// width direction).
pub fn across(azimuth: f32) -> Vec3 {
    let (sa, ca) = libm::sincosf(azimuth);
    Vec3::new(-sa, ca, 0.0)
}

/// Points below `floor` raised onto it: a blade or frond bent past the horizontal lies on the
/// ground instead of going into it.
pub fn keep_above(points: &mut [Vec3], floor: f32) {
    for p in points {
        p.z = p.z.max(floor);
    }
}

/// The point `t` (0..1 by point index) along a polyline of at least two points, and the unit
/// direction of the segment it lies on.
pub fn point_at(path: &[Vec3], t: f32) -> (Vec3, Vec3) {
    let f = t.clamp(0.0, 1.0) * (path.len() - 1) as f32;
    let i = (f as usize).min(path.len() - 2);
    (path[i].lerp(path[i + 1], f - i as f32), (path[i + 1] - path[i]).normalize_or(Vec3::Z))
}
