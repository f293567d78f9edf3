//! Where creatures go: candidate spots drawn in the first frame's view, kept when the habitat
//! allows them (ground clear of obstacles, the sky, the water, the ground at the camera's feet)
//! and, for walkers, when the whole walk of the frame range stays on such ground.
//!
//! Spots are a pure function of the seed, the preset, the terrain field and the cameras: the
//! output resolution and sample count never enter.

use glam::{Vec2, Vec3};
use rand::RngExt;
use strata_core::Seed;
use strata_placement::Obstacle;
use strata_sdf::TerrainSdf;
use strata_usd::StageCamera;

use crate::params::{CreatureGroup, Habitat};

/// Draws per creature before it is left out.
const TRIES: u64 = 400;
/// Steps along a walk at which the ground is checked, m.
const PATH_STEP: f32 = 0.5;
/// Air kept clear straight above every step of a walk, m.
const OPEN_ABOVE: f32 = 3.0;
/// The highest a shore creature stands above the water, m.
const SHORE_RISE: f32 = 2.5;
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

/// Where a spot is drawn.
#[derive(Clone, Copy, Debug)]
pub enum Draw {
    /// Anywhere in the first frame's view between the group's distances.
    InView,
    /// Within `spread` metres of a group's leader, on its heading (a herd walks one way) or
    /// near its height (a school, a flock).
    NearLeader { leader: Spot, spread: f32 },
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
    place_drawn(group, seed, around, (radius, height, travel), Draw::InView)
}

