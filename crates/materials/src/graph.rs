//! A renderer-neutral shading graph. A family builds one; the same graph is evaluated here
//! (bakes for UsdPreviewSurface, displacement of the terrain) and translated node for node
//! into Cycles nodes by the render side (`render/strata_materials.py`), which reads it as
//! JSON from the material prim. Inputs may name a family parameter instead of a constant, so
//! an override of `strata:material:params:<name>` in any layer reaches the Cycles shader.

use glam::{Vec2, Vec3};
use serde::Serialize;

use crate::noise::{Feature, fbm, fbm3, voronoi};

/// What a node computes and what an input carries: a float, or three floats (a colour or a
/// vector; the render side converts between them as Cycles does).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Ty {
    #[serde(rename = "f")]
    Float,
    #[serde(rename = "c")]
    Color,
    #[serde(rename = "v")]
    Vector,
}

/// A node input: a constant, a parameter of the family, or another node's output
/// (`out` 0 is a node's main output; Voronoi's 1 is its cell value).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum In {
    Num(f32),
    Rgb([f32; 3]),
    Param { param: &'static str },
    Node { node: usize, out: u8 },
}

/// A parameter of the family, by name ([`Builder::finish`] checks that the family has it).
pub fn par(name: &'static str) -> In {
    In::Param { param: name }
}

impl From<f32> for In {
    fn from(v: f32) -> In {
        In::Num(v)
    }
}

impl From<Vec3> for In {
    fn from(v: Vec3) -> In {
        In::Rgb(v.to_array())
    }
}

/// Scalar operations (Cycles' Math node).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MathOp {
    Add,
    Subtract,
    Multiply,
    Divide,
    Power,
    Minimum,
    Maximum,
    Absolute,
    Sine,
    /// a - floor(a): a saw-tooth rising 0..1 over each unit of `a`.
    Fract,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "op", rename_all = "snake_case")]
pub enum Op {
    /// The shading point in the object's space, metres (the world for the terrain).
    Position,
    /// The mesh's `st` texture coordinates (metres on bark; see each generator).
    Uv,
    /// The geometric normal's z in the object's space: 1 on flat ground, 0 on a wall.
    Up,
    /// How far the surface turns from the viewer, 1 - |cos| of the view angle: 0 seen
    /// head-on, 1 edge-on (Cycles' Layer Weight facing). Bakes and ground truth have no
    /// viewer and see every point head-on: 0.
    Facing,
    /// A float primvar of the mesh, `default` where it has none (and in bakes).
    Attribute {
        name: String,
        default: f32,
    },
    /// The mesh's displayColor where it has one, else `fallback`.
    VertexColor {
        fallback: In,
    },
    /// `v` scaled per axis.
    Stretch {
        v: In,
        by: [f32; 3],
    },
    /// `v` displaced by `amount` x a vector noise of frequency `scale` in -1..1.
    Warp {
        v: In,
        scale: In,
        amount: In,
    },
    /// Fractal noise of `v x scale` in 0..1.
    Noise {
        v: In,
        scale: In,
        detail: f32,
        roughness: f32,
    },
    /// Voronoi of `v x scale`: out 0 the feature distance (cell units), out 1 a cell value.
    Voronoi {
        v: In,
        scale: In,
        randomness: f32,
        feature: Feature,
    },
    /// One component of a vector.
    Component {
        v: In,
        axis: u8,
    },
    Math {
        f: MathOp,
        a: In,
        b: In,
    },
    /// (x - lo) / (hi - lo) clamped to 0..1, smoothstepped when `smooth`.
    Ramp {
        x: In,
        lo: In,
        hi: In,
        smooth: bool,
    },
    /// a + (b - a) t, for floats or colours; t clamped to 0..1.
    Mix {
        t: In,
        a: In,
        b: In,
    },
    /// A colour times a float.
    Tint {
        c: In,
        k: In,
    },
    /// The family's own displacement `of` (metres), for colours that must follow the relief:
    /// where the terrain was displaced, the render side reads it from the mesh's relief
    /// primvar (the very values the vertices moved by), since its noise is Blender's and would
    /// put cracks and ripples elsewhere.
    Relief {
        of: In,
    },
    /// The colour's hue turned by up to +-hue and its value scaled by up to +-value per object
    /// and per instance (Cycles' Object Info random). Identity where there are no instances
    /// (bakes).
    PerInstance {
        c: In,
        hue: f32,
        value: f32,
    },
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Node {
    #[serde(flatten)]
    pub op: Op,
    pub ty: Ty,
}

/// What a graph gives the surface shader.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Outputs {
    /// Linear albedo.
    pub color: In,
    pub roughness: In,
    /// Bump height (unitless); the shading normal follows `height x bump_distance` metres.
    pub height: Option<In>,
    pub bump_distance: f32,
    /// Geometry displacement along the normal, metres. Only the terrain stage applies it,
    /// to the mesh it writes, so render and ground truth see one surface; the render side
    /// ignores it.
    pub displacement: Option<In>,
    pub metallic: f32,
    /// Share of light let through a thin surface (a Translucent BSDF mixed in).
    pub translucency: In,
    /// Emitted radiance colour x strength (lava); none for most.
    pub emission: Option<In>,
    pub emission_strength: f32,
    /// Index of refraction for the specular layer (water 1.33, ice 1.31).
    pub ior: f32,
    /// Share of light passing straight through, the surface seen through (a jellyfish's
    /// bell); none for an opaque surface, and then absent from the JSON, which so stays what
    /// it was before surfaces could be transparent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub transmission: Option<In>,
}

