//! From a genome to a creature: parts placed on their parents, the cage, the skeleton, skin
//! weights, feet and feathers, in creature space (metres, +Z up, facing +X, the ground at 0).

use glam::{DMat4, DVec3, EulerRot, Mat3, Quat, Vec2, Vec3};

use crate::Template;
use crate::cage::{CageBuilder, ControlMesh, RING, ring_angle};
use crate::genome::{Genome, PartNode};
use crate::parts::{self, PartKind, Shape, Values};
use strata_mesh::skin::{Influences, skin_points, skinning_transforms};

use crate::skeleton::{Joint, Skeleton, rigid};

/// Joints that move each cage vertex.
pub const INFLUENCES: usize = 4;

#[derive(Clone, Debug, PartialEq)]
pub struct PartLabel {
    pub name: String,
    pub kind: PartKind,
    /// What it is made of, for materials: fur, feathers, scales, chitin, skin, eye, horn,
    /// hoof, claw, beak, fin.
    pub look: &'static str,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    Left,
    Right,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Foot {
    /// The leg part's name.
    pub name: String,
    /// The ankle: the joint whose world rotation a planted foot keeps.
    pub joint: usize,
    /// The two-bone IK chain: hip, knee, ankle.
    pub chain: [usize; 3],
    pub side: Side,
    /// 0 for the frontmost pair, counting back.
    pub pair: usize,
    /// The foot's lowest cage point, creature space, bind pose.
    pub sole: Vec3,
}

/// A rigid feather, bound to one joint with weight 1 (bind pose, creature space).
#[derive(Clone, Debug, PartialEq)]
pub struct Feather {
    pub joint: usize,
    pub part: u16,
    pub mesh: ControlMesh,
    /// Face-varying, one per face-vertex.
    pub uvs: Vec<Vec2>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Creature {
    pub template: Template,
    /// Catmull-Clark control cage, rest pose, creature space.
    pub cage: ControlMesh,
    /// Face-varying: one per face-vertex of the cage.
    pub uvs: Vec<Vec2>,
    pub face_parts: Vec<u16>,
    pub vertex_parts: Vec<u16>,
    pub parts: Vec<PartLabel>,
    /// Per cage vertex, weights summing to 1.
    pub skin: Influences,
    pub skeleton: Skeleton,
    pub feet: Vec<Foot>,
    pub feathers: Vec<Feather>,
    /// The neck's length over the body's (0 without a neck): what makes a herbivore
    /// giraffe-like, for its coat.
    pub neck_ratio: f32,
}

/// A placed part: its centre line and frames in creature space.
struct Placed {
    centre: Vec<Vec3>,
    /// Ring frames: local (X tangent, Y left, Z up) to creature space.
    frames: Vec<Quat>,
    profiles: Vec<[f32; RING]>,
    /// Fraction of the centre line's length at each ring.
    along: Vec<f32>,
    /// (t, joint index) of the part's own joints.
    joints: Vec<(f32, usize)>,
    /// The joint that moves the part's start (its first own joint, else its parent's).
    bound: usize,
}

impl Placed {
    fn at(&self, u: f32) -> (Vec3, Quat, usize, f32) {
        let n = self.centre.len();
        let k = self.along.partition_point(|&a| a <= u).clamp(1, n - 1) - 1;
        let span = (self.along[k + 1] - self.along[k]).max(1e-9);
        let f = ((u - self.along[k]) / span).clamp(0.0, 1.0);
        (self.centre[k].lerp(self.centre[k + 1], f), self.frames[k].slerp(self.frames[k + 1], f), k, f)
    }

    /// The point at (u, v, r) and the frame there.
    fn surface(&self, u: f32, v: f32, r: f32) -> (Vec3, Quat) {
        let (c, frame, k, f) = self.at(u);
        let a = v.rem_euclid(1.0) * RING as f32;
        let (j, g) = (a.floor() as usize % RING, a.fract());
        let rho = |p: &[f32; RING]| p[j] * (1.0 - g) + p[(j + 1) % RING] * g;
        let radius = rho(&self.profiles[k]) * (1.0 - f) + rho(&self.profiles[k + 1]) * f;
        let theta = std::f32::consts::TAU * v;
        (c + frame * (Vec3::new(0.0, libm::sinf(theta), libm::cosf(theta)) * radius * r), frame)
    }

