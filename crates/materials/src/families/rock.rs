//! Stone types for boulders and rock faces, each with a lichen or moss cover that favours the
//! upward-facing parts, and the glowing crystal of cave clusters. Bump only: boulders are
//! instanced, so their geometry is shared. Tiles are 1 m (boulders carry box-projected
//! texture coordinates in metres).

use super::mottle;
use crate::graph::{Builder, In, Outputs, par};
use crate::noise::Feature;
use crate::{Family, Group, ParamSpec, color, number};

const TILE: f32 = 1.0;

pub fn all() -> Vec<Family> {
    vec![granite(), basalt(), limestone(), slate(), crystal()]
}

fn cover_params(cover: f32, rgb: [f32; 3]) -> [ParamSpec; 2] {
    [
        number("cover", cover, (0.0, 1.0), 0.5, "share of the upper surfaces under lichen or moss"),
        color("cover_color", rgb, 0.2, "lichen or moss albedo"),
    ]
}

/// Lichen or moss over `c` in patches, more of it where the surface faces up.
fn covered(b: &Builder, c: In, p: In) -> (In, In) {
    let n = b.noise(p, 3.0, 4.0, 0.6);
    let up = b.up();
    let upward = b.smooth(up, 0.1, 0.8);
    let need = b.sub(1.0, b.mul(par("cover"), upward));
    let lo = b.mul(need, 0.5);
    let lo = b.add(lo, 0.3);
    let hi = b.add(lo, 0.05);
    let patch = b.smooth(n, lo, hi);
    let cover = mottle(b, par("cover_color"), p, 20.0, 0.25);
    (b.mix(patch, c, cover), patch)
}

fn finish(b: &Builder, c: In, p: In, height: In, roughness: f32) -> Outputs {
    let (c, patch) = covered(b, c, p);
    let c = b.per_instance(c, 0.02, 0.15);
    let fluff = b.noise(p, 60.0, 2.0, 0.5);
    let h = b.add(height, b.mul(patch, fluff));
    let r = b.mix(patch, roughness, 0.95);
    Outputs::surface(c, r).bump(h, 0.004)
}

fn granite() -> Family {
    let mut params = vec![
        color("color", [0.36, 0.34, 0.32], 0.12, "ground mass albedo"),
        color("feldspar_color", [0.48, 0.36, 0.32], 0.15, "pink feldspar grains"),
        color("mica_color", [0.06, 0.06, 0.06], 0.2, "dark mica grains"),
        number("grain_size", 0.006, (0.001, 0.05), 0.3, "crystal size, m"),
    ];
    params.extend(cover_params(0.2, [0.30, 0.32, 0.18]));
    Family::new("granite", Group::Rock, "speckled granite: pink and dark crystals (bump only)", TILE, params, |b| {
        let p = b.position();
        let scale = b.math(crate::graph::MathOp::Divide, 1.0, par("grain_size"));
        let (_, v) = b.voronoi(p, scale, 1.0, Feature::F1);
        let pink = b.smooth(v, 0.55, 0.6);
        let dark = b.smooth(v, 0.12, 0.08);
        let c = b.mix(pink, par("color"), par("feldspar_color"));
        let c = b.mix(dark, c, par("mica_color"));
        let c = mottle(b, c, p, 2.0, 0.15);
        let h = b.noise(p, 8.0, 5.0, 0.6);
        finish(b, c, p, h, 0.7)
    })
}

fn basalt() -> Family {
    let mut params = vec![
        color("color", [0.085, 0.08, 0.075], 0.15, "basalt albedo"),
        number("vesicle_size", 0.01, (0.002, 0.05), 0.3, "gas bubble size, m"),
    ];
    params.extend(cover_params(0.3, [0.42, 0.40, 0.22]));
    Family::new("basalt", Group::Rock, "dark fine-grained basalt with gas pits (bump only)", TILE, params, |b| {
        let p = b.position();
        let scale = b.math(crate::graph::MathOp::Divide, 1.0, par("vesicle_size"));
        let (d, v) = b.voronoi(p, scale, 1.0, Feature::F1);
        let pit = b.mul(b.smooth(d, 0.3, 0.15), b.smooth(v, 0.7, 0.75));
        let c = mottle(b, par("color"), p, 4.0, 0.2);
        let c = b.tint(c, b.sub(1.0, b.mul(pit, 0.5)));
        let n = b.noise(p, 6.0, 5.0, 0.55);
        let h = b.sub(n, b.mul(pit, 0.5));
        finish(b, c, p, h, 0.75)
    })
}

