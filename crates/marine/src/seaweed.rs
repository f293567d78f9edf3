//! Seaweed: a short tuft of forked, ruffled fronds bent over toward the current. Infinigen
//! grows its seaweed by differential growth; here the ruffling that growth gives (margins
//! longer than the middle) is modelled directly as waves along each frond's edges, which
//! grow with the expansion scale, and the fronds fork twice like wrack (Fucus).

use std::f32::consts::TAU;

use glam::{Quat, Vec3};
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::Params;
use strata_mesh::TriMesh;
use strata_plants::{Detail, Plant, Species, geom};

use crate::assemble::{Measure, part, plant, scale_to};
use crate::current::{self, Current};
use crate::look::{drawn, material, painted_by_height, vary};
use crate::random::{between, signed, unit};
use crate::surface::{bend_toward, strip};

/// The tuft's top lies in this range (metres).
pub const HEIGHT: (f32, f32) = (0.1, 0.6);

/// Forks from a frond's root to its tips.
const FORKS: u32 = 2;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
pub struct SeaweedParams {
    /// drift of the fronds with the current, per unit of height
    #[param(range = current::STRENGTH, default = 0.4)]
    pub ocean_current: f64,
    /// direction the current flows toward, radians from +x
    #[param(range = current::HEADING, default = 0.0)]
    pub current_heading: f64,
    /// bend of the tuft toward the current at its top, radians
    #[param(range = 0.0..=1.5, default = 0.6, unit = "rad")]
    pub deform_angle: f64,
    /// sideways spread of roots and forks over the height
    #[param(range = 0.0..=0.5, default = 0.15)]
    pub translation_scale: f64,
    /// excess growth of the frond margins: width and ruffling
    #[param(range = 0.0..=1.0, default = 0.5)]
    pub expansion_scale: f64,
    /// height of the upright tuft before bending, metres
    #[param(range = 0.1..=0.6, default = 0.3, unit = "m")]
    pub height: f64,
    /// colour: 0 green, 0.5 olive brown, 1 red
    #[param(range = 0.0..=1.0, default = 0.35)]
    pub hue: f64,
}

pub fn species() -> Species<SeaweedParams> {
    Species {
        name: "seaweed",
        class: "seaweed",
        description: "a short tuft of forked, ruffled seaweed fronds bent by the current",
        params: SeaweedParams::default(),
        build,
    }
}

/// Seaweed colours along the hue parameter: sea lettuce green, olive wrack, red algae.
const HUES: [Vec3; 3] = [Vec3::new(0.06, 0.2, 0.04), Vec3::new(0.16, 0.12, 0.03), Vec3::new(0.3, 0.04, 0.05)];

/// One frond piece between forks.
struct Piece {
    root: Vec3,
    heading: Vec3,
    length: f32,
    width: f32,
    /// The first piece of a frond, rising from the holdfast.
    stalk: bool,
}

struct Tuft {
    expansion: f32,
    drift: Vec3,
    rows: usize,
    across: usize,
}

impl Tuft {
    /// The piece's mesh and its tip (where its two forks start).
    fn grow(&self, piece: &Piece, rng: &mut strata_core::Rng) -> (TriMesh, Vec3) {
        let curl = Quat::from_axis_angle(piece.heading.any_orthonormal_vector(), 0.3 * signed(rng));
        let step = piece.length / (self.rows - 1) as f32;
        let mut spine = vec![piece.root];
        for i in 1..self.rows {
            let s = i as f32 / (self.rows - 1) as f32;
            let heading = piece.heading.lerp(curl * piece.heading, s) + self.drift * s;
            spine.push(spine[i - 1] + heading.normalize() * step);
        }
        let side = Vec3::Z.cross(piece.heading).try_normalize().unwrap_or(Vec3::X);
        let side = Quat::from_rotation_z(TAU * unit(rng)) * side;
        let side_of =
            |_, t: Vec3| (side - t * side.dot(t)).try_normalize().unwrap_or_else(|| t.any_orthonormal_vector());
        // Margins grown longer than the midrib buckle into waves, finer and deeper the
        // more they grew.
        let (frequency, phase) = (2.0 + 5.0 * self.expansion, TAU * unit(rng));
        // A frond's first piece narrows to a stalk at the holdfast.
        let stalk = |s: f32| if piece.stalk { 0.15 + 0.85 * (s / 0.3).min(1.0) } else { 1.0 };
        let half_width = |s: f32| 0.5 * piece.width * stalk(s) * (1.0 + 0.6 * self.expansion * s) * (1.0 - 0.5 * s * s);
        let lift =
            |s: f32, x: f32| self.expansion * half_width(s) * x * x * libm::sinf(TAU * frequency * s + phase + 3.0 * x);
        let mesh = strip(&spine, side_of, half_width, lift, self.across);
        (mesh, *spine.last().unwrap())
    }
}

