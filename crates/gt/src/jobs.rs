//! Files to write as independent jobs, run in parallel.

use rayon::prelude::*;
use strata_imagefiles::FileError;

/// One file to write.
pub type Job<'a> = Box<dyn FnOnce() -> Result<(), FileError> + Send + 'a>;

pub fn run_all(jobs: Vec<Job<'_>>) -> Result<(), FileError> {
    jobs.into_par_iter().try_for_each(|job| job())
}
