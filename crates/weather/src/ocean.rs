//! A tiled ocean (Tessendorf, "Simulating Ocean Water", 2001): random complex amplitudes
//! drawn from a JONSWAP spectrum on an N x N grid of wave vectors, advanced in time by the
//! deep-water dispersion ω = sqrt(g k) and summed by an inverse FFT. The sum holds only wave
//! vectors k = 2π(m, n)/L, so the surface repeats exactly every L metres in x and y.
//!
//! Heights and the horizontal "choppy" displacement come from the same amplitudes; foam marks
//! where the displacement folds the surface (the Jacobian of the horizontal map drops).

mod jonswap;

use glam::Vec3;
use rand::RngExt;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use strata_core::preset::{Params, Visitor};
use strata_core::{Rng, Seed};

use crate::fft::{Complex, InverseFft};
use crate::wind::Wind;
pub use jonswap::{G, Jonswap};

/// Named parameters of the ocean surface.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields, default)]
#[params(rules = Self::rules)]
pub struct OceanParams {
    /// side of the repeating square tile (m)
    ///
    /// Side of the square tile, m; the surface repeats with this period.
    #[param(range = 10.0..=5000.0, default = 256.0, unit = "m")]
    pub tile_size: f64,
    /// grid points along a tile side (a power of two)
    ///
    /// Grid points along each side (a power of two; others are rounded up to one).
    #[param(range = 16..=1024, default = 256)]
    pub resolution: i64,
    /// factor on every wave's height
    ///
    /// Factor on every wave's height (1: the spectrum's own sea state).
    #[param(range = 0.0..=4.0, default = 1.0)]
    pub amplitude: f64,
    /// factor on the horizontal displacement (0: none)
    #[param(range = 0.0..=2.0, default = 1.0)]
    pub choppiness: f64,
    /// waves shorter than this fade (m)
    ///
    /// Waves much shorter than this are damped by exp(-k² l²), m.
    #[param(range = 0.0..=10.0, default = 0.2, unit = "m")]
    pub small_wave_cutoff: f64,
    /// distance the wind has blown over the water (km)
    ///
    /// Distance over which the wind has blown on the water, km (longer: larger waves).
    #[param(range = 1.0..=2000.0, default = 100.0)]
    pub fetch_km: f64,
    /// JONSWAP peak enhancement gamma
    ///
    /// JONSWAP peak enhancement γ (1: Pierson-Moskowitz, 3.3: the JONSWAP mean).
    #[param(range = 1.0..=7.0, default = 3.3)]
    pub peak_enhancement: f64,
    /// Jacobian below which the surface foams
    ///
    /// Jacobian below which the surface foams (1: foam wherever it is compressed at all).
    #[param(range = 0.05..=1.0, default = 0.7)]
    pub foam_threshold: f64,
}

impl OceanParams {
    fn rules(&self, v: &mut dyn Visitor) {
        v.rule("resolution", self.resolution > 0 && (self.resolution as u64).is_power_of_two(), "a power of two");
    }
}

/// One wave vector of the grid with its two random amplitudes.
#[derive(Clone, Copy, Debug)]
struct Mode {
    kx: f64,
    ky: f64,
    omega: f64,
    /// h0(k), the amplitude of the wave travelling toward +k.
    h0: Complex,
    /// conj(h0(-k)), which keeps the summed field real.
    h0_opposite_conj: Complex,
}

impl Mode {
    /// h(k, t) = h0(k) e^(-iωt) + conj(h0(-k)) e^(iωt): each wave travels along its own k.
    fn height(&self, t: f64) -> Complex {
        let turn = Complex::from_angle(self.omega * t);
        self.h0 * turn.conj() + self.h0_opposite_conj * turn
    }

    fn k_length(&self) -> f64 {
        libm::sqrt(self.kx * self.kx + self.ky * self.ky)
    }

    /// Spectral coefficients of the six fields the tile needs, for this mode at time t.
    fn fields(&self, t: f64, choppiness: f64) -> [Complex; FIELDS] {
        let h = self.height(t);
        let k = self.k_length();
        if k == 0.0 {
            return [h, Complex::ZERO, Complex::ZERO, Complex::ZERO, Complex::ZERO, Complex::ZERO];
        }
        // D = Σ i (k/|k|) h e^(ik·x): points move toward the crests, as in a Gerstner wave,
        // so crests sharpen. Its derivatives multiply by i k once more.
        let chop = h.scale(choppiness / k);
        [
            h,
            chop.scale(self.kx).times_i(),
            chop.scale(self.ky).times_i(),
            chop.scale(-self.kx * self.kx),
            chop.scale(-self.ky * self.ky),
            chop.scale(-self.kx * self.ky),
        ]
    }
}

