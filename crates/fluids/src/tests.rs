//! The solver's invariants: mass, rest, determinism across thread counts, blow-up detection.

use glam::DVec2;

use crate::*;

const WATER: FlowParams =
    FlowParams { manning: 0.03, viscosity: 1.0, viscosity_exponent: 6.0, yield_stress: 0.0, vorticity: 0.2 };

/// A 40 x 30 grid of 0.5 m cells over a bumpy bed: a bowl with a mound that breaks the surface.
fn bumpy(params: FlowParams, edges: Edges, level: f64) -> ShallowWater {
    let grid = Grid::covering(DVec2::ZERO, DVec2::new(20.0, 15.0), 0.5);
    let mut bed = Vec::with_capacity(grid.len());
    for j in 0..grid.ny {
        for i in 0..grid.nx {
            let p = grid.centre(i, j);
            let bowl = 0.004 * ((p.x - 10.0).powi(2) + (p.y - 7.5).powi(2));
            let mound = 1.4 * libm::exp(-((p.x - 6.0).powi(2) + (p.y - 5.0).powi(2)) / 4.0);
            bed.push(bowl + mound + 0.05 * libm::sin(1.7 * p.x) * libm::cos(1.3 * p.y));
        }
    }
    ShallowWater::at_rest(grid, bed, Some(level), params, edges)
}

/// Raises the water over a disc: a hump that spreads as waves.
fn add_hump(sw: &mut ShallowWater) {
    for j in 0..sw.grid.ny {
        for i in 0..sw.grid.nx {
            let p = sw.grid.centre(i, j);
            if p.distance(DVec2::new(13.0, 9.0)) < 2.0 {
                sw.state.h[sw.grid.index(i, j)] += 0.4;
            }
        }
    }
}

#[test]
fn a_lake_at_rest_stays_at_rest() {
    // The mound breaks the surface: wet and dry cells meet over a sloping bed.
    let mut sw = bumpy(WATER, Edges::walls(), 1.0);
    let dry = sw.state.h.iter().filter(|&&h| h == 0.0).count();
    assert!(dry > 0 && dry < sw.grid.len(), "{dry} dry cells");
    let start = sw.state.clone();
    sw.advance(5.0).unwrap();
    assert!(sw.steps > 10, "{} steps", sw.steps);
    // `level - bed + bed` is the level only to rounding, so the surface is flat to rounding.
    let moved = start.h.iter().zip(&sw.state.h).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    let fastest = (0..sw.grid.len()).map(|k| sw.velocity(k).0.hypot(sw.velocity(k).1)).fold(0.0, f64::max);
    assert!(moved < 1e-12 && fastest < 1e-12, "depths moved {moved} m, fastest {fastest} m/s");
    let dry_after = sw.state.h.iter().filter(|&&h| h == 0.0).count();
    assert_eq!(dry, dry_after, "the dry cells stay dry");
}

#[test]
fn closed_water_keeps_its_volume_and_an_inflow_adds_exactly_its_discharge() {
    let mut sw = bumpy(WATER, Edges::walls(), 1.0);
    add_hump(&mut sw);
    let before = sw.volume();
    sw.advance(4.0).unwrap();
    let moved = sw.state.hu.iter().any(|&q| q.abs() > 1e-3);
    assert!(moved, "the hump spreads");
    assert!((sw.volume() - before).abs() < 1e-9 * before, "{} -> {}", before, sw.volume());

    let mut fed = bumpy(WATER, Edges::walls(), 1.0);
    let k = fed.grid.index(30, 20);
    fed.sources.push(Source { cells: vec![(k, 1.0), (k + 1, 3.0)], discharge: 0.5, velocity: (1.0, 0.0) });
    let before = fed.volume();
    fed.advance(2.0).unwrap();
    let added = fed.volume() - before;
    assert!((added - 1.0).abs() < 1e-9, "0.5 m^3/s for 2 s added {added} m^3");
}

