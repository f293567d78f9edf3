//! Skin, scale, feather and shell patterns for the creatures to come, in the creature's own
//! space (metres). Bump only: a creature's surface is its refined cage.

use super::{bands, mottle, wavenumber};
use crate::graph::{Builder, In, Outputs, par};
use crate::noise::Feature;
use crate::{Family, Group, color, number};

const TILE: f32 = 1.0;

pub fn all() -> Vec<Family> {
    vec![
        spots(),
        rosettes(),
        tiger(),
        giraffe(),
        reptile_scales(),
        fish_scales(),
        fin(),
        feathers(),
        chitin(),
        horn(),
        bone(),
        eyeball(),
        slimy(),
    ]
}

fn cells(b: &Builder, p: In, size: &'static str, feature: Feature) -> (In, In) {
    let scale = b.math(crate::graph::MathOp::Divide, 1.0, par(size));
    let wavy = b.warp(p, 4.0, 0.015);
    b.voronoi(wavy, scale, 1.0, feature)
}

fn fur(b: &Builder, c: In, p: In, roughness: f32) -> Outputs {
    let c = mottle(b, c, p, 30.0, 0.1);
    let c = b.per_instance(c, 0.02, 0.12);
    let hair = b.noise(p, 300.0, 2.0, 0.5);
    Outputs::surface(c, roughness).bump(hair, 0.0008)
}

fn spots() -> Family {
    let params = vec![
        color("color", [0.50, 0.38, 0.22], 0.12, "coat albedo"),
        color("spot_color", [0.05, 0.04, 0.035], 0.2, "spot albedo"),
        number("spot_size", 0.05, (0.005, 0.5), 0.3, "spacing of the spots, m"),
        number("spot_radius", 0.3, (0.05, 0.6), 0.2, "spot radius as a share of the spacing"),
    ];
    Family::new("spots", Group::Creature, "a two-colour spotted coat (cheetah, dalmatian)", TILE, params, |b| {
        let p = b.position();
        let (d, _) = cells(b, p, "spot_size", Feature::F1);
        let r = par("spot_radius");
        let spot = b.smooth(d, r, b.mul(r, 0.8));
        let c = b.mix(spot, par("color"), par("spot_color"));
        fur(b, c, p, 0.8)
    })
}

fn rosettes() -> Family {
    let params = vec![
        color("color", [0.55, 0.40, 0.20], 0.12, "coat albedo"),
        color("inner_color", [0.36, 0.22, 0.10], 0.15, "inside a rosette"),
        color("ring_color", [0.04, 0.035, 0.03], 0.2, "the rosette's dark ring"),
        number("spot_size", 0.07, (0.01, 0.5), 0.3, "spacing of the rosettes, m"),
    ];
    Family::new(
        "rosettes",
        Group::Creature,
        "a three-colour coat of ringed spots (leopard, jaguar)",
        TILE,
        params,
        |b| {
            let p = b.position();
            let (d, _) = cells(b, p, "spot_size", Feature::F1);
            let inner = b.smooth(d, 0.24, 0.2);
            let outer = b.smooth(d, 0.36, 0.32);
            let c = b.mix(outer, par("color"), par("ring_color"));
            let c = b.mix(inner, c, par("inner_color"));
            fur(b, c, p, 0.8)
        },
    )
}

fn tiger() -> Family {
    let params = vec![
        color("color", [0.60, 0.26, 0.06], 0.12, "coat albedo"),
        color("stripe_color", [0.03, 0.025, 0.02], 0.2, "stripe albedo"),
        number("stripe_spacing", 0.09, (0.01, 0.5), 0.25, "distance between stripes, m"),
        number("stripe_width", 0.35, (0.05, 0.8), 0.2, "stripe width as a share of the spacing"),
    ];
    Family::new("tiger", Group::Creature, "broken dark stripes across the body (tiger)", TILE, params, |b| {
        let p = b.position();
        let wavy = b.warp(p, 3.0, 0.04);
        let x = b.component(wavy, 0);
        let k = wavenumber(b, par("stripe_spacing"));
        let s = bands(b, x, k);
        let broken = b.noise(p, 8.0, 3.0, 0.5);
        let s = b.add(b.mul(s, 0.8), b.mul(broken, 0.4));
        let edge = b.sub(1.0, par("stripe_width"));
        let stripe = b.smooth(s, edge, b.add(edge, 0.06));
        let c = b.mix(stripe, par("color"), par("stripe_color"));
        fur(b, c, p, 0.8)
    })
}

