//! A camera that walks: a smooth random walk from the static placement, kept at its height
//! above the ground, clear of the terrain and of every obstacle, with bounded speed and turn
//! rate. Tries are independent draws; the first that holds for every frame is kept, and when
//! none does the error gives statistics of what was tried.
//!
//! The heading turns at a rate that is a smooth random signal (a few slow sinusoids whose
//! weights sum to one, so it never leaves its bound), the pitch sways a little about the
//! preset's, and the speed varies between 40% and 80% of the bound in the plane, which leaves
//! the rest for climbing with the ground. A walk steers around what is ahead: when an obstacle
//! lies within a turning circle of its path, it turns at the full rate toward the clearer side
//! until the way is open.

use glam::{DVec3, Vec3};
use rand::RngExt;
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::{Params, Visitor};
use strata_sdf::TerrainSdf;
use strata_stage_scatter::Obstacle;

use crate::view_frame;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrajectoryParams {
    /// Top speed, m/s.
    pub speed: f64,
    /// Top rate of turn of the view direction, degrees/s.
    pub turn_rate_deg: f64,
    /// Least distance from the eye to the terrain, m (never less than the near distance).
    pub clearance: f64,
    /// Least distance from the eye to an obstacle's bounding cylinder, m.
    pub min_obstacle_distance: f64,
    /// Random walks tried before giving up.
    pub tries: i64,
}

impl Default for TrajectoryParams {
    fn default() -> TrajectoryParams {
        TrajectoryParams { speed: 2.0, turn_rate_deg: 30.0, clearance: 0.5, min_obstacle_distance: 1.0, tries: 32 }
    }
}

impl Params for TrajectoryParams {
    fn visit(&self, v: &mut dyn Visitor) {
        v.number("speed", self.speed, 0.0..=100.0, "top speed of the walking camera, m/s");
        v.number("turn_rate_deg", self.turn_rate_deg, 0.0..=360.0, "top turn rate of the view, degrees/s");
        v.number("clearance", self.clearance, 0.0..=100.0, "least distance from the eye to the terrain, m");
        v.number(
            "min_obstacle_distance",
            self.min_obstacle_distance,
            0.0..=1000.0,
            "least distance to a tree or rock, m",
        );
        v.integer("tries", self.tries, 0..=10_000, "random walks tried before giving up");
    }
}

/// The camera at one frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    pub position: DVec3,
    pub pitch_deg: f64,
    pub yaw_deg: f64,
}

/// A found trajectory, one pose per frame, with its figures.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    pub poses: Vec<Pose>,
    pub length: f64,
    pub top_speed: f64,
    pub top_turn_rate_deg: f64,
    /// Least distance to an obstacle over the frames (infinite with none near).
    pub min_obstacle_distance: f64,
    pub tries: i64,
}

/// Where the walk starts and what it must keep to.
pub struct Walk<'a> {
    pub start: Pose,
    /// Height of the eye above the floor.
    pub lift: f64,
    pub frames: usize,
    pub fps: f64,
    pub near: f64,
    pub water_level: Option<f64>,
    pub under_water: bool,
    pub field: &'a TerrainSdf,
    pub obstacles: &'a [Obstacle],
}

/// Why a try stopped.
enum Failure {
    Terrain,
    Obstacle,
    LeftGround,
    Steep,
}

/// Half-width of the band an obstacle can be in to matter: the farthest a walk can go, plus
/// the distance kept.
pub fn reach(p: &TrajectoryParams, frames: usize, fps: f64) -> f64 {
    p.speed * frames as f64 / fps + p.min_obstacle_distance + 1.0
}