/// A family's graph: nodes in dependency order, then the outputs.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Graph {
    pub nodes: Vec<Node>,
    pub outputs: Outputs,
}

/// Builds a graph; every method appends a node and returns its output.
pub struct Builder<'a> {
    // Shared, so that calls nest: `b.add(b.mul(x, 2.0), 1.0)`.
    nodes: std::cell::RefCell<Vec<Node>>,
    params: &'a dyn Fn(&str) -> Option<Ty>,
}

impl<'a> Builder<'a> {
    pub fn new(params: &'a dyn Fn(&str) -> Option<Ty>) -> Builder<'a> {
        Builder { nodes: Default::default(), params }
    }

    fn push(&self, op: Op, ty: Ty) -> In {
        let mut nodes = self.nodes.borrow_mut();
        nodes.push(Node { op, ty });
        In::Node { node: nodes.len() - 1, out: 0 }
    }

    /// The type an input carries.
    pub fn ty(&self, i: In) -> Ty {
        match i {
            In::Num(_) => Ty::Float,
            In::Rgb(_) => Ty::Color,
            In::Param { param } => (self.params)(param).unwrap_or_else(|| panic!("no parameter {param}")),
            In::Node { node, out } => {
                if out == 1 {
                    Ty::Float
                } else {
                    self.nodes.borrow()[node].ty
                }
            }
        }
    }

    pub fn position(&self) -> In {
        self.push(Op::Position, Ty::Vector)
    }
    pub fn uv(&self) -> In {
        self.push(Op::Uv, Ty::Vector)
    }
    pub fn up(&self) -> In {
        self.push(Op::Up, Ty::Float)
    }
    pub fn facing(&self) -> In {
        self.push(Op::Facing, Ty::Float)
    }
    pub fn attribute(&self, name: &str, default: f32) -> In {
        self.push(Op::Attribute { name: name.to_owned(), default }, Ty::Float)
    }
    pub fn vertex_color(&self, fallback: In) -> In {
        self.push(Op::VertexColor { fallback }, Ty::Color)
    }
    pub fn stretch(&self, v: In, by: [f32; 3]) -> In {
        self.push(Op::Stretch { v, by }, Ty::Vector)
    }
    pub fn warp(&self, v: In, scale: impl Into<In>, amount: impl Into<In>) -> In {
        self.push(Op::Warp { v, scale: scale.into(), amount: amount.into() }, Ty::Vector)
    }
    pub fn noise(&self, v: In, scale: impl Into<In>, detail: f32, roughness: f32) -> In {
        self.push(Op::Noise { v, scale: scale.into(), detail, roughness }, Ty::Float)
    }
    /// (feature distance, cell value).
    pub fn voronoi(&self, v: In, scale: impl Into<In>, randomness: f32, feature: Feature) -> (In, In) {
        let d = self.push(Op::Voronoi { v, scale: scale.into(), randomness, feature }, Ty::Float);
        let In::Node { node, .. } = d else { unreachable!() };
        (d, In::Node { node, out: 1 })
    }
    pub fn component(&self, v: In, axis: u8) -> In {
        self.push(Op::Component { v, axis }, Ty::Float)
    }
    pub fn math(&self, f: MathOp, a: impl Into<In>, b: impl Into<In>) -> In {
        self.push(Op::Math { f, a: a.into(), b: b.into() }, Ty::Float)
    }
    pub fn add(&self, a: impl Into<In>, b: impl Into<In>) -> In {
        self.math(MathOp::Add, a, b)
    }
    pub fn sub(&self, a: impl Into<In>, b: impl Into<In>) -> In {
        self.math(MathOp::Subtract, a, b)
    }
    pub fn mul(&self, a: impl Into<In>, b: impl Into<In>) -> In {
        self.math(MathOp::Multiply, a, b)
    }
    pub fn max(&self, a: impl Into<In>, b: impl Into<In>) -> In {
        self.math(MathOp::Maximum, a, b)
    }
    pub fn min(&self, a: impl Into<In>, b: impl Into<In>) -> In {
        self.math(MathOp::Minimum, a, b)
    }
    pub fn pow(&self, a: impl Into<In>, b: impl Into<In>) -> In {
        self.math(MathOp::Power, a, b)
    }
    pub fn sin(&self, a: impl Into<In>) -> In {
        self.math(MathOp::Sine, a, 0.0)
    }
    pub fn fract(&self, a: impl Into<In>) -> In {
        self.math(MathOp::Fract, a, 0.0)
    }
    pub fn abs(&self, a: impl Into<In>) -> In {
        self.math(MathOp::Absolute, a, 0.0)
    }
    pub fn ramp(&self, x: In, lo: impl Into<In>, hi: impl Into<In>) -> In {
        self.push(Op::Ramp { x, lo: lo.into(), hi: hi.into(), smooth: false }, Ty::Float)
    }
    pub fn smooth(&self, x: In, lo: impl Into<In>, hi: impl Into<In>) -> In {
        self.push(Op::Ramp { x, lo: lo.into(), hi: hi.into(), smooth: true }, Ty::Float)
    }
    pub fn mix(&self, t: impl Into<In>, a: impl Into<In>, b: impl Into<In>) -> In {
        let (a, b) = (a.into(), b.into());
        let ty = if self.ty(a) == Ty::Float && self.ty(b) == Ty::Float { Ty::Float } else { Ty::Color };
        self.push(Op::Mix { t: t.into(), a, b }, ty)
    }
    pub fn tint(&self, c: impl Into<In>, k: impl Into<In>) -> In {
        self.push(Op::Tint { c: c.into(), k: k.into() }, Ty::Color)
    }
    pub fn relief(&self, of: In) -> In {
        self.push(Op::Relief { of }, Ty::Float)
    }
    pub fn per_instance(&self, c: In, hue: f32, value: f32) -> In {
        self.push(Op::PerInstance { c, hue, value }, Ty::Color)
    }

    /// The graph; panics if it names a parameter the family does not declare (a bug in the
    /// family's code, caught by the catalogue's tests).
    pub fn finish(self, outputs: Outputs) -> Graph {
        let graph = Graph { nodes: self.nodes.into_inner(), outputs };
        let json = serde_json::to_value(&graph).expect("a graph always serialises");
        let mut names = Vec::new();
        collect_params(&json, &mut names);
        for name in names {
            assert!((self.params)(&name).is_some(), "the graph names a parameter `{name}` its family does not declare");
        }
        graph
    }
}

impl Outputs {
    /// An opaque, non-emitting surface of this colour and roughness, no bump.
    pub fn surface(color: In, roughness: impl Into<In>) -> Outputs {
        Outputs {
            color,
            roughness: roughness.into(),
            height: None,
            bump_distance: 0.0,
            displacement: None,
            metallic: 0.0,
            translucency: In::Num(0.0),
            emission: None,
            emission_strength: 0.0,
            ior: 1.5,
            transmission: None,
        }
    }

