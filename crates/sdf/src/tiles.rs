//! Tiled landscapes (supplement §7.2.1): a finite height tile made from noise, then weathered
//! by simulated hydraulic erosion (sequential water droplets) and snowfall (snow that slides
//! off steep slopes and diffuses into hollows), repeated over the plane with a random rotation
//! or mirroring per tile and smooth seams where neighbouring tiles overlap. Still a height
//! field, with a Lipschitz bound from the tile's actual gradients and the seam blend.
//!
//! Everything runs once per scene, in a fixed order, in f32 arithmetic without transcendental
//! functions: the same seed gives the same tile on every machine and thread count.

use fastnoise_lite::FractalType;
use rand::RngExt;
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::{Params, Visitor};

use crate::kernels::{hash2, smoothstep};
use crate::{fold, fractal};

/// Table 4's tiled landscape: tile heights, tile frequency, snow; and the simulations' rates.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(rules = Self::rules, no_default)]
pub struct TileParams {
    /// side of one tile, m
    #[param(range = 16.0..=20_000.0, unit = "m")]
    pub size: f64,
    /// height samples along a tile side
    #[param(range = 16..=1024)]
    pub resolution: i64,
    /// tile height: relief before weathering, m
    #[param(range = 0.0..=3000.0, unit = "m")]
    pub height: f64,
    /// tile frequency: features per metre
    ///
    /// Tile frequency: features per metre of the tile's noise, largest scale.
    #[param(range = 1e-5..=1.0)]
    pub frequency: f64,
    /// noise octaves of the tile
    #[param(range = 1..=10)]
    pub octaves: i64,
    /// share of ridged noise (sharp crests)
    #[param(range = 0.0..=1.0)]
    pub ridged: f64,
    /// overlap where neighbouring tiles blend, m
    #[param(range = 1.0..=10_000.0, unit = "m")]
    pub blend: f64,
    /// erosion droplets run over the tile
    #[param(range = 0..=2_000_000)]
    pub droplets: i64,
    /// how fast droplets pick up ground
    ///
    /// Share of a droplet's spare carrying capacity it takes from the ground per step.
    #[param(range = 0.0..=1.0)]
    pub erosion_rate: f64,
    /// how fast droplets drop sediment
    ///
    /// Share of a droplet's excess sediment it drops per step.
    #[param(range = 0.0..=1.0)]
    pub deposition_rate: f64,
    /// share of water lost per droplet step
    #[param(range = 0.001..=0.5)]
    pub evaporation: f64,
    /// snow laid down before settling, m
    ///
    /// Snow laid down before it settles, m (0: no snow).
    #[param(range = 0.0..=50.0, unit = "m")]
    pub snowfall: f64,
    /// steepest slope snow rests on, rise per m
    #[param(range = 0.05..=5.0)]
    pub snow_slope: f64,
    /// snow settling steps
    ///
    /// Settling steps of the snow (slides and diffusion).
    #[param(range = 0..=2000)]
    pub snow_iterations: i64,
}

impl TileParams {
    fn rules(&self, v: &mut dyn Visitor) {
        v.rule("blend", self.blend <= 0.5 * self.size, "blend <= size / 2");
        // The simulations run once per scene, on one core: keep them to about a second.
        let cells = (self.resolution * self.resolution) as f64;
        v.rule(
            "snow_iterations",
            cells * self.snow_iterations as f64 <= 1.0e8,
            "resolution^2 * snow_iterations <= 1e8",
        );
        v.rule("droplets", self.droplets as f64 <= 8.0 * cells, "droplets <= 8 * resolution^2");
    }
}

/// The weathered tile and its repetition over the plane.
pub struct Tiles {
    /// Samples per side.
    pub n: usize,
    /// Ground under the snow plus the snow, m, row-major (y rows).
    pub surface: Vec<f32>,
    /// Snow depth, m.
    pub snow: Vec<f32>,
    /// Height before erosion and snow, m (kept for tests and reports).
    pub raw: Vec<f32>,
    /// What was taken off `surface` to put its lowest point at zero, m: the eroded ground is
    /// `surface + offset - snow`.
    pub offset: f32,
    size: f32,
    cell: f32,
    /// Distance between neighbouring tile centres: size - blend.
    pitch: f32,
    blend: f32,
    seed: u32,
    /// Upper bound of |grad| of the repeated, blended field.
    pub lipschitz: f32,
    /// Largest surface height, m.
    pub max_height: f32,
}

