//! The parts of a face: eyelids that blink over the eye, a row of teeth, a tongue.

use std::f32::consts::PI;

use glam::Vec3;

use super::profile::{arc, ellipse, rounding, tube};
use super::{Shape, Values};

/// An eyelid: a spherical cap a little outside the eyeball, from behind its top to `reach`
/// degrees over its front (the eye's frame: +X out of the eye, +Z up). It turns about its
/// joint at the eye's centre, around +Y, to close; the lower lid is the upper one mirrored
/// and shallower.
pub fn eyelid(p: &Values) -> Shape {
    let (r, reach, lower) = (p.m("radius") * 1.1, p.x("reach"), p.x("lower") >= 0.5);
    let (from, to) = if lower { (-20.0f32, 0.55 * reach) } else { (-40.0, reach) };
    let (rows, cols) = (4, 7);
    let sign = if lower { -1.0 } else { 1.0 };
    let rows = (0..rows)
        .map(|i| {
            let phi = (from + (to - from) * i as f32 / (rows - 1) as f32).to_radians();
            (0..cols)
                .map(|j| {
                    // Across the eye, short of its sides.
                    let alpha = (-80.0 + 160.0 * j as f32 / (cols - 1) as f32).to_radians() * sign;
                    let (s, c) = (libm::sinf(phi), libm::cosf(phi));
                    Vec3::new(s, -c * libm::sinf(alpha), sign * c * libm::cosf(alpha)) * r
                })
                .collect()
        })
        .collect();
    Shape::Sheet { rows }
}

/// A row of teeth: one tube along a horseshoe in the part's XY plane, from the back of one
/// side round the front to the other, its height rising to a cusp per tooth (canines,
/// the third from the front on each side, `fang` times taller).
pub fn teeth(p: &Values) -> Shape {
    let (l, w, r, h, fang) = (p.m("length"), p.m("width"), p.m("radius"), p.m("height"), p.x("fang"));
    let count = p.x("count").round().max(3.0) as usize;
    let n = 2 * count + 1;
    let centre: Vec<Vec3> = (0..n)
        .map(|i| {
            let psi = PI * (i as f32 / (n - 1) as f32 - 0.5);
            Vec3::new(l * libm::cosf(psi), w * libm::sinf(psi), 0.0)
        })
        .collect();
    let canines = [((count - 1) / 2).saturating_sub(2), (count / 2 + 2).min(count - 1)].map(|k| 2 * k + 1);
    let profiles = (0..n)
        .map(|i| {
            let cusp = if i % 2 == 1 { if canines.contains(&i) { fang } else { 1.0 } } else { 0.3 };
            ellipse(0.5 * h * cusp, r * if i % 2 == 1 { 1.0 } else { 0.7 })
        })
        .collect();
    Shape::Tube { centre, profiles, joints: Vec::new() }
}

/// A tongue lying in the jaw: flat, rounded at the tip, bending by `curl`.
pub fn tongue(p: &Values, joints: &[f32]) -> Shape {
    let (l, w, th, curl) = (p.m("length"), p.m("width"), p.x("thickness"), p.x("curl"));
    tube(
        arc(l, curl, 7, 0.0),
        |t| {
            let f = (1.0 - 0.45 * t) * rounding(t, 0.2, 0.4);
            ellipse(w * th * f, w * f)
        },
        joints,
    )
}
