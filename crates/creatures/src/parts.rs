//! Part templates: each kind's named parameters (after Table 8 of the Infinigen supplement)
//! and its shape in the part's own frame (+X along the part, +Z its up, +Y its left).
//!
//! A tube is Infinigen's factored representation: a centre line as polar segments and one
//! polar profile of [`RING`] radii per ring, scaled; a sheet (a fin) is an open grid.

use std::f32::consts::PI;

use glam::Vec3;
use serde::{Deserialize, Serialize};
use strata_core::preset::{Params, Visitor};

use crate::cage::{RING, ring_angle};

/// Every part template.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PartKind {
    BodyQuadruped,
    BodyBird,
    BodyFish,
    BodyBeetle,
    Head,
    Jaw,
    Eye,
    Nose,
    Ear,
    Horn,
    Beak,
    Neck,
    LegFront,
    LegBack,
    LegBird,
    LegInsect,
    Hoof,
    Claw,
    Tail,
    Wing,
    TailFan,
    Fin,
    Mandible,
}

impl PartKind {
    pub const ALL: [PartKind; 23] = [
        PartKind::BodyQuadruped,
        PartKind::BodyBird,
        PartKind::BodyFish,
        PartKind::BodyBeetle,
        PartKind::Head,
        PartKind::Jaw,
        PartKind::Eye,
        PartKind::Nose,
        PartKind::Ear,
        PartKind::Horn,
        PartKind::Beak,
        PartKind::Neck,
        PartKind::LegFront,
        PartKind::LegBack,
        PartKind::LegBird,
        PartKind::LegInsect,
        PartKind::Hoof,
        PartKind::Claw,
        PartKind::Tail,
        PartKind::Wing,
        PartKind::TailFan,
        PartKind::Fin,
        PartKind::Mandible,
    ];

    /// The kind's name as genomes write it (snake case).
    pub fn name(self) -> String {
        let debug = format!("{self:?}");
        let mut out = String::new();
        for (i, c) in debug.chars().enumerate() {
            if c.is_uppercase() && i > 0 {
                out.push('_');
            }
            out.push(c.to_ascii_lowercase());
        }
        out
    }
}

/// Every part kind's parameters at their defaults, one section per kind (for `strata params`).
pub struct PartCatalogue;

struct KindDefaults(PartKind);

impl Params for KindDefaults {
    fn visit(&self, v: &mut dyn Visitor) {
        for s in self.0.specs() {
            v.number(s.name, s.default, s.min..=s.max, s.doc);
        }
    }
}

impl Params for PartCatalogue {
    fn visit(&self, v: &mut dyn Visitor) {
        for kind in PartKind::ALL {
            v.section(&kind.name(), &KindDefaults(kind));
        }
    }
}

/// One named parameter of a part: default, allowed range and meaning.
pub struct Spec {
    pub name: &'static str,
    pub default: f64,
    pub min: f64,
    pub max: f64,
    pub doc: &'static str,
}

const fn s(name: &'static str, default: f64, min: f64, max: f64, doc: &'static str) -> Spec {
    Spec { name, default, min, max, doc }
}

const LENGTH: Spec = s("length", 0.3, 0.002, 3.0, "length along the centre line (m)");
const START_RAD: Spec = s("start_radius", 0.05, 0.0005, 0.6, "radius at the start (m)");
const END_RAD: Spec = s("end_radius", 0.03, 0.0002, 0.6, "radius at the end (m)");
const ASPECT: Spec = s("aspect", 1.0, 0.1, 3.0, "height over width of the cross-section");
const CURL: Spec = s("curl", 0.0, -270.0, 270.0, "total bend of the centre line toward the part's up (degrees)");

