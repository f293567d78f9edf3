//! Every part kind's named parameters: default, range and meaning.

use super::{PartKind, Spec};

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
                        s("shoulder", 0.0, 0.0, 0.4, "shoulder muscle over the front legs (fraction)"),
                        s("haunch", 0.0, 0.0, 0.4, "haunch muscle over the hind legs (fraction)"),
                        s("belly", 0.0, 0.0, 0.4, "belly sag between the legs (fraction)"),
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
            BodyCrustacean => {
                const {
                    &[
                        LENGTH,
                        s("width", 0.05, 0.005, 0.6, "half-width of the carapace (m)"),
                        s("aspect", 0.5, 0.2, 1.5, "height over width"),
                        s("front", 0.3, 0.0, 0.9, "how much the front narrows to the rostrum (fraction)"),
                        s("bluntness", 0.5, 0.1, 1.0, "1: an oval outline, toward 0: pointed ends"),
                    ]
                }
            }
            BodySerpent => {
                const {
                    &[
                        LENGTH,
                        s("radius", 0.02, 0.001, 0.3, "largest radius (m)"),
                        s("aspect", 0.85, 0.4, 1.5, "height over width"),
                        s("tail", 0.2, 0.05, 0.5, "share of the length over which the tail tapers"),
                        s("neck", 0.7, 0.3, 1.0, "radius behind the head over the largest"),
                    ]
                }
            }
            BodyFrog => {
                const {
                    &[
                        LENGTH,
                        s("radius", 0.02, 0.001, 0.3, "largest half-width (m)"),
                        s("aspect", 0.7, 0.3, 1.5, "height over width"),
                        s("haunch", 0.25, 0.0, 0.6, "haunch fullness at the rear (fraction)"),
                    ]
                }
            }
            Antenna => const { &[LENGTH, START_RAD, END_RAD, CURL] },
            Eyelid => {
                const {
                    &[
                        s("radius", 0.015, 0.0003, 0.1, "radius of the eyeball it covers (m)"),
                        s("reach", 35.0, 0.0, 80.0, "how far the open lid reaches over the eye (degrees from its top)"),
                        s("lower", 0.0, 0.0, 1.0, "0: the upper lid, 1: the lower lid (mirrored, smaller)"),
                    ]
                }
            }
            Teeth => {
                const {
                    &[
                        LENGTH,
                        s("width", 0.02, 0.001, 0.3, "half-width of the tooth row at its back (m)"),
                        s("radius", 0.003, 0.0002, 0.05, "tooth base radius (m)"),
                        s("height", 0.006, 0.0002, 0.1, "tooth height (m)"),
                        s("count", 10.0, 3.0, 24.0, "teeth along the row"),
                        s("fang", 1.0, 1.0, 4.0, "canine height over the others"),
                    ]
                }
            }
            Tongue => {
                const {
                    &[
                        LENGTH,
                        s("width", 0.01, 0.0005, 0.1, "half-width at the root (m)"),
                        s("thickness", 0.35, 0.1, 1.0, "thickness over width"),
                        CURL,
                    ]
                }
            }
            Membrane => {
                const {
                    &[
                        LENGTH,
                        s("width", 0.05, 0.001, 1.0, "chord at the root (m)"),
                        s("tip_width", 0.5, 0.0, 3.0, "chord at the tip over the root chord"),
                        s("sweep", 0.3, -1.0, 1.5, "backward shift of the tip over the root chord"),
                        s("fork", 0.0, 0.0, 0.9, "notch in the trailing edge, fraction of the span"),
                        s("ridge_frequency", 6.0, 0.0, 20.0, "veins across the chord"),
                        s("ridge_depth", 0.02, 0.0, 0.1, "vein corrugation over the chord"),
                    ]
                }
            }
        }
    }
}
