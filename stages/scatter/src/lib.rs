//! The scatter stage: boulders and plants placed on the terrain field, one PointInstancer per
//! preset entry under `/World/Scatter/<name>`, culled to what the cameras (and the shadows
//! they see) need, each instance at the level of detail its pixel size calls for. Writes
//! `layers/scatter.usdc`, and each (variant, detail) prototype that an instance uses as its
//! own asset layer `assets/<name>_<i>[_far].usdc`.

mod catalogue;
mod cull;
mod new_generators;
mod obstacles;
mod placement;
mod write;

pub use catalogue::{catalogue, find};
pub use new_generators::ADDED_FOR_INFINIGEN;
pub use obstacles::{BLOCKING_CLASSES, Obstacle, obstacles};
pub use placement::{Placed, Placement, Surface};
pub use write::{AssetOrigin, write_plant_asset};

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use glam::Vec3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::{Params, Visitor, name_rule};
use strata_pipeline::looks::BakeStats;
use strata_pipeline::{Stage, StageContext, StageError, StageReport, provenance};
use strata_plants::{Detail, Plant, PlantGenerator};
use strata_sdf::{TerrainSdf, TerrainShape};
use strata_usd::{Instances, StageCamera};

pub use cull::{CameraView, Sphere};
use placement::Eyes;

pub const SCATTER_PATH: &str = "/World/Scatter";

/// Image width assumed when the stage has no render settings (for the level of detail only).
const DEFAULT_WIDTH: u32 = 1920;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default, rules = Self::entries)]
pub struct ScatterParams {
    /// leave out instances the terrain hides from every camera
    ///
    /// Leave out instances that the terrain hides from every camera (and whose shadow it
    /// hides too). Off gives the same image and ground truth with more instances.
    #[serde(default = "yes")]
    #[param]
    pub cull_occluded: bool,
    /// One entry per instancer, by name (conventionally the generator's).
    #[param(skip)]
    pub generators: BTreeMap<String, Placement>,
}

fn yes() -> bool {
    true
}

impl ScatterParams {
    /// The entries, keyed by a name of their own (the listing's dynamic part).
    fn entries(&self, v: &mut dyn Visitor) {
        v.section("generators", &Entries(&self.generators));
    }
}

struct Entries<'a>(&'a BTreeMap<String, Placement>);

impl Params for Entries<'_> {
    fn visit(&self, v: &mut dyn Visitor) {
        for (name, p) in self.0 {
            name_rule(v, name);
            if let Some(other) = &p.near {
                let ok = self.0.get(other).is_some_and(|o| o.near.is_none());
                v.rule(&format!("{name}.near"), ok, "names another entry, one without a `near` of its own");
            }
            v.section(name, p);
        }
    }
}

pub struct ScatterStage {
    pub params: ScatterParams,
    pub terrain: TerrainShape,
}

#[derive(Serialize)]
pub struct ScatterInputs {
    params: ScatterParams,
    terrain: TerrainShape,
    cameras: Vec<Vec<f64>>,
    /// The render width: it decides the level of detail (never the placements).
    width: u32,
    #[serde(skip)]
    views: Vec<StageCamera>,
}

/// What one entry came to, for the stage report.
#[derive(Default)]
struct Tally {
    placed: usize,
    culled: usize,
    near: usize,
    far: usize,
}

impl Stage for ScatterStage {
    type Inputs = ScatterInputs;