impl PartKind {
    pub fn specs(self) -> &'static [Spec] {
        use PartKind::*;
        match self {
            BodyQuadruped => {
                const {
                    &[
                        LENGTH,
                        START_RAD,
                        END_RAD,
                        s("ribcage", 0.25, 0.0, 1.0, "ribcage bulge over the straight taper (fraction)"),
                        s("flank", 0.1, -0.3, 0.5, "flank (belly) fullness behind the ribcage (fraction)"),
                        ASPECT,
                        s("spine_arch", 0.04, -0.2, 0.2, "spine rise at the middle over the length"),
                    ]
                }
            }
            BodyBird => {
                const {
                    &[
                        LENGTH,
                        s("radius", 0.05, 0.002, 0.5, "largest radius (m)"),
                        ASPECT,
                        s("fullness", 0.7, 0.3, 1.5, "how full the breast is (profile exponent)"),
                    ]
                }
            }
            BodyFish => {
                const {
                    &[
                        LENGTH,
                        s("radius", 0.06, 0.002, 0.8, "largest half-height (m)"),
                        s("aspect", 1.8, 0.3, 4.0, "height over width (laterally compressed above 1)"),
                        s("peak", 0.4, 0.2, 0.8, "where the body is deepest (fraction from the head)"),
                        s("peduncle", 0.12, 0.03, 0.5, "tail stem radius as a fraction of the largest"),
                    ]
                }
            }
            BodyBeetle => {
                const {
                    &[
                        LENGTH,
                        s("radius", 0.01, 0.001, 0.1, "half-width of the wing cases (m)"),
                        s("aspect", 0.6, 0.2, 1.5, "height over width"),
                        s("thorax", 0.3, 0.15, 0.5, "pronotum length as a fraction of the body"),
                        s("waist", 0.7, 0.4, 1.0, "radius at the waist between pronotum and wing cases (fraction)"),
                    ]
                }
            }
            Head => {
                const {
                    &[
                        LENGTH,
                        s("radius", 0.08, 0.002, 0.6, "cranium radius (m)"),
                        s("snout", 0.5, 0.1, 1.2, "snout radius as a fraction of the cranium"),
                        ASPECT,
                        s(
                            "snout_drop",
                            0.1,
                            -0.5,
                            0.5,
                            "how far the snout dips below the cranium line (fraction of the radius)",
                        ),
                    ]
                }
            }
            Jaw => {
                const {
                    &[
                        LENGTH,
                        START_RAD,
                        END_RAD,
                        s("aspect", 0.5, 0.1, 2.0, "height over width"),
                        s("open", 0.0, 0.0, 40.0, "how far the jaw hangs open at rest (degrees)"),
                    ]
                }
            }
            Eye => const { &[s("radius", 0.015, 0.0003, 0.1, "eyeball radius (m)")] },
            Nose => {
                const {
                    &[
                        s("radius", 0.02, 0.0005, 0.2, "nose pad half-width (m)"),
                        s("flatness", 0.6, 0.2, 1.0, "height over width"),
                    ]
                }
            }
            Ear => {
                const {
                    &[
                        LENGTH,
                        s("width", 0.03, 0.001, 0.3, "widest half-width (m)"),
                        s("thickness", 0.25, 0.05, 1.0, "thickness over width"),
                        CURL,
                    ]
                }
            }
            Horn => {
                const {
                    &[
                        LENGTH,
                        START_RAD,
                        END_RAD,
                        CURL,
                        s("ridge_density", 6.0, 0.0, 30.0, "ridges along the horn"),
                        s("ridge_depth", 0.08, 0.0, 0.3, "ridge depth as a fraction of the radius"),
                    ]
                }
            }
            Beak => {
                const {
                    &[
                        LENGTH,
                        START_RAD,
                        s("aspect", 0.8, 0.2, 2.0, "height over width"),
                        s("hook", 20.0, -20.0, 90.0, "downward hook of the tip (degrees)"),
                    ]
                }
            }
            Neck => const { &[LENGTH, START_RAD, END_RAD, CURL] },
            LegFront | LegBack | LegBird => {
                const {
                    &[
                        LENGTH,
                        START_RAD,
                        END_RAD,
                        ASPECT,
                        s("bend", 1.0, 0.3, 1.6, "how strongly the joints bend (scales the rest angles)"),
                        s("foot", 1.0, 0.2, 2.0, "foot length over the default"),
                        s(
                            "splay",
                            0.0,
                            -30.0,
                            30.0,
                            "outward lean toward the part's left (degrees; mirrored on the right)",
                        ),
                    ]
                }
            }
            LegInsect => {
                const {
                    &[
                        LENGTH,
                        START_RAD,
                        END_RAD,
                        s("lift", 35.0, 0.0, 80.0, "femur rise above the horizontal (degrees)"),
                        s("drop", 65.0, 20.0, 90.0, "tibia fall below the horizontal (degrees)"),
                    ]
                }
            }
            Hoof => {
                const {
                    &[
                        s("radius", 0.03, 0.001, 0.2, "top radius (m)"),
                        s("height", 0.05, 0.002, 0.3, "height (m)"),
                        s("flare", 1.2, 0.8, 1.8, "sole radius over top radius"),
                    ]
                }
            }
            Claw => const { &[LENGTH, START_RAD, CURL] },
            Tail => const { &[LENGTH, START_RAD, END_RAD, CURL, ASPECT] },
            Wing => {
                const {
                    &[
                        LENGTH,
                        START_RAD,
                        s("feather_length", 0.5, 0.1, 1.5, "longest (outer) feather over the span"),
                        s("feather_count", 10.0, 3.0, 24.0, "feathers along the trailing edge"),
                        s("sweep", 15.0, -30.0, 60.0, "backward sweep of the arm (degrees)"),
                    ]
                }
            }
            TailFan => {
                const {
                    &[
                        LENGTH,
                        START_RAD,
                        s("feather_length", 0.1, 0.005, 1.0, "tail feather length (m)"),
                        s("feather_count", 8.0, 3.0, 16.0, "feathers in the fan"),
                        s("spread", 40.0, 0.0, 120.0, "fan opening (degrees)"),
                    ]
                }
            }
            Fin => {
                const {
                    &[
                        LENGTH,
                        s("width", 0.05, 0.001, 1.0, "chord at the root (m)"),
                        s("tip_width", 0.5, 0.0, 3.0, "chord at the tip over the root chord"),
                        s("sweep", 0.3, -1.0, 1.5, "backward shift of the tip over the root chord"),
                        s("fork", 0.0, 0.0, 0.9, "notch in the trailing edge (forked tail), fraction of the span"),
                        s("ridge_frequency", 6.0, 0.0, 20.0, "fin rays across the chord"),
                        s("ridge_depth", 0.02, 0.0, 0.1, "ray corrugation over the chord"),
                    ]
                }
            }
            Mandible => const { &[LENGTH, START_RAD, CURL, s("aspect", 0.6, 0.2, 2.0, "height over width")] },
        }
    }

    /// Joint positions along the centre line (fractions of its length); none: the part is
    /// rigid and rides its parent's joint.
    pub fn joints(self) -> &'static [f32] {
        use PartKind::*;
        match self {
            BodyQuadruped => &[0.0, 0.35, 0.7],
            // More joints along a fish, for a smooth travelling wave.
            BodyFish => &[0.0, 0.2, 0.4, 0.6, 0.8],
            BodyBird | BodyBeetle => &[0.0, 0.5],
            Head | Jaw | Ear | Mandible => &[0.0],
            Neck => &[0.0, 0.5],
            Tail => &[0.0, 0.3, 0.6],
            // Legs: the last three joints are the IK chain (hip, knee, ankle); set in `shape`.
            LegFront | LegBack | LegBird | LegInsect => &[],
            Wing => &[0.0, 0.4, 0.75],
            TailFan => &[0.0],
            Eye | Nose | Horn | Beak | Hoof | Claw | Fin => &[],
        }
    }

    pub fn is_leg(self) -> bool {
        matches!(self, PartKind::LegFront | PartKind::LegBack | PartKind::LegBird | PartKind::LegInsect)
    }

    pub fn spec(self, name: &str) -> Option<&'static Spec> {
        self.specs().iter().find(|s| s.name == name)
    }
}

