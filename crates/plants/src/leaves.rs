//! Leaves as bent surfaces with a midrib, in a local frame: the petiole at the origin, the
//! midrib along +x, the upper face toward +z. Ovate and serrated leaves are ribbons along
//! the midrib; maple and ginkgo blades are polar fans (their outlines are functions of the
//! angle); needles are thin folded ribbons, sprays comb-edged ribbons; a palm frond is a
//! rachis with leaflets.

use std::f32::consts::PI;

use glam::{Vec2, Vec3};
use rand::RngExt;
use strata_core::Rng;
use strata_mesh::TriMesh;

use crate::Detail;
use crate::geom;
use crate::skeleton::{perpendiculars, turned};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LeafShape {
    Ovate,
    Serrated,
    Maple,
    Ginkgo,
    Needles,
    /// A fir or spruce spray: a twiglet with needles in two rows, as one comb-edged surface.
    Spray,
}

impl LeafShape {
    pub fn from_index(i: u32) -> LeafShape {
        use LeafShape::*;
        [Ovate, Serrated, Maple, Ginkgo, Needles, Spray][i.min(5) as usize]
    }
}

/// One leaf's form: length (m), fold of each half about the midrib and curl along it
/// (radians, positive bends the tip down).
#[derive(Clone, Copy, Debug)]
pub struct LeafForm {
    pub shape: LeafShape,
    pub length: f32,
    pub fold: f32,
    pub curl: f32,
    pub detail: Detail,
}

/// A leaf (or, for `Needles`, a fascicle of needles) in the local leaf frame.
pub fn leaf(form: &LeafForm, rng: &mut Rng) -> TriMesh {
    let near = form.detail == Detail::Near;
    match form.shape {
        LeafShape::Ovate => {
            let aspect = 0.38 + 0.14 * rng.random::<f32>();
            midrib_leaf(form, if near { 5 } else { 3 }, move |t| aspect * ovate(t))
        }
        LeafShape::Serrated => {
            let (aspect, teeth) = (0.34 + 0.1 * rng.random::<f32>(), if near { 7.0 } else { 0.0 });
            let rows = if near { 14 } else { 3 };
            midrib_leaf(form, rows, move |t| aspect * ovate(t) * (1.0 - 0.22 * fract(t * teeth)))
        }
        LeafShape::Maple => {
            let (spokes, rings) = if near { (40, 3) } else { (10, 1) };
            let span = 0.86 * PI;
            fan_leaf(form, 0.0, span, spokes, rings, |u| {
                let lobes = libm::powf(libm::fabsf(libm::cosf(2.5 * PI * u)), 1.6);
                let teeth = if near { 1.0 - 0.05 * fract(u * 14.0) } else { 1.0 };
                0.55 * (0.4 + 0.6 * lobes) * (1.0 - 0.3 * u * u) * teeth
            })
        }
        LeafShape::Ginkgo => {
            let (spokes, rings) = if near { (24, 3) } else { (6, 1) };
            let mut mesh = fan_leaf(form, 0.35, 0.42 * PI, spokes, rings, |u| {
                let notch = 1.0 - 0.35 * libm::expf(-(u / 0.1) * (u / 0.1));
                0.6 * (0.8 + 0.2 * libm::cosf(0.5 * PI * u)) * notch
            });
            let stalk = [Vec3::ZERO, Vec3::new(0.2 * form.length, 0.0, 0.0), Vec3::new(0.36 * form.length, 0.0, 0.0)];
            geom::append(&mut mesh, &geom::ribbon(&stalk, |_| 0.004 * form.length.max(0.05), |_| Vec3::Y, 0.0, 1));
            mesh
        }
        LeafShape::Needles => needle_cluster(form, 3, rng),
        LeafShape::Spray => {
            // Needles tens of thousands of times over would cost millions of triangles; a
            // spray's comb edge gives the same silhouette and cover with a few dozen.
            let (aspect, teeth) = (0.26 + 0.08 * rng.random::<f32>(), if near { 9.0 } else { 0.0 });
            let rows = if near { 9 } else { 3 };
            midrib_leaf(form, rows, move |t| {
                aspect * libm::sinf(PI * libm::powf(t, 0.6)) * (1.0 - 0.4 * fract(t * teeth))
            })
        }
    }
}

