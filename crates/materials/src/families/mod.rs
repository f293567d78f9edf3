//! The catalogue, by group. Each family is a function building its parameters and graph;
//! colours are linear albedos within physical ranges (dry sand 0.3 to 0.5, fresh snow below
//! 0.9), so a scene exposed for an 18% grey card shows them as they would be.

mod creature;
mod marine;
mod plant;
mod rock;
mod terrain;

use crate::graph::{Builder, In, par};
use crate::{Family, ParamSpec, color, number};

pub fn all() -> Vec<Family> {
    let mut all = terrain::all();
    all.extend(rock::all());
    all.extend(plant::all());
    all.extend(creature::all());
    all.extend(marine::all());
    all
}

/// The parameters every generated part sets (plants' and sea life's): the defaults show a
/// typical part (the contact sheet), the generators give their own.
fn part_params(rgb: [f32; 3], roughness: f32, translucency: f32) -> Vec<ParamSpec> {
    vec![
        color("baseColor", rgb, 0.0, "albedo where the mesh has no vertex colours"),
        number("roughness", roughness, (0.0, 1.0), 0.0, "surface roughness"),
        number("translucency", translucency, (0.0, 1.0), 0.0, "share of light let through"),
    ]
}

/// The part's colour: vertex colours or baseColor, varied per instance.
fn part_color(b: &Builder) -> In {
    let c = b.vertex_color(par("baseColor"));
    b.per_instance(c, 0.03, 0.25)
}

/// `c` scaled by 1 +- `amount` by fractal noise of frequency `scale` over `p`.
fn mottle(b: &Builder, c: In, p: In, scale: f32, amount: f32) -> In {
    let n = b.noise(p, scale, 4.0, 0.55);
    let k = b.mul(n, 2.0 * amount);
    let k = b.add(k, 1.0 - amount);
    b.tint(c, k)
}

/// 2 pi / `wavelength`: the angular frequency of bands `wavelength` apart.
fn wavenumber(b: &Builder, wavelength: In) -> In {
    b.math(crate::graph::MathOp::Divide, std::f32::consts::TAU, wavelength)
}

/// 0.5 + 0.5 sin(k x): bands along `x`.
fn bands(b: &Builder, x: In, k: In) -> In {
    let phase = b.mul(x, k);
    let s = b.sin(phase);
    let s = b.mul(s, 0.5);
    b.add(s, 0.5)
}
