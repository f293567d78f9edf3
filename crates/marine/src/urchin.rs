//! Sea urchin: an icosphere flattened by the z scale whose every face is inset and raised
//! into a girdle (the tubercle a spine sits on), most of them then carrying a long, thin,
//! tapered spine of varying length; after Infinigen's Urchin (supplement 7.5.2).

use glam::{Vec2, Vec3};
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::Params;
use strata_mesh::TriMesh;
use strata_plants::{Detail, Plant, Species};

use crate::assemble::{Measure, part, plant, rest_on_ground, scale_to};
use crate::look::{drawn, material, vary};
use crate::random::{between, signed, unit};
use crate::surface::face_outward;

/// The body's width (without spines) lies in this range (metres).
pub const SIZE: (f32, f32) = (0.05, 0.15);

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
pub struct UrchinParams {
    /// body width without spines, metres
    #[param(range = 0.05..=0.15, default = 0.08, unit = "m")]
    pub size: f64,
    /// icosphere subdivisions: 320 or 1280 faces, one girdle each (one fewer at Far)
    #[param(range = 2..=3, default = 3)]
    pub subdivision: i64,
    /// body height over its width
    #[param(range = 0.4..=1.0, default = 0.7)]
    pub z_scale: f64,
    /// inset of each face to its girdle, fraction
    #[param(range = 0.05..=0.6, default = 0.3, unit = "fraction")]
    pub bevel_percentage: f64,
    /// chance that a girdle carries a spine
    #[param(range = 0.1..=1.0, default = 0.8)]
    pub spike_probability: f64,
    /// how far each girdle stands out, over the body radius
    #[param(range = 0.0..=0.15, default = 0.05)]
    pub girdle_height: f64,
    /// mean spine length over the body radius
    #[param(range = 0.2..=2.0, default = 0.8)]
    pub extrude_height: f64,
    /// spine base over its girdle's width
    #[param(range = 0.1..=1.0, default = 0.5)]
    pub spike_scale: f64,
    /// spine colour: 0 purple, 1 yellow
    #[param(range = 0.0..=1.0, default = 0.2)]
    pub spine_hue: f64,
}

pub fn species() -> Species<UrchinParams> {
    Species {
        name: "urchin",
        class: "urchin",
        description: "a sea urchin: a flattened, girdled body covered in long tapered spines",
        params: UrchinParams::default(),
        build,
    }
}

const SPINES: [Vec3; 3] = [Vec3::new(0.2, 0.04, 0.26), Vec3::new(0.4, 0.1, 0.14), Vec3::new(0.55, 0.45, 0.1)];
const BODY: Vec3 = Vec3::new(0.045, 0.025, 0.04);

/// A closed cone from a ring of `sides` points about `base` (radius `radius`, across the
/// unit `axis`) to the tip at `length` along it; u across 0..1, v 0 at the base, 1 at the tip.
fn spine(base: Vec3, axis: Vec3, radius: f32, length: f32, sides: u32) -> TriMesh {
    let side = axis.any_orthonormal_vector();
    let up = axis.cross(side);
    let mut mesh = TriMesh::default();
    for k in 0..sides {
        let a = std::f32::consts::TAU * k as f32 / sides as f32;
        let (s, c) = libm::sincosf(a);
        mesh.positions.push(base + (side * c + up * s) * radius);
        mesh.uvs.push(Vec2::new(k as f32 / sides as f32, 0.0));
    }
    mesh.positions.push(base + axis * length);
    mesh.uvs.push(Vec2::new(0.5, 1.0));
    for k in 0..sides {
        mesh.triangles.push([k, (k + 1) % sides, sides]);
    }
    for k in 1..sides - 1 {
        mesh.triangles.push([0, k + 1, k]);
    }
    mesh.compute_normals();
    mesh
}

