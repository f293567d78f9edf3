//! Groups that move as one (`[creatures.groups.<name>.boids]`): fish schools and bird flocks
//! steered by Reynolds' boids (separation, alignment, cohesion) with obstacle avoidance,
//! migrating along the leader's heading and held inside their habitat (the water column, the
//! air over the ground); herds that walk together, side by side on one heading.
//!
//! A member's path is a pure function of the seed, the preset, the terrain field and the
//! obstacles: sequential sums in a fixed order, in f64, so any thread count gives the same
//! bits.

use glam::{DVec3, Vec2, Vec3};
use serde::{Deserialize, Serialize};
use strata_core::preset::Params;
use strata_placement::Obstacle;
use strata_sdf::TerrainSdf;

use crate::habitat::Spot;
use crate::params::{CreatureGroup, Habitat};

/// Simulation steps per frame: turns stay smooth at fast flight.
const SUBSTEPS: usize = 4;
/// Steepest climb or dive a member's body takes, degrees.
const MAX_PITCH_DEG: f64 = 30.0;
/// How fast a unit of steering turns a heading, radians per second (before `max_turn`).
const STEER_GAIN: f64 = 4.0;

/// How a group holds together.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields, default)]
pub struct BoidsParams {
    /// the group moves as one: a school, a flock or a herd
    ///
    /// Swimmers and fliers steer by boids along curved paths; walkers walk side by side on
    /// the leader's heading.
    #[param(default = false)]
    pub enabled: bool,
    /// where members start around the leader, body lengths
    #[param(range = 0.5..=30.0, default = 3.0, when = self.enabled)]
    pub spread: f64,
    /// how far a member sees its neighbours, body lengths
    #[param(range = 1.0..=30.0, default = 6.0, when = self.enabled)]
    pub reach: f64,
    /// steering away from neighbours closer than a body length and a half
    #[param(range = 0.0..=10.0, default = 1.5, when = self.enabled)]
    pub separation: f64,
    /// steering toward the neighbours' mean heading
    #[param(range = 0.0..=10.0, default = 1.0, when = self.enabled)]
    pub alignment: f64,
    /// steering toward the neighbours' centre
    #[param(range = 0.0..=10.0, default = 0.6, when = self.enabled)]
    pub cohesion: f64,
    /// steering away from obstacles, the camera and the habitat's bounds
    #[param(range = 0.0..=20.0, default = 4.0, when = self.enabled)]
    pub avoidance: f64,
    /// steering along the leader's first heading, so the group travels through the view
    #[param(range = 0.0..=10.0, default = 0.4, when = self.enabled)]
    pub migration: f64,
    /// fastest turn, degrees per second
    #[param(range = 5.0..=720.0, default = 120.0, unit = "deg/s", when = self.enabled)]
    pub max_turn: f64,
}

/// A member's pose on its path at one frame: its root, and where it faces (radians: yaw about
/// +Z from +X, unwrapped along the path so it never jumps a turn; pitch nose-up).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathPoint {
    pub frame: i64,
    pub position: Vec3,
    pub yaw: f32,
    pub pitch: f32,
}

/// What keeps a moving group inside its habitat.
pub struct Bounds<'a> {
    pub field: &'a TerrainSdf,
    pub obstacles: &'a [Obstacle],
    /// Where the camera stands at every frame.
    pub eyes: &'a [Vec3],
}

/// Whether members of `group` swim or fly free on boids paths (a school, a flock), rather
/// than walk side by side (a herd; hoppers, crawlers and hovering dragonflies likewise).
pub fn steers(group: &CreatureGroup) -> bool {
    group.boids.enabled && matches!(group.habitat(), Habitat::Water | Habitat::Sky)
}