fn giraffe() -> Family {
    let params = vec![
        color("color", [0.32, 0.15, 0.05], 0.15, "patch albedo"),
        color("line_color", [0.70, 0.64, 0.52], 0.08, "the pale net between patches"),
        number("patch_size", 0.15, (0.02, 1.0), 0.25, "patch width, m"),
        number("line_width", 0.08, (0.01, 0.3), 0.25, "line width as a share of a patch"),
    ];
    Family::new("giraffe", Group::Creature, "dark polygonal patches in a pale net (giraffe)", TILE, params, |b| {
        let p = b.position();
        let (edge, v) = cells(b, p, "patch_size", Feature::Edge);
        let patch = b.smooth(edge, par("line_width"), b.add(par("line_width"), 0.03));
        let shade = b.add(b.mul(v, 0.4), 0.8);
        let pc = b.tint(par("color"), shade);
        let c = b.mix(patch, par("line_color"), pc);
        fur(b, c, p, 0.8)
    })
}

fn reptile_scales() -> Family {
    let params = vec![
        color("color", [0.18, 0.22, 0.10], 0.15, "scale albedo"),
        color("edge_color", [0.06, 0.07, 0.04], 0.2, "between the scales"),
        number("scale_size", 0.008, (0.001, 0.05), 0.25, "scale width, m"),
    ];
    Family::new("reptile_scales", Group::Creature, "domed polygonal scales (lizards, snakes)", TILE, params, |b| {
        let p = b.position();
        let (edge, v) = cells(b, p, "scale_size", Feature::Edge);
        let dome = b.smooth(edge, 0.0, 0.3);
        let shade = b.add(b.mul(v, 0.3), 0.85);
        let sc = b.tint(mottle(b, par("color"), p, 5.0, 0.2), shade);
        let c = b.mix(dome, par("edge_color"), sc);
        let c = b.per_instance(c, 0.03, 0.12);
        Outputs::surface(c, 0.45).bump(dome, 0.002)
    })
}

fn fish_scales() -> Family {
    let params = vec![
        color("color", [0.40, 0.44, 0.45], 0.1, "flank albedo"),
        color("back_color", [0.10, 0.14, 0.16], 0.15, "darker back"),
        number("scale_size", 0.006, (0.001, 0.05), 0.25, "scale width, m"),
    ];
    Family::new(
        "fish_scales",
        Group::Creature,
        "overlapping round scales over a dark back and pale belly",
        TILE,
        params,
        |b| {
            let p = b.position();
            let rows = b.stretch(p, [1.6, 1.0, 1.0]);
            let (d, _) = cells(b, rows, "scale_size", Feature::F1);
            let rim = b.smooth(d, 0.35, 0.5);
            let z = b.component(p, 2);
            let back = b.smooth(z, -0.05, 0.1);
            let c = b.mix(back, par("color"), par("back_color"));
            let c = b.tint(c, b.sub(1.0, b.mul(rim, 0.3)));
            let c = b.per_instance(c, 0.02, 0.1);
            let mut out = Outputs::surface(c, 0.3).bump(rim, 0.0008);
            out.metallic = 0.3;
            out
        },
    )
}

