//! The creatures stage: every `[creatures.groups.*]` entry's creatures, each built from its
//! own genome, placed where its template lives (open ground clear of trees and boulders, the
//! sky, the water, the camera's feet), culled as scatter culls, refined by OpenSubdiv to the
//! level its pixel size needs, and animated over the scene's frames. Writes
//! `layers/creatures.usdc` (each creature's SkelRoot with its SkelAnimation) and each
//! creature's geometry as `assets/creatures/<group>_<k>.usdc` (Skeleton, skinned surface with
//! its feathers, fur, the control cage at proxy purpose).

mod boids;
mod fur;
mod habitat;
mod looks;
mod params;
mod surface;
mod write;

pub use boids::{BoidsParams, PathPoint, alignment};
pub use fur::{Coat, Fur, coat_for, grow};
pub use habitat::{Draw, Spot, Surroundings, place, place_drawn};
pub use params::{CreatureGroup, CreaturesParams, Habitat, default_gait};
pub use surface::Surface;
pub use write::{Origin, asset, placement};

use std::collections::BTreeMap;

use glam::{DMat4, DVec3, Quat, Vec2, Vec3};
use rayon::prelude::*;
use serde::Serialize;
use strata_core::Seed;
use strata_creatures::{Creature, Genome};
use strata_pipeline::looks::BakeStats;
use strata_pipeline::paths::SUBJECT_PATH;
use strata_pipeline::{Stage, StageContext, StageError, StageReport, key_views};
use strata_placement::{CameraView, ScatterParams, Sphere, obstacles};
use strata_sdf::{TerrainSdf, TerrainShape};
use strata_usd::StageCamera;

pub const CREATURES_PATH: &str = "/World/Creatures";

/// Image width assumed when the stage has no render settings (for the level of detail only).
const DEFAULT_WIDTH: u32 = 1920;
/// A cage edge is refined until it spans at most this many pixels at its closest camera.
const EDGE_PIXELS: f32 = 2.0;
/// The coarsest refinement: the cage itself is a polyhedron, not the creature's surface.
const MIN_LEVEL: u32 = 1;
/// The finest refinement (each level quadruples the faces).
const MAX_LEVEL: u32 = 4;

pub struct CreaturesStage {
    pub params: CreaturesParams,
    pub terrain: TerrainShape,
    /// The scatter preset: creatures keep clear of its trees and boulders.
    pub scatter: ScatterParams,
}

#[derive(Serialize)]
pub struct CreaturesInputs {
    params: CreaturesParams,
    terrain: TerrainShape,
    scatter: ScatterParams,
    cameras: Vec<Vec<f64>>,
    /// The render width: it decides the refinement level and the hairs (never the placements).
    width: u32,
    frames: (i64, i64),
    fps: f64,
    /// Where a `follow` camera's subject stands at every frame (empty without one): the first
    /// walker walks there.
    subject: Vec<[f64; 3]>,
    #[serde(skip)]
    views: Vec<StageCamera>,
}

/// One creature the stage keeps.
struct Kept<'a> {
    name: String,
    group: &'a str,
    seed: Seed,
    creature: Creature,
    spot: Spot,
    speed: f32,
    level: u32,
    hairs: usize,
    /// A school's or flock's member: its path, frame by frame (its prim's transform over time).
    path: Option<Vec<PathPoint>>,
}

impl Stage for CreaturesStage {
    type Inputs = CreaturesInputs;

