//! `strata asset TEMPLATE` (or `creatures`: every template): creatures alone on the studio's
//! grey ground, one column per template and one row per seed, each written as the creatures
//! stage writes it (its asset layer, a SkelAnimation over the frames asked for), refined at
//! level 2 and furred as a close-up needs.

use std::time::Instant;

use glam::{DVec3, Vec2, Vec3};
use strata_core::Seed;
use strata_creatures::{Creature, Genome, Template};
use strata_pipeline::looks::BakeStats;
use strata_stage_creatures::{Coat, CreatureGroup, Origin, Spot, Surface, coat_for, default_gait, grow};
use strata_usd::{LayerWriter, Xform};

use crate::asset::{AssetRequest, Made, SETTINGS, STUDIO, studio_ground, studio_view};

/// The studio ground's height (`studio_ground`): the creatures' feet are planted on it.
const GROUND: f32 = -0.01;
/// The studio is close up: every creature gets the same fine refinement and a full coat.
const LEVEL: u32 = 2;
const HAIRS: usize = 20_000;

/// The templates `name` asks for: one by name, or every one for `creatures`.
pub fn templates(name: &str) -> Option<Vec<Template>> {
    if name == "creatures" {
        return Some(Template::ALL.to_vec());
    }
    name.parse::<Template>().ok().map(|t| vec![t])
}

/// Writes the creatures and the studio scene over `frames`; returns what was made.
pub fn write_studio(req: &AssetRequest, templates: &[Template], frames: (i64, i64)) -> Result<Vec<Made>, String> {
    std::fs::create_dir_all(req.out.join("assets/creatures")).map_err(|e| format!("{}: {e}", req.out.display()))?;
    let fail = |e: strata_usd::UsdError| e.to_string();
    struct Built {
        template: Template,
        seed: Seed,
        creature: Creature,
        group: CreatureGroup,
        seconds: f64,
    }
    let mut built = Vec::new();
    for &template in templates {
        let group: CreatureGroup =
            toml::from_str(&format!("template = \"{}\"\ncount = 1", template.name())).map_err(|e| e.to_string())?;
        for k in 0..req.count {
            let seed = Seed(req.seed + u64::from(k));
            let start = Instant::now();
            let creature = Genome::sample(template, &group.shape, seed)?.build();
            built.push(Built {
                template,
                seed,
                creature,
                group: group.clone(),
                seconds: start.elapsed().as_secs_f64(),
            });
        }
    }
    let size = |c: &Creature| {
        let (lo, hi) = c.bounds();
        hi - lo
    };
    // Several templates share a sheet at one size (a beetle beside a big cat), each scaled to
    // the largest's length; one template keeps its own size.
    let longest = built.iter().map(|b| size(&b.creature).truncate().max_element()).fold(0.05f32, f32::max);
    let scale_of = |c: &Creature| if templates.len() > 1 { longest / size(c).truncate().max_element() } else { 1.0 };
    let cell = longest * 1.3;
    let tallest = built.iter().map(|b| size(&b.creature).z * scale_of(&b.creature)).fold(0.05f32, f32::max);
    // A column per template and a row per seed: a wide sheet for a wide frame.
    let (columns, rows) = (templates.len() as u32, req.count);

    let mut made = Vec::new();
    let mut placements = Vec::new();
    let mut bakes = BakeStats::default();
    for (k, b) in built.iter().enumerate() {
        let (col, row) = (k as u32 / req.count, k as u32 % req.count);
        let at = DVec3::new(
            f64::from((col as f32 - 0.5 * (columns - 1) as f32) * cell),
            f64::from((0.5 * (rows - 1) as f32 - row as f32) * cell),
            0.0,
        );
        let scale = scale_of(&b.creature);
        let start = Instant::now();
        let surface = Surface::refine(&b.creature, LEVEL)?;
        let fur = coat_for(b.template).map(|coat| grow(&surface, &b.creature, &Coat { hairs: HAIRS, ..coat }, b.seed));
        let name = format!("{}_{}", b.template.name(), b.seed.0);
        let layer = format!("assets/creatures/{name}.usdc");
        let w = LayerWriter::new(&req.out.join(&layer), 24.0).map_err(fail)?;
        let origin = Origin { seed: b.seed, look_seed: b.seed, group: &b.group, group_name: b.template.name() };
        strata_stage_creatures::asset(
            &w,
            (&req.out, &layer),
            &b.creature,
            &surface,
            fur.as_ref(),
            &origin,
            &mut bakes,
        )?;
        w.save().map_err(fail)?;
        let (lo, hi) = b.creature.bounds();
        let spot = Spot { position: Vec3::ZERO, heading: 0.0, travel: 0.0 };
        let ground = |_: Vec2| GROUND / scale;
        let gait = default_gait(b.template);
        let speed = gait.speed(hi.x - lo.x);
        let animation = strata_creatures::animate(&b.creature, gait, frames, 24.0, speed, &ground, &surface.soles);
        made.push(Made {
            layer: layer.clone(),
            triangles: surface.triangle_count(),
            seconds: b.seconds + start.elapsed().as_secs_f64(),
            height: hi.z - lo.z,
        });
        placements.push((name, layer, spot, animation, at, scale));
    }

    let w = LayerWriter::new(&req.out.join(STUDIO), 24.0).map_err(fail)?;
    w.define("/World", "Xform", None).map_err(fail)?;
    w.define("/World/Assets", "Xform", None).map_err(fail)?;
    for ((name, layer, spot, animation, at, scale), b) in placements.iter().zip(&built) {
        // Fliers and swimmers hover a little over the ground.
        let lift = if matches!(b.template, Template::Bird | Template::Fish | Template::Dragonfly) {
            0.5 * tallest
        } else {
            0.0
        };
        let cell_path = format!("/World/Assets/{name}");
        w.define(&cell_path, "Xform", None).map_err(fail)?;
        let translate = *at + DVec3::Z * f64::from(lift);
        let xform = Xform { translate, rotate_xyz_deg: Vec3::ZERO, scale: Some(Vec3::splat(*scale)) };
        w.xform(&cell_path, &xform).map_err(fail)?;
        let path = format!("{cell_path}/{}", b.template.name());
        strata_stage_creatures::placement(&w, &path, layer, (spot, None), &b.creature, animation)?;
    }
    studio_ground(&w, (columns.max(rows) as f32 + 2.0) * cell * 40.0)?;
    // From higher than for plants: the rows behind stay as large as the front one.
    studio_view(&w, (columns as f32 * cell, rows as f32 * cell), tallest, req.resolution, 50.0)?;
    w.save().map_err(fail)?;
    let range = (frames.0 as f64, frames.1 as f64);
    strata_usd::write_root(&req.out.join("scene.usda"), &[STUDIO.to_owned()], 24.0, range, Some(SETTINGS))
        .map_err(fail)?;
    Ok(made)
}
