//! Tiled, region-independent Poisson-disk sampling.
//!
//! A scene is generated in pieces (camera frusta, chunks, reruns after an edit), so an
//! instance must not move or change its id when a different rectangle is asked for. The plane
//! is therefore cut into fixed world-space tiles of side `TILE_FACTOR * min_distance`, aligned
//! on the origin, and each tile's samples are a function of the seed and its coordinates:
//!
//! - A tile runs Bridson's algorithm with an RNG seeded by `(seed, tile x, tile y)` alone.
//!   A point belongs to a tile when `floor(position / side)` names that tile, the rule used
//!   everywhere, so no rounding can put a sample in two tiles or in none.
//! - Border conflicts are resolved by a fixed order instead of by dropping samples: tiles are
//!   split into four classes by the parity of their coordinates, (even, even) first, then
//!   (odd, even), (even, odd), (odd, odd). A tile treats the final samples of its already
//!   sampled neighbours (lower classes) as fixed points that its own must keep clear of, and
//!   grows from them into its own area. Later classes see earlier ones, never the reverse, so
//!   the dependency chain is at most three tiles long and every pair of samples, in one tile
//!   or two, is at least `min_distance` apart, with the same density along borders as inside.
//!
//! A request therefore samples the (even, even) tiles up to three tiles beyond the rectangle,
//! the next class up to two, and so on; nothing depends on where the rectangle lies.

use glam::Vec2;
use rand::RngExt;
use strata_core::{Rng, Seed};

/// Tile side in units of `min_distance`: large enough that the three-tile dependency ring is
/// cheap relative to the tile, small enough that a small request does not sample much around
/// itself.
pub const TILE_FACTOR: f32 = 8.0;

/// Bridson's candidate count per active sample (his k).
const ATTEMPTS: u32 = 30;

const TILE_BITS: u32 = 21;
const INDEX_BITS: u32 = 21;
const TILE_BIAS: i64 = 1 << (TILE_BITS - 1);

/// How many tiles beyond the request the first class must be sampled.
const RING: i64 = 3;

/// One placed instance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Stable, non-negative instance id:
    /// `(tile_x + 2^20) << 42 | (tile_y + 2^20) << 21 | index_in_tile`, 21 bits each, so tile
    /// coordinates in `-2^20..2^20` are supported and ids sort by tile x, tile y, then index.
    pub id: i64,
    pub position: Vec2,
    /// The instance's own seed (for its rotation, scale, variant, ...).
    pub seed: Seed,
}

/// Splits a [`Sample::id`] into `(tile_x, tile_y, index_in_tile)`.
pub fn unpack_id(id: i64) -> (i64, i64, u32) {
    let mask = (1i64 << TILE_BITS) - 1;
    let index = (id & ((1i64 << INDEX_BITS) - 1)) as u32;
    let ty = ((id >> INDEX_BITS) & mask) - TILE_BIAS;
    let tx = ((id >> (INDEX_BITS + TILE_BITS)) & mask) - TILE_BIAS;
    (tx, ty, index)
}

fn pack_id(tx: i64, ty: i64, index: usize) -> i64 {
    debug_assert!((index as u64) < 1 << INDEX_BITS);
    ((tx + TILE_BIAS) << (INDEX_BITS + TILE_BITS)) | ((ty + TILE_BIAS) << INDEX_BITS) | index as i64
}