/// An ovate outline (0 at both ends, widest below the middle), as a fraction of length.
fn ovate(t: f32) -> f32 {
    libm::sinf(PI * libm::powf(t, 0.75)) * (1.0 - 0.15 * t)
}

fn fract(x: f32) -> f32 {
    x - libm::floorf(x)
}

/// The midrib of a leaf of `length`, curled by `curl` over its length, with `rows` segments.
fn midrib(length: f32, curl: f32, rows: u32) -> Vec<Vec3> {
    let step = length / rows as f32;
    let mut p = Vec3::ZERO;
    let mut path = vec![p];
    for i in 0..rows {
        let angle = curl * (i as f32 + 0.5) / rows as f32;
        p += step * Vec3::new(libm::cosf(angle), 0.0, -libm::sinf(angle));
        path.push(p);
    }
    path
}

/// A ribbon leaf along the curled midrib, `width(t)` as a fraction of the length.
fn midrib_leaf(form: &LeafForm, rows: u32, width: impl Fn(f32) -> f32) -> TriMesh {
    let path = midrib(form.length, form.curl, rows);
    geom::ribbon(&path, |t| form.length * width(t), |_| Vec3::Y, form.fold, 2)
}

/// A fan blade: from a centre at `stalk * length` along +x, rays at angles u * span
/// (u in -1..1) out to `radius(u) * length`, in `rings` rings, then folded and curled.
fn fan_leaf(form: &LeafForm, stalk: f32, span: f32, spokes: u32, rings: u32, radius: impl Fn(f32) -> f32) -> TriMesh {
    let length = form.length;
    let centre = Vec2::new(stalk * length, 0.0);
    let bend = |q: Vec2| {
        let along = (q.x - centre.x).max(0.0) / length;
        let lift = libm::sinf(form.fold) * libm::fabsf(q.y);
        Vec3::new(q.x, q.y, lift - form.curl * along * along * 0.5 * length)
    };
    let mut mesh = TriMesh::default();
    mesh.positions.push(bend(centre));
    mesh.uvs.push(Vec2::new(0.5, 0.0));
    for k in 1..=rings {
        let s = k as f32 / rings as f32;
        for j in 0..=spokes {
            let u = 2.0 * j as f32 / spokes as f32 - 1.0;
            let a = u * span;
            let q = centre + s * radius(u) * length * Vec2::new(libm::cosf(a), libm::sinf(a));
            mesh.positions.push(bend(q));
            mesh.uvs.push(Vec2::new(0.5 + 0.5 * s * libm::sinf(a), s * libm::cosf(a)));
        }
    }
    let ring = spokes + 1;
    let v = |k: u32, j: u32| 1 + (k - 1) * ring + j;
    for j in 0..spokes {
        mesh.triangles.push([0, v(1, j), v(1, j + 1)]);
    }
    for k in 1..rings {
        for j in 0..spokes {
            let (a, b, c, d) = (v(k, j), v(k, j + 1), v(k + 1, j), v(k + 1, j + 1));
            mesh.triangles.push([a, c, d]);
            mesh.triangles.push([a, d, b]);
        }
    }
    geom::drop_degenerate(&mut mesh);
    mesh.compute_normals();
    mesh
}

