//! Surface detail below the field's own scales: a multi-scale relief the terrain stage
//! displaces its mesh by, along the normal, once the mesh has faces about a pixel wide.
//!
//! It is not in `distance`: relief at centimetre scales would cut the field's Lipschitz bound
//! (and with it every sphere-tracing step) by orders of magnitude. Its octaves are faded out
//! where they are finer than the mesh can show (`footprint`, metres per pixel), so distant
//! ground is not aliased into noise; what stays is structure: creased rock (ridged noise),
//! weathered soil (smooth noise) and bedding ledges on steep faces.

use fastnoise_lite::FastNoiseLite;
use glam::Vec3;
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::{Params, Visitor};

use crate::kernels::smoothstep;
use crate::simplex;

/// `[terrain.shape.detail]`: the relief the mesh is displaced by.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(rules = Self::rules, no_default)]
pub struct DetailParams {
    /// relief of the 1 m wavelength, m
    ///
    /// Relief of the 1 m wavelength, m; each octave's is this times its wavelength^hurst.
    #[param(range = 0.0..=2.0, unit = "m")]
    pub amplitude: f64,
    /// growth of relief with wavelength (1: self-similar)
    ///
    /// How relief grows with wavelength (1: self-similar; less: rougher at small scales).
    #[serde(default = "default_hurst")]
    #[param(range = 0.3..=1.2)]
    pub hurst: f64,
    /// longest wavelength of the detail, m
    ///
    /// Longest wavelength, m (longer shapes belong in the field).
    #[serde(default = "default_largest")]
    #[param(range = 0.05..=64.0, unit = "m")]
    pub largest: f64,
    /// shortest wavelength of the detail, m
    #[serde(default = "default_smallest")]
    #[param(range = 0.002..=8.0, unit = "m")]
    pub smallest: f64,
    /// share of creased (ridged) over smooth noise
    #[serde(default)]
    #[param(range = 0.0..=1.0)]
    pub ridged: f64,
    /// extra relief on steep faces
    ///
    /// Extra relief on steep faces: times (1 + steep_gain * steepness), steepness 0 flat, 1 vertical.
    #[serde(default)]
    #[param(range = 0.0..=16.0)]
    pub steep_gain: f64,
    /// depth of bedding ledges on steep faces, m
    #[serde(default)]
    #[param(range = 0.0..=20.0, unit = "m")]
    pub ledge_depth: f64,
    /// height between bedding ledges, m
    #[serde(default = "default_ledge_spacing")]
    #[param(range = 0.1..=100.0, unit = "m")]
    pub ledge_spacing: f64,
}

fn default_hurst() -> f64 {
    0.8
}

fn default_largest() -> f64 {
    8.0
}

fn default_smallest() -> f64 {
    0.01
}

fn default_ledge_spacing() -> f64 {
    2.0
}

impl DetailParams {
    fn rules(&self, v: &mut dyn Visitor) {
        v.rule("smallest", self.smallest <= self.largest, "smallest <= largest");
    }
}

/// Near the camera the displacement stays under about this share of the distance to it.
const NEAR_SHARE: f32 = 0.03;

/// At most this many octaves (a factor of two apart) between `smallest` and `largest`.
const MAX_OCTAVES: usize = 16;

/// The detail of one scene: its octaves' noises, drawn from the terrain seed.
pub struct SurfaceDetail {
    octaves: Vec<(FastNoiseLite, f32, f32)>,
    ridged: f32,
    steep_gain: f32,
    ledge_depth: f32,
    ledge_spacing: f32,
    ledge_warp: FastNoiseLite,
}

impl SurfaceDetail {
    pub fn new(p: &DetailParams, seed: Seed) -> SurfaceDetail {
        let mut octaves = Vec::new();
        let mut wavelength = p.largest;
        while wavelength >= p.smallest * 0.999 && octaves.len() < MAX_OCTAVES {
            let amplitude = p.amplitude * libm::pow(wavelength, p.hurst);
            let noise = simplex(seed.child("octave").index(octaves.len() as u64), 1.0 / wavelength);
            octaves.push((noise, wavelength as f32, amplitude as f32));
            wavelength *= 0.5;
        }
        SurfaceDetail {
            octaves,
            ridged: p.ridged as f32,
            steep_gain: p.steep_gain as f32,
            ledge_depth: p.ledge_depth as f32,
            ledge_spacing: p.ledge_spacing as f32,
            ledge_warp: simplex(seed.child("ledges"), 1.0 / (20.0 * p.ledge_spacing)),
        }
    }

    /// The largest displacement any point can get, m.
    pub fn bound(&self) -> f32 {
        let relief: f32 = self.octaves.iter().map(|o| o.2).sum();
        relief * (1.0 + self.steep_gain) + self.ledge_depth
    }

    /// The displacement of a point `distance` metres from the nearest camera: `offset`, softly
    /// held under 3 % of that distance. Near the camera a metre of hummock would move the
    /// ground under its feet and the mesh's edge into the frame; far away it is a pixel.
    /// The terrain stage and scatter both call this, so instances stand on the mesh.
    #[inline]
    pub fn offset_seen_from(&self, p: Vec3, normal: Vec3, footprint: f32, distance: f32) -> f32 {
        let o = self.offset(p, normal, footprint);
        o / (1.0 + o.abs() / (NEAR_SHARE * distance).max(1e-6))
    }

