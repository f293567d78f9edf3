//! `random_walk`: a smooth random walk from the static placement, kept at its height
//! above the ground, clear of the terrain and of every obstacle, with bounded speed and turn
//! rate.
//!
//! The heading turns at a rate that is a smooth random signal (a few slow sinusoids whose
//! weights sum to one, so it never leaves its bound), the pitch sways a little about the
//! preset's, and the speed varies between 40% and 80% of the bound in the plane, which leaves
//! the rest for climbing with the ground. A walk steers around what is ahead: when an obstacle
//! lies within a turning circle of its path, it turns at the full rate toward the clearer side
//! until the way is open.

use glam::DVec3;
use rand::RngExt;
use strata_core::Seed;

use super::{Attempt, Failure, Pose, TrajectoryParams, WAVE_TOP_HZ, Walk, Wave, check};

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

pub(super) fn attempt(p: &TrajectoryParams, walk: &Walk, seed: Seed, attempt: i64) -> Attempt {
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
    // Far enough ahead to turn away at the full rate (the turning radius), plus the distance kept.
    let full_turn = 0.95 * p.turn_rate_deg;
    let lookahead = 0.8 * p.speed / full_turn.max(1e-6).to_radians() + p.min_obstacle_distance;
    let mut avoiding: Option<f64> = None;
    let mut poses = vec![walk.start];
    let (mut length, mut closest) = (0.0f64, f64::INFINITY);
    check(p, walk, &walk.start, &mut closest).map_err(|f| (f, 0.0))?;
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
        let xy = (last.position + step).truncate();
        let eye = walk.eye_over(xy, last.position.z).map_err(|f| (f, length))?;
        let pose = Pose { position: eye, pitch_deg: pitch, yaw_deg: yaw };
        let moved = (pose.position - last.position).length();
        if moved / dt > p.speed {
            return Err((Failure::Steep, length));
        }
        // Checked as it goes, so that a try stops where it fails (the steering needs that).
        check(p, walk, &pose, &mut closest).map_err(|f| (f, length))?;
        length += moved;
        poses.push(pose);
    }
    Ok((poses, None))
}
