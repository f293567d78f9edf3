//! Procedural material families as plain Rust data. A [`Family`] is a named set of typed,
//! range-checked parameters and a renderer-neutral shading [`graph::Graph`] over them; a
//! [`Material`] is a family with its values resolved (defaults, then a preset's or a plant
//! part's overrides, then a seeded variation). The same graph feeds three consumers:
//! the render side's Cycles nodes, the UsdPreviewSurface texture bakes ([`bake`]) and the
//! terrain mesh's displacement. Nothing here knows about USD.

pub mod bake;
mod families;
pub mod graph;
pub mod noise;

use std::collections::BTreeMap;
use std::sync::OnceLock;

use glam::{Vec2, Vec3};
use rand::RngExt;
use strata_core::Seed;

use graph::{Builder, Graph, Outputs, Point, Sample, Ty, Val};

/// The supplement's groups of material generators (Table 3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Group {
    Terrain,
    Rock,
    Plant,
    Creature,
    /// Under-water life: corals, shells, urchins, kelp, jellyfish.
    Marine,
}

impl Group {
    pub fn name(self) -> &'static str {
        match self {
            Group::Terrain => "terrain",
            Group::Rock => "rock",
            Group::Plant => "plant",
            Group::Creature => "creature",
            Group::Marine => "marine",
        }
    }
}

/// Which plane of the graph's space one baked tile samples: the ground's (x, y) for most,
/// (x, z) for patterns that change with height (sandstone's bands).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Plane {
    Xy,
    Xz,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ParamValue {
    Number(f32),
    Color(Vec3),
}

impl ParamValue {
    fn val(self) -> Val {
        match self {
            ParamValue::Number(v) => Val::F(v),
            ParamValue::Color(c) => Val::V(c),
        }
    }
}

/// One parameter of a family: its default, range (per channel for colours), how much it
/// varies per seed (a fraction of the value, +-) and what it means.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamSpec {
    pub name: &'static str,
    pub default: ParamValue,
    pub range: (f32, f32),
    pub jitter: f32,
    pub doc: &'static str,
}

/// Albedos stay below fresh snow's 0.9 (and above coal's 0.02).
pub const ALBEDO_RANGE: (f32, f32) = (0.02, 0.9);

pub fn number(name: &'static str, default: f32, range: (f32, f32), jitter: f32, doc: &'static str) -> ParamSpec {
    ParamSpec { name, default: ParamValue::Number(default), range, jitter, doc }
}

pub fn color(name: &'static str, rgb: [f32; 3], jitter: f32, doc: &'static str) -> ParamSpec {
    ParamSpec { name, default: ParamValue::Color(Vec3::from_array(rgb)), range: ALBEDO_RANGE, jitter, doc }
}

/// A material generator: parameters and the graph over them.
#[derive(Debug)]
pub struct Family {
    pub name: &'static str,
    pub group: Group,
    pub doc: &'static str,
    /// World size of one baked tile, m (the UsdPreviewSurface textures repeat at it).
    pub tile: f32,
    pub plane: Plane,
    pub params: Vec<ParamSpec>,
    pub graph: Graph,
}

impl Family {
    /// Builds a family; `graph` gets a builder that knows the parameters' types.
    pub fn new(
        name: &'static str,
        group: Group,
        doc: &'static str,
        tile: f32,
        params: Vec<ParamSpec>,
        graph: impl FnOnce(&mut Builder) -> Outputs,
    ) -> Family {
        let types = |n: &str| {
            params.iter().find(|p| p.name == n).map(|p| match p.default {
                ParamValue::Number(_) => Ty::Float,
                ParamValue::Color(_) => Ty::Color,
            })
        };
        let mut b = Builder::new(&types);
        let outputs = graph(&mut b);
        let graph = b.finish(outputs);
        Family { name, group, doc, tile, plane: Plane::Xy, params, graph }
    }

    pub fn baked_on(self, plane: Plane) -> Family {
        Family { plane, ..self }
    }

    /// Whether the family moves geometry (the terrain stage applies it) or only bumps the
    /// shading normal: `strata materials` says which.
    pub fn displaces(&self) -> bool {
        self.graph.outputs.displacement.is_some()
    }