    /// The joint that moves a child attached at `u`.
    fn joint_for(&self, u: f32) -> usize {
        self.joints.iter().rev().find(|(t, _)| *t <= u + 1e-6).or(self.joints.first()).map_or(self.bound, |j| j.1)
    }
}

/// Parallel-transport frames along a centre line, starting with the part's up (+Z).
fn frames(centre: &[Vec3]) -> Vec<Quat> {
    let n = centre.len();
    let tangent = |k: usize| (centre[(k + 1).min(n - 1)] - centre[k.saturating_sub(1)]).normalize_or(Vec3::X);
    let t0 = tangent(0);
    let mut up = (Vec3::Z - t0 * Vec3::Z.dot(t0)).normalize_or(-Vec3::X);
    (0..n)
        .map(|k| {
            let t = tangent(k);
            up = (up - t * up.dot(t)).normalize_or(up);
            let left = up.cross(t);
            Quat::from_mat3(&Mat3::from_cols(t, left, up)).normalize()
        })
        .collect()
}

fn rotation(r: [f64; 3]) -> Quat {
    let d = |x: f64| (x as f32).to_radians();
    Quat::from_euler(EulerRot::ZYX, d(r[2]), d(r[1]), d(r[0]))
}

fn look(template: Template, kind: PartKind) -> &'static str {
    use PartKind::*;
    use Template::*;
    let arthropod = matches!(template, Beetle | Crab | Lobster | Dragonfly);
    let skin = match template {
        Carnivore | Herbivore => "fur",
        Bird => "feathers",
        Fish | Lizard | Snake => "scales",
        Frog => "skin",
        Beetle | Dragonfly => "chitin",
        Crab | Lobster => "shell",
    };
    match kind {
        // Compound eyes are dark facets; a vertebrate's eye has cornea, iris and pupil.
        Eye if arthropod => "eye",
        Eye => "eyeball",
        Nose => "nose",
        Horn => "horn",
        Hoof => "hoof",
        Claw if template == Bird => "scales",
        Claw => "claw",
        Beak => "beak",
        Fin => "fin",
        Membrane => "membrane",
        Teeth => "teeth",
        Tongue => "tongue",
        Mandible if arthropod => skin,
        Mandible => "chitin",
        LegBird => "scales",
        Jaw if template == Bird => "beak",
        _ => skin,
    }
}

struct Builder {
    template: Template,
    cage: CageBuilder,
    labels: Vec<PartLabel>,
    placed: Vec<Option<Placed>>,
    parents: Vec<Option<usize>>,
    joints: Vec<Joint>,
    /// Each joint's bone: from the joint to the next along its part (for skin weights).
    bones: Vec<(Vec3, Vec3)>,
    feathers: Vec<Feather>,
    /// Per part: the parent joint it hangs from (a rigid part rides it with weight 1).
    attach_joint: Vec<usize>,
    /// Per part: its size factor with its ancestors' (below 1 while it vanishes).
    scales: Vec<f64>,
    /// Per part: the sheet's own joint, which moves it rigidly.
    rigid: Vec<Option<usize>>,
}

impl Builder {
    fn add_joint(&mut self, name: String, parent: Option<usize>, position: Vec3, frame: Quat) -> usize {
        let path = match parent {
            Some(p) => format!("{}/{}", self.joints[p].name, name),
            None => name,
        };
        self.joints.push(Joint {
            name: path,
            parent,
            rest_local: DMat4::IDENTITY,
            bind_world: rigid(frame.as_dquat(), position.as_dvec3()),
        });
        self.bones.push((position, position));
        self.joints.len() - 1
    }

