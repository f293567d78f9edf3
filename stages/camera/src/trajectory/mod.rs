//! A camera that moves over a frame range, by one of Infinigen's trajectory policies
//! (`camera.trajectory.policy`). Every policy starts at the static placement, keeps its eye at
//! the placement's height above the ground, clear of the terrain and of every obstacle the
//! scatter stage will place, on its side of the water, within the speed and turn-rate bounds.
//! Tries are independent draws; the first whose every frame holds is kept, and when none does
//! the error is one line with statistics of what was tried.
//!
//! - `random_walk` (the default): a smooth random walk that steers around what is ahead.
//! - `forward_walk`: keyframes stepping forward with the heading jittered at each, the view
//!   along the motion.
//! - `brownian`: keyframes at random offsets around the last, the view drifting slowly.
//! - `pan`: the eye stays put and the view turns.
//! - `follow`: a subject walks across the view and the camera keeps it in frame, circling it
//!   slowly; the subject's track is written beside the camera for the creatures stage to put
//!   a walker on.
//! - `go_to`: walks toward the best of the view search's other proposals and turns to its view.
//! - `rrt`: a collision-free path to that proposal through the obstacles, found by a
//!   rapidly-exploring random tree and shortened.
//! - `bezier`: a cubic Bezier curve ahead through random control points.

mod keyed;
mod path;
#[cfg(test)]
pub(crate) use path::angle_between;
mod random_walk;
mod rrt;

use glam::{DVec2, DVec3};
use rand::RngExt;
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::{Choice, Params};
use strata_placement::Obstacle;
use strata_sdf::TerrainSdf;

use crate::{token, view_frame};

/// How the camera moves, by Infinigen's names.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, Choice)]
#[serde(rename_all = "snake_case")]
pub enum Policy {
    #[default]
    RandomWalk,
    ForwardWalk,
    Brownian,
    Pan,
    Follow,
    GoTo,
    Rrt,
    Bezier,
}

pub const POLICIES: [Policy; 8] = [
    Policy::RandomWalk,
    Policy::ForwardWalk,
    Policy::Brownian,
    Policy::Pan,
    Policy::Follow,
    Policy::GoTo,
    Policy::Rrt,
    Policy::Bezier,
];

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields, default)]
pub struct TrajectoryParams {
    /// how the camera moves over a frame range (Infinigen's policies)
    #[param(choice, default = Policy::RandomWalk)]
    pub policy: Policy,
    /// top speed of the moving camera, m/s
    #[param(range = 0.0..=100.0, default = 2.0, unit = "m/s")]
    pub speed: f64,
    /// top turn rate of the view, degrees/s
    #[param(range = 0.0..=360.0, default = 30.0, unit = "deg")]
    pub turn_rate_deg: f64,
    /// least distance from the eye to the terrain, m
    ///
    /// Least distance from the eye to the terrain, m (never less than the near distance).
    #[param(range = 0.0..=100.0, default = 0.5, unit = "m")]
    pub clearance: f64,
    /// least distance to a tree or rock, m
    ///
    /// Least distance from the eye to an obstacle's bounding cylinder, m.
    #[param(range = 0.0..=1000.0, default = 1.0, unit = "m")]
    pub min_obstacle_distance: f64,
    /// paths tried before giving up
    #[param(range = 0..=10_000, default = 32)]
    pub tries: i64,
    /// mean distance between keyframes (forward_walk, brownian), m
    #[param(range = 0.1..=1000.0, default = 4.0, unit = "m")]
    pub step: f64,
    /// heading change per keyframe (forward_walk), +-degrees
    ///
    /// Heading change drawn at each keyframe (`forward_walk`), up to +- degrees.
    #[param(range = 0.0..=180.0, default = 30.0, unit = "deg")]
    pub step_turn_deg: f64,
    /// how far the view turns (pan), degrees
    #[param(range = 0.0..=360.0, default = 45.0, unit = "deg")]
    pub pan_deg: f64,
    /// distance kept to the subject (follow), m
    #[param(range = 0.5..=1000.0, default = 6.0, unit = "m")]
    pub follow_distance: f64,
    /// the subject's walking speed (follow), m/s
    #[param(range = 0.0..=20.0, default = 1.2, unit = "m/s")]
    pub subject_speed: f64,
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
    /// What `follow` keeps in view: a point on the ground at every frame.
    pub subject: Option<Vec<DVec3>>,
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
    /// The view search's other proposals, best first (`go_to`, `rrt`).
    pub proposals: &'a [Pose],
}