pub fn find(p: &TrajectoryParams, walk: &Walk, seed: Seed) -> Result<Trajectory, String> {
    let (mut terrain, mut obstacle, mut left, mut steep) = (0, 0, 0, 0);
    let mut best = 0.0f64;
    let total = p.speed * 0.8 * (walk.frames - 1) as f64 / walk.fps;
    for attempt in 0..p.tries {
        match attempt_walk(p, walk, seed.child("try").index(attempt as u64), attempt) {
            Ok(mut t) => {
                t.tries = attempt + 1;
                return Ok(t);
            }
            Err((why, reached)) => {
                best = best.max(reached);
                match why {
                    Failure::Terrain => terrain += 1,
                    Failure::Obstacle => obstacle += 1,
                    Failure::LeftGround => left += 1,
                    Failure::Steep => steep += 1,
                }
            }
        }
    }
    Err(format!(
        "camera.trajectory: no path over {} frames after {} tries ({terrain} came within {} m of the terrain, \
         {obstacle} within {} m of an obstacle ({} near), {left} left the ground, {steep} climbed faster than {} m/s); \
         the best went {best:.1} m of about {total:.1} m",
        walk.frames,
        p.tries,
        p.clearance.max(walk.near),
        p.min_obstacle_distance,
        walk.obstacles.len(),
        p.speed,
    ))
}

/// A slow random signal in -1..=1: sinusoids of 0.05 to 0.3 Hz whose weights sum to one.
struct Wave {
    terms: Vec<(f64, f64, f64)>,
}

/// The fastest frequency of a [`Wave`], Hz: its rate of change never exceeds 2 pi times it.
const WAVE_TOP_HZ: f64 = 0.3;

impl Wave {
    fn new(rng: &mut strata_core::seed::Rng) -> Wave {
        let raw: Vec<(f64, f64, f64)> = (0..3)
            .map(|_| {
                let weight = 0.2 + rng.random::<f64>();
                let hz = 0.05 + (WAVE_TOP_HZ - 0.05) * rng.random::<f64>();
                (weight, hz, std::f64::consts::TAU * rng.random::<f64>())
            })
            .collect();
        let sum: f64 = raw.iter().map(|t| t.0).sum();
        Wave { terms: raw.into_iter().map(|(w, hz, phase)| (w / sum, hz, phase)).collect() }
    }

    fn at(&self, t: f64) -> f64 {
        self.terms.iter().map(|(w, hz, phase)| w * libm::sin(std::f64::consts::TAU * hz * t + phase)).sum()
    }
}

/// Whether an obstacle comes within `keep` (plus half a metre) of the straight path ahead, out
/// to `lookahead` metres; if so, the side to turn to (+1 left, -1 right), where it is clearer.
fn blocked(walk: &Walk, from: &Pose, lookahead: f64, keep: f64) -> Option<f64> {
    let clearance = |yaw_deg: f64, d: f64| {
        let heading = yaw_deg.to_radians();
        let q = from.position + DVec3::new(libm::cos(heading), libm::sin(heading), 0.0) * d;
        walk.obstacles.iter().map(|o| f64::from(o.distance(q.as_vec3()))).fold(f64::INFINITY, f64::min)
    };
    let steps = 6;
    let ahead = (1..=steps).map(|k| clearance(from.yaw_deg, lookahead * k as f64 / steps as f64));
    if ahead.fold(f64::INFINITY, f64::min) >= keep + 0.5 {
        return None;
    }
    let side = |turn: f64| {
        (1..=steps)
            .map(|k| clearance(from.yaw_deg + turn, lookahead * k as f64 / steps as f64))
            .fold(f64::INFINITY, f64::min)
    };
    Some(if side(45.0) >= side(-45.0) { 1.0 } else { -1.0 })
}