fn build(p: &SeaweedParams, seed: Seed, detail: Detail) -> Plant {
    let p = &p.clamped();
    let flow = Current::new(p.ocean_current as f32, p.current_heading as f32);
    let bend = p.deform_angle as f32;
    let spread = p.translation_scale as f32;
    let expansion = p.expansion_scale as f32;
    let height = p.height as f32;
    let hue = p.hue as f32;
    let (rows, across) = match detail {
        Detail::Near => (8, 5),
        Detail::Far => (3, 2),
    };
    let mut rng = seed.child("seaweed").rng();
    let height = height * between(&mut rng, 0.85, 1.15);
    let colour = drawn(&mut rng, &HUES, hue, 0.1, 0.12);
    let tuft = Tuft { expansion, drift: flow.vector() * 0.6, rows, across };

    let fronds = 5 + (unit(&mut rng) * 5.0) as usize;
    let mut mesh = TriMesh::default();
    for f in 0..fronds {
        let mut rng = seed.child("frond").index(f as u64).rng();
        let azimuth = TAU * (f as f32 + 0.5 * unit(&mut rng)) / fronds as f32;
        let outward = Vec3::new(libm::cosf(azimuth), libm::sinf(azimuth), 0.0);
        let lean = between(&mut rng, 0.1, 0.45) + spread;
        let size = height * between(&mut rng, 0.6, 1.0);
        // Three pieces end to end (root to tip) reach the frond's height.
        let first = Piece {
            root: outward * spread * height * 0.3 * unit(&mut rng),
            heading: (Vec3::Z + outward * lean).normalize(),
            length: size * 0.45,
            width: size * between(&mut rng, 0.1, 0.16),
            stalk: true,
        };
        let mut generation = vec![first];
        for depth in 0..=FORKS {
            let mut next = Vec::new();
            for piece in &generation {
                let (piece_mesh, tip) = tuft.grow(piece, &mut rng);
                geom::append(&mut mesh, &piece_mesh);
                if depth == FORKS {
                    continue;
                }
                let normal = piece.heading.cross(outward).try_normalize().unwrap_or(Vec3::X);
                for sign in [-1.0, 1.0] {
                    let fork = 0.35 + spread * 0.6 + 0.15 * unit(&mut rng);
                    // Forks spread but keep growing upward.
                    let mut heading = Quat::from_axis_angle(normal, sign * fork) * piece.heading;
                    heading.z = heading.z.max(0.3);
                    next.push(Piece {
                        root: tip,
                        heading: heading.normalize(),
                        length: piece.length * 0.75,
                        width: piece.width * 0.8,
                        stalk: false,
                    });
                }
            }
            generation = next;
        }
    }
    let top = mesh.bounds().map_or(height, |(_, hi)| hi.z);
    // A bend curls points beyond its radius under the ground: keep the radius (height over
    // angle) beyond the tuft's reach downstream.
    let reach = mesh.positions.iter().map(|q| q.dot(flow.heading)).fold(0.0f32, f32::max);
    let angle = (bend * (0.4 + 0.6 * flow.strength.max(0.2))).min(top / (1.1 * reach).max(1e-6));
    bend_toward(&mut mesh, flow.heading, angle, top);
    let tip_colour = vary(&mut rng, colour * 1.5, 0.05);
    let mut seaweed = plant([part(
        "Fronds",
        material("kelp", colour, 0.45, 0.4),
        true,
        painted_by_height(mesh, colour * 0.7, tip_colour),
    )]);
    let height = Measure::Height.of(&seaweed);
    scale_to(&mut seaweed, Measure::Height, height.clamp(HEIGHT.0, HEIGHT.1));
    seaweed
}
