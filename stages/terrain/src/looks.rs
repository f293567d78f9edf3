//! The terrain's materials: each vertex weighs a handful of regions (ground, slope, rock,
//! cliff, banded rock, sand, shore, snow, cave, sea bed) from the field's attributes and the
//! surface's slope; each region shows one library family (the preset may choose another and
//! set its parameters). The weights are vertex primvars that Strata's Cycles shader blends
//! by; the UsdPreviewSurface fallback binds each region's material to the faces where it
//! weighs most (GeomSubsets). Families with relief move the vertices themselves.

use std::collections::BTreeMap;

use glam::Vec3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_materials::{Material, find};
use strata_mesh::TriMesh;
use strata_sdf::{Attributes, Element};

/// Every region: its name and the family it shows unless the preset says otherwise.
pub const REGIONS: [(&str, &str); 10] = [
    ("ground", "soil"),
    ("slope", "dirt"),
    ("rock", "stone"),
    ("cliff", "mountain_rock"),
    ("banded", "sandstone"),
    ("sand", "sand"),
    ("shore", "wet_sand"),
    ("snow", "snow"),
    ("cave", "chunky_rock"),
    ("seabed", "mud"),
];
const N: usize = REGIONS.len();

fn region(name: &str) -> usize {
    REGIONS.iter().position(|(n, _)| *n == name).expect("a known region")
}

/// The preset's choices: `[terrain.materials.<region>]` with `family = "..."` and any of the
/// family's parameters. Checked when the preset is read.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "BTreeMap<String, toml::Table>", into = "BTreeMap<String, toml::Table>")]
pub struct TerrainMaterials(BTreeMap<String, toml::Table>);

impl TryFrom<BTreeMap<String, toml::Table>> for TerrainMaterials {
    type Error = String;

    fn try_from(map: BTreeMap<String, toml::Table>) -> Result<TerrainMaterials, String> {
        let choices = TerrainMaterials(map);
        for name in choices.0.keys() {
            if name != "water" && !REGIONS.iter().any(|(r, _)| r == name) {
                let known: Vec<&str> = REGIONS.iter().map(|(r, _)| *r).collect();
                return Err(format!("unknown terrain region `{name}` (known: {}, water)", known.join(", ")));
            }
        }
        choices.water(Seed(0))?;
        for (k, _) in REGIONS.iter().enumerate() {
            choices.material(k, Seed(0)).map_err(|e| format!("{}: {e}", REGIONS[k].0))?;
        }
        Ok(choices)
    }
}

impl From<TerrainMaterials> for BTreeMap<String, toml::Table> {
    fn from(m: TerrainMaterials) -> Self {
        m.0
    }
}

impl TerrainMaterials {
    /// Region `k`'s material, varied by `seed`.
    pub fn material(&self, k: usize, seed: Seed) -> Result<Material, String> {
        let (name, default) = REGIONS[k];
        let mut table = self.0.get(name).cloned().unwrap_or_default();
        let family = match table.remove("family") {
            None => default.to_owned(),
            Some(toml::Value::String(f)) => f,
            Some(other) => return Err(format!("`family` must be a family name, got {other}")),
        };
        Material::new(find(&family)?, &table, seed)
    }
}

impl TerrainMaterials {
    /// The water surface's material: `[terrain.materials.water]` if given, else `water`.
    pub fn water(&self, seed: Seed) -> Result<Material, String> {
        let mut table = self.0.get("water").cloned().unwrap_or_default();
        let family = match table.remove("family") {
            None => "water".to_owned(),
            Some(toml::Value::String(f)) => f,
            Some(other) => return Err(format!("water: `family` must be a family name, got {other}")),
        };
        Material::new(find(&family)?, &table, seed).map_err(|e| format!("water: {e}"))
    }
}

