//! Sea life: coral, shell, urchin, kelp and jellyfish. Like the plant families, each takes its
//! part's `baseColor`, `roughness` and `translucency` from the generator and uses the mesh's
//! vertex colours where it has them, varied per instance. Bump only. Patterns run in the
//! part's own space (metres), the shell's bands and the kelp's veins along its `st`.

use super::{mottle, part_color, part_params, wavenumber};
use crate::graph::{Builder, In, MathOp, Outputs, par};
use crate::noise::Feature;
use crate::{Family, Group, color, number};

const TILE: f32 = 0.25;

pub fn all() -> Vec<Family> {
    vec![coral(), shell(), urchin(), kelp(), jellyfish()]
}

/// Cells per metre for cells `size` metres apart.
fn per_metre(b: &Builder, size: &'static str) -> In {
    b.math(MathOp::Divide, 1.0, par(size))
}

fn coral() -> Family {
    let mut params = part_params([0.62, 0.17, 0.11], 0.5, 0.15);
    params.extend([
        color("pale_color", [0.80, 0.56, 0.46], 0.08, "polyp tips, and the rim seen edge-on"),
        number("shade", 0.6, (0.1, 1.0), 0.15, "albedo of the dark mottles, a share of the bright colour"),
        number("mottle_scale", 25.0, (1.0, 200.0), 0.2, "frequency of the bright and dark mottles, per m"),
        number("polyp_size", 0.004, (0.0005, 0.03), 0.2, "spacing of the polyps, m"),
    ]);
    let doc = "living coral tissue: bright and dark mottles, pale polyp cups, a pale rim edge-on";
    Family::new("coral", Group::Marine, doc, TILE, params, |b| {
        let p = b.position();
        // Many octaves sharpened into patches: the supplement's Musgrave mix of bright and dark.
        let n = b.noise(p, par("mottle_scale"), 6.0, 0.6);
        let lit = b.smooth(n, 0.4, 0.62);
        let bright = part_color(b);
        let c = b.mix(lit, b.tint(bright, par("shade")), bright);
        let (d, _) = b.voronoi(p, per_metre(b, "polyp_size"), 1.0, Feature::F1);
        let polyp = b.smooth(d, 0.35, 0.0);
        let c = b.mix(b.mul(polyp, 0.35), c, par("pale_color"));
        // Tissue seen edge-on scatters more than it absorbs: a Fresnel-like pale rim.
        let rim = b.mul(b.pow(b.facing(), 2.0), 0.5);
        let c = b.mix(rim, c, par("pale_color"));
        // The polyps sit in cups.
        let mut out = Outputs::surface(c, par("roughness")).bump(b.sub(1.0, polyp), 0.0012);
        out.translucency = par("translucency");
        out
    })
}

fn shell() -> Family {
    let mut params = part_params([0.62, 0.52, 0.40], 0.22, 0.0);
    params.extend([
        color("band_color", [0.30, 0.13, 0.06], 0.15, "colour of the growth bands"),
        number("band_spacing", 0.018, (0.001, 0.2), 0.2, "distance between bands along st's u (growth)"),
        number("wobble", 0.8, (0.0, 3.0), 0.25, "how far the bands wave along v, in bands"),
    ]);
    let doc = "mollusk shell: glossy, saw-tooth colour bands along the growth (st's u) waving along v";
    Family::new("shell", Group::Marine, doc, TILE, params, |b| {
        let uv = b.uv();
        let (u, v) = (b.component(uv, 0), b.component(uv, 1));
        // Each band is a line the mantle's edge drew: it zigzags along v and drifts.
        let zigzag = b.sin(b.mul(v, wavenumber(b, b.mul(par("band_spacing"), 3.0))));
        let drift = b.sub(b.mul(b.noise(uv, 12.0, 3.0, 0.5), 2.0), 1.0);
        let waves = b.mul(b.add(b.mul(zigzag, 0.2), drift), par("wobble"));
        let phase = b.add(b.math(MathOp::Divide, u, par("band_spacing")), waves);
        // Saw-tooth: colour builds up slowly through a band and stops sharply.
        let saw = b.fract(phase);
        let band = b.smooth(saw, 0.35, 0.95);
        // Some growth seasons lay down faint bands.
        let season = b.noise(b.stretch(uv, [1.0, 0.05, 1.0]), 12.0, 2.0, 0.5);
        let band = b.mul(band, b.add(b.mul(b.ramp(season, 0.3, 0.7), 0.8), 0.2));
        let c = b.mix(band, part_color(b), par("band_color"));
        let c = mottle(b, c, uv, 30.0, 0.06);
        let lumps = b.noise(uv, 15.0, 2.0, 0.5);
        let height = b.add(b.mul(saw, 0.3), lumps);
        let mut out = Outputs::surface(c, par("roughness")).bump(height, 0.0006);
        out.translucency = par("translucency");
        // Aragonite's index.
        out.ior = 1.55;
        out
    })
}