    /// Displacement along the outward unit `normal` at surface point `p`, m, with octaves
    /// finer than about three `footprint`s (metres per pixel) faded out; 0 shows them all.
    #[inline]
    pub fn offset(&self, p: Vec3, normal: Vec3, footprint: f32) -> f32 {
        // Below twice the footprint an octave would alias; above four it shows in full.
        let shown = |wavelength: f32| smoothstep((wavelength / footprint.max(1e-9) - 2.0) * 0.5);
        let steep = (1.0 - normal.z.abs()).clamp(0.0, 1.0);
        let (mut relief, mut weight) = (0.0f32, 1.0f32);
        for (noise, wavelength, amplitude) in &self.octaves {
            let shown = shown(*wavelength);
            if shown <= 0.0 {
                // Octaves run from coarse to fine: the rest are finer still.
                break;
            }
            let n = noise.get_noise_3d(p.x, p.y, p.z);
            // Ridged multifractal (after Musgrave): each octave's crease signal weights the
            // next, so fine relief gathers on crests and the hollows stay smooth, as on
            // weathered rock.
            let signal = (1.0 - n.abs()).powi(2);
            let ridge = (2.0 * signal - 1.0) * weight;
            weight = (2.0 * signal).clamp(0.0, 1.0);
            relief += shown * amplitude * ((1.0 - self.ridged) * n + self.ridged * ridge);
        }
        relief *= 1.0 + self.steep_gain * steep;
        if self.ledge_depth > 0.0 && steep > 0.3 {
            // Beds of slowly varying height: each face recedes under the bed above it and
            // steps out at the bedding plane (a sharp cube-law ramp per bed).
            let bed = p.z / self.ledge_spacing + 0.3 * self.ledge_warp.get_noise_2d(p.x, p.y);
            let within = bed - bed.floor();
            let on_face = smoothstep((steep - 0.3) / 0.4);
            relief -= self.ledge_depth * on_face * shown(self.ledge_spacing) * (1.0 - within).powi(3);
        }
        relief
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> DetailParams {
        DetailParams {
            amplitude: 0.05,
            hurst: 0.8,
            largest: 8.0,
            smallest: 0.01,
            ridged: 0.5,
            steep_gain: 1.0,
            ledge_depth: 0.3,
            ledge_spacing: 2.0,
        }
    }

    #[test]
    fn the_offset_stays_within_its_bound_and_varies() {
        let d = SurfaceDetail::new(&params(), Seed(4));
        let (mut lo, mut hi) = (f32::MAX, f32::MIN);
        for i in 0..2000 {
            let p = Vec3::new(i as f32 * 0.37, (i % 17) as f32 * 1.3, (i % 5) as f32 * 0.7);
            let n = if i % 2 == 0 { Vec3::Z } else { Vec3::X };
            let o = d.offset(p, n, 0.0);
            assert!(o.abs() <= d.bound(), "{o} past {}", d.bound());
            lo = lo.min(o);
            hi = hi.max(o);
        }
        assert!(hi - lo > 0.2, "relief spans only {lo}..{hi}");
    }

    #[test]
    fn a_wide_footprint_fades_the_fine_octaves() {
        let d = SurfaceDetail::new(&DetailParams { ledge_depth: 0.0, ..params() }, Seed(4));
        // Neighbouring points 2 cm apart differ by the fine octaves only.
        let rough = |footprint: f32| -> f32 {
            (0..500)
                .map(|i| {
                    let p = Vec3::new(i as f32 * 0.53, 3.0, 0.0);
                    (d.offset(p, Vec3::Z, footprint) - d.offset(p + Vec3::X * 0.02, Vec3::Z, footprint)).abs()
                })
                .sum()
        };
        let (wide, narrow, none) = (rough(1.0), rough(0.1), rough(0.0));
        assert!(wide < 0.4 * none && wide < narrow && narrow < none, "{wide} {narrow} {none}");
        // Far beyond the largest wavelength nothing is left.
        assert_eq!(d.offset(Vec3::new(1.0, 2.0, 3.0), Vec3::Z, 100.0), 0.0);
    }

    #[test]
    fn near_the_camera_the_offset_is_held_to_a_share_of_the_distance() {
        let d = SurfaceDetail::new(&params(), Seed(4));
        for i in 0..500 {
            let p = Vec3::new(i as f32 * 0.41, 1.0, 0.0);
            let (far, near) = (d.offset_seen_from(p, Vec3::Z, 0.0, 1e4), d.offset_seen_from(p, Vec3::Z, 0.0, 2.0));
            assert!((far - d.offset(p, Vec3::Z, 0.0)).abs() < 1e-3 * (1.0 + far.abs()), "{far}");
            assert!(near.abs() < 0.06 && near.abs() <= far.abs() + 1e-6, "{near} at 2 m");
        }
    }

    #[test]
    fn ledges_step_on_steep_faces_only() {
        let d = SurfaceDetail::new(&DetailParams { amplitude: 0.0, ..params() }, Seed(1));
        let flat: f32 = (0..200).map(|i| d.offset(Vec3::new(0.0, 0.0, i as f32 * 0.05), Vec3::Z, 0.0).abs()).sum();
        assert_eq!(flat, 0.0);
        let face: Vec<f32> = (0..200).map(|i| d.offset(Vec3::new(0.0, 0.0, i as f32 * 0.05), Vec3::X, 0.0)).collect();
        // A bed recedes by up to ledge_depth and steps back out at its plane.
        let jumps = face.windows(2).filter(|w| (w[1] - w[0]) < -0.1).count();
        assert!(jumps >= 3, "{jumps} ledges over 10 m of face");
    }
}
