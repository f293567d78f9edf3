//! `strata`: seed in, OpenUSD layer stack out. See DESIGN.md, "CLI contract".
//!
//! This file parses the arguments, hands each command to its module and reports the outcome:
//! one error line and an exit code, USD's diagnostics as warnings.

mod asset;
mod batch;
mod bench;
mod biomes;
mod cat;
mod creature_studio;
mod diff;
mod generate;
mod gt;
mod materials;
mod params;
mod render;
mod validate;
mod why;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use strata_pipeline::contract;
use strata_render::Device;

#[derive(Parser)]
#[command(name = "strata", version, about = "Procedural natural worlds as OpenUSD layer stacks")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Generate a scene: layers, then render and ground truth.
    Generate(generate::Args),
    /// Render a generated scene with Blender Cycles into DIR/render/ (or with Mitsuba 3 into
    /// DIR/render-mitsuba/, from a scene folder or any stage file).
    Render(render::Args),
    /// Exact ground truth from a scene folder or any USD stage with a camera.
    Gt(gt::Args),
    /// Run UsdValidation over a scene's composed stage (or one layer); non-zero exit on errors.
    Validate(validate::Args),
    /// Print any layer (usda or usdc) as text.
    Cat(cat::Args),
    /// Where a value comes from: the composed value of PRIM or PRIM.PROPERTY, every layer's
    /// opinion on it (strongest first), and the generator, seed, parameters and preset fields
    /// that made it.
    Why(why::Args),
    /// What changed between two scene folders: per layer the prims added, removed and changed,
    /// per field the old and new value, arrays summarised. Exit 0 when equal, 1 when
    /// different, 2 on error.
    Diff(diff::Args),
    /// Many scenes: every seed of --seeds in every biome of --biomes, each the `strata
    /// generate` of one scene in its own process, into DIR/<biome>-<seed>/; a local pool by
    /// default, a Slurm job array with --slurm. Resumable: finished scenes are skipped.
    /// DIR/batch.json sums it up. Exit 1 when a scene failed.
    Batch(batch::Args),
    /// List the built-in biomes.
    Biomes,
    /// Benchmarks: measured figures as CSV with a PNG chart.
    Bench {
        #[command(subcommand)]
        what: bench::BenchCommand,
    },
    /// One generator's assets alone: K seeds on a neutral ground, rendered as a contact sheet,
    /// with each asset's own USD layer. A creature template (or `creatures`: every template,
    /// one row each) is posed in its gait, and `--frames` animates it.
    Asset(asset::Args),
    /// List the material families: group, relief (geometry or bump only), tile, and every
    /// parameter's default, range and variation per seed. `--sheet DIR` renders every family
    /// on a tile of ground into DIR/materials.png.
    Materials(materials::Args),
    /// List generators' named parameters with their values in a biome and allowed ranges.
    Params(params::Args),
}

fn run(command: Command) -> Result<ExitCode, Failure> {
    match command {
        Command::Generate(args) => generate::run(args),
        Command::Render(args) => render::run(args),
        Command::Gt(args) => gt::run(args),
        Command::Validate(args) => validate::run(args),
        Command::Cat(args) => cat::run(args),
        Command::Why(args) => why::run(args),
        Command::Diff(args) => diff::run(args),
        Command::Batch(args) => batch::run(args),
        Command::Biomes => biomes::run(),
        Command::Bench { what } => bench::run(what),
        Command::Asset(args) => asset::run(args),
        Command::Materials(args) => materials::run(args),
        Command::Params(args) => params::run(args),
    }
}

fn main() -> ExitCode {
    // A reader that stops early (`strata params | head`) ends the listing quietly, as every
    // Unix tool does, rather than panicking on the broken pipe. Rust ignores SIGPIPE by default.
    // SAFETY: restoring a signal's default disposition before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => {
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            let text = e.render().to_string();
            let line = text.lines().next().unwrap_or("invalid arguments").trim_start_matches("error: ");
            eprintln!("strata: error: {line}");
            return ExitCode::from(2);
        }
    };
    let result = run(cli.command);
    report_usd_diagnostics();
    match result {
        Ok(code) => code,
        Err(Failure(message, code)) => {
            eprintln!("strata: error: {message}");
            exit_now(code)
        }
    }
}

/// A failure to report: a one-line message and the exit code.
pub(crate) struct Failure(pub(crate) String, pub(crate) u8);

impl<E: std::fmt::Display> From<E> for Failure {
    fn from(e: E) -> Failure {
        Failure(e.to_string(), 1)
    }
}

/// Ends the process without running C++ static destructors. After USD failed to read a
/// truncated crate file, its teardown at exit sometimes aborts ("pure virtual method called"),
/// turning a one-line error into a crash; everything this process wrote is already complete.
fn exit_now(code: u8) -> ! {
    use std::io::Write as _;
    let _ = std::io::stdout().flush();
    let _ = std::io::stderr().flush();
    // SAFETY: _exit only ends the process; no Rust state is used after it.
    unsafe { libc::_exit(i32::from(code)) }
}

