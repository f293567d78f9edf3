//! Choosing the view, after Infinigen's camera search (`core/placement/camera.py`): positions
//! proposed around the anchor and headings at each, every proposal scored on a grid of rays
//! traced through its frame against the terrain field and on the scatter stage's obstacles in
//! it; the best that keeps its distance from obstacles and shows no more sky than allowed
//! wins. Every candidate, its figures and the winner go to the manifest.

use glam::{DVec3, Vec3};
use rand::RngExt;
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::Params;
use strata_placement::Obstacle;
use strata_sdf::{Element, TerrainSdf};

use crate::{CameraParams, UNDER_WATER_MARGIN, view_frame};

/// `[camera.view]`: how views are proposed and scored.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields, default)]
pub struct ViewParams {
    /// camera positions proposed (the anchor first)
    ///
    /// Positions proposed: the anchor and the rest within `position_radius` of it.
    #[param(range = 1..=64, default = 6)]
    pub positions: i64,
    /// how far from the anchor positions are proposed, m
    #[param(range = 0.0..=10_000.0, default = 25.0, unit = "m")]
    pub position_radius: f64,
    /// share of the frame the sky may take
    ///
    /// Share of the frame the sky may take (Infinigen keeps it at most half); each point of
    /// share beyond it costs `sky_penalty` points of score.
    #[param(range = 0.0..=1.0, default = 0.5)]
    pub max_sky: f64,
    /// score lost per share of sky beyond max_sky
    #[param(range = 0.0..=1000.0, default = 100.0)]
    pub sky_penalty: f64,
    /// the view axis runs this far before the ground, m
    ///
    /// The view axis must run at least this far before it meets the ground, m, and at most
    /// `max_wall` of the frame may be ground nearer than `wall_distance` that rises into the
    /// view (above the horizon, or below it at less than half the way to a level floor): no
    /// view into a wall or a slope.
    #[param(range = 0.0..=1000.0, default = 6.0, unit = "m")]
    pub min_focus_distance: f64,
    /// ground nearer than this rising into the view is a wall, m
    #[param(range = 0.0..=10_000.0, default = 20.0, unit = "m")]
    pub wall_distance: f64,
    /// share of the frame a wall may take
    #[param(range = 0.0..=1.0, default = 0.1)]
    pub max_wall: f64,
    /// closest a position may be to an obstacle, m
    ///
    /// No position this close to a tree, rock or other obstacle, m.
    #[param(range = 0.0..=100.0, default = 1.0, unit = "m")]
    pub min_obstacle_distance: f64,
    /// score weight of depth variance
    ///
    /// Weight of the depth variance (of log distance) in the score: views with depth.
    #[param(range = 0.0..=100.0, default = 0.2)]
    pub depth_variance_weight: f64,
    /// score weight of the tagged content in view
    ///
    /// Weight of the tagged content's coverage (trees, rocks, corals: the scatter stage's
    /// obstacles) in the score.
    #[param(range = 0.0..=1000.0, default = 8.0)]
    pub content_weight: f64,
    /// content further than this is not counted, m
    #[param(range = 1.0..=10_000.0, default = 60.0, unit = "m")]
    pub content_distance: f64,
}

/// One proposal: where, which way, what it sees and its score.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Candidate {
    pub position: [f64; 3],
    pub yaw_deg: f64,
    /// Height above the floor (less than asked under a low ceiling or water surface).
    pub lift: f64,
    /// Mean log distance to the ground (sky counts as far).
    pub openness: f32,
    pub sky: f32,
    /// Share of the frame that is ground rising into the view within the wall distance.
    pub wall: f32,
    /// Variance of the log distance of the rays that meet the ground.
    pub depth_variance: f32,
    /// Share of the rays that meet the water surface before the ground.
    pub water: f32,
    /// Obstacles' apparent area over the frame's, clamped to 1.
    pub content: f32,
    pub score: f64,
    /// Why it may not win (`None`: it may).
    pub rejected: Option<String>,
}

