//! Colourised views of ground truth, for people: depth and ids as 8-bit RGB.

/// Inverse depth, near bright; sky black.
pub fn colour_depth(depth: &[f32]) -> Vec<u8> {
    let finite: Vec<f32> = depth.iter().copied().filter(|d| d.is_finite() && *d > 0.0).collect();
    let near = finite.iter().copied().fold(f32::INFINITY, f32::min);
    depth
        .iter()
        .flat_map(|&d| {
            let v = if d.is_finite() && d > 0.0 { (near / d).sqrt() } else { 0.0 };
            let g = (v.clamp(0.0, 1.0) * 255.0) as u8;
            [g, g, (g as f32 * 0.85) as u8]
        })
        .collect()
}

pub fn colour_ids(ids: &[u32]) -> Vec<u8> {
    ids.iter()
        .flat_map(|&id| {
            if id == 0 {
                return [0, 0, 0];
            }
            let h = id.wrapping_mul(0x9E37_79B1);
            [(h >> 24) as u8 | 0x30, (h >> 16) as u8 | 0x30, (h >> 8) as u8 | 0x30]
        })
        .collect()
}