/// As [`place`], drawing where `draw` says.
pub fn place_drawn(
    group: &CreatureGroup,
    seed: Seed,
    around: &Surroundings,
    (radius, height, travel): (f32, f32, f32),
    draw: Draw,
) -> Option<Spot> {
    let habitat = group.habitat();
    let water_level = around.field.water_level();
    let wet = matches!(habitat, Habitat::Water | Habitat::Shore | Habitat::Seabed | Habitat::OverWater);
    if wet && water_level.is_none() {
        return None;
    }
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
        let (xy, heading) = match draw {
            Draw::InView => {
                // Uniform over the ring's area, within the view's horizontal angle.
                let d = (near * near + rng.random::<f32>() * (far * far - near * near)).sqrt();
                let angle = (rng.random::<f32>() * 2.0 - 1.0) * half_fov * 0.9;
                let xy = eye.truncate() + Vec2::from_angle(angle).rotate(forward) * d;
                (xy, rng.random::<f32>() * std::f32::consts::TAU)
            }
            Draw::NearLeader { leader, spread } => {
                let (a, r) = (rng.random::<f32>() * std::f32::consts::TAU, spread * rng.random::<f32>().sqrt());
                let heading = leader.heading + (rng.random::<f32>() * 2.0 - 1.0) * 0.08;
                (leader.position.truncate() + Vec2::from_angle(a) * r, heading)
            }
        };
        let ground = around.field.height(xy.x, xy.y);
        let level = water_level.unwrap_or(f32::NEG_INFINITY);
        let margin = group.depth_margin as f32;
        // Swimmers and fliers near a leader hold near its height.
        let pick = |lo: f32, hi: f32, u: f32| match draw {
            Draw::InView => lerp(lo, hi, u),
            Draw::NearLeader { leader, spread } => (leader.position.z + (2.0 * u - 1.0) * 0.3 * spread).clamp(lo, hi),
        };
        let z = match habitat {
            Habitat::Ground | Habitat::NearCamera => ground,
            Habitat::Sky => pick(ground + group.altitude_min as f32, ground + group.altitude_max as f32, rng.random()),
            Habitat::Water => {
                let (lo, hi) = (ground + margin, level - margin - height);
                if hi <= lo {
                    return None;
                }
                pick(lo, hi, rng.random())
            }
            Habitat::Shore if ground > level + 0.05 && ground < level + SHORE_RISE => ground,
            Habitat::Seabed if ground < level - margin - height => ground,
            // Low over the water: the group's altitudes, kept within a dragonfly's reach.
            Habitat::OverWater if ground < level - 0.05 => {
                let (lo, hi) = (group.altitude_min.min(0.4) as f32, group.altitude_max.min(2.0) as f32);
                level + lerp(lo, hi.max(lo), rng.random())
            }
            Habitat::Shore | Habitat::Seabed | Habitat::OverWater => return None,
        };
        let position = Vec3::new(xy.x, xy.y, z);
        let crowded = around.taken.iter().any(|(p, r)| p.distance(position) < r + radius + group.spacing as f32);
        let walks = matches!(habitat, Habitat::Ground | Habitat::NearCamera | Habitat::Shore | Habitat::Seabed);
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
        // On land the ground is dry; on the seabed it stays under water.
        let dry = match group.habitat() {
            Habitat::Seabed => field.water_level().is_some_and(|level| z < level - 0.1),
            _ => field.water_level().is_none_or(|level| z > level + 0.05),
        };
        // Open air over the ground: not under a rock mass, an overhang or a cave roof. A ray
        // straight up, not the field's distance: on dunes and shores the field's distance is a
        // lower bound well under the true one, and refused open ground.
        let open = matches!(field.trace(p + Vec3::Z * 0.1, Vec3::Z, OPEN_ABOVE), Ok(None));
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

#[cfg(test)]
mod tests {
    use glam::DMat4;
    use strata_sdf::{GroundParams, TerrainShape};

    use super::*;

    fn field() -> TerrainSdf {
        let ground =
            GroundParams { amplitude: 3.0, feature_size: 60.0, octaves: 4, lacunarity: 2.0, gain: 0.5, slope: 0.02 };
        TerrainSdf::new(&TerrainShape::ground_only(ground), Seed(7))
    }

    /// A camera 1.6 m over the ground at the origin, looking along +Y, a little down.
    fn camera(field: &TerrainSdf) -> StageCamera {
        let eye = glam::DVec3::new(0.0, 0.0, f64::from(field.height(0.0, 0.0)) + 1.6);
        StageCamera {
            path: "/c".into(),
            to_world: DMat4::from_translation(eye) * DMat4::from_rotation_x(80f64.to_radians()),
            focal_length_mm: 24.0,
            horizontal_aperture_mm: 36.0,
            vertical_aperture_mm: 20.25,
            near: 0.05,
            far: 1000.0,
        }
    }

    fn group(template: &str) -> CreatureGroup {
        toml::from_str(&format!("template = \"{template}\"\ncount = 1")).unwrap()
    }

    #[test]
    fn walkers_stand_in_view_on_open_ground_and_walk_clear_of_obstacles() {
        let field = field();
        let camera = camera(&field);
        let eye = camera.position().as_vec3();
        // A row of trunks right across the view, 12 m ahead.
        let obstacles: Vec<Obstacle> = (-20..=20)
            .map(|i| Obstacle {
                entry: "tree".into(),
                id: i64::from(i),
                centre: Vec2::new(i as f32, 12.0),
                radius: 0.3,
                bottom: -100.0,
                top: 100.0,
            })
            .collect();
        let g = group("herbivore");
        let around = Surroundings { field: &field, camera: &camera, obstacles: &obstacles, taken: &[], eyes: &[eye] };
        let mut placed = 0;
        for k in 0..20 {
            let Some(spot) = place(&g, Seed(k), &around, 0.6, 1.4, 5.0) else { continue };
            placed += 1;
            assert_eq!(place(&g, Seed(k), &around, 0.6, 1.4, 5.0), Some(spot), "the same seed, the same spot");
            assert!((spot.position.z - field.height(spot.position.x, spot.position.y)).abs() < 1e-4);
            let d = spot.position.truncate().distance(eye.truncate());
            assert!((g.min_distance as f32..=g.max_distance as f32).contains(&d), "{d} m from the camera");
            assert!(camera.sees(spot.position.as_dvec3(), 1.0), "out of view: {spot:?}");
            let dir = Vec2::from_angle(spot.heading);
            for s in 0..=10 {
                let p = spot.position.truncate() + dir * 0.5 * s as f32;
                let p = Vec3::new(p.x, p.y, field.height(p.x, p.y));
                let gap = obstacles.iter().map(|o| o.distance(p)).fold(f32::INFINITY, f32::min);
                assert!(gap > 0.6 + g.clearance as f32, "the walk passes {gap} m from a trunk");
            }
        }
        assert!(placed >= 15, "only {placed} of 20 walkers found room");
    }

    #[test]
    fn birds_fly_over_the_ground_and_fish_need_water() {
        let field = field();
        let camera = camera(&field);
        let eye = camera.position().as_vec3();
        let around = Surroundings { field: &field, camera: &camera, obstacles: &[], taken: &[], eyes: &[eye] };
        let bird = group("bird");
        let spot = place(&bird, Seed(1), &around, 0.2, 0.1, 7.0).expect("room in the sky");
        let above = spot.position.z - field.height(spot.position.x, spot.position.y);
        assert!((bird.altitude_min as f32..=bird.altitude_max as f32).contains(&above), "{above} m up");
        assert_eq!(place(&group("fish"), Seed(1), &around, 0.2, 0.1, 1.0), None, "a fish on dry land");
    }

    #[test]
    fn creatures_keep_clear_of_each_other_and_of_the_walking_camera() {
        let field = field();
        let camera = camera(&field);
        let g = group("herbivore");
        let first = {
            let eye = camera.position().as_vec3();
            let around = Surroundings { field: &field, camera: &camera, obstacles: &[], taken: &[], eyes: &[eye] };
            place(&g, Seed(3), &around, 0.6, 1.4, 0.0).unwrap()
        };
        // A low camera walks right through a second place; a creature already stands at the first.
        let crossing = first.position + Vec3::new(3.0, 0.0, 0.5);
        let eyes = [camera.position().as_vec3(), crossing];
        let taken = [(first.position, 0.6)];
        let around = Surroundings { field: &field, camera: &camera, obstacles: &[], taken: &taken, eyes: &eyes };
        let mut placed = 0;
        for k in 0..40 {
            if let Some(s) = place(&g, Seed(100 + k), &around, 0.6, 1.4, 4.0) {
                placed += 1;
                assert!(s.position.distance(first.position) > 1.2 + g.spacing as f32, "{s:?} crowds the first");
                let dir = Vec2::from_angle(s.heading).extend(0.0);
                let nearest = (0..=8)
                    .map(|t| (s.position + dir * 0.5 * t as f32).distance(crossing))
                    .fold(f32::INFINITY, f32::min);
                assert!(nearest > 0.6 + EYE_CLEARANCE, "{s:?} walks {nearest} m from the camera");
            }
        }
        assert!(placed >= 20, "only {placed} of 40 found room");
    }
}
