//! Gaits as pure functions of time: root motion along +X over the ground, a phase per leg,
//! planted feet held on the ground by analytic two-bone IK, a travelling body wave for
//! swimming and wing flaps for flight.
//!
//! A pose is first a world-space rotation delta per joint (about the joint, applied to its
//! bind orientation; a joint without one takes its parent's, so it rides along rigidly), then
//! joint-local transforms for UsdSkel.

use std::f64::consts::{PI, TAU};

use glam::{DMat3, DQuat, DVec2, DVec3, Vec2, Vec3};

use crate::build::{Creature, Side};
use crate::parts::PartKind;
use crate::skeleton::{Pose, Skeleton};

mod face;
mod hop;
mod hover;
mod slither;

#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Gait {
    Idle,
    Walk,
    Run,
    Swim,
    Fly,
    Slither,
    Hop,
    Hover,
}

impl Gait {
    pub const ALL: [Gait; 8] =
        [Gait::Idle, Gait::Walk, Gait::Run, Gait::Swim, Gait::Fly, Gait::Slither, Gait::Hop, Gait::Hover];

    pub fn name(self) -> &'static str {
        match self {
            Gait::Idle => "idle",
            Gait::Walk => "walk",
            Gait::Run => "run",
            Gait::Swim => "swim",
            Gait::Fly => "fly",
            Gait::Slither => "slither",
            Gait::Hop => "hop",
            Gait::Hover => "hover",
        }
    }

    /// A natural speed for a creature `length` metres long, m/s: animals of one shape move
    /// at about the same lengths per second.
    pub fn speed(self, length: f32) -> f32 {
        let lengths_per_second = match self {
            Gait::Idle => 0.0,
            Gait::Walk => 0.7,
            Gait::Run => 3.0,
            Gait::Swim => 1.2,
            Gait::Fly => 20.0,
            Gait::Slither => 0.3,
            // The mean over hops and pauses, and over hovering and darts.
            Gait::Hop => 1.5,
            Gait::Hover => 2.5,
        };
        lengths_per_second * length
    }
}

