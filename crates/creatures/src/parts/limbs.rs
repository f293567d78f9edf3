//! Legs and sheets: jointed limbs bent at their corners, fins.

use std::f32::consts::PI;

use glam::Vec3;

use super::profile::{ellipse, lerp, polyline, rounding};
use super::{PartKind, Shape, Values};

pub fn leg(kind: PartKind, p: &Values) -> Shape {
    use PartKind::*;
    let (l, r0, r1) = (p.m("length"), p.m("start_radius"), p.m("end_radius"));
    // Segments in the leg's frame (+X down the leg, +Z forward; for insects +X out, +Z up).
    let (segments, rigid_from): (Vec<(f32, f32)>, usize) = match kind {
        LegBack => {
            let (b, f) = (p.x("bend"), p.x("foot"));
            (vec![(0.34 * l, 28.0 * b), (0.36 * l, -32.0 * b), (0.22 * l, 6.0 * b), (0.08 * l * f, 80.0)], 3)
        }
        LegFront => {
            let (b, f) = (p.x("bend"), p.x("foot"));
            (vec![(0.38 * l, -30.0 * b), (0.42 * l, 14.0 * b), (0.12 * l, 8.0 * b), (0.08 * l * f, 80.0)], 3)
        }
        LegBird => {
            let b = p.x("bend");
            (vec![(0.3 * l, 45.0 * b), (0.4 * l, -28.0 * b), (0.3 * l, 4.0 * b)], 3)
        }
        _ => {
            let (lift, drop) = (p.x("lift"), p.x("drop"));
            (vec![(0.12 * l, 0.0), (0.36 * l, lift), (0.36 * l, -drop), (0.16 * l, -drop - 15.0)], 4)
        }
    };
    let (mut centre, corners) = polyline(&segments, 2);
    if kind != LegInsect {
        let lean = libm::tanf(p.x("splay").to_radians());
        for c in &mut centre {
            c.y += c.x * lean;
        }
    }
    let aspect = if kind == LegInsect { 0.8 } else { p.x("aspect") };
    let joints = corners[..rigid_from].to_vec();
    let foot_from = corners[rigid_from - 1];
    let n = centre.len();
    let profiles = (0..n)
        .map(|i| {
            let t = i as f32 / (n - 1) as f32;
            let taper = if t < foot_from { lerp(r0, r1, t / foot_from) } else { r1 };
            let r = taper * rounding(t, 0.05, 0.6);
            ellipse(r, r * aspect)
        })
        .collect();
    Shape::Tube { centre, profiles, joints }
}

pub fn fin(p: &Values) -> Shape {
    let (l, w, tip, sweep, fork, freq, depth) = (
        p.m("length"),
        p.m("width"),
        p.x("tip_width"),
        p.x("sweep"),
        p.x("fork"),
        p.x("ridge_frequency"),
        p.x("ridge_depth"),
    );
    let (rows, cols) = (5, 7);
    let rows = (0..rows)
        .map(|i| {
            let t = i as f32 / (rows - 1) as f32;
            let chord = w * lerp(1.0, tip, t) * rounding(t * 0.5 + 0.5, 0.3, 0.4).max(0.05);
            let back = sweep * w * t;
            (0..cols)
                .map(|j| {
                    let c = j as f32 / (cols - 1) as f32;
                    // The trailing half of the span is notched back by `fork` at the middle.
                    let notch = fork * l * (1.0 - (2.0 * c - 1.0).abs()) * t;
                    let ridge = depth * w * libm::sinf(PI * freq * c) * t;
                    Vec3::new(t * l - notch, ridge, -(c - 0.5) * chord - back)
                })
                .collect()
        })
        .collect();
    Shape::Sheet { rows }
}
