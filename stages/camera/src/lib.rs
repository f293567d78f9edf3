//! The camera stage: stands the camera at a height above the ground, found by evaluating and
//! sphere-tracing the terrain field directly (no mesh needed), and writes the camera with the
//! render settings (resolution) into `layers/camera.usda`. Over several frames the camera
//! walks (`trajectory`): its transform is time-sampled, one sample per frame.

pub mod exposure;
pub mod rig;
pub mod trajectory;
pub mod view;

pub use exposure::{ExposureMode, ExposureParams, Look};
use glam::{DVec3, Vec3};
pub use rig::{RigKind, RigParams};
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::{Params, Visitor};
use strata_pipeline::{Stage, StageContext, StageError, StageReport, contract};
use strata_placement::ScatterParams;
use strata_sdf::{TerrainSdf, TerrainShape};
use strata_usd::{CameraSpec, Xform};
pub use trajectory::{POLICIES, Policy, Pose, Trajectory, TrajectoryParams};
pub use view::{Candidate, ViewParams};

pub use strata_pipeline::paths::{CAMERA_PATH, RIG_PATH, STEREO_PATH, SUBJECT_PATH};

/// The serde token of a unit enum variant (the preset's and the schema's spelling).
pub(crate) fn token<T: Serialize>(value: &T) -> String {
    serde_json::to_value(value).ok().and_then(|v| v.as_str().map(str::to_owned)).unwrap_or_default()
}

fn default_stereo_baseline() -> f64 {
    0.075
}

fn is_default_stereo_baseline(b: &f64) -> bool {
    *b == default_stereo_baseline()
}

fn default_view_candidates() -> i64 {
    8
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(rules = Self::rules, no_default)]
pub struct CameraParams {
    /// camera height above the ground, m
    #[param(range = 0.1..=1000.0, unit = "m")]
    pub height_above_ground: f64,
    /// degrees above the horizon (negative looks down)
    #[param(range = -89.0..=89.0, unit = "deg")]
    pub pitch_deg: f64,
    /// heading, degrees counter-clockwise from +x
    #[param(range = -360.0..=360.0, unit = "deg")]
    pub yaw_deg: f64,
    /// random heading change per seed, up to +-degrees
    ///
    /// Per-seed random change of heading, up to this many degrees either way.
    #[param(range = 0.0..=180.0, unit = "deg")]
    pub yaw_jitter_deg: f64,
    /// headings tried; the most open view is kept
    ///
    /// Headings tried (drawn within the jitter); the one with the most open view is kept.
    #[serde(default = "default_view_candidates")]
    #[param(range = 1..=64)]
    pub view_candidates: i64,
    /// horizontal field of view, degrees
    #[param(range = 1.0..=170.0, unit = "deg")]
    pub horizontal_fov_deg: f64,
    /// sensor (horizontal aperture) width, mm
    #[param(range = 1.0..=100.0, unit = "mm")]
    pub sensor_width_mm: f64,
    /// image width, pixels
    #[param(range = 16..=16384, unit = "px")]
    pub width: i64,
    /// image height, pixels
    #[param(range = 16..=16384, unit = "px")]
    pub height: i64,
    /// near clipping distance, m
    #[param(range = 0.001..=100.0, unit = "m")]
    pub near: f64,
    /// far clipping distance, m
    #[param(range = 1.0..=1_000_000.0, unit = "m")]
    pub far: f64,
    /// stand below the water surface, above the floor
    ///
    /// Stand below the water surface, between it and the floor (under-water scenes).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    #[param]
    pub under_water: bool,
    /// keep the heading that sees the most water
    ///
    /// Keep the heading that sees the most water (a river, a lake) rather than the most open.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    #[param]
    pub aim_at_water: bool,
    /// also a stereo partner camera (camera_1), rendered too
    ///
    /// Also a stereo partner camera (camera_1), rendered and ground-truthed beside the main one.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    #[param]
    pub stereo: bool,
    /// stereo baseline, m along the camera's right
    #[serde(default = "default_stereo_baseline", skip_serializing_if = "is_default_stereo_baseline")]
    #[param(range = 0.001..=100.0)]
    pub stereo_baseline: f64,
    /// How the camera walks over a frame range (unused for a still image).
    #[serde(default)]
    #[param(section)]
    pub trajectory: TrajectoryParams,
    /// How bright the frame is: written on the render settings for the render to follow.
    #[serde(default)]
    #[param(section)]
    pub exposure: ExposureParams,
    /// How views are proposed and scored.
    #[serde(default)]
    #[param(section)]
    pub view: ViewParams,
    /// More views of the same moment (multi-view stereo ring, grid).
    #[serde(default)]
    #[param(section)]
    pub rig: RigParams,
}

