//! A moss cushion: a low, bumpy, closed mound with an irregular outline and, at Near, many
//! tiny upright strands on top. Made as an instance that the scatter stage places on rocks
//! and ground (rather than a shell grown over one particular rock).

use std::f32::consts::{FRAC_PI_2, TAU};
use std::ops::RangeInclusive;

use fastnoise_lite::{FastNoiseLite, NoiseType};
use glam::{Vec2, Vec3};
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::{Params, Visitor};
use strata_mesh::TriMesh;
use strata_plants::{Detail, Plant, Species, geom};

use crate::assemble::{Measure, fit, part, plant};
use crate::loft::revolve;
use crate::look::{moss, painted, vary};
use crate::random::{between, signed, unit};
use strata_core::preset::clamp_real as real;

/// The cushion's width lies in this range (metres).
pub const ACROSS: (f32, f32) = (0.1, 0.4);

const DIAMETER: RangeInclusive<f64> = 0.1..=0.4;
const HEIGHT: RangeInclusive<f64> = 0.01..=0.06;
const BUMPINESS: RangeInclusive<f64> = 0.0..=0.5;
const BUMP_SCALE: RangeInclusive<f64> = 10.0..=80.0;
const OUTLINE_IRREGULARITY: RangeInclusive<f64> = 0.0..=0.4;
const STRAND_DENSITY: RangeInclusive<f64> = 0.0..=1.0;
const STRAND_LENGTH: RangeInclusive<f64> = 0.002..=0.012;

/// Most strands (at density 1), each a five-triangle-ring stalk.
const MAX_STRANDS: f32 = 500.0;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MossParams {
    pub diameter: f64,
    pub height: f64,
    pub bumpiness: f64,
    pub bump_scale: f64,
    pub outline_irregularity: f64,
    pub strand_density: f64,
    pub strand_length: f64,
}

impl Default for MossParams {
    fn default() -> Self {
        MossParams {
            diameter: 0.22,
            height: 0.03,
            bumpiness: 0.25,
            bump_scale: 35.0,
            outline_irregularity: 0.2,
            strand_density: 0.6,
            strand_length: 0.006,
        }
    }
}

impl Params for MossParams {
    fn visit(&self, v: &mut dyn Visitor) {
        v.number("diameter", self.diameter, DIAMETER, "cushion width, metres");
        v.number("height", self.height, HEIGHT, "cushion height at the centre, metres");
        v.number("bumpiness", self.bumpiness, BUMPINESS, "height of the bumps, fraction of the cushion's");
        v.number("bump_scale", self.bump_scale, BUMP_SCALE, "bump frequency, per metre");
        v.number("outline_irregularity", self.outline_irregularity, OUTLINE_IRREGULARITY, "wobble of the outline");
        v.number("strand_density", self.strand_density, STRAND_DENSITY, "strands on top, fraction of the most (Near)");
        v.number("strand_length", self.strand_length, STRAND_LENGTH, "strand length, metres");
    }
}

pub fn species() -> Species<MossParams> {
    Species {
        name: "moss",
        class: "moss",
        description: "a moss cushion: a low bumpy mound with tiny strands, for ground and rocks",
        params: MossParams::default(),
        build,
    }
}

const GREEN: Vec3 = Vec3::new(0.06, 0.12, 0.025);

