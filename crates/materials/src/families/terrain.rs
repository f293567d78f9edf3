//! Ground, rock faces, snow, ice, lava and water: the terrain stage blends these by region.
//! Tiles are 4 m; displacement amplitudes are centimetres, so the terrain mesh can carry them
//! near the camera and they vanish below a pixel farther out.

use super::{bands, mottle, wavenumber};
use crate::graph::{Builder, In, Outputs, par};
use crate::noise::Feature;
use crate::{Family, Group, Plane, color, number};

const TILE: f32 = 4.0;

pub fn all() -> Vec<Family> {
    vec![
        sand("sand", "dry sand with wind ripples that displace the ground", [0.42, 0.32, 0.19], 0.012, 0.92),
        sand("wet_sand", "sand at the water's edge: darker, glossy, low ripples", [0.22, 0.18, 0.12], 0.004, 0.35),
        dirt(),
        mud(),
        soil(),
        cracked_ground(),
        cobblestone(),
        stone(),
        sandstone(),
        mountain_rock(),
        chunky_rock(),
        ice(),
        snow(),
        lava(),
        water(),
    ]
}

/// Fine grain for the bump: noise at `scale` per metre.
fn grain(b: &Builder, p: In, scale: f32) -> In {
    b.noise(p, scale, 3.0, 0.6)
}

fn sand(name: &'static str, doc: &'static str, rgb: [f32; 3], ripple_height: f32, roughness: f32) -> Family {
    let params = vec![
        color("color", rgb, 0.12, "sand albedo"),
        number("ripple_wavelength", 0.12, (0.04, 0.6), 0.25, "distance between wind ripples, m"),
        number("ripple_height", ripple_height, (0.0, 0.05), 0.3, "crest to trough of the ripples, m (geometry)"),
        number("ripple_cover", 0.6, (0.0, 1.0), 0.3, "share of the ground that shows ripples"),
        number("roughness", roughness, (0.05, 1.0), 0.05, "surface roughness"),
    ];
    Family::new(name, Group::Terrain, doc, TILE, params, |b| {
        let p = b.position();
        let wavy = b.warp(p, 0.6, 0.25);
        let x = b.component(wavy, 0);
        let k = wavenumber(b, par("ripple_wavelength"));
        let ripple = bands(b, x, k);
        // Ripples come in patches: a broad noise fades them in and out.
        let patch = b.noise(p, 0.35, 2.0, 0.5);
        let cover = b.sub(1.0, par("ripple_cover"));
        let lo = b.mul(cover, 0.3);
        let lo = b.add(lo, 0.35);
        let hi = b.add(lo, 0.1);
        let patches = b.smooth(patch, lo, hi);
        let shaped = b.pow(ripple, 1.6);
        let centred = b.sub(shaped, 0.4);
        let wave = b.mul(centred, patches);
        let metres = b.mul(wave, par("ripple_height"));
        let base = mottle(b, par("color"), p, 1.5, 0.12);
        let relief = b.relief(metres);
        let wave = b.math(crate::graph::MathOp::Divide, relief, par("ripple_height"));
        let crest = b.mul(wave, 0.15);
        let crest = b.add(crest, 1.0);
        let c = b.tint(base, crest);
        let g = grain(b, p, 90.0);
        Outputs::surface(c, par("roughness")).bump(g, 0.0015).displace(metres)
    })
}

fn dirt() -> Family {
    let params = vec![
        color("color", [0.20, 0.14, 0.09], 0.15, "dry earth albedo"),
        color("dark_color", [0.12, 0.085, 0.06], 0.15, "damp patches"),
        number("clod_size", 0.05, (0.01, 0.3), 0.3, "size of the clods, m"),
        number("roughness", 0.95, (0.3, 1.0), 0.03, "surface roughness"),
    ];
    Family::new("dirt", Group::Terrain, "bare earth with damp patches and clods (bump only)", TILE, params, |b| {
        let p = b.position();
        let patch = b.noise(p, 0.6, 4.0, 0.55);
        let t = b.smooth(patch, 0.4, 0.62);
        let c = b.mix(t, par("color"), par("dark_color"));
        let c = mottle(b, c, p, 8.0, 0.15);
        let scale = b.math(crate::graph::MathOp::Divide, 1.0, par("clod_size"));
        let (clod, _) = b.voronoi(p, scale, 1.0, Feature::F1);
        let h = b.sub(1.0, clod);
        let g = grain(b, p, 40.0);
        let h = b.add(h, g);
        Outputs::surface(c, par("roughness")).bump(h, 0.01)
    })
}