/// One needle along `dir`: a narrow ribbon folded into a V, bent by `curl`.
pub fn needle(origin: Vec3, dir: Vec3, length: f32, fold: f32, curl: f32, detail: Detail) -> TriMesh {
    // Needles are too narrow for a visible V: two flat rows keep the budget for more of them.
    let (rows, across) = if detail == Detail::Near { (2, 1) } else { (1, 1) };
    let (side, down) = perpendiculars(dir);
    let mut p = origin;
    let mut path = vec![p];
    for i in 0..rows {
        let angle = curl * (i as f32 + 0.5) / rows as f32;
        p += length / rows as f32 * (dir * libm::cosf(angle) - down * libm::sinf(angle));
        path.push(p);
    }
    // Wider than a real needle (1-2 mm): a tree carries tens of thousands, not millions, so
    // each stands for a few in cover.
    let width = (0.04 * length).clamp(0.0012, 0.006) * if detail == Detail::Far { 1.6 } else { 1.0 };
    geom::ribbon(&path, move |t| width * (1.0 - 0.8 * t), move |_| side, fold, across)
}

/// A fascicle: `count` needles fanning in a cone around +x.
fn needle_cluster(form: &LeafForm, count: u32, rng: &mut Rng) -> TriMesh {
    let count = if form.detail == Detail::Far { 2 } else { count };
    let mut mesh = TriMesh::default();
    let phase = std::f32::consts::TAU * rng.random::<f32>();
    for k in 0..count {
        let azimuth = phase + std::f32::consts::TAU * k as f32 / count as f32;
        let dir = turned(Vec3::X, 0.35 + 0.2 * rng.random::<f32>(), azimuth);
        let length = form.length * (0.85 + 0.3 * rng.random::<f32>());
        geom::append(&mut mesh, &needle(Vec3::ZERO, dir, length, form.fold, form.curl, form.detail));
    }
    mesh
}

/// A palm frond: a rachis rising at `rise` and arching down by `droop` toward its tip,
/// with `leaflets` narrow folded leaflets on each side.
#[derive(Clone, Copy, Debug)]
pub struct Frond {
    pub length: f32,
    pub rise: f32,
    pub droop: f32,
    pub leaflets: u32,
    pub leaflet_width: f32,
    pub fold: f32,
    pub detail: Detail,
}

pub fn palm_frond(frond: &Frond, rng: &mut Rng) -> TriMesh {
    let Frond { length, rise, droop, leaflets, leaflet_width, fold, detail } = *frond;
    let near = detail == Detail::Near;
    let rows = if near { 16 } else { 5 };
    let mut rachis = Vec::with_capacity(rows + 1);
    let mut p = Vec3::ZERO;
    rachis.push(p);
    for i in 0..rows {
        let t = (i as f32 + 0.5) / rows as f32;
        let angle = rise - droop * t * t;
        p += length / rows as f32 * Vec3::new(libm::cosf(angle), 0.0, libm::sinf(angle));
        rachis.push(p);
    }
    let radii: Vec<f32> =
        (0..=rows).map(|i| 0.025 * length.min(4.0) / 4.0 * (1.0 - 0.85 * i as f32 / rows as f32) + 0.002).collect();
    let mut mesh = geom::tube(&rachis, &radii, if near { 5 } else { 3 }, true);
    let (count, width_scale) = if near { (leaflets, 1.0) } else { ((leaflets / 3).max(3), 2.2) };
    let leaflet_rows = if near { 5 } else { 2 };
    for side in [-1.0f32, 1.0] {
        for k in 0..count {
            let t = 0.12 + 0.86 * (k as f32 + 0.5) / count as f32;
            let f = t * rows as f32;
            let i = (f as usize).min(rows - 1);
            let base = rachis[i].lerp(rachis[i + 1], f - i as f32);
            let tangent = (rachis[i + 1] - rachis[i]).normalize();
            let out = Vec3::Y * side;
            // Leaflets sweep toward the tip and hang below the rachis, longest mid-frond.
            let droop_leaflet = 0.35 + 0.3 * rng.random::<f32>();
            let dir = (out + 0.55 * tangent - droop_leaflet * Vec3::Z).normalize();
            let leaflet_length = length * 0.36 * libm::sinf(PI * (0.15 + 0.85 * t)) * (0.9 + 0.2 * rng.random::<f32>());
            let mut path = vec![base];
            let mut q = base;
            for r in 0..leaflet_rows {
                let bend = 0.25 * (r as f32 + 0.5) / leaflet_rows as f32;
                q += leaflet_length / leaflet_rows as f32 * (dir - Vec3::Z * bend).normalize();
                path.push(q);
            }
            let w = leaflet_width * width_scale;
            let across_side = tangent.cross(dir).try_normalize().unwrap_or(Vec3::Z).cross(dir).normalize();
            let blade =
                geom::ribbon(&path, |s| w * (0.35 + 0.65 * (1.0 - s)), |_| across_side, fold, if near { 2 } else { 1 });
            geom::append(&mut mesh, &blade);
        }
    }
    mesh
}

