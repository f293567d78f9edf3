//! Procedural boulders.
//!
//! Infinigen builds a boulder from the convex hull of a few dozen random points, extrudes some
//! faces, bevels and displaces it with noise. We take the same ingredients in a form that is
//! closed and manifold by construction: every vertex of a unit icosphere is pushed along its own
//! direction to a radius `rho(d) > 0`, so the surface is a radial graph around one origin and no
//! triangle can fold over or turn inward (the sign of `det(p_a, p_b, p_c)` is that of the
//! sphere's triangle). The radius is
//!
//! 1. the distance to a convex body (a sphere cut by random planes, i.e. a convex-hull-like
//!    faceted chunk, with a smooth minimum as the bevel),
//! 2. displaced by fractal and ridged noise (bumps and crevices),
//! 3. mapped by one linear map of positive determinant (random elongation, height, turn about
//!    z), which keeps every ray through the origin a ray,
//! 4. shortened where the ray crosses a horizontal plane below the origin: the flat base.
//!
//! The radial origin sits above the body's centre (more so the flatter the base) so that the
//! cutting plane always lies below it.

use fastnoise_lite::{FastNoiseLite, FractalType, NoiseType};
use glam::{Vec2, Vec3};
use rand::RngExt;
use strata_core::preset::Params;
use strata_core::{Rng, Seed};
use strata_mesh::TriMesh;

use crate::icosphere::icosphere;

/// Named parameters of [`boulder`]; ranges are those listed by `strata params`.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize, Params)]
#[serde(deny_unknown_fields)]
pub struct BoulderParams {
    /// icosphere subdivision level: 20 * 4^detail triangles
    #[param(range = 1..=6, default = 5)]
    pub detail: i64,
    /// noise displacement amplitude as a fraction of the radius
    #[param(range = 0.0..=0.6, default = 0.14)]
    pub roughness: f64,
    /// displacement noise frequency on the unit sphere
    #[param(range = 0.1..=16.0, default = 2.0)]
    pub noise_frequency: f64,
    /// largest stretch of one horizontal axis (1 keeps it round)
    ///
    /// Largest stretch of one horizontal axis; each seed draws its own in `1..=elongation`.
    #[param(range = 1.0..=3.0, default = 1.6)]
    pub elongation: f64,
    /// fraction of the height cut flat at the base
    #[param(range = 0.0..=0.6, default = 0.2)]
    pub flatness: f64,
}

/// A boulder of horizontal radius 1 around the z axis, resting on z = 0.
///
/// Out-of-range parameters are clamped into their ranges (a NaN to the lower bound) so that
/// the mesh contract always holds; validate the parameters first to report them instead.
/// The mesh carries per-vertex normals, stone albedo in `colors`, and a `cavity` attribute in
/// 0..1 (0 on convex or flat parts, towards 1 in crevices) for moss and dirt masks.
pub fn boulder(params: &BoulderParams, seed: Seed) -> TriMesh {
    let params = &params.clamped();
    let level = params.detail.clamp(1, 6) as u32;
    let roughness = params.roughness as f32;
    let frequency = params.noise_frequency as f32;
    let elongation = params.elongation as f32;
    let flatness = params.flatness as f32;

    let sphere = icosphere(level);
    let body = Body::new(seed.child("body"), flatness);
    let relief = Relief::new(seed.child("relief"), frequency);

    let mut rng = seed.child("proportions").rng();
    let stretch = Vec3::new(1.0 + (elongation - 1.0) * rng.random::<f32>(), 1.0, 0.55 + 0.3 * rng.random::<f32>());
    let turn = std::f32::consts::TAU * rng.random::<f32>();
    let (sin, cos) = (libm::sinf(turn), libm::cosf(turn));
    let linear = |p: Vec3| {
        let s = p * stretch;
        Vec3::new(cos * s.x - sin * s.y, sin * s.x + cos * s.y, s.z)
    };

    let mut positions: Vec<Vec3> = sphere
        .directions
        .iter()
        .map(|&d| {
            let t = body.distance(d);
            // Relief is sampled where the point will be after stretching, so that its bumps
            // stay round instead of being squashed into horizontal streaks.
            let rho = t * (1.0 + roughness * relief.sample(d * t * stretch));
            linear(d * rho)
        })
        .collect();

    // The flat base: rays that pass below the plane stop on it. The plane must stay below the
    // radial origin (z = 0 here) or rays could not reach it; only extreme shapes need the cap.
    let (z_lo, z_hi) = positions.iter().fold((f32::MAX, f32::MIN), |(lo, hi), p| (lo.min(p.z), hi.max(p.z)));
    if flatness > 0.0 {
        let cut = (z_lo + flatness * (z_hi - z_lo)).min(-0.05 * (z_hi - z_lo));
        for p in positions.iter_mut().filter(|p| p.z < cut) {
            *p *= cut / p.z;
            p.z = cut;
        }
    }

    // Centre on the z axis, scale to horizontal radius 1, rest the lowest vertex on z = 0.
    let (lo, hi) = positions.iter().fold((Vec3::MAX, Vec3::MIN), |(lo, hi), &p| (lo.min(p), hi.max(p)));
    let centre = Vec2::new(0.5 * (lo.x + hi.x), 0.5 * (lo.y + hi.y));
    let radius = positions.iter().map(|p| (p.truncate() - centre).length()).fold(0.0f32, f32::max);
    let scale = 1.0 / radius;
    for p in &mut positions {
        *p = Vec3::new((p.x - centre.x) * scale, (p.y - centre.y) * scale, (p.z - lo.z) * scale);
    }

    let mut mesh = TriMesh { positions, triangles: sphere.triangles, ..TriMesh::default() };
    mesh.compute_normals();
    let cavity = cavity(&mesh, level);
    mesh.colors = albedo(&mesh, &cavity, seed.child("albedo"));
    mesh.attributes.push(("cavity".to_owned(), cavity));
    mesh
}

