//! A moss cushion: a low, bumpy, closed mound with an irregular outline and, at Near, many
//! tiny upright strands on top. Made as an instance that the scatter stage places on rocks
//! and ground (rather than a shell grown over one particular rock).

use std::f32::consts::{FRAC_PI_2, TAU};

use fastnoise_lite::{FastNoiseLite, NoiseType};
use glam::{Vec2, Vec3};
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::Params;
use strata_mesh::TriMesh;
use strata_plants::{Detail, Plant, Species, geom};

use crate::assemble::{Measure, fit, part, plant};
use crate::loft::revolve;
use crate::look::{moss, painted, vary};
use crate::random::{between, signed, unit};

/// The cushion's width lies in this range (metres).
pub const ACROSS: (f32, f32) = (0.1, 0.4);

/// Most strands (at density 1), each a five-triangle-ring stalk.
const MAX_STRANDS: f32 = 500.0;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
pub struct MossParams {
    /// cushion width, metres
    #[param(range = 0.1..=0.4, default = 0.22, unit = "m")]
    pub diameter: f64,
    /// cushion height at the centre, metres
    #[param(range = 0.01..=0.06, default = 0.03, unit = "m")]
    pub height: f64,
    /// height of the bumps, fraction of the cushion's
    #[param(range = 0.0..=0.5, default = 0.25)]
    pub bumpiness: f64,
    /// bump frequency, per metre
    #[param(range = 10.0..=80.0, default = 35.0)]
    pub bump_scale: f64,
    /// wobble of the outline
    #[param(range = 0.0..=0.4, default = 0.2)]
    pub outline_irregularity: f64,
    /// strands on top, fraction of the most (Near)
    #[param(range = 0.0..=1.0, default = 0.6)]
    pub strand_density: f64,
    /// strand length, metres
    #[param(range = 0.002..=0.012, default = 0.006, unit = "m")]
    pub strand_length: f64,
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
    let p = &p.clamped();
    let radius = 0.5 * p.diameter as f32;
    let height = p.height as f32;
    let bumpiness = p.bumpiness as f32;
    let frequency = p.bump_scale as f32;
    let irregularity = p.outline_irregularity as f32;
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
    let p = &p.clamped();
    let count = (MAX_STRANDS * p.strand_density as f32) as usize;
    let length = p.strand_length as f32;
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