    fn name(&self) -> &'static str {
        "creatures"
    }

    fn version(&self) -> u32 {
        3
    }

    fn gather(&self, ctx: &StageContext) -> Result<CreaturesInputs, StageError> {
        let stage = ctx.composed()?;
        let views = ctx.cameras_over_frames(&stage)?;
        let width = stage.render_resolution().map_err(|e| ctx.error(e))?.map_or(DEFAULT_WIDTH, |r| r.width);
        let (first, last) = ctx.frames();
        let subject = (first..=last)
            .map(|frame| stage.world_position_at(SUBJECT_PATH, Some(frame as f64)))
            .collect::<Result<Option<Vec<_>>, _>>()
            .map_err(|e| ctx.error(e))?
            .filter(|_| first < last)
            .map_or_else(Vec::new, |at| at.iter().map(|q| q.to_array()).collect());
        Ok(CreaturesInputs {
            params: self.params.clone(),
            terrain: self.terrain.clone(),
            scatter: self.scatter.clone(),
            cameras: views.iter().map(StageCamera::fingerprint).collect(),
            width,
            frames: ctx.frames(),
            fps: ctx.fps(),
            subject,
            views,
        })
    }

    fn run(&self, inputs: CreaturesInputs, ctx: &mut StageContext) -> Result<StageReport, StageError> {
        let clock = std::time::Instant::now();
        let groups = &inputs.params.groups;
        let Some(first) = inputs.views.first().filter(|_| groups.values().any(|g| g.count > 0)) else {
            write_layer(ctx, &[])?;
            return Ok(StageReport::default().with("creatures", 0));
        };
        let field = TerrainSdf::for_scene(&inputs.terrain, ctx.scene_seed());
        let seed = ctx.seed();
        let reach = groups.values().map(|g| g.max_distance as f32).fold(0.0, f32::max) + 20.0;
        let blocking = obstacles(
            &inputs.scatter,
            &field,
            strata_placement::scatter_seed(ctx.scene_seed()),
            first.position().as_vec3(),
            reach,
        );
        let (start, end) = inputs.frames;
        let duration = (end - start) as f32 / inputs.fps as f32;

        // Genomes build in parallel; placement runs in group and index order, each creature
        // kept clear of those placed before it.
        let jobs: Vec<(&str, &CreatureGroup, usize)> =
            groups.iter().flat_map(|(n, g)| (0..g.count.max(0) as usize).map(move |k| (n.as_str(), g, k))).collect();
        let built: Vec<Result<Creature, String>> =
            jobs.par_iter().map(|&(name, g, k)| Ok(genome(g, creature_seed(seed, name, k))?.build())).collect();
        let eyes: Vec<Vec3> = inputs.views.iter().map(|c| c.position().as_vec3()).collect();
        let mut taken: Vec<(Vec3, f32)> = Vec::new();
        let mut kept: Vec<Kept> = Vec::new();
        let mut left_out = 0usize;
        let mut subject_free = !inputs.subject.is_empty();
        // The spot of each moving-together group's first member, which the others gather round.
        let mut leaders: BTreeMap<&str, Option<Spot>> = BTreeMap::new();
        for (&(group, g, k), built) in jobs.iter().zip(built) {
            let creature = built.map_err(|e| ctx.error(format!("creatures.groups.{group}: {e}")))?;
            let (lo, hi) = creature.bounds();
            let radius = 0.5 * (hi - lo).truncate().length();
            let speed = g.speed.map_or(g.gait.speed(hi.x - lo.x), |s| s as f32);
            let around =
                Surroundings { field: &field, camera: first, obstacles: &blocking, taken: &taken, eyes: &eyes };
            let spot_seed = creature_seed(seed, group, k).child("spot");
            // The first walker walks where a following camera's subject does, at its pace.
            let follows = subject_free && g.habitat() == Habitat::Ground && !g.boids.enabled;
            let size = (radius, hi.z - lo.z, speed * duration);
            let (spot, speed) = if follows {
                subject_free = false;
                let spot = subject_spot(&inputs.subject);
                (Some(spot), spot.travel / duration.max(f32::EPSILON))
            } else {
                let spot = match leaders.get(group) {
                    Some(&Some(leader)) => {
                        let spread = g.boids.spread as f32 * (hi.x - lo.x);
                        place_drawn(g, spot_seed, &around, size, Draw::NearLeader { leader, spread })
                    }
                    // The group's first member found no room: neither do the others.
                    Some(None) => None,
                    None => place(g, spot_seed, &around, size.0, size.1, size.2),
                };
                (spot, speed)
            };
            if g.boids.enabled && k == 0 {
                leaders.insert(group, spot);
            }
            let Some(spot) = spot else {
                left_out += 1;
                continue;
            };
            taken.push((spot.position, radius));
            let name = format!("{group}_{k}");
            kept.push(Kept {
                name,
                group,
                seed: creature_seed(seed, group, k),
                creature,
                spot,
                speed,
                level: 0,
                hairs: 0,
                path: None,
            });
        }
        let bounds = boids::Bounds { field: &field, obstacles: &blocking, eyes: &eyes };
        let schools = steer_groups(groups, &mut kept, &bounds, (inputs.frames, inputs.fps));

        // Culling and level of detail as scatter does them, over the walk's key views.
        let keys = key_views(&inputs.views);
        let views: Vec<CameraView> = keys
            .iter()
            .map(|k| CameraView::new(&k.camera, k.resolution((inputs.width, 1)).0, Some(&field), reach))
            .collect();
        let before = kept.len();
        kept.retain_mut(|c| {
            let (lo, hi) = c.creature.bounds();
            let sphere = motion_sphere(c);
            let shadow = 2.0 * (hi.z - lo.z);
            if !views.iter().any(|v| v.may_see(sphere, 0.5, shadow)) {
                return false;
            }
            let pixels = views.iter().map(|v| v.pixels(sphere)).fold(0.0, f64::max) as f32;
            let pixels_per_metre = pixels / (2.0 * sphere.radius).max(1e-3);
            c.level = strata_subdiv::level_for(c.creature.mean_edge(), 1.0, pixels_per_metre, EDGE_PIXELS, MAX_LEVEL)
                .max(MIN_LEVEL);
            // Fur where a hair's length spans a pixel: a coat too small to resolve is left bare.
            let g = &groups[c.group];
            let coat = coat_for(c.creature.template);
            c.hairs = match coat {
                Some(coat) if g.fur && coat.length * pixels_per_metre >= 1.0 => g.fur_hairs.max(0) as usize,
                _ => 0,
            };
            true
        });
        let culled = before - kept.len();

        let scene_dir = ctx.scene_dir().to_owned();
        let mut report = StageReport::default();
        let mut bakes = BakeStats::default();
        let mut triangles = 0usize;
        let mut placements = Vec::with_capacity(kept.len());
        let surfaces: Vec<Result<Surface, String>> =
            kept.par_iter().map(|c| Surface::refine(&c.creature, c.level)).collect();
        for (c, surface) in kept.iter().zip(surfaces) {
            let surface = surface.map_err(|e| ctx.error(format!("{}: {e}", c.name)))?;
            let file = format!("assets/creatures/{}.usdc", c.name);
            let aw = ctx.asset_writer(&file)?;
            let group = &groups[c.group];
            let fur = coat_for(c.creature.template)
                .filter(|_| c.hairs > 0)
                .map(|coat| grow(&surface, &c.creature, &Coat { hairs: c.hairs, ..coat }, c.seed));
            let origin = Origin { seed: c.seed, look_seed: seed.child(c.group), group, group_name: c.group };
            asset(&aw, (&scene_dir, &file), &c.creature, &surface, fur.as_ref(), &origin, &mut bakes)
                .and_then(|_| aw.save().map(|_| ()).map_err(|e| e.to_string()))
                .map_err(|e| ctx.error(format!("{}: {e}", c.name)))?;
            triangles += surface.triangle_count();

            let to_world = spot_transform(&c.spot);
            let ground = |q: Vec2| {
                let p = to_world.transform_point3(DVec3::new(f64::from(q.x), f64::from(q.y), 0.0));
                field.height(p.x as f32, p.y as f32) - c.spot.position.z
            };
            let mut animation = strata_creatures::animate(
                &c.creature,
                group.gait,
                inputs.frames,
                inputs.fps,
                c.speed,
                &ground,
                &surface.soles,
            );
            if c.path.is_some() {
                animation = animation.without_travel(&c.creature.skeleton, c.speed, inputs.fps);
            }
            report = report.with(
                &c.name,
                serde_json::json!({
                    "template": c.creature.template.name(), "gait": animation.gait.name(), "level": c.level,
                    "joints": c.creature.skeleton.joints.len(), "triangles": surface.triangle_count(),
                    "hairs": fur.as_ref().map_or(0, |f| f.curve_vertex_counts.len()),
                    "position": c.spot.position.to_array(), "speed": c.speed, "boids": c.path.is_some(),
                }),
            );
            placements.push(Placement { kept: c, file, animation });
        }
        write_layer(ctx, &placements)?;
        Ok(bakes
            .report(report)
            .with("schools", serde_json::json!(schools))
            .with("creatures", kept.len())
            .with("left_out", left_out)
            .with("culled", culled)
            .with("triangles", triangles)
            .with("seconds", clock.elapsed().as_secs_f64()))
    }
}

