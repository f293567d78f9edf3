//! Parameters clamped into their ranges before use, so that any input (a NaN included) still
//! gives valid geometry. Ranges are declared once per parameter block as constants and used
//! both here and in the block's `Params::visit`.

use std::ops::RangeInclusive;

/// `value` clamped into `range` as f32; a NaN becomes the lower bound.
pub fn real(value: f64, range: RangeInclusive<f64>) -> f32 {
    let (lo, hi) = range.into_inner();
    if value.is_nan() { lo as f32 } else { value.clamp(lo, hi) as f32 }
}

/// A count clamped into `range` (ranges of counts are never negative).
pub fn count(value: i64, range: RangeInclusive<i64>) -> u32 {
    let (lo, hi) = range.into_inner();
    value.clamp(lo.max(0), hi.max(0)) as u32
}