    pub fn bump(self, height: In, distance: f32) -> Outputs {
        Outputs { height: Some(height), bump_distance: distance, ..self }
    }

    pub fn displace(self, metres: In) -> Outputs {
        Outputs { displacement: Some(metres), ..self }
    }
}

/// A value during evaluation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Val {
    F(f32),
    V(Vec3),
}

impl Val {
    pub fn f(self) -> f32 {
        match self {
            Val::F(v) => v,
            // Cycles turns a colour into a float by its luminance-like average.
            Val::V(v) => v.dot(Vec3::new(0.2126, 0.7152, 0.0722)),
        }
    }
    pub fn v(self) -> Vec3 {
        match self {
            Val::F(v) => Vec3::splat(v),
            Val::V(v) => v,
        }
    }
}

/// Where a graph is evaluated.
#[derive(Clone, Copy, Debug)]
pub struct Point {
    pub position: Vec3,
    pub uv: Vec2,
    /// Geometric normal's z.
    pub up: f32,
}

/// Everything a graph gives at one point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    pub color: Vec3,
    pub roughness: f32,
    pub height: f32,
    pub displacement: f32,
    /// Share of light let through (thin parts).
    pub translucency: f32,
    /// Emitted radiance (lava, crystals); zero for most.
    pub emission: Vec3,
    /// Share of light passing straight through; zero for opaque surfaces.
    pub transmission: f32,
}

