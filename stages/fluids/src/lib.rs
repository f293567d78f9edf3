//! The fluids stage: a river, a tilted stream with cascades or a lava flow simulated as
//! shallow water over the terrain field, around the scatter stage's rocks, in a region in
//! front of the camera. The liquid surface is a mesh sampled per frame with `velocities`,
//! whitewater are particles. Writes `layers/fluids.usdc`, between creatures and weather.

mod domain;
pub mod params;
mod plume;
mod simulate;
mod write;

use rand::RngExt;
use serde::{Deserialize, Serialize};
use strata_core::preset::Choice;
use strata_pipeline::paths::WATER_PATH;
use strata_pipeline::{Frames, Stage, StageContext, StageError, StageReport, TerrainWater, provenance};
use strata_placement::ScatterParams;
use strata_sdf::{TerrainSdf, TerrainShape};
use strata_usd::StageCamera;

pub use params::{Fire, FlowKind, FluidsParams, PlumeChoice, PlumeKind, SmokeOnly, WhitewaterChoice};

pub const FLUIDS_PATH: &str = "/World/Fluids";
pub struct FluidsStage {
    pub params: FluidsParams,
    pub terrain: TerrainShape,
    pub scatter: ScatterParams,
}

/// What the stage reads: its preset, the terrain field's preset (with the scene seed, the
/// field), the scatter preset (its rocks), the frames, the cameras and the terrain's water.
#[derive(Serialize, Deserialize)]
pub struct FluidsInputs {
    params: FluidsParams,
    terrain: TerrainShape,
    scatter: ScatterParams,
    frames: (i64, i64),
    cameras: Vec<Vec<f64>>,
    water: Option<TerrainWater>,
    #[serde(skip)]
    views: Vec<StageCamera>,
}

impl Stage for FluidsStage {
    type Inputs = FluidsInputs;

    fn name(&self) -> &'static str {
        "fluids"
    }

    fn version(&self) -> u32 {
        2
    }

    fn gather(&self, ctx: &StageContext) -> Result<FluidsInputs, StageError> {
        let stage = ctx.composed()?;
        let views = ctx.cameras_over_frames(&stage)?;
        let water = TerrainWater::read(&stage).map_err(|e| ctx.error(e))?;
        Ok(FluidsInputs {
            params: self.params.clone(),
            terrain: self.terrain.clone(),
            scatter: self.scatter.clone(),
            frames: ctx.frames(),
            cameras: views.iter().map(StageCamera::fingerprint).collect(),
            water,
            views,
        })
    }

    fn run(&self, inputs: FluidsInputs, ctx: &mut StageContext) -> Result<StageReport, StageError> {
        let p = &inputs.params;
        let seed = ctx.seed();
        let shown = p.kind != FlowKind::None && seed.child("chance").rng().random::<f64>() < p.chance;
        let mut report = StageReport::default().with("flow", if shown { p.kind.name() } else { "none" });
        let simulated = if shown { Some(self.simulate(&inputs, ctx, &mut report)?) } else { None };
        // The plumes' files are written before the layer: a failure leaves no layer behind.
        let mut plumes = Vec::new();
        // The kind only picked each table's defaults: from here on both are plumes alike.
        for (name, choice) in [("Fire", p.fire.clone()), ("Smoke", p.smoke.clone().retyped())] {
            if seed.child(name).rng().random::<f64>() >= choice.chance {
                continue;
            }
            let camera = inputs.views.first().ok_or_else(|| ctx.error("the stage has no camera"))?;
            let field = TerrainSdf::for_scene(&inputs.terrain, ctx.scene_seed());
            let (eye, forward) = (camera.position().as_vec3(), camera.forward().as_vec3());
            let made = plume::write_plume(ctx, name, &choice, &field, eye, forward, seed.child(name))?;
            let key = name.to_lowercase();
            report = report
                .with(&format!("{key}_voxels"), made.active_voxels)
                .with(&format!("{key}_max_density"), made.max_density)
                .with(&format!("{key}_max_flame"), made.max_flame);
            plumes.push((made, choice));
        }

        let w = ctx.layer_writer()?;
        let usd = |e| ctx.error(e);
        w.define("/World", "Xform", None).map_err(usd)?;
        w.define(FLUIDS_PATH, "Scope", None).map_err(usd)?;
        provenance(&w, FLUIDS_PATH, "fluids", self.version(), seed, p, "fluids").map_err(usd)?;
        if let Some((domain, run)) = &simulated {
            let path = format!("{FLUIDS_PATH}/{}", surface_name(p.kind));
            let material = inputs.water.as_ref().and_then(|w| w.material.as_deref());
            let triangles = write::surface_mesh(&w, &path, "water", &domain.grid, &domain.bed, &run.frames, material)
                .map_err(usd)?;
            report = report.with("surface_triangles", triangles);
            if p.whitewater.enabled {
                let d = p.whitewater.spray_particle_scale as f32;
                let most = write::whitewater(&w, FLUIDS_PATH, &run.frames, (2.0 * d, d)).map_err(usd)?;
                report = report.with("particles", most);
            }
            if let (FlowKind::River, Some(water)) = (p.kind, &inputs.water) {
                write::still_water(&w, &format!("{FLUIDS_PATH}/StillWater"), water, &domain.grid).map_err(usd)?;
                w.hide(WATER_PATH).map_err(usd)?;
            }
        }
        for (made, choice) in &plumes {
            plume::author(&w, FLUIDS_PATH, made, choice).map_err(usd)?;
        }
        w.save().map_err(usd)?;
        Ok(report)
    }
}

