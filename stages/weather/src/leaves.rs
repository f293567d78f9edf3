//! Windy leaves: one `UsdGeom.PointInstancer` of a few dry leaves, each instance tumbling
//! and falling at every frame (the weather crate's orientations), so any renderer draws them
//! as real leaf surfaces.

use std::path::Path;

use glam::Vec3;
use strata_core::Seed;
use strata_materials::{Material, ParamValue};
use strata_pipeline::looks::{BakeStats, LookOptions, write_look};
use strata_plants::Detail;
use strata_plants::leaves::{LeafForm, LeafShape, leaf, leaf_color};
use strata_usd::{InstancesSample, LayerWriter};
use strata_weather::precipitation::Frame;

/// The prototypes: shapes and how far each has turned from summer green (0) to autumn red (1).
const LEAVES: [(LeafShape, f32); 4] =
    [(LeafShape::Ovate, 0.45), (LeafShape::Serrated, 0.7), (LeafShape::Maple, 0.85), (LeafShape::Ovate, 0.95)];

/// Leaf looks live beside the weather, not in the terrain's Looks.
const LOOKS_PATH: &str = "/World/Weather/Looks";

/// Where the leaves' textures go: the scene folder and this layer's path within it.
pub struct LayerFiles<'a> {
    pub scene_dir: &'a Path,
    pub layer_file: &'a Path,
}

/// One prototype: a leaf whose largest side is one metre, centred on the origin so it tumbles
/// about its middle (an instance's scale is then its particle's width).
fn prototype(shape: LeafShape, seed: Seed) -> strata_mesh::TriMesh {
    let form = LeafForm { shape, length: 1.0, fold: 0.25, curl: 0.3, detail: Detail::Near };
    let mut mesh = leaf(&form, &mut seed.rng());
    if let Some((lo, hi)) = mesh.bounds() {
        let (centre, side) = (0.5 * (lo + hi), (hi - lo).max_element());
        for p in &mut mesh.positions {
            *p = (*p - centre) / side;
        }
    }
    mesh.compute_normals();
    mesh
}

fn leaf_material(autumn: f32, shape: LeafShape, seed: Seed) -> Result<Material, String> {
    let family = strata_materials::find("leaf")?;
    let given = [
        ("baseColor", ParamValue::Color(leaf_color(shape, autumn))),
        // Dry leaves: matte, and less light through than a living blade.
        ("roughness", ParamValue::Number(0.7)),
        ("translucency", ParamValue::Number(0.25)),
    ];
    let given: Vec<_> = given.into_iter().filter(|(n, _)| family.param(n).is_some()).collect();
    Material::with_values(family, &given, seed)
}

/// Authors the instancer at `path` with its prototypes, their materials and one sample per
/// frame. A leaf's prototype follows from its id, so it keeps its shape while it lives.
pub fn author(
    w: &LayerWriter,
    files: &LayerFiles,
    path: &str,
    frames: &[(f64, &Frame)],
    seed: Seed,
) -> Result<(), String> {
    let usd = |e: strata_usd::UsdError| e.to_string();
    w.define(&format!("{path}/Prototypes"), "Scope", None).map_err(usd)?;
    w.define(LOOKS_PATH, "Scope", None).map_err(usd)?;
    let mut stats = BakeStats::default();
    let mut prototypes = Vec::new();
    for (k, &(shape, autumn)) in LEAVES.iter().enumerate() {
        let name = format!("Leaf_{k}");
        let mesh_path = format!("{path}/Prototypes/{name}");
        let mut mesh = prototype(shape, seed.child("leaf").index(k as u64));
        mesh.uvs = mesh.positions.iter().map(|p| p.truncate()).collect();
        w.mesh(&mesh_path, &mesh).map_err(usd)?;
        w.double_sided(&mesh_path).map_err(usd)?;
        let look = format!("{LOOKS_PATH}/{name}");
        let material = leaf_material(autumn, shape, seed.child("material").index(k as u64))?;
        write_look(files.scene_dir, w, files.layer_file, &look, &material, &LookOptions::default(), &mut stats)?;
        w.bind_material(&mesh_path, &look).map_err(usd)?;
        prototypes.push(mesh_path);
    }

    struct Arrays {
        ids: Vec<i64>,
        proto: Vec<i32>,
        scales: Vec<Vec3>,
    }
    let arrays: Vec<Arrays> = frames
        .iter()
        .map(|(_, f)| Arrays {
            ids: f.ids.iter().map(|&id| id as i64).collect(),
            proto: f.ids.iter().map(|&id| (id % LEAVES.len() as u64) as i32).collect(),
            scales: f.widths.iter().map(|&w| Vec3::splat(w)).collect(),
        })
        .collect();
    let samples: Vec<InstancesSample> = frames
        .iter()
        .zip(&arrays)
        .map(|(&(time, f), a)| InstancesSample {
            time,
            proto_indices: &a.proto,
            positions: &f.positions,
            orientations: &f.orientations,
            scales: &a.scales,
            velocities: &f.velocities,
            ids: &a.ids,
        })
        .collect();
    w.point_instancer_samples(path, &prototypes, &samples).map_err(usd)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prototypes_are_a_metre_across_about_their_middle() {
        for (k, &(shape, _)) in LEAVES.iter().enumerate() {
            let mesh = prototype(shape, Seed(k as u64));
            let (lo, hi) = mesh.bounds().expect("a leaf has vertices");
            assert!(((hi - lo).max_element() - 1.0).abs() < 1e-5, "{shape:?} spans {lo} .. {hi}");
            assert!((lo + hi).length() < 1e-5, "{shape:?} is centred: {lo} .. {hi}");
            assert!(mesh.check().is_ok(), "{shape:?}: {:?}", mesh.check());
        }
    }
}