fn unit_vector(rng: &mut Rng) -> Vec3 {
    let z = 2.0 * rng.random::<f32>() - 1.0;
    let phi = std::f32::consts::TAU * rng.random::<f32>();
    let r = (1.0 - z * z).max(0.0).sqrt();
    Vec3::new(r * libm::cosf(phi), r * libm::sinf(phi), z)
}

/// The faceted convex chunk, seen from the radial origin.
struct Body {
    centre: Vec3,
    /// Plane normals and `offset + normal . centre`, the plane's distance from the origin
    /// along its normal (positive: the origin is inside every half-space).
    planes: Vec<(Vec3, f32)>,
    bevel: f32,
}

impl Body {
    fn new(seed: Seed, flatness: f32) -> Body {
        let mut rng = seed.rng();
        // |centre| <= 0.45 < 0.55, the smallest plane offset: the origin is strictly inside.
        let centre = Vec3::new(0.0, 0.0, -(0.15 + 0.5 * flatness));
        let count = rng.random_range(7..=14);
        let planes = (0..count)
            .map(|_| {
                let n = unit_vector(&mut rng);
                let offset = 0.55 + 0.35 * rng.random::<f32>();
                (n, offset + n.dot(centre))
            })
            .collect();
        Body { centre, planes, bevel: 0.06 + 0.12 * rng.random::<f32>() }
    }

    /// Distance from the origin to the body's surface along the unit direction `d`.
    fn distance(&self, d: Vec3) -> f32 {
        let dc = d.dot(self.centre);
        let sphere = dc + (dc * dc - self.centre.length_squared() + 1.0).sqrt();
        let (mut soft, mut hard) = (sphere, sphere);
        for &(n, distance) in &self.planes {
            let along = n.dot(d);
            if along > 1e-6 {
                let t = distance / along;
                hard = hard.min(t);
                soft = smooth_min(soft, t, self.bevel);
            }
        }
        // The smooth minimum undercuts the true one by at most bevel / 4 per near-tie; the
        // floor keeps the radius positive however many planes meet at a corner.
        soft.max(0.5 * hard)
    }
}

/// Polynomial smooth minimum (Quilez): rounds the edge where two planes meet.
fn smooth_min(a: f32, b: f32, k: f32) -> f32 {
    let h = (k - (a - b).abs()).max(0.0) / k;
    a.min(b) - 0.25 * k * h * h
}

/// Surface relief in -1..=1: rounded bumps plus sharp creases.
struct Relief {
    bumps: FastNoiseLite,
    creases: FastNoiseLite,
    crease_weight: f32,
}

impl Relief {
    fn new(seed: Seed, frequency: f32) -> Relief {
        let mut bumps = FastNoiseLite::with_seed(noise_seed(seed.child("bumps")));
        bumps.set_noise_type(Some(NoiseType::OpenSimplex2S));
        bumps.set_fractal_type(Some(FractalType::FBm));
        bumps.set_fractal_octaves(Some(3));
        bumps.set_fractal_gain(Some(0.45));
        bumps.set_frequency(Some(frequency));
        let mut creases = FastNoiseLite::with_seed(noise_seed(seed.child("creases")));
        creases.set_noise_type(Some(NoiseType::OpenSimplex2));
        creases.set_fractal_type(Some(FractalType::Ridged));
        creases.set_fractal_octaves(Some(3));
        creases.set_frequency(Some(1.3 * frequency));
        let crease_weight = 0.2 + 0.3 * seed.child("weight").rng().random::<f32>();
        Relief { bumps, creases, crease_weight }
    }

