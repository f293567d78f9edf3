//! Seeded noise from integer hashing alone (no tables, no platform maths): smooth value noise
//! for the growth forces and body shapes, white noise per grid cell for the phase field.

use glam::Vec3;

/// A 32-bit avalanche hash (the lowbias32 finaliser) of `x`.
pub fn hash(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb_352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846c_a68b);
    x ^ (x >> 16)
}

/// Uniform in -1..1 from a hash of `key` under `salt`.
pub fn white(salt: u32, key: u32) -> f32 {
    let h = hash(key ^ hash(salt));
    (h >> 8) as f32 / (1u32 << 23) as f32 - 1.0
}

fn lattice(salt: u32, x: i32, y: i32, z: i32) -> f32 {
    let k = hash(x as u32 ^ hash(y as u32 ^ hash(z as u32 ^ hash(salt))));
    white(salt, k)
}

/// Smooth value noise in about -1..1, unit feature size, different for each `salt`.
pub fn value(salt: u32, p: Vec3) -> f32 {
    let base = p.floor();
    let f = p - base;
    // Quintic fade: continuous second derivative, so displaced surfaces shade smoothly.
    let fade = f * f * f * (f * (f * 6.0 - 15.0) + 10.0);
    let (x, y, z) = (base.x as i32, base.y as i32, base.z as i32);
    let mut sum = 0.0;
    for corner in 0..8 {
        let (dx, dy, dz) = (corner & 1, (corner >> 1) & 1, corner >> 2);
        let w = |d: i32, t: f32| if d == 1 { t } else { 1.0 - t };
        sum += w(dx, fade.x) * w(dy, fade.y) * w(dz, fade.z) * lattice(salt, x + dx, y + dy, z + dz);
    }
    sum
}

/// Three independent channels of [`value`]: a smooth random vector field.
pub fn vector(salt: u32, p: Vec3) -> Vec3 {
    Vec3::new(value(salt, p), value(salt ^ 0x5bd1_e995, p), value(salt ^ 0x1b87_3593, p))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn value_noise_is_bounded_smooth_and_salted() {
        let mut max = 0.0f32;
        for i in 0..2000 {
            let p = Vec3::new(i as f32 * 0.137, i as f32 * 0.071 - 30.0, (i % 17) as f32 * 0.29);
            let v = value(3, p);
            max = max.max(v.abs());
            assert!((value(3, p + Vec3::splat(1e-3)) - v).abs() < 0.02, "not smooth at {p}");
        }
        assert!(max <= 1.0 && max > 0.5, "range {max}");
        assert_ne!(value(3, Vec3::splat(0.5)), value(4, Vec3::splat(0.5)));
    }
}