    fn part(&mut self, node: &PartNode, parent: Option<usize>, base: (Vec3, Quat), attach_joint: usize, scale: f64) {
        let index = self.labels.len();
        let id = index as u16;
        self.labels.push(PartLabel { name: node.name.clone(), kind: node.kind, look: look(self.template, node.kind) });
        self.parents.push(parent);
        self.attach_joint.push(attach_joint);
        self.scales.push(scale);
        self.placed.push(None);
        self.rigid.push(None);
        let values = Values { kind: node.kind, map: &node.params, scale: scale.max(1e-4) as f32 };
        let (origin, rot) = base;
        match parts::shape(node.kind, &values) {
            Shape::Sheet { rows } => {
                let rows: Vec<Vec<Vec3>> = rows.iter().map(|r| r.iter().map(|&p| origin + rot * p).collect()).collect();
                self.cage.sheet(id, &rows);
                // A sheet with a joint (a lid, a wing) turns about its root, rigidly bound.
                if !node.kind.joints().is_empty() {
                    let j = self.add_joint(format!("{}_0", node.name), Some(attach_joint), origin, rot);
                    self.rigid[index] = Some(j);
                }
            }
            Shape::Tube { centre, profiles, joints } => {
                let local_frames = frames(&centre);
                let centre: Vec<Vec3> = centre.iter().map(|&c| origin + rot * c).collect();
                let frames: Vec<Quat> = local_frames.iter().map(|&f| (rot * f).normalize()).collect();
                let mut along = vec![0.0f32];
                for k in 1..centre.len() {
                    along.push(along[k - 1] + centre[k].distance(centre[k - 1]));
                }
                let total = along.last().copied().unwrap_or(0.0).max(1e-9);
                along.iter_mut().for_each(|a| *a /= total);
                let rings: Vec<[Vec3; RING]> = (0..centre.len())
                    .map(|k| {
                        std::array::from_fn(|j| {
                            let a = ring_angle(j);
                            centre[k] + frames[k] * (Vec3::new(0.0, libm::sinf(a), libm::cosf(a)) * profiles[k][j])
                        })
                    })
                    .collect();
                let mean = |p: &[f32; RING]| p.iter().sum::<f32>() / RING as f32;
                let last = centre.len() - 1;
                let start_pole = centre[0] - frames[0] * Vec3::X * (0.4 * mean(&profiles[0]));
                let end_pole = centre[last] + frames[last] * Vec3::X * (0.4 * mean(&profiles[last]));
                let first_uv = self.cage.uvs.len();
                self.cage.tube(id, &rings, start_pole, end_pole);
                if node.kind == PartKind::Eye {
                    polar_uvs(&mut self.cage.uvs[first_uv..]);
                }
                let mut placed = Placed { centre, frames, profiles, along, joints: Vec::new(), bound: attach_joint };
                let mut previous = attach_joint;
                for (m, &t) in joints.iter().enumerate() {
                    let (c, frame, _, _) = placed.at(t);
                    let j = self.add_joint(format!("{}_{m}", node.name), Some(previous), c, frame);
                    placed.joints.push((t, j));
                    previous = j;
                }
                // Each own joint's bone runs to the next joint, the last to the part's end.
                for w in 0..placed.joints.len() {
                    let from = placed.at(placed.joints[w].0).0;
                    let to = placed.joints.get(w + 1).map_or(placed.centre[last], |n| placed.at(n.0).0);
                    self.bones[placed.joints[w].1] = (from, to);
                }
                if let Some(&(_, first)) = placed.joints.first() {
                    placed.bound = first;
                }
                self.placed[index] = Some(placed);
            }
        }
        for child in &node.children {
            let (point, frame, joint) = match &self.placed[index] {
                Some(p) => {
                    let (u, v, r) = (child.attach.u as f32, child.attach.v as f32, child.attach.r as f32);
                    let (point, frame) = p.surface(u, v, r);
                    (point, frame, p.joint_for(u))
                }
                None => (origin, rot, self.rigid[index].unwrap_or(attach_joint)),
            };
            let child_rot = (frame * rotation(child.attach.rotation)).normalize();
            self.part(child, Some(index), (point, child_rot), joint, scale * child.scale);
        }
    }
}

impl Genome {
    /// The creature this genome describes. Legs are lengthened or shortened so that every
    /// sole reaches the ground together (the lowest sole sets it), whatever the attachments.
    pub fn build(&self) -> Creature {
        let mut genome = self.clone();
        let mut creature = genome.build_as_is();
        for _ in 0..3 {
            let lowest = creature.feet.iter().map(|f| f.sole.z).fold(f32::INFINITY, f32::min);
            if creature.feet.iter().all(|f| f.sole.z - lowest < 1e-4) {
                break;
            }
            for foot in &creature.feet {
                let hip = creature.skeleton.joints[foot.chain[0]].bind_world.w_axis.z as f32;
                let factor = f64::from((hip - lowest) / (hip - foot.sole.z).max(1e-6));
                if let Some(node) = find_mut(&mut genome.root, &foot.name)
                    && let Some(length) = node.params.get_mut("length")
                {
                    *length *= factor;
                }
            }
            creature = genome.build_as_is();
        }
        creature
    }