/// Region weights at a vertex, summing to 1.
pub fn weights(a: &Attributes, normal: Vec3, water_level: Option<f32>) -> [f32; N] {
    let flat = ((normal.z - 0.75) / 0.2).clamp(0.0, 1.0);
    let mut w = [0.0; N];
    let mut put = |name: &str, v: f32| w[region(name)] += v;
    match a.element {
        Element::Ground => {
            put("ground", flat);
            put("slope", 1.0 - flat);
        }
        // Gentle parts of mountains and islands hold soil; their steep faces are bare rock.
        Element::Mountains | Element::Landscape | Element::Islands | Element::Cliff => {
            put("ground", flat);
            put("cliff", 1.0 - flat);
        }
        Element::Rocks => put("rock", 1.0),
        Element::Dunes => put("sand", 1.0),
        Element::Cave => put("cave", 1.0),
        Element::ErodedRocks => put("banded", 1.0),
    }
    // Each later cover takes its share from all before it.
    let cover = |w: &mut [f32; N], name: &str, t: f32| {
        let t = t.clamp(0.0, 1.0);
        w.iter_mut().for_each(|x| *x *= 1.0 - t);
        w[region(name)] += t;
    };
    cover(&mut w, "sand", a.beach);
    if let Some(level) = water_level {
        // Wet within a metre of the water, on the beach and the shore below it.
        let wet = 1.0 - ((a.altitude - level - 0.2) / 0.8).clamp(0.0, 1.0);
        cover(&mut w, "shore", wet * a.beach.max(a.under_water));
    }
    cover(&mut w, "seabed", a.under_water);
    cover(&mut w, "snow", a.snow);
    w
}

/// The regions' materials and per-vertex weights for a mesh.
pub struct TerrainLooks {
    /// (region index, material) for every region some vertex weighs.
    pub used: Vec<(usize, Material)>,
    /// Per used region, per vertex.
    pub weights: Vec<Vec<f32>>,
}

pub fn assign(
    choices: &TerrainMaterials,
    attrs: &[Attributes],
    normals: &[Vec3],
    water_level: Option<f32>,
    seed: Seed,
) -> Result<TerrainLooks, String> {
    let all: Vec<[f32; N]> = attrs.par_iter().zip(normals).map(|(a, n)| weights(a, *n, water_level)).collect();
    let mut used = Vec::new();
    let mut columns = Vec::new();
    for k in 0..N {
        if all.iter().any(|w| w[k] > 0.01) {
            used.push((k, choices.material(k, seed.child(REGIONS[k].0))?));
            columns.push(all.iter().map(|w| w[k]).collect());
        }
    }
    Ok(TerrainLooks { used, weights: columns })
}

impl TerrainLooks {
    /// Moves each vertex along its normal by the weighted relief of the families that have
    /// one. Relief finer than the mesh can carry is faded out where edges grow past a few
    /// centimetres (far from the camera, the coarse surround, the horizon), like a texture's
    /// mip levels; the mesh and therefore render and ground truth agree wherever it lands.
    /// Returns the largest displacement (m) and, per used region that displaces, its relief
    /// at every vertex before fading: the primvar its colours follow in Cycles.
    pub fn displace(&self, mesh: &mut TriMesh) -> (f32, Vec<Option<Vec<f32>>>) {
        let spacing = edge_lengths(mesh);
        let relief: Vec<Option<Vec<f32>>> = self
            .used
            .iter()
            .zip(&self.weights)
            .map(|((_, m), w)| {
                m.family.displaces().then(|| {
                    (0..mesh.positions.len())
                        .into_par_iter()
                        .map(|i| if w[i] > 0.01 { m.displacement(mesh.positions[i], mesh.normals[i].z) } else { 0.0 })
                        .collect()
                })
            })
            .collect();
        let moved: Vec<f32> = (0..mesh.positions.len())
            .into_par_iter()
            .map(|i| {
                // Relief shows only where vertices sample it finely: sand ripples are 12 cm
                // long, and vertices further apart than a third of that would alias them.
                let fade = ((0.06 - spacing[i]) / 0.04).clamp(0.0, 1.0);
                let d: f32 =
                    relief.iter().zip(&self.weights).filter_map(|(r, w)| r.as_ref().map(|r| w[i] * r[i])).sum();
                d * fade * fade * (3.0 - 2.0 * fade)
            })
            .collect();
        for ((p, n), d) in mesh.positions.iter_mut().zip(&mesh.normals).zip(&moved) {
            *p += *n * *d;
        }
        (moved.iter().fold(0.0, |a, d| a.max(d.abs())), relief)
    }