/// A part's value of one parameter, clamped into its range (missing: the default).
pub struct Values<'a> {
    pub kind: PartKind,
    pub map: &'a std::collections::BTreeMap<String, f64>,
    pub scale: f32,
}

impl Values<'_> {
    fn raw(&self, name: &str) -> f32 {
        let spec = self.kind.spec(name).unwrap_or_else(|| panic!("{:?} has no parameter {name}", self.kind));
        let value = self.map.get(name).copied().unwrap_or(spec.default);
        strata_core::preset::clamp_real(value, spec.min..=spec.max)
    }
    /// A length (scaled with the part).
    pub fn m(&self, name: &str) -> f32 {
        self.raw(name) * self.scale
    }
    /// A ratio, angle or count (not scaled).
    pub fn x(&self, name: &str) -> f32 {
        self.raw(name)
    }
}

/// A part's geometry in its own frame.
pub enum Shape {
    Tube {
        centre: Vec<Vec3>,
        /// Per ring: RING radii at the ring angles (a polar profile).
        profiles: Vec<[f32; RING]>,
        /// Joint positions as fractions of the centre line's length.
        joints: Vec<f32>,
    },
    /// An open fin: rows from root to tip of points across the chord.
    Sheet { rows: Vec<Vec<Vec3>> },
}