    pub fn param(&self, name: &str) -> Option<&ParamSpec> {
        self.params.iter().find(|p| p.name == name)
    }
}

/// Every family, in catalogue order (group, then as declared).
pub fn catalogue() -> &'static [Family] {
    static ALL: OnceLock<Vec<Family>> = OnceLock::new();
    ALL.get_or_init(families::all)
}

/// A family by name, or an error naming the known ones.
pub fn find(name: &str) -> Result<&'static Family, String> {
    catalogue().iter().find(|f| f.name == name).ok_or_else(|| {
        let known: Vec<&str> = catalogue().iter().map(|f| f.name).collect();
        format!("unknown material family `{name}` (known: {})", known.join(", "))
    })
}

/// A family with every parameter's value decided.
#[derive(Clone, Debug)]
pub struct Material {
    pub family: &'static Family,
    pub values: BTreeMap<&'static str, ParamValue>,
    /// The seed the variation was drawn from; the render side offsets its noise by it.
    pub seed: Seed,
    /// The family's graph with these values in place of its parameters.
    resolved: Graph,
}

impl Material {
    /// Defaults varied by `seed` (each parameter by up to its jitter), then `overrides`
    /// (a preset table: numbers, or `[r, g, b]` for colours), which are taken as given.
    pub fn new(family: &'static Family, overrides: &toml::Table, seed: Seed) -> Result<Material, String> {
        let mut given = Vec::new();
        for (name, value) in overrides {
            let spec = family.param(name).ok_or_else(|| {
                let known: Vec<&str> = family.params.iter().map(|p| p.name).collect();
                format!("unknown parameter `{name}` of material family `{}` (known: {})", family.name, known.join(", "))
            })?;
            let number = |v: &toml::Value| v.as_float().or_else(|| v.as_integer().map(|i| i as f64));
            let v = match (spec.default, value) {
                (ParamValue::Number(_), v) => number(v).map(|x| ParamValue::Number(x as f32)),
                (ParamValue::Color(_), toml::Value::Array(a)) if a.len() == 3 => {
                    let c: Option<Vec<f64>> = a.iter().map(number).collect();
                    c.map(|c| ParamValue::Color(Vec3::new(c[0] as f32, c[1] as f32, c[2] as f32)))
                }
                _ => None,
            };
            let v = v.ok_or_else(|| {
                let want = if matches!(spec.default, ParamValue::Color(_)) { "[r, g, b]" } else { "a number" };
                format!("`{name}` of material family `{}` must be {want}, got {value}", family.name)
            })?;
            given.push((spec.name, v));
        }
        Material::with_values(family, &given, seed)
    }

    /// Defaults varied by `seed`, then `given` values (a plant part's colour) as they are;
    /// every value is checked against its range.
    pub fn with_values(family: &'static Family, given: &[(&str, ParamValue)], seed: Seed) -> Result<Material, String> {
        let mut values = BTreeMap::new();
        for spec in &family.params {
            let mut rng = seed.child(spec.name).rng();
            let mut vary = |amount: f32| 1.0 + amount * (2.0 * rng.random::<f32>() - 1.0);
            let (lo, hi) = spec.range;
            let varied = match spec.default {
                ParamValue::Number(v) => ParamValue::Number((v * vary(spec.jitter)).clamp(lo, hi)),
                ParamValue::Color(c) => {
                    let value = vary(spec.jitter);
                    let tone = Vec3::new(vary(0.3 * spec.jitter), vary(0.3 * spec.jitter), vary(0.3 * spec.jitter));
                    ParamValue::Color((c * value * tone).clamp(Vec3::splat(lo), Vec3::splat(hi)))
                }
            };
            values.insert(spec.name, varied);
        }
        for &(name, v) in given {
            let spec = family
                .param(name)
                .ok_or_else(|| format!("material family `{}` has no parameter `{name}`", family.name))?;
            let (lo, hi) = spec.range;
            let inside = match v {
                ParamValue::Number(x) => (lo..=hi).contains(&x),
                ParamValue::Color(c) => c.min_element() >= lo && c.max_element() <= hi,
            };
            if !inside {
                return Err(format!(
                    "`{name}` = {} of material family `{}` is outside {lo}..={hi}",
                    show(v),
                    family.name
                ));
            }
            values.insert(spec.name, v);
        }
        let lookup = |n: &str| values.get(n).map_or(Val::F(0.0), |v: &ParamValue| v.val());
        let resolved = family.graph.resolved(&lookup);
        Ok(Material { family, values, seed, resolved })
    }