fn limestone() -> Family {
    let mut params = vec![
        color("color", [0.48, 0.46, 0.41], 0.1, "limestone albedo"),
        color("stain_color", [0.30, 0.27, 0.22], 0.15, "weathering stains"),
    ];
    params.extend(cover_params(0.35, [0.28, 0.33, 0.14]));
    Family::new("limestone", Group::Rock, "pale pitted limestone with dark stains (bump only)", TILE, params, |b| {
        let p = b.position();
        let n = b.noise(p, 1.5, 5.0, 0.6);
        let stain = b.smooth(n, 0.55, 0.7);
        let c = b.mix(stain, par("color"), par("stain_color"));
        let c = mottle(b, c, p, 12.0, 0.08);
        let (pits, _) = b.voronoi(p, 25.0, 1.0, Feature::F1);
        let h = b.add(b.mul(pits, 0.5), n);
        finish(b, c, p, h, 0.85)
    })
}

fn slate() -> Family {
    let mut params = vec![
        color("color", [0.13, 0.14, 0.15], 0.12, "slate albedo"),
        number("layer_spacing", 0.02, (0.002, 0.2), 0.3, "cleavage layer thickness, m"),
    ];
    params.extend(cover_params(0.15, [0.36, 0.36, 0.20]));
    Family::new("slate", Group::Rock, "blue-grey slate split in thin layers (bump only)", TILE, params, |b| {
        let p = b.position();
        let wavy = b.warp(p, 2.0, 0.01);
        let z = b.component(wavy, 2);
        let k = super::wavenumber(b, par("layer_spacing"));
        let layer = super::bands(b, z, k);
        let c = b.tint(par("color"), b.add(b.mul(layer, 0.25), 0.85));
        let c = mottle(b, c, p, 3.0, 0.1);
        finish(b, c, p, layer, 0.6)
    })
}

/// Quartz or amethyst lit from within, Infinigen's glowing rocks: a cave's light source. The
/// glow is the crystal's own colour, so a preset recolours both at once. Cloudy inclusions
/// make it brighter and dimmer in patches a few centimetres wide, and faces turned up (the
/// tips) glow more than the sides, so that the facets read against each other.
fn crystal() -> Family {
    let params = vec![
        color("color", [0.26, 0.10, 0.58], 0.15, "crystal albedo; it tints the glow too"),
        number("glow", 6.0, (0.0, 50.0), 0.3, "emitted radiance: the colour times this"),
        // The crystal generator gives its part's roughness, as plant parts do: no variation.
        number("roughness", 0.08, (0.0, 1.0), 0.0, "surface roughness"),
    ];
    let doc = "glowing quartz or amethyst: glossy, translucent, lit from within (no relief)";
    Family::new("crystal", Group::Rock, doc, TILE, params, |b| {
        let p = b.position();
        let c = mottle(b, par("color"), p, 8.0, 0.15);
        let c = b.per_instance(c, 0.04, 0.1);
        let cloud = b.ramp(b.noise(p, 12.0, 3.0, 0.5), 0.3, 0.7);
        let facing = b.add(b.mul(b.up(), 0.5), 0.75);
        let strength = b.mul(b.mul(par("glow"), b.add(cloud, 0.5)), facing);
        let mut out = Outputs::surface(c, par("roughness"));
        out.translucency = In::Num(0.5);
        out.ior = 1.54;
        out.emission = Some(b.tint(c, strength));
        out.emission_strength = 1.0;
        out
    })
}