    fn neck_ratio(&self) -> f32 {
        let length = |n: &PartNode| n.params.get("length").copied().unwrap_or(0.0) * n.scale;
        let neck = self.root.walk().into_iter().find(|n| n.name == "neck").map_or(0.0, length);
        (neck / length(&self.root).max(1e-9)) as f32
    }

    fn build_as_is(&self) -> Creature {
        let mut b = Builder {
            template: self.template,
            cage: CageBuilder::default(),
            labels: Vec::new(),
            placed: Vec::new(),
            parents: Vec::new(),
            joints: Vec::new(),
            bones: Vec::new(),
            feathers: Vec::new(),
            attach_joint: Vec::new(),
            scales: Vec::new(),
            rigid: Vec::new(),
        };
        let root = b.add_joint("root".into(), None, Vec3::ZERO, Quat::IDENTITY);
        let body_rot = rotation(self.root.attach.rotation);
        b.part(&self.root, None, (Vec3::ZERO, body_rot), root, self.root.scale);
        b.add_feathers(&self.root);
        let mut feet = b.feet();
        // Stand on the ground: the lowest sole (or, footless, the lowest point) at z = 0.
        let lowest = if feet.is_empty() {
            b.cage.mesh.positions.iter().map(|p| p.z).fold(f32::INFINITY, f32::min)
        } else {
            feet.iter().map(|f| f.sole.z).fold(f32::INFINITY, f32::min)
        };
        let shift = Vec3::new(0.0, 0.0, -lowest);
        b.cage.mesh.positions.iter_mut().for_each(|p| *p += shift);
        b.feathers.iter_mut().flat_map(|f| f.mesh.positions.iter_mut()).for_each(|p| *p += shift);
        feet.iter_mut().for_each(|f| f.sole += shift);
        b.bones.iter_mut().for_each(|(a, c)| {
            *a += shift;
            *c += shift;
        });
        for j in b.joints.iter_mut().skip(1) {
            j.bind_world = DMat4::from_translation(shift.as_dvec3()) * j.bind_world;
        }
        let binds: Vec<DMat4> = b.joints.iter().map(|j| j.bind_world).collect();
        for j in &mut b.joints {
            j.rest_local = j.parent.map_or(j.bind_world, |p| binds[p].inverse() * j.bind_world);
        }
        let skin = b.skin();
        Creature {
            template: self.template,
            cage: b.cage.mesh,
            uvs: b.cage.uvs,
            face_parts: b.cage.face_parts,
            vertex_parts: b.cage.vertex_parts,
            parts: b.labels,
            skin,
            skeleton: Skeleton { joints: b.joints },
            feet,
            feathers: b.feathers,
            neck_ratio: self.neck_ratio(),
        }
    }
}

impl Builder {
    /// Smooth weights: inverse distance to the bones of the vertex's own part and to the
    /// parent joint it hangs from (which fades with distance from the attachment).
    fn skin(&self) -> Influences {
        let mut skin = Influences { per_point: INFLUENCES, ..Influences::default() };
        for (&p, &part) in self.cage.mesh.positions.iter().zip(&self.cage.vertex_parts) {
            let part = part as usize;
            let own: Vec<usize> =
                self.placed[part].as_ref().map_or(Vec::new(), |pl| pl.joints.iter().map(|j| j.1).collect());
            let mut candidates: Vec<(f32, usize)> = Vec::new();
            if own.is_empty() {
                candidates.push((1.0, self.rigid[part].unwrap_or(self.attach_joint[part])));
            } else {
                let placed = self.placed[part].as_ref().expect("a tube");
                let radius = placed.profiles.iter().flatten().sum::<f32>() / (placed.profiles.len() * RING) as f32;
                let soft = (0.5 * radius).max(1e-5);
                let weight = |j: usize| {
                    let (a, c) = self.bones[j];
                    let d = distance_to_segment(p, a, c);
                    1.0 / (d * d + soft * soft).powi(2)
                };
                candidates.extend(own.iter().map(|&j| (weight(j), j)));
                if self.parents[part].is_some() {
                    let j = self.attach_joint[part];
                    candidates.push((weight(j) * 0.5, j));
                }
            }
            candidates.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
            candidates.truncate(INFLUENCES);
            let sum: f32 = candidates.iter().map(|c| c.0).sum();
            for k in 0..INFLUENCES {
                let (w, j) = candidates.get(k).copied().unwrap_or((0.0, 0));
                skin.joints.push(j as u32);
                skin.weights.push(if sum > 0.0 {
                    w / sum
                } else if k == 0 {
                    1.0
                } else {
                    0.0
                });
            }
        }
        skin
    }

