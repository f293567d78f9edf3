//! Caves: passages laid by a probabilistic L-system turtle (turns, elevation changes, forks,
//! caverns), kept as tunnel segments in a uniform grid of buckets for fast queries.

use glam::{DVec3, Vec3};
use rand::RngExt;
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::{Params, Visitor};

use crate::kernels::tunnel;

/// Table 4's caves: cavern size, tunnel frequency, fork frequency, and the turtle's rules.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(rules = Self::rules, no_default)]
pub struct CaveParams {
    /// typical tunnel radius, m
    ///
    /// Typical tunnel radius, m; caverns reach 1.5 to 2.5 times it.
    #[param(range = 0.5..=50.0, unit = "m")]
    pub cavern_size: f64,
    /// cave systems per km^2
    ///
    /// Cave systems per square kilometre of the cave extent.
    #[param(range = 0.0..=1000.0)]
    pub tunnel_frequency: f64,
    /// chance per step that a passage forks
    #[param(range = 0.0..=0.5)]
    pub fork_frequency: f64,
    /// chance per step of a turn
    #[param(range = 0.0..=1.0)]
    pub turn_probability: f64,
    /// chance per step of climbing or diving
    #[param(range = 0.0..=1.0)]
    pub elevation_probability: f64,
    /// chance per step of opening a cavern
    #[param(range = 0.0..=1.0)]
    pub cavern_probability: f64,
    /// turtle steps per passage
    #[param(range = 1..=1000)]
    pub steps: i64,
    /// turtle step, m
    #[param(range = 0.5..=200.0, unit = "m")]
    pub step_length: f64,
    /// depth of the systems below the ground, m
    #[param(range = 0.0..=2000.0, unit = "m")]
    pub depth: f64,
    /// half-size of the square where systems start, m
    #[param(range = 1.0..=20_000.0, unit = "m")]
    pub extent: f64,
    /// 1: the camera stands in a cavern under the origin
    ///
    /// 1: the first system starts in a cavern under the origin, where the camera stands.
    #[param(range = 0..=1)]
    pub camera_inside: i64,
}

impl CaveParams {
    fn rules(&self, v: &mut dyn Visitor) {
        let total = self.fork_frequency + self.turn_probability + self.elevation_probability + self.cavern_probability;
        v.rule("cavern_probability", total <= 1.0, "fork + turn + elevation + cavern probabilities <= 1");
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    pub a: Vec3,
    pub b: Vec3,
    pub radius: f32,
    pub floor: f32,
}

/// The carved passages, bucketed. `distance` is exact below `bucket` and clamped to it above.
pub struct Caves {
    pub segments: Vec<Segment>,
    /// Where the first system starts (the camera's cavern when `camera_inside`).
    pub start: Vec3,
    origin: Vec3,
    bucket: f32,
    dims: [u32; 3],
    offsets: Vec<u32>,
    items: Vec<u32>,
}

const MAX_SEGMENTS: usize = 20_000;

impl Caves {
    /// Lays the passages. `ground(x, y)` is the surface height the depth is measured from.
    pub fn new(p: &CaveParams, seed: Seed, ground: impl Fn(f64, f64) -> f64) -> Caves {
        let mut rng = seed.rng();
        let area = (2.0 * p.extent / 1000.0) * (2.0 * p.extent / 1000.0);
        let mut systems = libm::floor(p.tunnel_frequency * area) as usize;
        if rng.random::<f64>() < p.tunnel_frequency * area - systems as f64 {
            systems += 1;
        }
        if p.camera_inside == 1 {
            systems = systems.max(1);
        }
        let mut segments = Vec::new();
        let mut start = Vec3::ZERO;
        for s in 0..systems {
            let mut rng = seed.index(s as u64).rng();
            let (x, y) = if s == 0 && p.camera_inside == 1 {
                (0.0, 0.0)
            } else {
                ((2.0 * rng.random::<f64>() - 1.0) * p.extent, (2.0 * rng.random::<f64>() - 1.0) * p.extent)
            };
            let depth = if s == 0 && p.camera_inside == 1 { p.depth } else { p.depth * (0.5 + rng.random::<f64>()) };
            let origin = DVec3::new(x, y, ground(x, y) - depth);
            if s == 0 {
                start = origin.as_vec3();
            }
            let yaw = rng.random::<f64>() * std::f64::consts::TAU;
            // (position, yaw, pitch, radius, steps left, opening cavern steps)
            let mut stack = vec![(origin, yaw, 0.0f64, p.cavern_size, p.steps, if s == 0 { 3 } else { 0 })];
            while let Some((mut pos, mut yaw, mut pitch, mut radius, steps, mut cavern)) = stack.pop() {
                for step in 0..steps {
                    if segments.len() >= MAX_SEGMENTS {
                        break;
                    }
                    let u = rng.random::<f64>();
                    let mut acc = p.turn_probability;
                    if u < acc {
                        let turn = (20.0 + 40.0 * rng.random::<f64>()).to_radians();
                        yaw += if rng.random::<bool>() { turn } else { -turn };
                    } else if u < {
                        acc += p.elevation_probability;
                        acc
                    } {
                        let dive = (5.0 + 15.0 * rng.random::<f64>()).to_radians();
                        pitch = (pitch + if rng.random::<bool>() { dive } else { -dive }).clamp(-0.45, 0.45);
                    } else if u < {
                        acc += p.fork_frequency;
                        acc
                    } {
                        let side = (40.0 + 50.0 * rng.random::<f64>()).to_radians();
                        let fork_yaw = yaw + if rng.random::<bool>() { side } else { -side };
                        stack.push((pos, fork_yaw, 0.0, radius * 0.8, (steps - step) / 2, 0));
                    } else if u < acc + p.cavern_probability {
                        cavern = 1 + (rng.random::<f64>() * 3.0) as i64;
                    }
                    radius = if cavern > 0 {
                        cavern -= 1;
                        p.cavern_size * (1.5 + rng.random::<f64>())
                    } else {
                        // Relax towards the typical size, with some wobble.
                        0.5 * radius + 0.5 * p.cavern_size * (0.6 + 0.5 * rng.random::<f64>())
                    };
                    pitch *= 0.85;
                    let dir = DVec3::new(
                        libm::cos(pitch) * libm::cos(yaw),
                        libm::cos(pitch) * libm::sin(yaw),
                        libm::sin(pitch),
                    );
                    let next = pos + dir * p.step_length;
                    let floor_share = 0.35 + 0.4 * rng.random::<f64>();
                    segments.push(Segment {
                        a: pos.as_vec3(),
                        b: next.as_vec3(),
                        radius: radius as f32,
                        floor: (pos.z.min(next.z) - floor_share * radius) as f32,
                    });
                    pos = next;
                }
            }
        }
        Caves::bucketed(segments, start)
    }