    /// displayColor: the weighted mean albedo of the regions' materials.
    pub fn display_colors(&self, vertices: usize) -> Vec<Vec3> {
        let means: Vec<Vec3> = self.used.iter().map(|(_, m)| m.mean_color()).collect();
        (0..vertices).map(|i| self.weights.iter().zip(&means).map(|(w, c)| *c * w[i]).sum()).collect()
    }

    /// Faces per used region: those where it weighs most (summed over the face's corners).
    pub fn faces(&self, mesh: &TriMesh) -> Vec<Vec<i32>> {
        let mut out = vec![Vec::new(); self.used.len()];
        for (f, t) in mesh.triangles.iter().enumerate() {
            let weigh = |r: usize| t.iter().map(|&v| self.weights[r][v as usize]).sum::<f32>();
            let best = (0..self.used.len()).max_by(|&a, &b| weigh(a).total_cmp(&weigh(b))).unwrap_or(0);
            out[best].push(f as i32);
        }
        out
    }
}

/// Mean length of the edges at each vertex.
fn edge_lengths(mesh: &TriMesh) -> Vec<f32> {
    let mut sum = vec![0.0f32; mesh.positions.len()];
    let mut count = vec![0u32; mesh.positions.len()];
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (t[k] as usize, t[(k + 1) % 3] as usize);
            let l = mesh.positions[a].distance(mesh.positions[b]);
            sum[a] += l;
            sum[b] += l;
            count[a] += 1;
            count[b] += 1;
        }
    }
    sum.iter().zip(&count).map(|(s, &c)| if c == 0 { f32::MAX } else { s / c as f32 }).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn attrs(element: Element) -> Attributes {
        Attributes { element, cave: 0.0, under_water: 0.0, altitude: 10.0, snow: 0.0, snow_depth: 0.0, beach: 0.0 }
    }

    fn main_region(w: &[f32; N]) -> &'static str {
        let k = (0..N).max_by(|&a, &b| w[a].total_cmp(&w[b])).unwrap();
        REGIONS[k].0
    }

    #[test]
    fn regions_follow_slope_snow_and_the_waters_edge() {
        let (flat, wall) = (Vec3::Z, Vec3::new(1.0, 0.0, 0.1).normalize());
        let mountain = attrs(Element::Mountains);
        assert_eq!(main_region(&weights(&mountain, wall, None)), "cliff");
        assert_eq!(main_region(&weights(&mountain, flat, None)), "ground");
        assert_eq!(main_region(&weights(&Attributes { snow: 0.9, ..mountain }, flat, None)), "snow");
        assert_eq!(main_region(&weights(&attrs(Element::ErodedRocks), wall, None)), "banded");
        let beach = Attributes { beach: 1.0, altitude: 2.5, ..attrs(Element::Ground) };
        assert_eq!(main_region(&weights(&beach, flat, Some(0.0))), "sand");
        let edge = Attributes { altitude: 0.1, ..beach };
        assert_eq!(main_region(&weights(&edge, flat, Some(0.0))), "shore");
        for w in [weights(&edge, flat, Some(0.0)), weights(&mountain, wall, None)] {
            assert!((w.iter().sum::<f32>() - 1.0).abs() < 1e-5);
        }
    }

    #[test]
    fn presets_name_known_regions_families_and_parameters() {
        let ok: BTreeMap<String, toml::Table> =
            toml::from_str("[ground]\nfamily = \"cracked_ground\"\nplate_size = 0.5").unwrap();
        let m = TerrainMaterials::try_from(ok).unwrap();
        assert_eq!(m.material(region("ground"), Seed(1)).unwrap().family.name, "cracked_ground");
        for (bad, says) in [
            ("[grond]\nfamily = \"soil\"", "unknown terrain region `grond`"),
            ("[ground]\nfamily = \"soyl\"", "ground: unknown material family `soyl`"),
            ("[ground]\nplate_size = 0.5", "unknown parameter `plate_size` of material family `soil`"),
        ] {
            let map: BTreeMap<String, toml::Table> = toml::from_str(bad).unwrap();
            let e = TerrainMaterials::try_from(map).unwrap_err();
            assert!(e.contains(says), "{bad}: {e}");
        }
    }
}