/// The camera stays this far below the water surface and above the floor, m.
pub const UNDER_WATER_MARGIN: f64 = 0.5;

impl CameraParams {
    fn rules(&self, v: &mut dyn Visitor) {
        v.rule("far", self.near < self.far, "near < far");
        v.rule(
            "stereo",
            !self.stereo || self.rig.kind == RigKind::Single,
            "rig.kind = \"single\" (a stereo pair is a rig of its own)",
        );
    }
}

pub struct CameraStage {
    pub params: CameraParams,
    pub terrain: TerrainShape,
    /// What the scatter stage will place: a walking camera keeps clear of its obstacles.
    pub scatter: ScatterParams,
}

#[derive(Serialize)]
pub struct CameraInputs {
    params: CameraParams,
    terrain: TerrainShape,
    frames: (i64, i64),
    /// What the scatter stage will place: the view search scores its obstacles in view, and
    /// a walk avoids them.
    scatter: ScatterParams,
}

impl Stage for CameraStage {
    type Inputs = CameraInputs;

    fn name(&self) -> &'static str {
        "camera"
    }

    fn version(&self) -> u32 {
        5
    }

    fn gather(&self, ctx: &StageContext) -> Result<CameraInputs, StageError> {
        let frames = ctx.frames();
        Ok(CameraInputs {
            params: self.params.clone(),
            terrain: self.terrain.clone(),
            frames,
            scatter: self.scatter.clone(),
        })
    }

    fn run(&self, inputs: CameraInputs, ctx: &mut StageContext) -> Result<StageReport, StageError> {
        let p = &inputs.params;
        let field = TerrainSdf::for_scene(&inputs.terrain, ctx.scene_seed());
        let (placement, candidates, winner) =
            choose(p, &field, &inputs.scatter, ctx.scene_seed(), ctx.seed()).map_err(|e| ctx.error(e))?;
        let Placement { position, yaw_deg: yaw, lift, openness: view_openness, focus_distance: focus, .. } = placement;
        // The walk is found before anything is written: a failure leaves no layer.
        let (first, last) = inputs.frames;
        let walked = if first < last {
            let t =
                walk(p, &field, &inputs.scatter, inputs.frames, ctx.fps(), ctx.scene_seed(), ctx.seed(), &placement);
            Some(t.map_err(|e| ctx.error(e))?)
        } else {
            None
        };
        let still = [Pose { position, pitch_deg: p.pitch_deg, yaw_deg: yaw }];
        let main_poses = walked.as_ref().map_or(&still[..], |t| &t.poses);
        let views = rig_views(p, &field, &inputs.scatter, ctx.scene_seed(), main_poses, focus, lift)
            .map_err(|e| ctx.error(e))?;
        let spec = CameraSpec {
            focal_length_mm: p.sensor_width_mm / (2.0 * libm::tan(0.5 * p.horizontal_fov_deg.to_radians())),
            horizontal_aperture_mm: p.sensor_width_mm,
            vertical_aperture_mm: p.sensor_width_mm * p.height as f64 / p.width as f64,
            near: p.near,
            far: p.far,
            focus_distance: focus,
        };
        let w = ctx.layer_writer()?;
        let usd = |e| ctx.error(e);
        w.define("/World", "Xform", None).map_err(usd)?;
        w.define("/World/Cameras", "Scope", None).map_err(usd)?;
        w.define(CAMERA_PATH, "Camera", None).map_err(usd)?;
        w.camera(CAMERA_PATH, &spec).map_err(usd)?;
        let time = |k: usize| (inputs.frames.0 + k as i64) as f64;
        match &walked {
            None => w.xform(CAMERA_PATH, &pose_xform(&Pose { position, pitch_deg: p.pitch_deg, yaw_deg: yaw })),
            Some(t) => {
                let samples: Vec<(f64, Xform)> =
                    t.poses.iter().enumerate().map(|(k, pose)| (time(k), pose_xform(pose))).collect();
                w.xform_samples(CAMERA_PATH, &samples)
            }
        }
        .map_err(usd)?;
        if let Some(subject) = walked.as_ref().and_then(|t| t.subject.as_ref()) {
            let at = |q: &DVec3| Xform { translate: *q, rotate_xyz_deg: Vec3::ZERO, scale: None };
            let samples: Vec<(f64, Xform)> = subject.iter().enumerate().map(|(k, q)| (time(k), at(q))).collect();
            w.define(SUBJECT_PATH, "Xform", None).map_err(usd)?;
            w.xform_samples(SUBJECT_PATH, &samples).map_err(usd)?;
        }
        let settings = &contract().render_settings;
        w.define("/Render", "Scope", None).map_err(usd)?;
        w.render_settings(settings, CAMERA_PATH, p.width as u32, p.height as u32).map_err(usd)?;
        p.exposure.author(&w, settings).map_err(usd)?;
        if p.stereo {
            write_stereo_partner(&w, settings, &spec, p.stereo_baseline).map_err(usd)?;
        }
        if !views.is_empty() {
            write_rig(&w, settings, &spec, &views, inputs.frames).map_err(usd)?;
        }
        w.save().map_err(usd)?;
        let report = StageReport::default();
        let report = match &walked {
            None => report,
            Some(t) => report
                .with("path_length_m", t.length)
                .with("top_speed_m_s", t.top_speed)
                .with("top_turn_rate_deg_s", t.top_turn_rate_deg)
                // Infinite (no obstacle near) is not JSON: left out.
                .with("min_obstacle_distance_m", t.min_obstacle_distance.is_finite().then_some(t.min_obstacle_distance))
                .with("trajectory_tries", t.tries),
        };
        Ok(report
            .with("position", vec![position.x, position.y, position.z])
            .with("height_above_ground", lift)
            .with("yaw_deg", yaw)
            .with("view_openness", view_openness)
            .with("view_winner", winner)
            .with("view_candidates", serde_json::to_value(&candidates).unwrap_or_default())
            .with("focus_distance", focus)
            .with("resolution", vec![p.width, p.height])
            .with("rig_views", views.len()))
    }
}

