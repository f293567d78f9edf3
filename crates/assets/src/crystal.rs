//! Crystal clusters: Infinigen's glowing rocks, a light source for caves.
//!
//! A cluster is a few hexagonal prisms with pyramidal tips that radiate from a small patch
//! around the origin: the longest stands near the middle, almost upright; the farther out a
//! prism is rooted, the more it leans away from the middle and the shorter it is. Each prism is
//! its own closed surface of rings (hexagons along its axis) joined by quads, capped by a fan
//! below and an apex above.
//!
//! Crystals need hard facets, and a closed mesh shares its vertices between faces. So every
//! edge is bevelled: the hexagon's corners are cut into narrow strips and narrow bands run
//! round the shoulder and the apex. Each ring vertex then lies on exactly one wide face and
//! takes that face's normal, and the shading turns only across the bevels, where real crystal edges
//! catch the light.

use glam::Vec3;
use rand::RngExt;
use strata_core::Seed;
use strata_core::preset::{Params, Visitor};
use strata_mesh::TriMesh;

/// Named parameters of [`crystal`]; ranges are those listed by `strata params`.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(rules = Self::rules)]
pub struct CrystalParams {
    /// number of prisms in the cluster
    #[param(range = 1..=40, default = 7)]
    pub count: i64,
    /// length of the longest prism, m
    #[param(range = 0.02..=3.0, default = 0.45, unit = "m")]
    pub length: f64,
    /// largest centre-to-corner radius of a prism, m
    ///
    /// Largest centre-to-corner radius of a prism, m (the longer prisms are the wider); at
    /// most a quarter of `length`.
    #[param(range = 0.002..=0.5, default = 0.045, unit = "m")]
    pub radius: f64,
    /// largest share by which a prism is shorter
    #[param(range = 0.0..=0.9, default = 0.6)]
    pub length_jitter: f64,
    /// largest lean of a prism from the cluster's axis, degrees
    #[param(range = 0.0..=80.0, default = 40.0, unit = "deg")]
    pub spread: f64,
    /// length of the pyramidal tip as a share of the prism's length
    #[param(range = 0.05..=0.6, default = 0.2)]
    pub tip: f64,
    /// bevel width as a share of a hexagon's side (0: sharp, smooth-shaded, a quarter of the triangles)
    #[param(range = 0.0..=0.3, default = 0.06)]
    pub bevel: f64,
}

impl CrystalParams {
    fn rules(&self, v: &mut dyn Visitor) {
        v.rule("radius", self.radius <= 0.25 * self.length, "radius <= length / 4");
    }
}

/// A crystal cluster rooted at the origin, pointing up +z, in metres.
///
/// The prisms' bases are sunk just below z = 0, each by enough that its leaning base stays
/// under the surface the cluster stands on. No point rises above `length`. Out-of-range
/// parameters are clamped into their ranges (a NaN to the lower bound) so that every prism is
/// a closed, oriented surface; validate the parameters first to report them instead. Prism
/// `i`'s shape and lean depend only on the seed and `i`: a larger count adds prisms and only
/// widens the patch they stand on. The mesh carries per-vertex normals and nothing else: the
/// material gives the colour.
pub fn crystal(params: &CrystalParams, seed: Seed) -> TriMesh {
    let params = &params.clamped();
    let count = params.count as u32;
    let length = params.length as f32;
    // Prisms stay at least twice as long as they are wide, or a sunk base could bury them.
    let radius = (params.radius as f32).min(0.25 * length);
    let jitter = params.length_jitter as f32;
    let spread = (params.spread as f32).to_radians();
    let tip = params.tip as f32;
    let bevel = params.bevel as f32;

    // The patch the prisms grow from widens with their number, so that they crowd but do
    // not all start from one point.
    let foot = radius * (0.4 + 0.35 * (count as f32).sqrt());
    let mut mesh = TriMesh::default();
    let mut faces = Vec::new();
    for i in 0..count {
        let mut rng = seed.child("prism").index(u64::from(i)).rng();
        // How far out the prism is rooted, 0..1, uniform over the patch's disc; the first one
        // stands in the middle and is the longest.
        let out = if i == 0 { 0.0 } else { rng.random::<f32>().sqrt() };
        let heading = std::f32::consts::TAU * rng.random::<f32>();
        let lean = spread * (0.15 + 0.85 * out) * (0.7 + 0.3 * rng.random::<f32>());
        let lean_heading = heading + 0.6 * (rng.random::<f32>() - 0.5);
        let shorter = if i == 0 { 0.0 } else { jitter * (0.4 * out + 0.6 * rng.random::<f32>()) };
        let len = length * (1.0 - shorter);
        let r = radius * (0.55 + 0.45 * len / length) * (0.85 + 0.15 * rng.random::<f32>());
        let turn = std::f32::consts::FRAC_PI_3 * rng.random::<f32>();

        let axis = Axis::new(lean, lean_heading);
        // The base circle tilts by the lean; sinking its centre by r sin(lean), plus a margin,
        // puts all of it below z = 0.
        let sink = r * (libm::sinf(lean) + 0.15);
        let (sin_h, cos_h) = (libm::sinf(heading), libm::cosf(heading));
        let root = Vec3::new(foot * out * cos_h, foot * out * sin_h, -sink);
        let shape = Prism { length: len, radius: r, tip: tip * len, bevel, turn };
        faces.extend(shape.append(&mut mesh, root, &axis));
    }
    // Smooth normals are right for the two fans and for unbevelled prisms; on bevelled ones
    // every ring vertex takes its wide face's.
    mesh.compute_normals();
    for (i, n) in faces {
        mesh.normals[i as usize] = n;
    }
    mesh
}