impl Walk<'_> {
    fn duration(&self) -> f64 {
        (self.frames - 1).max(1) as f64 / self.fps
    }

    /// The eye over the ground at `xy`, looked for from a little above `last_z` so that
    /// rising ground is found too; `None` where there is no floor or it is on the wrong side of
    /// the water.
    fn eye_over(&self, xy: DVec2, last_z: f64) -> Result<DVec3, Failure> {
        let from = glam::Vec3::new(xy.x as f32, xy.y as f32, (last_z + self.lift) as f32);
        let floor = match self.field.floor_below(from) {
            Ok((floor, _)) => f64::from(floor.z),
            Err(_) => return Err(Failure::Terrain),
        };
        if let Some(level) = self.water_level
            && (floor < level) != self.under_water
        {
            return Err(Failure::LeftGround);
        }
        let mut z = floor + self.lift;
        if self.under_water
            && let Some(level) = self.water_level
        {
            z = z.min(level - crate::UNDER_WATER_MARGIN);
        }
        Ok(DVec3::new(xy.x, xy.y, z))
    }

    /// The nearest obstacle's distance from `eye`.
    fn nearest_obstacle(&self, eye: DVec3) -> f64 {
        let eye = eye.as_vec3();
        self.obstacles.iter().map(|o| f64::from(o.distance(eye))).fold(f64::INFINITY, f64::min)
    }
}

/// Why a try stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Failure {
    Terrain,
    Obstacle,
    LeftGround,
    Steep,
    /// `rrt` found no collision-free path to its goal.
    NoPath,
    /// `follow`'s subject would walk into rock, water, a steep slope or an obstacle.
    Subject,
}

const FAILURES: [(Failure, &str); 6] = [
    (Failure::Terrain, "came too near the terrain"),
    (Failure::Obstacle, "came too near an obstacle"),
    (Failure::LeftGround, "left the ground for the water or the water for the ground"),
    (Failure::Steep, "climbed faster than the top speed"),
    (Failure::NoPath, "found no collision-free path"),
    (Failure::Subject, "had no open ground for the subject"),
];

/// A try's poses (and subject), or why it stopped with how far it got, m.
type Attempt = Result<(Vec<Pose>, Option<Vec<DVec3>>), (Failure, f64)>;

/// Half-width of the band an obstacle can be in to matter: the farthest a walk can go, plus
/// the distance kept (a followed subject and an RRT's detours reach a little further).
pub fn reach(p: &TrajectoryParams, frames: usize, fps: f64) -> f64 {
    let travel = p.speed.max(p.subject_speed) * frames as f64 / fps;
    travel + p.min_obstacle_distance + p.follow_distance + 1.0
}

