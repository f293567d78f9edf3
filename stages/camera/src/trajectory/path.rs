//! Paths in the plane that the keyframed policies walk at a steady pace: a polyline sampled
//! densely (from keyframes by a centripetal Catmull-Rom spline, or from any curve), measured
//! by arc length, and the poses of an eye walking it over the ground.

use glam::{DVec2, DVec3};

use super::{Failure, Pose, TrajectoryParams, Walk};

/// Samples per metre of a spline: far finer than a frame's step at walking pace.
const SAMPLES_PER_METRE: f64 = 4.0;

/// A polyline with its cumulative arc length.
pub(super) struct Track {
    points: Vec<DVec2>,
    along: Vec<f64>,
}

impl Track {
    pub(super) fn from_points(points: Vec<DVec2>) -> Track {
        let mut along = Vec::with_capacity(points.len());
        let mut total = 0.0;
        for (k, q) in points.iter().enumerate() {
            if k > 0 {
                total += q.distance(points[k - 1]);
            }
            along.push(total);
        }
        Track { points, along }
    }

    /// A centripetal Catmull-Rom spline through `keys` (at least one), which passes through every
    /// key without the loops and cusps of the uniform one.
    pub(super) fn through(keys: &[DVec2]) -> Track {
        if keys.len() < 2 {
            return Track::from_points(keys.to_vec());
        }
        let mut points = vec![keys[0]];
        for k in 0..keys.len() - 1 {
            let p1 = keys[k];
            let p2 = keys[k + 1];
            // The ends are extended by reflection, so the spline leaves and arrives straight.
            let p0 = if k == 0 { 2.0 * p1 - p2 } else { keys[k - 1] };
            let p3 = if k + 2 < keys.len() { keys[k + 2] } else { 2.0 * p2 - p1 };
            let n = ((p1.distance(p2) * SAMPLES_PER_METRE).ceil() as usize).max(1);
            points.extend((1..=n).map(|s| catmull_rom(p0, p1, p2, p3, s as f64 / n as f64)));
        }
        Track::from_points(points)
    }

    pub(super) fn length(&self) -> f64 {
        *self.along.last().unwrap_or(&0.0)
    }

    /// The point `s` metres along (clamped to the ends) and the heading there, degrees.
    pub(super) fn at(&self, s: f64) -> (DVec2, f64) {
        if self.points.len() < 2 {
            return (self.points[0], 0.0);
        }
        let s = s.clamp(0.0, self.length());
        let k = self.along.partition_point(|&a| a <= s).clamp(1, self.points.len() - 1);
        let (a, b) = (self.points[k - 1], self.points[k]);
        let span = self.along[k] - self.along[k - 1];
        let t = if span > 0.0 { (s - self.along[k - 1]) / span } else { 0.0 };
        let d = b - a;
        (a.lerp(b, t), libm::atan2(d.y, d.x).to_degrees())
    }
}

/// The centripetal (alpha = 1/2) Catmull-Rom point between `p1` and `p2` at `t` in 0..=1, by
/// the Barry-Goldman pyramid.
fn catmull_rom(p0: DVec2, p1: DVec2, p2: DVec2, p3: DVec2, t: f64) -> DVec2 {
    let knot = |a: DVec2, b: DVec2| libm::sqrt(a.distance(b)).max(1e-6);
    let t1 = knot(p0, p1);
    let t2 = t1 + knot(p1, p2);
    let t3 = t2 + knot(p2, p3);
    let u = t1 + (t2 - t1) * t;
    let mix = |a: DVec2, b: DVec2, ta: f64, tb: f64| (a * (tb - u) + b * (u - ta)) / (tb - ta);
    let a1 = mix(p0, p1, 0.0, t1);
    let a2 = mix(p1, p2, t1, t2);
    let a3 = mix(p2, p3, t2, t3);
    let b1 = mix(a1, a2, 0.0, t2);
    let b2 = mix(a2, a3, t1, t3);
    mix(b1, b2, t1, t2)
}

/// Where the view points while the eye moves.
pub(super) enum Gaze<'a> {
    /// Along the motion, turning toward `turn_to.0` (degrees) over the last `turn_to.1` share
    /// of the way when given.
    Ahead { turn_to: Option<(f64, f64)> },
    /// The start's heading plus an offset in degrees at each time, s.
    Drift(&'a dyn Fn(f64) -> f64),
    /// At a point at each frame.
    At(&'a [DVec3]),
}

/// The signed difference `to - from` in degrees, in -180..180.
pub(crate) fn angle_between(from: f64, to: f64) -> f64 {
    (to - from + 540.0).rem_euclid(360.0) - 180.0
}

/// Where the eye is at a frame: its position, the heading of its motion (degrees) and the
/// share of its way done.
pub(super) struct Step {
    pub position: DVec3,
    pub along_deg: f64,
    pub done: f64,
}

/// The eye walking `track` at `pace` m/s over the ground at the walk's lift (standing at its
/// start when `pace` is 0).
pub(super) fn along_track<'a>(
    walk: &'a Walk,
    track: &'a Track,
    pace: f64,
) -> impl Fn(usize, &Pose) -> Result<Step, Failure> + 'a {
    let walked = (pace * walk.duration()).min(track.length()).max(1e-9);
    move |k, last| {
        let s = pace * k as f64 / walk.fps;
        let (xy, along_deg) = track.at(s);
        let position = if pace > 0.0 { walk.eye_over(xy, last.position.z)? } else { last.position };
        Ok(Step { position, along_deg, done: (s / walked).min(1.0) })
    }
}

/// A pose per frame: the eye where `step` puts it, its view by `gaze`, turned at most at the
/// turn rate.
pub(super) fn frames(
    p: &TrajectoryParams,
    walk: &Walk,
    step: impl Fn(usize, &Pose) -> Result<Step, Failure>,
    gaze: Gaze,
) -> Result<Vec<Pose>, (Failure, f64)> {
    let dt = 1.0 / walk.fps;
    let most = 0.98 * p.turn_rate_deg * dt;
    let mut poses = vec![walk.start];
    let mut length = 0.0;
    for k in 1..walk.frames {
        let last = poses[k - 1];
        let Step { position, along_deg, done } = step(k, &last).map_err(|f| (f, length))?;
        let (want_yaw, want_pitch) = match &gaze {
            Gaze::Ahead { turn_to } => {
                let yaw = match turn_to {
                    Some((yaw, share)) => {
                        let w = ((done - (1.0 - share)) / share.max(1e-9)).clamp(0.0, 1.0);
                        along_deg + w * angle_between(along_deg, *yaw)
                    }
                    None => along_deg,
                };
                (yaw, walk.start.pitch_deg)
            }
            Gaze::Drift(offset) => (walk.start.yaw_deg + offset(k as f64 * dt), walk.start.pitch_deg),
            Gaze::At(targets) => {
                let d = targets[k] - position;
                (libm::atan2(d.y, d.x).to_degrees(), libm::atan2(d.z, d.truncate().length()).to_degrees())
            }
        };
        // Turned toward the wanted view by at most the turn rate's share of this frame.
        let (turn, tilt) = (angle_between(last.yaw_deg, want_yaw), want_pitch - last.pitch_deg);
        let shrink = (most / turn.hypot(tilt).max(1e-12)).min(1.0);
        let (yaw, pitch) = (last.yaw_deg + shrink * turn, last.pitch_deg + shrink * tilt);
        length += (position - last.position).length();
        poses.push(Pose { position, pitch_deg: pitch, yaw_deg: yaw });
    }
    Ok(poses)
}
