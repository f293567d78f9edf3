//! A contact sheet of every generator (Near top row, Far bottom row, two views), rendered by
//! a tiny z-buffer rasteriser into a PPM for eyeballing shapes:
//! `cargo test -p strata-groundplants --test preview -- --ignored` writes
//! `$TMPDIR/groundplants_preview.ppm` and `$TMPDIR/groundplants_close_ups.ppm`.

use glam::{Vec2, Vec3};
use strata_core::Seed;
use strata_groundplants::generators;
use strata_plants::{Detail, Plant};

const TILE: usize = 300;

fn draw(plant: &Plant, azimuth: f32, image: &mut [Vec3], width: usize, origin: (usize, usize)) {
    let (lo, hi) = plant.bounds().unwrap();
    let centre = (lo + hi) * 0.5;
    let (s, c) = azimuth.sin_cos();
    let elevation: f32 = 0.35;
    let right = Vec3::new(c, s, 0.0);
    let toward = Vec3::new(-s, c, 0.0) * elevation.cos() + Vec3::Z * elevation.sin();
    let up = toward.cross(right).normalize() * -1.0;
    let extent = (hi - lo).length() * 0.55;
    let project = |p: Vec3| {
        let q = p - centre;
        Vec2::new(q.dot(right), -q.dot(up)) / extent * (TILE as f32 * 0.5) + Vec2::splat(TILE as f32 * 0.5)
    };
    let mut depth = vec![f32::MIN; TILE * TILE];
    let light = (toward + Vec3::Z + right * 0.3).normalize();
    for part in &plant.parts {
        let m = &part.mesh;
        for &[a, b, cc] in &m.triangles {
            let (pa, pb, pc) = (m.positions[a as usize], m.positions[b as usize], m.positions[cc as usize]);
            let n = (pb - pa).cross(pc - pa).normalize_or_zero();
            let facing = n.dot(toward);
            if !part.double_sided && facing < 0.0 {
                continue;
            }
            let shade = 0.25 + 0.75 * n.dot(light).abs();
            let colour = (m.colors[a as usize] + m.colors[b as usize] + m.colors[cc as usize]) / 3.0;
            let (qa, qb, qc) = (project(pa), project(pb), project(pc));
            let (za, zb, zc) = (pa.dot(toward), pb.dot(toward), pc.dot(toward));
            let min = qa.min(qb).min(qc).max(Vec2::ZERO);
            let max = qa.max(qb).max(qc).min(Vec2::splat(TILE as f32 - 1.0));
            let area = (qb - qa).perp_dot(qc - qa);
            if area.abs() < 1e-9 {
                continue;
            }
            for y in min.y as usize..=max.y as usize {
                for x in min.x as usize..=max.x as usize {
                    let p = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
                    let w0 = (qc - qb).perp_dot(p - qb) / area;
                    let w1 = (qa - qc).perp_dot(p - qc) / area;
                    let w2 = 1.0 - w0 - w1;
                    if w0 < 0.0 || w1 < 0.0 || w2 < 0.0 {
                        continue;
                    }
                    let z = w0 * za + w1 * zb + w2 * zc;
                    if z > depth[y * TILE + x] {
                        depth[y * TILE + x] = z;
                        image[(origin.1 + y) * width + origin.0 + x] = colour * shade;
                    }
                }
            }
        }
    }
}

/// Renders `rows` (a plant per tile, four tiles a row) into `$TMPDIR/<file>`.
fn sheet(rows: &[[(Plant, f32); 4]], file: &str) {
    let width = TILE * 4;
    let height = TILE * rows.len();
    let mut image = vec![Vec3::splat(0.3); width * height];
    for (row, tiles) in rows.iter().enumerate() {
        for (col, (plant, azimuth)) in tiles.iter().enumerate() {
            draw(plant, *azimuth, &mut image, width, (col * TILE, row * TILE));
        }
    }
    let mut out = format!("P6 {width} {height} 255\n").into_bytes();
    for c in image {
        for v in c.to_array() {
            // Linear albedo to display: brighten, then gamma.
            out.push(((v * 2.2).clamp(0.0, 1.0).powf(1.0 / 2.2) * 255.0) as u8);
        }
    }
    std::fs::write(std::env::temp_dir().join(file), out).unwrap();
}

/// Every generator: Near from two sides, then Far from the same two.
#[test]
#[ignore]
fn contact_sheet() {
    let rows: Vec<[(Plant, f32); 4]> = generators()
        .iter()
        .map(|g| {
            [(Detail::Near, 0.6), (Detail::Near, 2.2), (Detail::Far, 0.6), (Detail::Far, 2.2)]
                .map(|(detail, azimuth)| (g.generate(Seed(3), detail), azimuth))
        })
        .collect();
    sheet(&rows, "groundplants_preview.ppm");
}

/// Close-ups at Near over four seeds; `PREVIEW` names the generators (comma-separated) and
/// `PREVIEW_PARTS` optionally the parts to draw.
#[test]
#[ignore]
fn close_ups() {
    let names = std::env::var("PREVIEW").unwrap_or_else(|_| "daisy,tulip,bellflower,mushroom".into());
    let parts = std::env::var("PREVIEW_PARTS").ok();
    let rows: Vec<[(Plant, f32); 4]> = names
        .split(',')
        .map(|name| {
            let g = generators().into_iter().find(|g| g.name() == name).expect("a generator name");
            [1u64, 2, 3, 4].map(|seed| {
                let mut plant = g.generate(Seed(seed), Detail::Near);
                if let Some(parts) = &parts {
                    plant.parts.retain(|p| parts.split(',').any(|n| n == p.name));
                }
                (plant, 0.6 + seed as f32)
            })
        })
        .collect();
    sheet(&rows, "groundplants_close_ups.ppm");
}
