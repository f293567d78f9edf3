//! The texture functions of the graph, shaped like Cycles' own so that a bake and a render
//! of one graph have the same statistics: Perlin fBm normalised to 0..1 (Cycles' Noise
//! Texture with Normalize on) and Voronoi F1 / distance to edge (Cycles' Voronoi Texture,
//! Euclidean). The lattice hash is Strata's, so single values differ from Blender's; the
//! distributions (mean, spread, feature size) are what the two agree on.

use glam::{IVec3, Vec3};

/// A 32-bit integer hash of a lattice point (a murmur-style finaliser over the coordinates).
fn hash(c: IVec3, salt: u32) -> u32 {
    let mut h = salt.wrapping_mul(0x9E37_79B9);
    for v in [c.x, c.y, c.z] {
        h ^= (v as u32).wrapping_mul(0x85EB_CA6B);
        h = h.rotate_left(13).wrapping_mul(0xC2B2_AE35);
    }
    h ^= h >> 16;
    h = h.wrapping_mul(0x7FEB_352D);
    h ^= h >> 15;
    h = h.wrapping_mul(0x846C_A68B);
    h ^ (h >> 16)
}

/// Uniform in [0, 1) from a lattice point.
pub fn hash01(c: IVec3, salt: u32) -> f32 {
    (hash(c, salt) >> 8) as f32 / (1u32 << 24) as f32
}

fn grad(h: u32, p: Vec3) -> f32 {
    // Improved Perlin noise's twelve edge gradients (four repeated).
    let h = h & 15;
    let u = if h < 8 { p.x } else { p.y };
    let v = if h < 4 {
        p.y
    } else if h == 12 || h == 14 {
        p.x
    } else {
        p.z
    };
    (if h & 1 == 0 { u } else { -u }) + (if h & 2 == 0 { v } else { -v })
}

fn fade(t: f32) -> f32 {
    t * t * t * (t * (t * 6.0 - 15.0) + 10.0)
}

/// Signed Perlin noise, about -1..1 (scaled as Cycles scales its 3D noise).
pub fn perlin(p: Vec3) -> f32 {
    let cell = p.floor();
    let i = cell.as_ivec3();
    let f = p - cell;
    let (u, v, w) = (fade(f.x), fade(f.y), fade(f.z));
    let corner = |dx: i32, dy: i32, dz: i32| {
        let o = IVec3::new(dx, dy, dz);
        grad(hash(i + o, 0), f - o.as_vec3())
    };
    let lerp = |a: f32, b: f32, t: f32| a + (b - a) * t;
    let x00 = lerp(corner(0, 0, 0), corner(1, 0, 0), u);
    let x10 = lerp(corner(0, 1, 0), corner(1, 1, 0), u);
    let x01 = lerp(corner(0, 0, 1), corner(1, 0, 1), u);
    let x11 = lerp(corner(0, 1, 1), corner(1, 1, 1), u);
    0.982 * lerp(lerp(x00, x10, v), lerp(x01, x11, v), w)
}

/// Fractal Perlin noise in 0..1: `floor(detail) + 1` octaves at lacunarity 2, each `roughness`
/// times the last, the fractional part of `detail` blending in one more, normalised by the
/// total amplitude (Cycles' Noise Texture, Normalize on, no distortion).
pub fn fbm(p: Vec3, detail: f32, roughness: f32) -> f32 {
    let (mut sum, mut amp, mut total, mut scale) = (0.0, 1.0, 0.0, 1.0);
    let whole = detail.max(0.0).floor();
    for _ in 0..=(whole as u32) {
        sum += perlin(p * scale) * amp;
        total += amp;
        amp *= roughness.clamp(0.0, 1.0);
        scale *= 2.0;
    }
    let base = 0.5 * sum / total + 0.5;
    let rest = detail - whole;
    if rest > 1e-6 {
        let more = 0.5 * (sum + perlin(p * scale) * amp) / (total + amp) + 0.5;
        base + (more - base) * rest
    } else {
        base
    }
}

