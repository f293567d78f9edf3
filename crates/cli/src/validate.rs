//! `strata validate`: UsdValidation over a scene's composed stage (or one layer), with
//! Strata's own checks: opinions without effect, and materials the library does not accept.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use crate::{Failure, stage_of};

#[derive(clap::Args)]
pub(crate) struct Args {
    path: PathBuf,
}

pub(crate) fn run(args: Args) -> Result<ExitCode, Failure> {
    let target = stage_of(&args.path);
    let ineffective = strata_usd::check_stack(&target)?;
    let mut findings = strata_usd::validate(&target)?;
    for message in ineffective {
        findings.push(strata_usd::Finding { severity: "Warn".into(), message });
    }
    for (prim, problem) in material_problems(&target)? {
        findings.push(strata_usd::Finding { severity: "Error".into(), message: format!("{prim}: {problem}") });
    }
    for f in &findings {
        println!("{}: {}", f.severity, f.message);
    }
    let errors = findings.iter().filter(|f| f.is_error()).count();
    if errors > 0 {
        return Err(Failure(format!("{}: {errors} validation error(s)", target.display()), 1));
    }
    println!("{}: valid ({} finding(s), no errors)", target.display(), findings.len());
    Ok(ExitCode::SUCCESS)
}

/// Materials whose authored family or parameters the library does not accept (a bad edit in
/// an override layer): (prim path, the field and what is wrong).
pub(crate) fn material_problems(stage: &Path) -> Result<Vec<(String, String)>, strata_usd::UsdError> {
    Ok(strata_usd::material_specs(stage)?
        .into_iter()
        .filter_map(|m| strata_materials::check_authored(&m.family, &m.params).err().map(|e| (m.path, e)))
        .collect())
}
