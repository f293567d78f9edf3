//! Portable seed derivation.
//!
//! A scene seed is split into child seeds by a hash that depends only on its inputs, never
//! on the platform, the thread count or hash-map order:
//!
//! ```text
//! mix(x)            = SplitMix64 finaliser of x (Steele, Lea & Flood 2014)
//! label_hash(s)     = FNV-1a 64 over the UTF-8 bytes of s
//! Seed(s).child(l)  = Seed(mix(s ^ mix(label_hash(l))))
//! Seed(s).index(i)  = Seed(mix(s ^ mix(i ^ 0x9E37_79B9_7F4A_7C15)))
//! ```
//!
//! A generator's seed is `scene.child(stage).child(generator).index(i)`. Every RNG is a
//! `Pcg64Mcg` seeded from such a seed, so its stream is the same on every machine.

use rand::SeedableRng;

/// The one random number generator Strata uses: PCG, portable and reproducible.
pub type Rng = rand_pcg::Pcg64Mcg;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub struct Seed(pub u64);

impl Seed {
    /// The seed of a named child (a stage, a generator, a purpose inside a generator).
    pub fn child(self, label: &str) -> Seed {
        Seed(mix(self.0 ^ mix(label_hash(label))))
    }

    /// The seed of the i-th item of a family (the i-th prototype, tile, instance).
    pub fn index(self, i: u64) -> Seed {
        Seed(mix(self.0 ^ mix(i ^ 0x9E37_79B9_7F4A_7C15)))
    }

    pub fn rng(self) -> Rng {
        Rng::seed_from_u64(self.0)
    }
}

fn mix(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^ (x >> 31)
}

fn label_hash(label: &str) -> u64 {
    label.bytes().fold(0xCBF2_9CE4_8422_2325, |h, b| (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01B3))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;

    #[test]
    fn primitives_match_their_references() {
        // SplitMix64's first output from state 0, and FNV-1a 64 of "a", as published.
        assert_eq!(mix(0), 0xE220_A839_7B1D_CDAF);
        assert_eq!(label_hash("a"), 0xAF63_DC4C_8601_EC8C);
    }

    #[test]
    fn derivation_is_pinned() {
        // These values are part of the determinism contract: a change here changes every
        // scene ever generated, so it must be deliberate.
        assert_eq!(Seed(1).child("terrain").0, 0xD4FC_4FD0_8A16_A707);
        assert_eq!(Seed(1).index(0).0, 0x5D60_B960_E094_6BA0);
    }

    #[test]
    fn children_differ() {
        let s = Seed(7);
        assert_ne!(s.child("a"), s.child("b"));
        assert_ne!(s.index(0), s.index(1));
        assert_ne!(s.child("a").index(0), s.child("a").index(1));
        assert_ne!(Seed(1).child("x"), Seed(2).child("x"));
    }

    #[test]
    fn rng_streams_repeat() {
        let draw = |seed: Seed| {
            let mut rng = seed.rng();
            (0..4).map(|_| rng.random::<u32>()).collect::<Vec<_>>()
        };
        assert_eq!(draw(Seed(3)), draw(Seed(3)));
        assert_ne!(draw(Seed(3)), draw(Seed(4)));
    }
}
