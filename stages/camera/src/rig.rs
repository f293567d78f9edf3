//! `[camera.rig]`: more views of the same moment beside the main camera, written as cameras
//! under `/World/Cameras` with a render product each (camera_0 the main one), which the render
//! and the ground truth already follow.
//!
//! - `ring`, after Infinigen's multi-view stereo setting: `count` cameras on an arc of
//!   `arc_deg` about the point the main camera looks at, the main one among them, each at the
//!   main camera's height above its own ground and looking at that point.
//! - `grid`: `rows` x `columns` cameras `spacing` apart in the main camera's image plane, all
//!   looking the main one's way (a light-field array), the main one in the middle.
//!
//! The rig moves with the main camera as one body: over a walk, each view keeps its offset
//! turned by the main camera's change of heading, and its own pitch and heading change as the
//! main one's do. Every view is checked at every frame as the walk is: over ground, clear of
//! the terrain and of the obstacles.

use glam::{DVec2, DVec3};
use serde::{Deserialize, Serialize};
use strata_core::preset::{Choice, Params, Visitor};
use strata_placement::Obstacle;
use strata_sdf::TerrainSdf;

use crate::{Pose, token, view_frame};

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, Choice)]
#[serde(rename_all = "snake_case")]
pub enum RigKind {
    /// The main camera alone (or with its stereo partner, `[camera] stereo`).
    #[default]
    Single,
    Ring,
    Grid,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields, default)]
#[params(rules = Self::rules)]
pub struct RigParams {
    /// more views: single, ring (multi-view stereo) or grid
    #[param(choice, default = RigKind::Single)]
    pub kind: RigKind,
    /// cameras on the ring, the main one included
    #[param(range = 2..=64, default = 5)]
    pub count: i64,
    /// the ring's arc about the looked-at point, degrees
    #[param(range = 1.0..=360.0, default = 60.0, unit = "deg")]
    pub arc_deg: f64,
    /// rows of the grid (odd: the main camera is the middle one)
    #[param(range = 1..=15, default = 3)]
    pub rows: i64,
    /// columns of the grid (odd)
    #[param(range = 1..=15, default = 3)]
    pub columns: i64,
    /// distance between grid neighbours, m
    #[param(range = 0.001..=100.0, default = 0.2, unit = "m")]
    pub spacing: f64,
}

impl RigParams {
    fn rules(&self, v: &mut dyn Visitor) {
        v.rule("rows", self.rows % 2 == 1 && self.columns % 2 == 1, "odd rows and columns");
    }
}

/// What the rig's views must keep to, as the main camera's walk does.
pub struct Ground<'a> {
    pub field: &'a TerrainSdf,
    pub obstacles: &'a [Obstacle],
    pub clearance: f64,
    pub min_obstacle_distance: f64,
    /// The main camera's height above its floor.
    pub lift: f64,
}

/// The rig's views besides the main camera, each a pose per frame of the main camera's
/// `poses`; `focus` is how far ahead the main camera's view axis meets the ground (0: sky).
pub fn views(rig: &RigParams, poses: &[Pose], focus: f64, ground: &Ground) -> Result<Vec<Vec<Pose>>, String> {
    let start = poses[0];
    let firsts = match rig.kind {
        RigKind::Single => return Ok(Vec::new()),
        RigKind::Ring => ring(rig, &start, focus, ground)?,
        RigKind::Grid => grid(rig, &start),
    };
    firsts
        .iter()
        .enumerate()
        .map(|(k, first)| {
            let offset = (first.position - start.position).truncate();
            poses
                .iter()
                .enumerate()
                .map(|(frame, main)| {
                    let turn = main.yaw_deg - start.yaw_deg;
                    let xy = main.position.truncate() + DVec2::from_angle(turn.to_radians()).rotate(offset);
                    let z = main.position.z + first.position.z - start.position.z;
                    let pose = Pose {
                        position: DVec3::new(xy.x, xy.y, z),
                        pitch_deg: first.pitch_deg + main.pitch_deg - start.pitch_deg,
                        yaw_deg: first.yaw_deg + turn,
                    };
                    check(&pose, ground).map(|()| pose).map_err(|why| {
                        format!(
                            "camera.rig: view {} of the {} {why} at frame {} ({:.1}, {:.1}, {:.1}); \
                             narrow the rig or move the camera",
                            k + 1,
                            token(&rig.kind),
                            frame + 1,
                            pose.position.x,
                            pose.position.y,
                            pose.position.z
                        )
                    })
                })
                .collect()
        })
        .collect()
}