/// Where the camera may stand near `xy` (the anchor's height): the floor under it and the
/// lift above it, or why not.
fn stand(p: &CameraParams, field: &TerrainSdf, at: Vec3, first: bool) -> Result<(DVec3, f64), String> {
    let (floor, headroom) =
        field.floor_below(at).map_err(|u| format!("no open ground under the camera: {} m into rock", u.depth))?;
    if !first {
        // Proposals stand on ground, as the anchor does: not on a rock mass or an island.
        let element = field.attributes(floor).element;
        if matches!(element, Element::Islands | Element::ErodedRocks) {
            return Err(format!("on {element:?}"));
        }
        if element != Element::Cave && (floor.z - field.height(floor.x, floor.y)).abs() > 0.1 {
            return Err("not on the ground".into());
        }
    }
    let mut lift = p.height_above_ground.min(0.5 * f64::from(headroom));
    if p.under_water {
        let level =
            field.water_level().ok_or("camera.under_water needs water: the preset has no [terrain.shape.water]")?;
        let room = f64::from(level) - f64::from(floor.z);
        if room < 3.0 * UNDER_WATER_MARGIN {
            return Err(format!(
                "camera.under_water: the floor under the camera is {room:.2} m below the water level (at least {} m needed)",
                3.0 * UNDER_WATER_MARGIN
            ));
        }
        lift = lift.min(room - UNDER_WATER_MARGIN);
    }
    Ok((floor.as_dvec3() + DVec3::Z * lift, lift))
}

/// The positions proposed around the anchor (the anchor first), each with where it stands.
fn positions(p: &CameraParams, field: &TerrainSdf, seed: Seed) -> Result<Vec<(DVec3, f64)>, String> {
    let anchor = field.camera_anchor();
    // The anchor's failure is the stage's: without it there is no view at all.
    let mut out = vec![stand(p, field, anchor, true)?];
    let mut rng = seed.child("positions").rng();
    for _ in 1..p.view.positions {
        let (angle, r) =
            (std::f64::consts::TAU * rng.random::<f64>(), p.view.position_radius * rng.random::<f64>().sqrt());
        let at = anchor + Vec3::new((r * libm::cos(angle)) as f32, (r * libm::sin(angle)) as f32, 0.0);
        if let Ok(spot) = stand(p, field, at, false) {
            out.push(spot);
        }
    }
    Ok(out)
}

/// Every candidate, scored; the index of the winner: the first best of those not rejected
/// (too near an obstacle, facing a wall), or of all when every one is.
pub fn search(
    p: &CameraParams,
    field: &TerrainSdf,
    obstacles: &[Obstacle],
    seed: Seed,
) -> Result<(Vec<Candidate>, usize), String> {
    let spots = positions(p, field, seed)?;
    let mut rng = seed.child("heading").rng();
    let headings: Vec<f64> =
        (0..p.view_candidates).map(|_| p.yaw_deg + p.yaw_jitter_deg * (2.0 * rng.random::<f64>() - 1.0)).collect();
    let water = if p.aim_at_water { field.water_level().map(f64::from) } else { None };
    let mut candidates = Vec::new();
    for (k, &(position, lift)) in spots.iter().enumerate() {
        let eye = position.as_vec3();
        let closest = obstacles.iter().map(|o| o.distance(eye)).fold(f32::INFINITY, f32::min);
        for &yaw_deg in &headings {
            let seen = see(field, obstacles, (position, lift), yaw_deg, p, water);
            let mut rejected = None;
            if f64::from(closest) < p.view.min_obstacle_distance {
                rejected = Some(format!("{closest:.2} m from an obstacle"));
            } else if let Some(focus) = seen.focus.filter(|f| f64::from(*f) < p.view.min_focus_distance) {
                rejected = Some(format!("facing the ground {focus:.1} m ahead"));
            } else if f64::from(seen.wall) > p.view.max_wall {
                rejected = Some(format!("a wall over {:.0} % of the frame", 100.0 * seen.wall));
            }
            let score = f64::from(seen.water) * 100.0
                + f64::from(seen.openness)
                + p.view.depth_variance_weight * f64::from(seen.depth_variance)
                + p.view.content_weight * f64::from(seen.content)
                - p.view.sky_penalty * (f64::from(seen.sky) - p.view.max_sky).max(0.0)
                // The anchor is where the preset meant the camera to stand: ties go to it.
                + if k == 0 { 1e-3 } else { 0.0 };
            candidates.push(Candidate {
                position: position.to_array(),
                yaw_deg,
                lift,
                openness: seen.openness,
                sky: seen.sky,
                wall: seen.wall,
                depth_variance: seen.depth_variance,
                water: seen.water,
                content: seen.content,
                score,
                rejected,
            });
        }
    }
    let first_best = |keep: &dyn Fn(&Candidate) -> bool, key: &dyn Fn(&Candidate) -> f64| {
        candidates.iter().enumerate().filter(|(_, c)| keep(c)).fold(None, |best: Option<(usize, f64)>, (i, c)| {
            match best {
                Some((_, b)) if key(c) <= b => best,
                _ => Some((i, key(c))),
            }
        })
    };
    let winner = first_best(&|c| c.rejected.is_none(), &|c| c.score)
        .or_else(|| first_best(&|_| true, &|c| c.score))
        .map(|(i, _)| i)
        .expect("at least the anchor's headings");
    Ok((candidates, winner))
}

