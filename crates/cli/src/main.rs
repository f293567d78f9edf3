//! `strata`: seed in, OpenUSD layer stack out. See DESIGN.md, "CLI contract".

mod asset;
mod creature_studio;
mod diff;
mod materials;
mod mitsuba;
mod why;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use strata_bench::terrain::Ratio;
use strata_biomes::Preset;
use strata_core::Seed;
use strata_core::preset::{Validate, describe};
use strata_gt::{GtOptions, GtParams};
use strata_pipeline::{DynStage, Manifest, RunOptions, SceneSpec, StageStatus, contract, generate};
use strata_render::{Device, RenderOptions};

#[derive(Parser)]
#[command(name = "strata", version, about = "Procedural natural worlds as OpenUSD layer stacks")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Generate a scene: layers, then render and ground truth.
    Generate {
        #[arg(long)]
        seed: u64,
        /// A built-in biome (see `strata biomes`) or the path of a .toml preset.
        #[arg(long, default_value = "plain")]
        biome: String,
        /// Scene folder [default: out/<biome>-<seed>].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Image size WxH, overriding the preset's camera.
        #[arg(long, value_parser = parse_resolution)]
        resolution: Option<(u32, u32)>,
        /// Cycles samples per pixel (for the render step) [default: 16, denoised].
        #[arg(long, value_parser = clap::value_parser!(u32).range(1..=65536))]
        samples: Option<u32>,
        /// Run only this stage, even if its inputs are unchanged.
        #[arg(long, conflicts_with = "from")]
        only: Option<String>,
        /// Run this stage and all later ones, even if their inputs are unchanged.
        #[arg(long)]
        from: Option<String>,
        #[arg(long)]
        no_render: bool,
        #[arg(long)]
        no_gt: bool,
        /// Worker threads (results never depend on it).
        #[arg(long, value_parser = clap::value_parser!(u16).range(1..=1024))]
        threads: Option<u16>,
        /// Render device.
        #[arg(long, value_enum, default_value = "cpu")]
        device: DeviceArg,
        /// Rain, snow and dust as objects in the ground truth's depth and segmentation.
        #[arg(long)]
        gt_particles: bool,
        /// A stereo pair: the camera stage adds the partner camera (camera_1) at the preset's
        /// [camera] stereo_baseline, and the render and ground truth cover both.
        #[arg(long)]
        stereo: bool,
        /// Frames START:END: the camera walks over them (a video) [default: 1:1, a still].
        #[arg(long, value_parser = parse_frames)]
        frames: Option<(i64, i64)>,
    },
    /// Render a generated scene with Blender Cycles into DIR/render/ (or with Mitsuba 3 into
    /// DIR/render-mitsuba/, from a scene folder or any stage file).
    Render {
        dir: PathBuf,
        /// cycles (Blender) or mitsuba (Mitsuba 3 reading the composed stage through usd-core).
        #[arg(long, value_enum, default_value = "cycles")]
        renderer: RendererArg,
        /// Samples per pixel [Cycles: 16, denoised; given samples are not denoised unless
        /// --denoise is given too. Mitsuba: 64].
        #[arg(long, value_parser = clap::value_parser!(u32).range(1..=65536))]
        samples: Option<u32>,
        /// Image size WxH [default: the stage's render settings].
        #[arg(long, value_parser = parse_resolution)]
        resolution: Option<(u32, u32)>,
        /// Render device [Cycles: cpu; Mitsuba: a GPU where the stage allows one, else cpu].
        #[arg(long, value_enum)]
        device: Option<DeviceArg>,
        /// The sampling seed (Cycles' or Mitsuba's).
        #[arg(long, default_value_t = 0)]
        render_seed: u64,
        /// Adaptive sampling noise threshold (0 turns adaptive sampling off).
        #[arg(long)]
        adaptive_threshold: Option<f64>,
        /// Denoise with OpenImageDenoise.
        #[arg(long)]
        denoise: bool,
        /// Frames START:END [default: the stage's time range].
        #[arg(long, value_parser = parse_frames)]
        frames: Option<(i64, i64)>,
        /// Render through the UsdPreviewSurface fallback only (Strata's shaders off), as a
        /// renderer that does not know Strata sees the stage; into DIR/render-preview-surface.
        #[arg(long)]
        preview_surface: bool,
    },
    /// Exact ground truth from a scene folder or any USD stage with a camera.
    Gt {
        /// A scene folder or a stage file.
        target: PathBuf,
        /// Output folder [default: gt/ beside the stage].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Image size when the stage has no UsdRenderSettings (or to override them).
        #[arg(long, value_parser = parse_resolution)]
        resolution: Option<(u32, u32)>,
        /// Camera prim when the stage's render settings name none.
        #[arg(long)]
        camera: Option<String>,
        /// Samples per pixel side for occlusion boundaries [default: 2].
        #[arg(long)]
        supersampling: Option<i64>,
        /// Window side (pixels, odd) of the depth-fitted normals [default: 5].
        #[arg(long)]
        normal_window: Option<i64>,
        /// Also a stereo partner this many metres to the right (camera_1), for stages without
        /// one of their own (`generate --stereo` makes those); 0.075 is typical.
        #[arg(long)]
        stereo_baseline: Option<f64>,
        /// Frames START:END [default: the stage's time range].
        #[arg(long, value_parser = parse_frames)]
        frames: Option<(i64, i64)>,
        /// Rain, snow and dust as objects in depth and segmentation (by default only in
        /// the precipitation mask).
        #[arg(long)]
        particles: bool,
        /// Write Strata's EXRs uncompressed (faster, about 6x the disk).
        #[arg(long)]
        uncompressed_exr: bool,
    },
    /// Run UsdValidation over a scene's composed stage (or one layer); non-zero exit on errors.
    Validate { path: PathBuf },
    /// Print any layer (usda or usdc) as text.
    Cat { layer: PathBuf },
    /// Where a value comes from: the composed value of PRIM or PRIM.PROPERTY, every layer's
    /// opinion on it (strongest first), and the generator, seed, parameters and preset fields
    /// that made it.
    Why {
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
    },
    /// What changed between two scene folders: per layer the prims added, removed and changed,
    /// per field the old and new value, arrays summarised. Exit 0 when equal, 1 when
    /// different, 2 on error.
    Diff {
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
    },
    /// Many scenes: every seed of --seeds in every biome of --biomes, each the `strata
    /// generate` of one scene in its own process, into DIR/<biome>-<seed>/; a local pool by
    /// default, a Slurm job array with --slurm. Resumable: finished scenes are skipped.
    /// DIR/batch.json sums it up. Exit 1 when a scene failed.
    Batch {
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
    },
    /// List the built-in biomes.
    Biomes,
    /// Benchmarks: measured figures as CSV with a PNG chart.
    Bench {
        #[command(subcommand)]
        what: BenchCommand,
    },
    /// One generator's assets alone: K seeds on a neutral ground, rendered as a contact sheet,
    /// with each asset's own USD layer. A creature template (or `creatures`: every template,
    /// one row each) is posed in its gait, and `--frames` animates it.
    Asset {
        generator: String,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// How many seeds (seed, seed + 1, ...).
        #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=64))]
        count: u32,
        /// Output folder [default: out/asset-GENERATOR].
        #[arg(long)]
        out: Option<PathBuf>,
        #[arg(long, default_value_t = 32, value_parser = clap::value_parser!(u32).range(1..=65536))]
        samples: u32,
        #[arg(long, value_parser = parse_resolution, default_value = "960x540")]
        resolution: (u32, u32),
        /// Write the layers only.
        #[arg(long)]
        no_render: bool,
        /// Denoise the sheet with OpenImageDenoise.
        #[arg(long)]
        denoise: bool,
        /// Creatures only: frames START:END of their gait (rendered as preview.gif).
        #[arg(long, value_parser = parse_frames)]
        frames: Option<(i64, i64)>,
    },
    /// List the material families: group, relief (geometry or bump only), tile, and every
    /// parameter's default, range and variation per seed. `--sheet DIR` renders every family
    /// on a tile of ground into DIR/materials.png.
    Materials {
        family: Option<String>,
        #[arg(long)]
        sheet: Option<PathBuf>,
        /// Contact sheet size WxH.
        #[arg(long, value_parser = parse_resolution, default_value = "1600x900")]
        resolution: (u32, u32),
        /// Cycles samples per pixel for the sheet.
        #[arg(long, default_value_t = 64, value_parser = clap::value_parser!(u32).range(1..=65536))]
        samples: u32,
        /// Denoise the sheet with OpenImageDenoise.
        #[arg(long)]
        denoise: bool,
    },
    /// List generators' named parameters with their values in a biome and allowed ranges.
    Params {
        generator: Option<String>,
        #[arg(long, default_value = "plain")]
        biome: String,
    },
}