/// The ring's other cameras at the first frame, alternately either side of the main one.
fn ring(rig: &RigParams, main: &Pose, focus: f64, ground: &Ground) -> Result<Vec<Pose>, String> {
    let (forward, _, _) = view_frame(main.pitch_deg, main.yaw_deg);
    // Looking at the sky, the ring turns about a point on the ground 20 m ahead.
    let centre = if focus > 0.0 {
        main.position + forward * focus
    } else {
        let ahead = main.position.truncate() + forward.truncate().normalize_or(DVec2::X) * 20.0;
        DVec3::new(ahead.x, ahead.y, f64::from(ground.field.height(ahead.x as f32, ahead.y as f32)))
    };
    let from_centre = (main.position - centre).truncate();
    let step = rig.arc_deg / (rig.count - 1) as f64;
    (1..rig.count)
        .map(|k| {
            let side = if k % 2 == 1 { 1.0 } else { -1.0 };
            let angle = side * step * ((k + 1) / 2) as f64;
            let xy = centre.truncate() + DVec2::from_angle(angle.to_radians()).rotate(from_centre);
            let floor = ground
                .field
                .floor_below(glam::Vec3::new(xy.x as f32, xy.y as f32, (main.position.z + 50.0) as f32))
                .map_err(|_| format!("camera.rig: ring view {k} stands in rock at ({:.1}, {:.1})", xy.x, xy.y))?;
            let eye = DVec3::new(xy.x, xy.y, f64::from(floor.0.z) + ground.lift);
            let d = centre - eye;
            Ok(Pose {
                position: eye,
                pitch_deg: libm::atan2(d.z, d.truncate().length()).to_degrees(),
                yaw_deg: libm::atan2(d.y, d.x).to_degrees(),
            })
        })
        .collect()
}

/// The grid's other cameras at the first frame, row by row, the main one's cell left out.
fn grid(rig: &RigParams, main: &Pose) -> Vec<Pose> {
    let (_, right, up) = view_frame(main.pitch_deg, main.yaw_deg);
    let (half_rows, half_columns) = (rig.rows / 2, rig.columns / 2);
    (-half_rows..=half_rows)
        .rev()
        .flat_map(|row| (-half_columns..=half_columns).map(move |column| (row, column)))
        .filter(|&cell| cell != (0, 0))
        .map(|(row, column)| Pose {
            position: main.position + (right * column as f64 + up * row as f64) * rig.spacing,
            ..*main
        })
        .collect()
}

