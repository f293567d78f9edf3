//! Bakes a material's graph into the three textures a UsdPreviewSurface reads: diffuse
//! colour (sRGB), roughness and a tangent-space normal map, one tile of `family.tile`
//! metres. The graph's noise does not repeat, so texels within a quarter tile of the left or
//! bottom edge blend the graph at the texel with its copy one tile away, with weights that
//! make opposite edges equal (and smooth); the blend's deviation from the mean is rescaled so
//! its contrast stays the graph's. The rest of the tile is the graph itself. A thin part that
//! lets a share of the light through reflects only the rest: UsdPreviewSurface has no
//! translucency, so its diffuse colour is the reflected share.

use glam::{Vec2, Vec3};
use rayon::prelude::*;

use crate::graph::{Point, Sample};
use crate::{Material, Plane};

/// The graph's point for a position in the tile's plane, metres.
pub fn point_on(plane: Plane, at: Vec2) -> Point {
    let position = match plane {
        Plane::Xy => at.extend(0.0),
        Plane::Xz => Vec3::new(at.x, 0.0, at.y),
    };
    Point { position, uv: at, up: 1.0 }
}

/// A baked tile: `size` x `size` texels, rows from v = 0 (the bottom, as texture coordinates
/// run; writers flip to image order).
#[derive(Clone, Debug)]
pub struct Bake {
    pub size: usize,
    /// Linear albedo per texel.
    pub color: Vec<Vec3>,
    pub roughness: Vec<f32>,
    /// Unit tangent-space normals.
    pub normal: Vec<Vec3>,
}

fn smoothstep(t: f32) -> f32 {
    t * t * (3.0 - 2.0 * t)
}

/// Share of the tile, from its left and bottom edges, over which the copies fade in.
const BLEND: f32 = 0.25;

/// Weight of the texel itself (not its copy one tile on) along one axis: 0 at the edge, 1 from
/// BLEND on, smooth at both ends.
fn own_weight(t: f32) -> f32 {
    smoothstep((t / BLEND).min(1.0))
}

pub fn bake(m: &Material, size: usize) -> Bake {
    let tile = m.family.tile;
    let texel = |k: usize| (Vec2::new((k % size) as f32, (k / size) as f32) + 0.5) / size as f32;
    // The graph at each texel and, where it blends, at its copies one tile right, up and both:
    // (weight, sample) pairs.
    let copies: Vec<Vec<(f32, Sample)>> = (0..size * size)
        .into_par_iter()
        .map(|k| {
            let uv = texel(k);
            let (a, b) = (own_weight(uv.x), own_weight(uv.y));
            [(0.0, 0.0, a * b), (1.0, 0.0, (1.0 - a) * b), (0.0, 1.0, a * (1.0 - b)), (1.0, 1.0, (1.0 - a) * (1.0 - b))]
                .into_iter()
                .filter(|&(_, _, w)| w > 0.0)
                .map(|(du, dv, w)| (w, m.sample(&point_on(m.family.plane, (uv + Vec2::new(du, dv)) * tile))))
                .collect()
        })
        .collect();
    let n = copies.iter().map(Vec::len).sum::<usize>() as f32;
    let zero = Sample {
        color: Vec3::ZERO,
        roughness: 0.0,
        height: 0.0,
        displacement: 0.0,
        translucency: 0.0,
        emission: Vec3::ZERO,
        transmission: 0.0,
    };
    let mean = copies.iter().flatten().fold(zero, |a, (_, s)| Sample {
        color: a.color + s.color * (1.0 - s.translucency) / n,
        roughness: a.roughness + s.roughness / n,
        height: a.height + s.height / n,
        ..zero
    });
    let blended: Vec<Sample> = copies
        .par_iter()
        .map(|c| {
            let norm = c.iter().map(|(w, _)| w * w).sum::<f32>().sqrt();
            let mut s = mean;
            for (w, ck) in c {
                s.color += (ck.color * (1.0 - ck.translucency) - mean.color) * *w / norm;
                s.roughness += (ck.roughness - mean.roughness) * *w / norm;
                s.height += (ck.height - mean.height) * *w / norm;
            }
            s
        })
        .collect();
    // Normals from the height in metres, by central differences that wrap around the tile.
    let step = tile / size as f32;
    let metres = m.family.graph.outputs.bump_distance;
    let h = |x: usize, y: usize| blended[(y % size) * size + (x % size)].height * metres;
    let normal = (0..size * size)
        .into_par_iter()
        .map(|k| {
            let (x, y) = (k % size, k / size);
            let dx = (h(x + 1, y) - h(x + size - 1, y)) / (2.0 * step);
            let dy = (h(x, y + 1) - h(x, y + size - 1)) / (2.0 * step);
            Vec3::new(-dx, -dy, 1.0).normalize()
        })
        .collect();
    Bake {
        size,
        color: blended.iter().map(|s| s.color.clamp(Vec3::ZERO, Vec3::ONE)).collect(),
        roughness: blended.iter().map(|s| s.roughness.clamp(0.0, 1.0)).collect(),
        normal,
    }
}

/// sRGB encoding of a linear value, 8 bits.
pub fn srgb8(linear: f32) -> u8 {
    let c = linear.clamp(0.0, 1.0);
    let s = if c <= 0.003_130_8 { 12.92 * c } else { 1.055 * libm::powf(c, 1.0 / 2.4) - 0.055 };
    (s * 255.0 + 0.5) as u8
}

fn unorm8(v: f32) -> u8 {
    (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
}

impl Bake {
    /// Rows in image order (top first): (diffuse sRGB RGB, roughness grey, normal RGB).
    pub fn images(&self) -> (Vec<u8>, Vec<u8>, Vec<u8>) {
        let n = self.size;
        let rows = |k: usize| (n - 1 - k / n) * n + k % n;
        let (mut d, mut r, mut nm) =
            (Vec::with_capacity(3 * n * n), Vec::with_capacity(n * n), Vec::with_capacity(3 * n * n));
        for k in 0..n * n {
            let i = rows(k);
            d.extend(self.color[i].to_array().map(srgb8));
            r.push(unorm8(self.roughness[i]));
            nm.extend((self.normal[i] * 0.5 + 0.5).to_array().map(unorm8));
        }
        (d, r, nm)
    }

    pub fn mean_color(&self) -> Vec3 {
        self.color.iter().sum::<Vec3>() / self.color.len() as f32
    }
}