    /// The graph at one point, in the graph's own space.
    pub fn sample(&self, at: &Point) -> Sample {
        thread_local! {
            static SCRATCH: std::cell::RefCell<Vec<[Val; 2]>> = const { std::cell::RefCell::new(Vec::new()) };
        }
        SCRATCH.with(|s| self.resolved.eval(at, &mut s.borrow_mut()))
    }

    /// Geometry displacement at a world point with this geometric normal z, metres; 0 for a
    /// bump-only family.
    pub fn displacement(&self, position: Vec3, up: f32) -> f32 {
        if !self.family.displaces() {
            return 0.0;
        }
        self.sample(&Point { position, uv: position.truncate(), up }).displacement
    }

    /// The mean albedo over one tile (for displayColor, a viewer's last resort).
    pub fn mean_color(&self) -> Vec3 {
        self.mean_of(|s| s.color)
    }

    /// The emitted radiance averaged over one tile (zero for families that do not glow): what
    /// a renderer without the graph can show as a constant emissive colour.
    pub fn mean_emission(&self) -> Vec3 {
        self.mean_of(|s| s.emission)
    }

    /// The share of light passing straight through, averaged over one tile (zero for opaque
    /// families): a renderer without the graph shows one minus it as a constant opacity.
    pub fn mean_transmission(&self) -> f32 {
        self.mean_of(|s| Vec3::splat(s.transmission)).x
    }

    fn mean_of(&self, f: impl Fn(&Sample) -> Vec3) -> Vec3 {
        let n = 24;
        let tile = self.family.tile;
        let sum: Vec3 = (0..n * n)
            .map(|k| {
                let uv = Vec2::new((k % n) as f32 + 0.5, (k / n) as f32 + 0.5) / n as f32;
                f(&self.sample(&bake::point_on(self.family.plane, uv * tile)))
            })
            .sum();
        sum / (n * n) as f32
    }

    /// Names the material's content: the family, its graph and every value. Equal digests,
    /// equal bakes.
    pub fn digest(&self) -> String {
        let mut h = blake3::Hasher::new();
        h.update(self.family.name.as_bytes());
        h.update(self.family.graph.to_json().as_bytes());
        for (name, v) in &self.values {
            h.update(name.as_bytes());
            h.update(show(*v).as_bytes());
        }
        h.finalize().to_hex()[..16].to_owned()
    }
}

/// Checks a material as a stage holds it (family name, parameter values as one float or three)
/// against the catalogue. The error names the attribute: `strata:material:family: ...` or
/// `strata:material:params:<name>: ...`.
pub fn check_authored(family: &str, params: &[(String, Vec<f64>)]) -> Result<(), String> {
    let f = find(family).map_err(|e| format!("strata:material:family: {e}"))?;
    for (name, values) in params {
        let field = format!("strata:material:params:{name}");
        let spec = f.param(name).ok_or_else(|| format!("{field}: not a parameter of material family `{family}`"))?;
        let (lo, hi) = spec.range;
        let want = match spec.default {
            ParamValue::Number(_) => 1,
            ParamValue::Color(_) => 3,
        };
        if values.len() != want {
            return Err(format!("{field}: {} values, the parameter takes {want}", values.len()));
        }
        if let Some(v) = values.iter().find(|v| !(f64::from(lo)..=f64::from(hi)).contains(*v)) {
            return Err(format!("{field}: {v} is outside {lo}..={hi}"));
        }
    }
    Ok(())
}

fn show(v: ParamValue) -> String {
    match v {
        ParamValue::Number(x) => format!("{x}"),
        ParamValue::Color(c) => format!("[{}, {}, {}]", c.x, c.y, c.z),
    }
}

#[cfg(test)]
mod tests;
