//! `strata materials`: the library's families with their parameters, and with `--sheet` a
//! contact sheet of every family, each on a tile of ground under the studio's sun and sky.
//! Each tile's mesh spans the size a family is seen at (1.6 m of terrain, 60 cm of rock,
//! 25 cm of a plant, a creature's skin or sea life) in its own coordinates, the graph's
//! object space, scaled to one size on the sheet; it carries the family's relief as geometry
//! where it has one, like the terrain.

use std::fmt::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use glam::{DVec3, Vec3};
use strata_core::Seed;
use strata_materials::{Family, Group, Material, ParamValue, catalogue};
use strata_pipeline::looks::{BakeStats, LookOptions, write_look};
use strata_usd::{LayerWriter, Xform};

use crate::asset::{SETTINGS, STUDIO, studio_ground, studio_view};
use crate::render::studio_render;
use crate::{Failure, parse_resolution};

#[derive(clap::Args)]
pub(crate) struct Args {
    family: Option<String>,
    #[arg(long)]
    sheet: Option<PathBuf>,
    /// Contact sheet size WxH.
    #[arg(long, value_parser = parse_resolution, default_value = "1600x900")]
    resolution: (u32, u32),
    /// Cycles samples per pixel for the sheet.
    #[arg(long, default_value_t = 64, value_parser = clap::value_parser!(u32).range(1..=65536))]
    samples: u32,
    /// Denoise the sheet with OpenImageDenoise.
    #[arg(long)]
    denoise: bool,
}

pub(crate) fn run(args: Args) -> Result<ExitCode, Failure> {
    let Some(out) = args.sheet else {
        print!("{}", list(args.family.as_deref()).map_err(|e| Failure(e, 2))?);
        return Ok(ExitCode::SUCCESS);
    };
    let stats = write_sheet(&out, args.resolution).map_err(|e| Failure(e, 1))?;
    println!("baked     {} materials in {:.2} s ({} reused)", stats.baked, stats.seconds, stats.reused);
    strata_render::render(&out, &studio_render(args.samples, args.resolution, args.denoise))?;
    let png = out.join("materials.png");
    std::fs::copy(out.join("render/preview.png"), &png)?;
    println!("sheet     {}", png.display());
    Ok(ExitCode::SUCCESS)
}

/// The listing: every family (or the one named) with its group, whether it displaces geometry
/// or only bumps, its tile, and each parameter's default, range, variation per seed and
/// meaning.
pub fn list(only: Option<&str>) -> Result<String, String> {
    let families: Vec<&Family> = match only {
        Some(name) => vec![strata_materials::find(name)?],
        None => catalogue().iter().collect(),
    };
    let mut out = String::new();
    for f in families {
        let relief = if f.displaces() { "displaces geometry" } else { "bump only" };
        let _ = writeln!(out, "{} ({}, {relief}, tile {} m): {}", f.name, f.group.name(), f.tile, f.doc);
        for p in &f.params {
            let value = match p.default {
                ParamValue::Number(v) => format!("{v}"),
                ParamValue::Color(c) => format!("[{}, {}, {}]", c.x, c.y, c.z),
            };
            let (lo, hi) = p.range;
            let vary = format!("+-{:.0}%", 100.0 * p.jitter);
            let _ = writeln!(out, "  {:<20} {:>22}  [{lo} ..= {hi}]  {vary:>6}  {}", p.name, value, p.doc);
        }
    }
    Ok(out)
}

/// Cells along a tile's side, and its size on the sheet (m).
const TILE_CELLS: u32 = 96;
const TILE_SIZE: f32 = 1.6;

/// How much of a family one tile shows, m.
fn sample_size(group: Group) -> f32 {
    match group {
        Group::Terrain => 1.6,
        Group::Rock => 0.6,
        Group::Plant | Group::Creature | Group::Marine => 0.25,
    }
}

/// Writes the contact sheet's scene into `out`: one tile per family, in catalogue order, rows
/// from the back (north) to the front, left to right.
pub fn write_sheet(out: &Path, resolution: (u32, u32)) -> Result<BakeStats, String> {
    let fail = |e: strata_usd::UsdError| e.to_string();
    let families = catalogue();
    let columns = 8usize;
    let rows = families.len().div_ceil(columns);
    let pitch = TILE_SIZE * 1.12;
    let w = LayerWriter::new(&out.join(STUDIO), 24.0).map_err(fail)?;
    w.define("/World", "Xform", None).map_err(fail)?;
    w.define("/World/Tiles", "Xform", None).map_err(fail)?;
    studio_ground(&w, columns as f32 * pitch * 40.0)?;
    let mut stats = BakeStats::default();
    for (k, f) in families.iter().enumerate() {
        let (col, row) = (k % columns, rows - 1 - k / columns);
        let centre = DVec3::new(
            f64::from((col as f32 - 0.5 * (columns - 1) as f32) * pitch),
            f64::from((row as f32 - 0.5 * (rows - 1) as f32) * pitch),
            // Above the ground, so that deep relief never dips through it.
            0.15,
        );
        let material = Material::with_values(f, &[], Seed(1).child(f.name))?;
        let size = sample_size(f.group);
        let mut tile =
            strata_mesh::height_grid((-0.5 * size, -0.5 * size), (size, size), (TILE_CELLS, TILE_CELLS), |_, _| 0.0);
        tile.compute_normals();
        let relief: Vec<f32> = tile.positions.iter().map(|p| material.displacement(*p, 1.0)).collect();
        for (p, d) in tile.positions.iter_mut().zip(&relief) {
            *p += Vec3::Z * *d;
        }
        tile.compute_normals();
        tile.uvs = tile.positions.iter().map(|p| p.truncate()).collect();
        let relief_primvar = f.displaces().then(|| "relief".to_owned());
        if relief_primvar.is_some() {
            tile.attributes.push(("relief".into(), relief));
        }
        let (mesh, look) = (format!("/World/Tiles/{}", f.name), format!("/World/Looks/{}", f.name));
        w.mesh(&mesh, &tile).map_err(fail)?;
        let scale = Some(Vec3::splat(TILE_SIZE / size));
        w.xform(&mesh, &Xform { translate: centre, rotate_xyz_deg: Vec3::ZERO, scale }).map_err(fail)?;
        w.semantic_label(&mesh, f.group.name()).map_err(fail)?;
        let options = LookOptions { relief_primvar, ..LookOptions::default() };
        write_look(out, &w, Path::new(STUDIO), &look, &material, &options, &mut stats)?;
        w.bind_material(&mesh, &look).map_err(fail)?;
    }
    let span = (columns as f32 * pitch, rows as f32 * pitch);
    studio_view(&w, span, 0.1, resolution, 55.0)?;
    w.save().map_err(fail)?;
    strata_usd::write_root(&out.join("scene.usda"), &[STUDIO.to_owned()], 24.0, (0.0, 0.0), Some(SETTINGS))
        .map_err(fail)?;
    Ok(stats)
}
