//! Genomes: a tree of parts, each attached at (u, v, r) on its parent's surface; part-wise
//! interpolation between two genomes of one template.

use std::collections::BTreeMap;
use std::ops::RangeInclusive;

use serde::{Deserialize, Serialize};
use strata_core::preset::{Params, Visitor};

use crate::Template;
use crate::parts::PartKind;

/// Where and how a part sits on its parent.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Attachment {
    /// Along the parent's centre line, 0 (its start) to 1 (its end).
    pub u: f64,
    /// Around the centre line: 0 the parent's up, 0.25 its left, 0.5 below, 0.75 its right.
    pub v: f64,
    /// From the centre line (0) to the surface (1).
    pub r: f64,
    /// Rotation relative to the parent's frame at u: roll about its tangent, pitch about its
    /// left, yaw about its up (degrees, applied roll first, then pitch, then yaw).
    pub rotation: [f64; 3],
}

/// One part of a genome.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PartNode {
    /// Unique in the creature: "body", "leg_front_left", ... (part and joint names).
    pub name: String,
    pub kind: PartKind,
    /// The kind's named parameters ([`PartKind::specs`]); a missing one takes its default.
    pub params: BTreeMap<String, f64>,
    /// A uniform size factor: 1, or below 1 while the part vanishes in an interpolation.
    pub scale: f64,
    pub attach: Attachment,
    pub children: Vec<PartNode>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Genome {
    pub template: Template,
    pub root: PartNode,
}

impl PartNode {
    pub fn new(name: &str, kind: PartKind, params: &[(&str, f64)], attach: Attachment) -> PartNode {
        let mut map: BTreeMap<String, f64> = kind.specs().iter().map(|s| (s.name.to_string(), s.default)).collect();
        for &(k, v) in params {
            assert!(kind.spec(k).is_some(), "{kind:?} has no parameter {k}");
            map.insert(k.to_string(), v);
        }
        PartNode { name: name.to_string(), kind, params: map, scale: 1.0, attach, children: Vec::new() }
    }

    pub fn with(mut self, children: Vec<PartNode>) -> PartNode {
        self.children.extend(children);
        self
    }

    /// Every node, depth first, parents before children.
    pub fn walk(&self) -> Vec<&PartNode> {
        let mut out = vec![self];
        for c in &self.children {
            out.extend(c.walk());
        }
        out
    }
}

impl Params for PartNode {
    fn visit(&self, v: &mut dyn Visitor) {
        for spec in self.kind.specs() {
            let value = self.params.get(spec.name).copied().unwrap_or(spec.default);
            v.number(spec.name, value, spec.min..=spec.max, "", spec.doc);
        }
        for (name, _) in self.params.iter().filter(|(k, _)| self.kind.spec(k).is_none()) {
            v.rule(name, false, "a parameter this part kind has");
        }
        let unit: RangeInclusive<f64> = 0.0..=1.0;
        v.number("attach.u", self.attach.u, unit.clone(), "", "along the parent's centre line");
        v.number("attach.v", self.attach.v, unit.clone(), "", "around the parent (0 up, 0.25 left, 0.5 below)");
        v.number("attach.r", self.attach.r, unit, "", "from the parent's centre line (0) to its surface (1)");
        v.number("scale", self.scale, 0.0..=1.0, "", "size factor (below 1 only while a part vanishes)");
        for c in &self.children {
            v.section(&c.name, c);
        }
    }
}

impl Params for Genome {
    fn visit(&self, v: &mut dyn Visitor) {
        v.section(&self.root.name, &self.root);
    }
}

/// Exact at both ends (t = 0 gives `a`, t = 1 gives `b`, bit for bit).
fn lerp(a: f64, b: f64, t: f64) -> f64 {
    a * (1.0 - t) + b * t
}

impl Genome {
    /// Part-wise linear interpolation (t = 0: self, t = 1: other). Parts are matched by name;
    /// a part only one genome has shrinks to nothing toward the other and is left out at the
    /// end where it is absent. The other genome may be of a template this one crosses with
    /// ([`Template::crosses_with`]): the result is a hybrid of this genome's template. Other
    /// templates, or parts of one name but different kinds, are an error.
    pub fn interpolate(&self, other: &Genome, t: f64) -> Result<Genome, String> {
        if self.template != other.template && !self.template.crosses_with().contains(&other.template) {
            let with: Vec<&str> = self.template.crosses_with().iter().map(|t| t.name()).collect();
            let with = if with.is_empty() { "none".to_owned() } else { with.join(", ") };
            return Err(format!(
                "cannot interpolate a {} genome with a {} genome (a {} crosses with: {with})",
                self.template, other.template, self.template
            ));
        }
        if !(0.0..=1.0).contains(&t) {
            return Err(format!("interpolation parameter {t} is outside 0..=1"));
        }
        Ok(Genome { template: self.template, root: mix(&self.root, &other.root, t)? })
    }
}

fn mix(a: &PartNode, b: &PartNode, t: f64) -> Result<PartNode, String> {
    if a.kind != b.kind {
        return Err(format!("part {} is a {:?} in one genome and a {:?} in the other", a.name, a.kind, b.kind));
    }
    let mut params = a.params.clone();
    for (k, vb) in &b.params {
        let va = a.params.get(k).copied().unwrap_or(*vb);
        params.insert(k.clone(), lerp(va, *vb, t));
    }
    let rot = std::array::from_fn(|i| lerp(a.attach.rotation[i], b.attach.rotation[i], t));
    let attach = Attachment {
        u: lerp(a.attach.u, b.attach.u, t),
        v: lerp(a.attach.v, b.attach.v, t),
        r: lerp(a.attach.r, b.attach.r, t),
        rotation: rot,
    };
    let mut children = Vec::new();
    for ca in &a.children {
        match b.children.iter().find(|cb| cb.name == ca.name) {
            Some(cb) => children.push(mix(ca, cb, t)?),
            None if t < 1.0 => children.push(shrunk(ca, 1.0 - t)),
            None => {}
        }
    }
    for cb in b.children.iter().filter(|cb| !a.children.iter().any(|ca| ca.name == cb.name)) {
        if t > 0.0 {
            children.push(shrunk(cb, t));
        }
    }
    Ok(PartNode { name: a.name.clone(), kind: a.kind, params, scale: lerp(a.scale, b.scale, t), attach, children })
}

fn shrunk(node: &PartNode, factor: f64) -> PartNode {
    let mut n = node.clone();
    n.scale *= factor;
    n
}