fn build(p: &MossParams, seed: Seed, detail: Detail) -> Plant {
    let radius = 0.5 * real(p.diameter, DIAMETER);
    let height = real(p.height, HEIGHT);
    let bumpiness = real(p.bumpiness, BUMPINESS);
    let frequency = real(p.bump_scale, BUMP_SCALE);
    let irregularity = real(p.outline_irregularity, OUTLINE_IRREGULARITY);
    let mut rng = seed.child("outline").rng();
    let lobes: Vec<(f32, f32, f32)> =
        (2..6).map(|k| (k as f32, TAU * unit(&mut rng), signed(&mut rng) / k as f32)).collect();
    let outline =
        |a: f32| 1.0 + irregularity * lobes.iter().map(|&(k, phase, w)| w * libm::sinf(k * a + phase)).sum::<f32>();

    let (around, rings) = match detail {
        Detail::Near => (48, 10),
        Detail::Far => (16, 4),
    };
    // Flat underside (one ring), the rounded edge, then the dome up to the top.
    let mut profile = vec![Vec2::new(0.5 * radius, 0.0), Vec2::new(radius, 0.0)];
    profile.extend((1..rings).map(|j| {
        let a = FRAC_PI_2 * j as f32 / rings as f32;
        Vec2::new(radius * libm::cosf(a), height * libm::powf(libm::sinf(a), 0.6))
    }));
    let mut mesh = revolve(&profile, around, |_, a| outline(a), Some(0.0), Some(height));

    let mut noise = FastNoiseLite::with_seed(seed.child("bumps").0 as i32);
    noise.set_noise_type(Some(NoiseType::OpenSimplex2));
    noise.set_frequency(Some(frequency));
    for q in mesh.positions.iter_mut().filter(|q| q.z > 0.0) {
        q.z *= (1.0 + bumpiness * noise.get_noise_2d(q.x, q.y)).max(0.2);
    }
    mesh.compute_normals();
    let tone = vary(&mut seed.child("colour").rng(), GREEN, 0.2);
    mesh.colors =
        mesh.positions.iter().map(|q| tone * (1.0 + 0.25 * noise.get_noise_2d(q.x * 0.5 + 7.0, q.y * 0.5))).collect();

    let strands = match detail {
        Detail::Near => strands(p, &mesh, tone, seed),
        Detail::Far => TriMesh::default(),
    };
    let mut plant = plant([part("Moss", moss(tone), false, mesh), part("Strands", moss(tone * 1.2), false, strands)]);
    fit(&mut plant, Measure::Across, ACROSS.0, ACROSS.1);
    plant
}

/// Tiny upright stalks on the mound's upper triangles, leaning with the surface.
fn strands(p: &MossParams, mound: &TriMesh, tone: Vec3, seed: Seed) -> TriMesh {
    let count = (MAX_STRANDS * real(p.strand_density, STRAND_DENSITY)) as usize;
    let length = real(p.strand_length, STRAND_LENGTH);
    let top = mound.bounds().map_or(0.0, |(_, hi)| hi.z);
    let upper: Vec<[u32; 3]> = mound
        .triangles
        .iter()
        .copied()
        .filter(|t| t.iter().all(|&i| mound.positions[i as usize].z > 0.25 * top))
        .collect();
    let mut mesh = TriMesh::default();
    if upper.is_empty() {
        return mesh;
    }
    for s in 0..count {
        let mut rng = seed.child("strand").index(s as u64).rng();
        let [a, b, c] = upper[((unit(&mut rng) * upper.len() as f32) as usize).min(upper.len() - 1)];
        let (pa, pb, pc) = (mound.positions[a as usize], mound.positions[b as usize], mound.positions[c as usize]);
        let (mut u, mut v) = (unit(&mut rng), unit(&mut rng));
        if u + v > 1.0 {
            (u, v) = (1.0 - u, 1.0 - v);
        }
        let at = pa + (pb - pa) * u + (pc - pa) * v;
        let normal = (pb - pa).cross(pc - pa).normalize_or(Vec3::Z);
        let lean = Vec3::new(signed(&mut rng), signed(&mut rng), 0.0) * 0.3;
        let dir = (normal + Vec3::Z + lean).normalize();
        let l = length * between(&mut rng, 0.6, 1.3);
        let path = [at - dir * 0.2 * l, at + dir * 0.4 * l, at + dir * l];
        let r = 0.0004 + 0.04 * length;
        let strand = geom::tube(&path, &[r, 0.8 * r, 0.5 * r], 3, true);
        geom::append(&mut mesh, &painted(strand, vary(&mut rng, tone * 1.2, 0.15)));
    }
    mesh
}