/// Writes a command's text to stdout; a reader that stops early (`strata cat ... | head`)
/// is not an error.
pub(crate) fn emit(text: &str) -> Result<(), Failure> {
    use std::io::Write as _;
    match std::io::stdout().lock().write_all(text.as_bytes()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(Failure(format!("stdout: {e}"), 1)),
        _ => Ok(()),
    }
}

/// The scene folder a command works in, whose `strata.log` keeps USD's full diagnostics.
static SCENE_LOG: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();

/// Makes `dir` the folder whose `strata.log` receives USD's diagnostics (the first one wins).
pub(crate) fn log_to(dir: &Path) {
    let _ = SCENE_LOG.set(dir.to_owned());
}

/// USD's diagnostics never reach the terminal raw: each becomes one warning line, and the
/// full text is appended to the scene's `strata.log` when the command has a scene folder.
fn report_usd_diagnostics() {
    let diagnostics = strata_usd::take_diagnostics(true);
    let mut shown = std::collections::BTreeSet::new();
    for (kind, text) in &diagnostics {
        let line = text.lines().next().unwrap_or("").split(" (instantiating stage").next().unwrap_or("").trim();
        if shown.insert(line.to_owned()) {
            eprintln!("strata: warning: usd {kind}: {line}");
        }
    }
    if let (Some(dir), false) = (SCENE_LOG.get(), diagnostics.is_empty()) {
        use std::io::Write as _;
        let log = std::fs::OpenOptions::new().create(true).append(true).open(dir.join("strata.log"));
        if let Ok(mut log) = log {
            for (kind, text) in &diagnostics {
                let _ = writeln!(log, "usd {kind}: {text}");
            }
        }
    }
}

/// Checks every layer a stage composes before a command works on it: a broken or missing
/// layer stops the command with one line; opinions that have no effect are warnings.
pub(crate) fn check_stack(stage: &Path) -> Result<(), Failure> {
    if let Some(dir) = stage.parent().filter(|d| d.join(&contract().root) == stage) {
        log_to(dir);
    }
    // generate checks the stack again before its render and its ground truth: say each once.
    static SHOWN: std::sync::Mutex<std::collections::BTreeSet<String>> =
        std::sync::Mutex::new(std::collections::BTreeSet::new());
    for warning in strata_usd::check_stack(stage)? {
        if SHOWN.lock().unwrap_or_else(|p| p.into_inner()).insert(warning.clone()) {
            eprintln!("strata: warning: {warning}");
        }
    }
    Ok(())
}

/// The root layer of a scene folder, or the stage file itself.
pub(crate) fn stage_of(target: &Path) -> PathBuf {
    if target.is_dir() { target.join(&contract().root) } else { target.to_owned() }
}

pub(crate) fn megabytes(bytes: Option<u64>) -> String {
    bytes.map_or(String::new(), |b| format!(", peak {:.0} MB", b as f64 / 1e6))
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum DeviceArg {
    Cpu,
    Cuda,
    Optix,
}

impl From<DeviceArg> for Device {
    fn from(d: DeviceArg) -> Device {
        match d {
            DeviceArg::Cpu => Device::Cpu,
            DeviceArg::Cuda => Device::Cuda,
            DeviceArg::Optix => Device::Optix,
        }
    }
}

/// The largest image side any command renders or ground-truths (the preset's own bound).
const MAX_IMAGE_SIDE: u32 = 16384;

fn parse_resolution(text: &str) -> Result<(u32, u32), String> {
    let (w, h) = text.split_once('x').ok_or_else(|| format!("`{text}` is not WxH (e.g. 1920x1080)"))?;
    let parse = |s: &str| s.parse::<u32>().map_err(|_| format!("`{text}` is not WxH (e.g. 1920x1080)"));
    let (w, h) = (parse(w)?, parse(h)?);
    if !(1..=MAX_IMAGE_SIDE).contains(&w) || !(1..=MAX_IMAGE_SIDE).contains(&h) {
        return Err(format!("`{text}`: width and height must each be 1..={MAX_IMAGE_SIDE} pixels"));
    }
    Ok((w, h))
}

fn parse_frames(text: &str) -> Result<(i64, i64), String> {
    let bad = || format!("`{text}` is not START:END (e.g. 1:24)");
    let (a, b) = text.split_once(':').ok_or_else(bad)?;
    let (a, b) = (a.parse::<i64>().map_err(|_| bad())?, b.parse::<i64>().map_err(|_| bad())?);
    if a > b {
        return Err(format!("`{text}`: START is after END"));
    }
    Ok((a, b))
}

fn parse_timeout(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(t) if t > 0.0 && t.is_finite() => Ok(t),
        _ => Err(format!("`{s}` is not a number of seconds above 0")),
    }
}