#[derive(Subcommand)]
enum BenchCommand {
    /// Mitsuba 3 against Cycles (--preview-surface) on one scene folder: time and peak memory
    /// of each, each semantic class's mean radiance, Mitsuba's depth against ground truth.
    Mitsuba {
        dir: PathBuf,
        #[arg(long, value_parser = parse_resolution, default_value = "960x540")]
        resolution: (u32, u32),
        #[arg(long, default_value_t = 64)]
        samples: u32,
        /// The timing table; the per-class table goes beside it as <stem>_classes.csv.
        #[arg(long, default_value = "docs/bench/mitsuba.csv")]
        csv: PathBuf,
    },
    /// The figures that track a frame's realism, for a folder of renders: mean and spread of
    /// sRGB luma, gradient energy, local contrast; with ground truth, the median angle between
    /// geometric normals 1, 4 and 16 px apart and the plant cover of the lower frame.
    Frame {
        /// A scene folder, a folder of scene folders, or a folder of PNG and JPEG images.
        folder: PathBuf,
        /// The table to write.
        #[arg(long, default_value = "docs/bench/frame.csv")]
        csv: PathBuf,
    },
    /// Every material family's texture bake time at a size, and its baked against its graph's
    /// mean albedo.
    Materials {
        /// Output folder for materials.csv.
        #[arg(long, default_value = "docs/bench")]
        out: PathBuf,
        /// Texels along a tile.
        #[arg(long, default_value_t = 1024, value_parser = clap::value_parser!(u32).range(16..=8192))]
        size: u32,
    },
    /// The shallow-water solver's cost against its cell size on a river like simulated_river's:
    /// wall time per simulated second, and a clip (settle plus 48 frames) projected from it.
    Fluids {
        /// Output folder for fluids.csv and fluids.png.
        #[arg(long, default_value = "docs/bench")]
        out: PathBuf,
        /// Cell sizes to time, m.
        #[arg(long, value_delimiter = ',', default_value = "2,1,0.5,0.25")]
        cells: Vec<f64>,
        /// Simulated seconds timed at each size.
        #[arg(long, default_value_t = 10.0)]
        seconds: f64,
    },
    /// Every scatter generator's time per asset and triangles, at each level of detail.
    Plants {
        /// Output folder for plants.csv and plants.png.
        #[arg(long, default_value = "out/bench")]
        out: PathBuf,
        /// Seeds timed per generator and detail.
        #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=1000))]
        seeds: u32,
    },
    /// Terrain meshing, uniform against spherical marching cubes: triangles, wall time and peak
    /// memory against depth error, at the camera each biome's camera stage chooses.
    Terrain {
        /// Output folder for terrain.csv and terrain.png.
        #[arg(long, default_value = "out/bench")]
        out: PathBuf,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Biomes, comma-separated.
        #[arg(long, value_delimiter = ',', default_value = "plain,mountain,desert")]
        biomes: Vec<String>,
        /// Image size WxH [default: each preset's camera].
        #[arg(long, value_parser = parse_resolution)]
        resolution: Option<(u32, u32)>,
        /// How far the mesher comparison reaches, m [default: each preset's view distance].
        #[arg(long, value_parser = parse_distance)]
        compare_distance: Option<f32>,
        /// Three settings per mesher instead of five.
        #[arg(long)]
        quick: bool,
        /// Worker threads.
        #[arg(long, value_parser = clap::value_parser!(u16).range(1..=1024))]
        threads: Option<u16>,
    },
    /// Cycles' render time against noise on one light scene: samples x adaptive threshold x
    /// denoiser, each against a many-sample reference; names the fastest setting under a
    /// noise level (render defaults are not changed).
    Render {
        /// Output folder for render.csv, render.png and render_choice.txt.
        #[arg(long, default_value = "docs/bench")]
        out: PathBuf,
        #[arg(long, default_value = "desert")]
        biome: String,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Image size WxH.
        #[arg(long, value_parser = parse_resolution, default_value = "320x180")]
        resolution: (u32, u32),
        /// Samples of the reference (adaptive sampling off, no denoiser); the grid keeps to
        /// fewer.
        #[arg(long, default_value_t = 1024, value_parser = clap::value_parser!(u32).range(1..=65536))]
        reference_samples: u32,
        /// The relative RMSE the chosen setting must stay under.
        #[arg(long, default_value_t = 0.02, value_parser = parse_noise_level)]
        noise_level: f64,
    },
    /// Occlusion boundaries: supersampling against boundary accuracy (recall and precision
    /// against a much finer reference) and the time of one frame's ground truth.
    Gt {
        /// Output folder for gt.csv and gt.png.
        #[arg(long, default_value = "docs/bench")]
        out: PathBuf,
        /// Biomes, comma-separated.
        #[arg(long, value_delimiter = ',', default_value = "plain,forest")]
        biomes: Vec<String>,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Image size WxH.
        #[arg(long, value_parser = parse_resolution, default_value = "640x360")]
        resolution: (u32, u32),
        /// Samples per pixel side of the reference.
        #[arg(long, default_value_t = 16, value_parser = clap::value_parser!(u32).range(9..=32))]
        reference: u32,
        /// Timed runs per setting (the median is kept).
        #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=100))]
        runs: u32,
    },
    /// Many seeds round-robin over every built-in biome without the render, through the batch
    /// pool: crashes, errors and hangs (each with the command that reproduces it) and the
    /// distribution of scene times per biome.
    Stability {
        /// Seeds 1..=N.
        #[arg(long, default_value_t = 1000, value_parser = clap::value_parser!(u64).range(1..=1_000_000))]
        seeds: u64,
        #[arg(long, value_parser = parse_resolution, default_value = "320x180")]
        resolution: (u32, u32),
        /// Scenes at a time [default: cores / 2, at least 1].
        #[arg(long, value_parser = clap::value_parser!(u16).range(1..=1024))]
        jobs: Option<u16>,
        /// Leave the ground truth out too.
        #[arg(long)]
        no_gt: bool,
        /// Seconds after which a scene counts as hung.
        #[arg(long, default_value_t = 600.0, value_parser = parse_timeout)]
        timeout: f64,
        /// Output folder for stability.csv, stability_biomes.csv and stability.png.
        #[arg(long, default_value = "docs/bench")]
        out: PathBuf,
        /// Where the scenes go (a batch folder: a second run resumes it).
        #[arg(long, default_value = "out/bench/stability")]
        scenes: PathBuf,
    },
}

