//! `strata cat LAYER`: any layer, usda or usdc, as text.

use std::path::PathBuf;
use std::process::ExitCode;

use crate::{Failure, emit};

#[derive(clap::Args)]
pub(crate) struct Args {
    layer: PathBuf,
}

pub(crate) fn run(args: Args) -> Result<ExitCode, Failure> {
    emit(&strata_usd::cat(&args.layer)?)?;
    Ok(ExitCode::SUCCESS)
}
