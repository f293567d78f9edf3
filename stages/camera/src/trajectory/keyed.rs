//! The keyframed policies: each draws a path (keyframes through a spline, or a curve) and a
//! gaze, and the eye walks the path at a steady pace. `pan` stands still, `follow` moves with
//! its subject.

use glam::{DVec2, DVec3};
use rand::RngExt;
use strata_core::Seed;
use strata_core::seed::Rng;

use super::path::{Gaze, Step, Track, along_track, frames};
use super::{Attempt, Failure, Policy, TrajectoryParams, WAVE_TOP_HZ, Walk, Wave, heading, normal, signed};

/// The share of the top speed a keyframed path is walked at: the rest is for climbing.
const PACE: f64 = 0.7;

pub(super) fn attempt(p: &TrajectoryParams, walk: &Walk, seed: Seed, attempt: i64) -> Attempt {
    let mut rng = seed.rng();
    // Later tries set off in other directions.
    let spread = 90.0 * (attempt as f64 / p.tries.max(1) as f64).min(1.0) * signed(&mut rng);
    let start = walk.start.position.truncate();
    let pace = PACE * p.speed;
    let poses = match p.policy {
        Policy::ForwardWalk => {
            let track = forward_keys(p, walk, &mut rng, walk.start.yaw_deg + spread);
            frames(p, walk, along_track(walk, &track, pace), Gaze::Ahead { turn_to: None })?
        }
        Policy::Brownian => {
            let mut keys = vec![start];
            let mut total = 0.0;
            while total < pace * walk.duration() + p.step {
                let last = *keys.last().expect("the start");
                let next = last + DVec2::new(normal(&mut rng), normal(&mut rng)) * p.step;
                total += next.distance(last);
                keys.push(next);
            }
            // The view drifts by at most `step_turn_deg`, slowly enough for the turn rate.
            let wave = Wave::new(&mut rng);
            let amplitude = p.step_turn_deg.min(0.9 * p.turn_rate_deg / (std::f64::consts::TAU * WAVE_TOP_HZ));
            let drift = move |t: f64| amplitude * (wave.at(t) - wave.at(0.0));
            frames(p, walk, along_track(walk, &Track::through(&keys), pace), Gaze::Drift(&drift))?
        }
        Policy::Pan => {
            // The sweep eases in and out: its top rate, pi/2 of the mean, stays in the bound.
            let duration = walk.duration();
            let most = 0.95 * p.turn_rate_deg * 2.0 * duration / std::f64::consts::PI;
            let sweep = p.pan_deg.min(most) * if rng.random::<bool>() { 1.0 } else { -1.0 };
            let ease = move |t: f64| sweep * 0.5 * (1.0 - libm::cos(std::f64::consts::PI * t / duration));
            let still = Track::from_points(vec![start]);
            frames(p, walk, along_track(walk, &still, 0.0), Gaze::Drift(&ease))?
        }
        Policy::Follow => return follow(p, walk, &mut rng, spread),
        Policy::GoTo => {
            let Some(goal) = walk.proposals.get(attempt as usize % walk.proposals.len().max(1)) else {
                return Err((Failure::NoPath, 0.0));
            };
            let end = goal.position.truncate();
            // A gentle bend through a point beside the halfway mark.
            let bend = (end - start).perp() * 0.1 * signed(&mut rng);
            let track = Track::through(&[start, start.lerp(end, 0.5) + bend, end]);
            let pace = pace.min(track.length() / walk.duration());
            frames(p, walk, along_track(walk, &track, pace), Gaze::Ahead { turn_to: Some((goal.yaw_deg, 0.3)) })?
        }
        Policy::Bezier => {
            let reach = pace * walk.duration();
            let h0 = walk.start.yaw_deg + spread;
            let end = start + heading(h0 + 45.0 * signed(&mut rng)) * reach;
            let c1 = start + heading(h0 + 30.0 * signed(&mut rng)) * reach / 3.0;
            let chord = end - start;
            let h_end = libm::atan2(chord.y, chord.x).to_degrees() + 30.0 * signed(&mut rng);
            let c2 = end - heading(h_end) * reach / 3.0;
            let n = ((reach * 8.0).ceil() as usize).max(8);
            let points = (0..=n).map(|k| cubic_bezier([start, c1, c2, end], k as f64 / n as f64)).collect();
            let track = Track::from_points(points);
            let pace = (track.length() / walk.duration()).min(0.8 * p.speed);
            frames(p, walk, along_track(walk, &track, pace), Gaze::Ahead { turn_to: None })?
        }
        Policy::RandomWalk | Policy::Rrt => unreachable!("not a keyframed policy"),
    };
    Ok((poses, None))
}