/// Height, displacement x, y, and the displacement's derivatives xx, yy, xy.
const FIELDS: usize = 6;

/// The random sea of one tile: its wave amplitudes, ready to be summed at any time.
#[derive(Clone, Debug)]
pub struct OceanSpectrum {
    n: usize,
    size: f64,
    choppiness: f64,
    foam_threshold: f64,
    /// One mode per grid cell in FFT order (row = y wave number, column = x), the Nyquist
    /// row and column zero so the sum is exactly real.
    modes: Vec<Mode>,
}

impl OceanSpectrum {
    /// Draws the amplitudes. Parameters are clamped into their ranges; the same seed gives
    /// the same sea on every machine.
    pub fn new(params: &OceanParams, wind: &Wind, seed: Seed) -> Self {
        let params = &params.clamped();
        let n = (params.resolution as u32 as usize).next_power_of_two();
        let size = f64::from(params.tile_size as f32);
        let amplitude = f64::from(params.amplitude as f32);
        let cutoff = f64::from(params.small_wave_cutoff as f32);
        let dir = wind.direction();
        let sea = Jonswap::new(
            f64::from(wind.speed_mps()),
            [f64::from(dir.x), f64::from(dir.y)],
            f64::from(params.fetch_km as f32) * 1e3,
            f64::from(params.peak_enhancement as f32),
        );

        let dk = std::f64::consts::TAU / size;
        let wave_number = |i: usize| if i < n / 2 { i as f64 } else { i as f64 - n as f64 };
        let nyquist = |i: usize| n > 1 && i == n / 2;
        // h0 = (ξ1 + iξ2) sqrt(E Δk) / 2: E|h0|² = E Δk / 2, and with the opposite mode the
        // field's variance is Σ E Δk, the spectrum's integral.
        let mut rng = seed.child("ocean").rng();
        let h0: Vec<Complex> = (0..n * n)
            .map(|index| {
                let (row, col) = (index / n, index % n);
                let (xi1, xi2) = gaussian_pair(&mut rng);
                if nyquist(row) || nyquist(col) {
                    return Complex::ZERO;
                }
                let (kx, ky) = (wave_number(col) * dk, wave_number(row) * dk);
                let damping = libm::exp(-(kx * kx + ky * ky) * cutoff * cutoff);
                let variance = sea.wavevector_density(kx, ky) * damping * dk * dk;
                Complex::new(xi1, xi2).scale(amplitude * libm::sqrt(variance) / 2.0)
            })
            .collect();
        let opposite = |i: usize| (n - i) % n;
        let modes = (0..n * n)
            .map(|index| {
                let (row, col) = (index / n, index % n);
                let (kx, ky) = (wave_number(col) * dk, wave_number(row) * dk);
                Mode {
                    kx,
                    ky,
                    omega: libm::sqrt(G * libm::sqrt(kx * kx + ky * ky)),
                    h0: h0[index],
                    h0_opposite_conj: h0[opposite(row) * n + opposite(col)].conj(),
                }
            })
            .collect();
        OceanSpectrum {
            n,
            size,
            choppiness: f64::from(params.choppiness as f32),
            foam_threshold: f64::from(params.foam_threshold as f32),
            modes,
        }
    }

    /// Grid points along a side.
    pub fn resolution(&self) -> usize {
        self.n
    }

    /// The tile's side and period, m.
    pub fn size(&self) -> f32 {
        self.size as f32
    }

    /// The significant wave height 4 sqrt(variance) of the drawn amplitudes, m. Waves only
    /// travel downwind, so no two modes interfere and the tile's variance is this at any time.
    pub fn significant_wave_height(&self) -> f32 {
        let variance: f64 = self.modes.iter().map(|m| 2.0 * (m.h0.re * m.h0.re + m.h0.im * m.h0.im)).sum();
        (4.0 * libm::sqrt(variance)) as f32
    }

    /// The height at (x, y) m and time t s, summed wave by wave: exact and O(N²) per point,
    /// for tests and a few sample points.
    pub fn height_at(&self, x: f32, y: f32, t: f32) -> f32 {
        self.direct_sum(x, y, t)[0] as f32
    }

    /// The surface point's offset (dx, dy, height) at rest position (x, y), summed wave by wave.
    pub fn displacement_at(&self, x: f32, y: f32, t: f32) -> Vec3 {
        let [h, dx, dy, ..] = self.direct_sum(x, y, t);
        Vec3::new(dx as f32, dy as f32, h as f32)
    }

