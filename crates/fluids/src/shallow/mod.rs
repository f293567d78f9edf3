//! Depth-averaged shallow water over a bed: the flow of rivers, cascades and lava as a height
//! field, first-order finite volumes (hydrostatic reconstruction with HLL, [`flux`]), wetting
//! and drying, Manning friction, a laminar (viscous) drag with a yield stress for lava, and
//! vorticity confinement against the scheme's numerical diffusion of eddies ([`forces`]).
//!
//! Determinism: each step computes every face from the previous state and every cell from
//! its faces, in rows that threads take whole and write by index; the one reduction (the
//! fastest wave, for the time step) is a maximum, which no order changes. So a run gives the
//! same bits on any thread count.

pub mod flux;
mod forces;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::FluidError;
use crate::grid::Grid;
use flux::{FaceFlux, G, Side, face_flux, velocity};
pub use forces::Source;

/// The slowest wave a step is sized for, m/s.
const MIN_WAVE: f64 = 1.0;

/// Courant number of the unsplit 2D update (at most 0.5 for first order).
const CFL: f64 = 0.45;

/// The flow's parameters (Table 5's liquid ones that a depth-averaged flow has).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct FlowParams {
    /// Manning's bed roughness, s/m^(1/3) (0.03 a natural channel, 0 none).
    pub manning: f64,
    /// Kinematic viscosity `viscosity * 10^-viscosity_exponent`, m^2/s, as Blender's fluid
    /// writes it: a laminar drag `3 nu u / h^2` on the bed (water: negligible; lava: 1e2-1e4).
    pub viscosity: f64,
    pub viscosity_exponent: f64,
    /// Bingham yield stress over density, m^2/s^2: a slower flow than this can drive stops.
    pub yield_stress: f64,
    /// Vorticity confinement strength (0: none).
    pub vorticity: f64,
}

impl FlowParams {
    pub fn kinematic_viscosity(&self) -> f64 {
        self.viscosity * libm::pow(10.0, -self.viscosity_exponent)
    }
}

/// What bounds the grid on one edge.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Edge {
    /// Nothing crosses.
    Wall,
    /// Water leaves freely (the state beyond equals the state inside).
    Open,
    /// Still water at this level beyond the edge (a lake or a river downstream).
    Level(f64),
}

/// The four edges: west (x min), east (x max), south (y min), north (y max).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Edges {
    pub west: Edge,
    pub east: Edge,
    pub south: Edge,
    pub north: Edge,
}

impl Edges {
    pub fn walls() -> Edges {
        Edges { west: Edge::Wall, east: Edge::Wall, south: Edge::Wall, north: Edge::Wall }
    }
}

/// Depth and discharge per cell.
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    pub h: Vec<f64>,
    pub hu: Vec<f64>,
    pub hv: Vec<f64>,
}

pub struct ShallowWater {
    pub grid: Grid,
    /// Bed height per cell, m.
    pub bed: Vec<f64>,
    pub state: State,
    pub params: FlowParams,
    pub edges: Edges,
    pub sources: Vec<Source>,
    /// Simulated time, s.
    pub time: f64,
    pub steps: u64,
    /// The steps of one `advance` that count as a blow-up.
    pub max_steps_per_second: f64,
}

impl ShallowWater {
    /// Still water at `level` wherever the bed is below it (a lake at rest), dry elsewhere.
    pub fn at_rest(grid: Grid, bed: Vec<f64>, level: Option<f64>, params: FlowParams, edges: Edges) -> ShallowWater {
        assert_eq!(bed.len(), grid.len(), "one bed height per cell");
        let h: Vec<f64> = bed.iter().map(|&b| level.map_or(0.0, |l| (l - b).max(0.0))).collect();
        let n = h.len();
        ShallowWater {
            grid,
            bed,
            state: State { h, hu: vec![0.0; n], hv: vec![0.0; n] },
            params,
            edges,
            sources: Vec::new(),
            time: 0.0,
            steps: 0,
            max_steps_per_second: 20_000.0,
        }
    }