fn parse_timeout(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(t) if t > 0.0 && t.is_finite() => Ok(t),
        _ => Err(format!("`{s}` is not a number of seconds above 0")),
    }
}

/// The local pool's default size: half the cores (each scene uses several), at least one.
fn default_jobs(jobs: Option<u16>) -> usize {
    jobs.map_or_else(|| (std::thread::available_parallelism().map_or(1, |n| n.get()) / 2).max(1), usize::from)
}

/// Checks a batch's biomes against the built-in list, and each preset with --resolution,
/// before anything starts.
fn check_batch_biomes(biomes: &[String], resolution: Option<(u32, u32)>) -> Result<(), Failure> {
    let known: Vec<&str> = strata_biomes::builtin().into_iter().map(|(n, _)| n).collect();
    for biome in biomes {
        if !known.contains(&biome.as_str()) {
            return Err(Failure(format!("--biomes: unknown biome `{biome}` (one of {})", known.join(", ")), 2));
        }
        preset_for(biome, resolution)?;
    }
    Ok(())
}

/// A biome's name: a built-in's own, or a preset file's stem.
fn biome_name(biome: &str) -> String {
    Path::new(biome).file_stem().map_or(biome.to_owned(), |s| s.to_string_lossy().into_owned())
}

/// A biome's preset with --resolution applied and checked.
fn preset_for(biome: &str, resolution: Option<(u32, u32)>) -> Result<Preset, Failure> {
    let mut preset = strata_biomes::load(biome).map_err(|e| Failure(e.to_string(), 2))?;
    if let Some((w, h)) = resolution {
        preset.camera.width = i64::from(w);
        preset.camera.height = i64::from(h);
        if let Err(v) = preset.validate() {
            let (field, message) = &v.0[0];
            return Err(Failure(format!("--resolution {w}x{h}: {field}: {message}"), 2));
        }
    }
    Ok(preset)
}

/// What this `strata generate` was asked for, for the manifest's done mark: its arguments
/// without `--out` and `--threads` (which decide nothing in the scene).
fn generate_request() -> Vec<String> {
    let mut request = Vec::new();
    let mut args = std::env::args().skip_while(|a| a != "generate").skip(1);
    while let Some(arg) = args.next() {
        if arg == "--out" || arg == "--threads" {
            args.next();
        } else if !arg.starts_with("--out=") && !arg.starts_with("--threads=") {
            request.push(arg);
        }
    }
    request
}

fn parse_distance(s: &str) -> Result<f32, String> {
    match s.parse::<f32>() {
        Ok(d) if (1.0..=100_000.0).contains(&d) => Ok(d),
        _ => Err(format!("`{s}` is not a distance in 1..=100000 m")),
    }
}