/// A written creature's place in the layer: its asset file and its animation.
struct Placement<'a> {
    kept: &'a Kept<'a>,
    file: String,
    animation: strata_creatures::Animation,
}

/// `layers/creatures.usdc`: `/World/Creatures` and each creature's prim (written after the
/// assets it references).
/// A straight walk from the subject's first position to its last: the camera's `follow`
/// policy draws the subject's path as one.
fn subject_spot(subject: &[[f64; 3]]) -> Spot {
    let (a, b) = (DVec3::from_array(subject[0]).as_vec3(), DVec3::from_array(subject[subject.len() - 1]).as_vec3());
    let d = (b - a).truncate();
    Spot { position: a, heading: d.y.atan2(d.x), travel: d.length() }
}

fn write_layer(ctx: &mut StageContext, placements: &[Placement]) -> Result<(), StageError> {
    let w = ctx.layer_writer()?;
    let usd = |e| ctx.error(e);
    w.define("/World", "Xform", None).map_err(usd)?;
    w.define(CREATURES_PATH, "Xform", None).map_err(usd)?;
    for p in placements {
        let c = p.kept;
        placement(
            &w,
            &format!("{CREATURES_PATH}/{}", c.name),
            &p.file,
            (&c.spot, c.path.as_deref()),
            &c.creature,
            &p.animation,
        )
        .map_err(|e| ctx.error(format!("{}: {e}", c.name)))?;
    }
    w.save().map_err(usd)?;
    Ok(())
}

