//! `strata bench materials`: the time to bake every material family's UsdPreviewSurface
//! textures (diffuse, roughness, normal) at a given size, all threads, and the baked mean
//! albedo beside the graph's own. The two agree except on thin parts (leaf, petal, moss, fin),
//! whose bake is the reflected share, (1 - translucency) of the albedo.

use std::path::{Path, PathBuf};
use std::time::Instant;

use strata_core::Seed;
use strata_materials::{Material, bake, catalogue};

use crate::write_atomic;

pub struct MaterialRow {
    pub family: &'static str,
    pub group: &'static str,
    pub seconds: f64,
    /// Mean linear albedo luminance of the bake and of the graph over one tile.
    pub baked_albedo: f32,
    pub graph_albedo: f32,
}

pub struct MaterialBench {
    pub rows: Vec<MaterialRow>,
    pub csv: PathBuf,
}

fn luminance(c: glam::Vec3) -> f32 {
    c.dot(glam::Vec3::new(0.2126, 0.7152, 0.0722))
}

/// Bakes every family at `size` texels (seed 1); writes `materials.csv` in `out`.
pub fn run(out: &Path, size: usize, log: &mut dyn FnMut(&str)) -> Result<MaterialBench, String> {
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let mut rows = Vec::new();
    for f in catalogue() {
        let m = Material::with_values(f, &[], Seed(1).child(f.name))?;
        let start = Instant::now();
        let baked = bake::bake(&m, size);
        let seconds = start.elapsed().as_secs_f64();
        let row = MaterialRow {
            family: f.name,
            group: f.group.name(),
            seconds,
            baked_albedo: luminance(baked.mean_color()),
            graph_albedo: luminance(m.mean_color()),
        };
        log(&format!(
            "{:<16} {:<9} {:>7.3} s   albedo baked {:.3}, graph {:.3}",
            row.family, row.group, row.seconds, row.baked_albedo, row.graph_albedo
        ));
        rows.push(row);
    }
    let csv = out.join("materials.csv");
    let mut text = format!("family,group,bake_seconds_{size},baked_albedo,graph_albedo\n");
    for r in &rows {
        text += &format!("{},{},{:.4},{:.4},{:.4}\n", r.family, r.group, r.seconds, r.baked_albedo, r.graph_albedo);
    }
    write_atomic(&csv, text.as_bytes())?;
    Ok(MaterialBench { rows, csv })
}
