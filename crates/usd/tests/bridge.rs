//! The typed bridge's other side: every Python function the Rust side calls by name exists in
//! `python/strata_usd.py` (module functions through `m.getattr`, the layer writer's methods
//! through `LayerWriter::call`), so a renamed or removed Python function fails here rather
//! than in a user's run.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

fn crate_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Every string literal that follows `prefix` in the crate's Rust sources.
fn names_after(prefix: &str) -> BTreeSet<String> {
    let mut names = BTreeSet::new();
    for entry in std::fs::read_dir(crate_dir().join("src")).unwrap().flatten() {
        let text = std::fs::read_to_string(entry.path()).unwrap();
        for (at, _) in text.match_indices(prefix) {
            let rest = &text[at + prefix.len()..];
            if let Some(end) = rest.find('"') {
                names.insert(rest[..end].to_owned());
            }
        }
    }
    names
}

/// The names among `names` that `owner` (a Python expression over the module `s`) lacks as a
/// callable.
fn missing(owner: &str, names: &BTreeSet<String>) -> Vec<String> {
    let python = crate_dir().join("../../.venv/bin/python");
    let list: Vec<String> = names.iter().map(|n| format!("{n:?}")).collect();
    let script = format!(
        "import sys\nsys.path.insert(0, {:?})\nimport strata_usd as s\nowner = {owner}\n\
         print('\\n'.join(n for n in [{}] if not callable(getattr(owner, n, None))))",
        crate_dir().join("python").display().to_string(),
        list.join(", ")
    );
    let out = Command::new(&python)
        .args(["-c", &script])
        .env("PXR_PLUGINPATH_NAME", crate_dir().join("../../schemas"))
        .output()
        .unwrap_or_else(|e| panic!("{}: {e}", python.display()));
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap().lines().filter(|l| !l.is_empty()).map(str::to_owned).collect()
}

#[test]
fn every_python_function_rust_calls_exists() {
    let module = names_after("m.getattr(\"");
    let writer = names_after("self.call(\"");
    // The bridge is wide: a scan that found only a few names would be a broken scan.
    assert!(module.len() >= 20 && module.contains("open_stage") && module.contains("write_root"), "{module:?}");
    assert!(writer.len() >= 20 && writer.contains("mesh") && writer.contains("save"), "{writer:?}");
    assert_eq!(missing("s", &module), Vec::<String>::new(), "module functions Rust calls");
    assert_eq!(missing("s.LayerWriter", &writer), Vec::<String>::new(), "LayerWriter methods Rust calls");
    // And the check itself can fail: a name the module does not have is reported.
    let bogus: BTreeSet<String> = ["no_such_function".to_owned()].into();
    assert_eq!(missing("s", &bogus), vec!["no_such_function".to_owned()]);
    assert!(Path::new(&crate_dir().join("python/strata_usd.py")).is_file());
}