    fn descendants(&self, part: usize) -> Vec<usize> {
        let mut out = vec![part];
        let mut k = 0;
        while k < out.len() {
            let p = out[k];
            out.extend((0..self.parents.len()).filter(|&c| self.parents[c] == Some(p)));
            k += 1;
        }
        out
    }

    fn feet(&self) -> Vec<Foot> {
        let mut feet: Vec<Foot> = Vec::new();
        // A vanishing leg (interpolation) is no foot: it neither stands nor is stretched down.
        for part in (0..self.labels.len()).filter(|&p| self.labels[p].kind.is_leg() && self.scales[p] >= 1.0) {
            let placed = self.placed[part].as_ref().expect("legs are tubes");
            let j: Vec<usize> = placed.joints.iter().map(|j| j.1).collect();
            let chain = [j[j.len() - 3], j[j.len() - 2], j[j.len() - 1]];
            let members = self.descendants(part);
            let sole = self
                .cage
                .mesh
                .positions
                .iter()
                .zip(&self.cage.vertex_parts)
                .filter(|(_, vp)| members.contains(&(**vp as usize)))
                .map(|(p, _)| *p)
                .min_by(|a, b| a.z.total_cmp(&b.z))
                .expect("a leg has vertices");
            let side = if sole.y >= 0.0 { Side::Left } else { Side::Right };
            feet.push(Foot { name: self.labels[part].name.clone(), joint: chain[2], chain, side, pair: 0, sole });
        }
        let hips: Vec<f64> = feet.iter().map(|f| self.joints[f.chain[0]].bind_world.w_axis.x).collect();
        for i in 0..feet.len() {
            feet[i].pair =
                (0..feet.len()).filter(|&k| feet[k].side == feet[i].side && hips[k] > hips[i] + 1e-9).count();
        }
        feet
    }

