//! `rrt`: a collision-free path through the obstacles to a goal, found by a rapidly-exploring
//! random tree in the plane (LaValle's RRT, with a goal bias), shortened by cutting corners
//! where the straight way is free, smoothed by a spline and walked at a steady pace. The goal
//! is the view search's best other proposal (the next ones on later tries), or a point ahead.

use glam::DVec2;
use rand::RngExt;
use strata_core::Seed;

use super::path::{Gaze, Track, along_track, frames};
use super::{Attempt, Failure, TrajectoryParams, Walk, heading};

/// How far the tree grows toward a sample at each node, m.
const GROW: f64 = 1.5;
/// Spacing of the checks along an edge, m.
const CHECK_STEP: f64 = 0.5;
/// Nodes grown before a try gives up.
const NODES: usize = 1500;
/// Share of the samples drawn at the goal itself.
const GOAL_BIAS: f64 = 0.15;
/// Room the tree may wander beyond the box around start and goal, m.
const MARGIN: f64 = 15.0;

pub(super) fn attempt(p: &TrajectoryParams, walk: &Walk, seed: Seed, attempt: i64) -> Attempt {
    let mut rng = seed.rng();
    let start = walk.start.position.truncate();
    let pace = 0.7 * p.speed;
    let (goal, final_yaw) = match walk.proposals.get(attempt as usize % walk.proposals.len().max(1)) {
        Some(proposal) => (proposal.position.truncate(), Some(proposal.yaw_deg)),
        None => (start + heading(walk.start.yaw_deg) * pace * walk.duration(), None),
    };
    let keys = grow(p, walk, &mut rng, start, goal).ok_or((Failure::NoPath, 0.0))?;
    let keys = shorten(p, walk, keys);
    let track = Track::through(&keys.iter().map(|k| k.0).collect::<Vec<_>>());
    let pace = pace.min(track.length() / walk.duration());
    let gaze = Gaze::Ahead { turn_to: final_yaw.map(|yaw| (yaw, 0.3)) };
    Ok((frames(p, walk, along_track(walk, &track, pace), gaze)?, None))
}

/// The eye at `xy` (found from near `near_z`) if it may stand there: over ground on its side
/// of the water, clear of the terrain and the obstacles (with a little room, since the spline
/// rounds the corners).
fn free(p: &TrajectoryParams, walk: &Walk, xy: DVec2, near_z: f64) -> Option<f64> {
    let eye = walk.eye_over(xy, near_z).ok()?;
    let clear = f64::from(walk.field.distance(eye.as_vec3())) >= p.clearance.max(walk.near)
        && walk.nearest_obstacle(eye) >= p.min_obstacle_distance + 0.25;
    clear.then_some(eye.z)
}

/// The eye's height at `b` if the straight way from `a` (eye at `a_z`) is free at every check.
fn free_way(p: &TrajectoryParams, walk: &Walk, (a, a_z): (DVec2, f64), b: DVec2) -> Option<f64> {
    let n = ((a.distance(b) / CHECK_STEP).ceil() as usize).max(1);
    (1..=n).try_fold(a_z, |z, k| free(p, walk, a.lerp(b, k as f64 / n as f64), z))
}

/// The tree's path from `start` to `goal` as node positions with the eye's height at each, or
/// `None` within the node budget.
fn grow(
    p: &TrajectoryParams,
    walk: &Walk,
    rng: &mut strata_core::seed::Rng,
    start: DVec2,
    goal: DVec2,
) -> Option<Vec<(DVec2, f64)>> {
    let lo = start.min(goal) - DVec2::splat(MARGIN);
    let hi = start.max(goal) + DVec2::splat(MARGIN);
    // Each node: where it stands, the eye's height there, its parent.
    let mut nodes: Vec<(DVec2, f64, usize)> = vec![(start, walk.start.position.z, 0)];
    for _ in 0..NODES {
        let sample = if rng.random::<f64>() < GOAL_BIAS {
            goal
        } else {
            lo + (hi - lo) * DVec2::new(rng.random::<f64>(), rng.random::<f64>())
        };
        // The nearest node, the first of equals (a fixed scan order keeps it deterministic).
        let (near, _) = nodes.iter().enumerate().fold((0, f64::INFINITY), |best, (k, (q, _, _))| {
            let d = q.distance_squared(sample);
            if d < best.1 { (k, d) } else { best }
        });
        let (from, from_z, _) = nodes[near];
        let to = if from.distance(sample) <= GROW { sample } else { from + (sample - from).normalize() * GROW };
        let Some(to_z) = free_way(p, walk, (from, from_z), to) else {
            continue;
        };
        nodes.push((to, to_z, near));
        if to.distance(goal) <= GROW
            && let Some(goal_z) = free_way(p, walk, (to, to_z), goal)
        {
            let mut path = vec![(goal, goal_z)];
            let mut k = nodes.len() - 1;
            loop {
                path.push((nodes[k].0, nodes[k].1));
                if k == 0 {
                    break;
                }
                k = nodes[k].2;
            }
            path.reverse();
            return Some(path);
        }
    }
    None
}

/// The path with corners cut: from each kept node, straight on to the farthest later node
/// whose way is free.
fn shorten(p: &TrajectoryParams, walk: &Walk, path: Vec<(DVec2, f64)>) -> Vec<(DVec2, f64)> {
    let mut kept = vec![path[0]];
    let mut at = 0;
    while at + 1 < path.len() {
        let next =
            (at + 1..path.len()).rev().find(|&j| free_way(p, walk, path[at], path[j].0).is_some()).unwrap_or(at + 1);
        kept.push(path[next]);
        at = next;
    }
    kept
}
