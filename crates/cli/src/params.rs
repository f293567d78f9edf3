//! `strata params [GENERATOR]`: generators' named parameters with their values in a biome and
//! their allowed ranges; a creature template's genome parameters at their defaults.

use std::process::ExitCode;

use strata_core::preset::describe;

use crate::Failure;

#[derive(clap::Args)]
pub(crate) struct Args {
    generator: Option<String>,
    #[arg(long, default_value = "plain")]
    biome: String,
}

pub(crate) fn run(args: Args) -> Result<ExitCode, Failure> {
    let Args { generator, biome } = args;
    if let Some(g) = generator.as_deref().and_then(|g| strata_stage_scatter::find(g).ok()) {
        println!("{} (class {}): {}", g.name(), g.class(), g.description());
        for p in describe(g.params()) {
            println!("{:<40} {:>10}  [{}]  {}", format!("{}.{}", g.name(), p.path), p.value, p.range, p.doc);
        }
    }
    // Every creature template's genome parameters at their defaults (`creatures`: all).
    let templates = generator.as_deref().and_then(crate::creature_studio::templates).unwrap_or_default();
    for t in &templates {
        let defaults = strata_creatures::TemplateParams::defaults(*t);
        for p in describe(&defaults) {
            let path = format!("templates.{t}.{}", p.path);
            println!("{path:<40} {:>10}  [{}]  {}", p.value, p.range, p.doc);
        }
    }
    let preset = strata_biomes::load(&biome).map_err(|e| Failure(e.to_string(), 2))?;
    let all = describe(&preset);
    let chosen: Vec<_> = match &generator {
        None => all.iter().collect(),
        Some(g) => all.iter().filter(|p| p.path.split('.').any(|s| s == g)).collect(),
    };
    let catalogued = generator.as_deref().is_some_and(|g| strata_stage_scatter::find(g).is_ok());
    if chosen.is_empty() && !catalogued && templates.is_empty() {
        let names: Vec<&str> = strata_stage_scatter::catalogue().iter().map(|g| g.name()).collect();
        let g = generator.unwrap_or_default();
        return Err(Failure(format!("unknown generator `{g}` (one of {})", names.join(", ")), 2));
    }
    for p in chosen {
        println!("{:<40} {:>10}  [{}]  {}", p.path, p.value, p.range, p.doc);
    }
    Ok(ExitCode::SUCCESS)
}
