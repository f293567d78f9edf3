//! A cliff (supplement Table 10's cliff scenes): a steep rock wall facing the origin across
//! open ground, with a ledge part way up. Two blocks behind the wall line, the lower one up
//! to the ledge and the upper one set back by the ledge's width up to the top, unioned, their
//! faces and tops broken by 3D noise; unioned with the ground by a smooth minimum.

use fastnoise_lite::{FastNoiseLite, FractalType};
use glam::Vec3;
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::Params;

use crate::fractal;
use crate::kernels::{NOISE_SLOPE_3D, fractal_slope};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct CliffParams {
    /// heading of the wall from the origin, degrees from +x
    #[param(range = -360.0..=360.0, unit = "deg")]
    pub heading_deg: f64,
    /// distance from the origin to the wall's foot, m
    #[param(range = 1.0..=5000.0, unit = "m")]
    pub distance: f64,
    /// height of the top above the ground at the foot, m
    #[param(range = 1.0..=2000.0, unit = "m")]
    pub height: f64,
    /// height of the ledge, share of the cliff's
    #[param(range = 0.05..=0.95)]
    pub ledge_height: f64,
    /// how far the upper wall stands back, m
    #[param(range = 0.0..=500.0, unit = "m")]
    pub ledge_width: f64,
    /// inward lean of the walls, m per m of height
    ///
    /// Inward lean of the walls, metres per metre of height (0: vertical).
    #[param(range = 0.0..=1.0)]
    pub lean: f64,
    /// depth the noise cuts into faces and tops, m
    #[param(range = 0.0..=50.0, unit = "m")]
    pub roughness: f64,
    /// frequency of that noise, per m
    #[param(range = 1e-3..=10.0)]
    pub roughness_frequency: f64,
    /// vertical over horizontal noise frequency (strata)
    #[param(range = 1.0..=10.0)]
    pub layering: f64,
    /// fillet where the wall meets the ground, m
    #[param(range = 0.0..=50.0, unit = "m")]
    pub blend: f64,
}

pub struct Cliff {
    /// Unit heading: the wall faces -normal, rock lies where p . normal > foot.
    normal: (f32, f32),
    foot: f32,
    base: f32,
    ledge: f32,
    top: f32,
    ledge_width: f32,
    lean: f32,
    noise: FastNoiseLite,
    depth: f32,
    layering: f32,
    /// The blocks are 1-Lipschitz before the lean and the noise; divided by this after.
    lipschitz: f32,
    pub blend: f32,
}

impl Cliff {
    /// `ground`: the ground's height, for the foot's datum.
    pub fn new(p: &CliffParams, seed: Seed, ground: impl Fn(f32, f32) -> f32) -> Cliff {
        let h = p.heading_deg.to_radians();
        let normal = (libm::cos(h) as f32, libm::sin(h) as f32);
        let foot = p.distance as f32;
        let base = ground(normal.0 * foot, normal.1 * foot);
        let noise = fractal(seed.child("roughness"), FractalType::FBm, 3, 2.0, 0.5, p.roughness_frequency);
        let noise_slope = NOISE_SLOPE_3D * p.roughness_frequency * fractal_slope(3, 2.0, 0.5) * p.layering;
        Cliff {
            normal,
            foot,
            base,
            ledge: base + (p.height * p.ledge_height) as f32,
            top: base + p.height as f32,
            ledge_width: p.ledge_width as f32,
            lean: p.lean as f32,
            noise,
            depth: p.roughness as f32,
            layering: p.layering as f32,
            lipschitz: (1.0 + p.lean + p.roughness * noise_slope) as f32,
            blend: p.blend as f32,
        }
    }

    /// Upper bound of the cliff's height, m.
    pub fn top(&self) -> f32 {
        self.top + self.depth
    }

    /// The heading from the origin to the wall, degrees from +x.
    pub fn heading_deg(&self) -> f64 {
        f64::from(self.normal.1).atan2(f64::from(self.normal.0)).to_degrees()
    }

    /// Signed distance bound, negative inside the rock.
    #[inline]
    pub fn distance(&self, p: Vec3) -> f32 {
        // How far into the rock p lies behind the lower wall's face; the faces lean back with
        // height above the foot.
        let behind = p.x * self.normal.0 + p.y * self.normal.1 - self.foot - self.lean * (p.z - self.base).max(0.0);
        let lower = (-behind).max(p.z - self.ledge);
        let upper = (self.ledge_width - behind).max(p.z - self.top);
        let blocks = lower.min(upper);
        let n = self.noise.get_noise_3d(p.x, p.y, p.z * self.layering);
        (blocks + self.depth * n) / self.lipschitz
    }
}
