//! A cluster of mushrooms: each a stem (tube) carrying a cap (a revolved, closed profile with
//! radial grooves) and, at Near, radial gills under the cap; after Infinigen's Mushroom.

use std::f32::consts::{FRAC_PI_2, PI, TAU};

use glam::{Affine3A, Quat, Vec2, Vec3};
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::Params;
use strata_mesh::TriMesh;
use strata_plants::{Detail, Plant, Species, geom};

use crate::assemble::{Measure, fit, part, plant};
use crate::loft::revolve;
use crate::look::{mushroom, painted, pick, vary};
use crate::paths::{curve, heading, point_at};
use crate::random::{between, gauss, signed, unit};

/// The cluster's top lies in this range (metres).
pub const HEIGHT: (f32, f32) = (0.03, 0.25);

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
pub struct MushroomParams {
    /// mushrooms in the cluster
    #[param(range = 1..=7, default = 3)]
    pub count: i64,
    /// cap radius of the largest mushroom, metres
    #[param(range = 0.01..=0.07, default = 0.03, unit = "m")]
    pub cap_radius: f64,
    /// cap height over its radius (flat to domed)
    #[param(range = 0.15..=1.0, default = 0.5)]
    pub cap_height: f64,
    /// depth of the radial grooves on the cap
    #[param(range = 0.0..=0.08, default = 0.02)]
    pub cap_groove_ratio: f64,
    /// tilt of the caps from their stems' axes, radians
    #[param(range = 0.0..=0.5, default = 0.15, unit = "rad")]
    pub cap_tilt: f64,
    /// stem length of the largest mushroom, metres
    #[param(range = 0.02..=0.2, default = 0.06, unit = "m")]
    pub stem_length: f64,
    /// stem radius over the cap radius
    #[param(range = 0.08..=0.35, default = 0.16)]
    pub stem_radius: f64,
    /// gills under each cap (none at Far)
    #[param(range = 16..=64, default = 36)]
    pub gill_count: i64,
    /// gill depth over the cap radius
    #[param(range = 0.05..=0.4, default = 0.15)]
    pub gill_depth: f64,
    /// radius the stems rise from, metres
    #[param(range = 0.0..=0.12, default = 0.04, unit = "m")]
    pub cluster_spread: f64,
    /// size deviation between mushrooms, fraction
    #[param(range = 0.0..=0.5, default = 0.3, unit = "fraction")]
    pub size_variance: f64,
}

pub fn species() -> Species<MushroomParams> {
    Species {
        name: "mushroom",
        class: "mushroom",
        description: "a cluster of capped mushrooms with gills and stems",
        params: MushroomParams::default(),
        build,
    }
}

/// Cap colours (linear albedo): brown, cream, red, tan, dark brown; gills and stems go with them.
const CAPS: [Vec3; 5] = [
    Vec3::new(0.25, 0.14, 0.07),
    Vec3::new(0.62, 0.56, 0.45),
    Vec3::new(0.45, 0.05, 0.03),
    Vec3::new(0.42, 0.3, 0.17),
    Vec3::new(0.11, 0.065, 0.04),
];
const GILLS: Vec3 = Vec3::new(0.5, 0.4, 0.33);
const STEM: Vec3 = Vec3::new(0.6, 0.55, 0.45);

/// The cap's shape in its own frame (origin at the stem's top, z up).
struct Cap {
    radius: f32,
    height: f32,
    stem_radius: f32,
}

impl Cap {
    /// Height of the underside at radius `r`: highest at the stem, down to the rim.
    fn under(&self, r: f32) -> f32 {
        let u = r / self.radius;
        0.3 * self.height * (1.0 - u * u)
    }

    fn mesh(&self, grooves: (u32, f32), detail: Detail) -> TriMesh {
        let (around, under_rings, top_rings) = match detail {
            Detail::Near => (32, 3, 6),
            Detail::Far => (10, 1, 3),
        };
        let (r, h) = (self.radius, self.height);
        let mut profile: Vec<Vec2> = (0..under_rings)
            .map(|k| {
                let x = r * (0.15 + 0.8 * k as f32 / under_rings.max(2) as f32);
                Vec2::new(x, self.under(x))
            })
            .collect();
        // The rim turns down a little below the underside, then the dome rises to the apex.
        profile.push(Vec2::new(r, -0.04 * r));
        profile.extend((0..top_rings).map(|j| {
            let a = FRAC_PI_2 * j as f32 / top_rings as f32;
            Vec2::new(r * 1.02 * libm::cosf(a), 0.08 * h + 0.92 * h * libm::sinf(a))
        }));
        let (count, depth) = grooves;
        revolve(
            &profile,
            around,
            |_, a| 1.0 - depth * 0.5 * (1.0 + libm::cosf(count as f32 * a)),
            Some(0.5 * self.under(0.0)),
            Some(h),
        )
    }