fn urchin() -> Family {
    let mut params = part_params([0.075, 0.03, 0.05], 0.5, 0.0);
    params.push(number("tubercle_size", 0.003, (0.0005, 0.03), 0.2, "spacing of the knobs the spines sit on, m"));
    let doc = "sea urchin test: dark purple-brown, knobbed (its spines carry their own, lighter colour)";
    Family::new("urchin", Group::Marine, doc, TILE, params, |b| {
        let p = b.position();
        let (d, cell) = b.voronoi(p, per_metre(b, "tubercle_size"), 1.0, Feature::F1);
        let knob = b.smooth(d, 0.45, 0.0);
        let c = mottle(b, part_color(b), p, 40.0, 0.2);
        // Worn knob tops are paler; cells differ a little.
        let shade = b.add(b.mul(knob, 0.4), b.add(b.mul(cell, 0.2), 0.8));
        let mut out = Outputs::surface(b.tint(c, shade), par("roughness")).bump(knob, 0.0008);
        out.translucency = par("translucency");
        out
    })
}

fn kelp() -> Family {
    let params = part_params([0.18, 0.14, 0.045], 0.3, 0.45);
    let doc = "kelp and other brown algae: olive-brown, slimy, translucent, faint veins along st's v";
    Family::new("kelp", Group::Marine, doc, TILE, params, |b| {
        let uv = b.uv();
        // Veins run along the blade, as bark's furrows along the stem.
        let streaks = b.noise(b.stretch(uv, [1.0, 0.06, 1.0]), 60.0, 3.0, 0.5);
        let vein = b.smooth(streaks, 0.55, 0.7);
        let c = mottle(b, part_color(b), uv, 12.0, 0.15);
        let c = b.tint(c, b.add(b.mul(vein, 0.12), 1.0));
        let wrinkles = b.noise(uv, 80.0, 3.0, 0.5);
        let height = b.add(b.mul(vein, 0.5), wrinkles);
        let mut out = Outputs::surface(c, par("roughness")).bump(height, 0.0005);
        out.translucency = par("translucency");
        out
    })
}

fn jellyfish() -> Family {
    let mut params = part_params([0.50, 0.42, 0.62], 0.1, 0.85);
    params.push(number("glow", 0.15, (0.0, 20.0), 0.3, "emitted radiance: the colour times this"));
    let doc = "jellyfish bell and tentacles: see-through by the part's translucency (outer bell and \
               short tentacles high, inner bell and long arms lower), opaque edge-on, faintly glowing";
    Family::new("jellyfish", Group::Marine, doc, TILE, params, |b| {
        let p = b.position();
        // Denser tissue in soft clouds: brighter, glowing more, a little less clear.
        let n = b.noise(p, 18.0, 5.0, 0.6);
        let dense = b.smooth(n, 0.35, 0.7);
        let c = b.tint(part_color(b), b.add(b.mul(dense, 0.5), 0.75));
        let clear = b.mul(par("translucency"), b.sub(1.0, b.mul(dense, 0.2)));
        // Fresnel: a thin film seen edge-on reflects and scatters more, so its rim reads opaque.
        let edge = b.pow(b.facing(), 2.0);
        let through = b.mul(clear, b.sub(1.0, b.mul(edge, 0.7)));
        let mut out = Outputs::surface(c, par("roughness")).bump(n, 0.0005);
        out.ior = 1.34;
        out.transmission = Some(through);
        out.emission = Some(b.tint(c, b.mul(par("glow"), b.add(dense, 0.5))));
        out.emission_strength = 1.0;
        out
    })
}