impl FluidsStage {
    /// Lays the region out and runs the simulation; nothing is written yet, so a blow-up
    /// leaves no layer.
    fn simulate(
        &self,
        inputs: &FluidsInputs,
        ctx: &StageContext,
        report: &mut StageReport,
    ) -> Result<(domain::Domain, simulate::Run), StageError> {
        let p = &inputs.params;
        let camera = inputs.views.first().ok_or_else(|| ctx.error("the stage has no camera"))?;
        let field = TerrainSdf::for_scene(&inputs.terrain, ctx.scene_seed());
        let eye = camera.position().as_vec3();
        let reach = (0.5 * p.length.hypot(p.width) + p.distance + 300.0) as f32;
        let rocks: Vec<_> = strata_placement::obstacles(
            &inputs.scatter,
            &field,
            strata_placement::scatter_seed(ctx.scene_seed()),
            eye,
            reach,
        )
        .into_iter()
        .filter(|o| {
            inputs
                .scatter
                .generators
                .get(&o.entry)
                .is_some_and(|g| domain::COLLIDER_CLASSES.contains(&g.generator().class()))
        })
        .collect();
        let heading = inputs.terrain.river.as_ref().map(|r| r.heading_deg);
        let domain = domain::lay_out(p, &field, heading, &rocks, eye, camera.forward().as_vec3())
            .map_err(|e| ctx.error(format!("[fluids]: {e}")))?;
        let frames = Frames::new(inputs.frames, p.frames, ctx.fps());
        let run = simulate::run(domain.water(p), p, ctx.seed(), &frames.codes, ctx.fps()).map_err(|e| {
            ctx.error(format!("{e}; no layer written (a finer cell or a smaller flow_amount may hold)"))
        })?;
        *report = std::mem::take(report)
            .with("cells", domain.grid.len())
            .with("cell_m", p.cell)
            .with("rocks", rocks.len())
            .with("settle_seconds", run.settle_seconds)
            .with("settle_frames", (run.settle_seconds * ctx.fps()).round())
            .with("settle_change", run.settle_change)
            .with("steps", run.steps)
            .with("frames", frames.codes.len());
        Ok((domain, run))
    }
}

fn surface_name(kind: FlowKind) -> &'static str {
    match kind {
        FlowKind::River => "River",
        FlowKind::Slope => "Stream",
        FlowKind::Lava => "Lava",
        FlowKind::None => "None",
    }
}