/// The band of heights a swimmer or flier of `height` metres may hold over `xy`, or `None`
/// where the habitat has no room (no water there, for a fish).
fn column(group: &CreatureGroup, field: &TerrainSdf, xy: Vec2, height: f32) -> Option<(f32, f32)> {
    let ground = field.height(xy.x, xy.y);
    let level = field.water_level();
    match group.habitat() {
        Habitat::Water => {
            let margin = group.depth_margin as f32;
            let (lo, hi) = (ground + margin, level? - margin - height);
            (hi > lo).then_some((lo, hi))
        }
        Habitat::Sky => Some((ground + group.altitude_min as f32, ground + group.altitude_max as f32)),
        _ => None,
    }
}

/// The paths of a steering group's members over `frames` at `fps`: boids from their spots,
/// at `speed` m/s, for members `length` m long and `height` m tall.
pub fn simulate(
    group: &CreatureGroup,
    bounds: &Bounds,
    spots: &[Spot],
    (length, height): (f32, f32),
    speed: f32,
    (frames, fps): ((i64, i64), f64),
) -> Vec<Vec<PathPoint>> {
    let b = &group.boids;
    let length = f64::from(length.max(0.01));
    let speed = f64::from(speed).max(0.05);
    let reach = b.reach * length;
    let close = 1.5 * length;
    let dt = 1.0 / (fps.max(1e-6) * SUBSTEPS as f64);
    let max_turn = b.max_turn.to_radians() * dt;
    let heading = |s: &Spot| DVec3::new(f64::from(s.heading.cos()), f64::from(s.heading.sin()), 0.0);
    let migrate = spots.first().map_or(DVec3::X, heading);
    let mut pos: Vec<DVec3> = spots.iter().map(|s| s.position.as_dvec3()).collect();
    let mut vel: Vec<DVec3> = spots.iter().map(|s| (heading(s) + migrate).normalize_or(migrate) * speed).collect();
    let mut paths: Vec<Vec<PathPoint>> = vec![Vec::new(); spots.len()];
    let record = |pos: &[DVec3], vel: &[DVec3], frame: i64, paths: &mut Vec<Vec<PathPoint>>| {
        for ((p, v), path) in pos.iter().zip(vel).zip(paths.iter_mut()) {
            let yaw = v.y.atan2(v.x);
            let yaw = path.last().map_or(yaw, |last| unwrap(f64::from(last.yaw), yaw));
            let pitch = (v.z / v.length().max(1e-9)).clamp(-1.0, 1.0).asin();
            let pitch = pitch.clamp(-MAX_PITCH_DEG.to_radians(), MAX_PITCH_DEG.to_radians());
            path.push(PathPoint { frame, position: p.as_vec3(), yaw: yaw as f32, pitch: pitch as f32 });
        }
    };
    record(&pos, &vel, frames.0, &mut paths);
    for frame in frames.0 + 1..=frames.1 {
        for _ in 0..SUBSTEPS {
            let steer: Vec<DVec3> = (0..pos.len())
                .map(|i| {
                    let (mut apart, mut along, mut centre, mut n) = (DVec3::ZERO, DVec3::ZERO, DVec3::ZERO, 0.0);
                    for j in (0..pos.len()).filter(|&j| j != i) {
                        let d = pos[i] - pos[j];
                        let dist = d.length();
                        if dist < reach {
                            along += vel[j].normalize_or_zero();
                            centre += pos[j];
                            n += 1.0;
                        }
                        if dist < close {
                            apart += d.normalize_or(DVec3::Z) * (1.0 - dist / close);
                        }
                    }
                    let own = vel[i].normalize_or(migrate);
                    let mut s = b.separation * apart + b.migration * (migrate - own);
                    if n > 0.0 {
                        s += b.alignment * ((along / n).normalize_or(own) - own);
                        s += b.cohesion * (centre / n - pos[i]) / reach;
                    }
                    s + b.avoidance * avoid(group, bounds, pos[i], (length, f64::from(height)))
                })
                .collect();
            for i in 0..pos.len() {
                let own = vel[i].normalize_or(migrate);
                let wanted = (own + steer[i] * dt * STEER_GAIN).normalize_or(own);
                let dir = turn_toward(own, wanted, max_turn);
                let pace = (vel[i].length() + (steer[i].dot(own)) * speed * dt).clamp(0.7 * speed, 1.3 * speed);
                vel[i] = dir * pace;
                let next = pos[i] + vel[i] * dt;
                // Never out of the water or into the ground, whatever the steering did: where
                // the habitat ends (a shore, for a fish) the member turns back instead.
                match column(group, bounds.field, next.truncate().as_vec2(), height) {
                    Some((lo, hi)) => pos[i] = next.with_z(next.z.clamp(f64::from(lo), f64::from(hi.max(lo)))),
                    None => vel[i] = DVec3::new(-vel[i].x, -vel[i].y, vel[i].z),
                }
            }
        }
        record(&pos, &vel, frame, &mut paths);
    }
    paths
}