impl Graph {
    /// Evaluates a [`Graph::resolved`] graph (its parameters replaced by values).
    /// `scratch` is reused between calls to spare allocations.
    pub fn eval(&self, at: &Point, scratch: &mut Vec<[Val; 2]>) -> Sample {
        scratch.clear();
        let get = |i: In, s: &Vec<[Val; 2]>| match i {
            In::Num(v) => Val::F(v),
            In::Rgb(c) => Val::V(Vec3::from_array(c)),
            In::Param { param } => unreachable!("`{param}` in a graph not resolved before evaluation"),
            In::Node { node, out } => s[node][out as usize],
        };
        for n in &self.nodes {
            let g = |i: In| get(i, scratch);
            let one = |v: Val| [v, Val::F(0.0)];
            let out = match &n.op {
                Op::Position => one(Val::V(at.position)),
                Op::Uv => one(Val::V(at.uv.extend(0.0))),
                Op::Up => one(Val::F(at.up)),
                Op::Facing => one(Val::F(0.0)),
                Op::Attribute { default, .. } => one(Val::F(*default)),
                Op::VertexColor { fallback } => one(Val::V(g(*fallback).v())),
                Op::Stretch { v, by } => one(Val::V(g(*v).v() * Vec3::from_array(*by))),
                Op::Warp { v, scale, amount } => {
                    let p = g(*v).v();
                    let n = fbm3(p * g(*scale).f(), 2.0, 0.5) * 2.0 - 1.0;
                    one(Val::V(p + n * g(*amount).f()))
                }
                Op::Noise { v, scale, detail, roughness } => {
                    one(Val::F(fbm(g(*v).v() * g(*scale).f(), *detail, *roughness)))
                }
                Op::Voronoi { v, scale, randomness, feature } => {
                    let (d, value) = voronoi(g(*v).v() * g(*scale).f(), *randomness, *feature);
                    [Val::F(d), Val::F(value)]
                }
                Op::Component { v, axis } => one(Val::F(g(*v).v()[*axis as usize])),
                Op::Math { f, a, b } => one(Val::F(math(*f, g(*a).f(), g(*b).f()))),
                Op::Ramp { x, lo, hi, smooth } => {
                    let (lo, hi) = (g(*lo).f(), g(*hi).f());
                    let t = ((g(*x).f() - lo) / (hi - lo)).clamp(0.0, 1.0);
                    one(Val::F(if *smooth { t * t * (3.0 - 2.0 * t) } else { t }))
                }
                Op::Mix { t, a, b } => {
                    let t = g(*t).f().clamp(0.0, 1.0);
                    one(match n.ty {
                        Ty::Float => Val::F(g(*a).f() + (g(*b).f() - g(*a).f()) * t),
                        _ => Val::V(g(*a).v().lerp(g(*b).v(), t)),
                    })
                }
                Op::Tint { c, k } => one(Val::V(g(*c).v() * g(*k).f())),
                Op::PerInstance { c, .. } => one(Val::V(g(*c).v())),
                Op::Relief { of } => one(Val::F(g(*of).f())),
            };
            scratch.push(out);
        }
        let o = &self.outputs;
        let g = |i: In| get(i, scratch);
        Sample {
            color: g(o.color).v(),
            roughness: g(o.roughness).f(),
            height: o.height.map_or(0.0, |h| g(h).f()),
            displacement: o.displacement.map_or(0.0, |d| g(d).f()),
            translucency: g(o.translucency).f(),
            emission: o.emission.map_or(Vec3::ZERO, |e| g(e).v() * o.emission_strength),
            transmission: o.transmission.map_or(0.0, |t| g(t).f().clamp(0.0, 1.0)),
        }
    }

