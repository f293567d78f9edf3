//! Where creatures go: candidate spots drawn in the first frame's view, kept when the habitat
//! allows them (ground clear of obstacles, the sky, the water, the ground at the camera's feet)
//! and, for walkers, when the whole walk of the frame range stays on such ground.
//!
//! Spots are a pure function of the seed, the preset, the terrain field and the cameras: the
//! output resolution and sample count never enter.

use glam::{Vec2, Vec3};
use rand::RngExt;
use strata_core::Seed;
use strata_sdf::TerrainSdf;
use strata_stage_scatter::Obstacle;
use strata_usd::StageCamera;

use crate::params::{CreatureGroup, Habitat};

/// Draws per creature before it is left out.
const TRIES: u64 = 400;
/// Steps along a walk at which the ground is checked, m.
const PATH_STEP: f32 = 0.5;
/// Room kept between a creature and the camera at any frame, m (beyond the creature's size).
const EYE_CLEARANCE: f32 = 0.3;

/// One creature's place: where its root stands at the first frame and which way it heads
/// (radians about +Z from +X), and how far it travels over the frames.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spot {
    pub position: Vec3,
    pub heading: f32,
    pub travel: f32,
}

/// What a group's placement reads of the scene.
pub struct Surroundings<'a> {
    pub field: &'a TerrainSdf,
    pub camera: &'a StageCamera,
    /// Trees, boulders and other blocking placements near the camera.
    pub obstacles: &'a [Obstacle],
    /// Spots of creatures already placed, with their radii.
    pub taken: &'a [(Vec3, f32)],
    /// Where the camera stands at every frame: no creature's path comes near a walking camera.
    pub eyes: &'a [Vec3],
}

/// A spot for one creature of `radius` (m, around its root) and `height` (m) that travels
/// `travel` metres over the frames, drawn from `seed`; `None` when the habitat has no room.
pub fn place(
    group: &CreatureGroup,
    seed: Seed,
    around: &Surroundings,
    radius: f32,
    height: f32,
    travel: f32,
) -> Option<Spot> {
    let habitat = group.habitat();
    let eye = around.camera.position().as_vec3();
    let (near, far) = match habitat {
        // A beetle is only seen at the camera's feet.
        Habitat::NearCamera => (group.min_distance.min(0.6) as f32, group.max_distance.min(3.0) as f32),
        _ => (group.min_distance as f32, group.max_distance as f32),
    };
    let half_fov = 0.5 * around.camera.horizontal_fov() as f32;
    let forward = around.camera.forward().as_vec3().truncate().normalize_or(Vec2::X);
    (0..TRIES).find_map(|k| {
        let mut rng = seed.index(k).rng();
        // Uniform over the ring's area, within the view's horizontal angle.
        let d = (near * near + rng.random::<f32>() * (far * far - near * near)).sqrt();
        let angle = (rng.random::<f32>() * 2.0 - 1.0) * half_fov * 0.9;
        let xy = eye.truncate() + Vec2::from_angle(angle).rotate(forward) * d;
        let heading = rng.random::<f32>() * std::f32::consts::TAU;
        let ground = around.field.height(xy.x, xy.y);
        let z = match habitat {
            Habitat::Ground | Habitat::NearCamera => ground,
            Habitat::Sky => ground + lerp(group.altitude_min as f32, group.altitude_max as f32, rng.random()),
            Habitat::Water => {
                let level = around.field.water_level()?;
                let margin = group.depth_margin as f32;
                let (lo, hi) = (ground + margin, level - margin - height);
                if hi <= lo {
                    return None;
                }
                lerp(lo, hi, rng.random())
            }
        };
        let position = Vec3::new(xy.x, xy.y, z);
        let crowded = around.taken.iter().any(|(p, r)| p.distance(position) < r + radius + group.spacing as f32);
        let walks = matches!(habitat, Habitat::Ground | Habitat::NearCamera);
        let ok = !crowded
            && clear_of_the_camera(around, position, heading, travel, radius + EYE_CLEARANCE)
            && (!walks || walkable(group, around, position, heading, travel, radius))
            && in_sight(around, position + Vec3::Z * 0.5 * height);
        ok.then_some(Spot { position, heading, travel })
    })
}

/// Whether a path of `travel` metres from `start` along `heading` keeps `room` from the camera
/// at every frame.
fn clear_of_the_camera(around: &Surroundings, start: Vec3, heading: f32, travel: f32, room: f32) -> bool {
    let dir = Vec2::from_angle(heading).extend(0.0);
    let steps = (travel / PATH_STEP).ceil() as usize;
    (0..=steps).all(|s| {
        let p = start + dir * (s as f32 * PATH_STEP).min(travel);
        around.eyes.iter().all(|e| e.distance(p) > room)
    })
}

/// Whether every step of a walk of `travel` metres from `start` along `heading` stands on dry,
/// gentle, open ground clear of obstacles.
fn walkable(group: &CreatureGroup, around: &Surroundings, start: Vec3, heading: f32, travel: f32, radius: f32) -> bool {
    let field = around.field;
    let max_slope = (group.max_slope_deg as f32).to_radians().tan();
    let dir = Vec2::from_angle(heading);
    let steps = (travel / PATH_STEP).ceil() as usize;
    (0..=steps).all(|s| {
        let xy = start.truncate() + dir * (s as f32 * PATH_STEP).min(travel);
        let z = field.height(xy.x, xy.y);
        let p = Vec3::new(xy.x, xy.y, z);
        let dry = field.water_level().is_none_or(|level| z > level + 0.05);
        // Open air over the ground: not under a rock mass, an overhang or a cave roof.
        let open = field.distance(p + Vec3::Z * 0.5) > 0.25;
        let clear = around.obstacles.iter().all(|o| o.distance(p) > radius + group.clearance as f32);
        dry && open && clear && field.slope_at(xy.x, xy.y) <= max_slope
    })
}

/// Whether the camera sees `target` in its frame with no terrain in between.
fn in_sight(around: &Surroundings, target: Vec3) -> bool {
    if !around.camera.sees(target.as_dvec3(), 0.0) {
        return false;
    }
    let eye = around.camera.position().as_vec3();
    let (dir, d) = ((target - eye).normalize(), target.distance(eye));
    match around.field.trace(eye, dir, d) {
        Ok(None) => true,
        // Grazing the ground right at the target still shows it.
        Ok(Some(hit)) => hit > d - 0.3,
        Err(_) => false,
    }
}

fn lerp(a: f32, b: f32, t: f32) -> f32 {
    a + (b - a) * t
}
