//! The run: the settle from still water (or a dry bed) until the flow stops changing, then one
//! step per frame, with whitewater carried along. A still needs only the settle and the frames
//! it samples for motion blur.

use strata_core::Seed;
use strata_fluids::whitewater::{self, Particle};
use strata_fluids::{FlowFrame, FluidError, ShallowWater, Whitewater};

use crate::params::FluidsParams;

/// One sampled frame: the flow, its whiteness per cell, the particles alive.
pub struct Sampled {
    pub code: f64,
    pub flow: FlowFrame,
    pub whiteness: Vec<f32>,
    pub particles: Vec<Particle>,
}

pub struct Run {
    pub frames: Vec<Sampled>,
    /// Simulated seconds before the first frame, and how many of them the flow took to settle.
    pub settle_seconds: f64,
    /// The flow's change over the settle's last second, m/s per s.
    pub settle_change: f64,
    pub steps: u64,
}

/// The settle's unit: the flow's change is measured over each second.
const SETTLE_WINDOW: f64 = 1.0;

pub fn run(mut sw: ShallowWater, p: &FluidsParams, seed: Seed, codes: &[f64], fps: f64) -> Result<Run, FluidError> {
    let mut previous = FlowFrame::of(&sw);
    let mut settled = 0.0;
    let mut change = f64::INFINITY;
    while settled < p.settle_max {
        let window = SETTLE_WINDOW.min(p.settle_max - settled);
        sw.advance(window)?;
        settled += window;
        let now = FlowFrame::of(&sw);
        change = mean_change(&previous, &now) / window;
        previous = now;
        if settled >= p.settle_min && change < p.settle_tolerance {
            break;
        }
    }
    let dt = 1.0 / fps;
    let mut white = p.whitewater.enabled.then(|| Whitewater::new(p.whitewater.params(), seed.child("whitewater")));
    // Foam is already on the water at the first frame: the particles' last lifetime of the
    // settle runs frame by frame.
    if let Some(white) = white.as_mut() {
        let warm = (p.whitewater.lifetime * fps).ceil() as usize;
        for _ in 0..warm {
            sw.advance(dt)?;
            let flow = FlowFrame::of(&sw);
            white.advance(&sw.grid, &sw.bed, &flow, &whitewater::potential(&sw.grid, &flow), dt);
        }
        settled += warm as f64 * dt;
    }
    let mut frames = Vec::with_capacity(codes.len());
    for (k, &code) in codes.iter().enumerate() {
        if k > 0 {
            sw.advance((code - codes[k - 1]) * dt)?;
        }
        let flow = FlowFrame::of(&sw);
        let whiteness = whitewater::potential(&sw.grid, &flow);
        let particles = match white.as_mut() {
            Some(white) => {
                if k > 0 {
                    white.advance(&sw.grid, &sw.bed, &flow, &whiteness, (code - codes[k - 1]) * dt);
                }
                white.particles.clone()
            }
            None => Vec::new(),
        };
        frames.push(Sampled { code, flow, whiteness, particles });
    }
    Ok(Run { frames, settle_seconds: settled, settle_change: change, steps: sw.steps })
}

/// Mean change of the velocity over the cells wet in either frame, m/s (summed in cell order).
fn mean_change(a: &FlowFrame, b: &FlowFrame) -> f64 {
    let (mut sum, mut n) = (0.0f64, 0u64);
    for k in 0..a.h.len() {
        if a.is_wet(k) || b.is_wet(k) {
            sum += f64::from((a.u[k] - b.u[k]).hypot(a.v[k] - b.v[k]));
            n += 1;
        }
    }
    if n == 0 { 0.0 } else { sum / n as f64 }
}
