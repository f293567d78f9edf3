//! `strata bench ...`: the benchmarks, each a measured table as CSV with a PNG chart
//! (`strata-bench` measures; this prints the figures that matter).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Subcommand;
use strata_bench::terrain::Ratio;
use strata_core::Seed;
use strata_pipeline::RunOptions;

use crate::batch::{check_biomes, default_jobs};
use crate::generate::{biome_name, generate_scene, preset_for};
use crate::{Failure, check_stack, parse_resolution, parse_timeout, stage_of};

#[derive(Subcommand)]
pub(crate) enum BenchCommand {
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

pub(crate) fn run(what: BenchCommand) -> Result<ExitCode, Failure> {
    match what {
        BenchCommand::Mitsuba { dir, resolution, samples, csv } => {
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
        BenchCommand::Frame { folder, csv } => {
            let rows = strata_bench::frame::run(&folder, &csv, &mut |line| println!("{line}"))?;
            println!("csv       {} ({} frames)", csv.display(), rows.len());
            Ok(ExitCode::SUCCESS)
        }
        BenchCommand::Materials { out, size } => {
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
        BenchCommand::Fluids { out, cells, seconds } => {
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
        BenchCommand::Plants { out, seeds } => {
            let bench = strata_bench::plants::run(&out, seeds, &mut |line| println!("{line}"))?;
            let total: f64 =
                bench.rows.iter().filter(|r| r.detail == strata_plants::Detail::Near).map(|r| r.median_ms).sum();
            println!("one near asset of every generator: {:.2} s on one thread", total / 1e3);
            println!("wrote {} and {}", bench.csv.display(), bench.chart.display());
            Ok(ExitCode::SUCCESS)
        }
        BenchCommand::Terrain { out, seed, biomes, resolution, compare_distance, quick, threads } => {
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
        BenchCommand::Render { out, biome, seed, resolution: (w, h), reference_samples, noise_level } => {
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
        BenchCommand::Gt { out, biomes, seed, resolution: (w, h), reference, runs } => {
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
        BenchCommand::Stability { seeds, resolution, jobs, no_gt, timeout, out, scenes } => {
            let biomes: Vec<String> = strata_biomes::builtin().into_iter().map(|(n, _)| n.to_owned()).collect();
            check_biomes(&biomes, Some(resolution))?;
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
    }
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