/// Keyframes stepping forward from the start, the heading jittered at each, far enough for
/// the frames.
fn forward_keys(p: &TrajectoryParams, walk: &Walk, rng: &mut Rng, mut h: f64) -> Track {
    let mut keys = vec![walk.start.position.truncate()];
    let mut total = 0.0;
    while total < PACE * p.speed * walk.duration() + p.step {
        let step = p.step * (0.5 + rng.random::<f64>());
        keys.push(*keys.last().expect("the start") + heading(h) * step);
        total += step;
        h += p.step_turn_deg * signed(rng);
    }
    Track::through(&keys)
}

/// The point at `t` of a cubic Bezier curve with control points `c`.
fn cubic_bezier(c: [DVec2; 4], t: f64) -> DVec2 {
    let u = 1.0 - t;
    c[0] * (u * u * u) + c[1] * (3.0 * u * u * t) + c[2] * (3.0 * u * t * t) + c[3] * (t * t * t)
}

/// Height of the subject's middle that the view aims at, m above its ground.
const SUBJECT_MIDDLE: f64 = 0.5;
/// The steepest ground the subject walks, as a gradient (about 27 degrees).
const SUBJECT_SLOPE: f32 = 0.5;

/// `follow`: a subject walks in a straight line from a point ahead in view, at
/// `subject_speed`, across or away from the camera; the camera keeps its offset to it,
/// circling slowly about it (after Infinigen's follow policy), its view on the subject.
fn follow(p: &TrajectoryParams, walk: &Walk, rng: &mut Rng, spread: f64) -> Attempt {
    let start = walk.start.position;
    let toward = heading(walk.start.yaw_deg + 15.0 * signed(rng));
    let s0 = start.truncate() + toward * p.follow_distance;
    let course = heading(walk.start.yaw_deg + spread + 100.0 * signed(rng));
    let dt = 1.0 / walk.fps;
    let subject: Vec<DVec2> = (0..walk.frames).map(|k| s0 + course * p.subject_speed * k as f64 * dt).collect();
    let ground = |xy: DVec2| -> Result<DVec3, Failure> {
        let (x, y) = (xy.x as f32, xy.y as f32);
        let z = f64::from(walk.field.height(x, y));
        let point = DVec3::new(xy.x, xy.y, z);
        let dry = walk.water_level.is_none_or(|level| z > level + 0.05) && !walk.under_water;
        let clear = walk.nearest_obstacle(point + DVec3::Z * SUBJECT_MIDDLE) > 1.0;
        if dry && clear && walk.field.slope_at(x, y) <= SUBJECT_SLOPE { Ok(point) } else { Err(Failure::Subject) }
    };
    let on_ground: Vec<DVec3> = subject.iter().map(|&xy| ground(xy)).collect::<Result<_, _>>().map_err(|f| (f, 0.0))?;
    let aims: Vec<DVec3> = on_ground.iter().map(|q| *q + DVec3::Z * SUBJECT_MIDDLE).collect();
    // The orbit's rate stays well inside the turn rate: the view turns with it.
    let orbit = (8.0f64).min(0.5 * p.turn_rate_deg).to_radians() * signed(rng);
    let offset = start.truncate() - s0;
    let step = |k: usize, last: &super::Pose| -> Result<Step, Failure> {
        let xy = subject[k] + DVec2::from_angle(orbit * k as f64 * dt).rotate(offset);
        let position = walk.eye_over(xy, last.position.z)?;
        let d = position.truncate() - last.position.truncate();
        Ok(Step { position, along_deg: libm::atan2(d.y, d.x).to_degrees(), done: k as f64 / walk.frames as f64 })
    };
    let poses = frames(p, walk, step, Gaze::At(&aims))?;
    Ok((poses, Some(on_ground)))
}