fn mud() -> Family {
    let params = vec![
        color("color", [0.12, 0.095, 0.07], 0.15, "mud albedo"),
        number("wetness", 0.5, (0.0, 1.0), 0.3, "share of the ground under standing water"),
        number("roughness", 0.55, (0.1, 1.0), 0.1, "roughness of the drier mud"),
    ];
    Family::new("mud", Group::Terrain, "wet mud with glossy puddles (bump only)", TILE, params, |b| {
        let p = b.position();
        let n = b.noise(p, 0.8, 4.0, 0.5);
        let dry = b.sub(1.0, par("wetness"));
        let lo = b.mul(dry, 0.3);
        let lo = b.add(lo, 0.35);
        let hi = b.add(lo, 0.06);
        let wet = b.smooth(n, lo, hi);
        let wet = b.sub(1.0, wet);
        let darker = b.mul(wet, -0.35);
        let darker = b.add(darker, 1.0);
        let c = mottle(b, par("color"), p, 3.0, 0.15);
        let c = b.tint(c, darker);
        let r = b.mix(wet, par("roughness"), 0.08);
        let g = grain(b, p, 12.0);
        let flat = b.sub(1.0, wet);
        let h = b.mul(g, flat);
        Outputs::surface(c, r).bump(h, 0.01)
    })
}

fn soil() -> Family {
    let params = vec![
        color("color", [0.16, 0.115, 0.075], 0.15, "soil albedo"),
        color("green_color", [0.11, 0.15, 0.05], 0.15, "grass and moss showing through"),
        number("green", 0.35, (0.0, 1.0), 0.3, "share of green cover"),
        color("pebble_color", [0.30, 0.28, 0.25], 0.15, "pebbles"),
        number("pebble_size", 0.035, (0.005, 0.15), 0.3, "pebble radius, m"),
        number("pebble_density", 0.35, (0.0, 1.0), 0.3, "share of cells with a pebble"),
        number("roughness", 0.95, (0.3, 1.0), 0.03, "surface roughness"),
    ];
    Family::new("soil", Group::Terrain, "soil with pebbles and a green cover (bump only)", TILE, params, |b| {
        let p = b.position();
        let n = b.noise(p, 0.5, 4.0, 0.6);
        let lo = b.sub(0.62, b.mul(par("green"), 0.3));
        let hi = b.add(lo, 0.12);
        let g = b.smooth(n, lo, hi);
        let g = b.sub(1.0, g);
        let c = b.mix(g, par("color"), par("green_color"));
        let c = mottle(b, c, p, 6.0, 0.18);
        // Pebbles: a Voronoi cell holds one when its value is under the density; it covers
        // the cell's centre out to the pebble radius (cells are four radii apart).
        let cell = b.math(crate::graph::MathOp::Divide, 0.25, par("pebble_size"));
        let (d, v) = b.voronoi(p, cell, 0.8, Feature::F1);
        let has = b.ramp(v, par("pebble_density"), b.add(par("pebble_density"), 0.001));
        let has = b.sub(1.0, has);
        let inside = b.smooth(d, 0.25, 0.2);
        let pebble = b.mul(inside, has);
        let pc = mottle(b, par("pebble_color"), p, 30.0, 0.2);
        let c = b.mix(pebble, c, pc);
        let grain = grain(b, p, 30.0);
        let h = b.add(b.mul(pebble, 2.0), grain);
        Outputs::surface(c, par("roughness")).bump(h, 0.006)
    })
}

fn cracked_ground() -> Family {
    let params = vec![
        color("color", [0.36, 0.28, 0.20], 0.12, "dried crust albedo"),
        color("crack_color", [0.10, 0.075, 0.05], 0.15, "inside the cracks"),
        number("plate_size", 0.35, (0.05, 2.0), 0.3, "width of the crust plates, m"),
        number("crack_width", 0.05, (0.01, 0.3), 0.3, "crack width as a share of a plate"),
        number("crack_depth", 0.012, (0.0, 0.05), 0.3, "crack depth, m (geometry)"),
    ];
    Family::new("cracked_ground", Group::Terrain, "dried mud split into plates by deep cracks", TILE, params, |b| {
        let p = b.position();
        let wavy = b.warp(p, 1.2, 0.04);
        let scale = b.math(crate::graph::MathOp::Divide, 1.0, par("plate_size"));
        let (edge, v) = b.voronoi(wavy, scale, 1.0, Feature::Edge);
        let plate = b.smooth(edge, 0.0, par("crack_width"));
        let depth = b.sub(plate, 1.0);
        let metres = b.mul(depth, par("crack_depth"));
        let relief = b.relief(metres);
        let plate = b.add(1.0, b.math(crate::graph::MathOp::Divide, relief, par("crack_depth")));
        let shade = b.add(b.mul(v, 0.2), 0.9);
        let top = mottle(b, par("color"), p, 5.0, 0.1);
        let top = b.tint(top, shade);
        let c = b.mix(plate, par("crack_color"), top);
        let g = grain(b, p, 50.0);
        Outputs::surface(c, 0.9).bump(g, 0.001).displace(metres)
    })
}

