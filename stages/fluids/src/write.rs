//! Authoring: the liquid surface as a mesh sampled per frame (its topology follows the
//! water), `velocities` per point; foam and spray as `UsdGeom.Points`; for a river, the
//! terrain's still water outside the simulated region, so the two meet at its edges.

use glam::{Vec2, Vec3};
use strata_fluids::whitewater::Kind;
use strata_fluids::{Grid, surface};
use strata_mesh::TriMesh;
use strata_usd::{LayerWriter, MeshSample, PointsSample, UsdError};

use crate::simulate::Sampled;
use strata_pipeline::TerrainWater;

/// Writes the surface at `path` with the class `label`, bound to `material` if given.
pub fn surface_mesh(
    w: &LayerWriter,
    path: &str,
    label: &str,
    grid: &Grid,
    bed: &[f64],
    frames: &[Sampled],
    material: Option<&str>,
) -> Result<usize, UsdError> {
    let surfaces: Vec<(f64, strata_fluids::Surface)> = frames
        .iter()
        .map(|f| {
            let mut s = surface(grid, bed, &f.flow, &f.whiteness);
            // The water material samples st in metres, as the terrain's flat water has it.
            s.mesh.uvs = s.mesh.positions.iter().map(|p| Vec2::new(p.x, p.y)).collect();
            (f.code, s)
        })
        .collect();
    let samples: Vec<MeshSample> =
        surfaces.iter().map(|(t, s)| MeshSample { time: *t, mesh: &s.mesh, velocities: &s.velocities }).collect();
    w.mesh_samples(path, &samples)?;
    w.semantic_label(path, label)?;
    if let Some(m) = material {
        w.over(m)?;
        w.bind_material(path, m)?;
    }
    Ok(surfaces.iter().map(|(_, s)| s.mesh.triangles.len()).max().unwrap_or(0))
}

struct ParticleArrays {
    positions: Vec<Vec3>,
    widths: Vec<f32>,
    velocities: Vec<Vec3>,
    ids: Vec<i64>,
}

/// Foam and spray, one `Points` prim each, with stable ids.
pub fn whitewater(w: &LayerWriter, root: &str, frames: &[Sampled], widths: (f32, f32)) -> Result<usize, UsdError> {
    let mut most = 0;
    for (kind, name, width) in [(Kind::Foam, "Foam", widths.0), (Kind::Spray, "Spray", widths.1)] {
        let sets: Vec<ParticleArrays> = frames
            .iter()
            .map(|f| {
                let mine: Vec<_> = f.particles.iter().filter(|p| p.kind == kind).collect();
                most = most.max(mine.len());
                ParticleArrays {
                    positions: mine.iter().map(|p| p.position.as_vec3()).collect(),
                    widths: vec![width; mine.len()],
                    velocities: mine.iter().map(|p| p.velocity.as_vec3()).collect(),
                    ids: mine.iter().map(|p| p.id).collect(),
                }
            })
            .collect();
        let samples: Vec<PointsSample> = frames
            .iter()
            .zip(&sets)
            .map(|(f, s)| PointsSample {
                time: f.code,
                positions: &s.positions,
                widths: &s.widths,
                velocities: &s.velocities,
                ids: &s.ids,
            })
            .collect();
        // Blender's importer fails on a Points prim that never has a point.
        if sets.iter().all(|s| s.ids.is_empty()) {
            continue;
        }
        let path = format!("{root}/{name}");
        w.points(&path, &samples)?;
        w.semantic_label(&path, "whitewater")?;
    }
    Ok(most)
}

/// The terrain's flat water less the simulated rectangle: up to four rectangles around it.
pub fn still_water(w: &LayerWriter, path: &str, water: &TerrainWater, grid: &Grid) -> Result<(), UsdError> {
    let (lo, hi) = (Vec2::from(water.lo), Vec2::from(water.hi));
    let (a, b) = (grid.origin.as_vec2().clamp(lo, hi), grid.end().as_vec2().clamp(lo, hi));
    let pieces = [
        (lo, Vec2::new(a.x, hi.y)),
        (Vec2::new(b.x, lo.y), hi),
        (Vec2::new(a.x, lo.y), Vec2::new(b.x, a.y)),
        (Vec2::new(a.x, b.y), Vec2::new(b.x, hi.y)),
    ];
    let mut mesh = TriMesh::default();
    for (p, q) in pieces.into_iter().filter(|(p, q)| q.x > p.x && q.y > p.y) {
        let base = mesh.positions.len() as u32;
        for c in [p, Vec2::new(q.x, p.y), q, Vec2::new(p.x, q.y)] {
            mesh.positions.push(c.extend(water.level));
            mesh.uvs.push(c);
        }
        mesh.triangles.extend([[base, base + 1, base + 2], [base, base + 2, base + 3]]);
    }
    if mesh.triangles.is_empty() {
        return Ok(());
    }
    mesh.normals = vec![Vec3::Z; mesh.positions.len()];
    w.mesh(path, &mesh)?;
    w.semantic_label(path, "water")?;
    if let Some(m) = &water.material {
        w.over(m)?;
        w.bind_material(path, m)?;
    }
    Ok(())
}