    fn direct_sum(&self, x: f32, y: f32, t: f32) -> [f64; FIELDS] {
        let (x, y, t) = (f64::from(x), f64::from(y), f64::from(t));
        let mut sum = [0.0; FIELDS];
        for mode in self.modes.iter().filter(|m| m.h0 != Complex::ZERO || m.h0_opposite_conj != Complex::ZERO) {
            let phase = Complex::from_angle(mode.kx * x + mode.ky * y);
            for (total, coefficient) in sum.iter_mut().zip(mode.fields(t, self.choppiness)) {
                *total += (coefficient * phase).re;
            }
        }
        sum
    }

    /// The whole tile at time t by inverse FFT.
    pub fn tile(&self, t: f32) -> OceanTile {
        let n = self.n;
        let t = f64::from(t);
        let coefficients: Vec<[Complex; FIELDS]> =
            self.modes.par_iter().map(|m| m.fields(t, self.choppiness)).collect();
        let fft = InverseFft::new(n);
        let fields: Vec<Vec<f32>> = (0..FIELDS)
            .into_par_iter()
            .map(|f| {
                let mut grid: Vec<Complex> = coefficients.iter().map(|c| c[f]).collect();
                fft.run_2d(&mut grid);
                grid.iter().map(|c| c.re as f32).collect()
            })
            .collect();
        let [heights, displacement_x, displacement_y, dxx, dyy, dxy] =
            <[Vec<f32>; FIELDS]>::try_from(fields).expect("six fields");
        let foam = (0..n * n).map(|i| self.foam(dxx[i], dyy[i], dxy[i])).collect();
        OceanTile { n, size: self.size as f32, heights, displacement_x, displacement_y, foam }
    }

    /// Foam in 0..1 from the Jacobian J of (x, y) -> (x + Dx, y + Dy): 0 at J >= threshold,
    /// rising to 1 where the surface folds over (J <= 0).
    fn foam(&self, dxx: f32, dyy: f32, dxy: f32) -> f32 {
        let jacobian = f64::from((1.0 + dxx) * (1.0 + dyy) - dxy * dxy);
        ((self.foam_threshold - jacobian) / self.foam_threshold).clamp(0.0, 1.0) as f32
    }
}

/// Two independent standard normal numbers (Box-Muller, libm, so portable).
fn gaussian_pair(rng: &mut Rng) -> (f64, f64) {
    let u1 = 1.0 - rng.random::<f64>(); // in (0, 1]: the logarithm stays finite
    let u2 = rng.random::<f64>();
    let radius = libm::sqrt(-2.0 * libm::log(u1));
    let angle = std::f64::consts::TAU * u2;
    (radius * libm::cos(angle), radius * libm::sin(angle))
}

/// One period of the surface on its grid. Grid point (i, j) rests at (i, j) · size / n;
/// arrays are row-major with x fastest: index j * n + i.
#[derive(Clone, Debug, PartialEq)]
pub struct OceanTile {
    pub n: usize,
    /// Side and period, m.
    pub size: f32,
    pub heights: Vec<f32>,
    pub displacement_x: Vec<f32>,
    pub displacement_y: Vec<f32>,
    /// 0..1, where the choppy displacement compresses or folds the surface.
    pub foam: Vec<f32>,
}

impl OceanTile {
    /// The offset (dx, dy, height) of the surface point resting at (x, y), bilinear between
    /// grid points, wrapping around the tile so any (x, y) works.
    pub fn sample(&self, x: f32, y: f32) -> Vec3 {
        Vec3::new(
            self.bilinear(&self.displacement_x, x, y),
            self.bilinear(&self.displacement_y, x, y),
            self.bilinear(&self.heights, x, y),
        )
    }

    /// Foam at rest position (x, y), bilinear with wrap.
    pub fn foam_at(&self, x: f32, y: f32) -> f32 {
        self.bilinear(&self.foam, x, y)
    }

    fn bilinear(&self, field: &[f32], x: f32, y: f32) -> f32 {
        let n = self.n;
        let cell = |coordinate: f32| {
            let u = (coordinate / self.size).rem_euclid(1.0) * n as f32;
            let i = (u.floor() as usize).min(n - 1);
            (i, (i + 1) % n, (u - i as f32).clamp(0.0, 1.0))
        };
        let ((i0, i1, fx), (j0, j1, fy)) = (cell(x), cell(y));
        let at = |i: usize, j: usize| field[j * n + i];
        let bottom = at(i0, j0) + (at(i1, j0) - at(i0, j0)) * fx;
        let top = at(i0, j1) + (at(i1, j1) - at(i0, j1)) * fx;
        bottom + (top - bottom) * fy
    }
}

#[cfg(test)]
mod tests;