    /// Thin radial fins from near the stem to near the rim, hanging from the underside.
    fn gills(&self, count: u32, depth: f32) -> TriMesh {
        let (r0, r1) = (self.stem_radius * 1.1, self.radius * 0.94);
        let mut mesh = TriMesh::default();
        for g in 0..count {
            let direction = heading(TAU * g as f32 / count as f32, FRAC_PI_2);
            // Fins stay within the hollow under the cap: never lower than just below the rim.
            let fin_depth = |t: f32| {
                let x = r0 + (r1 - r0) * t;
                let room = self.under(x) + 0.12 * self.radius;
                (depth * self.radius).min(room) * libm::powf(libm::sinf(PI * t).max(0.0), 0.6)
            };
            let path: Vec<Vec3> = (0..=5)
                .map(|k| {
                    let t = k as f32 / 5.0;
                    let x = r0 + (r1 - r0) * t;
                    direction * x + Vec3::Z * (self.under(x) + 0.02 * self.radius - 0.5 * fin_depth(t))
                })
                .collect();
            let fin = geom::ribbon(&path, fin_depth, |_| Vec3::Z, 0.0, 1);
            geom::append(&mut mesh, &fin);
        }
        mesh
    }
}

fn build(p: &MushroomParams, seed: Seed, detail: Detail) -> Plant {
    let p = &p.clamped();
    let mushrooms = p.count as u32;
    let radius = p.cap_radius as f32;
    let height_ratio = p.cap_height as f32;
    let grooves = (p.gill_count as u32 / 2, p.cap_groove_ratio as f32);
    let tilt = p.cap_tilt as f32;
    let stem_length = p.stem_length as f32;
    let stem_ratio = p.stem_radius as f32;
    let gill_count = p.gill_count as u32;
    let gill_depth = p.gill_depth as f32;
    let spread = p.cluster_spread as f32;
    let variance = p.size_variance as f32;
    let (stem_sides, stem_segments) = match detail {
        Detail::Near => (10, 6),
        Detail::Far => (5, 3),
    };
    let colour = pick(&mut seed.child("variant").rng(), &CAPS);

    let (mut caps, mut gills, mut stems) = (TriMesh::default(), TriMesh::default(), TriMesh::default());
    for m in 0..mushrooms {
        let mut rng = seed.child("mushroom").index(m as u64).rng();
        // The first mushroom is the largest, at the centre; the others smaller, leaning out.
        let size =
            if m == 0 { 1.0 } else { (1.0 - variance * unit(&mut rng)) * (1.0 + 0.2 * variance * gauss(&mut rng)) };
        let azimuth = TAU * unit(&mut rng);
        let base =
            if m == 0 { Vec3::ZERO } else { heading(azimuth, FRAC_PI_2) * spread * (0.3 + 0.7 * unit(&mut rng)) };
        let lean = if m == 0 { 0.1 * unit(&mut rng) } else { between(&mut rng, 0.1, 0.5) };
        let cap = Cap {
            radius: radius * size,
            height: radius * size * height_ratio * (1.0 + 0.1 * gauss(&mut rng)),
            stem_radius: radius * size * stem_ratio,
        };
        let length = stem_length * size * between(&mut rng, 0.85, 1.15);
        let (tilt_axis, tilt_angle) = (heading(TAU * unit(&mut rng), FRAC_PI_2), tilt * signed(&mut rng));
        let cap_mesh = cap.mesh(grooves, detail);
        let gill_mesh = cap.gills(gill_count, gill_depth);
        // A short stem under a wide cap cannot lean far: straighten stem and cap until the
        // rim clears the ground.
        let pose = |relax: f32| {
            // The stem leaves the ground upright (its base ring level) and leans as it rises.
            let path = curve(base - Vec3::Z * 0.05 * cap.stem_radius, length, stem_segments, |t| {
                heading(azimuth, relax * lean * (2.5 * t).min(1.0) * (1.0 - 0.6 * t))
            });
            let n = path.len();
            let axis = point_at(&path, 1.0).1;
            let turn = Quat::from_rotation_arc(Vec3::Z, axis) * Quat::from_axis_angle(tilt_axis, relax * tilt_angle);
            let to = Affine3A::from_rotation_translation(turn, path[n - 1]);
            (path, to)
        };
        let clears = |to: &Affine3A| {
            cap_mesh.positions.iter().chain(&gill_mesh.positions).all(|&q| to.transform_point3(q).z >= 0.0)
        };
        let (path, to) =
            [1.0, 0.5, 0.2, 0.0].into_iter().map(pose).find(|(_, to)| clears(to)).unwrap_or_else(|| pose(0.0));
        let n = path.len();
        let radii: Vec<f32> = (0..n).map(|i| cap.stem_radius * (1.25 - 0.35 * i as f32 / (n - 1) as f32)).collect();
        let shade = vary(&mut rng, colour, 0.12);
        geom::append(&mut stems, &painted(geom::tube(&path, &radii, stem_sides, true), vary(&mut rng, STEM, 0.08)));
        geom::append(&mut caps, &painted(geom::transformed(&cap_mesh, to), shade));
        if detail == Detail::Near {
            geom::append(&mut gills, &painted(geom::transformed(&gill_mesh, to), vary(&mut rng, GILLS, 0.1)));
        }
    }
    let mut plant = plant([
        part("Cap", mushroom(colour), false, caps),
        part("Gills", mushroom(GILLS), true, gills),
        part("Stem", mushroom(STEM), false, stems),
    ]);
    fit(&mut plant, Measure::Height, HEIGHT.0, HEIGHT.1);
    plant
}