impl Tiles {
    pub fn new(p: &TileParams, seed: Seed) -> Tiles {
        let n = p.resolution as usize;
        let cell = (p.size / (n - 1) as f64) as f32;
        let raw = generate(p, seed, n, cell);
        let mut ground = raw.clone();
        if p.droplets > 0 && p.height > 0.0 {
            erode(&mut ground, n, p, seed.child("erosion"));
            // Thermal weathering: what the droplets left steeper than scree rests crumbles.
            slump(&mut ground, n, cell, TALUS, 40);
        }
        let mut snow = vec![0.0f32; n * n];
        if p.snowfall > 0.0 {
            snow = settle_snow(&ground, n, cell, p);
        }
        let mut surface: Vec<f32> = ground.iter().zip(&snow).map(|(g, s)| g + s).collect();
        // The lowest point of the tile at zero: the tile rises from the ground.
        let lo = surface.iter().fold(f32::INFINITY, |m, &h| m.min(h));
        for h in &mut surface {
            *h -= lo;
        }
        let max_height = surface.iter().fold(0.0f32, |m, &h| m.max(h));
        let blend = p.blend as f32;
        let lipschitz = bound(&surface, n, cell, blend);
        Tiles {
            n,
            surface,
            snow,
            raw,
            offset: lo,
            size: p.size as f32,
            cell,
            pitch: (p.size - p.blend) as f32,
            blend,
            seed: fold(seed.child("rotations")) as u32,
            lipschitz,
            max_height,
        }
    }

    /// Bilinear sample of a map at tile-local metres (clamped to the tile).
    #[inline]
    fn sample(&self, map: &[f32], u: f32, v: f32) -> f32 {
        let last = (self.n - 1) as f32;
        let (x, y) = ((u / self.cell).clamp(0.0, last), (v / self.cell).clamp(0.0, last));
        let (i, j) = ((x as usize).min(self.n - 2), (y as usize).min(self.n - 2));
        let (fx, fy) = (x - i as f32, y - j as f32);
        let k = j * self.n + i;
        let (a, b, c, d) = (map[k], map[k + 1], map[k + self.n], map[k + self.n + 1]);
        let top = a + (b - a) * fx;
        let bottom = c + (d - c) * fx;
        top + (bottom - top) * fy
    }

    /// One tile's value at world (x, y): tile (kx, ky) is centred on (kx, ky) * pitch and
    /// turned or mirrored by its hash.
    #[inline]
    fn tile_value(&self, map: &[f32], kx: i32, ky: i32, x: f32, y: f32) -> f32 {
        let half = 0.5 * self.size;
        let (u, v) = (x - kx as f32 * self.pitch + half, y - ky as f32 * self.pitch + half);
        let (u, v) = match hash2(kx, ky, self.seed) & 7 {
            0 => (u, v),
            1 => (v, self.size - u),
            2 => (self.size - u, self.size - v),
            3 => (self.size - v, u),
            4 => (self.size - u, v),
            5 => (v, u),
            6 => (u, self.size - v),
            _ => (self.size - v, self.size - u),
        };
        self.sample(map, u, v)
    }

    /// The tiles along one axis at `x`: the first tile's index and the second's weight (the
    /// second tile is index + 1; weight 0 away from a seam).
    #[inline]
    fn axis(&self, x: f32) -> (i32, f32) {
        let boundary = (x / self.pitch - 0.5).round();
        let e = x - (boundary + 0.5) * self.pitch;
        let k = boundary as i32;
        if self.blend > 0.0 && e.abs() < 0.5 * self.blend {
            (k, smoothstep((e + 0.5 * self.blend) / self.blend))
        } else if e < 0.0 {
            (k, 0.0)
        } else {
            (k + 1, 0.0)
        }
    }

    #[inline]
    fn blended(&self, map: &[f32], x: f32, y: f32) -> f32 {
        let ((kx, wx), (ky, wy)) = (self.axis(x), self.axis(y));
        let row = |ky: i32| {
            let a = self.tile_value(map, kx, ky, x, y);
            if wx > 0.0 { a + (self.tile_value(map, kx + 1, ky, x, y) - a) * wx } else { a }
        };
        let a = row(ky);
        if wy > 0.0 { a + (row(ky + 1) - a) * wy } else { a }
    }

    /// Height of the tiled landscape (with its snow) at world (x, y), m.
    #[inline]
    pub fn height(&self, x: f32, y: f32) -> f32 {
        self.blended(&self.surface, x, y)
    }

    /// Snow depth at world (x, y), m.
    pub fn snow_depth(&self, x: f32, y: f32) -> f32 {
        self.blended(&self.snow, x, y)
    }
}

/// The primitive tile: fractal and ridged noise mixed.
fn generate(p: &TileParams, seed: Seed, n: usize, cell: f32) -> Vec<f32> {
    let fbm = fractal(seed.child("fbm"), FractalType::FBm, p.octaves, 2.0, 0.5, p.frequency);
    let ridged = fractal(seed.child("ridged"), FractalType::Ridged, p.octaves, 2.0, 0.5, p.frequency);
    let (h, r) = (p.height as f32, p.ridged as f32);
    let mut out = Vec::with_capacity(n * n);
    for j in 0..n {
        for i in 0..n {
            let (x, y) = (i as f32 * cell, j as f32 * cell);
            let a = 0.5 * (fbm.get_noise_2d(x, y) + 1.0);
            let b = if r > 0.0 { 0.5 * (ridged.get_noise_2d(x, y) + 1.0) } else { 0.0 };
            out.push(h * (a + (b - a) * r));
        }
    }
    out
}

