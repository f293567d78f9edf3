//! Where the flow is simulated and what it runs over: a world-axis rectangle in front of the
//! camera, its bed (the terrain field, with the scatter stage's rocks as domes), its edges and
//! its inflow. The flow runs along the axis nearest its natural direction: the river's course,
//! the slope's fall line; lava wells from the region's highest ground.

use glam::{DVec2, Vec3};
use strata_fluids::{Edge, Edges, Grid, ShallowWater, Source};
use strata_placement::Obstacle;
use strata_sdf::TerrainSdf;

use crate::params::{FlowKind, FluidsParams};

/// The region laid out, ready to simulate.
pub struct Domain {
    pub grid: Grid,
    pub bed: Vec<f64>,
    /// The still water the flow starts from (and holds downstream), if any.
    pub level: Option<f64>,
    pub edges: Edges,
    pub source: Source,
    /// Unit direction of the flow along its axis.
    pub flow: DVec2,
}

/// Scatter entries whose instances the flow runs around as rocks.
pub const COLLIDER_CLASSES: &[&str] = &["boulder"];

impl Domain {
    /// The water at the start of the settle. Still water starts moving at the inflow's mean
    /// speed through the inflow's cross-section (the settle then only corrects it, instead of
    /// accelerating a whole river from rest).
    pub fn water(&self, p: &FluidsParams) -> ShallowWater {
        let mut sw = ShallowWater::at_rest(self.grid, self.bed.clone(), self.level, p.flow(), self.edges);
        sw.max_steps_per_second = p.max_steps_per_second;
        // The strip is two cells deep: half its depths make one cross-section.
        let section: f64 = 0.5 * self.source.cells.iter().map(|&(k, _)| sw.state.h[k]).sum::<f64>() * self.grid.cell;
        if section > 0.0 {
            let speed = p.flow_amount / section;
            for k in 0..self.grid.len() {
                sw.state.hu[k] = sw.state.h[k] * speed * self.flow.x;
                sw.state.hv[k] = sw.state.h[k] * speed * self.flow.y;
            }
        }
        sw.sources.push(self.source.clone());
        sw
    }
}

/// Lays the region out in front of the camera at `eye` looking along `forward`.
pub fn lay_out(
    p: &FluidsParams,
    field: &TerrainSdf,
    river_heading_deg: Option<f64>,
    rocks: &[Obstacle],
    eye: Vec3,
    forward: Vec3,
) -> Result<Domain, String> {
    let level = field.water_level().map(f64::from);
    let eye2 = eye.truncate().as_dvec2();
    let look = forward.truncate().as_dvec2().try_normalize().unwrap_or(DVec2::X);
    let reach = if p.distance > 0.0 {
        p.distance
    } else {
        first_water(field, eye2, look, level).unwrap_or(0.25 * p.length.min(p.width))
    };
    let centre = eye2 + look * reach;
    let natural = match p.kind {
        FlowKind::River => {
            let h = river_heading_deg.ok_or("kind = \"river\" needs a [terrain.shape.river]")?.to_radians();
            DVec2::new(-libm::sin(h), libm::cos(h))
        }
        FlowKind::Slope | FlowKind::Lava => downhill(field, centre, 0.25 * p.length),
        FlowKind::None => return Err("no flow to lay out".into()),
    };
    if p.kind == FlowKind::River && level.is_none() {
        return Err("kind = \"river\" needs the terrain's water ([terrain.shape.water])".into());
    }
    let flow = if natural.x.abs() >= natural.y.abs() {
        DVec2::new(natural.x.signum(), 0.0)
    } else {
        DVec2::new(0.0, natural.y.signum())
    };
    let half = if flow.x != 0.0 { DVec2::new(p.length, p.width) } else { DVec2::new(p.width, p.length) } * 0.5;
    let grid = Grid::covering(centre - half, centre + half, p.cell);
    let bed = bed(&grid, field, rocks);
    let start = match p.kind {
        FlowKind::River => level,
        _ => None,
    };
    let outflow = if p.kind == FlowKind::River { Edge::Level(level.unwrap_or(0.0)) } else { Edge::Open };
    let side = if p.kind == FlowKind::River { Edge::Wall } else { Edge::Open };
    let edges = edges_for(flow, outflow, side);
    let cells = match p.kind {
        FlowKind::Lava => vent_cells(&grid, &bed),
        _ => inflow_cells(&grid, &bed, flow, start),
    };
    if cells.is_empty() {
        return Err("the inflow edge has no cell to pour into".into());
    }
    let velocity = flow * p.inflow_speed;
    let source = Source { cells, discharge: p.flow_amount, velocity: (velocity.x, velocity.y) };
    Ok(Domain { grid, bed, level: start, edges, source, flow })
}

/// The first point along the view, in 1 m steps out to 300 m, where the ground is below the
/// water, and half a river on.
fn first_water(field: &TerrainSdf, eye: DVec2, look: DVec2, level: Option<f64>) -> Option<f64> {
    let level = level?;
    (1..300).map(f64::from).find(|&d| {
        let q = eye + look * d;
        f64::from(field.height(q.x as f32, q.y as f32)) < level
    })
}