    fn add_feathers(&mut self, node: &PartNode) {
        let index = self.labels.iter().position(|l| l.name == node.name).expect("built");
        if matches!(node.kind, PartKind::Wing | PartKind::TailFan) {
            let values = Values { kind: node.kind, map: &node.params, scale: 1.0 };
            let placed = self.placed[index].as_ref().expect("a tube");
            let count = values.x("feather_count").round() as usize;
            let span: f32 = placed.centre.windows(2).map(|w| w[0].distance(w[1])).sum();
            let mut made = Vec::new();
            for k in 0..count {
                let f = k as f32 / (count - 1).max(1) as f32;
                let (root, dir, length, t) = if node.kind == PartKind::Wing {
                    let t = 0.12 + 0.88 * f;
                    let (c, frame, _, _) = placed.at(t);
                    let out = frame * Vec3::X;
                    // Inner feathers trail straight back, the outer ones fan out along the span.
                    let dir = (Vec3::NEG_X * (1.0 - 0.7 * f) + out * (0.15 + 0.9 * f * f)).normalize();
                    (c, dir, values.x("feather_length") * span * (0.55 + 0.45 * f), t)
                } else {
                    let last = placed.centre.len() - 1;
                    let (c, frame) = (placed.centre[last], placed.frames[last]);
                    let half = values.x("spread").to_radians() * 0.5;
                    let dir = Quat::from_rotation_z(-half + 2.0 * half * f) * (frame * Vec3::X);
                    (c, dir, values.m("feather_length") * (1.0 - 0.15 * (2.0 * f - 1.0).abs()), 0.5)
                };
                let lift = Vec3::Z * (k as f32 * 0.004 * length);
                made.push((placed.joint_for(t), feather(root + lift, dir, length)));
            }
            for (joint, (mesh, uvs)) in made {
                self.feathers.push(Feather { joint, part: index as u16, mesh, uvs });
            }
        }
        for c in &node.children {
            self.add_feathers(c);
        }
    }
}

/// A feather: a slightly cambered vane, 4 rows of quads along its shaft, 2 across.
fn feather(root: Vec3, dir: Vec3, length: f32) -> (ControlMesh, Vec<Vec2>) {
    let side = dir.cross(Vec3::Z).normalize_or(Vec3::Y);
    let normal = side.cross(dir).normalize_or(Vec3::Z);
    let mut b = CageBuilder::default();
    let rows: Vec<Vec<Vec3>> = (0..5)
        .map(|i| {
            let s = i as f32 / 4.0;
            let width = 0.24 * length * libm::powf(libm::sinf(std::f32::consts::PI * (0.12 + 0.88 * s)), 0.6).max(0.15);
            (0..3)
                .map(|j| {
                    let c = j as f32 - 1.0;
                    root + dir * (s * length) + side * (c * width * if c > 0.0 { 1.3 } else { 0.7 })
                        - normal * (0.04 * length * c * c)
                })
                .collect()
        })
        .collect();
    b.sheet(0, &rows);
    (b.mesh, b.uvs)
}

/// An eye's texture coordinates as the angle from its front pole over pi (u: 0 at the
/// pupil's centre, 1 at the back) and the turn around its axis (v), so that the eyeball
/// material draws pupil, iris and sclera as rings about the eye's axis. Rings sit evenly
/// along the eye's axis, so the angle at ring fraction t is acos(2t - 1).
fn polar_uvs(uvs: &mut [Vec2]) {
    for uv in uvs {
        *uv = Vec2::new(libm::acosf((2.0 * uv.y - 1.0).clamp(-1.0, 1.0)) / std::f32::consts::PI, uv.x);
    }
}

fn find_mut<'a>(node: &'a mut PartNode, name: &str) -> Option<&'a mut PartNode> {
    if node.name == name {
        return Some(node);
    }
    node.children.iter_mut().find_map(|c| find_mut(c, name))
}

fn distance_to_segment(p: Vec3, a: Vec3, b: Vec3) -> f32 {
    let ab = b - a;
    let t = if ab.length_squared() > 0.0 { ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0) } else { 0.0 };
    p.distance(a + ab * t)
}

impl Creature {
    /// The bind pose's box (cage and feathers), creature space.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        let points = self.cage.positions.iter().chain(self.feathers.iter().flat_map(|f| &f.mesh.positions));
        points.fold((Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)), |(lo, hi), &p| (lo.min(p), hi.max(p)))
    }

    /// The mean length of the cage's edges, m: what a refinement level halves.
    pub fn mean_edge(&self) -> f32 {
        let (mut total, mut count, mut start) = (0.0, 0usize, 0);
        for &n in &self.cage.face_vertex_counts {
            let face = &self.cage.face_vertex_indices[start..start + n as usize];
            for (i, &a) in face.iter().enumerate() {
                let b = face[(i + 1) % face.len()];
                total += self.cage.positions[a as usize].distance(self.cage.positions[b as usize]);
                count += 1;
            }
            start += n as usize;
        }
        total / count.max(1) as f32
    }

    /// The cage posed by joint transforms (linear blend skinning).
    pub fn posed(&self, world: &[DMat4]) -> Vec<Vec3> {
        let bind: Vec<DMat4> = self.skeleton.joints.iter().map(|j| j.bind_world).collect();
        let moves = skinning_transforms(world, &bind);
        skin_points(&self.cage.positions, DMat4::IDENTITY, &self.skin, &moves)
            .into_iter()
            .map(|p| p.as_vec3())
            .collect()
    }

    /// Every joint's position in the bind pose.
    pub fn joint_positions(&self) -> Vec<DVec3> {
        self.skeleton.joints.iter().map(|j| j.bind_world.w_axis.truncate()).collect()
    }
}
