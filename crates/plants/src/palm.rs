//! Palms: a tall bare trunk curving to one side, ringed with leaf scars, and a crown of
//! arching fronds (young ones up, old ones hanging).

use glam::Vec3;
use rand::RngExt;
use strata_core::Seed;

use crate::leaves::{self, Frond};
use crate::params::PalmParams;
use crate::trees::{self, Look};
use crate::{Detail, Plant, geom};

pub fn build(p: &PalmParams, look: &Look, seed: Seed, detail: Detail) -> Plant {
    let p = &p.clamped();
    let near = detail == Detail::Near;
    let height = p.growth_height as f32;
    let warp = p.trunk_warp as f32;
    let mut rng = seed.child("trunk").rng();
    let heading = std::f32::consts::TAU * rng.random::<f32>();
    let side = Vec3::new(libm::cosf(heading), libm::sinf(heading), 0.0);
    let spacing = if near { 0.12 } else { 0.6 };
    let rows = ((height / spacing) as usize).clamp(4, 300);
    let base_radius = p.branch_thickness as f32 * height;
    let (mut path, mut radii) = (Vec::with_capacity(rows + 1), Vec::with_capacity(rows + 1));
    let mut pos = Vec3::ZERO;
    for i in 0..=rows {
        let t = i as f32 / rows as f32;
        // The lean grows toward the top: a trunk curving up from a tilted base.
        let lean = warp * 0.5 * (1.0 - t) + 0.03 * libm::sinf(t * 7.0 + heading);
        if i > 0 {
            pos += (Vec3::Z + side * lean).normalize() * height / rows as f32;
        }
        let flare = 1.0 + 0.5 * libm::expf(-t * 25.0);
        let scars = if near { 1.0 + 0.05 * libm::cosf(pos.z * std::f32::consts::TAU / 0.18) } else { 1.0 };
        path.push(pos);
        radii.push(base_radius * (1.0 - 0.3 * t) * flare * scars);
    }
    let top = *path.last().unwrap_or(&Vec3::Z);
    let bark = geom::tube(&path, &radii, trees::sides(base_radius, detail).max(5), true);

    let count = p.frond_count as u32;
    let jitter = p.color_jitter as f32;
    let color = Vec3::new(0.05, 0.12, 0.03);
    let mut fronds = Default::default();
    let mut rng = seed.child("fronds").rng();
    for k in 0..count {
        let age = k as f32 / count as f32;
        let frond = Frond {
            length: p.frond_length as f32 * (0.75 + 0.4 * rng.random::<f32>()),
            rise: 1.1 - 1.3 * age,
            droop: p.frond_droop as f32 * (0.7 + 0.6 * rng.random::<f32>()),
            leaflets: p.leaflet_count as u32,
            leaflet_width: p.leaflet_width as f32,
            fold: p.leaf_fold as f32,
            detail,
        };
        let mut mesh = leaves::palm_frond(&frond, &mut rng);
        let azimuth = k as f32 * 2.399_963 + 0.2 * rng.random::<f32>();
        let to = glam::Affine3A::from_translation(top) * glam::Affine3A::from_rotation_z(azimuth);
        mesh = geom::transformed(&mesh, to);
        geom::paint(&mut mesh, leaves::jitter_color(color, jitter, &mut rng));
        geom::append(&mut fronds, &mesh);
    }
    trees::parts(bark, trees::bark_material(&p.bark, look), fronds, trees::leaf_material(color))
}