    /// The graph with every parameter input replaced by its value: evaluation then looks
    /// nothing up.
    pub fn resolved(&self, param: &dyn Fn(&str) -> Val) -> Graph {
        let fix = |i: In| match i {
            In::Param { param: name } => match param(name) {
                Val::F(v) => In::Num(v),
                Val::V(c) => In::Rgb(c.to_array()),
            },
            other => other,
        };
        let mut g = self.clone();
        for n in &mut g.nodes {
            match &mut n.op {
                Op::Position | Op::Uv | Op::Up | Op::Facing | Op::Attribute { .. } => {}
                Op::VertexColor { fallback } => *fallback = fix(*fallback),
                Op::Stretch { v, .. } | Op::Component { v, .. } => *v = fix(*v),
                Op::Warp { v, scale, amount } => (*v, *scale, *amount) = (fix(*v), fix(*scale), fix(*amount)),
                Op::Noise { v, scale, .. } | Op::Voronoi { v, scale, .. } => (*v, *scale) = (fix(*v), fix(*scale)),
                Op::Math { a, b, .. } => (*a, *b) = (fix(*a), fix(*b)),
                Op::Ramp { x, lo, hi, .. } => (*x, *lo, *hi) = (fix(*x), fix(*lo), fix(*hi)),
                Op::Mix { t, a, b } => (*t, *a, *b) = (fix(*t), fix(*a), fix(*b)),
                Op::Tint { c, k } => (*c, *k) = (fix(*c), fix(*k)),
                Op::PerInstance { c, .. } => *c = fix(*c),
                Op::Relief { of } => *of = fix(*of),
            }
        }
        let o = &mut g.outputs;
        (o.color, o.roughness, o.translucency) = (fix(o.color), fix(o.roughness), fix(o.translucency));
        o.height = o.height.map(fix);
        o.displacement = o.displacement.map(fix);
        o.emission = o.emission.map(fix);
        o.transmission = o.transmission.map(fix);
        g
    }

    /// The graph as the JSON the render side reads.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("a graph always serialises")
    }
}

fn collect_params(v: &serde_json::Value, out: &mut Vec<String>) {
    match v {
        serde_json::Value::Object(m) => {
            if let Some(serde_json::Value::String(name)) = m.get("param") {
                out.push(name.clone());
            }
            m.values().for_each(|x| collect_params(x, out));
        }
        serde_json::Value::Array(a) => a.iter().for_each(|x| collect_params(x, out)),
        _ => {}
    }
}

fn math(f: MathOp, a: f32, b: f32) -> f32 {
    match f {
        MathOp::Add => a + b,
        MathOp::Subtract => a - b,
        MathOp::Multiply => a * b,
        // Cycles' safe division: 0 where b is 0.
        MathOp::Divide => {
            if b == 0.0 {
                0.0
            } else {
                a / b
            }
        }
        // Cycles' power is 0 for a negative base with a fractional exponent.
        MathOp::Power => {
            if a < 0.0 && b.fract() != 0.0 {
                0.0
            } else {
                libm::powf(a, b)
            }
        }
        MathOp::Minimum => a.min(b),
        MathOp::Maximum => a.max(b),
        MathOp::Absolute => a.abs(),
        MathOp::Sine => libm::sinf(a),
        MathOp::Fract => a - libm::floorf(a),
    }
}