/// The rig's views beside the main camera's `poses` (none for a single camera), checked
/// against the obstacles the scatter stage will place near them.
#[allow(clippy::too_many_arguments)]
fn rig_views(
    p: &CameraParams,
    field: &TerrainSdf,
    scatter: &ScatterParams,
    scene_seed: Seed,
    poses: &[Pose],
    focus: f64,
    lift: f64,
) -> Result<Vec<Vec<Pose>>, String> {
    if p.rig.kind == RigKind::Single {
        return Ok(Vec::new());
    }
    let span = poses.iter().map(|q| q.position.distance(poses[0].position)).fold(0.0, f64::max);
    let reach = (2.0 * focus.max(20.0) + span + p.rig.spacing * p.rig.rows.max(p.rig.columns) as f64) as f32;
    let seed = strata_placement::scatter_seed(scene_seed);
    let obstacles = strata_placement::obstacles(scatter, field, seed, poses[0].position.as_vec3(), reach);
    let ground = rig::Ground {
        field,
        obstacles: &obstacles,
        clearance: p.trajectory.clearance.max(p.near),
        min_obstacle_distance: p.trajectory.min_obstacle_distance,
        lift,
    };
    rig::views(&p.rig, poses, focus, &ground)
}

/// The rig's views as cameras `View_<k>` beside the main one (a pose each, or a sample per
/// frame), and a render product per camera (camera_0 the main one).
fn write_rig(
    w: &strata_usd::LayerWriter,
    settings: &str,
    spec: &CameraSpec,
    views: &[Vec<Pose>],
    (first, _): (i64, i64),
) -> Result<(), strata_usd::UsdError> {
    let paths: Vec<String> = (1..=views.len()).map(|k| format!("{RIG_PATH}_{k}")).collect();
    for (path, poses) in paths.iter().zip(views) {
        w.define(path, "Camera", None)?;
        w.camera(path, spec)?;
        match poses.as_slice() {
            [still] => w.xform(path, &pose_xform(still))?,
            walk => {
                let samples: Vec<(f64, Xform)> =
                    walk.iter().enumerate().map(|(k, pose)| ((first + k as i64) as f64, pose_xform(pose))).collect();
                w.xform_samples(path, &samples)?
            }
        }
    }
    let names: Vec<(String, String)> =
        (0..=views.len()).map(|k| (format!("/Render/camera_{k}"), format!("camera_{k}"))).collect();
    let products: Vec<(&str, &str, &str)> = names
        .iter()
        .enumerate()
        .map(|(k, (product, name))| {
            (product.as_str(), if k == 0 { CAMERA_PATH } else { paths[k - 1].as_str() }, name.as_str())
        })
        .collect();
    w.render_products(settings, &products)
}