fn attempt_walk(p: &TrajectoryParams, walk: &Walk, seed: Seed, attempt: i64) -> Result<Trajectory, (Failure, f64)> {
    let mut rng = seed.rng();
    let (turn, sway, pace) = (Wave::new(&mut rng), Wave::new(&mut rng), Wave::new(&mut rng));
    // Later tries set off in other directions (the view turns toward them smoothly from the
    // start's heading): the first follows the placement's view.
    let spread = 180.0 * (attempt as f64 / p.tries.max(1) as f64).min(1.0);
    let bias = spread * (2.0 * rng.random::<f64>() - 1.0);
    let dt = 1.0 / walk.fps;
    let duration = (walk.frames - 1).max(1) as f64 * dt;
    // Heading rate: the wave at 80% of the bound, plus a steady turn toward the bias that
    // fits in the other 20%.
    let steady = (bias / duration).clamp(-0.15 * p.turn_rate_deg, 0.15 * p.turn_rate_deg);
    // The pitch sways by at most 3 degrees, slowly enough to use under 5% of the turn rate.
    let sway_deg = (0.05 * p.turn_rate_deg / (std::f64::consts::TAU * WAVE_TOP_HZ)).min(3.0);
    let sway0 = sway.at(0.0);
    let keep = p.clearance.max(walk.near);

    // Far enough ahead to turn away at the full rate (the turning radius), plus the distance kept.
    let full_turn = 0.95 * p.turn_rate_deg;
    let lookahead = 0.8 * p.speed / full_turn.max(1e-6).to_radians() + p.min_obstacle_distance;
    let mut avoiding: Option<f64> = None;
    let mut poses = vec![walk.start];
    let (mut length, mut top_speed, mut top_turn, mut closest) = (0.0f64, 0.0f64, 0.0f64, f64::INFINITY);
    let check = |pose: &Pose, closest: &mut f64| -> Result<(), Failure> {
        let eye = pose.position.as_vec3();
        if f64::from(walk.field.distance(eye)) < keep {
            return Err(Failure::Terrain);
        }
        for o in walk.obstacles {
            let d = f64::from(o.distance(eye));
            *closest = closest.min(d);
            if d < p.min_obstacle_distance {
                return Err(Failure::Obstacle);
            }
        }
        Ok(())
    };
    check(&walk.start, &mut closest).map_err(|f| (f, 0.0))?;
    for k in 1..walk.frames {
        let t = (k - 1) as f64 * dt;
        let last = *poses.last().expect("the start");
        let wander = 0.8 * p.turn_rate_deg * turn.at(t) + steady;
        // Keep turning the way it started until the way is clear (no dithering between sides).
        avoiding = blocked(walk, &last, lookahead, p.min_obstacle_distance).map(|clearer| avoiding.unwrap_or(clearer));
        let yaw = last.yaw_deg + avoiding.map_or(wander, |side| side * full_turn) * dt;
        let pitch = walk.start.pitch_deg + sway_deg * (sway.at(t + dt) - sway0);
        let ground_speed = p.speed * (0.6 + 0.2 * pace.at(t));
        let heading = yaw.to_radians();
        let step = DVec3::new(libm::cos(heading), libm::sin(heading), 0.0) * ground_speed * dt;
        let xy = last.position + step;
        // The floor straight below, looked for from a little above the last eye so that a
        // rising ground is found too.
        let from = Vec3::new(xy.x as f32, xy.y as f32, (last.position.z + walk.lift) as f32);
        let floor = match walk.field.floor_below(from) {
            Ok((floor, _)) => f64::from(floor.z),
            Err(_) => return Err((Failure::Terrain, length)),
        };
        if let Some(level) = walk.water_level
            && (floor < level) != walk.under_water
        {
            return Err((Failure::LeftGround, length));
        }
        let mut z = floor + walk.lift;
        if walk.under_water
            && let Some(level) = walk.water_level
        {
            z = z.min(level - crate::UNDER_WATER_MARGIN);
        }
        let pose = Pose { position: DVec3::new(xy.x, xy.y, z), pitch_deg: pitch, yaw_deg: yaw };
        let moved = (pose.position - last.position).length();
        if moved / dt > p.speed {
            return Err((Failure::Steep, length));
        }
        check(&pose, &mut closest).map_err(|f| (f, length))?;
        let (f0, _, _) = view_frame(last.pitch_deg, last.yaw_deg);
        let (f1, _, _) = view_frame(pose.pitch_deg, pose.yaw_deg);
        top_turn = top_turn.max(libm::acos(f0.dot(f1).clamp(-1.0, 1.0)).to_degrees() / dt);
        top_speed = top_speed.max(moved / dt);
        length += moved;
        poses.push(pose);
    }
    Ok(Trajectory { poses, length, top_speed, top_turn_rate_deg: top_turn, min_obstacle_distance: closest, tries: 0 })
}
