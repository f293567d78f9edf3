//! `strata diff A B`: what changed between two scene folders, layer by layer and spec by spec,
//! with arrays summarised; or, with `--text`, the unified diff of every layer's text.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use serde::Serialize;
use strata_core::digest::Digest;
use strata_pipeline::{Manifest, contract};
use strata_usd::{Change, FieldChange, LayerDiff};

use crate::{Failure, check_stack, emit};

#[derive(clap::Args)]
pub(crate) struct Args {
    a: PathBuf,
    b: PathBuf,
    /// The unified diff of every layer's text instead (large for big layers).
    #[arg(long, conflicts_with_all = ["json", "tolerance"])]
    text: bool,
    /// The diff as JSON, for tools.
    #[arg(long)]
    json: bool,
    /// Floats closer than this count as equal.
    #[arg(long, default_value_t = 0.0, value_parser = parse_tolerance)]
    tolerance: f64,
}

pub(crate) fn run(args: Args) -> Result<ExitCode, Failure> {
    let Args { a, b, text, json, tolerance } = args;
    // Errors exit 2, as diff's do: 1 means "different".
    let fail = |e: String| Failure(e, 2);
    for dir in [&a, &b] {
        if !dir.join(&contract().root).is_file() {
            return Err(fail(format!("{}: not a scene folder (no {})", dir.display(), contract().root)));
        }
        check_stack(&dir.join(&contract().root)).map_err(|Failure(e, _)| fail(e))?;
    }
    let different = if text {
        let out = text_diff(&a, &b).map_err(|e| fail(e.to_string()))?;
        emit(&out)?;
        !out.is_empty()
    } else {
        let d = diff_scenes(&a, &b, tolerance).map_err(fail)?;
        let out =
            if json { serde_json::to_string_pretty(&d).map_err(|e| fail(e.to_string()))? + "\n" } else { to_text(&d) };
        emit(&out)?;
        !d.is_empty()
    };
    Ok(if different { ExitCode::from(1) } else { ExitCode::SUCCESS })
}

fn parse_tolerance(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(t) if t.is_finite() && t >= 0.0 => Ok(t),
        _ => Err(format!("`{text}` is not a tolerance (a number >= 0)")),
    }
}

/// How much the text shows before it counts the rest: layers in full (the stack's own layers
/// come first, then assets), changed prims per layer, changed fields per prim, changed
/// elements per array. A seed-against-seed diff then stays a few pages; `--json` has it all.
const LAYERS_SHOWN: usize = 8;
const PRIMS_SHOWN: usize = 10;
const FIELDS_SHOWN: usize = 8;
const ELEMENTS_SHOWN: usize = 3;