/// What a view sees, over a grid of rays through its frame.
pub(crate) struct Seen {
    /// Distance along the view axis to the ground (`None`: the sky).
    pub focus: Option<f32>,
    /// Share of the rays that meet ground rising into the view within the wall distance.
    pub wall: f32,
    pub openness: f32,
    pub sky: f32,
    pub depth_variance: f32,
    pub water: f32,
    pub content: f32,
}

pub(crate) fn see(
    field: &TerrainSdf,
    obstacles: &[Obstacle],
    (position, lift): (DVec3, f64),
    yaw_deg: f64,
    p: &CameraParams,
    level: Option<f64>,
) -> Seen {
    const FAR: f32 = 1000.0;
    let (forward, right, up) = view_frame(p.pitch_deg, yaw_deg);
    let half_w = libm::tan(0.5 * p.horizontal_fov_deg.to_radians());
    let half_h = half_w * p.height as f64 / p.width as f64;
    let (nx, ny) = (12, 7);
    let (mut total, mut wet, mut sky, mut wall) = (0.0f32, 0u32, 0u32, 0u32);
    let mut logs = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            let u = (2.0 * i as f64 / (nx - 1) as f64 - 1.0) * half_w;
            let v = (2.0 * j as f64 / (ny - 1) as f64 - 1.0) * half_h;
            let dir = (forward + right * u + up * v).normalize();
            let hit = field.trace(position.as_vec3(), dir.as_vec3(), FAR).ok().flatten();
            match hit {
                Some(d) => logs.push(libm::logf(d.clamp(1.0, FAR))),
                None => sky += 1,
            }
            // Near ground that rises into the view: at or above the horizon, or below it at
            // less than half the way to a level floor under the camera.
            let rising = |d: f32| dir.z >= 0.0 || f64::from(d) < 0.5 * lift / -dir.z;
            if hit.is_some_and(|d| f64::from(d) < p.view.wall_distance && rising(d)) {
                wall += 1;
            }
            let hit = hit.unwrap_or(FAR);
            total += libm::logf(hit.clamp(1.0, FAR));
            if let Some(level) = level
                && dir.z < 0.0
                && position.z > level
                && (level - position.z) / dir.z < f64::from(hit)
            {
                wet += 1;
            }
        }
    }
    let rays = (nx * ny) as f32;
    let focus = field.trace(position.as_vec3(), forward.as_vec3(), FAR).ok().flatten();
    let mean = logs.iter().sum::<f32>() / logs.len().max(1) as f32;
    let depth_variance = logs.iter().map(|l| (l - mean).powi(2)).sum::<f32>() / logs.len().max(1) as f32;
    Seen {
        focus,
        wall: wall as f32 / rays,
        openness: total / rays,
        sky: sky as f32 / rays,
        depth_variance,
        water: wet as f32 / rays,
        content: content(field, obstacles, position, (forward, right, up), (half_w, half_h), p.view.content_distance),
    }
}

/// The tagged content's share of the frame: each obstacle in view, within `reach` and not
/// behind the terrain, by its apparent area (its cylinder's silhouette over its distance
/// squared) against the frame's, at most [`MAX_ONE_OBSTACLE`] each, summed and clamped to 1.
fn content(
    field: &TerrainSdf,
    obstacles: &[Obstacle],
    eye: DVec3,
    (forward, right, up): (DVec3, DVec3, DVec3),
    (half_w, half_h): (f64, f64),
    reach: f64,
) -> f32 {
    let frame = 4.0 * half_w * half_h;
    let mut covered = 0.0;
    for o in obstacles {
        let centre = DVec3::new(f64::from(o.centre.x), f64::from(o.centre.y), 0.5 * f64::from(o.bottom + o.top));
        let to = centre - eye;
        let depth = to.dot(forward);
        let distance = to.length();
        if depth <= 0.5 || distance > reach {
            continue;
        }
        let (u, v) = (to.dot(right) / depth, to.dot(up) / depth);
        if u.abs() > half_w || v.abs() > half_h {
            continue;
        }
        let hidden = field
            .trace(eye.as_vec3(), (to / distance).as_vec3(), distance as f32)
            .ok()
            .flatten()
            .is_some_and(|t| f64::from(t) < distance - f64::from(o.radius));
        if !hidden {
            let area = 2.0 * f64::from(o.radius) * f64::from(o.top - o.bottom) / (depth * depth);
            covered += (area / frame).min(MAX_ONE_OBSTACLE);
        }
    }
    covered.min(1.0) as f32
}

/// One obstacle counts for at most this share of the frame: several trees in view beat one
/// bush in front of the lens.
const MAX_ONE_OBSTACLE: f64 = 0.05;
