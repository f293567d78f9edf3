//! Waves on the terrain's water: a mesh of rings around the camera whose cells grow with
//! distance (a fixed angular size), displaced by the ocean tile at each frame. It replaces the
//! terrain's flat water (hidden in this layer), with the same material and class, so the
//! render and the ground truth see the same moving surface.

use glam::{Vec2, Vec3};
use rayon::prelude::*;
use strata_core::Seed;
use strata_mesh::TriMesh;
use strata_usd::{LayerWriter, StageCamera};
use strata_weather::{OceanSpectrum, OceanTile, Wind};

use strata_pipeline::paths::WATER_PATH;
use strata_pipeline::{Frames, TerrainWater};

use crate::OceanChoice;

pub const OCEAN_PATH: &str = "/World/Weather/Ocean";
/// The float primvar the water material whitens by (whitecaps where the surface folds).
pub const FOAM_PRIMVAR: &str = "foam";

/// The innermost ring's radius, m: cells start a few centimetres wide under the camera.
const INNER_RADIUS: f32 = 0.5;

/// The rest positions of the rings (xy) and the width of a cell at each vertex.
pub struct Rings {
    pub centre: Vec2,
    pub segments: usize,
    pub radii: Vec<f32>,
}

impl Rings {
    /// Rings from `INNER_RADIUS` out to `reach`, each wider by one cell (cells stay square),
    /// and a last ring at `outer` (the whole water, left flat).
    pub fn new(centre: Vec2, segments: usize, reach: f32, outer: f32) -> Rings {
        let growth = 1.0 + std::f32::consts::TAU / segments as f32;
        let mut radii = vec![INNER_RADIUS];
        while *radii.last().unwrap() < reach {
            radii.push(radii.last().unwrap() * growth);
        }
        if outer > *radii.last().unwrap() {
            radii.push(outer);
        }
        Rings { centre, segments, radii }
    }

    /// Vertex 0 is the centre; ring k's vertex s is 1 + k * segments + s.
    pub fn rest_positions(&self) -> Vec<Vec2> {
        let mut out = vec![self.centre];
        for &r in &self.radii {
            out.extend((0..self.segments).map(|s| {
                let a = std::f32::consts::TAU * s as f32 / self.segments as f32;
                self.centre + r * Vec2::new(libm::cosf(a), libm::sinf(a))
            }));
        }
        out
    }

    /// A cell's width at each vertex, m (the centre counts as the first ring).
    pub fn cell_sizes(&self) -> Vec<f32> {
        let arc = std::f32::consts::TAU / self.segments as f32;
        let mut out = vec![INNER_RADIUS * arc];
        for &r in &self.radii {
            out.extend(std::iter::repeat_n(r * arc, self.segments));
        }
        out
    }

    pub fn triangles(&self) -> Vec<[u32; 3]> {
        let n = self.segments as u32;
        let ring = |k: u32, s: u32| 1 + k * n + s % n;
        let mut out: Vec<[u32; 3]> = (0..n).map(|s| [0, ring(0, s), ring(0, s + 1)]).collect();
        for k in 0..self.radii.len() as u32 - 1 {
            for s in 0..n {
                let (a, b, c, d) = (ring(k, s), ring(k, s + 1), ring(k + 1, s), ring(k + 1, s + 1));
                out.push([a, c, d]);
                out.push([a, d, b]);
            }
        }
        out
    }
}

/// How much of the tile's displacement a cell of `cell` metres shows: all of it while cells
/// resolve the tile's grid, none once they are four grid steps wide (a mip level for waves).
pub fn fade(cell: f32, tile_step: f32) -> f32 {
    ((4.0 * tile_step - cell) / (3.0 * tile_step)).clamp(0.0, 1.0)
}

/// The displaced surface at one frame.
pub fn surface(rest: &[Vec2], fades: &[f32], tile: &OceanTile, level: f32) -> Vec<Vec3> {
    rest.par_iter()
        .zip(fades)
        .map(|(&p, &f)| {
            if f == 0.0 {
                return p.extend(level);
            }
            let d = tile.sample(p.x, p.y);
            Vec3::new(p.x + f * d.x, p.y + f * d.y, level + f * d.z)
        })
        .collect()
}

/// Foam (0..1) at each vertex: the tile's, faded with the displacement, so flat far water
/// has none.
pub fn foam(rest: &[Vec2], fades: &[f32], tile: &OceanTile) -> Vec<f32> {
    rest.par_iter().zip(fades).map(|(&p, &f)| if f == 0.0 { 0.0 } else { f * tile.foam_at(p.x, p.y) }).collect()
}