/// Height and gradient (per cell) of a map at a point in cell units, bilinear.
#[inline]
fn gradient(map: &[f32], n: usize, x: f32, y: f32) -> (f32, f32, f32) {
    let (i, j) = (x as usize, y as usize);
    let (u, v) = (x - i as f32, y - j as f32);
    let k = j * n + i;
    let (a, b, c, d) = (map[k], map[k + 1], map[k + n], map[k + n + 1]);
    let gx = (b - a) * (1.0 - v) + (d - c) * v;
    let gy = (c - a) * (1.0 - u) + (d - b) * u;
    let h = a * (1.0 - u) * (1.0 - v) + b * u * (1.0 - v) + c * (1.0 - u) * v + d * u * v;
    (h, gx, gy)
}

/// Hydraulic erosion by water droplets, one after another (after Beyer 2015 and Lague's
/// port): each droplet runs downhill with some inertia, picks up sediment where it speeds up
/// and has spare capacity, and drops it where it slows or climbs. Works on heights scaled to
/// the tile's relief so that the rates mean the same at any size.
fn erode(map: &mut [f32], n: usize, p: &TileParams, seed: Seed) {
    const LIFETIME: usize = 40;
    const INERTIA: f32 = 0.05;
    const CAPACITY: f32 = 4.0;
    const MIN_CAPACITY: f32 = 0.01;
    const GRAVITY: f32 = 4.0;
    const RADIUS: i32 = 2;
    let scale = p.height as f32;
    for h in map.iter_mut() {
        *h /= scale;
    }
    // The erosion brush: cells within RADIUS, weighted by closeness, summing to 1.
    let mut brush = Vec::new();
    for dy in -RADIUS..=RADIUS {
        for dx in -RADIUS..=RADIUS {
            let d = ((dx * dx + dy * dy) as f32).sqrt();
            if d < RADIUS as f32 {
                brush.push((dx, dy, RADIUS as f32 - d));
            }
        }
    }
    let total: f32 = brush.iter().map(|b| b.2).sum();
    for b in &mut brush {
        b.2 /= total;
    }
    let (erosion, deposition, evaporation) = (p.erosion_rate as f32, p.deposition_rate as f32, p.evaporation as f32);
    let limit = (n - 1) as f32;
    let mut rng = seed.rng();
    for _ in 0..p.droplets {
        let (mut x, mut y) = (rng.random::<f32>() * limit, rng.random::<f32>() * limit);
        let (mut dx, mut dy) = (0.0f32, 0.0f32);
        let (mut speed, mut water, mut sediment) = (1.0f32, 1.0f32, 0.0f32);
        for _ in 0..LIFETIME {
            let (ix, iy) = (x as usize, y as usize);
            let (u, v) = (x - ix as f32, y - iy as f32);
            let (h, gx, gy) = gradient(map, n, x, y);
            dx = dx * INERTIA - gx * (1.0 - INERTIA);
            dy = dy * INERTIA - gy * (1.0 - INERTIA);
            let len = (dx * dx + dy * dy).sqrt();
            if len < 1e-12 {
                break;
            }
            (dx, dy) = (dx / len, dy / len);
            let (nx, ny) = (x + dx, y + dy);
            if !(0.0..limit).contains(&nx) || !(0.0..limit).contains(&ny) {
                break;
            }
            let (nh, _, _) = gradient(map, n, nx, ny);
            let dh = nh - h;
            let capacity = (-dh * speed * water * CAPACITY).max(MIN_CAPACITY);
            let k = iy * n + ix;
            if sediment > capacity || dh > 0.0 {
                // Fill the pit it climbs out of, or drop the excess.
                let amount = if dh > 0.0 { dh.min(sediment) } else { (sediment - capacity) * deposition };
                sediment -= amount;
                map[k] += amount * (1.0 - u) * (1.0 - v);
                map[k + 1] += amount * u * (1.0 - v);
                map[k + n] += amount * (1.0 - u) * v;
                map[k + n + 1] += amount * u * v;
            } else {
                let amount = ((capacity - sediment) * erosion).min(-dh);
                for &(bx, by, w) in &brush {
                    let (cx, cy) = (ix as i32 + bx, iy as i32 + by);
                    if cx < 0 || cy < 0 || cx >= n as i32 || cy >= n as i32 {
                        continue;
                    }
                    let c = &mut map[cy as usize * n + cx as usize];
                    let take = (amount * w).min(c.max(0.0));
                    *c -= take;
                    sediment += take;
                }
            }
            speed = (speed * speed - dh * GRAVITY).max(0.0).sqrt();
            water *= 1.0 - evaporation;
            (x, y) = (nx, ny);
        }
    }
    for h in map.iter_mut() {
        *h *= scale;
    }
}

