//! `strata bench fluids`: the shallow-water solver's cost against its cell size, on a river
//! like the `simulated_river` preset's (an 18 m channel with banks, rocks in the stream,
//! 40 m^3/s), over a 160 x 80 m region: wall time per simulated second, steps, and the cost
//! of a clip (the settle the stage measured plus 48 frames at 24 fps) projected from it.

use std::path::{Path, PathBuf};
use std::time::Instant;

use glam::DVec2;
use strata_fluids::{Edge, Edges, FlowParams, Grid, ShallowWater, Source};

use crate::chart::{Chart, Series};
use crate::write_atomic;

/// Seconds `simulated_river` settles for at 0.5 m cells (its manifest's `settle_seconds`).
pub const SETTLE_SECONDS: f64 = 62.0;
/// A 48-frame clip at 24 fps.
pub const CLIP_SECONDS: f64 = 2.0;

pub struct FluidsRow {
    pub cell: f64,
    pub cells: usize,
    pub steps: u64,
    pub simulated: f64,
    pub wall: f64,
}

impl FluidsRow {
    pub fn wall_per_second(&self) -> f64 {
        self.wall / self.simulated
    }

    /// The settle and a 48-frame clip at this cell size.
    pub fn projected_clip(&self) -> f64 {
        self.wall_per_second() * (SETTLE_SECONDS + CLIP_SECONDS)
    }
}

pub struct FluidsBench {
    pub rows: Vec<FluidsRow>,
    pub csv: PathBuf,
    pub chart: PathBuf,
}

const WATER: FlowParams =
    FlowParams { manning: 0.03, viscosity: 1.0, viscosity_exponent: 6.0, yield_stress: 0.0, vorticity: 0.3 };

/// The channel: along x, 2.5 m deep, banks rising 3 m over 10 m, a 0.1 % fall, rocks.
fn river(cell: f64) -> ShallowWater {
    let (length, width) = (160.0, 80.0);
    let grid = Grid::covering(DVec2::ZERO, DVec2::new(length, width), cell);
    let rocks: Vec<DVec2> =
        (0..12).map(|k| DVec2::new(20.0 + 11.0 * f64::from(k), 40.0 + 6.0 * (f64::from(k) * 1.7).sin())).collect();
    let bed: Vec<f64> = (0..grid.len())
        .map(|k| {
            let p = grid.centre(k % grid.nx, k / grid.nx);
            let off = ((p.y - width / 2.0).abs() - 9.0).max(0.0);
            let bank = 5.5 * (off / 10.0).min(1.0);
            let rock = rocks.iter().map(|r| 3.0 * (1.0 - p.distance(*r) / 1.5).max(0.0)).fold(0.0, f64::max);
            -2.5 + 0.001 * (length - p.x) + bank + rock
        })
        .collect();
    let edges = Edges { east: Edge::Level(0.0), ..Edges::walls() };
    let mut sw = ShallowWater::at_rest(grid, bed, Some(0.0), WATER, edges);
    let inflow: Vec<(usize, f64)> =
        (0..grid.ny).map(|j| grid.index(0, j)).filter(|&k| sw.state.h[k] > 0.0).map(|k| (k, sw.state.h[k])).collect();
    sw.sources.push(Source { cells: inflow, discharge: 40.0, velocity: (1.0, 0.0) });
    sw
}

/// Times `seconds` of flow at each cell size; writes `fluids.csv` and `fluids.png` in `out`.
pub fn run(out: &Path, cells: &[f64], seconds: f64, log: &mut dyn FnMut(&str)) -> Result<FluidsBench, String> {
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let mut rows = Vec::new();
    for &cell in cells {
        let mut sw = river(cell);
        let start = Instant::now();
        sw.advance(seconds).map_err(|e| format!("cell {cell} m: {e}"))?;
        let row = FluidsRow {
            cell,
            cells: sw.grid.len(),
            steps: sw.steps,
            simulated: seconds,
            wall: start.elapsed().as_secs_f64(),
        };
        log(&format!(
            "cell {:>5.2} m  {:>8} cells  {:>6} steps  {:>8.3} s per simulated s  clip {:>8.1} s",
            cell,
            row.cells,
            row.steps,
            row.wall_per_second(),
            row.projected_clip()
        ));
        rows.push(row);
    }
    let csv = out.join("fluids.csv");
    let mut text = String::from(
        "cell_m,cells,steps,simulated_s,wall_s,wall_per_simulated_s,steps_per_simulated_s,projected_clip_s\n",
    );
    for r in &rows {
        text += &format!(
            "{},{},{},{},{:.3},{:.4},{:.1},{:.1}\n",
            r.cell,
            r.cells,
            r.steps,
            r.simulated,
            r.wall,
            r.wall_per_second(),
            r.steps as f64 / r.simulated,
            r.projected_clip()
        );
    }
    write_atomic(&csv, text.as_bytes())?;
    let chart = out.join("fluids.png");
    let points = rows
        .iter()
        .map(|r| (r.cells as f64, [r.wall_per_second(), r.steps as f64 / r.simulated, r.projected_clip()]))
        .collect();
    Chart {
        title: "Shallow-water river: cost against grid size",
        x_label: "cells",
        panels: ["wall s per simulated s", "steps per simulated s", "settle + 48 frames, s"],
        series: vec![Series { label: "160 x 80 m river".into(), group: "river".into(), style: "solver", points }],
    }
    .draw(&chart)?;
    Ok(FluidsBench { rows, csv, chart })
}