/// A right-handed frame whose third axis leans `lean` from +z towards `heading`.
struct Axis {
    u: Vec3,
    v: Vec3,
    w: Vec3,
}

impl Axis {
    fn new(lean: f32, heading: f32) -> Axis {
        let (sl, cl) = (libm::sinf(lean), libm::cosf(lean));
        let (sh, ch) = (libm::sinf(heading), libm::cosf(heading));
        // The spherical frame (theta, phi, r): theta x phi = r, so orientation is kept.
        Axis { u: Vec3::new(cl * ch, cl * sh, -sl), v: Vec3::new(-sh, ch, 0.0), w: Vec3::new(sl * ch, sl * sh, cl) }
    }

    fn place(&self, p: Vec3) -> Vec3 {
        p.x * self.u + p.y * self.v + p.z * self.w
    }
}

/// One prism along local +z, base centre at the origin.
struct Prism {
    length: f32,
    radius: f32,
    /// Tip length, m.
    tip: f32,
    /// Share of each hexagon side cut off at both of its corners.
    bevel: f32,
    /// Turn of the hexagon about the axis, radians.
    turn: f32,
}

impl Prism {
    /// Appends the prism's vertices (at `root + axis.place(p)`) and its counter-clockwise
    /// triangles to `mesh`; returns the face normal of every ring vertex when bevelled.
    fn append(&self, mesh: &mut TriMesh, root: Vec3, axis: &Axis) -> Vec<(u32, Vec3)> {
        let outline = self.outline();
        let shoulder = self.length - self.tip;
        // Rings as (height, scale of the outline, on the tip). The bevel bands are `w` tall;
        // `w` stays below a quarter of the body and of the tip so that the rings keep their
        // order. A ring scaled by 1 - h / tip at h above the shoulder lies on the tip's faces.
        let rings: Vec<(f32, f32, bool)> = if self.bevel > 0.0 {
            let w = (self.bevel * self.radius).min(0.25 * shoulder).min(0.25 * self.tip);
            let along_tip = w / self.tip;
            vec![
                (0.0, 1.0, false),
                (shoulder - w, 1.0, false),
                (shoulder + w, 1.0 - along_tip, true),
                (self.length - w, along_tip, true),
            ]
        } else {
            vec![(0.0, 1.0, false), (shoulder, 1.0, false)]
        };

        let first = mesh.positions.len() as u32;
        let n = outline.len() as u32;
        for &(z, scale, _) in &rings {
            mesh.positions
                .extend(outline.iter().map(|&(x, y, _)| root + axis.place(Vec3::new(scale * x, scale * y, z))));
        }
        let bottom = mesh.positions.len() as u32;
        mesh.positions.push(root);
        mesh.positions.push(root + axis.place(Vec3::new(0.0, 0.0, self.length)));
        let apex = bottom + 1;

        let at = |ring: u32, k: u32| first + ring * n + k % n;
        for k in 0..n {
            mesh.triangles.push([bottom, at(0, k + 1), at(0, k)]);
            for ring in 0..rings.len() as u32 - 1 {
                let (a, b, c, d) = (at(ring, k), at(ring, k + 1), at(ring + 1, k + 1), at(ring + 1, k));
                mesh.triangles.push([a, b, c]);
                mesh.triangles.push([a, c, d]);
            }
            let top = rings.len() as u32 - 1;
            mesh.triangles.push([at(top, k), at(top, k + 1), apex]);
        }

        if self.bevel == 0.0 {
            return Vec::new();
        }
        // A side's normal points out through its middle; a tip face, through the side's top
        // edge (its apothem from the axis) and the apex, leans back by tip : apothem.
        let apothem = self.radius * libm::cosf(std::f32::consts::FRAC_PI_6);
        let mut faces = Vec::with_capacity(rings.len() * outline.len());
        for (ring, &(_, _, on_tip)) in rings.iter().enumerate() {
            for (k, &(_, _, (sin, cos))) in outline.iter().enumerate() {
                let normal =
                    if on_tip { Vec3::new(self.tip * cos, self.tip * sin, apothem) } else { Vec3::new(cos, sin, 0.0) };
                faces.push((at(ring as u32, k as u32), axis.place(normal.normalize())));
            }
        }
        faces
    }

    /// The hexagon, counter-clockwise, with each corner cut into two points when bevelled;
    /// each point with the (sine, cosine) of the direction its side faces (a cut's point lies
    /// on one side; a sharp corner takes the side after it).
    fn outline(&self) -> Vec<(f32, f32, (f32, f32))> {
        let sixth = std::f32::consts::FRAC_PI_3;
        let corner = |k: i32| {
            let a = self.turn + sixth * k as f32;
            (self.radius * libm::cosf(a), self.radius * libm::sinf(a))
        };
        let facing = |side: i32| libm::sincosf(self.turn + sixth * (side as f32 + 0.5));
        let towards = |(x, y): (f32, f32), (tx, ty): (f32, f32), side: i32| {
            (x + self.bevel * (tx - x), y + self.bevel * (ty - y), facing(side))
        };
        (0..6)
            .flat_map(|k| {
                let c = corner(k);
                if self.bevel > 0.0 {
                    // The cut's first point lies on the side before the corner, the second on
                    // the side after it.
                    vec![towards(c, corner(k - 1), k - 1), towards(c, corner(k + 1), k)]
                } else {
                    vec![(c.0, c.1, facing(k))]
                }
            })
            .collect()
    }
}