    /// Water volume, m^3, summed in cell order.
    pub fn volume(&self) -> f64 {
        self.state.h.iter().sum::<f64>() * self.grid.cell * self.grid.cell
    }

    /// Velocity of cell `k`, m/s.
    pub fn velocity(&self, k: usize) -> (f64, f64) {
        let h = self.state.h[k];
        (velocity(h, self.state.hu[k]), velocity(h, self.state.hv[k]))
    }

    /// The fastest signal over the grid, m/s: |u| + sqrt(g h) along either axis.
    fn fastest_wave(&self) -> f64 {
        let nx = self.grid.nx;
        (0..self.grid.ny)
            .into_par_iter()
            .map(|j| {
                (j * nx..(j + 1) * nx).fold(0.0f64, |m, k| {
                    let (u, v) = self.velocity(k);
                    let c = libm::sqrt(G * self.state.h[k]);
                    m.max(u.abs().max(v.abs()) + c)
                })
            })
            .reduce(|| 0.0, f64::max)
    }

    /// Simulates `seconds` more, in as many CFL-bounded steps as that takes, the last one cut
    /// to land on the time exactly. Stops with an error on a non-finite or runaway state.
    pub fn advance(&mut self, seconds: f64) -> Result<(), FluidError> {
        let end = self.time + seconds;
        let budget = (seconds * self.max_steps_per_second).ceil() as u64 + 1;
        let mut taken = 0u64;
        while self.time < end {
            let wave = self.fastest_wave();
            if !wave.is_finite() {
                return Err(self.blow_up("a depth or velocity is not finite"));
            }
            // Still or dry water still takes short steps: an inflow may start it moving.
            let dt = (CFL * self.grid.cell / wave.max(MIN_WAVE)).min(end - self.time);
            taken += 1;
            if taken > budget {
                return Err(self.blow_up(&format!(
                    "the CFL condition asks for more than {:.0} steps per second (fastest wave {wave:.1} m/s)",
                    self.max_steps_per_second
                )));
            }
            self.step(dt)?;
            // The last step lands on `end` exactly (its dt is `end - time`).
            self.time = if self.time + dt >= end || end - (self.time + dt) < 1e-12 { end } else { self.time + dt };
        }
        Ok(())
    }

    fn blow_up(&self, what: &str) -> FluidError {
        let worst = (0..self.grid.len())
            .find(|&k| !(self.state.h[k].is_finite() && self.state.hu[k].is_finite() && self.state.hv[k].is_finite()))
            .unwrap_or_else(|| {
                let speed = |k: usize| {
                    let (u, v) = self.velocity(k);
                    u.hypot(v)
                };
                (0..self.grid.len()).fold(0, |best, k| if speed(k) > speed(best) { k } else { best })
            });
        let at = self.grid.centre(worst % self.grid.nx, worst / self.grid.nx);
        FluidError::BlowUp { time: self.time, x: at.x, y: at.y, what: what.to_owned() }
    }

    /// One step of `dt` seconds: fluxes through every face, the conservative update, then
    /// sources, friction and confinement.
    pub fn step(&mut self, dt: f64) -> Result<(), FluidError> {
        let (xf, yf) = self.face_fluxes();
        let g = self.grid;
        let (nx, ratio) = (g.nx, dt / g.cell);
        let old = &self.state;
        let mut next = State { h: vec![0.0; g.len()], hu: vec![0.0; g.len()], hv: vec![0.0; g.len()] };
        next.h.par_chunks_mut(nx).zip(next.hu.par_chunks_mut(nx)).zip(next.hv.par_chunks_mut(nx)).enumerate().for_each(
            |(j, ((h, hu), hv))| {
                for i in 0..nx {
                    let k = j * nx + i;
                    let (w, e) = (xf[j * (nx + 1) + i], xf[j * (nx + 1) + i + 1]);
                    let (s, n) = (yf[j * nx + i], yf[(j + 1) * nx + i]);
                    h[i] = old.h[k] - ratio * (e.mass - w.mass + n.mass - s.mass);
                    hu[i] = old.hu[k] - ratio * (e.normal_left - w.normal_right + n.tangent - s.tangent);
                    hv[i] = old.hv[k] - ratio * (e.tangent - w.tangent + n.normal_left - s.normal_right);
                    if h[i] <= VELOCITY_FLOOR {
                        // Rounding can leave a hair below zero on a drying cell.
                        h[i] = h[i].max(0.0);
                        hu[i] = 0.0;
                        hv[i] = 0.0;
                    }
                }
            },
        );
        self.state = next;
        forces::add_sources(self, dt);
        forces::bed_drag(self, dt);
        if self.params.vorticity > 0.0 {
            forces::confine_vorticity(self, dt);
        }
        self.steps += 1;
        if self.state.h.par_iter().any(|h| !h.is_finite() || *h > MAX_DEPTH) {
            return Err(self.blow_up(&format!("a depth is not finite or above {MAX_DEPTH} m")));
        }
        Ok(())
    }