/// Authors the ocean mesh (points and normals sampled per frame) and hides the flat water.
/// Returns the vertex count.
pub fn author(
    w: &LayerWriter,
    choice: &OceanChoice,
    wind: &Wind,
    seed: Seed,
    camera: &StageCamera,
    water: &TerrainWater,
    frames: &Frames,
) -> Result<usize, String> {
    let choice = &choice.clamped();
    let spectrum = OceanSpectrum::new(&choice.params, wind, seed);
    let eye = camera.position().as_vec3().truncate();
    let corners = [water.lo, water.hi, [water.lo[0], water.hi[1]], [water.hi[0], water.lo[1]]];
    let outer = corners.iter().map(|c| Vec2::from(*c).distance(eye)).fold(0.0, f32::max);
    let segments = choice.segments as u32 as usize;
    let rings = Rings::new(eye, segments, (choice.view_distance as f32).min(outer), outer);
    let rest = rings.rest_positions();
    let step = spectrum.size() / spectrum.resolution() as f32;
    let fades: Vec<f32> = rings.cell_sizes().iter().map(|&c| fade(c, step)).collect();
    let triangles = rings.triangles();

    let mut samples = Vec::new();
    for &code in &frames.codes {
        let tile = spectrum.tile(frames.seconds(code));
        let mut mesh = TriMesh {
            positions: surface(&rest, &fades, &tile, water.level),
            triangles: triangles.clone(),
            attributes: vec![(FOAM_PRIMVAR.to_owned(), foam(&rest, &fades, &tile))],
            ..TriMesh::default()
        };
        mesh.compute_normals();
        samples.push((code, mesh));
    }
    let usd = |e: strata_usd::UsdError| e.to_string();
    let mut first = samples[0].1.clone();
    // The terrain's water material samples st in metres, as the flat water had it.
    first.uvs = rest.clone();
    w.mesh(OCEAN_PATH, &first).map_err(usd)?;
    if samples.len() > 1 {
        let rows: Vec<(f64, &TriMesh)> = samples.iter().map(|(t, m)| (*t, m)).collect();
        w.mesh_point_samples(OCEAN_PATH, &rows).map_err(usd)?;
    }
    w.semantic_label(OCEAN_PATH, "water").map_err(usd)?;
    if let Some(material) = &water.material {
        // The terrain layer defines the material; this layer only binds it.
        w.over(material).map_err(usd)?;
        w.bind_material(OCEAN_PATH, material).map_err(usd)?;
    }
    w.hide(WATER_PATH).map_err(usd)?;
    Ok(rest.len())
}

#[cfg(test)]
mod tests {
    use super::*;
    use strata_weather::OceanParams;

    #[test]
    fn the_surface_matches_the_spectrum_at_the_tiles_grid_points() {
        let wind = Wind { speed: 8.0, direction_deg: 30.0 };
        let spectrum = OceanSpectrum::new(&OceanParams::default(), &wind, Seed(3));
        let step = spectrum.size() / spectrum.resolution() as f32;
        let t = 1.25;
        let tile = spectrum.tile(t);
        let rest: Vec<Vec2> =
            (0..40).map(|k| Vec2::new((k % 8) as f32 * step * 3.0, (k / 8) as f32 * step * 5.0)).collect();
        let surface = surface(&rest, &vec![1.0; rest.len()], &tile, -2.0);
        let hs = spectrum.significant_wave_height();
        for (p, s) in rest.iter().zip(&surface) {
            let exact = spectrum.displacement_at(p.x, p.y, t);
            let expected = Vec3::new(p.x + exact.x, p.y + exact.y, -2.0 + exact.z);
            assert!(s.distance(expected) < 2e-3 * hs, "{s} against {expected} (Hs {hs})");
        }
        let flat = super::surface(&rest, &vec![0.0; rest.len()], &tile, -2.0);
        assert!(flat.iter().all(|p| p.z == -2.0), "a faded cell is the flat water");
    }

    #[test]
    fn foam_marks_the_folding_crests_and_fades_with_the_waves() {
        // A gale over a long fetch: crests fold somewhere on the tile.
        let wind = Wind { speed: 18.0, direction_deg: 0.0 };
        let spectrum = OceanSpectrum::new(&OceanParams::default(), &wind, Seed(5));
        let tile = spectrum.tile(0.0);
        let step = spectrum.size() / spectrum.resolution() as f32;
        let rest: Vec<Vec2> = (0..4096).map(|k| Vec2::new((k % 64) as f32, (k / 64) as f32) * step).collect();
        let full = foam(&rest, &vec![1.0; rest.len()], &tile);
        assert!(full.iter().all(|f| (0.0..=1.0).contains(f)), "foam is a share");
        let foaming = full.iter().filter(|&&f| f > 0.0).count();
        assert!(foaming > 0 && foaming < rest.len() / 2, "foam on some crests only: {foaming} of {}", rest.len());
        let faded = foam(&rest, &vec![0.0; rest.len()], &tile);
        assert!(faded.iter().all(|&f| f == 0.0), "flat far water has none");
    }

    #[test]
    fn rings_grow_by_one_cell_and_reach_the_whole_water() {
        let rings = Rings::new(Vec2::new(5.0, -3.0), 64, 100.0, 5000.0);
        let sizes = rings.cell_sizes();
        assert_eq!(rings.rest_positions().len(), sizes.len());
        assert_eq!(*rings.radii.last().unwrap(), 5000.0);
        for pair in rings.radii.windows(2).take(rings.radii.len() - 2) {
            let width = pair[0] * std::f32::consts::TAU / 64.0;
            assert!((pair[1] - pair[0] - width).abs() < 1e-3 * pair[1], "square cells: {pair:?}");
        }
        let mesh = TriMesh {
            positions: rings.rest_positions().iter().map(|p| p.extend(0.0)).collect(),
            triangles: rings.triangles(),
            ..TriMesh::default()
        };
        assert!(mesh.check().is_ok(), "{:?}", mesh.check());
        assert!((fade(0.1, 1.0) - 1.0).abs() < 1e-6 && fade(4.0, 1.0) == 0.0 && fade(2.5, 1.0) > 0.0);
    }
}