fn fin() -> Family {
    let params = vec![
        color("color", [0.45, 0.35, 0.25], 0.15, "membrane albedo"),
        number("ray_spacing", 0.006, (0.001, 0.05), 0.25, "distance between fin rays, m"),
        number("translucency", 0.5, (0.0, 1.0), 0.2, "share of light let through"),
    ];
    Family::new("fin", Group::Creature, "a translucent membrane stiffened by rays", TILE, params, |b| {
        let p = b.position();
        let x = b.component(p, 0);
        let k = wavenumber(b, par("ray_spacing"));
        let ray = bands(b, x, k);
        let ray = b.smooth(ray, 0.75, 0.9);
        let c = b.tint(par("color"), b.sub(1.0, b.mul(ray, 0.4)));
        let mut out = Outputs::surface(c, 0.4).bump(ray, 0.0005);
        out.translucency = par("translucency");
        out
    })
}

fn feathers() -> Family {
    let params = vec![
        color("color", [0.30, 0.22, 0.15], 0.15, "feather albedo"),
        color("bar_color", [0.08, 0.06, 0.05], 0.2, "dark bars across the feathers"),
        number("feather_size", 0.04, (0.005, 0.3), 0.25, "feather length, m"),
        number("barb_spacing", 0.0015, (0.0003, 0.01), 0.25, "distance between barbs, m"),
    ];
    Family::new("feathers", Group::Creature, "overlapping barred feathers with fine barbs", TILE, params, |b| {
        let p = b.position();
        let rows = b.stretch(p, [1.0, 2.0, 1.0]);
        let (d, v) = cells(b, rows, "feather_size", Feature::F1);
        let k = wavenumber(b, par("barb_spacing"));
        let y = b.component(p, 1);
        let barb = bands(b, y, k);
        let bar = b.smooth(b.mul(d, 4.0), 0.45, 0.55);
        let bar = b.mul(bar, b.smooth(v, 0.3, 0.5));
        let c = b.mix(bar, par("color"), par("bar_color"));
        let c = b.tint(c, b.add(b.mul(barb, 0.15), 0.92));
        let c = b.per_instance(c, 0.02, 0.1);
        Outputs::surface(c, 0.6).bump(barb, 0.0002)
    })
}

fn chitin() -> Family {
    let params = vec![
        color("color", [0.05, 0.04, 0.03], 0.3, "shell albedo"),
        color("sheen_color", [0.10, 0.14, 0.06], 0.3, "iridescent tint"),
    ];
    Family::new("chitin", Group::Creature, "a hard glossy insect shell with a coloured sheen", TILE, params, |b| {
        let p = b.position();
        let up = b.up();
        let c = b.mix(up, par("sheen_color"), par("color"));
        let c = mottle(b, c, p, 20.0, 0.15);
        let c = b.per_instance(c, 0.05, 0.1);
        let dimples = b.noise(p, 200.0, 2.0, 0.5);
        Outputs::surface(c, 0.2).bump(dimples, 0.0002)
    })
}

fn horn() -> Family {
    let params = vec![
        color("color", [0.30, 0.25, 0.18], 0.12, "horn albedo at the base"),
        color("tip_color", [0.08, 0.07, 0.06], 0.2, "darker tip"),
        number("ring_spacing", 0.01, (0.002, 0.1), 0.25, "distance between growth rings, m"),
        number("length", 0.3, (0.02, 2.0), 0.2, "base to tip, m (along z)"),
    ];
    Family::new("horn", Group::Creature, "growth-ringed, fibrous horn darkening to the tip", TILE, params, |b| {
        let p = b.position();
        let z = b.component(p, 2);
        let tip = b.ramp(z, 0.0, par("length"));
        let c = b.mix(tip, par("color"), par("tip_color"));
        let k = wavenumber(b, par("ring_spacing"));
        let ring = bands(b, z, k);
        let c = b.tint(c, b.add(b.mul(ring, 0.15), 0.92));
        // Keratin fibres run base to tip: fine streaks across, long along z.
        let fibres = b.noise(b.stretch(p, [120.0, 120.0, 6.0]), 1.0, 3.0, 0.5);
        let c = b.tint(c, b.add(b.mul(fibres, 0.3), 0.85));
        Outputs::surface(c, 0.45).bump(b.add(ring, b.mul(fibres, 0.5)), 0.0005)
    })
}