#[derive(Debug, Serialize)]
pub struct SceneDiff {
    pub a: PathBuf,
    pub b: PathBuf,
    /// (seed, biome) of each side, from its manifest.
    pub scenes: [(Option<u64>, String); 2],
    /// Stages whose inputs differ (from the manifests' input digests).
    pub stages: Vec<String>,
    /// Generators whose output differs, with how many of their prims changed.
    pub generators: BTreeMap<String, usize>,
    pub layers: Vec<LayerEntry>,
    /// The composed values of the properties that the user's layer changes: an override's
    /// effect as renderers see it (which boulder moved, from where to where).
    pub composed: Vec<FieldChange>,
    /// Other files (textures) added, removed or changed.
    pub files: Vec<(String, &'static str)>,
}

#[derive(Debug, Serialize)]
pub struct LayerEntry {
    pub file: String,
    /// `added`, `removed` or `changed`.
    pub status: &'static str,
    pub diff: LayerDiff,
}

impl SceneDiff {
    pub fn is_empty(&self) -> bool {
        self.layers.is_empty() && self.files.is_empty()
    }
}

/// The scene folder's files that a diff compares, relative to it: the root layer, every layer
/// and asset, and their textures.
fn scene_files(dir: &Path) -> BTreeSet<String> {
    let mut files = BTreeSet::from([contract().root.clone()]);
    for sub in [".", "layers", "assets", "textures"] {
        let Ok(entries) = std::fs::read_dir(dir.join(sub)) else { continue };
        for entry in entries.flatten() {
            let name = entry.file_name().to_string_lossy().into_owned();
            let listed = if sub == "textures" { !name.starts_with('.') } else { is_layer(&name) };
            if listed && entry.path().is_file() {
                files.insert(if sub == "." { name } else { format!("{sub}/{name}") });
            }
        }
    }
    files
}

fn is_layer(name: &str) -> bool {
    !name.starts_with('.') && (name.ends_with(".usda") || name.ends_with(".usdc"))
}

fn same_bytes(a: &Path, b: &Path) -> std::io::Result<bool> {
    Ok(std::fs::metadata(a)?.len() == std::fs::metadata(b)?.len() && Digest::of_file(a)? == Digest::of_file(b)?)
}

/// Compares two scene folders. Byte-identical files are not opened.
pub fn diff_scenes(a: &Path, b: &Path, tolerance: f64) -> Result<SceneDiff, String> {
    let manifests = [a, b].map(|d| Manifest::load_or_default(&d.join("manifest.json")));
    let scenes = [0, 1].map(|i| {
        let m = &manifests[i];
        (if m.stages.is_empty() { None } else { Some(m.seed) }, m.biome.clone())
    });
    let stage_names: BTreeSet<&String> = manifests.iter().flat_map(|m| m.stages.keys()).collect();
    let stages = stage_names
        .into_iter()
        .filter(|s| {
            let digest = |m: &Manifest| m.stages.get(*s).map(|r| r.input_digest.clone());
            digest(&manifests[0]) != digest(&manifests[1])
        })
        .cloned()
        .collect();

    let mut out = SceneDiff {
        a: a.to_owned(),
        b: b.to_owned(),
        scenes,
        stages,
        generators: BTreeMap::new(),
        layers: Vec::new(),
        composed: Vec::new(),
        files: Vec::new(),
    };
    let files: BTreeSet<String> = scene_files(a).into_iter().chain(scene_files(b)).collect();
    for file in files {
        let (pa, pb) = (a.join(&file), b.join(&file));
        let (in_a, in_b) = (pa.is_file(), pb.is_file());
        let status = match (in_a, in_b) {
            (true, false) => "removed",
            (false, true) => "added",
            _ if same_bytes(&pa, &pb).map_err(|e| format!("{file}: {e}"))? => continue,
            _ => "changed",
        };
        if !is_layer(&file) {
            out.files.push((file, status));
            continue;
        }
        let diff = strata_usd::diff_layers(in_a.then_some(pa.as_path()), in_b.then_some(pb.as_path()), tolerance)
            .map_err(|e| e.to_string())?;
        if status == "changed" && diff.is_empty() {
            continue; // the bytes differ, the content does not (or only within the tolerance)
        }
        let generators = diff.added.iter().chain(&diff.removed).map(|p| &p.generator);
        for g in generators.chain(diff.changed.iter().map(|p| &p.generator)).filter(|g| !g.is_empty()) {
            *out.generators.entry(g.clone()).or_default() += 1;
        }
        out.layers.push(LayerEntry { file, status, diff });
    }
    let overridden = overridden_properties(&out.layers);
    if !overridden.is_empty() {
        let root = &contract().root;
        out.composed = strata_usd::diff_composed(&a.join(root), &b.join(root), &overridden, tolerance)
            .map_err(|e| e.to_string())?;
    }
    Ok(out)
}

/// The properties (`/prim.name`) whose values the user's layer adds or changes.
fn overridden_properties(layers: &[LayerEntry]) -> Vec<String> {
    let user = &contract().user_layer().file;
    let Some(layer) = layers.iter().find(|l| &l.file == user) else { return Vec::new() };
    let prims = layer.diff.added.iter().map(|p| (&p.path, &p.fields));
    let prims = prims.chain(layer.diff.changed.iter().map(|p| (&p.path, &p.fields)));
    let mut out = BTreeSet::new();
    for (path, fields) in prims {
        for f in fields.iter().filter(|f| !f.name.contains(['[', ' '])) {
            let name = f.name.strip_suffix(".timeSamples").unwrap_or(&f.name);
            if !matches!(f.change, Change::Removed(_)) && !name.ends_with(".targets") && !name.ends_with(".connect") {
                out.insert(format!("{path}.{name}"));
            }
        }
    }
    out.into_iter().collect()
}

/// The diff as a person reads it: what the scenes are, which stages and generators differ,
/// then per layer the prims added, removed and changed, a line per changed field.
pub fn to_text(d: &SceneDiff) -> String {
    let mut s = String::new();
    let scene = |(seed, biome): &(Option<u64>, String)| match seed {
        Some(seed) => format!("seed {seed}, {biome}"),
        None => "no manifest".to_owned(),
    };
    let _ = writeln!(s, "--- {} ({})", d.a.display(), scene(&d.scenes[0]));
    let _ = writeln!(s, "+++ {} ({})", d.b.display(), scene(&d.scenes[1]));
    if d.is_empty() {
        let _ = writeln!(s, "equal");
        return s;
    }
    if !d.stages.is_empty() {
        let _ = writeln!(s, "stages with other inputs: {}", d.stages.join(", "));
    }
    if !d.generators.is_empty() {
        let list: Vec<String> = d.generators.iter().map(|(g, n)| format!("{g} ({n})")).collect();
        let _ = writeln!(s, "generators with other output (prims): {}", list.join(", "));
    }
    if !d.composed.is_empty() {
        let _ = writeln!(s, "composed values the overrides change:");
        for field in &d.composed {
            write_field(&mut s, "  ", field);
        }
    }
    // The stack's layers before the assets they reference.
    let mut layers: Vec<&LayerEntry> = d.layers.iter().collect();
    layers.sort_by_key(|l| (l.file.starts_with("assets/"), l.file.clone()));
    for layer in layers.iter().take(LAYERS_SHOWN) {
        write_layer(&mut s, layer);
    }
    for layer in layers.iter().skip(LAYERS_SHOWN) {
        let diff = &layer.diff;
        let _ = writeln!(
            s,
            "{}: {} ({} prims added, {} removed, {} changed{})",
            layer.file,
            layer.status,
            diff.added.len(),
            diff.removed.len(),
            diff.changed.len(),
            field_counts(&diff.changed)
        );
    }
    for (file, status) in &d.files {
        let _ = writeln!(s, "{file}: {status}");
    }
    s
}

fn write_layer(s: &mut String, layer: &LayerEntry) {
    let diff = &layer.diff;
    if layer.status != "changed" {
        let prims = diff.added.len() + diff.removed.len();
        let _ = writeln!(s, "{}: {} ({prims} prims)", layer.file, layer.status);
        return;
    }
    let _ = writeln!(s, "{}", layer.file);
    for field in &diff.metadata {
        write_field(s, "    ", field);
    }
    let entries = diff.added.iter().map(|p| ('+', p)).chain(diff.removed.iter().map(|p| ('-', p)));
    let (mut hidden_added, mut hidden_removed) = (0, 0);
    for (k, (sign, prim)) in entries.enumerate() {
        if k >= PRIMS_SHOWN {
            *(if sign == '+' { &mut hidden_added } else { &mut hidden_removed }) += 1;
            continue;
        }
        let type_name = if prim.type_name.is_empty() { "over" } else { &prim.type_name };
        let _ = writeln!(s, "  {sign} {} ({type_name})", prim.path);
        for field in prim.fields.iter().take(FIELDS_SHOWN) {
            write_field(s, "      ", field);
        }
    }
    let room = PRIMS_SHOWN.saturating_sub(diff.added.len() + diff.removed.len());
    for prim in diff.changed.iter().take(room) {
        let _ = writeln!(s, "  ~ {}", prim.path);
        for field in prim.fields.iter().take(FIELDS_SHOWN) {
            write_field(s, "      ", field);
        }
        if prim.fields.len() > FIELDS_SHOWN {
            let _ = writeln!(s, "      ... {} more fields", prim.fields.len() - FIELDS_SHOWN);
        }
    }
    let hidden_changed = &diff.changed[room.min(diff.changed.len())..];
    if hidden_added + hidden_removed + hidden_changed.len() > 0 {
        let _ = writeln!(
            s,
            "  ... and {hidden_added} more added, {hidden_removed} more removed, {} more changed{}",
            hidden_changed.len(),
            field_counts(hidden_changed)
        );
    }
}

/// The fields most often changed among `prims`, with counts: what a summarised part of a diff
/// changed, so that the size stays bounded and nothing goes unsaid.
fn field_counts(prims: &[strata_usd::PrimChange]) -> String {
    let mut names: BTreeMap<&str, usize> = BTreeMap::new();
    for f in prims.iter().flat_map(|p| &p.fields) {
        *names.entry(f.name.as_str()).or_default() += 1;
    }
    let mut names: Vec<(&str, usize)> = names.into_iter().collect();
    names.sort_by(|x, y| y.1.cmp(&x.1).then(x.0.cmp(y.0)));
    let top: Vec<String> = names.iter().take(5).map(|(n, c)| format!("{n} x{c}")).collect();
    if top.is_empty() { String::new() } else { format!("; fields: {}", top.join(", ")) }
}

fn write_field(s: &mut String, indent: &str, field: &FieldChange) {
    let _ = writeln!(s, "{indent}{}: {}", field.name, describe(&field.change));
}

fn describe(change: &Change) -> String {
    match change {
        Change::Added(v) => format!("added {v}"),
        Change::Removed(v) => format!("removed (was {v})"),
        Change::Value { old, new } => format!("{old} -> {new}"),
        Change::Array(a) => {
            let mut text = if a.old_len == a.new_len {
                format!("{}[{}]: {} changed", a.type_name, a.new_len, a.changed)
            } else {
                format!(
                    "{}[{} -> {}]: {} of the first {} changed",
                    a.type_name,
                    a.old_len,
                    a.new_len,
                    a.changed,
                    a.old_len.min(a.new_len)
                )
            };
            if let Some(largest) = a.largest.filter(|_| a.changed > 0) {
                let _ = write!(text, ", largest {largest:.6}");
            }
            let first: Vec<String> =
                a.first.iter().take(ELEMENTS_SHOWN).map(|(i, old, new)| format!("[{i}] {old} -> {new}")).collect();
            if !first.is_empty() {
                let _ = write!(text, "; {}", first.join(", "));
            }
            if a.changed > first.len() {
                text += ", ...";
            }
            text
        }
        Change::Samples(t) => {
            let mut text = format!("{} samples", t.times);
            let list = |v: &[f64]| v.iter().map(|t| format!("{t}")).collect::<Vec<_>>().join(", ");
            for (label, times) in [("added at", &t.added), ("removed at", &t.removed)] {
                if !times.is_empty() {
                    let _ = write!(text, ", {label} {}", list(times));
                }
            }
            if t.changed_count > 0 {
                let _ = write!(text, ", {} changed (at {})", t.changed_count, list(&t.changed));
            }
            if let Some(first) = &t.first {
                let _ = write!(text, "; first: {}", describe(first));
            }
            text
        }
    }
}

/// Today's unified diff of every layer's text, in a fixed order.
pub fn text_diff(a: &Path, b: &Path) -> Result<String, strata_usd::UsdError> {
    let files: BTreeSet<String> = scene_files(a).into_iter().chain(scene_files(b)).filter(|f| is_layer(f)).collect();
    let mut out = String::new();
    for file in files {
        let text = |dir: &Path| -> Result<String, strata_usd::UsdError> {
            let path = dir.join(&file);
            Ok(if path.exists() { strata_usd::cat(&path)? } else { String::new() })
        };
        let label = |dir: &Path| dir.join(&file).display().to_string();
        out += &strata_usd::diff_text(&label(a), &text(a)?, &label(b), &text(b)?)?;
    }
    Ok(out)
}