    fn sample(&self, p: Vec3) -> f32 {
        let bumps = self.bumps.get_noise_3d(p.x, p.y, p.z);
        // Ridged noise peaks sharply at +1; negated, its peaks become narrow crevices.
        let creases = -self.creases.get_noise_3d(p.x, p.y, p.z);
        ((1.0 - self.crease_weight) * bumps + self.crease_weight * creases).clamp(-1.0, 1.0)
    }
}

fn noise_seed(seed: Seed) -> i32 {
    (seed.0 >> 32) as i32
}

/// How far each vertex lies below its smoothed neighbourhood, along its normal, mapped to 0..1.
///
/// The neighbourhood is a few rounds of umbrella smoothing; the round count grows with the
/// level so that it spans about a tenth of the radius at every resolution.
fn cavity(mesh: &TriMesh, level: u32) -> Vec<f32> {
    let rounds = (4usize.pow(level) / 100).clamp(1, 48);
    let n = mesh.positions.len();
    let mut smooth = mesh.positions.clone();
    let mut sum = vec![Vec3::ZERO; n];
    let mut count = vec![0u32; n];
    for &[a, b, c] in &mesh.triangles {
        for i in [a, b, c] {
            count[i as usize] += 2;
        }
    }
    for _ in 0..rounds {
        sum.fill(Vec3::ZERO);
        for &[a, b, c] in &mesh.triangles {
            let (pa, pb, pc) = (smooth[a as usize], smooth[b as usize], smooth[c as usize]);
            sum[a as usize] += pb + pc;
            sum[b as usize] += pc + pa;
            sum[c as usize] += pa + pb;
        }
        for i in 0..n {
            smooth[i] = sum[i] / count[i] as f32;
        }
    }
    // Depth 0.025 (2.5 % of the radius) under the local mean counts as a full crevice.
    (0..n).map(|i| smoothstep((smooth[i] - mesh.positions[i]).dot(mesh.normals[i]) / 0.025)).collect()
}

fn smoothstep(x: f32) -> f32 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// Stone albedo in linear RGB: one palette colour per seed, mottled by low-frequency noise,
/// veined by a second mineral tint, darkened in crevices where dirt gathers.
fn albedo(mesh: &TriMesh, cavity: &[f32], seed: Seed) -> Vec<Vec3> {
    const PALETTE: [[f32; 3]; 6] = [
        [0.20, 0.20, 0.19], // grey
        [0.23, 0.20, 0.17], // warm grey
        [0.19, 0.15, 0.11], // brown
        [0.11, 0.11, 0.11], // dark basalt
        [0.30, 0.27, 0.21], // sandstone
        [0.16, 0.17, 0.17], // cool grey
    ];
    let mut rng = seed.rng();
    let base = Vec3::from(PALETTE[rng.random_range(0..PALETTE.len())]) * (0.85 + 0.3 * rng.random::<f32>());
    let tint = Vec3::new(1.0 + 0.15 * rng.random::<f32>(), 1.0, 1.0 - 0.15 * rng.random::<f32>());

    let mut mottle = FastNoiseLite::with_seed(noise_seed(seed.child("mottle")));
    mottle.set_noise_type(Some(NoiseType::OpenSimplex2));
    mottle.set_fractal_type(Some(FractalType::FBm));
    mottle.set_fractal_octaves(Some(3));
    mottle.set_frequency(Some(3.0));
    let mut veins = FastNoiseLite::with_seed(noise_seed(seed.child("veins")));
    veins.set_noise_type(Some(NoiseType::OpenSimplex2));
    veins.set_frequency(Some(1.5));

    mesh.positions
        .iter()
        .zip(cavity)
        .map(|(p, &c)| {
            let value = 1.0 + 0.12 * mottle.get_noise_3d(p.x, p.y, p.z);
            let vein = smoothstep(veins.get_noise_3d(p.x, p.y, p.z) * 2.0);
            let colour = base * value * Vec3::ONE.lerp(tint, vein) * (1.0 - 0.35 * c);
            colour.clamp(Vec3::ZERO, Vec3::ONE)
        })
        .collect()
}