#[test]
fn water_runs_downhill_and_leaves_through_an_open_edge() {
    // A 5 % slope falling towards the east, water poured at the top.
    let grid = Grid::covering(DVec2::ZERO, DVec2::new(30.0, 6.0), 0.5);
    let bed: Vec<f64> = (0..grid.len()).map(|k| 0.05 * (30.0 - grid.centre(k % grid.nx, k / grid.nx).x)).collect();
    let edges = Edges { east: Edge::Open, ..Edges::walls() };
    let mut sw = ShallowWater::at_rest(grid, bed, None, WATER, edges);
    let inflow: Vec<(usize, f64)> = (0..grid.ny).map(|j| (grid.index(0, j), 1.0)).collect();
    sw.sources.push(Source { cells: inflow, discharge: 0.6, velocity: (0.5, 0.0) });
    sw.advance(40.0).unwrap();
    let east = grid.index(grid.nx - 2, grid.ny / 2);
    assert!(sw.state.h[east] > 0.01, "the flow reaches the far end: {} m", sw.state.h[east]);
    assert!(sw.velocity(east).0 > 0.3, "and runs east: {:?}", sw.velocity(east));
    // In a steady state what leaves balances what comes in: less than 40 s of inflow is held.
    assert!(sw.volume() < 0.6 * 40.0 * 0.8, "{} m^3 held", sw.volume());
}

#[test]
fn viscous_lava_with_a_yield_stress_stops_on_a_gentle_slope() {
    let lava = FlowParams { manning: 0.0, viscosity: 1.0, viscosity_exponent: -3.0, yield_stress: 5.0, vorticity: 0.0 };
    let grid = Grid::covering(DVec2::ZERO, DVec2::new(20.0, 6.0), 0.5);
    let bed: Vec<f64> = (0..grid.len()).map(|k| 0.05 * (20.0 - grid.centre(k % grid.nx, k / grid.nx).x)).collect();
    let mut sw = ShallowWater::at_rest(grid, bed, None, lava, Edges::walls());
    for j in 0..grid.ny {
        for i in 0..6 {
            sw.state.h[grid.index(i, j)] = 0.6;
        }
    }
    sw.advance(20.0).unwrap();
    let front = (0..grid.nx).rev().find(|&i| sw.state.h[grid.index(i, 3)] > 0.01).unwrap();
    assert!(front > 6 && front < grid.nx - 4, "the lava spreads a little and stops: front at cell {front}");
    let fastest = (0..grid.len()).map(|k| sw.velocity(k).0.abs()).fold(0.0, f64::max);
    assert!(fastest < 1e-3, "at rest: {fastest} m/s");
}

fn with_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("thread pool").install(f)
}

#[test]
fn one_two_or_four_threads_give_the_same_bits() {
    let run = || {
        let edges = Edges { east: Edge::Open, west: Edge::Level(1.0), ..Edges::walls() };
        let mut sw = bumpy(WATER, edges, 1.0);
        add_hump(&mut sw);
        sw.sources.push(Source { cells: vec![(sw.grid.index(3, 3), 1.0)], discharge: 0.3, velocity: (0.0, 1.0) });
        sw.advance(3.0).unwrap();
        (sw.steps, sw.state)
    };
    let one = with_threads(1, run);
    assert_eq!(one, with_threads(2, run));
    assert_eq!(one, with_threads(4, run));
}

#[test]
fn a_runaway_inflow_is_caught_with_where_and_when() {
    let mut sw = bumpy(WATER, Edges::walls(), 1.0);
    sw.sources.push(Source { cells: vec![(sw.grid.index(20, 15), 1.0)], discharge: 1e9, velocity: (0.0, 0.0) });
    let e = sw.advance(1.0).unwrap_err();
    let FluidError::BlowUp { time, x, y, .. } = &e;
    assert!(*time < 1.0, "{e}");
    assert!((x - 10.25).abs() < 3.0 && (y - 7.75).abs() < 3.0, "{e}");
    assert!(e.to_string().starts_with("the simulation blew up at t = "), "{e}");

    let mut broken = bumpy(WATER, Edges::walls(), 1.0);
    broken.state.hu[7] = f64::NAN;
    broken.state.h[7] = 0.5;
    let e = broken.advance(1.0).unwrap_err().to_string();
    assert!(e.contains("not finite"), "{e}");
}