/// Steepest slope loose ground rests on after erosion (about 50 degrees), rise per metre.
const TALUS: f32 = 1.2;

/// Thermal weathering: wherever the ground drops to a neighbour by more than `talus` per
/// metre, an eighth of the excess moves down, every flow computed from the previous state.
fn slump(map: &mut [f32], n: usize, cell: f32, talus: f32, iterations: usize) {
    let rest = talus * cell;
    let mut delta = vec![0.0f32; n * n];
    for _ in 0..iterations {
        delta.iter_mut().for_each(|d| *d = 0.0);
        for j in 0..n {
            for i in 0..n {
                let k = j * n + i;
                // Each pair once: right and down neighbours.
                for m in [(i + 1 < n).then(|| k + 1), (j + 1 < n).then(|| k + n)].into_iter().flatten() {
                    let drop = map[k] - map[m];
                    let excess = drop.abs() - rest;
                    if excess > 0.0 {
                        let q = 0.125 * excess * drop.signum();
                        delta[k] -= q;
                        delta[m] += q;
                    }
                }
            }
        }
        for (h, d) in map.iter_mut().zip(&delta) {
            *h += d;
        }
    }
}

/// Snowfall, settled: an even layer that slides off where the snow surface is steeper than
/// `snow_slope` (half the excess per step, towards each lower neighbour) and diffuses slowly
/// into hollows. Each step computes every flow from the previous state (Jacobi), so the order
/// of the cells does not matter.
fn settle_snow(ground: &[f32], n: usize, cell: f32, p: &TileParams) -> Vec<f32> {
    const DIFFUSION: f32 = 0.05;
    let mut snow = vec![p.snowfall as f32; n * n];
    let rest = p.snow_slope as f32 * cell;
    let mut flow = vec![[0.0f32; 4]; n * n];
    let neighbours = |k: usize| {
        let (i, j) = (k % n, k / n);
        [(i > 0).then(|| k - 1), (i + 1 < n).then(|| k + 1), (j > 0).then(|| k - n), (j + 1 < n).then(|| k + n)]
    };
    for _ in 0..p.snow_iterations {
        for k in 0..n * n {
            let s = ground[k] + snow[k];
            let mut out = [0.0f32; 4];
            let mut total = 0.0;
            for (slot, m) in neighbours(k).into_iter().enumerate() {
                let Some(m) = m else { continue };
                let drop = s - ground[m] - snow[m];
                if drop > 0.0 {
                    let slide = 0.125 * (drop - rest).max(0.0);
                    out[slot] = slide + DIFFUSION * 0.25 * drop;
                    total += out[slot];
                }
            }
            if total > snow[k] {
                let f = snow[k] / total;
                for o in &mut out {
                    *o *= f;
                }
            }
            flow[k] = out;
        }
        for k in 0..n * n {
            for (slot, m) in neighbours(k).into_iter().enumerate() {
                if let Some(m) = m {
                    snow[k] -= flow[k][slot];
                    snow[m] += flow[k][slot];
                }
            }
        }
        for s in &mut snow {
            *s = s.max(0.0);
        }
    }
    snow
}

/// Lipschitz bound of the repeated field: the largest gradient of the bilinear tile (any turn
/// or mirror keeps it), plus what the seam blend adds: the smoothstep weights change by at most
/// 1.5 / blend per metre along each axis, times the largest height difference two tiles can
/// have in their overlap (the spread of heights in the tile's outer band of width `blend`).
fn bound(map: &[f32], n: usize, cell: f32, blend: f32) -> f32 {
    let mut g = 0.0f32;
    for j in 0..n - 1 {
        for i in 0..n - 1 {
            let k = j * n + i;
            let gx = (map[k + 1] - map[k]).abs().max((map[k + n + 1] - map[k + n]).abs());
            let gy = (map[k + n] - map[k]).abs().max((map[k + n + 1] - map[k + 1]).abs());
            g = g.max((gx * gx + gy * gy).sqrt() / cell);
        }
    }
    let band = (blend / cell).ceil() as usize + 1;
    let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
    for j in 0..n {
        for i in 0..n {
            if i < band || j < band || i + band >= n || j + band >= n {
                lo = lo.min(map[j * n + i]);
                hi = hi.max(map[j * n + i]);
            }
        }
    }
    g + std::f32::consts::SQRT_2 * 1.5 / blend * (hi - lo) * 1.001
}