/// Steering away from the habitat's bounds, the obstacles and the camera, stronger the closer.
fn avoid(group: &CreatureGroup, bounds: &Bounds, p: DVec3, (length, height): (f64, f64)) -> DVec3 {
    let mut s = DVec3::ZERO;
    let room = 2.0 * length;
    if let Some((lo, hi)) = column(group, bounds.field, p.truncate().as_vec2(), height as f32) {
        let (lo, hi) = (f64::from(lo), f64::from(hi));
        let band = room.min(0.5 * (hi - lo).max(0.0));
        if band > 0.0 {
            s.z += ((lo + band - p.z) / band).clamp(0.0, 1.0);
            s.z -= ((p.z - (hi - band)) / band).clamp(0.0, 1.0);
        }
    }
    for o in bounds.obstacles {
        let d = p.truncate() - o.centre.as_dvec2();
        let gap = d.length() - f64::from(o.radius);
        if gap < room && p.z > f64::from(o.bottom) && p.z < f64::from(o.top) {
            s += d.normalize_or_zero().extend(0.0) * (1.0 - gap.max(0.0) / room);
        }
    }
    for e in bounds.eyes {
        let d = p - e.as_dvec3();
        let gap = d.length();
        if gap < 2.0 * room {
            s += d.normalize_or(DVec3::Z) * (1.0 - gap / (2.0 * room));
        }
    }
    s
}

/// `from` turned toward `to` (both unit) by at most `max` radians.
fn turn_toward(from: DVec3, to: DVec3, max: f64) -> DVec3 {
    let angle = from.dot(to).clamp(-1.0, 1.0).acos();
    if angle <= max {
        return to;
    }
    let axis = from.cross(to);
    let axis = if axis.length_squared() > 1e-18 { axis.normalize() } else { DVec3::Z };
    glam::DQuat::from_axis_angle(axis, max) * from
}

/// `angle` shifted by whole turns to lie within half a turn of `previous`.
fn unwrap(previous: f64, angle: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    angle + tau * ((previous - angle) / tau).round()
}

/// How well a group's headings agree at one instant: the length of the mean of their unit
/// directions (1: all one way, near 0: every way).
pub fn alignment(directions: &[Vec3]) -> f32 {
    let units: Vec<Vec3> = directions.iter().map(|d| d.normalize_or_zero()).collect();
    if units.is_empty() {
        return 0.0;
    }
    (units.iter().copied().sum::<Vec3>() / units.len() as f32).length()
}

#[cfg(test)]
mod tests {
    use strata_core::Seed;
    use strata_sdf::{GroundParams, TerrainShape};

    use super::*;

    fn field() -> TerrainSdf {
        let ground =
            GroundParams { amplitude: 2.0, feature_size: 80.0, octaves: 3, lacunarity: 2.0, gain: 0.5, slope: 0.0 };
        TerrainSdf::new(&TerrainShape::ground_only(ground), Seed(3))
    }

    fn flock() -> CreatureGroup {
        toml::from_str("template = \"bird\"\ncount = 12\n[boids]\nenabled = true").unwrap()
    }

