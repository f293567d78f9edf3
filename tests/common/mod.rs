//! What the end-to-end tests share. Each test binary includes this module and uses only
//! some of it.
#![allow(dead_code)]

use std::collections::BTreeMap;
use std::path::Path;

/// Every layer file of a scene's stack (root, user layer, stage layers, asset layers, the
/// creatures' assets) by its path relative to the scene folder.
pub fn layer_files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut files = BTreeMap::new();
    for sub in ["", "layers", "assets", "assets/creatures"] {
        let Ok(entries) = std::fs::read_dir(dir.join(sub)) else { continue };
        for entry in entries.flatten() {
            let name = entry.file_name().to_string_lossy().into_owned();
            if name.ends_with(".usda") || name.ends_with(".usdc") {
                let rel = if sub.is_empty() { name } else { format!("{sub}/{name}") };
                files.insert(rel, std::fs::read(entry.path()).unwrap());
            }
        }
    }
    files
}

/// A ground-truth `objects.json`, parsed.
pub fn gt_objects(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Every object's id by its prim path (one entry a path: meant for scenes without instancers).
pub fn ids_by_prim(objects: &serde_json::Value) -> BTreeMap<String, f64> {
    objects["objects"]
        .as_array()
        .expect("an objects list")
        .iter()
        .map(|o| (o["prim_path"].as_str().unwrap().to_owned(), o["id"].as_f64().unwrap()))
        .collect()
}