    /// The side of cell `k` seen across an x face (normal u) or a y face (normal v).
    fn side(&self, k: usize, across_x: bool) -> Side {
        let (u, v) = self.velocity(k);
        let (normal, tangent) = if across_x { (u, v) } else { (v, u) };
        Side { h: self.state.h[k], normal, tangent, bed: self.bed[k] }
    }

    /// The state beyond an edge, from the cell inside it.
    fn ghost(&self, inside: Side, edge: Edge) -> Side {
        match edge {
            Edge::Wall => Side { normal: -inside.normal, ..inside },
            Edge::Open => inside,
            Edge::Level(level) => Side { h: (level - inside.bed).max(0.0), ..inside },
        }
    }

    /// Fluxes through the (nx + 1) x ny faces normal to x and the nx x (ny + 1) normal to y.
    fn face_fluxes(&self) -> (Vec<FaceFlux>, Vec<FaceFlux>) {
        let (nx, ny) = (self.grid.nx, self.grid.ny);
        let mut xf = vec![FaceFlux::default(); (nx + 1) * ny];
        xf.par_chunks_mut(nx + 1).enumerate().for_each(|(j, row)| {
            for (i, face) in row.iter_mut().enumerate() {
                let left = if i > 0 { Some(self.side(j * nx + i - 1, true)) } else { None };
                let right = if i < nx { Some(self.side(j * nx + i, true)) } else { None };
                *face = match (left, right) {
                    (Some(l), Some(r)) => face_flux(l, r),
                    (None, Some(r)) => face_flux(mirror(self.ghost(mirror(r), self.edges.west)), r),
                    (Some(l), None) => face_flux(l, self.ghost(l, self.edges.east)),
                    (None, None) => unreachable!("a row has cells"),
                };
            }
        });
        let mut yf = vec![FaceFlux::default(); nx * (ny + 1)];
        yf.par_chunks_mut(nx).enumerate().for_each(|(j, row)| {
            for (i, face) in row.iter_mut().enumerate() {
                let below = if j > 0 { Some(self.side((j - 1) * nx + i, false)) } else { None };
                let above = if j < ny { Some(self.side(j * nx + i, false)) } else { None };
                *face = match (below, above) {
                    (Some(b), Some(a)) => face_flux(b, a),
                    (None, Some(a)) => face_flux(mirror(self.ghost(mirror(a), self.edges.south)), a),
                    (Some(b), None) => face_flux(b, self.ghost(b, self.edges.north)),
                    (None, None) => unreachable!("a column has cells"),
                };
            }
        });
        (xf, yf)
    }
}

/// A side seen from the other direction (the ghost of a west or south edge is built as if
/// the edge were on the east, then turned back).
fn mirror(s: Side) -> Side {
    Side { normal: -s.normal, ..s }
}

/// Depths at or below this hold no momentum after an update, m.
const VELOCITY_FLOOR: f64 = flux::VELOCITY_DEPTH;

/// No terrain flow is this deep: a deeper cell means the scheme has blown up, m.
const MAX_DEPTH: f64 = 1.0e4;