/// The partner camera under the main one, `baseline` along its +X (right), same lens, and a
/// render product per camera (camera_0 the main one, camera_1 the partner).
fn write_stereo_partner(
    w: &strata_usd::LayerWriter,
    settings: &str,
    spec: &CameraSpec,
    baseline: f64,
) -> Result<(), strata_usd::UsdError> {
    w.define(STEREO_PATH, "Camera", None)?;
    w.camera(STEREO_PATH, spec)?;
    w.xform(STEREO_PATH, &Xform { translate: DVec3::X * baseline, rotate_xyz_deg: Vec3::ZERO, scale: None })?;
    let products = [("/Render/camera_0", CAMERA_PATH, "camera_0"), ("/Render/camera_1", STEREO_PATH, "camera_1")];
    w.render_products(settings, &products)
}

/// The camera's transform for a pose. USD cameras look down -Z with +Y up: tilt +Z up to the
/// horizon, then turn to the heading.
fn pose_xform(pose: &Pose) -> Xform {
    let rotate = Vec3::new((90.0 + pose.pitch_deg) as f32, 0.0, (pose.yaw_deg - 90.0) as f32);
    Xform { translate: pose.position, rotate_xyz_deg: rotate, scale: None }
}

/// The walk over the frames `first..=last` from the static placement `start`, clear of the
/// obstacles the scatter stage will place (computed here from its placement code, seeded as
/// that stage is: no mesh is needed). `seed` is the camera stage's.
#[allow(clippy::too_many_arguments)]
pub fn walk(
    p: &CameraParams,
    field: &TerrainSdf,
    scatter: &ScatterParams,
    (first, last): (i64, i64),
    fps: f64,
    scene_seed: Seed,
    seed: Seed,
    start: &Placement,
) -> Result<Trajectory, String> {
    let frames = (last - first + 1) as usize;
    let t = &p.trajectory;
    let reach = trajectory::reach(t, frames, fps);
    let position = start.position;
    // Those a walk can come near, and some way beyond for the report's closest distance.
    const REPORTED: f64 = 30.0;
    let obstacles = strata_placement::obstacles(
        scatter,
        field,
        strata_placement::scatter_seed(scene_seed),
        position.as_vec3(),
        (reach + REPORTED) as f32,
    );
    let walk = trajectory::Walk {
        start: Pose { position, pitch_deg: p.pitch_deg, yaw_deg: start.yaw_deg },
        proposals: &start.proposals,
        lift: start.lift,
        frames,
        fps,
        near: p.near,
        water_level: field.water_level().map(f64::from),
        under_water: p.under_water,
        field,
        obstacles: &obstacles,
    };
    trajectory::find(t, &walk, seed.child("trajectory"))
}

/// Where the camera stands and looks, a pure function of the preset, the terrain and the
/// stage seed (so benchmarks can stand where the stage does).
#[derive(Clone, Debug, PartialEq)]
pub struct Placement {
    pub position: DVec3,
    pub yaw_deg: f64,
    /// Height above the floor (less than asked under a low ceiling).
    pub lift: f64,
    pub openness: f32,
    /// Distance to the ground along the view axis, 0 when it meets the sky.
    pub focus_distance: f64,
    /// The search's best view from each other position, best first: where `go_to` and `rrt`
    /// head.
    pub proposals: Vec<Pose>,
}

pub fn place(
    p: &CameraParams,
    field: &TerrainSdf,
    scatter: &ScatterParams,
    scene_seed: Seed,
    seed: Seed,
) -> Result<Placement, String> {
    choose(p, field, scatter, scene_seed, seed).map(|(placement, _, _)| placement)
}

