//! Each part kind's shape in its own frame, from its parameters.

use std::f32::consts::PI;

use glam::Vec3;

use super::limbs::{fin, leg};
use super::profile::{arc, bellied, ellipse, lerp, polyline, rounding, smoothstep, tube};
use super::{PartKind, Shape, Values};
use super::{bodies, mouth};
use crate::cage::{RING, ring_angle};

/// The shape of a part from its parameters.
pub fn shape(kind: PartKind, p: &Values) -> Shape {
    use PartKind::*;
    let joints = kind.joints();
    match kind {
        BodyQuadruped => {
            let (l, r0, r1) = (p.m("length"), p.m("start_radius"), p.m("end_radius"));
            let (rib, flank, aspect, arch) = (p.x("ribcage"), p.x("flank"), p.x("aspect"), p.x("spine_arch"));
            let muscles = [p.x("shoulder"), p.x("haunch"), p.x("belly")];
            let n = 11;
            let centre = (0..n)
                .map(|i| {
                    let t = i as f32 / (n - 1) as f32;
                    Vec3::new((t - 0.5) * l, 0.0, arch * l * libm::sinf(PI * t))
                })
                .collect();
            tube(
                centre,
                |t| {
                    let r = lerp(r0, r1, t)
                        * (1.0
                            + rib * libm::expf(-((t - 0.72) / 0.18).powi(2))
                            + flank * libm::expf(-((t - 0.4) / 0.2).powi(2)))
                        * rounding(t, 0.16, 0.35);
                    muscled(bellied(ellipse(r * aspect, r), 0.08), t, muscles)
                },
                joints,
            )
        }
        BodyBird => {
            let (l, r, aspect, full) = (p.m("length"), p.m("radius"), p.x("aspect"), p.x("fullness"));
            let centre = arc(l, 0.0, 9, 0.5);
            tube(
                centre,
                |t| {
                    let f = libm::powf(libm::sinf(PI * libm::powf(t, 0.8)).max(0.0), full).max(0.22);
                    bellied(ellipse(r * aspect * f, r * f), 0.1)
                },
                joints,
            )
        }
        BodyFish => {
            let (l, r, aspect, peak, ped) = (p.m("length"), p.m("radius"), p.x("aspect"), p.x("peak"), p.x("peduncle"));
            let centre = arc(l, 0.0, 11, 0.5);
            // t runs tail (0) to head (1); the deepest point sits `peak` behind the head.
            let e = libm::logf(0.5) / libm::logf(1.0 - peak);
            tube(
                centre,
                |t| {
                    let f = ped + (1.0 - ped) * libm::sinf(PI * libm::powf(t, e)) * rounding(t, 0.12, 0.4);
                    let f = f.max(ped) * rounding(t, 0.06, 0.5);
                    ellipse(r * f, r * f / aspect)
                },
                joints,
            )
        }
        BodyBeetle => {
            let (l, r, aspect, thorax, waist) =
                (p.m("length"), p.m("radius"), p.x("aspect"), p.x("thorax"), p.x("waist"));
            let centre = arc(l, 0.0, 13, 0.5);
            let cut = 1.0 - thorax;
            tube(
                centre,
                |t| {
                    // Wing cases round at the back; the pronotum a little narrower, round in front.
                    let lobe = if t < cut {
                        libm::sqrtf((1.0 - (1.0 - t / cut).powi(2)).max(0.0))
                    } else {
                        0.85 * libm::sqrtf((1.0 - ((t - cut) / thorax).powi(3)).max(0.0))
                    };
                    let dip = 1.0 - (1.0 - waist) * libm::expf(-((t - cut) / 0.04).powi(2));
                    let f = (lobe * dip).max(0.2) * rounding(t, 0.08, 0.4);
                    bellied(ellipse(r * aspect * f, r * f), -0.15)
                },
                joints,
            )
        }
        Head => {
            let (l, r, snout, aspect, drop) =
                (p.m("length"), p.m("radius"), p.x("snout"), p.x("aspect"), p.x("snout_drop"));
            let n = 9;
            let centre = (0..n)
                .map(|i| {
                    let t = i as f32 / (n - 1) as f32;
                    Vec3::new((t - 0.25) * l, 0.0, -drop * r * smoothstep(0.3, 1.0, t))
                })
                .collect();
            tube(
                centre,
                |t| {
                    let f = lerp(1.0, snout, smoothstep(0.25, 0.85, t)) * rounding(t, 0.2, 0.35);
                    ellipse(r * aspect * f, r * f)
                },
                joints,
            )
        }
        Jaw => {
            let (l, r0, r1, aspect, open) =
                (p.m("length"), p.m("start_radius"), p.m("end_radius"), p.x("aspect"), p.x("open"));
            tube(
                arc(l, -open, 6, 0.0),
                |t| {
                    let r = lerp(r0, r1, t) * rounding(t, 0.2, 0.4);
                    ellipse(r * aspect, r)
                },
                joints,
            )
        }
        Eye => {
            let r = p.m("radius");
            tube(
                arc(2.0 * r, 0.0, 6, 0.5),
                |t| {
                    let f = libm::sqrtf((1.0 - (2.0 * t - 1.0).powi(2)).max(0.0)).max(0.3);
                    ellipse(r * f, r * f)
                },
                joints,
            )
        }
        Nose => {
            let (r, flat) = (p.m("radius"), p.x("flatness"));
            tube(
                arc(1.2 * r, 0.0, 5, 0.5),
                |t| {
                    let f = libm::sqrtf((1.0 - (2.0 * t - 1.0).powi(2)).max(0.0)).max(0.3);
                    ellipse(r * flat * f, r * f)
                },
                joints,
            )
        }
        Ear => {
            let (l, w, th, curl) = (p.m("length"), p.m("width"), p.x("thickness"), p.x("curl"));
            tube(
                arc(l, curl, 6, 0.15),
                |t| {
                    let f = (libm::powf(1.0 - t, 0.6) * rounding(t, 0.15, 0.5)).max(0.12);
                    ellipse(w * th * f, w * f)
                },
                joints,
            )
        }
        Horn => {
            let (l, r0, r1, curl, dens, depth) = (
                p.m("length"),
                p.m("start_radius"),
                p.m("end_radius"),
                p.x("curl"),
                p.x("ridge_density"),
                p.x("ridge_depth"),
            );
            tube(
                arc(l, curl, 14, 0.1),
                |t| {
                    let ridge = 1.0 - depth * libm::sinf(PI * dens * t).powi(2) * (1.0 - t);
                    let r = lerp(r0, r1, t) * ridge * rounding(t, 0.06, 0.5);
                    ellipse(r, r)
                },
                joints,
            )
        }
        Beak => {
            let (l, r, aspect, hook) = (p.m("length"), p.m("start_radius"), p.x("aspect"), p.x("hook"));
            let n = 7;
            let mut centre = arc(l, 0.0, n, 0.15);
            for (i, c) in centre.iter_mut().enumerate() {
                let t = i as f32 / (n - 1) as f32;
                c.z -= l * libm::sinf(hook.to_radians()) * 0.5 * t * t;
            }
            tube(
                centre,
                |t| {
                    let f = libm::powf(1.0 - t, 0.9).max(0.08) * rounding(t, 0.1, 0.7);
                    ellipse(r * aspect * f, r * f)
                },
                joints,
            )
        }
        Neck => {
            let (l, r0, r1, curl) = (p.m("length"), p.m("start_radius"), p.m("end_radius"), p.x("curl"));
            tube(
                arc(l, curl, 7, 0.1),
                |t| {
                    let r = lerp(r0, r1, t) * rounding(t, 0.1, 0.6);
                    ellipse(r, r * 0.9)
                },
                joints,
            )
        }
        LegFront | LegBack | LegBird | LegInsect => leg(kind, p),
        Hoof => {
            let (r, h, flare) = (p.m("radius"), p.m("height"), p.x("flare"));
            tube(
                arc(h, 0.0, 5, 0.2),
                |t| {
                    let f = lerp(1.0, flare, t) * rounding(t, 0.1, 0.8);
                    ellipse(r * f, r * f)
                },
                joints,
            )
        }
        Claw | Mandible => {
            let (l, r, curl) = (p.m("length"), p.m("start_radius"), p.x("curl"));
            let aspect = if kind == Mandible { p.x("aspect") } else { 1.0 };
            tube(
                arc(l, curl, 6, 0.2),
                |t| {
                    let f = libm::powf(1.0 - t, 0.8).max(0.1) * rounding(t, 0.1, 0.7);
                    ellipse(r * f * aspect, r * f)
                },
                joints,
            )
        }
        Tail => {
            let (l, r0, r1, curl, aspect) =
                (p.m("length"), p.m("start_radius"), p.m("end_radius"), p.x("curl"), p.x("aspect"));
            tube(
                arc(l, curl, 10, 0.1),
                |t| {
                    let r = lerp(r0, r1, t) * rounding(t, 0.08, 0.45);
                    ellipse(r * aspect, r)
                },
                joints,
            )
        }
        Wing => {
            let (l, r, sweep) = (p.m("length"), p.m("start_radius"), p.x("sweep"));
            // The arm bends toward the part's up at the elbow and wrist; the template rolls
            // the wing so that its up is backward.
            let (centre, _) = polyline(&[(0.4 * l, 0.0), (0.35 * l, sweep * 0.5), (0.25 * l, sweep)], 2);
            tube(
                centre,
                |t| {
                    let f = lerp(1.0, 0.35, t) * rounding(t, 0.08, 0.5);
                    ellipse(r * 0.6 * f, r * f)
                },
                joints,
            )
        }
        TailFan => {
            let (l, r) = (p.m("length"), p.m("start_radius"));
            tube(
                arc(l, 0.0, 4, 0.3),
                |t| {
                    let f = lerp(1.0, 0.6, t) * rounding(t, 0.2, 0.5);
                    ellipse(r * 0.6 * f, r * f)
                },
                joints,
            )
        }
        Fin | Membrane => fin(p),
        BodyCrustacean => bodies::crustacean(p, joints),
        BodySerpent => bodies::serpent(p, joints),
        BodyFrog => bodies::frog(p, joints),
        Antenna => antenna(p, joints),
        Eyelid => mouth::eyelid(p),
        Teeth => mouth::teeth(p),
        Tongue => mouth::tongue(p, joints),
    }
}

