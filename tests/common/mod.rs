//! What the end-to-end tests share.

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
