//! The trunks of the newer templates: a crustacean's carapace, a snake's body, a frog's.

use std::f32::consts::PI;

use super::profile::{arc, bellied, ellipse, lerp, rounding, smoothstep, tube};
use super::{Shape, Values};

/// A carapace (t from the back to the rostrum): an oval outline in top view, domed above and
/// flat below, narrowing at the front by `front`. A crab's is wider than long.
pub fn crustacean(p: &Values, joints: &[f32]) -> Shape {
    let (l, w, aspect, front, blunt) = (p.m("length"), p.m("width"), p.x("aspect"), p.x("front"), p.x("bluntness"));
    tube(
        arc(l, 0.0, 9, 0.5),
        |t| {
            let outline = libm::powf(libm::sinf(PI * t).max(0.0), 1.0 - 0.8 * blunt).max(0.3);
            let half = w * outline * lerp(1.0, 1.0 - front, smoothstep(0.55, 1.0, t)) * rounding(t, 0.1, 0.6);
            bellied(ellipse(half * aspect, half), -0.2)
        },
        joints,
    )
}

/// A snake (t from the tail tip to the head end): round, a little flat below, tapering over
/// its last `tail` share, narrowing to `neck` just behind the head.
pub fn serpent(p: &Values, joints: &[f32]) -> Shape {
    let (l, r, aspect, tail, neck) = (p.m("length"), p.m("radius"), p.x("aspect"), p.x("tail"), p.x("neck"));
    tube(
        arc(l, 0.0, 29, 0.5),
        |t| {
            let taper = lerp(0.12, 1.0, libm::sqrtf(smoothstep(0.0, tail, t)));
            let f = taper * lerp(1.0, neck, smoothstep(0.9, 1.0, t)) * rounding(t, 0.015, 0.6);
            bellied(ellipse(r * f * aspect, r * f), 0.06)
        },
        joints,
    )
}

/// A frog (t from the rump to the snout): squat and wide, fullest at the haunches.
pub fn frog(p: &Values, joints: &[f32]) -> Shape {
    let (l, r, aspect, haunch) = (p.m("length"), p.m("radius"), p.x("aspect"), p.x("haunch"));
    tube(
        arc(l, 0.0, 9, 0.5),
        |t| {
            let f = libm::powf(libm::sinf(PI * libm::powf(t, 0.85)).max(0.0), 0.5).max(0.3)
                * (1.0 + haunch * libm::expf(-((t - 0.3) / 0.2).powi(2)))
                * rounding(t, 0.12, 0.5);
            bellied(ellipse(r * f * aspect, r * f), 0.12)
        },
        joints,
    )
}
