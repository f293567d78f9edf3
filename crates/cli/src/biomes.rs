//! `strata biomes`: the built-in biomes, one line each.

use std::process::ExitCode;

use crate::Failure;

pub(crate) fn run() -> Result<ExitCode, Failure> {
    for (name, description) in strata_biomes::builtin() {
        println!("{name:<12} {description}");
    }
    Ok(ExitCode::SUCCESS)
}
