//! Tube coral, after Infinigen's Tube Coral (modelled on Aplysina tube sponges): the base is
//! the dual of a perturbed icosphere (five- and six-sided faces) squashed onto the ground;
//! some upward faces are inset and extruded several times, roughly along +z, into tubes of
//! differing lengths; each tube's top face is removed, and the surface is smoothed and
//! given a wall, so every tube is hollow.

use glam::{Quat, Vec3};
use serde::{Deserialize, Serialize};
use strata_core::preset::Params;
use strata_core::{Rng, Seed};
use strata_mesh::box_uvs;
use strata_plants::{Detail, Plant, Species};

use super::look::{coral, fit_size, heading, pick_color, shade_by_height};
use super::poly::PolyMesh;
use super::random::{between, signed, unit};
use super::tentacles::TentacleParams;

/// Faces whose normal is at least this far up may become tubes.
const UPWARD: f32 = 0.55;
/// A tube's mouth over the face it rises from: the rest of the face is a rim around it.
const INSET: f32 = 0.72;
/// The first extrusion widens into the tube: Aplysina's tubes are wide next to their base.
const FOOT_FLARE: f32 = 1.4;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
pub struct TubeCoralParams {
    /// radius of the base the tubes rise from, metres
    #[param(range = 0.04..=0.2, default = 0.09, unit = "m")]
    pub radius: f64,
    /// random displacement of the base's faces, fraction of its radius
    #[param(range = 0.0..=0.3, default = 0.12)]
    pub face_perturbation: f64,
    /// length of a short extrusion (every tube's foot, and short tubes), over the base radius
    #[param(range = 0.1..=1.0, default = 0.4)]
    pub short_extrude_length: f64,
    /// length of a long extrusion (tall tubes), over the base radius
    #[param(range = 0.5..=3.0, default = 0.9)]
    pub long_extrude_length: f64,
    /// random tilt of each extrusion away from straight up
    #[param(range = 0.0..=0.8, default = 0.25)]
    pub extrusion_direction_perturbation: f64,
    /// azimuth the tubes are dragged toward, radians
    #[param(range = 0.0..=6.3, default = 1.0, unit = "rad")]
    pub drag_direction: f64,
    /// how far the tubes lean toward the drag direction
    #[param(range = 0.0..=0.6, default = 0.15)]
    pub drag_strength: f64,
    /// chance that an upward face (not touching another tube) grows a tube
    #[param(range = 0.05..=1.0, default = 0.7)]
    pub extrusion_probability: f64,
    /// tube wall over the narrowest tube's radius
    #[param(range = 0.1..=0.5, default = 0.3)]
    pub wall_thickness: f64,
    #[param(section, default = TentacleParams::none())]
    pub tentacles: TentacleParams,
}

pub fn tube_coral() -> Species<TubeCoralParams> {
    Species {
        name: "tube_coral",
        class: "coral",
        description: "a tube sponge (Aplysina): hollow tubes of differing heights rising from a lumpy base",
        params: TubeCoralParams::default(),
        build,
    }
}

/// How the tubes are extruded.
struct Extrusion {
    short: f32,
    long: f32,
    perturbation: f32,
    drag: Vec3,
}