    fn bucketed(segments: Vec<Segment>, start: Vec3) -> Caves {
        let r_max = segments.iter().fold(1.0f32, |m, s| m.max(s.radius));
        let bucket = 2.0 * r_max;
        let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        for s in &segments {
            lo = lo.min(s.a.min(s.b) - s.radius);
            hi = hi.max(s.a.max(s.b) + s.radius);
        }
        if segments.is_empty() {
            (lo, hi) = (Vec3::ZERO, Vec3::ZERO);
        }
        let origin = lo - Vec3::splat(bucket);
        let dims = ((hi + Vec3::splat(bucket) - origin) / bucket).ceil().as_uvec3().max(glam::UVec3::ONE).to_array();
        let cells = (dims[0] * dims[1] * dims[2]) as usize;
        let mut lists: Vec<Vec<u32>> = vec![Vec::new(); cells];
        for (i, s) in segments.iter().enumerate() {
            // Every bucket within one bucket of the segment's box lists it.
            let a = ((s.a.min(s.b) - s.radius - bucket - origin) / bucket).floor().max(Vec3::ZERO).as_uvec3();
            let b = ((s.a.max(s.b) + s.radius + bucket - origin) / bucket).floor().as_uvec3();
            for z in a.z..=b.z.min(dims[2] - 1) {
                for y in a.y..=b.y.min(dims[1] - 1) {
                    for x in a.x..=b.x.min(dims[0] - 1) {
                        lists[(x + dims[0] * (y + dims[1] * z)) as usize].push(i as u32);
                    }
                }
            }
        }
        let mut offsets = Vec::with_capacity(cells + 1);
        let mut items = Vec::new();
        offsets.push(0);
        for l in lists {
            items.extend(l);
            offsets.push(items.len() as u32);
        }
        Caves { segments, start, origin, bucket, dims, offsets, items }
    }

    /// Signed distance to the cave air (negative inside a passage), exact where below the
    /// bucket size and clamped to it beyond: carving uses only where it is small.
    #[inline]
    pub fn distance(&self, p: Vec3) -> f32 {
        let c = ((p - self.origin) / self.bucket).floor();
        if c.x < 0.0 || c.y < 0.0 || c.z < 0.0 {
            return self.bucket;
        }
        let c = c.as_uvec3();
        if c.x >= self.dims[0] || c.y >= self.dims[1] || c.z >= self.dims[2] {
            return self.bucket;
        }
        let k = (c.x + self.dims[0] * (c.y + self.dims[1] * c.z)) as usize;
        let mut d = self.bucket;
        for &i in &self.items[self.offsets[k] as usize..self.offsets[k + 1] as usize] {
            let s = &self.segments[i as usize];
            d = d.min(tunnel(p, s.a, s.b, s.radius, s.floor));
        }
        d
    }
}
