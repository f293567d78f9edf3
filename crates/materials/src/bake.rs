//! Bakes a material's graph into the three textures a UsdPreviewSurface reads: diffuse
//! colour (sRGB), roughness and a tangent-space normal map, one tile of `family.tile`
//! metres. The graph's noise does not repeat, so each texel blends the graph at the texel and
//! at its copies one tile away, with weights that make opposite edges equal (and smooth),
//! and rescales the blend's deviation from the mean so its contrast stays the graph's.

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

pub fn bake(m: &Material, size: usize) -> Bake {
    let tile = m.family.tile;
    let texel = |k: usize| (Vec2::new((k % size) as f32, (k / size) as f32) + 0.5) / size as f32;
    // The graph at each texel and at its copies one tile to the right, above, and both.
    let copies: Vec<[Sample; 4]> = (0..size * size)
        .into_par_iter()
        .map(|k| {
            let uv = texel(k);
            [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)]
                .map(|(du, dv)| m.sample(&point_on(m.family.plane, (uv + Vec2::new(du, dv)) * tile)))
        })
        .collect();
    let n = (copies.len() * 4) as f32;
    let mean = copies.iter().flatten().fold(
        Sample { color: Vec3::ZERO, roughness: 0.0, height: 0.0, displacement: 0.0 },
        |a, s| Sample {
            color: a.color + s.color / n,
            roughness: a.roughness + s.roughness / n,
            height: a.height + s.height / n,
            displacement: 0.0,
        },
    );
    let blended: Vec<Sample> = copies
        .par_iter()
        .enumerate()
        .map(|(k, c)| {
            let uv = texel(k);
            // Weight of the texel itself grows from 0 at u = 0 to 1 at u = 1; its copy one tile
            // right takes the rest, so u = 0 and u = 1 both show the graph at one tile.
            let (a, b) = (smoothstep(uv.x), smoothstep(uv.y));
            let w = [a * b, (1.0 - a) * b, a * (1.0 - b), (1.0 - a) * (1.0 - b)];
            let norm = w.iter().map(|x| x * x).sum::<f32>().sqrt();
            let mut s = Sample { color: mean.color, roughness: mean.roughness, height: mean.height, displacement: 0.0 };
            for (wk, ck) in w.iter().zip(c) {
                s.color += (ck.color - mean.color) * wk / norm;
                s.roughness += (ck.roughness - mean.roughness) * wk / norm;
                s.height += (ck.height - mean.height) * wk / norm;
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