fn bone() -> Family {
    let params = vec![
        color("color", [0.62, 0.58, 0.50], 0.08, "bone albedo"),
        color("stain_color", [0.40, 0.34, 0.25], 0.15, "aged stains"),
    ];
    Family::new("bone", Group::Creature, "off-white bone with fine pores and stains", TILE, params, |b| {
        let p = b.position();
        let n = b.noise(p, 6.0, 4.0, 0.5);
        let stain = b.smooth(n, 0.55, 0.7);
        let c = b.mix(stain, par("color"), par("stain_color"));
        let (pores, _) = b.voronoi(p, 400.0, 1.0, Feature::F1);
        let c = mottle(b, c, p, 40.0, 0.06);
        Outputs::surface(c, 0.55).bump(pores, 0.0003)
    })
}

/// A vertebrate's eye under its cornea: pupil, a streaked iris and the sclera as rings about
/// the eye's axis. The creature writes an eye's texture coordinates polar (u: the angle from
/// the eye's front over pi), so the rings follow the eyeball wherever it looks.
fn eyeball() -> Family {
    let params = vec![
        color("sclera_color", [0.80, 0.76, 0.66], 0.05, "the white of the eye"),
        color("iris_color", [0.48, 0.32, 0.08], 0.35, "iris albedo"),
        color("pupil_color", [0.01, 0.01, 0.012], 0.0, "pupil albedo"),
        number("iris_size", 0.3, (0.05, 0.6), 0.1, "iris radius: its angle from the eye's front over pi"),
        number("pupil_size", 0.45, (0.05, 0.95), 0.15, "pupil radius over the iris radius"),
    ];
    Family::new(
        "eyeball",
        Group::Creature,
        "cornea over a streaked iris and pupil (vertebrate eyes)",
        TILE,
        params,
        |b| {
            let uv = b.uv();
            let angle = b.component(uv, 0);
            let iris = par("iris_size");
            let pupil = b.mul(iris, par("pupil_size"));
            let in_iris = b.sub(1.0, b.smooth(angle, iris, b.add(iris, 0.025)));
            let in_pupil = b.sub(1.0, b.smooth(angle, pupil, b.add(pupil, 0.01)));
            // Fibres radiate from the pupil: noise stretched around the eye's axis.
            let streaks = b.noise(b.stretch(uv, [3.0, 60.0, 1.0]), 1.0, 2.0, 0.5);
            let iris_c = b.tint(par("iris_color"), b.add(b.mul(streaks, 0.6), 0.7));
            let c = b.mix(in_iris, par("sclera_color"), iris_c);
            let c = b.mix(in_pupil, c, par("pupil_color"));
            // The cornea: a wet, mirror-like coat over all of it.
            Outputs::surface(c, 0.04)
        },
    )
}

/// Wet amphibian skin: blotches over a base colour, a pale belly, a glossy film.
fn slimy() -> Family {
    let params = vec![
        color("color", [0.22, 0.30, 0.09], 0.2, "skin albedo"),
        color("spot_color", [0.05, 0.06, 0.025], 0.25, "blotch albedo"),
        color("belly_color", [0.66, 0.60, 0.40], 0.1, "pale underside"),
        number("spot_size", 0.012, (0.001, 0.1), 0.3, "spacing of the blotches, m"),
        number("spot_radius", 0.3, (0.0, 0.6), 0.2, "blotch radius as a share of the spacing"),
    ];
    Family::new("slimy", Group::Creature, "wet, blotched skin with a pale belly (frogs, tongues)", TILE, params, |b| {
        let p = b.position();
        let (d, _) = cells(b, p, "spot_size", Feature::F1);
        let r = par("spot_radius");
        let spot = b.smooth(d, r, b.mul(r, 0.7));
        let c = b.mix(spot, par("color"), par("spot_color"));
        let belly = b.smooth(b.up(), -0.15, -0.55);
        let c = b.mix(belly, c, par("belly_color"));
        let c = mottle(b, c, p, 60.0, 0.1);
        let bumps = b.noise(p, 500.0, 2.0, 0.5);
        Outputs::surface(c, 0.18).bump(bumps, 0.0002)
    })
}