    fn name(&self) -> &'static str {
        "scatter"
    }

    fn version(&self) -> u32 {
        7
    }

    fn gather(&self, ctx: &StageContext) -> Result<ScatterInputs, StageError> {
        let stage = ctx.composed()?;
        // Every frame's camera: an instance stays if any frame may see it, at the detail of
        // the frame that sees it largest.
        let views = ctx.cameras_over_frames(&stage)?;
        let width = stage.render_resolution().map_err(|e| ctx.error(e))?.map_or(DEFAULT_WIDTH, |r| r.width);
        Ok(ScatterInputs {
            params: self.params.clone(),
            terrain: self.terrain.clone(),
            cameras: views.iter().map(StageCamera::fingerprint).collect(),
            width,
            views,
        })
    }

    fn run(&self, inputs: ScatterInputs, ctx: &mut StageContext) -> Result<StageReport, StageError> {
        let clock = std::time::Instant::now();
        // The stage's clock at the end of each step.
        let mut seconds = serde_json::Map::new();
        let mut lap = |what: &str| {
            seconds.insert(what.to_owned(), serde_json::json!(clock.elapsed().as_secs_f64()));
        };
        let field = TerrainSdf::for_scene(&inputs.terrain, ctx.scene_seed());
        let entries = &inputs.params.generators;
        let seed = ctx.seed();
        let reach = entries.values().map(|p| (p.max_distance + p.cull_margin) as f32).fold(0.0, f32::max);
        let occluders = inputs.params.cull_occluded.then_some(&field);
        // A walking camera's frames culled as a few widened views (the same pixel size).
        let keys = strata_pipeline::key_views(&inputs.views);
        let views: Vec<CameraView> = keys
            .iter()
            .map(|k| CameraView::new(&k.camera, k.resolution((inputs.width, 1)).0, occluders, reach.min(20_000.0)))
            .collect();
        // Clearance around every frame's eye; frusta of the kept views.
        let eye_points: Vec<Vec3> = inputs.views.iter().map(|c| c.position().as_vec3()).collect();
        let key_cameras: Vec<StageCamera> = keys.into_iter().map(|k| k.camera).collect();
        let eyes = Eyes { points: &eye_points, cameras: &key_cameras };
        lap("views");

        // Entries that others are placed near come first; placements never depend on culling.
        let order: Vec<&String> = entries
            .iter()
            .filter(|(_, p)| p.near.is_none())
            .chain(entries.iter().filter(|(_, p)| p.near.is_some()))
            .map(|(n, _)| n)
            .collect();
        let mut placed: BTreeMap<&str, Vec<Placed>> = BTreeMap::new();
        for name in &order {
            let p = &entries[*name];
            let near: Option<Vec<Vec3>> =
                p.near.as_ref().map(|n| placed[n.as_str()].iter().map(|b| b.position).collect());
            placed.insert(name, placement::place(p, seed.child(name), &field, &eyes, near.as_deref()));
        }

        lap("placed");
        // Bounds from each used variant's light version, then culling and detail per instance.
        let generators: BTreeMap<&str, Box<dyn PlantGenerator>> =
            entries.iter().map(|(n, p)| (n.as_str(), p.generator())).collect();
        let probes: Vec<(&str, u32)> = placed
            .iter()
            .flat_map(|(n, list)| list.iter().map(|b| b.variant).collect::<BTreeSet<_>>().into_iter().map(|v| (*n, v)))
            .collect();
        let bounds: BTreeMap<(&str, u32), Option<(Vec3, Vec3)>> = probes
            .par_iter()
            .map(|&(n, v)| ((n, v), generators[n].generate(variant_seed(seed, n, v), Detail::Far).bounds()))
            .collect();
        let mut tallies: BTreeMap<&str, Tally> = BTreeMap::new();
        let mut kept: BTreeMap<&str, Vec<(Placed, Detail)>> = BTreeMap::new();
        for (name, list) in &placed {
            let p = &entries[*name];
            let tally = tallies.entry(name).or_default();
            tally.placed = list.len();
            let chosen: Vec<(Placed, Detail)> = list
                .iter()
                .filter_map(|b| {
                    let (lo, hi) = bounds[&(*name, b.variant)]?;
                    let sphere = Sphere {
                        centre: b.position + b.orientation * (0.5 * (lo + hi) * b.scale),
                        radius: 0.5 * (hi - lo).length() * b.scale,
                    };
                    // A shadow reaches about twice the height from its caster.
                    let shadow = 2.0 * (hi.z - lo.z).max(0.0) * b.scale;
                    let seen = views.iter().any(|view| view.may_see(sphere, p.cull_margin as f32, shadow));
                    seen.then(|| {
                        let pixels = views.iter().map(|view| view.pixels(sphere)).fold(0.0, f64::max);
                        (*b, if pixels >= p.far_pixels { Detail::Near } else { Detail::Far })
                    })
                })
                .collect();
            tally.culled = list.len() - chosen.len();
            tally.near = chosen.iter().filter(|(_, d)| *d == Detail::Near).count();
            tally.far = chosen.len() - tally.near;
            kept.insert(name, chosen);
        }

        lap("culled");
        // Only the prototypes an instance uses are generated.
        let used: BTreeMap<&str, Vec<(u32, Detail)>> = kept
            .iter()
            .map(|(n, list)| {
                (*n, list.iter().map(|(b, d)| (b.variant, *d)).collect::<BTreeSet<_>>().into_iter().collect())
            })
            .collect();
        let jobs: Vec<(&str, u32, Detail)> =
            used.iter().flat_map(|(n, list)| list.iter().map(move |&(v, d)| (*n, v, d))).collect();
        let assets: Vec<Plant> =
            jobs.par_iter().map(|&(n, v, d)| generators[n].generate(variant_seed(seed, n, v), d)).collect();
        let mut triangles = 0usize;
        let mut bakes = BakeStats::default();
        let scene_dir = ctx.scene_dir().to_owned();
        for (&(name, variant, detail), plant) in jobs.iter().zip(&assets) {
            triangles += plant.triangle_count();
            let g = &generators[name];
            let file = asset_file(name, variant, detail);
            let w = ctx.asset_writer(&file)?;
            let preset_section = format!("scatter.generators.{name}.shape");
            let origin = AssetOrigin {
                seed: variant_seed(seed, name, variant),
                material: entries[name].material.as_deref(),
                preset_section: &preset_section,
            };
            write_plant_asset(&w, (&scene_dir, Path::new(&file)), g.as_ref(), plant, &origin, &mut bakes)
                .and_then(|_| w.save().map(|_| ()).map_err(|e| e.to_string()))
                .map_err(|e| ctx.error(e))?;
        }

        lap("assets");
        let w = ctx.layer_writer()?;
        let usd = |e| ctx.error(e);
        w.define("/World", "Xform", None).map_err(usd)?;
        w.define(SCATTER_PATH, "Xform", None).map_err(usd)?;
        let mut report = StageReport::default();
        for (name, list) in &kept {
            let g = &generators[name];
            let path = format!("{SCATTER_PATH}/{name}");
            w.define(&path, "PointInstancer", Some("group")).map_err(usd)?;
            w.semantic_label(&path, g.class()).map_err(usd)?;
            let (generator, section) = (format!("{}_scatter", g.name()), format!("scatter.generators.{name}"));
            provenance(&w, &path, &generator, self.version(), seed.child(name), &entries[*name], &section)
                .map_err(usd)?;
            w.define(&format!("{path}/Prototypes"), "Scope", None).map_err(usd)?;
            let protos = &used[name];
            let mut prototypes = Vec::new();
            for &(variant, detail) in protos {
                let proto = format!("{path}/Prototypes/{}", prototype_name(name, variant, detail));
                w.define(&proto, "Xform", None).map_err(usd)?;
                // Relative to layers/scatter.usdc.
                w.reference(&proto, &format!("../{}", asset_file(name, variant, detail)), false).map_err(usd)?;
                prototypes.push(proto);
            }
            let index = |b: &Placed, d: Detail| protos.binary_search(&(b.variant, d)).expect("used") as i32;
            let instances = Instances {
                prototypes,
                proto_indices: list.iter().map(|(b, d)| index(b, *d)).collect(),
                positions: list.iter().map(|(b, _)| b.position).collect(),
                orientations: list.iter().map(|(b, _)| b.orientation).collect(),
                scales: list.iter().map(|(b, _)| Vec3::splat(b.scale)).collect(),
                ids: list.iter().map(|(b, _)| b.id).collect(),
                invisible_ids: Vec::new(),
            };
            w.point_instancer(&path, &instances).map_err(usd)?;
            let t = &tallies[name];
            report = report.with(
                name,
                serde_json::json!({
                    "generator": g.name(), "class": g.class(), "placed": t.placed, "culled": t.culled,
                    "kept": list.len(), "near": t.near, "far": t.far, "prototypes": protos.len(),
                }),
            );
        }
        w.save().map_err(usd)?;
        lap("written");
        Ok(report
            .with("prototype_triangles", triangles)
            .with("textures_baked", bakes.baked)
            .with("textures_reused", bakes.reused)
            .with("bake_seconds", bakes.seconds)
            .with("elapsed_seconds", seconds))
    }
}

/// The seed of one variant of one entry: the same whatever else the preset holds.
fn variant_seed(stage_seed: Seed, entry: &str, variant: u32) -> Seed {
    stage_seed.child(entry).child("variant").index(u64::from(variant))
}

fn prototype_name(entry: &str, variant: u32, detail: Detail) -> String {
    match detail {
        Detail::Near => format!("{entry}_{variant}"),
        Detail::Far => format!("{entry}_{variant}_far"),
    }
}

fn asset_file(entry: &str, variant: u32, detail: Detail) -> String {
    format!("assets/{}.usdc", prototype_name(entry, variant, detail))
}

#[cfg(test)]
mod tests;