/// An elliptic polar profile: `up` radius along +Z, `side` along +Y.
fn ellipse(up: f32, side: f32) -> [f32; RING] {
    std::array::from_fn(|j| {
        let a = ring_angle(j);
        let (c, s) = (libm::cosf(a) / up.max(1e-6), libm::sinf(a) / side.max(1e-6));
        1.0 / libm::sqrtf(c * c + s * s)
    })
}

/// A profile that is fuller below (a belly) or above: `k` > 0 widens the bottom.
fn bellied(mut p: [f32; RING], k: f32) -> [f32; RING] {
    for (j, r) in p.iter_mut().enumerate() {
        *r *= 1.0 - k * libm::cosf(ring_angle(j));
    }
    p
}

/// 1 in the middle of a part, falling to `pinch` at its ends over `zone` of its length, round.
fn rounding(t: f32, zone: f32, pinch: f32) -> f32 {
    let e = (t.min(1.0 - t) / zone).clamp(0.0, 1.0);
    pinch + (1.0 - pinch) * libm::sqrtf(1.0 - (1.0 - e) * (1.0 - e))
}

/// A centre line from polar segments (length, angle from +X toward +Z in degrees), each cut
/// into `per` pieces; returns the points and the fractions of length at the segment ends.
fn polyline(segments: &[(f32, f32)], per: usize) -> (Vec<Vec3>, Vec<f32>) {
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
fn arc(length: f32, curl: f32, n: usize, x0: f32) -> Vec<Vec3> {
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

fn tube(centre: Vec<Vec3>, radius: impl Fn(f32) -> [f32; RING], joints: &[f32]) -> Shape {
    let n = centre.len();
    let profiles = (0..n).map(|i| radius(i as f32 / (n - 1) as f32)).collect();
    Shape::Tube { centre, profiles, joints: joints.to_vec() }
}

fn lerp(a: f32, b: f32, t: f32) -> f32 {
    a + (b - a) * t
}

fn smoothstep(a: f32, b: f32, x: f32) -> f32 {
    let t = ((x - a) / (b - a)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// The shape of a part from its parameters.
pub fn shape(kind: PartKind, p: &Values) -> Shape {
    use PartKind::*;
    let joints = kind.joints();
    match kind {
        BodyQuadruped => {
            let (l, r0, r1) = (p.m("length"), p.m("start_radius"), p.m("end_radius"));
            let (rib, flank, aspect, arch) = (p.x("ribcage"), p.x("flank"), p.x("aspect"), p.x("spine_arch"));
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
                    bellied(ellipse(r * aspect, r), 0.08)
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
        Fin => fin(p),
    }
}

fn leg(kind: PartKind, p: &Values) -> Shape {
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

fn fin(p: &Values) -> Shape {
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