/// A channel whose flow hits a rock: the surface covers the water and meets the banks, and
/// the rock's wake throws foam and spray with unique, stable ids.
#[test]
fn a_rock_in_a_stream_makes_a_surface_and_whitewater() {
    let grid = Grid::covering(DVec2::ZERO, DVec2::new(24.0, 8.0), 0.5);
    let bed: Vec<f64> = (0..grid.len())
        .map(|k| {
            let p = grid.centre(k % grid.nx, k / grid.nx);
            let banks = if (p.y - 4.0).abs() > 2.5 { 1.5 } else { 0.0 };
            let rock = if p.distance(DVec2::new(9.0, 4.0)) < 0.8 { 1.2 } else { 0.0 };
            0.02 * (24.0 - p.x) + banks + rock
        })
        .collect();
    let edges = Edges { east: Edge::Open, ..Edges::walls() };
    let mut sw = ShallowWater::at_rest(grid, bed.clone(), None, WATER, edges);
    let inflow: Vec<(usize, f64)> = (5..11).map(|j| (grid.index(0, j), 1.0)).collect();
    sw.sources.push(Source { cells: inflow, discharge: 2.5, velocity: (1.5, 0.0) });
    let params = WhitewaterParams {
        rate: 40.0,
        surface_tension: 0.072,
        spray_particle_scale: 0.01,
        flip_ratio: 0.9,
        lifetime: 2.0,
        max_particles: 5000,
    };
    let mut white = Whitewater::new(params, strata_core::Seed(4));
    sw.advance(20.0).unwrap();
    for _ in 0..24 {
        sw.advance(1.0 / 24.0).unwrap();
        let frame = FlowFrame::of(&sw);
        white.advance(&grid, &bed, &frame, &whitewater::potential(&grid, &frame), 1.0 / 24.0);
    }
    let frame = FlowFrame::of(&sw);
    let s = surface(&grid, &bed, &frame, &whitewater::potential(&grid, &frame));
    assert!(s.mesh.triangles.len() > 100, "{} triangles", s.mesh.triangles.len());
    assert_eq!(s.velocities.len(), s.mesh.positions.len());
    s.mesh.check().unwrap();
    // Every vertex lies on the water or under the ground.
    for p in &s.mesh.positions {
        let (i, j) = grid.cell_at(DVec2::new(p.x.into(), p.y.into())).unwrap();
        let k = grid.index(i, j);
        let on_water = (f64::from(p.z) - bed[k] - sw.state.h[k]).abs() < 1e-4;
        assert!(on_water || f64::from(p.z) < bed[k], "vertex at {p} over a bed at {}", bed[k]);
    }
    let ids: std::collections::BTreeSet<i64> = white.particles.iter().map(|p| p.id).collect();
    assert_eq!(ids.len(), white.particles.len(), "unique ids");
    let spray = white.particles.iter().filter(|p| p.kind == whitewater::Kind::Spray).count();
    assert!(white.particles.len() > 20 && spray > 0, "{} particles, {spray} spray", white.particles.len());
}

fn fire(threads: usize) -> Smoke {
    let grid = VoxelBox { dims: [16, 16, 32], cell: 0.25, origin: glam::DVec3::ZERO };
    let params = SmokeParams {
        max_temp: 1500.0,
        gas_heat: 1.0,
        buoyancy: 12.0,
        burn_rate: 3.0,
        flame_vorticity: 0.5,
        smoke_vorticity: 0.2,
        dissolve_speed: 0.1,
        noise_scale: 1.0,
        noise_strength: 1.0,
        wind: (0.5, 0.0),
        fuel: 4.0,
        smoke: 0.5,
    };
    let emitter = (6..10).flat_map(|i| (6..10).map(move |j| i + 16 * j + 256)).collect();
    let mut s = Smoke::new(grid, params, emitter, strata_core::Seed(9));
    with_threads(threads, || s.advance(2.0, 1.0 / 48.0)).unwrap();
    s
}

/// The fire burns hot at its base, its smoke rises above it, and the run has the same bits on
/// one thread or three.
#[test]
fn a_fire_burns_rises_and_is_the_same_on_any_thread_count() {
    let one = fire(1);
    let three = fire(3);
    assert!(one.density == three.density && one.temperature == three.temperature && one.flame == three.flame);
    let nxy = 16 * 16;
    let layer_sum = |f: &[f32], k: usize| f[k * nxy..(k + 1) * nxy].iter().map(|&v| f64::from(v)).sum::<f64>();
    let height = |f: &[f32]| {
        let total: f64 = (0..32).map(|k| layer_sum(f, k)).sum();
        (0..32).map(|k| k as f64 * layer_sum(f, k)).sum::<f64>() / total
    };
    // Emitted one voxel up, the smoke reaches 1.5 m (6 voxels) above it in 2 s.
    let top = (0..32).rev().find(|&k| layer_sum(&one.density, k) > 0.1).unwrap();
    assert!(top >= 7 && height(&one.density) > 3.0, "smoke rises: top {top}, mean {} voxels", height(&one.density));
    let hottest = one.temperature.iter().copied().fold(0.0f32, f32::max);
    let flame = one.flame.iter().copied().fold(0.0f32, f32::max);
    assert!(hottest > 0.3 && flame > 0.1, "hot {hottest}, flame {flame}");
    assert!(one.density.iter().all(|d| d.is_finite() && *d >= 0.0));
}
