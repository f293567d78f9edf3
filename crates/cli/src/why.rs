//! `strata why PRIM[.PROPERTY] [DIR]`: where a value comes from, layer by layer, and which
//! generator with which parameters, seed and preset fields made it.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use strata_usd::{GeneratorInfo, PropertyOpinions, Why};

use crate::{Failure, check_stack, emit, stage_of};

#[derive(clap::Args)]
pub(crate) struct Args {
    /// A prim path, or a property as /World/Lights/Sun.inputs:intensity.
    target: String,
    /// A scene folder or a stage file.
    #[arg(default_value = ".")]
    dir: PathBuf,
    /// The instance with this id of the PointInstancer at TARGET.
    #[arg(long)]
    instance: Option<i64>,
    /// As JSON, for tools.
    #[arg(long)]
    json: bool,
}

pub(crate) fn run(args: Args) -> Result<ExitCode, Failure> {
    let (prim, property) = split_target(&args.target).map_err(|e| Failure(e, 2))?;
    let stage = stage_of(&args.dir);
    if !stage.is_file() {
        return Err(Failure(format!("{}: no such scene or stage", args.dir.display()), 2));
    }
    check_stack(&stage)?;
    let answer = strata_usd::why(&stage, prim, property, args.instance)?;
    let scene_dir = stage.parent().unwrap_or(Path::new("."));
    emit(&if args.json { serde_json::to_string_pretty(&answer)? + "\n" } else { to_text(&answer, scene_dir) })?;
    Ok(ExitCode::SUCCESS)
}

/// The preset a scene was generated from, copied into its folder by `strata generate`.
pub const PRESET_FILE: &str = "preset.toml";

/// Splits `/World/Lights/Sun.inputs:intensity` into the prim and the property. Prim names
/// cannot hold a dot, so the first dot after the last slash starts the property.
pub fn split_target(target: &str) -> Result<(&str, Option<&str>), String> {
    if !target.starts_with('/') {
        return Err(format!("`{target}` is not an absolute prim path (e.g. /World/Lights/Sun.inputs:intensity)"));
    }
    let last = target.rfind('/').unwrap_or(0);
    Ok(match target[last..].find('.') {
        Some(dot) => (&target[..last + dot], Some(&target[last + dot + 1..])),
        None => (target, None),
    })
}

pub fn to_text(why: &Why, scene_dir: &Path) -> String {
    let mut s = String::new();
    let preset = std::fs::read_to_string(scene_dir.join(PRESET_FILE)).ok().and_then(|t| t.parse::<toml::Table>().ok());
    match &why.property {
        Some(p) => {
            let _ = writeln!(s, "{}.{} = {}", why.prim, p.name, p.composed);
            write_opinions(&mut s, p, "  ", &why.prim);
        }
        None => {
            let _ = writeln!(s, "{} ({})", why.prim, if why.type_name.is_empty() { "no type" } else { &why.type_name });
        }
    }
    let specs: Vec<String> =
        why.specs.iter().map(|o| format!("{} in {}", o.specifier.to_lowercase(), o.layer)).collect();
    let _ = writeln!(s, "prim specs, strongest first: {}", specs.join(", "));
    if let Some(instance) = &why.instance {
        let _ = writeln!(s, "instance id {} (index {}) of {}", instance.id, instance.index, instance.prototype);
        for p in &instance.properties {
            let _ = writeln!(s, "  {} = {}", p.name, p.composed);
            write_opinions(&mut s, p, "    ", &why.prim);
        }
        if let Some(g) = &instance.prototype_generator {
            write_generator(&mut s, "prototype made by", g, preset.as_ref());
        }
    }
    match &why.generator {
        Some(g) => write_generator(&mut s, "made by", g, preset.as_ref()),
        None => {
            let _ = writeln!(s, "no generator: no StrataGeneratorAPI on the prim or above it");
        }
    }
    s
}

fn write_opinions(s: &mut String, p: &PropertyOpinions, indent: &str, prim: &str) {
    if p.opinions.is_empty() {
        let _ = writeln!(s, "{indent}no layer has an opinion: the value is the schema's fallback");
        return;
    }
    let _ = writeln!(s, "{indent}opinions, strongest first:");
    let width = p.opinions.iter().map(|o| o.layer.len()).max().unwrap_or(0);
    for o in &p.opinions {
        let mut value = o.value.clone().unwrap_or_else(|| "(no default)".to_owned());
        if let (Some(n), Some(first)) = (o.samples, &o.value_at_first_sample) {
            let _ = write!(value, "; {n} time samples, first {first}");
        }
        // An opinion from a referenced asset sits at another path in its layer.
        let at = if o.path == format!("{prim}.{}", p.name) { String::new() } else { format!(" (at {})", o.path) };
        let _ = writeln!(s, "{indent}  {:<width$}  {value}{at}", o.layer);
    }
}

fn write_generator(s: &mut String, label: &str, g: &GeneratorInfo, preset: Option<&toml::Table>) {
    let version = g.version.map_or(String::new(), |v| format!(" v{v}"));
    let seed = g.seed.map_or(String::new(), |v| format!(", seed {v}"));
    let _ = writeln!(s, "{label} {}{version}{seed} (StrataGeneratorAPI on {})", g.name, g.prim);
    if g.params.is_empty() {
        return;
    }
    let width = g.params.iter().map(|(n, _)| n.len()).max().unwrap_or(0);
    let value_width = g.params.iter().map(|(_, v)| v.len()).max().unwrap_or(0);
    for (name, value) in &g.params {
        let source = if g.preset.is_empty() {
            String::new()
        } else {
            let field = format!("{}.{name}", g.preset);
            match preset.map(|t| lookup(t, &field)) {
                Some(true) => format!("  {field}, set in {PRESET_FILE}"),
                Some(false) => format!("  {field}, default (not in {PRESET_FILE})"),
                None => format!("  {field}"),
            }
        };
        let _ = writeln!(s, "  {name:<width$} = {value:<value_width$}{source}");
        if s.ends_with(" \n") {
            // No preset field: no trailing padding.
            let trimmed = s.trim_end().len();
            s.truncate(trimmed);
            s.push('\n');
        }
    }
}

/// Whether the preset sets the dotted `field`.
fn lookup(table: &toml::Table, field: &str) -> bool {
    let mut parts = field.split('.');
    let mut node = parts.next().and_then(|p| table.get(p));
    for part in parts {
        node = node.and_then(|n| n.as_table()).and_then(|t| t.get(part));
    }
    node.is_some()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_target_splits_at_the_first_dot_of_its_last_name() {
        assert_eq!(
            split_target("/World/Lights/Sun.inputs:intensity").unwrap(),
            ("/World/Lights/Sun", Some("inputs:intensity"))
        );
        assert_eq!(split_target("/World/Scatter/boulder").unwrap(), ("/World/Scatter/boulder", None));
        assert_eq!(split_target("/World/A.b.c").unwrap(), ("/World/A", Some("b.c")));
        assert!(split_target("World/A").is_err());
    }

    #[test]
    fn lookup_follows_tables() {
        let t: toml::Table =
            "[lights]\nsun_intensity = 3.0\n[scatter.generators.boulder.shape]\ndetail = 4\n".parse().unwrap();
        assert!(lookup(&t, "lights.sun_intensity"));
        assert!(lookup(&t, "scatter.generators.boulder.shape.detail"));
        assert!(!lookup(&t, "lights.sun_angle_deg"));
        assert!(!lookup(&t, "scatter.generators.tree.min_distance"));
    }
}