pub fn find(p: &TrajectoryParams, walk: &Walk, seed: Seed) -> Result<Trajectory, String> {
    let mut counts = [0usize; FAILURES.len()];
    let mut best = 0.0f64;
    for attempt in 0..p.tries {
        let seed = seed.child("try").index(attempt as u64);
        let tried = match p.policy {
            Policy::RandomWalk => random_walk::attempt(p, walk, seed, attempt),
            Policy::Rrt => rrt::attempt(p, walk, seed, attempt),
            Policy::ForwardWalk | Policy::Brownian | Policy::Pan | Policy::Follow | Policy::GoTo | Policy::Bezier => {
                keyed::attempt(p, walk, seed, attempt)
            }
        };
        match tried.and_then(|(poses, subject)| measure(p, walk, poses, subject)) {
            Ok(mut t) => {
                t.tries = attempt + 1;
                return Ok(t);
            }
            Err((why, reached)) => {
                best = best.max(reached);
                counts[FAILURES.iter().position(|(f, _)| *f == why).expect("every failure is listed")] += 1;
            }
        }
    }
    let reasons: Vec<String> =
        FAILURES.iter().zip(counts).filter(|(_, n)| *n > 0).map(|((_, why), n)| format!("{n} {why}")).collect();
    Err(format!(
        "camera.trajectory: no {} path over {} frames after {} tries ({}; the terrain kept at {} m, obstacles at {} m, \
         {} near, top speed {} m/s); the best went {best:.1} m",
        token(&p.policy),
        walk.frames,
        p.tries,
        if reasons.is_empty() { "none tried".to_owned() } else { reasons.join(", ") },
        p.clearance.max(walk.near),
        p.min_obstacle_distance,
        walk.obstacles.len(),
        p.speed,
    ))
}

/// Checks one pose against the terrain and the obstacles, and keeps the closest obstacle.
fn check(p: &TrajectoryParams, walk: &Walk, pose: &Pose, closest: &mut f64) -> Result<(), Failure> {
    if f64::from(walk.field.distance(pose.position.as_vec3())) < p.clearance.max(walk.near) {
        return Err(Failure::Terrain);
    }
    let nearest = walk.nearest_obstacle(pose.position);
    *closest = closest.min(nearest);
    if nearest < p.min_obstacle_distance { Err(Failure::Obstacle) } else { Ok(()) }
}

/// Every frame checked (the same rules for every policy) and the trajectory's figures.
fn measure(
    p: &TrajectoryParams,
    walk: &Walk,
    poses: Vec<Pose>,
    subject: Option<Vec<DVec3>>,
) -> Result<Trajectory, (Failure, f64)> {
    let dt = 1.0 / walk.fps;
    let (mut length, mut top_speed, mut top_turn, mut closest) = (0.0f64, 0.0f64, 0.0f64, f64::INFINITY);
    check(p, walk, &poses[0], &mut closest).map_err(|f| (f, 0.0))?;
    for pair in poses.windows(2) {
        let (last, pose) = (&pair[0], &pair[1]);
        let moved = (pose.position - last.position).length();
        // A hair over the bound is rounding in the policies' own pacing.
        if moved / dt > p.speed * (1.0 + 1e-9) {
            return Err((Failure::Steep, length));
        }
        check(p, walk, pose, &mut closest).map_err(|f| (f, length))?;
        let (f0, _, _) = view_frame(last.pitch_deg, last.yaw_deg);
        let (f1, _, _) = view_frame(pose.pitch_deg, pose.yaw_deg);
        top_turn = top_turn.max(libm::acos(f0.dot(f1).clamp(-1.0, 1.0)).to_degrees() / dt);
        top_speed = top_speed.max(moved / dt);
        length += moved;
    }
    Ok(Trajectory {
        poses,
        subject,
        length,
        top_speed,
        top_turn_rate_deg: top_turn,
        min_obstacle_distance: closest,
        tries: 0,
    })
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

/// A draw in `-1..1`.
fn signed(rng: &mut strata_core::seed::Rng) -> f64 {
    2.0 * rng.random::<f64>() - 1.0
}

/// A standard normal draw (Box-Muller, through libm so that every machine draws the same).
fn normal(rng: &mut strata_core::seed::Rng) -> f64 {
    let u = rng.random::<f64>().max(1e-12);
    libm::sqrt(-2.0 * libm::log(u)) * libm::cos(std::f64::consts::TAU * rng.random::<f64>())
}

/// The unit vector of a heading in degrees from +x.
fn heading(yaw_deg: f64) -> DVec2 {
    let r = yaw_deg.to_radians();
    DVec2::new(libm::cos(r), libm::sin(r))
}

#[cfg(test)]
mod tests;