/// Base leaf albedo (linear) from summer green to autumn yellow-red.
pub fn leaf_color(shape: LeafShape, autumn: f32) -> Vec3 {
    if matches!(shape, LeafShape::Needles | LeafShape::Spray) {
        // Evergreen needles: dark and blue-green, browning rather than turning.
        return Vec3::new(0.025, 0.06, 0.035).lerp(Vec3::new(0.14, 0.09, 0.03), autumn);
    }
    let green = Vec3::new(0.055, 0.13, 0.03);
    let yellow = Vec3::new(0.24, 0.17, 0.025);
    let red = Vec3::new(0.22, 0.05, 0.02);
    if autumn < 0.5 { green.lerp(yellow, autumn * 2.0) } else { yellow.lerp(red, autumn * 2.0 - 1.0) }
}

/// `base` with a random shift of value and of hue toward yellow or blue-green.
pub fn jitter_color(base: Vec3, amount: f32, rng: &mut Rng) -> Vec3 {
    let value = 1.0 + amount * (2.0 * rng.random::<f32>() - 1.0);
    let warm = amount * (2.0 * rng.random::<f32>() - 1.0);
    (base * value * Vec3::new(1.0 + warm, 1.0, 1.0 - warm)).clamp(Vec3::splat(0.005), Vec3::ONE)
}

#[cfg(test)]
mod tests {
    use super::*;
    use strata_core::Seed;

    const SHAPES: [LeafShape; 6] = [
        LeafShape::Ovate,
        LeafShape::Serrated,
        LeafShape::Maple,
        LeafShape::Ginkgo,
        LeafShape::Needles,
        LeafShape::Spray,
    ];

    fn build(shape: LeafShape, detail: Detail, fold: f32, curl: f32) -> TriMesh {
        let form = LeafForm { shape, length: 0.1, fold, curl, detail };
        leaf(&form, &mut Seed(1).rng())
    }

    #[test]
    fn every_leaf_is_a_valid_bent_surface_and_far_is_lighter() {
        for shape in SHAPES {
            let near = build(shape, Detail::Near, 0.4, 0.5);
            let far = build(shape, Detail::Far, 0.4, 0.5);
            for mesh in [&near, &far] {
                mesh.check().unwrap();
                mesh.check_manifold().unwrap_or_else(|e| panic!("{shape:?}: {e}"));
            }
            assert!(far.triangle_count() * 2 <= near.triangle_count(), "{shape:?}");
            // Folded and curled: the surface leaves the plane it started in.
            let (lo, hi) = near.bounds().unwrap();
            assert!(hi.z - lo.z > 0.005, "{shape:?} is flat");
            assert_ne!(near, build(shape, Detail::Near, 0.0, 0.0), "{shape:?} ignores its bend");
        }
    }

    #[test]
    fn a_palm_frond_is_valid_at_both_details() {
        for detail in Detail::ALL {
            let frond =
                Frond { length: 3.0, rise: 0.8, droop: 1.0, leaflets: 30, leaflet_width: 0.04, fold: 0.4, detail };
            let mesh = palm_frond(&frond, &mut Seed(2).rng());
            mesh.check().unwrap();
            mesh.check_manifold().unwrap();
            assert!(mesh.bounds().unwrap().1.x > 1.5, "the frond reaches out");
        }
    }
}
