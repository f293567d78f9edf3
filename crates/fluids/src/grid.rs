//! The simulation grid: square cells over a world-axis rectangle, cell centres at
//! `origin + (i + 0.5, j + 0.5) * cell`, stored row by row (x fastest).

use glam::DVec2;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grid {
    pub nx: usize,
    pub ny: usize,
    /// Side of a cell, m.
    pub cell: f64,
    /// The rectangle's lower corner (smallest x and y), m.
    pub origin: DVec2,
}

impl Grid {
    /// The grid of `cell`-sized cells that covers `lo..hi` (at least 2 by 2).
    pub fn covering(lo: DVec2, hi: DVec2, cell: f64) -> Grid {
        let count = |span: f64| ((span / cell).ceil() as usize).max(2);
        Grid { nx: count(hi.x - lo.x), ny: count(hi.y - lo.y), cell, origin: lo }
    }

    pub fn len(&self) -> usize {
        self.nx * self.ny
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    #[inline]
    pub fn index(&self, i: usize, j: usize) -> usize {
        j * self.nx + i
    }

    #[inline]
    pub fn centre(&self, i: usize, j: usize) -> DVec2 {
        self.origin + DVec2::new(i as f64 + 0.5, j as f64 + 0.5) * self.cell
    }

    /// The far corner of the rectangle.
    pub fn end(&self) -> DVec2 {
        self.origin + DVec2::new(self.nx as f64, self.ny as f64) * self.cell
    }

    /// Bilinear interpolation of a cell-centred field at `p` (clamped to the outer centres).
    pub fn sample(&self, values: &[f32], p: DVec2) -> f32 {
        let (i0, j0, fx, fy) = self.cell_coordinates(p);
        let at = |di: usize, dj: usize| values[self.index((i0 + di).min(self.nx - 1), (j0 + dj).min(self.ny - 1))];
        let bottom = at(0, 0) * (1.0 - fx) + at(1, 0) * fx;
        let top = at(0, 1) * (1.0 - fx) + at(1, 1) * fx;
        bottom * (1.0 - fy) + top * fy
    }

    /// The cell whose centre is below-left of `p`, and `p`'s fractions towards the next ones.
    fn cell_coordinates(&self, p: DVec2) -> (usize, usize, f32, f32) {
        let q = (p - self.origin) / self.cell - 0.5;
        let clamp = |v: f64, n: usize| v.clamp(0.0, (n - 1) as f64);
        let (x, y) = (clamp(q.x, self.nx), clamp(q.y, self.ny));
        let (i, j) = (x.floor() as usize, y.floor() as usize);
        (i, j, (x - i as f64) as f32, (y - j as f64) as f32)
    }

    /// The cell containing `p`, if any.
    pub fn cell_at(&self, p: DVec2) -> Option<(usize, usize)> {
        let q = (p - self.origin) / self.cell;
        let inside = q.x >= 0.0 && q.y >= 0.0 && q.x < self.nx as f64 && q.y < self.ny as f64;
        inside.then_some((q.x as usize, q.y as usize))
    }
}