fn cobblestone() -> Family {
    let params = vec![
        color("color", [0.26, 0.25, 0.23], 0.15, "stone albedo"),
        color("mortar_color", [0.14, 0.12, 0.10], 0.15, "earth between the stones"),
        number("stone_size", 0.22, (0.05, 1.0), 0.2, "stone width, m"),
        number("gap", 0.12, (0.02, 0.4), 0.2, "gap as a share of a stone"),
        number("height", 0.03, (0.0, 0.1), 0.2, "stone crown above the gaps, m (geometry)"),
    ];
    Family::new("cobblestone", Group::Terrain, "rounded stones set in earth", TILE, params, |b| {
        let p = b.position();
        let scale = b.math(crate::graph::MathOp::Divide, 1.0, par("stone_size"));
        let (edge, _) = b.voronoi(p, scale, 0.85, Feature::Edge);
        let crown = b.smooth(edge, 0.0, b.add(par("gap"), 0.25));
        let metres = b.mul(crown, par("height"));
        let relief = b.relief(metres);
        let crown = b.math(crate::graph::MathOp::Divide, relief, par("height"));
        let stone = b.smooth(crown, 0.1, 0.4);
        let sc = mottle(b, par("color"), p, 12.0, 0.15);
        let sc = mottle(b, sc, p, 3.0, 0.2);
        let c = b.mix(stone, par("mortar_color"), sc);
        let g = grain(b, p, 60.0);
        Outputs::surface(c, 0.8).bump(g, 0.0015).displace(metres)
    })
}

fn stone() -> Family {
    let params = vec![
        color("color", [0.22, 0.21, 0.19], 0.15, "rock albedo"),
        color("dark_color", [0.12, 0.115, 0.105], 0.15, "weathered and shaded parts"),
        number("roughness", 0.8, (0.2, 1.0), 0.08, "surface roughness"),
    ];
    Family::new("stone", Group::Terrain, "flat weathered rock ground (bump only)", TILE, params, |b| {
        let p = b.position();
        let n = b.noise(p, 1.2, 5.0, 0.6);
        let t = b.smooth(n, 0.38, 0.62);
        let c = b.mix(t, par("dark_color"), par("color"));
        let c = mottle(b, c, p, 14.0, 0.12);
        let (cells, _) = b.voronoi(p, 2.5, 1.0, Feature::F1);
        let g = grain(b, p, 25.0);
        let h = b.add(b.mul(cells, 0.6), g);
        Outputs::surface(c, par("roughness")).bump(h, 0.01)
    })
}

fn sandstone() -> Family {
    let params = vec![
        color("color", [0.45, 0.22, 0.11], 0.12, "albedo of the redder beds"),
        color("pale_color", [0.58, 0.38, 0.22], 0.12, "albedo of the paler beds"),
        number("band_spacing", 0.8, (0.1, 10.0), 0.3, "thickness of one bed, m"),
        number(
            "formation_spacing",
            9.0,
            (1.0, 100.0),
            0.3,
            "thickness of one formation (a stack of beds of one tone), m",
        ),
        number("band_waviness", 0.25, (0.0, 2.0), 0.3, "how much the beds wander, m"),
        number("ledge_height", 0.04, (0.0, 0.15), 0.3, "how far harder beds stand out, m (geometry)"),
    ];
    Family::new("sandstone", Group::Terrain, "layered sandstone in horizontal beds of two tones", TILE, params, |b| {
        let p = b.position();
        let wavy = b.warp(p, 0.25, par("band_waviness"));
        let z = b.component(wavy, 2);
        let k = wavenumber(b, par("band_spacing"));
        let bed = bands(b, z, k);
        let fine_k = b.mul(k, 4.7);
        let fine = bands(b, z, fine_k);
        let hard = b.smooth(bed, 0.55, 0.75);
        let metres = b.mul(hard, par("ledge_height"));
        let relief = b.relief(metres);
        let hard = b.math(crate::graph::MathOp::Divide, relief, par("ledge_height"));
        // Formations tens of metres thick set the tone seen from afar; the beds within them
        // and their ledges, close up.
        let formation_k = wavenumber(b, par("formation_spacing"));
        let formation = bands(b, z, formation_k);
        let formation = b.smooth(formation, 0.3, 0.7);
        let beds = b.add(b.mul(hard, 0.7), b.mul(fine, 0.3));
        let t = b.add(b.mul(formation, 0.6), b.mul(beds, 0.4));
        let c = b.mix(t, par("color"), par("pale_color"));
        let c = mottle(b, c, p, 3.0, 0.12);
        let g = grain(b, p, 40.0);
        Outputs::surface(c, 0.9).bump(g, 0.002).displace(metres)
    })
    .baked_on(Plane::Xz)
}