impl std::str::FromStr for Gait {
    type Err = String;
    fn from_str(s: &str) -> Result<Gait, String> {
        Gait::ALL.into_iter().find(|g| g.name() == s).ok_or_else(|| {
            let names: Vec<&str> = Gait::ALL.iter().map(|g| g.name()).collect();
            format!("unknown gait {s:?} (known: {})", names.join(", "))
        })
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Animation {
    /// One per frame, `time` is the frame number (a USD time code).
    pub samples: Vec<Pose>,
    /// Per frame, per foot (the creature's `feet` order): planted.
    pub contacts: Vec<Vec<bool>>,
    /// The gait played: a creature without legs swims for Walk, Run and Idle; one without
    /// wings walks for Fly.
    pub gait: Gait,
}

impl Animation {
    /// The same motion with the root's travel along +X at `speed` m/s taken out, for a
    /// creature whose path is its prim's own transform over time (a school's fish, a flock's
    /// bird): the body still beats and flaps, and stays at its prim's origin.
    pub fn without_travel(mut self, skeleton: &Skeleton, speed: f32, fps: f64) -> Animation {
        let roots: Vec<usize> = (0..skeleton.joints.len()).filter(|&i| skeleton.joints[i].parent.is_none()).collect();
        for pose in &mut self.samples {
            let travel = (f64::from(speed) * pose.time / fps.max(1e-6)) as f32;
            for &r in &roots {
                pose.translations[r].x -= travel;
            }
        }
        self
    }
}

/// Animates `frames` (first..=last) at `fps`, moving at `speed` m/s along +X. `ground` gives
/// the terrain height (creature space) under a point; `soles` may replace each foot's sole
/// point (empty: the cage's lowest foot points).
pub fn animate(
    creature: &Creature,
    gait: Gait,
    frames: (i64, i64),
    fps: f64,
    speed: f32,
    ground: &dyn Fn(Vec2) -> f32,
    soles: &[Vec3],
) -> Animation {
    let gait = playable(creature, gait);
    let rig = Rig::new(creature);
    let mut samples = Vec::new();
    let mut contacts = Vec::new();
    for frame in frames.0..=frames.1 {
        let t = frame as f64 / fps.max(1e-6);
        let speed = f64::from(speed);
        let (mut deltas, root, planted) = match gait {
            Gait::Idle | Gait::Walk | Gait::Run => rig.legged(creature, gait, t, speed, ground, soles),
            Gait::Swim => rig.swim(creature, t, speed),
            Gait::Fly => rig.fly(creature, t, speed),
            Gait::Slither => rig.slither(creature, t, speed, ground),
            Gait::Hop => rig.hop(creature, t, speed, ground, soles),
            Gait::Hover => rig.hover(creature, t, speed),
        };
        rig.face(creature, gait, t, &mut deltas);
        samples.push(rig.pose(frame as f64, &deltas, root));
        contacts.push(planted);
    }
    Animation { samples, contacts, gait }
}

/// The gait a creature can play: one without legs swims (a snake slithers) for Walk, Run,
/// Idle and Hop; one without wings walks (or swims) for Fly; one without membrane wings flies
/// for Hover; one without a long spine swims for Slither.
fn playable(creature: &Creature, gait: Gait) -> Gait {
    let has = |kind: PartKind| creature.parts.iter().any(|p| p.kind == kind);
    let legless = creature.feet.is_empty();
    let crawler = if has(PartKind::BodySerpent) { Gait::Slither } else { Gait::Swim };
    match gait {
        Gait::Idle | Gait::Walk | Gait::Run | Gait::Hop if legless => crawler,
        Gait::Slither if !has(PartKind::BodySerpent) => {
            if legless {
                Gait::Swim
            } else {
                Gait::Walk
            }
        }
        Gait::Hover if !has(PartKind::Membrane) => playable(creature, Gait::Fly),
        Gait::Fly if !has(PartKind::Wing) && !has(PartKind::Membrane) => playable(creature, Gait::Walk),
        Gait::Fly if !has(PartKind::Wing) => Gait::Hover,
        g => g,
    }
}

pub(super) struct Rig {
    pub(super) parents: Vec<Option<usize>>,
    pub(super) bind_rot: Vec<DQuat>,
    pub(super) bind_pos: Vec<DVec3>,
    /// The last segment of each joint's name.
    pub(super) names: Vec<String>,
}

impl Rig {
    fn new(c: &Creature) -> Rig {
        let j = &c.skeleton.joints;
        Rig {
            parents: j.iter().map(|j| j.parent).collect(),
            bind_rot: j.iter().map(|j| DQuat::from_mat4(&j.bind_world).normalize()).collect(),
            bind_pos: j.iter().map(|j| j.bind_world.w_axis.truncate()).collect(),
            names: j.iter().map(|j| j.name.rsplit('/').next().unwrap_or("").to_string()).collect(),
        }
    }

    pub(super) fn joints_of(&self, part_prefix: &str) -> Vec<usize> {
        (0..self.names.len()).filter(|&i| self.names[i].starts_with(part_prefix)).collect()
    }

    /// Every joint's delta: its own where set, else its parent's.
    pub(super) fn resolve(&self, set: &[Option<DQuat>]) -> Vec<DQuat> {
        let mut out: Vec<DQuat> = Vec::with_capacity(set.len());
        for (own, parent) in set.iter().zip(&self.parents) {
            let inherited = parent.map_or(DQuat::IDENTITY, |p| out[p]);
            out.push(own.unwrap_or(inherited));
        }
        out
    }

    pub(super) fn positions(&self, deltas: &[DQuat], root: DVec3) -> Vec<DVec3> {
        let mut out: Vec<DVec3> = Vec::with_capacity(deltas.len());
        for i in 0..deltas.len() {
            out.push(match self.parents[i] {
                Some(p) => out[p] + deltas[p] * (self.bind_pos[i] - self.bind_pos[p]),
                None => root + self.bind_pos[i],
            });
        }
        out
    }

    fn pose(&self, time: f64, deltas: &[DQuat], root: DVec3) -> Pose {
        let n = deltas.len();
        let world: Vec<DQuat> = (0..n).map(|i| (deltas[i] * self.bind_rot[i]).normalize()).collect();
        let mut pose = Pose {
            time,
            translations: Vec::with_capacity(n),
            rotations: Vec::with_capacity(n),
            scales: vec![Vec3::ONE; n],
        };
        for i in 0..n {
            let (t, r) = match self.parents[i] {
                Some(p) => {
                    (self.bind_rot[p].inverse() * (self.bind_pos[i] - self.bind_pos[p]), world[p].inverse() * world[i])
                }
                None => (root + self.bind_pos[i], world[i]),
            };
            pose.translations.push(t.as_vec3());
            pose.rotations.push(r.normalize().as_quat());
        }
        pose
    }

    fn legged(
        &self,
        c: &Creature,
        gait: Gait,
        t: f64,
        speed: f64,
        ground: &dyn Fn(Vec2) -> f32,
        soles: &[Vec3],
    ) -> (Vec<DQuat>, DVec3, Vec<bool>) {
        let n = self.names.len();
        let g = |p: DVec2| f64::from(ground(p.as_vec2()));
        let leg: f64 = c.feet.iter().map(|f| self.chain_length(f.chain)).sum::<f64>() / c.feet.len() as f64;
        let quadruped = c.feet.len() == 4;
        let moving = gait != Gait::Idle && speed > 1e-6;
        let (duty, stride) = match gait {
            Gait::Run => (0.38, 1.3 * leg),
            _ if c.feet.len() > 4 => (0.55, 0.8 * leg),
            _ => (0.62, 0.75 * leg),
        };
        let period = if moving { stride / speed } else { 3.5 };
        let x = if moving { speed * t } else { 0.0 };
        let cycle = t / period;
        // Moving, the body crouches a little so that the legs keep reach over a stride.
        let bob = if moving {
            (if gait == Gait::Run { 0.04 } else { 0.012 }) * leg * (2.0 * TAU * cycle).cos() - 0.05 * leg
        } else {
            // Breathing: the body rises and falls a little, about 17 times a minute.
            0.004 * leg * (TAU * cycle).sin()
        };
        let root = DVec3::new(x, 0.0, g(DVec2::new(x, 0.0)) + bob);
        let mut set: Vec<Option<DQuat>> = vec![None; n];
        // The head looks about when idle; the tail sways with the stride.
        if let Some(head) = self.names.iter().position(|s| s == "head_0") {
            let yaw = if moving { 0.03 * (TAU * cycle).sin() } else { 0.15 * (TAU * t / 6.0).sin() };
            set[head] = Some(DQuat::from_rotation_z(yaw));
        }
        for (k, j) in self.joints_of("tail_").into_iter().enumerate() {
            set[j] = Some(DQuat::from_rotation_z(0.12 * (k as f64 + 1.0) * (TAU * cycle - 0.6 * k as f64).sin()));
        }
        let deltas = self.resolve(&set);
        let positions = self.positions(&deltas, root);
        let mut planted = Vec::with_capacity(c.feet.len());
        for (i, foot) in c.feet.iter().enumerate() {
            let sole = soles.get(i).copied().unwrap_or(foot.sole).as_dvec3();
            let right = if foot.side == Side::Right { 1.0 } else { 0.0 };
            let phase = match gait {
                Gait::Run if quadruped => (foot.pair as f64 * 0.5 + right * 0.15).fract(),
                // Touch-downs in the lateral sequence: left fore, right hind, right fore, left hind.
                _ if quadruped => (foot.pair as f64 * 0.25 + right * 0.5).fract(),
                _ => (foot.pair as f64 * 0.5 + right * 0.5).fract(),
            };
            let p = (cycle + phase).rem_euclid(1.0);
            let sweep = if moving { duty * stride } else { 0.0 };
            let (dx, lift, down) = if !moving || p < duty {
                (sweep / 2.0 - p / duty * sweep, 0.0, true)
            } else {
                let s = (p - duty) / (1.0 - duty);
                let e = s * s * (3.0 - 2.0 * s);
                let height = if gait == Gait::Run { 0.22 } else { 0.14 };
                (-sweep / 2.0 + e * sweep, height * leg * (PI * s).sin(), false)
            };
            // A planted foot stays where it landed: its world x is constant over the stance.
            let fx = if moving && down { x - (p / duty) * sweep + sweep / 2.0 + sole.x } else { x + dx + sole.x };
            let target = DVec3::new(fx, sole.y, g(DVec2::new(fx, sole.y)) + lift);
            self.plant(foot.chain, sole, target, (&positions, &deltas), &mut set);
            planted.push(down);
        }
        (self.resolve(&set), root, planted)
    }

    /// Sets a leg's hip and knee so that its sole point `sole` (bind pose) reaches `target`,
    /// the ankle keeping its bind orientation; `at` holds the positions and deltas before.
    pub(super) fn plant(
        &self,
        chain: [usize; 3],
        sole: DVec3,
        target: DVec3,
        (positions, deltas): (&[DVec3], &[DQuat]),
        set: &mut [Option<DQuat>],
    ) {
        let [hip, knee, ankle] = chain;
        let parent = deltas[self.parents[hip].expect("a hip has a parent")];
        let (d_hip, d_knee) = self.two_bone(chain, positions[hip], parent, target - (sole - self.bind_pos[ankle]));
        set[hip] = Some(d_hip);
        set[knee] = Some(d_knee);
        set[ankle] = Some(DQuat::IDENTITY);
    }

    /// The length of the creature along its X axis (the cage's extent), m.
    pub(super) fn length(c: &Creature) -> f64 {
        let xs = c.cage.positions.iter().map(|p| f64::from(p.x));
        let (lo, hi) = xs.fold((f64::MAX, f64::MIN), |(lo, hi), x| (lo.min(x), hi.max(x)));
        (hi - lo).max(1e-6)
    }

    pub(super) fn chain_length(&self, [h, k, a]: [usize; 3]) -> f64 {
        self.bind_pos[h].distance(self.bind_pos[k]) + self.bind_pos[k].distance(self.bind_pos[a])
    }

    /// Analytic two-bone IK: hip and knee deltas that put the ankle at `target`, bending in
    /// the bind pose's leg plane as the hip's parent carries it.
    pub(super) fn two_bone(&self, [h, k, a]: [usize; 3], hip: DVec3, parent: DQuat, target: DVec3) -> (DQuat, DQuat) {
        let (hb, kb, ab) = (self.bind_pos[h], self.bind_pos[k], self.bind_pos[a]);
        let (upper, lower) = (kb - hb, ab - kb);
        let (la, lb) = (upper.length(), lower.length());
        let plane_b = upper.cross(ab - hb).normalize_or(DVec3::Y);
        let to = target - hip;
        let d = to.length().clamp((la - lb).abs() + 1e-9, la + lb - 1e-9);
        let e = to.normalize_or((ab - hb).normalize_or(DVec3::NEG_Z));
        let plane = parent * plane_b;
        let plane = (plane - e * plane.dot(e)).normalize_or(plane_b);
        let cos = ((la * la + d * d - lb * lb) / (2.0 * la * d)).clamp(-1.0, 1.0);
        let knee = hip + (e * cos + e.cross(plane) * (1.0 - cos * cos).sqrt()) * la;
        let d_hip = align(upper, plane_b, knee - hip, plane);
        let d_knee = align(lower, plane_b, target - knee, plane);
        (d_hip, d_knee)
    }

    fn swim(&self, c: &Creature, t: f64, speed: f64) -> (Vec<DQuat>, DVec3, Vec<bool>) {
        let n = self.names.len();
        let spine: Vec<usize> = self.joints_of("body_").into_iter().chain(self.joints_of("tail_")).collect();
        let xs: Vec<f64> = spine.iter().map(|&j| self.bind_pos[j].x).collect();
        let (front, back) = xs.iter().fold((f64::MIN, f64::MAX), |(f, b), &x| (f.max(x), b.min(x)));
        let length = c.cage.positions.iter().map(|p| f64::from(p.x)).fold(f64::MIN, f64::max)
            - c.cage.positions.iter().map(|p| f64::from(p.x)).fold(f64::MAX, f64::min);
        let beat = (speed / (0.7 * length.max(1e-6))).max(0.6);
        let mut set: Vec<Option<DQuat>> = vec![None; n];
        for (&j, &x) in spine.iter().zip(&xs) {
            let s = ((front - x) / (front - back).max(1e-9)).clamp(0.0, 1.0);
            let angle = 0.22 * (0.25 + 0.75 * s * s) * (TAU * beat * t - TAU * 0.8 * s).sin();
            set[j] = Some(DQuat::from_rotation_z(angle));
        }
        let deltas = self.resolve(&set);
        // The head holds its line: the wave travels back along the body, as a fish swims.
        let head = spine.iter().copied().max_by(|&a, &b| self.bind_pos[a].x.total_cmp(&self.bind_pos[b].x));
        let mut root = DVec3::new(speed * t, 0.0, 0.01 * length * (TAU * beat * t * 0.5).sin());
        if let Some(h) = head {
            root.y -= self.positions(&deltas, root)[h].y - self.bind_pos[h].y;
        }
        (deltas, root, vec![false; c.feet.len()])
    }

    fn fly(&self, c: &Creature, t: f64, speed: f64) -> (Vec<DQuat>, DVec3, Vec<bool>) {
        let n = self.names.len();
        let span = self.joints_of("wing_left").iter().map(|&j| self.bind_pos[j].y).fold(0.0, f64::max).max(0.02);
        let beat = 1.6 / span.sqrt();
        let flap = (TAU * beat * t).sin();
        let mut set: Vec<Option<DQuat>> = vec![None; n];
        for (side, sign) in [("wing_left", 1.0), ("wing_right", -1.0)] {
            for (k, j) in self.joints_of(side).into_iter().enumerate() {
                let lag = (TAU * beat * t - 0.5 * k as f64).sin();
                let angle = 0.6 * flap + 0.15 * k as f64 * lag;
                set[j] = Some(DQuat::from_rotation_x(sign * angle));
            }
        }
        for j in self.joints_of("tail_") {
            set[j] = Some(DQuat::from_rotation_y(0.05 * flap));
        }
        let root = DVec3::new(speed * t, 0.0, -0.08 * span * flap);
        (self.resolve(&set), root, vec![false; c.feet.len()])
    }
}

/// The rotation taking direction `from` with plane normal `n_from` onto `to` with `n_to`.
fn align(from: DVec3, n_from: DVec3, to: DVec3, n_to: DVec3) -> DQuat {
    let frame = |x: DVec3, n: DVec3| {
        let x = x.normalize();
        let n = (n - x * n.dot(x)).normalize();
        DMat3::from_cols(x, n, x.cross(n))
    };
    DQuat::from_mat3(&(frame(to, n_to) * frame(from, n_from).transpose())).normalize()
}
