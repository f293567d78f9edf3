//! One prototype as its own asset layer: the plant's parts as meshes, each bound to a
//! material that every renderer reads (UsdPreviewSurface, tinted by the mesh's vertex
//! colours) and that names its procedural family for Strata's render side (StrataMaterialAPI).

use strata_core::Seed;
use strata_pipeline::provenance;
use strata_plants::{Plant, PlantGenerator};
use strata_usd::{LayerWriter, PreviewMaterial, UsdError, Value};

/// Writes `plant` into `w` under a root prim named after the generator (the default prim,
/// so a reference needs no prim path), with its class and provenance.
pub fn write_plant_asset(w: &LayerWriter, g: &dyn PlantGenerator, plant: &Plant, seed: Seed) -> Result<(), UsdError> {
    let root = format!("/{}", g.name());
    w.define(&root, "Xform", Some("component"))?;
    w.set_default_prim(g.name())?;
    w.semantic_label(&root, g.class())?;
    provenance(w, &root, g.name(), 1, seed, g.params())?;
    w.define(&format!("{root}/Looks"), "Scope", None)?;
    for (k, part) in plant.parts.iter().enumerate() {
        let mesh_path = format!("{root}/{}", part.name);
        w.mesh(&mesh_path, &part.mesh)?;
        if part.double_sided {
            w.double_sided(&mesh_path)?;
        }
        let m = &part.material;
        let look = format!("{root}/Looks/{}", part.name);
        let preview = PreviewMaterial {
            diffuse: m.base_color,
            roughness: m.roughness,
            metallic: 0.0,
            color_primvar: (!part.mesh.colors.is_empty()).then(|| "displayColor".to_owned()),
        };
        w.preview_material(&look, &preview)?;
        let mut family = vec![
            ("strata:material:family".to_owned(), Value::Token(m.family.to_owned())),
            ("strata:material:seed".to_owned(), Value::UInt64(seed.child("material").index(k as u64).0)),
            ("strata:material:params:baseColor".to_owned(), Value::Color3(m.base_color)),
            ("strata:material:params:roughness".to_owned(), Value::Float(m.roughness)),
            ("strata:material:params:translucency".to_owned(), Value::Float(m.translucency)),
        ];
        family.extend(m.params.iter().map(|(n, v)| (format!("strata:material:params:{n}"), Value::Float(*v))));
        w.apply_api(&look, "StrataMaterialAPI", &family, &[])?;
        w.bind_material(&mesh_path, &look)?;
    }
    Ok(())
}