fn parse_noise_level(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v > 0.0 && v.is_finite() => Ok(v),
        _ => Err(format!("`{s}` is not a relative RMSE above 0 (e.g. 0.03)")),
    }
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum RendererArg {
    Cycles,
    Mitsuba,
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

/// Writes a command's text to stdout; a reader that stops early (`strata cat ... | head`)
/// is not an error.
fn emit(text: &str) -> Result<(), Failure> {
    use std::io::Write as _;
    match std::io::stdout().lock().write_all(text.as_bytes()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(Failure(format!("stdout: {e}"), 1)),
        _ => Ok(()),
    }
}

/// A failure to report: a one-line message and the exit code.
pub(crate) struct Failure(pub(crate) String, pub(crate) u8);

impl<E: std::fmt::Display> From<E> for Failure {
    fn from(e: E) -> Failure {
        Failure(e.to_string(), 1)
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

/// The scene folder a command works in, whose `strata.log` keeps USD's full diagnostics.
static SCENE_LOG: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();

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
        let _ = SCENE_LOG.set(dir.to_owned());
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

fn run(command: Command) -> Result<ExitCode, Failure> {
    match command {
        Command::Generate {
            seed,
            biome,
            out,
            resolution,
            samples,
            only,
            from,
            no_render,
            no_gt,
            threads,
            device,
            gt_particles,
            stereo,
            frames,
        } => {
            let mut preset = preset_for(&biome, resolution)?;
            if stereo {
                preset.camera.stereo = true;
                if let Err(v) = preset.validate() {
                    let (field, message) = &v.0[0];
                    return Err(Failure(format!("--stereo: {field}: {message}"), 2));
                }
            }
            if let Some(n) = threads {
                rayon::ThreadPoolBuilder::new().num_threads(usize::from(n)).build_global()?;
            }
            let biome_name = biome_name(&biome);
            let dir = out.unwrap_or_else(|| PathBuf::from(format!("out/{biome_name}-{seed}")));
            let options = RunOptions { only, from };
            let _ = SCENE_LOG.set(dir.clone());
            let frames = frames.unwrap_or((1, 1));
            strata_pipeline::check_frames(frames).map_err(|e| Failure(format!("--frames: {e}"), 2))?;
            generate_scene(&dir, Seed(seed), &biome_name, &preset, frames, &options)?;
            keep_preset(&dir, &biome, resolution, stereo)?;
            println!("scene     {}", dir.join(&contract().root).display());
            check_stack(&dir.join(&contract().root))?;
            if no_render {
                skip_step(&dir, "render", "--no-render given")?;
            } else {
                // The stage's render settings already carry --resolution.
                let render = RenderOptions {
                    samples,
                    resolution: None,
                    device: device.into(),
                    seed: 0,
                    adaptive_threshold: None,
                    denoise: false,
                    frames: None,
                    preview_surface: false,
                    fallback_materials: Vec::new(),
                    camera_images: true,
                };
                render_scene(&dir, &render)?;
            }
            if no_gt {
                skip_step(&dir, "gt", "--no-gt given")?;
            } else {
                let options = GtOptions {
                    particles: gt_particles,
                    infinigen_root: Some(dir.clone()),
                    ..GtOptions::from(&preset.gt)
                };
                ground_truth(&dir, &dir.join("gt"), &options)?;
            }
            Manifest::mark_done(&dir, generate_request())?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Batch {
            seeds,
            biomes,
            out,
            jobs,
            slurm,
            partition,
            time,
            mem,
            retries,
            timeout,
            resolution,
            samples,
            no_render,
            no_gt,
            task,
            plan,
            attempt,
        } => {
            let exe = std::env::current_exe()?;
            if let (Some(index), Some(plan)) = (task, plan) {
                let plan = strata_batch::Plan::load(&plan).map_err(|e| Failure(e, 2))?;
                let result = strata_batch::slurm::task(&exe, &plan, index, attempt).map_err(|e| Failure(e, 2))?;
                println!("{}", strata_batch::progress_line(&result));
                return Ok(if result.status == strata_batch::Status::Done {
                    ExitCode::SUCCESS
                } else {
                    ExitCode::from(result.exit_code.and_then(|c| u8::try_from(c).ok()).filter(|c| *c != 0).unwrap_or(1))
                });
            }
            let (seeds, out) = (seeds.expect("required by clap"), out.expect("required by clap"));
            let seeds = strata_batch::parse_seeds(&seeds).map_err(|e| Failure(e, 2))?;
            check_batch_biomes(&biomes, resolution)?;
            let mut plan = strata_batch::Plan::new(&out, seeds, &biomes, strata_batch::Pairing::Cross)
                .map_err(|e| Failure(e, 2))?;
            if let Some((w, h)) = resolution {
                plan.generate_args.extend(["--resolution".into(), format!("{w}x{h}")]);
            }
            if let Some(n) = samples {
                plan.generate_args.extend(["--samples".into(), n.to_string()]);
            }
            plan.generate_args.extend(no_render.then(|| "--no-render".to_string()));
            plan.generate_args.extend(no_gt.then(|| "--no-gt".to_string()));
            (plan.retries, plan.timeout_seconds) = (retries, timeout);
            let plan_path = plan.save().map_err(|e| Failure(e, 2))?;
            println!("batch     {} scene(s) in {}", plan.scenes.len(), plan.out.display());
            let started = std::time::Instant::now();
            let results = if slurm {
                let options = strata_batch::slurm::SlurmOptions { partition, time, mem };
                strata_batch::slurm::run(&exe, &plan, &plan_path, &options, &|line| println!("{line}"))
                    .map_err(|e| Failure(e, 1))?
            } else {
                let jobs = default_jobs(jobs);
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
        Command::Gt {
            target,
            out,
            resolution,
            camera,
            supersampling,
            normal_window,
            stereo_baseline,
            frames,
            particles,
            uncompressed_exr,
        } => {
            // The flags are checked as a preset's [gt] section would be.
            let defaults = GtParams::default();
            let params = GtParams {
                supersampling: supersampling.unwrap_or(defaults.supersampling),
                normal_window: normal_window.unwrap_or(defaults.normal_window),
                uncompressed_exr,
            };
            if let Err(v) = params.validate() {
                let (field, message) = &v.0[0];
                return Err(Failure(format!("--{}: {message}", field.replace('_', "-")), 2));
            }
            if let Some(b) = stereo_baseline.filter(|b| !(b.is_finite() && (0.001..=100.0).contains(b))) {
                return Err(Failure(format!("--stereo-baseline {b}: must be in 0.001 ..= 100"), 2));
            }
            // Without --out, Strata's files go to X/gt and Infinigen's tree to X/frames, so that
            // the scene folder X is an Infinigen scene folder; with --out, both go under OUT.
            let infinigen_root = out.clone().unwrap_or_else(|| strata_gt::scene_folder(&target));
            let options = GtOptions {
                camera,
                resolution: resolution.map(|(w, h)| (w as usize, h as usize)),
                frames,
                particles,
                stereo_baseline,
                infinigen_root: Some(infinigen_root),
                ..GtOptions::from(&params)
            };
            let out = out.unwrap_or_else(|| strata_gt::default_output(&target));
            ground_truth(&target, &out, &options)?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Render {
            dir,
            renderer: RendererArg::Mitsuba,
            samples,
            resolution,
            device,
            render_seed,
            adaptive_threshold,
            denoise,
            frames,
            preview_surface,
        } => {
            let cycles_only = [
                (adaptive_threshold.is_some(), "--adaptive-threshold"),
                (denoise, "--denoise"),
                (preview_surface, "--preview-surface (Mitsuba reads only the UsdPreviewSurface networks)"),
                (matches!(device, Some(DeviceArg::Optix)), "--device optix (Mitsuba's GPU is --device cuda)"),
            ];
            if let Some((_, flag)) = cycles_only.iter().find(|(given, _)| *given) {
                return Err(Failure(format!("{flag} is Cycles-only; not with --renderer mitsuba"), 2));
            }
            let frame = match frames {
                Some((a, b)) if a != b => {
                    return Err(Failure(format!("--frames {a}:{b}: Mitsuba renders one frame (--frames F:F)"), 2));
                }
                other => other.map(|(a, _)| a),
            };
            let variant = match device {
                None => strata_render::MitsubaVariant::Auto,
                Some(DeviceArg::Cpu) => strata_render::MitsubaVariant::Cpu,
                Some(_) => strata_render::MitsubaVariant::Cuda,
            };
            let options = strata_render::MitsubaOptions {
                samples: samples.unwrap_or(mitsuba::DEFAULT_SAMPLES),
                resolution,
                seed: render_seed,
                frame,
                variant,
            };
            mitsuba::render(&dir, &options)?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Render {
            dir,
            renderer: RendererArg::Cycles,
            samples,
            resolution,
            device,
            render_seed,
            adaptive_threshold,
            denoise,
            frames,
            preview_surface,
        } => {
            let device = device.unwrap_or(DeviceArg::Cpu);
            if let Some(t) = adaptive_threshold.filter(|t| !(t.is_finite() && (0.0..=1.0).contains(t))) {
                return Err(Failure(format!("--adaptive-threshold {t}: must be in 0 ..= 1"), 2));
            }
            let options = RenderOptions {
                samples,
                resolution,
                device: device.into(),
                seed: render_seed,
                adaptive_threshold,
                denoise,
                frames,
                preview_surface,
                fallback_materials: Vec::new(),
                camera_images: true,
            };
            render_scene(&dir, &options)?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Validate { path } => {
            let target = stage_of(&path);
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
        Command::Cat { layer } => {
            emit(&strata_usd::cat(&layer)?)?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Diff { a, b, text, json, tolerance } => {
            // Errors exit 2, as diff's do: 1 means "different".
            let fail = |e: String| Failure(e, 2);
            for dir in [&a, &b] {
                if !dir.join(&contract().root).is_file() {
                    return Err(fail(format!("{}: not a scene folder (no {})", dir.display(), contract().root)));
                }
                check_stack(&dir.join(&contract().root)).map_err(|Failure(e, _)| fail(e))?;
            }
            let different = if text {
                let out = diff::text_diff(&a, &b).map_err(|e| fail(e.to_string()))?;
                emit(&out)?;
                !out.is_empty()
            } else {
                let d = diff::diff_scenes(&a, &b, tolerance).map_err(fail)?;
                let out = if json {
                    serde_json::to_string_pretty(&d).map_err(|e| fail(e.to_string()))? + "\n"
                } else {
                    diff::to_text(&d)
                };
                emit(&out)?;
                !d.is_empty()
            };
            Ok(if different { ExitCode::from(1) } else { ExitCode::SUCCESS })
        }
        Command::Why { target, dir, instance, json } => {
            let (prim, property) = why::split_target(&target).map_err(|e| Failure(e, 2))?;
            let stage = stage_of(&dir);
            if !stage.is_file() {
                return Err(Failure(format!("{}: no such scene or stage", dir.display()), 2));
            }
            check_stack(&stage)?;
            let answer = strata_usd::why(&stage, prim, property, instance)?;
            let scene_dir = stage.parent().unwrap_or(Path::new("."));
            emit(&if json { serde_json::to_string_pretty(&answer)? + "\n" } else { why::to_text(&answer, scene_dir) })?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Biomes => {
            for (name, description) in strata_biomes::builtin() {
                println!("{name:<12} {description}");
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Bench { what: BenchCommand::Mitsuba { dir, resolution, samples, csv } } => {
            check_stack(&stage_of(&dir))?;
            let options = strata_bench::mitsuba::MitsubaBenchOptions { resolution, samples, csv: csv.clone() };
            let (_, comparison) = strata_bench::mitsuba::run(&dir, &options, &mut |line| println!("{line}"))?;
            for c in &comparison.classes {
                println!("class     {:<12} {:>7} px  {:5.1} %", c.class, c.pixels, 100.0 * c.relative_difference());
            }
            println!(
                "depth     median relative difference {:.2e} over {} px",
                comparison.depth_median, comparison.depth_pixels
            );
            println!("csv       {} and {}", csv.display(), strata_bench::mitsuba::classes_csv(&csv).display());
            Ok(ExitCode::SUCCESS)
        }
        Command::Bench { what: BenchCommand::Frame { folder, csv } } => {
            let rows = strata_bench::frame::run(&folder, &csv, &mut |line| println!("{line}"))?;
            println!("csv       {} ({} frames)", csv.display(), rows.len());
            Ok(ExitCode::SUCCESS)
        }
        Command::Bench { what: BenchCommand::Materials { out, size } } => {
            let bench = strata_bench::materials::run(&out, size as usize, &mut |line| println!("{line}"))?;
            let mut times: Vec<f64> = bench.rows.iter().map(|r| r.seconds).collect();
            times.sort_by(f64::total_cmp);
            println!(
                "bake      {} families at {size}x{size}: median {:.3} s, {:.3} .. {:.3} s",
                times.len(),
                times[times.len() / 2],
                times[0],
                times[times.len() - 1]
            );
            println!("csv       {}", bench.csv.display());
            Ok(ExitCode::SUCCESS)
        }
        Command::Bench { what: BenchCommand::Fluids { out, cells, seconds } } => {
            if let Some(bad) = cells.iter().find(|c| !(0.05..=10.0).contains(*c)) {
                return Err(Failure(format!("--cells {bad}: a cell is 0.05..=10 m"), 2));
            }
            if !(0.1..=3600.0).contains(&seconds) {
                return Err(Failure(format!("--seconds {seconds}: 0.1..=3600"), 2));
            }
            let bench = strata_bench::fluids::run(&out, &cells, seconds, &mut |line| println!("{line}"))?;
            println!("wrote {} and {}", bench.csv.display(), bench.chart.display());
            Ok(ExitCode::SUCCESS)
        }
        Command::Bench { what: BenchCommand::Plants { out, seeds } } => {
            let bench = strata_bench::plants::run(&out, seeds, &mut |line| println!("{line}"))?;
            let total: f64 =
                bench.rows.iter().filter(|r| r.detail == strata_plants::Detail::Near).map(|r| r.median_ms).sum();
            println!("one near asset of every generator: {:.2} s on one thread", total / 1e3);
            println!("wrote {} and {}", bench.csv.display(), bench.chart.display());
            Ok(ExitCode::SUCCESS)
        }
        Command::Bench {
            what: BenchCommand::Terrain { out, seed, biomes, resolution, compare_distance, quick, threads },
        } => {
            for biome in &biomes {
                strata_biomes::load(biome).map_err(|e| Failure(e.to_string(), 2))?;
            }
            if let Some(n) = threads {
                rayon::ThreadPoolBuilder::new().num_threads(usize::from(n)).build_global()?;
            }
            let options = strata_bench::terrain::TerrainBenchOptions {
                biomes,
                seed,
                resolution,
                compare_distance,
                max_uniform_triangles: 40_000_000,
                quick,
                out_dir: out,
            };
            let bench = strata_bench::terrain::run(&options, &mut |line| eprintln!("{line}"))?;
            for (biome, rate) in &bench.eval_rates {
                println!("{biome}: field {:.2} M evaluations/s per core", rate / 1e6);
            }
            for (biome, ratio) in strata_bench::terrain::equal_error_ratios(&bench.rows) {
                match ratio {
                    Ratio::At { error_px, ratio } => {
                        println!("{biome}: at {error_px:.3} px mean error uniform needs {ratio:.1}x the triangles")
                    }
                    Ratio::AtLeast { uniform_px, spherical_px, ratio } => println!(
                        "{biome}: uniform at {uniform_px:.3} px needs {ratio:.1}x the triangles of spherical at \
                         {spherical_px:.3} px (a lower bound at equal error)"
                    ),
                }
            }
            for r in bench.rows.iter().filter(|r| r.mesher == "stage") {
                println!(
                    "{}: terrain meshing at preset settings {:.2} s, {:.0} MB peak, {} triangles ({:.2}/px), mean error {:.3} px",
                    r.biome,
                    r.seconds,
                    r.peak_mb,
                    r.triangles,
                    r.triangles as f64 / f64::from(r.pixels),
                    r.error.mean_px
                );
            }
            println!("wrote {} and {}", bench.csv.display(), bench.chart.display());
            Ok(ExitCode::SUCCESS)
        }
        Command::Bench {
            what: BenchCommand::Render { out, biome, seed, resolution: (w, h), reference_samples, noise_level },
        } => {
            let fewest = strata_bench::render::SAMPLES[0];
            if reference_samples <= fewest {
                let message =
                    format!("--reference-samples {reference_samples}: must be above {fewest}, the grid's fewest");
                return Err(Failure(message, 2));
            }
            let (biome_name, preset) = (biome_name(&biome), preset_for(&biome, Some((w, h)))?);
            // The scene of `strata generate --no-render --no-gt`.
            let generate = |dir: &Path| {
                generate_scene(dir, Seed(seed), &biome_name, &preset, (1, 1), &RunOptions::default())
                    .map_err(|Failure(m, _)| m)
            };
            let options = strata_bench::render::RenderBenchOptions {
                resolution: (w, h),
                reference_samples,
                noise_level,
                scene_label: format!("{biome_name} seed {seed}"),
                out_dir: out,
            };
            let bench = strata_bench::render::run(&options, generate, &mut |line| eprintln!("{line}"))?;
            match &bench.choice {
                Some(r) => println!(
                    "fastest under relative RMSE {noise_level}: {}, {:.2} s, relative RMSE {:.4}",
                    r.setting.describe(),
                    r.seconds,
                    r.rel_rmse
                ),
                None => println!("no setting is under relative RMSE {noise_level}"),
            }
            println!("wrote {}, {} and {}", bench.csv.display(), bench.chart.display(), bench.choice_file.display());
            Ok(ExitCode::SUCCESS)
        }
        Command::Bench { what: BenchCommand::Gt { out, biomes, seed, resolution: (w, h), reference, runs } } => {
            let presets = biomes
                .iter()
                .map(|b| Ok((biome_name(b), preset_for(b, Some((w, h)))?)))
                .collect::<Result<Vec<_>, Failure>>()?;
            let scenes = presets
                .iter()
                .map(|(name, preset)| strata_bench::gt::BenchScene {
                    label: format!("{name} seed {seed}"),
                    generate: Box::new(move |dir: &Path| {
                        generate_scene(dir, Seed(seed), name, preset, (1, 1), &RunOptions::default())
                            .map_err(|Failure(m, _)| m)
                    }),
                })
                .collect();
            let options = strata_bench::gt::GtBenchOptions {
                resolution: (w as usize, h as usize),
                reference: reference as usize,
                runs: runs as usize,
                out_dir: out,
            };
            let bench = strata_bench::gt::run(&options, scenes, &mut |line| eprintln!("{line}"))?;
            for r in &bench.references {
                println!(
                    "{}: {} triangles; reference {reference}x{reference}: {} boundary pixels in {:.2} s",
                    r.scene, r.triangles, r.boundary_pixels, r.seconds
                );
            }
            println!("wrote {} and {}", bench.csv.display(), bench.chart.display());
            Ok(ExitCode::SUCCESS)
        }
        Command::Bench { what: BenchCommand::Stability { seeds, resolution, jobs, no_gt, timeout, out, scenes } } => {
            let biomes: Vec<String> = strata_biomes::builtin().into_iter().map(|(n, _)| n.to_owned()).collect();
            check_batch_biomes(&biomes, Some(resolution))?;
            let options = strata_bench::stability::StabilityOptions {
                seeds,
                resolution,
                jobs: default_jobs(jobs),
                gt: !no_gt,
                timeout_seconds: timeout,
                out_dir: out,
                scenes_dir: scenes,
            };
            let exe = std::env::current_exe()?;
            let bench = strata_bench::stability::run(&exe, &biomes, &options, &|line| println!("{line}"))
                .map_err(|e| Failure(e, 2))?;
            println!(
                "{:<13} {:>6} {:>8} {:>8} {:>8} {:>8} {:>8}",
                "biome", "scenes", "failures", "p50 s", "p90 s", "p99 s", "max s"
            );
            for r in &bench.biomes {
                let [p50, p90, p99, max] = r.percentiles;
                println!(
                    "{:<13} {:>6} {:>8} {p50:>8.2} {p90:>8.2} {p99:>8.2} {max:>8.2}",
                    r.biome, r.scenes, r.failures
                );
            }
            let failures: Vec<_> = bench.failures().collect();
            if failures.is_empty() {
                println!("no crashes, errors or hangs in {} scenes", bench.scenes.len());
            }
            for s in &failures {
                let r = &s.result;
                println!(
                    "{} {} seed {}: {} (exit {:?}, signal {:?}); reproduce: {}",
                    r.status.word(),
                    r.biome,
                    r.seed,
                    r.error.as_deref().unwrap_or("?"),
                    r.exit_code,
                    r.signal,
                    r.command
                );
            }
            println!(
                "wrote {}, {}, {} and {}",
                bench.csv.display(),
                bench.biomes_csv.display(),
                bench.chart.display(),
                bench.batch_json.display()
            );
            Ok(if failures.is_empty() { ExitCode::SUCCESS } else { ExitCode::from(1) })
        }
        Command::Asset { generator, seed, count, out, samples, resolution, no_render, denoise, frames } => {
            let templates = creature_studio::templates(&generator);
            if templates.is_none() {
                strata_stage_scatter::find(&generator).map_err(|e| {
                    Failure(format!("{e}; or a creature template ({}), or `creatures`", creature_names()), 2)
                })?;
                if frames.is_some() {
                    return Err(Failure(format!("--frames: `{generator}` is not a creature"), 2));
                }
            }
            let out = out.unwrap_or_else(|| PathBuf::from(format!("out/asset-{generator}")));
            let request = asset::AssetRequest { generator: &generator, seed, count, out: out.clone(), resolution };
            let made = match &templates {
                Some(t) => creature_studio::write_studio(&request, t, frames.unwrap_or((1, 1))),
                None => asset::write_studio(&request),
            }
            .map_err(|e| Failure(e, 1))?;
            for m in &made {
                println!(
                    "asset     {}  {} triangles, {:.2} m tall, {:.3} s",
                    m.layer, m.triangles, m.height, m.seconds
                );
            }
            if !no_render {
                let report = strata_render::render(&out, &studio_render(samples, resolution, denoise))?;
                // A walk is its frames as preview.gif; a still, preview.png.
                let image = report.get("preview_gif").and_then(|v| v.as_str()).unwrap_or("preview.png");
                let sheet = asset::sheet_path(&out, &generator)
                    .with_extension(Path::new(image).extension().unwrap_or_default());
                std::fs::copy(out.join("render").join(image), &sheet)?;
                println!("sheet     {}", sheet.display());
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Materials { family, sheet, resolution, samples, denoise } => {
            let Some(out) = sheet else {
                print!("{}", materials::list(family.as_deref()).map_err(|e| Failure(e, 2))?);
                return Ok(ExitCode::SUCCESS);
            };
            let stats = materials::write_sheet(&out, resolution).map_err(|e| Failure(e, 1))?;
            println!("baked     {} materials in {:.2} s ({} reused)", stats.baked, stats.seconds, stats.reused);
            strata_render::render(&out, &studio_render(samples, resolution, denoise))?;
            let png = out.join("materials.png");
            std::fs::copy(out.join("render/preview.png"), &png)?;
            println!("sheet     {}", png.display());
            Ok(ExitCode::SUCCESS)
        }
        Command::Params { generator, biome } => {
            if let Some(g) = generator.as_deref().and_then(|g| strata_stage_scatter::find(g).ok()) {
                println!("{} (class {}): {}", g.name(), g.class(), g.description());
                for p in describe(g.params()) {
                    println!("{:<40} {:>10}  [{}]  {}", format!("{}.{}", g.name(), p.path), p.value, p.range, p.doc);
                }
            }
            // Every creature template's genome parameters at their defaults (`creatures`: all).
            let templates = generator.as_deref().and_then(creature_studio::templates).unwrap_or_default();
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
    }
}

fn creature_names() -> String {
    strata_creatures::Template::ALL.iter().map(|t| t.name()).collect::<Vec<_>>().join(", ")
}

/// How a studio scene (an asset or a material contact sheet) is rendered: on the CPU, the
/// render program's sampling defaults otherwise.
fn studio_render(samples: u32, resolution: (u32, u32), denoise: bool) -> RenderOptions {
    RenderOptions {
        samples: Some(samples),
        resolution: Some(resolution),
        device: Device::Cpu,
        seed: 0,
        adaptive_threshold: None,
        denoise,
        frames: None,
        preview_surface: false,
        fallback_materials: Vec::new(),
        camera_images: false,
    }
}

/// Materials whose authored family or parameters the library does not accept (a bad edit in
/// an override layer): (prim path, the field and what is wrong).
fn material_problems(stage: &Path) -> Result<Vec<(String, String)>, strata_usd::UsdError> {
    Ok(strata_usd::material_specs(stage)?
        .into_iter()
        .filter_map(|m| strata_materials::check_authored(&m.family, &m.params).err().map(|e| (m.path, e)))
        .collect())
}

fn skip_step(dir: &Path, step: &str, reason: &str) -> Result<(), Failure> {
    println!("{step:<9} skipped: {reason}");
    Manifest::record_step(dir, step, serde_json::json!({ "status": "skipped", "reason": reason }))?;
    Ok(())
}

/// Ground truth for a scene folder (recorded in its manifest) or a stage file.
fn ground_truth(target: &Path, out: &Path, options: &GtOptions) -> Result<(), Failure> {
    let is_scene = target.is_dir();
    let stage = stage_of(target);
    if !stage.is_file() {
        return Err(Failure(format!("{}: no such stage", stage.display()), 2));
    }
    check_stack(&stage)?;
    let spinner = strata_core::progress::Progress::spinner("gt");
    let report = strata_gt::run(&stage, out, options);
    spinner.finish();
    let report = report?;
    println!(
        "gt        ran      load {:.2} s, compute {:.2} s, write {:.2} s ({} objects, {} triangles, {}x{})",
        report.load_seconds,
        report.compute_seconds,
        report.write_seconds,
        report.objects,
        report.triangles,
        report.resolution.0,
        report.resolution.1
    );
    println!("gt        {}", out.display());
    if is_scene {
        let entry = serde_json::json!({ "status": "ran", "report": report });
        Manifest::record_step(target, "gt", entry)?;
    }
    Ok(())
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

/// The default render setting, used when no `--samples` are given: the cheapest setting of
/// `strata bench render` under 2% relative RMSE (docs/bench/render.csv, render_choice.txt):
/// 16 samples denoised with OpenImageDenoise. Asking for samples renders them undenoised
/// unless `--denoise` is given too.
const DEFAULT_SAMPLES: u32 = 16;
const DEFAULT_DENOISE: bool = true;

fn render_scene(dir: &Path, options: &RenderOptions) -> Result<(), Failure> {
    check_stack(&dir.join(&contract().root))?;
    let mut options = options.clone();
    if options.samples.is_none() {
        options.samples = Some(DEFAULT_SAMPLES);
        options.denoise |= DEFAULT_DENOISE;
    }
    if options.resolution.is_none() {
        let stage = strata_usd::ComposedStage::open(&dir.join(&contract().root))?;
        let settings = stage.render_resolution()?.ok_or_else(|| {
            Failure(format!("{}: no UsdRenderSettings resolution; pass --resolution WxH", dir.display()), 2)
        })?;
        options.resolution = Some((settings.width, settings.height));
    }
    for (prim, problem) in material_problems(&dir.join(&contract().root))? {
        eprintln!("strata: warning: {prim}: {problem}; rendering its UsdPreviewSurface fallback");
        options.fallback_materials.push(prim);
    }
    let report = strata_render::render(dir, &options)?;
    let seconds = |key: &str| report.get(key).and_then(|v| v.as_f64()).unwrap_or(f64::NAN);
    let peak = report.get("peak_memory_bytes").and_then(|v| v.as_u64());
    println!(
        "render    ran      import {:.2} s, setup {:.2} s, render {:.2} s{}",
        seconds("import_seconds"),
        seconds("setup_seconds"),
        seconds("render_seconds"),
        megabytes(peak)
    );
    store_metered_exposure(dir, &report, options.preview_surface)?;
    let step = if options.preview_surface { "render-preview-surface" } else { "render" };
    // A video's frames are preview_NNNN.png, shown together in preview.gif.
    let image = report.get("preview_gif").and_then(|v| v.as_str()).unwrap_or("preview.png");
    println!("image     {}", dir.join(step).join(image).display());
    let cameras = report.get("images").and_then(|v| v.as_object()).map_or(0, |m| m.len());
    if cameras > 1 {
        println!("images    {} ({cameras} cameras)", dir.join(strata_render::CAMERA_IMAGES).display());
    }
    let mut entry = serde_json::json!({ "status": "ran" });
    entry["report"] = report;
    Manifest::record_step(dir, step, entry)?;
    Ok(())
}

/// Keeps the exposure a render metered (mode `auto`) in the scene's exposure layer, unless one
/// is stored already, so that later renders hold it; a preview-surface render's meter is not
/// the scene's.
fn store_metered_exposure(dir: &Path, report: &serde_json::Value, preview_surface: bool) -> Result<(), Failure> {
    let exposure = &report["exposure"];
    let Some(ev) = exposure["ev"].as_f64().filter(|_| exposure["metered"].is_object()) else {
        return Ok(());
    };
    if preview_surface || strata_pipeline::exposure::is_stored(dir) {
        return Ok(());
    }
    let fps = report["settings"]["fps"].as_f64().unwrap_or(24.0);
    strata_pipeline::exposure::store(dir, fps, ev)?;
    println!("exposure  metered {ev:+.2} EV, kept in {}", strata_pipeline::exposure::layer_path(dir).display());
    Ok(())
}

fn generate_scene(
    dir: &Path,
    seed: Seed,
    biome: &str,
    preset: &Preset,
    frames: (i64, i64),
    options: &RunOptions,
) -> Result<(), Failure> {
    let camera = strata_stage_camera::CameraStage {
        params: preset.camera.clone(),
        terrain: preset.terrain.shape.clone(),
        scatter: preset.scatter.clone(),
    };
    let terrain = strata_stage_terrain::TerrainStage { params: preset.terrain.clone() };
    let scatter =
        strata_stage_scatter::ScatterStage { params: preset.scatter.clone(), terrain: preset.terrain.shape.clone() };
    let creatures = strata_stage_creatures::CreaturesStage {
        params: preset.creatures.clone(),
        terrain: preset.terrain.shape.clone(),
        scatter: preset.scatter.clone(),
    };
    let fluids = strata_stage_fluids::FluidsStage {
        params: preset.fluids.clone(),
        terrain: preset.terrain.shape.clone(),
        scatter: preset.scatter.clone(),
    };
    let weather = strata_stage_weather::WeatherStage { params: preset.weather.clone() };
    let lights = strata_stage_lights::LightsStage { params: preset.lights.clone() };
    let stages: [&dyn DynStage; 7] = [&camera, &terrain, &scatter, &creatures, &fluids, &weather, &lights];
    let scene = SceneSpec { dir: dir.to_owned(), seed, biome: biome.to_owned(), fps: 24.0, frames };
    let manifest = generate(&scene, &stages, options, |name, record| {
        let status = match record.status {
            StageStatus::Ran => "ran",
            StageStatus::Skipped => "skipped",
        };
        println!("{name:<9} {status:<8} {:.2} s{}", record.wall_seconds, megabytes(record.peak_memory_bytes));
    })?;
    println!("{:<9} {:<8} {:.2} s{}", "stages", "total", manifest.wall_seconds, megabytes(manifest.peak_memory_bytes));
    Ok(())
}

/// Copies the preset's text into the scene folder, so that `strata why` can say which preset
/// field set each parameter, and the scene can be made again from its folder alone.
fn keep_preset(dir: &Path, biome: &str, resolution: Option<(u32, u32)>, stereo: bool) -> Result<(), Failure> {
    let mut text = strata_biomes::source(biome).map_err(|e| Failure(e.to_string(), 2))?;
    if stereo {
        text = format!("# generated with --stereo, which sets [camera] stereo = true\n{text}");
    }
    if let Some((w, h)) = resolution {
        text = format!("# generated with --resolution {w}x{h}, which replaces [camera] width and height\n{text}");
    }
    Ok(strata_imagefiles::write_file(&dir.join(why::PRESET_FILE), text.as_bytes())?)
}

pub(crate) fn megabytes(bytes: Option<u64>) -> String {
    bytes.map_or(String::new(), |b| format!(", peak {:.0} MB", b as f64 / 1e6))
}

fn parse_tolerance(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(t) if t.is_finite() && t >= 0.0 => Ok(t),
        _ => Err(format!("`{text}` is not a tolerance (a number >= 0)")),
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