fn build(p: &UrchinParams, seed: Seed, detail: Detail) -> Plant {
    let p = &p.clamped();
    let size = p.size as f32;
    let z_scale = p.z_scale as f32;
    let bevel = p.bevel_percentage as f32;
    let probability = p.spike_probability as f32;
    let girdle = p.girdle_height as f32;
    let extrude = p.extrude_height as f32;
    let spike_scale = p.spike_scale as f32;
    let hue = p.spine_hue as f32;
    let levels = p.subdivision as u32;
    let (levels, sides) = match detail {
        Detail::Near => (levels, 6),
        Detail::Far => (levels - 1, 3),
    };

    let mut rng = seed.child("urchin").rng();
    let spine_colour = drawn(&mut rng, &SPINES, hue, 0.15, 0.1);
    let body_colour = vary(&mut rng, BODY.lerp(spine_colour, 0.15), 0.1);
    let girdle_colour = body_colour.lerp(spine_colour, 0.5);
    let strata_assets::icosphere::Icosphere { directions: sphere, triangles: faces } =
        strata_assets::icosphere::icosphere(levels);
    let squash = Vec3::new(1.0, 1.0, z_scale);
    let mut body = TriMesh {
        positions: sphere.iter().map(|&q| q * squash).collect(),
        colors: vec![body_colour; sphere.len()],
        ..TriMesh::default()
    };
    let mut spines = TriMesh::default();
    for (f, &[a, b, c]) in faces.iter().enumerate() {
        let corners = [a, b, c].map(|i| body.positions[i as usize]);
        let middle = (corners[0] + corners[1] + corners[2]) / 3.0;
        let normal = (corners[1] - corners[0]).cross(corners[2] - corners[0]).normalize();
        // The girdle: the face inset and raised, joined to its edges by three quads.
        let lift = normal * girdle;
        let first = body.positions.len() as u32;
        for corner in corners {
            body.positions.push(middle + (corner - middle) * (1.0 - bevel) + lift);
            body.colors.push(girdle_colour);
        }
        let (inset, outer) = ([first, first + 1, first + 2], [a, b, c]);
        for k in 0..3 {
            let (o0, o1, i0, i1) = (outer[k], outer[(k + 1) % 3], inset[k], inset[(k + 1) % 3]);
            body.triangles.push([o0, o1, i1]);
            body.triangles.push([o0, i1, i0]);
        }
        body.triangles.push(inset);

        let mut rng = seed.child("spine").index(f as u64).rng();
        // The last girdle grows a spine if none has: the part is never empty.
        let last_chance = f + 1 == faces.len() && spines.positions.is_empty();
        if unit(&mut rng) > probability && !last_chance {
            continue;
        }
        // Spines are longest around the rim (the ambitus) and short underneath.
        let rim = libm::sqrtf((1.0 - normal.z * normal.z).max(0.0));
        let under = if normal.z < -0.5 { 0.35 } else { 1.0 };
        let length = extrude * (0.7 + 0.6 * unit(&mut rng)) * (0.55 + 0.45 * rim) * under;
        let axis = (normal + 0.12 * Vec3::new(signed(&mut rng), signed(&mut rng), signed(&mut rng))).normalize();
        let inradius = (1.0 - bevel) * (corners[0] - middle).length() * 0.5;
        let radius = spike_scale * inradius;
        let mut cone = spine(middle + lift - axis * 0.3 * radius, axis, radius, length, sides);
        let tip = vary(&mut rng, spine_colour * 1.4, 0.08);
        cone.colors = cone.uvs.iter().map(|uv| spine_colour.lerp(tip, uv.y)).collect();
        strata_plants::geom::append(&mut spines, &cone);
    }
    face_outward(&mut body);
    body.uvs = strata_mesh::box_uvs(&body.positions, &body.normals);

    let mut urchin = plant([
        part("Body", material("urchin", body_colour, 0.6, 0.05), false, body),
        part("Spines", material("urchin", spine_colour, 0.45, 0.15), false, spines),
    ]);
    scale_to(&mut urchin, Measure::PartAcross("Body"), (size * between(&mut rng, 0.85, 1.15)).clamp(SIZE.0, SIZE.1));
    rest_on_ground(&mut urchin);
    urchin
}
