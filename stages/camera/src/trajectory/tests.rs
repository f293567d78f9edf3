use super::*;
use strata_sdf::{GroundParams, TerrainShape};

fn field() -> TerrainSdf {
    let ground =
        GroundParams { amplitude: 4.0, feature_size: 150.0, octaves: 3, lacunarity: 2.0, gain: 0.5, slope: 0.0 };
    TerrainSdf::for_scene(&TerrainShape::ground_only(ground), Seed(1))
}

fn tree(field: &TerrainSdf, x: f32, y: f32) -> Obstacle {
    let z = field.height(x, y);
    Obstacle { entry: "tree".into(), id: 0, centre: glam::Vec2::new(x, y), radius: 0.6, bottom: z, top: z + 8.0 }
}

fn standing(field: &TerrainSdf, x: f64, y: f64, yaw_deg: f64) -> Pose {
    let z = f64::from(field.height(x as f32, y as f32)) + 1.7;
    Pose { position: DVec3::new(x, y, z), pitch_deg: -8.0, yaw_deg }
}

/// Three seconds at 24 fps from the origin, a few trees about, two proposals ahead.
fn trajectory(policy: Policy, obstacles: &[Obstacle], field: &TerrainSdf) -> Result<Trajectory, String> {
    let p = TrajectoryParams { policy, ..TrajectoryParams::default() };
    let proposals = [standing(field, 30.0, 12.0, 20.0), standing(field, -10.0, 25.0, 120.0)];
    let walk = Walk {
        start: standing(field, 0.0, 0.0, 0.0),
        lift: 1.7,
        frames: 72,
        fps: 24.0,
        near: 0.1,
        water_level: None,
        under_water: false,
        field,
        obstacles,
        proposals: &proposals,
    };
    find(&p, &walk, Seed(5))
}

fn grove(field: &TerrainSdf) -> Vec<Obstacle> {
    [(6.0, 1.5), (9.0, -3.0), (12.0, 4.0), (4.0, -6.0), (15.0, 0.5)].iter().map(|&(x, y)| tree(field, x, y)).collect()
}

/// Every policy: deterministic, within its bounds at every frame, and a path of its own.
#[test]
fn every_policy_gives_a_distinct_valid_path() {
    let field = field();
    let obstacles = grove(&field);
    let p = TrajectoryParams::default();
    let mut paths: Vec<(Policy, Trajectory)> = Vec::new();
    for policy in POLICIES {
        let t = trajectory(policy, &obstacles, &field).unwrap_or_else(|e| panic!("{policy:?}: {e}"));
        assert_eq!(t, trajectory(policy, &obstacles, &field).unwrap(), "{policy:?} is deterministic");
        assert_eq!(t.poses.len(), 72);
        assert_eq!(t.poses[0], standing(&field, 0.0, 0.0, 0.0), "{policy:?} starts at the placement");
        assert!(t.top_speed <= p.speed * (1.0 + 1e-9), "{policy:?}: {} m/s", t.top_speed);
        assert!(t.top_turn_rate_deg <= p.turn_rate_deg, "{policy:?}: {} deg/s", t.top_turn_rate_deg);
        assert!(t.min_obstacle_distance >= p.min_obstacle_distance, "{policy:?}: {}", t.min_obstacle_distance);
        for pose in &t.poses {
            let ground = f64::from(field.distance(pose.position.as_vec3()));
            assert!(ground >= p.clearance, "{policy:?}: {ground} m over the terrain at {pose:?}");
        }
        for (other, u) in &paths {
            let apart = t.poses.iter().zip(&u.poses).map(|(a, b)| a.position.distance(b.position)).fold(0.0, f64::max);
            let turned = t.poses.iter().zip(&u.poses).map(|(a, b)| (a.yaw_deg - b.yaw_deg).abs()).fold(0.0, f64::max);
            assert!(apart > 0.5 || turned > 5.0, "{policy:?} and {other:?} walk the same path");
        }
        paths.push((policy, t));
    }
}

#[test]
fn pan_keeps_the_eye_and_turns_the_view() {
    let field = field();
    let t = trajectory(Policy::Pan, &[], &field).unwrap();
    let eye = t.poses[0].position;
    assert!(t.poses.iter().all(|pose| pose.position == eye), "the eye moved");
    let turned = (t.poses.last().unwrap().yaw_deg - t.poses[0].yaw_deg).abs();
    assert!(turned > 30.0, "the view turned {turned} degrees");
    assert_eq!(t.length, 0.0);
}

/// The subject stays in the middle of the frame while both move.
#[test]
fn follow_keeps_its_subject_in_view() {
    let field = field();
    let t = trajectory(Policy::Follow, &[], &field).unwrap();
    let subject = t.subject.as_ref().expect("a subject");
    assert_eq!(subject.len(), t.poses.len());
    assert!(subject[0].distance(*subject.last().unwrap()) > 2.0, "the subject walks");
    for (pose, q) in t.poses.iter().zip(subject) {
        let (forward, _, _) = crate::view_frame(pose.pitch_deg, pose.yaw_deg);
        let off = libm::acos(forward.dot((*q - pose.position).normalize()).clamp(-1.0, 1.0)).to_degrees();
        assert!(off < 20.0, "the subject is {off} degrees off the view axis");
        assert!((f64::from(field.height(q.x as f32, q.y as f32)) - q.z).abs() < 1e-3, "on the ground");
    }
}

/// Fenced in by trees, no path exists: one line saying which policy failed and why.
#[test]
fn an_impossible_path_fails_with_one_line() {
    let field = field();
    let fence: Vec<Obstacle> = (0..24)
        .map(|k| {
            let a = std::f32::consts::TAU * k as f32 / 24.0;
            tree(&field, 3.0 * libm::cosf(a), 3.0 * libm::sinf(a))
        })
        .collect();
    for (policy, why) in [(Policy::Rrt, "no collision-free path"), (Policy::ForwardWalk, "too near an obstacle")] {
        let err = trajectory(policy, &fence, &field).unwrap_err();
        assert!(!err.contains('\n'), "{err}");
        assert!(err.contains(&format!("no {} path", token(&policy))) && err.contains(why), "{err}");
    }
}