/// Poisson-disk samples (no two closer than `min_distance`) covering the xy rectangle
/// `[lo, hi]` (inclusive), sorted by id.
///
/// A sample's position, id and seed depend only on `seed`, `min_distance` and its tile (with
/// the tiles it was sampled after), so the samples of a sub-rectangle are exactly those of a
/// larger one that fall inside it. An empty or inverted rectangle gives no samples.
///
/// # Panics
/// If `min_distance` is not finite and positive, or the rectangle reaches past tile
/// coordinate ±(2^20 - 4) (with `min_distance = 1` m, about 8000 km from the origin).
pub fn poisson_disk(seed: Seed, min_distance: f32, lo: Vec2, hi: Vec2) -> Vec<Sample> {
    assert!(
        min_distance.is_finite() && min_distance > 0.0,
        "poisson_disk: min_distance must be finite and positive, got {min_distance}"
    );
    if !(lo.x <= hi.x && lo.y <= hi.y) {
        return Vec::new();
    }
    let side = TILE_FACTOR * min_distance;
    let (tx_lo, ty_lo) = tile_of(lo, side);
    let (tx_hi, ty_hi) = tile_of(hi, side);
    let limit = TILE_BIAS - RING - 1;
    assert!(
        [tx_lo, ty_lo, tx_hi, ty_hi].iter().all(|t| t.abs() < limit),
        "poisson_disk: rectangle {lo}..{hi} reaches past tile coordinate ±{limit} at min_distance {min_distance}"
    );

    let grid = TileGrid {
        x0: tx_lo - RING,
        y0: ty_lo - RING,
        width: (tx_hi - tx_lo + 1 + 2 * RING) as usize,
        height: (ty_hi - ty_lo + 1 + 2 * RING) as usize,
    };
    let mut tiles: Vec<Option<Vec<Vec2>>> = vec![None; grid.width * grid.height];
    for class in 0..4i64 {
        // Class c is needed RING - c tiles beyond the request.
        let reach = RING - class;
        for ty in ty_lo - reach..=ty_hi + reach {
            for tx in tx_lo - reach..=tx_hi + reach {
                if parity_class(tx, ty) != class {
                    continue;
                }
                let mut fixed = Vec::new();
                for (nx, ny) in neighbours(tx, ty) {
                    if parity_class(nx, ny) < class {
                        let done = tiles[grid.index(nx, ny)].as_ref().expect("lower classes are sampled first");
                        fixed.extend_from_slice(done);
                    }
                }
                let points = sample_tile(seed, (tx, ty), min_distance, &fixed);
                tiles[grid.index(tx, ty)] = Some(points);
            }
        }
    }

    let mut out = Vec::new();
    for ty in ty_lo..=ty_hi {
        for tx in tx_lo..=tx_hi {
            let points = tiles[grid.index(tx, ty)].as_ref().expect("every requested tile is sampled");
            let tile_seed = tile_seed(seed, tx, ty);
            for (k, &p) in points.iter().enumerate() {
                if p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y {
                    out.push(Sample { id: pack_id(tx, ty, k), position: p, seed: tile_seed.index(k as u64) });
                }
            }
        }
    }
    out.sort_unstable_by_key(|s| s.id);
    out
}

struct TileGrid {
    x0: i64,
    y0: i64,
    width: usize,
    height: usize,
}

impl TileGrid {
    fn index(&self, tx: i64, ty: i64) -> usize {
        let (i, j) = ((tx - self.x0) as usize, (ty - self.y0) as usize);
        debug_assert!(i < self.width && j < self.height);
        j * self.width + i
    }
}

fn parity_class(tx: i64, ty: i64) -> i64 {
    (tx & 1) + 2 * (ty & 1)
}

/// The eight neighbours in a fixed order (it decides the order fixed points are grown from).
fn neighbours(tx: i64, ty: i64) -> impl Iterator<Item = (i64, i64)> {
    (-1..=1).flat_map(move |j| (-1..=1).map(move |i| (tx + i, ty + j))).filter(move |&n| n != (tx, ty))
}

fn tile_of(p: Vec2, side: f32) -> (i64, i64) {
    ((p.x / side).floor() as i64, (p.y / side).floor() as i64)
}

fn tile_seed(seed: Seed, tx: i64, ty: i64) -> Seed {
    seed.child("tile").index(pack_id(tx, ty, 0) as u64)
}

