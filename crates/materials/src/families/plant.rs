//! Plant surfaces. Every plant family takes its part's `baseColor`, `roughness` and
//! `translucency` from the generator (the part's material) and uses the mesh's vertex colours
//! where it has them (per leaf, per blade), varied per instance. Bump only.

use super::{bands, mottle, part_color, part_params};
use crate::graph::{Builder, In, MathOp, Outputs, par};
use crate::{Family, Group, number};

pub fn all() -> Vec<Family> {
    let thin = |name, doc, rgb| surface(name, doc, rgb, 40.0, (0.7, 1.2), 0.002, 0.5, 0.4);
    let solid = |name, doc, rgb| surface(name, doc, rgb, 25.0, (0.75, 1.2), 0.003, 0.6, 0.0);
    vec![
        bark(),
        birch_bark(),
        thin("leaf", "leaf blades: fine veins, light let through", [0.08, 0.16, 0.04]),
        thin("petal", "petals: fine veins, light let through", [0.55, 0.25, 0.35]),
        thin("moss", "moss cushions", [0.10, 0.17, 0.04]),
        solid("stem", "green stems and stalks", [0.12, 0.20, 0.06]),
        solid("cactus", "cactus skin", [0.10, 0.18, 0.08]),
        solid("spine", "cactus spines", [0.55, 0.50, 0.40]),
        solid("mushroom", "mushroom caps, gills and stems", [0.45, 0.33, 0.22]),
    ]
}

/// A plant surface with blotches of noise frequency `scale` shading within `shade`, and a bump
/// of `bump` metres.
#[allow(clippy::too_many_arguments)]
fn surface(
    name: &'static str,
    doc: &'static str,
    rgb: [f32; 3],
    scale: f32,
    shade: (f32, f32),
    bump: f32,
    roughness: f32,
    translucency: f32,
) -> Family {
    Family::new(name, Group::Plant, doc, 0.25, part_params(rgb, roughness, translucency), move |b| {
        let p = b.position();
        let n = b.noise(p, scale, 3.5, 0.55);
        let k = b.add(b.mul(n, shade.1 - shade.0), shade.0);
        let c = part_color(b);
        let c = b.tint(c, k);
        let mut out = Outputs::surface(c, par("roughness")).bump(n, bump);
        out.translucency = par("translucency");
        out
    })
}

fn bark() -> Family {
    let mut params = part_params([0.16, 0.11, 0.07], 0.85, 0.0);
    params.push(number("furrow_scale", 0.04, (0.005, 0.5), 0.2, "width of the bark ridges, m"));
    Family::new(
        "bark",
        Group::Plant,
        "bark with furrows along the stem (st are metres around and along)",
        0.5,
        params,
        |b| {
            // A noise stretched along the stem (v) makes ridges of one world width on trunk and
            // twig alike.
            let uv = b.uv();
            let across = b.math(crate::graph::MathOp::Divide, 1.0, par("furrow_scale"));
            let x = b.component(uv, 0);
            let wobble = b.noise(uv, 3.0, 3.0, 0.5);
            let x = b.add(x, b.mul(wobble, 0.08));
            let k = b.mul(across, std::f32::consts::TAU * 0.5);
            let ridge = bands(b, x, k);
            let along = b.stretch(uv, [1.0, 0.15, 1.0]);
            let n = b.noise(along, 12.0, 5.0, 0.6);
            let r = b.add(b.mul(ridge, 0.6), b.mul(n, 0.4));
            let furrow = b.add(b.mul(r, 0.55), 0.6);
            let c = part_color(b);
            let c = b.tint(c, furrow);
            let c = mottle(b, c, uv, 2.0, 0.1);
            Outputs::surface(c, par("roughness")).bump(r, 0.006)
        },
    )
}

/// `x` mapped to 0..1 by a steep ramp from `from` over `width`: a noise cut into spots.
fn ramp(b: &Builder, x: In, from: f32, width: f32) -> In {
    let t = b.mul(b.add(x, -from), 1.0 / width);
    b.math(MathOp::Minimum, b.math(MathOp::Maximum, t, 0.0), 1.0)
}

fn birch_bark() -> Family {
    let mut params = part_params([0.62, 0.60, 0.55], 0.7, 0.0);
    params.push(number("lenticel_scale", 0.03, (0.005, 0.3), 0.2, "spacing of the dark lenticel dashes, m"));
    Family::new(
        "birch_bark",
        Group::Plant,
        "white birch bark with dark lenticel dashes across the stem and black scars (st in metres)",
        0.5,
        params,
        |b| {
            // Dashes: a noise stretched around the stem (u) and fine along it (v).
            let uv = b.uv();
            let per_metre = b.math(MathOp::Divide, 1.0, par("lenticel_scale"));
            let dashes = b.noise(b.stretch(uv, [0.12, 1.0, 1.0]), per_metre, 2.0, 0.5);
            let lenticels = ramp(b, dashes, 0.62, 0.08);
            // Scars: large black patches where branches fell.
            let scars = ramp(b, b.noise(uv, 4.0, 3.0, 0.6), 0.7, 0.06);
            let dark = b.add(b.mul(lenticels, 0.8), b.mul(scars, 0.9));
            let keep = b.math(MathOp::Maximum, b.add(b.mul(dark, -1.0), 1.0), 0.06);
            let c = b.tint(part_color(b), keep);
            let c = mottle(b, c, uv, 6.0, 0.08);
            Outputs::surface(c, par("roughness")).bump(dark, 0.002)
        },
    )
}