/// The mean fall line over a square of side `2 r` around `at` (the height's gradient, negated).
fn downhill(field: &TerrainSdf, at: DVec2, r: f64) -> DVec2 {
    let h = |q: DVec2| f64::from(field.height(q.x as f32, q.y as f32));
    let mut g = DVec2::ZERO;
    for j in -2..=2 {
        for i in -2..=2 {
            let q = at + DVec2::new(f64::from(i), f64::from(j)) * (0.5 * r);
            g += DVec2::new(h(q + DVec2::X) - h(q - DVec2::X), h(q + DVec2::Y) - h(q - DVec2::Y));
        }
    }
    (-g).try_normalize().unwrap_or(DVec2::X)
}

/// The field's height at each cell centre, raised over each rock to a dome of its height.
fn bed(grid: &Grid, field: &TerrainSdf, rocks: &[Obstacle]) -> Vec<f64> {
    let mut bed: Vec<f64> = (0..grid.len())
        .map(|k| {
            let c = grid.centre(k % grid.nx, k / grid.nx);
            f64::from(field.height(c.x as f32, c.y as f32))
        })
        .collect();
    for rock in rocks {
        // The obstacle's cylinder bounds the rock's box; its body is some three quarters of it.
        let radius = 0.75 * f64::from(rock.radius);
        let (bottom, top) = (f64::from(rock.bottom), f64::from(rock.top));
        let centre = rock.centre.as_dvec2();
        let Some((lo, hi)) = cells_under(grid, centre - radius, centre + radius) else {
            continue;
        };
        for j in lo.1..=hi.1 {
            for i in lo.0..=hi.0 {
                let r = grid.centre(i, j).distance(centre) / radius;
                if r < 1.0 {
                    let b = &mut bed[grid.index(i, j)];
                    *b = b.max(bottom + (top - bottom) * libm::sqrt(1.0 - r * r));
                }
            }
        }
    }
    bed
}

/// The first and last cells (i, j) under the box `lo..hi`, if it overlaps the grid.
fn cells_under(grid: &Grid, lo: DVec2, hi: DVec2) -> Option<((usize, usize), (usize, usize))> {
    let (a, b) = ((lo - grid.origin) / grid.cell, (hi - grid.origin) / grid.cell);
    let (w, h) = (grid.nx as f64, grid.ny as f64);
    if b.x < 0.0 || b.y < 0.0 || a.x >= w || a.y >= h {
        return None;
    }
    let clamp = |v: f64, n: f64| v.clamp(0.0, n - 1.0) as usize;
    Some(((clamp(a.x, w), clamp(a.y, h)), (clamp(b.x, w), clamp(b.y, h))))
}

fn edges_for(flow: DVec2, outflow: Edge, side: Edge) -> Edges {
    let mut e = Edges { west: side, east: side, south: side, north: side };
    // The inflow edge is a wall: water enters through the source, not across it.
    match (flow.x > 0.0, flow.x < 0.0, flow.y > 0.0) {
        (true, _, _) => (e.west, e.east) = (Edge::Wall, outflow),
        (_, true, _) => (e.east, e.west) = (Edge::Wall, outflow),
        (_, _, true) => (e.south, e.north) = (Edge::Wall, outflow),
        _ => (e.north, e.south) = (Edge::Wall, outflow),
    }
    e
}

/// The upstream strip, two cells deep: with still water, its wet cells by depth (the channel
/// carries the inflow); on dry ground, the cells within a metre of the strip's lowest bed.
fn inflow_cells(grid: &Grid, bed: &[f64], flow: DVec2, level: Option<f64>) -> Vec<(usize, f64)> {
    let strip: Vec<usize> = (0..grid.len())
        .filter(|&k| {
            let (i, j) = (k % grid.nx, k / grid.nx);
            match (flow.x > 0.0, flow.x < 0.0, flow.y > 0.0) {
                (true, _, _) => i < 2,
                (_, true, _) => i + 2 >= grid.nx,
                (_, _, true) => j < 2,
                _ => j + 2 >= grid.ny,
            }
        })
        .collect();
    match level {
        Some(l) => strip.into_iter().filter(|&k| bed[k] < l).map(|k| (k, l - bed[k])).collect(),
        None => {
            let lowest = strip.iter().map(|&k| bed[k]).fold(f64::INFINITY, f64::min);
            strip.into_iter().filter(|&k| bed[k] < lowest + 1.0).map(|k| (k, 1.0)).collect()
        }
    }
}

/// A vent of 3 m radius at the region's highest ground within its central half.
fn vent_cells(grid: &Grid, bed: &[f64]) -> Vec<(usize, f64)> {
    let central = |k: usize| {
        let (i, j) = (k % grid.nx, k / grid.nx);
        (grid.nx / 4..3 * grid.nx / 4).contains(&i) && (grid.ny / 4..3 * grid.ny / 4).contains(&j)
    };
    let Some(top) = (0..grid.len()).filter(|&k| central(k)).max_by(|&a, &b| bed[a].total_cmp(&bed[b]).then(b.cmp(&a)))
    else {
        return Vec::new();
    };
    let at = grid.centre(top % grid.nx, top / grid.nx);
    (0..grid.len()).filter(|&k| grid.centre(k % grid.nx, k / grid.nx).distance(at) < 3.0).map(|k| (k, 1.0)).collect()
}