fn check(pose: &Pose, ground: &Ground) -> Result<(), &'static str> {
    let eye = pose.position.as_vec3();
    if f64::from(ground.field.distance(eye)) < ground.clearance {
        return Err("comes within the terrain clearance");
    }
    let nearest = ground.obstacles.iter().map(|o| f64::from(o.distance(eye))).fold(f64::INFINITY, f64::min);
    if nearest < ground.min_obstacle_distance { Err("comes too near an obstacle") } else { Ok(()) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use strata_core::Seed;
    use strata_sdf::{GroundParams, TerrainShape};

    fn field() -> TerrainSdf {
        let ground =
            GroundParams { amplitude: 3.0, feature_size: 150.0, octaves: 3, lacunarity: 2.0, gain: 0.5, slope: 0.0 };
        TerrainSdf::for_scene(&TerrainShape::ground_only(ground), Seed(2))
    }

    fn main_pose(field: &TerrainSdf) -> Pose {
        Pose {
            position: DVec3::new(0.0, 0.0, f64::from(field.height(0.0, 0.0)) + 1.7),
            pitch_deg: -10.0,
            yaw_deg: 30.0,
        }
    }

    fn ground(field: &TerrainSdf) -> Ground<'_> {
        Ground { field, obstacles: &[], clearance: 0.5, min_obstacle_distance: 1.0, lift: 1.7 }
    }

    /// Every ring view stands on the arc about the looked-at point and looks at it; the views
    /// fan out either side of the main one up to half the arc.
    #[test]
    fn ring_views_look_at_the_centre_from_the_arc() {
        let field = field();
        let main = main_pose(&field);
        let rig = RigParams { kind: RigKind::Ring, count: 5, arc_deg: 80.0, ..RigParams::default() };
        let (forward, _, _) = view_frame(main.pitch_deg, main.yaw_deg);
        let centre = main.position + forward * 12.0;
        let views = views(&rig, &[main], 12.0, &ground(&field)).unwrap();
        assert_eq!(views.len(), 4);
        let radius = (main.position - centre).truncate().length();
        let bearing = |q: DVec3| {
            let d = (q - centre).truncate();
            libm::atan2(d.y, d.x).to_degrees()
        };
        let mut turns: Vec<f64> = Vec::new();
        for view in &views {
            let pose = view[0];
            assert!(((pose.position - centre).truncate().length() - radius).abs() < 1e-6, "{pose:?} off the arc");
            let (f, _, _) = view_frame(pose.pitch_deg, pose.yaw_deg);
            let miss = (centre - pose.position).cross(f).length();
            assert!(miss < 1e-6, "{pose:?} looks {miss} m past the centre");
            let lift = pose.position.z - f64::from(field.height(pose.position.x as f32, pose.position.y as f32));
            assert!((lift - 1.7).abs() < 1e-2, "{lift} m over its ground");
            turns.push(crate::trajectory::angle_between(bearing(main.position), bearing(pose.position)));
        }
        for (got, want) in turns.iter().zip([20.0, -20.0, 40.0, -40.0]) {
            assert!((got - want).abs() < 1e-6, "{turns:?}");
        }
    }

    /// The grid: spacing apart in the image plane, every view parallel to the main one, and
    /// the rig turning with the main camera's heading as one body.
    #[test]
    fn grid_views_are_parallel_and_move_with_the_main_camera() {
        let field = field();
        let main = main_pose(&field);
        let rig = RigParams { kind: RigKind::Grid, rows: 3, columns: 5, spacing: 0.25, ..RigParams::default() };
        let turned = Pose { position: main.position + DVec3::new(1.0, 0.5, 0.0), yaw_deg: main.yaw_deg + 30.0, ..main };
        let views = views(&rig, &[main, turned], 0.0, &ground(&field)).unwrap();
        assert_eq!(views.len(), 14);
        let (forward, _, _) = view_frame(main.pitch_deg, main.yaw_deg);
        for view in &views {
            let offset = view[0].position - main.position;
            assert!(offset.dot(forward).abs() < 1e-9, "in the image plane: {offset}");
            let steps = offset.length() / 0.25;
            assert!(steps > 0.99, "{steps}");
            assert_eq!((view[0].pitch_deg, view[0].yaw_deg), (main.pitch_deg, main.yaw_deg));
            // A frame later: the same offset turned by the heading's change, seen the same way.
            let later = view[1].position - turned.position;
            assert!((later.length() - offset.length()).abs() < 1e-9);
            assert!((view[1].yaw_deg - turned.yaw_deg).abs() < 1e-9);
        }
    }

    #[test]
    fn a_view_in_an_obstacle_fails_in_one_line() {
        let field = field();
        let main = main_pose(&field);
        let rig = RigParams { kind: RigKind::Grid, rows: 1, columns: 3, spacing: 2.0, ..RigParams::default() };
        let (_, right, _) = view_frame(main.pitch_deg, main.yaw_deg);
        let at = (main.position + right * 2.0).truncate().as_vec2();
        let z = field.height(at.x, at.y);
        let tree = Obstacle { entry: "tree".into(), id: 0, centre: at, radius: 0.4, bottom: z, top: z + 6.0 };
        let mut g = ground(&field);
        let trees = [tree];
        g.obstacles = &trees;
        let err = views(&rig, &[main], 0.0, &g).unwrap_err();
        assert!(err.starts_with("camera.rig: view 2 of the grid comes too near an obstacle at frame 1"), "{err}");
        assert!(!err.contains('\n'));
    }
}