impl Extrusion {
    /// Grows face `f` of `mesh` into an open tube: the face is inset, the mouth pushed out
    /// segment by segment (each turned toward its own direction), and left open on top.
    /// Returns the tube's radius above its foot.
    fn tube(&self, rng: &mut Rng, mesh: &mut PolyMesh, f: usize) -> f32 {
        let face = std::mem::take(&mut mesh.faces[f]);
        let centre = mesh.loop_centroid(&face);
        let mut normal = mesh.loop_normal(&face).normalize_or(Vec3::Z);
        let mut ring: Vec<Vec3> =
            face.iter().map(|&v| centre + (mesh.positions[v as usize] - centre) * INSET).collect();
        let radius = FOOT_FLARE * ring.iter().map(|p| p.distance(centre)).sum::<f32>() / ring.len() as f32;
        let mut below = mesh.join(&face, &ring);
        // A short foot, then a long tube or a stubby one: extrusions of differing lengths.
        let tall = unit(rng) < 0.6;
        let lengths = if tall {
            vec![self.short, self.long, self.long]
        } else {
            vec![self.short, self.short * between(rng, 0.6, 1.0)]
        };
        let mut dir = (normal + Vec3::Z).normalize();
        for (s, scale) in lengths.into_iter().enumerate() {
            let wobble = Vec3::new(signed(rng), signed(rng), 0.0) * self.perturbation;
            let up = if s == 0 { 0.5 } else { 1.0 };
            dir = (dir + (Vec3::Z * up + wobble + self.drag) * 0.6).normalize();
            let length = scale * between(rng, 0.7, 1.3);
            let centre = ring.iter().sum::<Vec3>() / ring.len() as f32;
            // Tubes flare a little toward the mouth, as Aplysina's do.
            let flare = if s == 0 { FOOT_FLARE } else { between(rng, 1.0, 1.08) };
            let turn = Quat::from_rotation_arc(normal, dir);
            ring = ring.iter().map(|&p| centre + dir * length + turn * (p - centre) * flare).collect();
            normal = dir;
            below = mesh.join(&below, &ring);
        }
        radius
    }
}

fn build(p: &TubeCoralParams, seed: Seed, detail: Detail) -> Plant {
    let p = &p.clamped();
    let radius = p.radius as f32;
    let perturbation = p.face_perturbation as f32;
    let probability = p.extrusion_probability as f32;
    let extrusion = Extrusion {
        short: p.short_extrude_length as f32 * radius,
        long: p.long_extrude_length as f32 * radius,
        perturbation: p.extrusion_direction_perturbation as f32,
        drag: heading(p.drag_direction as f32, std::f32::consts::FRAC_PI_2) * p.drag_strength as f32,
    };

    let mut rng = seed.child("base").rng();
    let mut sphere = PolyMesh::icosphere(1);
    for q in &mut sphere.positions {
        *q *= 1.0 + perturbation * signed(&mut rng);
    }
    // A low lump squashed onto the ground, flat where it rests.
    let mut mesh = sphere.dual();
    for q in &mut mesh.positions {
        *q = Vec3::new(q.x * radius, q.y * radius, ((0.55 * q.z + 0.3) * radius).max(0.0));
    }

    // Upward faces grow tubes at random, never two touching; at least the topmost one does.
    let mut rng = seed.child("tubes").rng();
    let upward: Vec<(usize, f32)> =
        (0..mesh.faces.len()).map(|f| (f, mesh.area_normal(f).normalize_or(Vec3::Z).z)).collect();
    let mut taken = vec![false; mesh.positions.len()];
    let mut chosen = Vec::new();
    for &(f, up) in &upward {
        if up >= UPWARD && unit(&mut rng) < probability && mesh.faces[f].iter().all(|&v| !taken[v as usize]) {
            mesh.faces[f].iter().for_each(|&v| taken[v as usize] = true);
            chosen.push(f);
        }
    }
    if chosen.is_empty() {
        chosen.extend(upward.iter().max_by(|a, b| a.1.total_cmp(&b.1)).map(|&(f, _)| f));
    }
    let narrowest = chosen.iter().map(|&f| extrusion.tube(&mut rng, &mut mesh, f)).fold(f32::INFINITY, f32::min);
    mesh.faces.retain(|face| !face.is_empty());

    let levels = if detail == Detail::Near { 2 } else { 0 };
    for _ in 0..levels {
        mesh = mesh.subdivided();
    }
    let thickness = p.wall_thickness as f32 * narrowest;
    let mut body = mesh.solidified(thickness).triangulated();
    fit_size(&mut body);
    body.compute_normals();
    body.uvs = box_uvs(&body.positions, &body.normals);
    let color = pick_color(seed);
    shade_by_height(&mut body, color, 0.3);
    coral(body, color, &p.tentacles, seed, detail)
}