/// Steers every school and flock: each group's kept members, from their spots, at the
/// leader's speed, get their paths. Returns each group's alignment (the mean heading's length
/// over members, at the middle frame).
fn steer_groups(
    groups: &BTreeMap<String, CreatureGroup>,
    kept: &mut [Kept],
    bounds: &boids::Bounds,
    timing: ((i64, i64), f64),
) -> BTreeMap<String, f32> {
    let mut schools = BTreeMap::new();
    for (name, g) in groups.iter().filter(|(_, g)| boids::steers(g)) {
        let members: Vec<usize> = (0..kept.len()).filter(|&i| kept[i].group == name.as_str()).collect();
        let Some(&first) = members.first() else { continue };
        let (lo, hi) = kept[first].creature.bounds();
        let spots: Vec<Spot> = members.iter().map(|&i| kept[i].spot).collect();
        let paths = boids::simulate(g, bounds, &spots, (hi.x - lo.x, hi.z - lo.z), kept[first].speed, timing);
        let middle = paths[0].len() / 2;
        let headings: Vec<Vec3> =
            paths.iter().map(|p| Vec2::from_angle(p[middle].yaw).extend(p[middle].pitch.sin())).collect();
        schools.insert(name.clone(), alignment(&headings));
        for (&i, path) in members.iter().zip(paths) {
            kept[i].speed = kept[first].speed;
            kept[i].path = Some(path);
        }
    }
    schools
}

/// A sphere holding the creature at every frame: around its straight walk, or around its
/// whole path.
fn motion_sphere(c: &Kept) -> Sphere {
    let (lo, hi) = c.creature.bounds();
    let body = 0.5 * (hi - lo).length();
    match &c.path {
        Some(path) => {
            let (a, b) = path.iter().fold((Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)), |(a, b), p| {
                (a.min(p.position), b.max(p.position))
            });
            Sphere { centre: 0.5 * (a + b), radius: 0.5 * (b - a).length() + body }
        }
        None => Sphere {
            centre: c.spot.position + spot_rotation(&c.spot) * (0.5 * (lo + hi) + Vec3::X * 0.5 * c.spot.travel),
            radius: body + 0.5 * c.spot.travel,
        },
    }
}

/// A group member's genome: drawn from the group's template, crossed with its hybrid's
/// (drawn from the same seed, at that template's defaults) where it has one.
fn genome(g: &CreatureGroup, seed: Seed) -> Result<Genome, String> {
    let own = Genome::sample(g.template, &g.shape, seed)?;
    match g.hybrid {
        Some(other) => {
            let theirs = Genome::sample(other, &strata_creatures::TemplateParams::defaults(other), seed)?;
            own.interpolate(&theirs, g.hybrid_blend)
        }
        None => Ok(own),
    }
}

fn creature_seed(stage_seed: Seed, group: &str, k: usize) -> Seed {
    stage_seed.child(group).index(k as u64)
}

fn spot_rotation(spot: &Spot) -> Quat {
    Quat::from_rotation_z(spot.heading)
}

/// Creature space to world: the spot's position, turned to its heading.
pub fn spot_transform(spot: &Spot) -> DMat4 {
    DMat4::from_rotation_translation(spot_rotation(spot).as_dquat(), spot.position.as_dvec3())
}