/// The placement with every candidate view the search scored, and the winner's index. The
/// scatter stage's obstacles near the anchor (from its placement code, seeded as that stage
/// is) are the content views are scored on and the obstacles positions keep clear of.
pub fn choose(
    p: &CameraParams,
    field: &TerrainSdf,
    scatter: &ScatterParams,
    scene_seed: Seed,
    seed: Seed,
) -> Result<(Placement, Vec<view::Candidate>, usize), String> {
    let reach = (p.view.position_radius + p.view.content_distance) as f32;
    let anchor = field.camera_anchor();
    let scatter_seed = strata_placement::scatter_seed(scene_seed);
    let obstacles = strata_placement::obstacles(scatter, field, scatter_seed, anchor, reach);
    let (candidates, best) = view::search(p, field, &obstacles, seed)?;
    let winner = &candidates[best];
    let position = DVec3::from_array(winner.position);
    let yaw_deg = winner.yaw_deg;
    let focus_distance = field
        .trace(position.as_vec3(), view_frame(p.pitch_deg, yaw_deg).0.as_vec3(), p.far as f32)
        .map_err(|u| format!("camera is {} m under the ground", u.depth))?
        .map_or(0.0, f64::from);
    let proposals = proposals(&candidates, best, p.pitch_deg);
    let placement =
        Placement { position, yaw_deg, lift: winner.lift, openness: winner.openness, focus_distance, proposals };
    Ok((placement, candidates, best))
}

/// The best allowed view from each position but the winner's, best first (ties by order).
fn proposals(candidates: &[view::Candidate], winner: usize, pitch_deg: f64) -> Vec<Pose> {
    let mut best: Vec<&view::Candidate> = Vec::new();
    for c in candidates.iter().filter(|c| c.rejected.is_none() && c.position != candidates[winner].position) {
        match best.iter_mut().find(|b| b.position == c.position) {
            Some(b) if c.score > b.score => *b = c,
            Some(_) => {}
            None => best.push(c),
        }
    }
    best.sort_by(|a, b| b.score.total_cmp(&a.score));
    best.iter().map(|c| Pose { position: DVec3::from_array(c.position), pitch_deg, yaw_deg: c.yaw_deg }).collect()
}

/// The camera's unit forward, right and up for a pitch above the horizon and a heading from
/// +x, degrees (no roll: right stays level).
pub fn view_frame(pitch_deg: f64, yaw_deg: f64) -> (DVec3, DVec3, DVec3) {
    let (pitch, heading) = (pitch_deg.to_radians(), yaw_deg.to_radians());
    let forward =
        DVec3::new(libm::cos(pitch) * libm::cos(heading), libm::cos(pitch) * libm::sin(heading), libm::sin(pitch));
    let right = DVec3::new(libm::sin(heading), -libm::cos(heading), 0.0);
    (forward, right, right.cross(forward))
}

#[cfg(test)]
fn openness(field: &TerrainSdf, position: DVec3, yaw_deg: f64, p: &CameraParams) -> f32 {
    view::see(field, &[], (position, 1.7), yaw_deg, p, None).openness
}

#[cfg(test)]
mod tests {
    use super::*;
    use strata_sdf::GroundParams;

    fn params() -> CameraParams {
        CameraParams {
            height_above_ground: 1.7,
            pitch_deg: -5.0,
            yaw_deg: 0.0,
            yaw_jitter_deg: 180.0,
            view_candidates: 8,
            horizontal_fov_deg: 60.0,
            sensor_width_mm: 36.0,
            width: 320,
            height: 180,
            near: 0.1,
            far: 5000.0,
            under_water: false,
            aim_at_water: false,
            stereo: false,
            stereo_baseline: 0.075,
            trajectory: TrajectoryParams::default(),
            exposure: ExposureParams::default(),
            view: ViewParams::default(),
            rig: RigParams::default(),
        }
    }