fn mountain_rock() -> Family {
    let params = vec![
        color("color", [0.19, 0.175, 0.155], 0.15, "rock albedo"),
        color("dark_color", [0.08, 0.075, 0.07], 0.15, "fracture and shadowed faces"),
        number("fracture_size", 1.2, (0.2, 10.0), 0.3, "size of the fractured blocks, m"),
        number("relief", 0.06, (0.0, 0.3), 0.3, "depth of the fractures, m (geometry)"),
    ];
    Family::new("mountain_rock", Group::Terrain, "fractured grey mountain rock", TILE, params, |b| {
        let p = b.position();
        let wavy = b.warp(p, 0.4, 0.3);
        let scale = b.math(crate::graph::MathOp::Divide, 1.0, par("fracture_size"));
        let (edge, _) = b.voronoi(wavy, scale, 1.0, Feature::Edge);
        let block = b.smooth(edge, 0.0, 0.12);
        let metres = b.mul(b.sub(block, 1.0), par("relief"));
        let relief = b.relief(metres);
        let block = b.add(1.0, b.math(crate::graph::MathOp::Divide, relief, par("relief")));
        let n = b.noise(p, 2.0, 5.0, 0.6);
        let t = b.mul(block, b.smooth(n, 0.3, 0.6));
        let c = b.mix(t, par("dark_color"), par("color"));
        let c = mottle(b, c, p, 10.0, 0.1);
        let g = grain(b, p, 20.0);
        Outputs::surface(c, 0.85).bump(g, 0.006).displace(metres)
    })
}

fn chunky_rock() -> Family {
    let params = vec![
        color("color", [0.27, 0.25, 0.22], 0.15, "rock albedo"),
        number("chunk_size", 0.5, (0.1, 4.0), 0.3, "size of the chunks, m"),
        number("relief", 0.08, (0.0, 0.3), 0.3, "how far chunks stand out, m (geometry)"),
    ];
    Family::new("chunky_rock", Group::Terrain, "rock broken into blocky chunks of varied tone", TILE, params, |b| {
        let p = b.position();
        let scale = b.math(crate::graph::MathOp::Divide, 1.0, par("chunk_size"));
        let (d, _) = b.voronoi(p, scale, 1.0, Feature::F1);
        let (edge, _) = b.voronoi(p, scale, 1.0, Feature::Edge);
        let top = b.smooth(edge, 0.0, 0.2);
        let crown = b.sub(1.0, b.mul(d, 0.5));
        let h = b.mul(top, crown);
        let metres = b.mul(h, par("relief"));
        let relief = b.relief(metres);
        let h = b.math(crate::graph::MathOp::Divide, relief, par("relief"));
        let shade = b.add(b.mul(h, 0.5), 0.7);
        let c = b.tint(par("color"), shade);
        let c = mottle(b, c, p, 8.0, 0.12);
        let g = grain(b, p, 30.0);
        Outputs::surface(c, 0.85).bump(g, 0.004).displace(metres)
    })
}