/// Three decorrelated fBm channels (Cycles' Noise Texture colour output), each 0..1.
pub fn fbm3(p: Vec3, detail: f32, roughness: f32) -> Vec3 {
    Vec3::new(
        fbm(p, detail, roughness),
        fbm(p + Vec3::new(98.7, 12.3, 45.6), detail, roughness),
        fbm(p + Vec3::new(-31.4, 77.1, -60.2), detail, roughness),
    )
}

/// Which Voronoi distance a node reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Feature {
    /// Distance to the nearest feature point.
    F1,
    /// Distance to the nearest cell edge.
    Edge,
}

fn feature_point(cell: IVec3, randomness: f32) -> Vec3 {
    Vec3::new(hash01(cell, 1), hash01(cell, 2), hash01(cell, 3)) * randomness
}

/// Voronoi at `p` in cell units: (the feature's distance, a uniform random value of the
/// nearest cell).
pub fn voronoi(p: Vec3, randomness: f32, feature: Feature) -> (f32, f32) {
    let cell = p.floor();
    let (base, local) = (cell.as_ivec3(), p - cell);
    let neighbours = (-1..=1).flat_map(|z| (-1..=1).flat_map(move |y| (-1..=1).map(move |x| IVec3::new(x, y, z))));
    let (mut best, mut to_closest, mut closest) = (f32::MAX, Vec3::ZERO, base);
    for o in neighbours.clone() {
        let to = o.as_vec3() + feature_point(base + o, randomness) - local;
        let d = to.length_squared();
        if d < best {
            (best, to_closest, closest) = (d, to, base + o);
        }
    }
    let value = hash01(closest, 4);
    match feature {
        Feature::F1 => (best.sqrt(), value),
        Feature::Edge => {
            let mut edge = f32::MAX;
            for o in neighbours {
                let to = o.as_vec3() + feature_point(base + o, randomness) - local;
                let across = to - to_closest;
                if across.length_squared() > 1e-4 {
                    edge = edge.min(((to_closest + to) * 0.5).dot(across.normalize()));
                }
            }
            (edge, value)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(n: usize) -> impl Iterator<Item = Vec3> {
        (0..n * n).map(move |k| Vec3::new((k % n) as f32 * 0.173, (k / n) as f32 * 0.211, 0.37))
    }

    #[test]
    fn fbm_is_centred_in_the_unit_range_with_the_spread_of_cycles_noise() {
        let values: Vec<f32> = grid(200).map(|p| fbm(p, 4.0, 0.5)).collect();
        let mean = values.iter().sum::<f32>() / values.len() as f32;
        let sd = (values.iter().map(|v| (v - mean).powi(2)).sum::<f32>() / values.len() as f32).sqrt();
        assert!((mean - 0.5).abs() < 0.03, "mean {mean}");
        // Cycles' normalised fBm at detail 4 has a standard deviation near 0.1.
        assert!((0.06..0.16).contains(&sd), "sd {sd}");
        assert!(values.iter().all(|v| (0.0..=1.0).contains(v)));
    }

    #[test]
    fn voronoi_distances_are_within_a_cell() {
        for p in grid(60) {
            let (f1, value) = voronoi(p * 3.0, 1.0, Feature::F1);
            let (edge, _) = voronoi(p * 3.0, 1.0, Feature::Edge);
            assert!((0.0..1.8).contains(&f1) && (0.0..1.0).contains(&value));
            // The edge lies halfway to the second nearest point, at most a cell diagonal away.
            assert!((-1e-4..0.9).contains(&edge), "edge {edge} f1 {f1}");
        }
    }

    #[test]
    fn noise_is_a_pure_function_of_position() {
        let p = Vec3::new(12.5, -3.25, 7.0);
        assert_eq!(fbm(p, 3.5, 0.6).to_bits(), fbm(p, 3.5, 0.6).to_bits());
        assert_ne!(fbm(p, 3.5, 0.6), fbm(p + Vec3::X * 0.37, 3.5, 0.6));
    }
}