    #[test]
    fn uphill_is_less_open_than_downhill() {
        // Ground rising steeply along +x: facing +x looks into the slope.
        let ground =
            GroundParams { amplitude: 1.0, feature_size: 200.0, octaves: 2, lacunarity: 2.0, gain: 0.5, slope: 0.3 };
        let shape = TerrainShape::ground_only(ground);
        let field = TerrainSdf::for_scene(&shape, Seed(1));
        let eye = DVec3::new(0.0, 0.0, f64::from(field.height(0.0, 0.0)) + 1.7);
        let uphill = openness(&field, eye, 0.0, &params());
        let downhill = openness(&field, eye, 180.0, &params());
        assert!(uphill < downhill, "uphill {uphill} vs downhill {downhill}");
    }

    fn gentle_field() -> TerrainSdf {
        let ground =
            GroundParams { amplitude: 6.0, feature_size: 150.0, octaves: 3, lacunarity: 2.0, gain: 0.5, slope: 0.0 };
        TerrainSdf::for_scene(&TerrainShape::ground_only(ground), Seed(1))
    }

    fn tree_at(field: &TerrainSdf, x: f32, y: f32) -> strata_placement::Obstacle {
        let z = field.height(x, y);
        strata_placement::Obstacle {
            entry: "tree".into(),
            id: 0,
            centre: glam::Vec2::new(x, y),
            radius: 1.5,
            bottom: z,
            top: z + 8.0,
        }
    }

    /// A tree ahead of a heading counts as content; behind it, nothing.
    #[test]
    fn content_is_what_stands_in_the_frame() {
        let field = gentle_field();
        let eye = DVec3::new(0.0, 0.0, f64::from(field.height(0.0, 0.0)) + 1.7);
        let trees = [tree_at(&field, 15.0, 0.0)];
        let ahead = view::see(&field, &trees, (eye, 1.7), 0.0, &params(), None);
        let behind = view::see(&field, &trees, (eye, 1.7), 180.0, &params(), None);
        assert!(ahead.content > 0.01, "ahead: {}", ahead.content);
        assert_eq!(behind.content, 0.0);
    }

    /// The search: deterministic, the winner clear of obstacles and within the sky share, the
    /// winner the best of those allowed, and a view toward trees preferred over bare ground.
    #[test]
    fn the_search_keeps_its_rules_and_prefers_content() {
        let field = gentle_field();
        let p = params();
        let trees: Vec<_> = (0..6).map(|k| tree_at(&field, 20.0 + 4.0 * k as f32, -10.0 + 4.0 * k as f32)).collect();
        let (candidates, winner) = view::search(&p, &field, &trees, Seed(7)).unwrap();
        assert_eq!(view::search(&p, &field, &trees, Seed(7)).unwrap(), (candidates.clone(), winner), "deterministic");
        assert_eq!(
            candidates.len() as i64,
            p.view.positions * p.view_candidates,
            "every position stands on this ground"
        );
        let best = &candidates[winner];
        assert!(best.rejected.is_none() && f64::from(best.sky) <= p.view.max_sky, "{best:?}");
        let eye = DVec3::from_array(best.position).as_vec3();
        assert!(trees.iter().all(|t| f64::from(t.distance(eye)) >= p.view.min_obstacle_distance), "{best:?}");
        assert!(candidates.iter().filter(|c| c.rejected.is_none()).all(|c| c.score <= best.score), "the best wins");
        assert!(best.content > 0.0, "the trees are in the winning view: {best:?}");
        let (bare, _) = view::search(&p, &field, &[], Seed(7)).unwrap();
        assert!(bare.iter().all(|c| c.content == 0.0));
    }

    /// Sky beyond the limit costs score: looking up, a tight limit moves the choice to the
    /// view with less sky.
    #[test]
    fn sky_beyond_the_limit_costs_score() {
        let field = gentle_field();
        let mut p = params();
        p.pitch_deg = 25.0;
        p.view.max_sky = 1.0;
        let (free, free_winner) = view::search(&p, &field, &[], Seed(3)).unwrap();
        p.view.max_sky = 0.0;
        let (tight, tight_winner) = view::search(&p, &field, &[], Seed(3)).unwrap();
        assert!(
            tight[tight_winner].sky <= free[free_winner].sky,
            "{:?} against {:?}",
            tight[tight_winner],
            free[free_winner]
        );
        for (a, b) in free.iter().zip(&tight) {
            let cost = p.view.sky_penalty * f64::from(a.sky);
            assert!((a.score - b.score - cost).abs() < 1e-6, "{a:?} {b:?}");
        }
    }
}