    /// Twelve birds on a grid, every one heading its own way, 20 m up.
    fn spots(field: &TerrainSdf) -> Vec<Spot> {
        (0..12)
            .map(|k| {
                let xy = Vec2::new((k % 4) as f32 * 1.5, (k / 4) as f32 * 1.5);
                let z = field.height(xy.x, xy.y) + 12.0;
                Spot { position: xy.extend(z), heading: k as f32 * 2.3, travel: 0.0 }
            })
            .collect()
    }

    fn headings(paths: &[Vec<PathPoint>], at: usize) -> Vec<Vec3> {
        paths.iter().map(|p| Vec2::from_angle(p[at].yaw).extend(p[at].pitch.sin())).collect()
    }

    #[test]
    fn a_flock_that_starts_every_way_flies_one_way_apart_and_in_the_air() {
        let (field, group) = (field(), flock());
        let bounds = Bounds { field: &field, obstacles: &[], eyes: &[] };
        let start = spots(&field);
        let paths = simulate(&group, &bounds, &start, (0.4, 0.1), 6.0, ((1, 72), 24.0));
        let first: Vec<Vec3> = start.iter().map(|s| Vec2::from_angle(s.heading).extend(0.0)).collect();
        assert!(alignment(&first) < 0.5, "the start is already aligned");
        let end = headings(&paths, 71);
        assert!(alignment(&end) > 0.9, "headings at the end {end:?}");
        for (i, a) in paths.iter().enumerate() {
            let p = a[71].position;
            let above = p.z - field.height(p.x, p.y);
            assert!((4.0..=20.0).contains(&above), "bird {i} {above} m up");
            let nearest = paths
                .iter()
                .enumerate()
                .filter(|&(j, _)| j != i)
                .map(|(_, b)| b[71].position.distance(p))
                .fold(f32::INFINITY, f32::min);
            assert!(nearest > 0.2, "bird {i} is {nearest} m from another");
            // The path moves where the body faces, and its yaw never jumps a turn.
            let step = a[71].position - a[70].position;
            let facing = Vec2::from_angle(a[71].yaw).extend(0.0);
            assert!(step.truncate().extend(0.0).normalize().dot(facing) > 0.9, "bird {i} flies sideways");
            assert!(a.windows(2).all(|w| (w[1].yaw - w[0].yaw).abs() < 0.5), "bird {i}'s yaw jumps");
        }
        assert_eq!(paths, simulate(&group, &bounds, &start, (0.4, 0.1), 6.0, ((1, 72), 24.0)), "not repeatable");
    }

    #[test]
    fn members_turn_away_from_a_trunk_and_the_camera() {
        let (field, group) = (field(), flock());
        let start = spots(&field);
        let ahead = start[0].position + Vec3::new(8.0, 0.0, 0.0);
        let trunk =
            Obstacle { entry: "tree".into(), id: 0, centre: ahead.truncate(), radius: 1.0, bottom: -100.0, top: 100.0 };
        let obstacles = [trunk];
        let eyes = [start[5].position + Vec3::new(6.0, 0.0, 0.0)];
        let bounds = Bounds { field: &field, obstacles: &obstacles, eyes: &eyes };
        let aligned: Vec<Spot> = start.iter().map(|s| Spot { heading: 0.0, ..*s }).collect();
        let paths = simulate(&group, &bounds, &aligned, (0.4, 0.1), 4.0, ((1, 48), 24.0));
        for (i, path) in paths.iter().enumerate() {
            for p in path {
                let gap = p.position.truncate().distance(ahead.truncate()) - 1.0;
                assert!(gap > 0.0, "bird {i} flies into the trunk at frame {}", p.frame);
                assert!(p.position.distance(eyes[0]) > 0.3, "bird {i} flies into the camera");
            }
        }
    }

    #[test]
    fn turns_are_limited_and_yaw_is_unwrapped() {
        let turned = turn_toward(DVec3::X, DVec3::NEG_X, 0.1);
        assert!((turned.dot(DVec3::X) - 0.1f64.cos()).abs() < 1e-9, "{turned}");
        assert!((unwrap(3.1, -3.1) - (std::f64::consts::TAU - 3.1)).abs() < 1e-9);
    }
}
