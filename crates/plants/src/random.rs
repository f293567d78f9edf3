//! Small random draws on the portable PCG stream (libm for the transcendental functions).

use rand::RngExt;
use strata_core::Rng;

/// Uniform in 0..1.
pub fn unit(rng: &mut Rng) -> f32 {
    rng.random::<f32>()
}

/// Uniform in -1..1.
pub fn signed(rng: &mut Rng) -> f32 {
    2.0 * rng.random::<f32>() - 1.0
}

/// Uniform in lo..hi.
pub fn between(rng: &mut Rng, lo: f32, hi: f32) -> f32 {
    lo + (hi - lo) * rng.random::<f32>()
}

/// A standard normal draw (Box-Muller), cut at three deviations so no outlier breaks a shape.
pub fn gauss(rng: &mut Rng) -> f32 {
    let u = rng.random::<f32>().max(1e-7);
    let v = rng.random::<f32>();
    let g = libm::sqrtf(-2.0 * libm::logf(u)) * libm::cosf(std::f32::consts::TAU * v);
    g.clamp(-3.0, 3.0)
}
