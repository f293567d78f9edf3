//! `strata batch`: many scenes, each the `strata generate` of one scene in its own process,
//! in a local pool or a Slurm job array; resumable, summed up in `batch.json`.

use std::path::PathBuf;
use std::process::ExitCode;

use crate::{Failure, parse_resolution, parse_timeout};

#[derive(clap::Args)]
pub(crate) struct Args {
    /// Seeds A..B (B excluded), A..=B, or one seed.
    #[arg(long, required_unless_present = "task")]
    seeds: Option<String>,
    /// Built-in biomes, comma-separated (see `strata biomes`).
    #[arg(long, value_delimiter = ',', default_value = "plain")]
    biomes: Vec<String>,
    /// The batch folder.
    #[arg(long, required_unless_present = "task")]
    out: Option<PathBuf>,
    /// Scenes at a time in the local pool [default: cores / 2, at least 1].
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..=1024))]
    jobs: Option<u16>,
    /// Submit a Slurm job array instead of running a local pool.
    #[arg(long)]
    slurm: bool,
    #[arg(long, requires = "slurm")]
    partition: Option<String>,
    /// Slurm time limit per task (e.g. 30:00).
    #[arg(long, requires = "slurm")]
    time: Option<String>,
    /// Slurm memory per task (e.g. 4G).
    #[arg(long, requires = "slurm")]
    mem: Option<String>,
    /// Extra attempts for a scene that failed.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(0..=10))]
    retries: u32,
    /// Seconds after which a scene still running is killed and recorded as a hang.
    #[arg(long, default_value_t = 3600.0, value_parser = parse_timeout)]
    timeout: f64,
    /// Passed to each generate.
    #[arg(long, value_parser = parse_resolution)]
    resolution: Option<(u32, u32)>,
    /// Passed to each generate.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=65536))]
    samples: Option<u32>,
    #[arg(long)]
    no_render: bool,
    #[arg(long)]
    no_gt: bool,
    /// A Slurm array task: run scene I of --plan (what batch.sbatch runs on a node).
    #[arg(long, hide = true, requires = "plan")]
    task: Option<usize>,
    #[arg(long, hide = true)]
    plan: Option<PathBuf>,
    #[arg(long, hide = true, default_value_t = 1)]
    attempt: u32,
}

pub(crate) fn run(args: Args) -> Result<ExitCode, Failure> {
    let exe = std::env::current_exe()?;
    if let (Some(index), Some(plan)) = (args.task, &args.plan) {
        let plan = strata_batch::Plan::load(plan).map_err(|e| Failure(e, 2))?;
        let result = strata_batch::slurm::task(&exe, &plan, index, args.attempt).map_err(|e| Failure(e, 2))?;
        println!("{}", strata_batch::progress_line(&result));
        return Ok(if result.status == strata_batch::Status::Done {
            ExitCode::SUCCESS
        } else {
            ExitCode::from(result.exit_code.and_then(|c| u8::try_from(c).ok()).filter(|c| *c != 0).unwrap_or(1))
        });
    }
    let (seeds, out) = (args.seeds.expect("required by clap"), args.out.expect("required by clap"));
    let seeds = strata_batch::parse_seeds(&seeds).map_err(|e| Failure(e, 2))?;
    check_biomes(&args.biomes, args.resolution)?;
    let mut plan =
        strata_batch::Plan::new(&out, seeds, &args.biomes, strata_batch::Pairing::Cross).map_err(|e| Failure(e, 2))?;
    if let Some((w, h)) = args.resolution {
        plan.generate_args.extend(["--resolution".into(), format!("{w}x{h}")]);
    }
    if let Some(n) = args.samples {
        plan.generate_args.extend(["--samples".into(), n.to_string()]);
    }
    plan.generate_args.extend(args.no_render.then(|| "--no-render".to_string()));
    plan.generate_args.extend(args.no_gt.then(|| "--no-gt".to_string()));
    (plan.retries, plan.timeout_seconds) = (args.retries, args.timeout);
    let plan_path = plan.save().map_err(|e| Failure(e, 2))?;
    println!("batch     {} scene(s) in {}", plan.scenes.len(), plan.out.display());
    let started = std::time::Instant::now();
    let results = if args.slurm {
        let options = strata_batch::slurm::SlurmOptions { partition: args.partition, time: args.time, mem: args.mem };
        strata_batch::slurm::run(&exe, &plan, &plan_path, &options, &|line| println!("{line}"))
            .map_err(|e| Failure(e, 1))?
    } else {
        let jobs = default_jobs(args.jobs);
        strata_batch::run_local(&exe, &plan, jobs, &|_, r| println!("{}", strata_batch::progress_line(r)))
    };
    let summary = strata_batch::summarise(&plan, &results).map_err(|e| Failure(e, 1))?;
    print!("{}", summary.table());
    println!(
        "batch     {:.1} s wall; {}",
        started.elapsed().as_secs_f64(),
        plan.out.join(strata_batch::SUMMARY_FILE).display()
    );
    Ok(if summary.failed == 0 { ExitCode::SUCCESS } else { ExitCode::from(1) })
}

/// The local pool's default size: half the cores (each scene uses several), at least one.
pub(crate) fn default_jobs(jobs: Option<u16>) -> usize {
    jobs.map_or_else(|| (std::thread::available_parallelism().map_or(1, |n| n.get()) / 2).max(1), usize::from)
}

/// Checks a batch's biomes against the built-in list, and each preset with --resolution,
/// before anything starts.
pub(crate) fn check_biomes(biomes: &[String], resolution: Option<(u32, u32)>) -> Result<(), Failure> {
    let known: Vec<&str> = strata_biomes::builtin().into_iter().map(|(n, _)| n).collect();
    for biome in biomes {
        if !known.contains(&biome.as_str()) {
            let known = known.join(", ");
            // A path is not a biome: say so, and whether the file is even there.
            let message = if biome.ends_with(".toml") || biome.contains('/') {
                match std::fs::metadata(biome) {
                    Err(e) => format!("--biomes: cannot read {biome}: {e} (a batch takes built-in biomes: {known})"),
                    Ok(_) => format!("--biomes: {biome} is a preset file; a batch takes built-in biomes: {known}"),
                }
            } else {
                format!("--biomes: unknown biome `{biome}` (one of {known})")
            };
            return Err(Failure(message, 2));
        }
        crate::generate::preset_for(biome, resolution)?;
    }
    Ok(())
}
