//! Ribbed cactus bodies: a star cross-section (ribs and grooves) swept along a centre line,
//! optionally twisting, with areoles on the rib crests.

use glam::{Vec2, Vec3};
use strata_mesh::TriMesh;

use super::spines::Areole;
use crate::loft::sweep;

/// The rib pattern of a body.
#[derive(Clone, Copy, Debug)]
pub struct Ribs {
    pub count: u32,
    /// Groove depth as a fraction of the radius.
    pub depth: f32,
    /// Turn of the ribs from base to tip, radians (spiralling ribs).
    pub twist: f32,
    /// Vertices per rib around the body (the crest is the first).
    pub per_rib: u32,
}

pub struct RibbedBody {
    pub mesh: TriMesh,
    pub areoles: Vec<Areole>,
}

/// A closed ribbed body along `path` with `radius[i]` at each point, the tip closed at
/// `tip` beyond the last point. Areoles on every rib crest, every `areole_step` rings
/// (alternate ribs staggered by half a step); those in the top `top_cap` fraction of the
/// rings are crown areoles.
pub fn ribbed(path: &[Vec3], radius: &[f32], ribs: Ribs, tip: Vec3, areole_step: usize, top_cap: f32) -> RibbedBody {
    let n = path.len();
    let around = ribs.count * ribs.per_rib;
    let last = (n - 1).max(1) as f32;
    let section = |i: usize, a: f32| {
        let a = a + ribs.twist * i as f32 / last;
        let groove = libm::powf(libm::fabsf(libm::sinf(0.5 * ribs.count as f32 * a)), 1.3);
        let r = radius[i] * (1.0 - ribs.depth * groove);
        Vec2::new(libm::cosf(a), libm::sinf(a)) * r
    };
    let mesh = sweep(path, Vec3::X, around, section, path[0], tip);
    let step = areole_step.max(1);
    let mut areoles = Vec::new();
    for i in 1..n {
        for rib in 0..ribs.count {
            // Stagger: odd ribs carry areoles half a step up from even ones.
            if !(i + (rib as usize % 2) * (step / 2)).is_multiple_of(step) {
                continue;
            }
            let v = i * around as usize + (rib * ribs.per_rib) as usize;
            let at = mesh.positions[v];
            if at.z < 0.01 {
                continue;
            }
            areoles.push(Areole { at, normal: mesh.normals[v], crown: i as f32 >= last * (1.0 - top_cap) });
        }
    }
    RibbedBody { mesh, areoles }
}

/// The radius along a column of base radius `r0` and length `length` at `s` (0..1): tapering
/// by `taper` towards the top and rounded over the last stretch into a blunt tip.
pub fn column_radius(s: f32, r0: f32, length: f32, taper: f32) -> f32 {
    let r = r0 * (1.0 - taper * s);
    let dome = (1.1 * r / length).clamp(0.05, 0.6);
    let from_top = (1.0 - s) / dome;
    let round = if from_top < 1.0 { libm::sqrtf((1.0 - (1.0 - from_top) * (1.0 - from_top)).max(0.0)) } else { 1.0 };
    r * round.max(0.25)
}