fn ice() -> Family {
    let params = vec![
        color("color", [0.50, 0.62, 0.70], 0.08, "ice albedo"),
        color("crack_color", [0.80, 0.85, 0.88], 0.05, "white fracture lines"),
        number("crack_size", 1.5, (0.2, 10.0), 0.3, "size of the fracture cells, m"),
        number("roughness", 0.08, (0.01, 0.5), 0.3, "surface roughness"),
    ];
    Family::new("ice", Group::Terrain, "clear blue ice with white fractures (bump only)", TILE, params, |b| {
        let p = b.position();
        let wavy = b.warp(p, 0.5, 0.2);
        let scale = b.math(crate::graph::MathOp::Divide, 1.0, par("crack_size"));
        let (edge, _) = b.voronoi(wavy, scale, 1.0, Feature::Edge);
        let crack = b.smooth(edge, 0.03, 0.0);
        let c = mottle(b, par("color"), p, 1.0, 0.1);
        let c = b.mix(crack, c, par("crack_color"));
        let r = b.mix(crack, par("roughness"), 0.5);
        let g = b.noise(p, 3.0, 3.0, 0.5);
        let mut out = Outputs::surface(c, r).bump(g, 0.003);
        out.ior = 1.31;
        out
    })
}

fn snow() -> Family {
    let params = vec![
        color("color", [0.82, 0.85, 0.88], 0.04, "fresh snow albedo (at most 0.9)"),
        number("drift_height", 0.02, (0.0, 0.1), 0.3, "height of wind drifts, m (geometry)"),
        number("roughness", 0.6, (0.2, 1.0), 0.1, "surface roughness"),
    ];
    Family::new("snow", Group::Terrain, "fresh snow with soft wind drifts", TILE, params, |b| {
        let p = b.position();
        let drift = b.noise(p, 0.7, 3.0, 0.45);
        let metres = b.mul(b.sub(drift, 0.5), par("drift_height"));
        let c = mottle(b, par("color"), p, 2.0, 0.03);
        let g = grain(b, p, 70.0);
        Outputs::surface(c, par("roughness")).bump(g, 0.0008).displace(metres)
    })
}

fn lava() -> Family {
    let params = vec![
        color("crust_color", [0.045, 0.04, 0.035], 0.2, "cooled crust albedo"),
        number("glow", 6.0, (0.0, 100.0), 0.3, "radiance of the molten cracks"),
        number("crack_size", 0.8, (0.1, 5.0), 0.3, "crust plate size, m"),
        number("crack_width", 0.08, (0.01, 0.4), 0.3, "molten share of a plate"),
    ];
    Family::new("lava", Group::Terrain, "black crust split by glowing molten cracks (bump only)", TILE, params, |b| {
        let p = b.position();
        let wavy = b.warp(p, 0.6, 0.15);
        let scale = b.math(crate::graph::MathOp::Divide, 1.0, par("crack_size"));
        let (edge, _) = b.voronoi(wavy, scale, 1.0, Feature::Edge);
        let molten = b.smooth(edge, par("crack_width"), 0.0);
        let c = mottle(b, par("crust_color"), p, 6.0, 0.3);
        let heat = b.tint(In::Rgb([1.0, 0.22, 0.03]), molten);
        let heat = b.tint(heat, par("glow"));
        let h = b.sub(1.0, molten);
        let g = grain(b, p, 15.0);
        let h = b.add(h, b.mul(g, 0.5));
        let mut out = Outputs::surface(c, 0.9).bump(h, 0.01);
        out.emission = Some(heat);
        out.emission_strength = 1.0;
        out
    })
}

fn water() -> Family {
    let params = vec![
        color("color", [0.02, 0.05, 0.05], 0.2, "body colour seen through the surface"),
        number("wave_scale", 0.6, (0.05, 10.0), 0.3, "size of the small waves, m"),
        number("roughness", 0.03, (0.0, 0.3), 0.3, "surface roughness"),
        color("foam_color", [0.8, 0.82, 0.82], 0.05, "whitecaps, where the surface's foam primvar is 1"),
    ];
    Family::new(
        "water",
        Group::Terrain,
        "a water surface: dark body, sharp reflections, small waves (bump only), white foam where waves break",
        TILE,
        params,
        |b| {
            let p = b.position();
            let scale = b.math(crate::graph::MathOp::Divide, 1.0, par("wave_scale"));
            let waves = b.noise(p, scale, 4.0, 0.5);
            // The weather layer's waves carry a `foam` primvar (0 on still water); foam is
            // broken into patches by a finer noise so it does not follow the mesh's cells.
            let patches = b.noise(p, b.mul(scale, 4.0), 3.0, 0.6);
            let foam = b.smooth(b.sub(b.attribute("foam", 0.0), b.mul(patches, 0.5)), 0.0, 0.3);
            let color = b.mix(foam, par("color"), par("foam_color"));
            let roughness = b.mix(foam, par("roughness"), 0.7);
            let mut out = Outputs::surface(color, roughness).bump(waves, 0.02);
            out.ior = 1.33;
            out
        },
    )
}