/// Bridson (2007), "Fast Poisson disk sampling in arbitrary dimensions", over the points whose
/// `tile_of` is `tile`, keeping clear of the `fixed` samples of neighbouring tiles and growing
/// from those near the tile as well as from one random start. Works in world coordinates so
/// that its distance test is the very one callers (and tests) apply to the output.
fn sample_tile(seed: Seed, tile: (i64, i64), d: f32, fixed: &[Vec2]) -> Vec<Vec2> {
    let mut rng: Rng = tile_seed(seed, tile.0, tile.1).child("bridson").rng();
    let side = TILE_FACTOR * d;
    let origin = Vec2::new(tile.0 as f32 * side, tile.1 as f32 * side);
    // Cells a little under d / sqrt(2) wide: a cell's diagonal is shorter than d, so no cell
    // ever holds two points even where rounding blurs its edges. A margin of two cells around
    // the tile holds the fixed points that can be within d of it.
    let cell = d / 1.5;
    const MARGIN: i64 = 2;
    let n = (side / cell).ceil() as i64 + 1 + 2 * MARGIN;
    // Floors by comparison and truncation of non-negative values: `floorf` is a call on
    // baseline x86-64 and was the hot spot.
    let cell_of = |p: Vec2| {
        let c = (p - origin) / cell + MARGIN as f32;
        if !(c.x >= 0.0 && c.y >= 0.0) {
            return None;
        }
        let (x, y) = (c.x as i64, c.y as i64);
        (x < n && y < n).then_some((x, y))
    };
    // `tile_of(p, side) == tile`, spelt as the bounds floor() implies.
    let (t0, t1) = (Vec2::new(tile.0 as f32, tile.1 as f32), Vec2::new((tile.0 + 1) as f32, (tile.1 + 1) as f32));
    let inside = |p: Vec2| {
        let t = p / side;
        t.x >= t0.x && t.y >= t0.y && t.x < t1.x && t.y < t1.y
    };
    let d2 = d * d;
    // The grid holds the points themselves (no indirection); an empty cell holds a point so
    // far away that it never conflicts.
    const EMPTY: Vec2 = Vec2::splat(f32::INFINITY);
    let mut grid = vec![EMPTY; (n * n) as usize];
    let fits = |p: Vec2, grid: &[Vec2]| {
        let Some((cx, cy)) = cell_of(p) else { return false };
        for y in (cy - 2).max(0)..(cy + 3).min(n) {
            let row = (y * n) as usize;
            for q in &grid[row + (cx - 2).max(0) as usize..row + (cx + 3).min(n) as usize] {
                if q.distance_squared(p) < d2 {
                    return false;
                }
            }
        }
        true
    };

    let mut points: Vec<Vec2> = Vec::new();
    let mut active: Vec<Vec2> = Vec::new();
    for &p in fixed {
        if let Some((cx, cy)) = cell_of(p) {
            grid[(cy * n + cx) as usize] = p;
            active.push(p);
        }
    }

    // One random start, so that a tile with no sampled neighbour still fills; in a tile that
    // has some, the start may fall in their reach and then growth from them fills it.
    let start = loop {
        let p = origin + Vec2::new(rng.random::<f32>(), rng.random::<f32>()) * side;
        if inside(p) {
            break p;
        }
    };
    if fits(start, &grid) {
        let (cx, cy) = cell_of(start).expect("the start is inside the tile");
        grid[(cy * n + cx) as usize] = start;
        active.push(start);
        points.push(start);
    }

    while !active.is_empty() {
        let slot = rng.random_range(0..active.len());
        let centre = active[slot];
        let mut placed = false;
        for _ in 0..ATTEMPTS {
            let p = centre + annulus_point(&mut rng, d);
            if inside(p) && fits(p, &grid) {
                let (cx, cy) = cell_of(p).expect("points inside the tile are on the grid");
                grid[(cy * n + cx) as usize] = p;
                active.push(p);
                points.push(p);
                placed = true;
                break;
            }
        }
        if !placed {
            active.swap_remove(slot);
        }
    }
    points
}

/// Uniform by area over the annulus `d..2d` around the origin, by rejection from its bounding
/// square: no trigonometry, so it is fast and exact on every platform.
fn annulus_point(rng: &mut Rng, d: f32) -> Vec2 {
    loop {
        let q = Vec2::new(rng.random::<f32>(), rng.random::<f32>()) * 2.0 - Vec2::ONE;
        let r2 = q.length_squared();
        if (0.25..=1.0).contains(&r2) {
            return q * (2.0 * d);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_round_trip_at_the_supported_extremes() {
        for (tx, ty, k) in
            [(0, 0, 0), (-1, 5, 7), (TILE_BIAS - 1, -TILE_BIAS, (1 << INDEX_BITS) - 1), (-TILE_BIAS, TILE_BIAS - 1, 3)]
        {
            let id = pack_id(tx, ty, k);
            assert!(id >= 0);
            assert_eq!(unpack_id(id), (tx, ty, k as u32));
        }
        assert!(pack_id(-3, 9, 1) < pack_id(-2, -9, 0), "ids sort by tile x first");
    }

    #[test]
    fn neighbours_never_share_a_class() {
        // Why four passes suffice: a tile's neighbours are all of other classes, so each pair
        // of neighbouring tiles is ordered.
        for (tx, ty) in [(0, 0), (1, 0), (0, 1), (1, 1), (-3, 7)] {
            let c = parity_class(tx, ty);
            assert!(neighbours(tx, ty).all(|(nx, ny)| parity_class(nx, ny) != c));
        }
    }
}