/// Muscle and fat under the skin of a quadruped's trunk (t from rump to chest): the shoulder
/// over the front legs and the haunch over the hind legs swell the upper flanks, the belly
/// sags between the legs, so that the silhouette is not a capsule's.
fn muscled(mut p: [f32; RING], t: f32, [shoulder, haunch, belly]: [f32; 3]) -> [f32; RING] {
    let bump = |centre: f32, width: f32| libm::expf(-((t - centre) / width).powi(2));
    for (j, r) in p.iter_mut().enumerate() {
        let a = ring_angle(j);
        let (up, side) = (libm::cosf(a), libm::sinf(a).abs());
        let flank = side * smoothstep(-0.4, 0.5, up);
        let below = (-up).max(0.0).powf(1.5);
        *r *= 1.0
            + shoulder * bump(0.8, 0.1) * flank
            + haunch * bump(0.2, 0.11) * flank
            + belly * bump(0.48, 0.17) * below;
    }
    p
}

/// A feeler or an eye stalk: a thin jointed tube bending toward its up.
fn antenna(p: &Values, joints: &[f32]) -> Shape {
    let (l, r0, r1, curl) = (p.m("length"), p.m("start_radius"), p.m("end_radius"), p.x("curl"));
    tube(
        arc(l, curl, 10, 0.0),
        |t| {
            let r = lerp(r0, r1, t) * rounding(t, 0.05, 0.6);
            ellipse(r, r)
        },
        joints,
    )
}
