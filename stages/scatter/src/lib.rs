//! The scatter stage: boulders by Poisson-disk sampling on the terrain surface as the stage
//! holds it, culled to what the cameras (and the shadows they see) need. Writes the instances
//! as a PointInstancer in `layers/scatter.usdc`, and each boulder variant that an instance
//! still uses as its own asset layer `assets/boulder_<i>.usdc`.

use std::collections::BTreeSet;

use glam::{Quat, Vec3};
use rand::RngExt;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use strata_assets::{BoulderParams, boulder};
use strata_core::preset::{Params, Visitor};
use strata_core::{Digest, Seed};
use strata_mesh::TriMesh;
use strata_pipeline::{Stage, StageContext, StageError, StageReport, provenance};
use strata_scatter::{SurfaceLocator, poisson_disk};
use strata_usd::{Instances, LayerWriter, PreviewMaterial, StageCamera, Value};

pub const BOULDERS_PATH: &str = "/World/Scatter/Boulders";
/// Boulders rest on the ground only (not on water or other terrain surfaces).
const GROUND_PATH: &str = "/World/Terrain/Ground";

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScatterParams {
    pub boulders: BoulderScatter,
}

impl Params for ScatterParams {
    fn visit(&self, v: &mut dyn Visitor) {
        v.section("boulders", &self.boulders);
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoulderScatter {
    pub min_distance: f64,
    pub keep_fraction: f64,
    pub radius_min: f64,
    pub radius_max: f64,
    pub sink: f64,
    pub max_tilt_deg: f64,
    pub variants: i64,
    pub cull_margin: f64,
    /// Boulders farther than this from every camera are left out (they would be a pixel or
    /// less), m.
    #[serde(default = "default_max_distance")]
    pub max_distance: f64,
    pub shape: BoulderParams,
}

fn default_max_distance() -> f64 {
    1500.0
}

impl Params for BoulderScatter {
    fn visit(&self, v: &mut dyn Visitor) {
        v.number("min_distance", self.min_distance, 0.2..=1000.0, "Poisson-disk spacing: no two boulders closer, m");
        v.number("keep_fraction", self.keep_fraction, 0.0..=1.0, "fraction of Poisson-disk points that get a boulder");
        v.number("radius_min", self.radius_min, 0.02..=100.0, "smallest boulder radius, m");
        v.number("radius_max", self.radius_max, 0.02..=100.0, "largest boulder radius (log-uniform between), m");
        v.rule("radius_max", self.radius_min <= self.radius_max, "radius_min <= radius_max");
        v.number("sink", self.sink, 0.0..=0.9, "fraction of a boulder's height sunk into the ground");
        v.number(
            "max_tilt_deg",
            self.max_tilt_deg,
            0.0..=90.0,
            "largest random tilt away from the ground normal, degrees",
        );
        v.integer("variants", self.variants, 1..=64, "number of distinct boulder shapes (prototypes)");
        v.number(
            "cull_margin",
            self.cull_margin,
            0.0..=1000.0,
            "boulders this far outside the view are kept (shadows), m",
        );
        v.number("max_distance", self.max_distance, 1.0..=100_000.0, "no boulders farther from every camera, m");
        v.section("shape", &self.shape);
    }
}

pub struct ScatterStage {
    pub params: ScatterParams,
}

#[derive(Serialize)]
pub struct ScatterInputs {
    params: ScatterParams,
    cameras: Vec<Vec<f64>>,
    /// Digest of the terrain geometry read from the stage.
    terrain: String,
    #[serde(skip)]
    views: Vec<StageCamera>,
    #[serde(skip)]
    ground: Vec<TriMesh>,
}

impl Stage for ScatterStage {
    type Inputs = ScatterInputs;

    fn name(&self) -> &'static str {
        "scatter"
    }

    fn version(&self) -> u32 {
        1
    }

    fn gather(&self, ctx: &StageContext) -> Result<ScatterInputs, StageError> {
        let stage = ctx.composed()?;
        let views = stage.cameras().map_err(|e| ctx.error(e))?;
        let ground: Vec<TriMesh> =
            stage.meshes(GROUND_PATH).map_err(|e| ctx.error(e))?.into_iter().map(|m| m.mesh).collect();
        if ground.is_empty() {
            return Err(ctx.error(format!("no ground mesh at {GROUND_PATH} to scatter on")));
        }
        Ok(ScatterInputs {
            params: self.params.clone(),
            cameras: views.iter().map(StageCamera::fingerprint).collect(),
            terrain: terrain_digest(&ground),
            views,
            ground,
        })
    }

    fn run(&self, inputs: ScatterInputs, ctx: &mut StageContext) -> Result<StageReport, StageError> {
        let p = &inputs.params.boulders;
        let seed = ctx.seed().child("boulders");
        let mut placed = place(p, seed, &inputs.ground, &inputs.views);

        // Only the variants an instance still uses are generated.
        let used: Vec<u32> = placed.iter().map(|b| b.variant).collect::<BTreeSet<_>>().into_iter().collect();
        let meshes: Vec<TriMesh> =
            used.par_iter().map(|&v| boulder(&p.shape, seed.child("variant").index(u64::from(v)))).collect();
        for (&variant, mesh) in used.iter().zip(&meshes) {
            let w = ctx.asset_writer(&asset_file(variant))?;
            write_boulder_asset(&w, mesh, p, seed.child("variant").index(u64::from(variant)))
                .and_then(|_| w.save().map(|_| ()))
                .map_err(|e| ctx.error(e))?;
        }

        let w = ctx.layer_writer()?;
        let usd = |e| ctx.error(e);
        w.define("/World", "Xform", None).map_err(usd)?;
        w.define("/World/Scatter", "Xform", None).map_err(usd)?;
        w.define(BOULDERS_PATH, "PointInstancer", Some("group")).map_err(usd)?;
        w.semantic_label(BOULDERS_PATH, "boulder").map_err(usd)?;
        provenance(&w, BOULDERS_PATH, "boulder_scatter", self.version(), seed, &inputs.params.boulders).map_err(usd)?;
        w.define(&format!("{BOULDERS_PATH}/Prototypes"), "Scope", None).map_err(usd)?;
        let mut prototypes = Vec::new();
        for &variant in &used {
            let proto = format!("{BOULDERS_PATH}/Prototypes/boulder_{variant}");
            w.define(&proto, "Xform", None).map_err(usd)?;
            // Relative to layers/scatter.usdc.
            w.reference(&proto, &format!("../{}", asset_file(variant)), false).map_err(usd)?;
            prototypes.push(proto);
        }
        placed.sort_by_key(|b| b.id);
        let instances = Instances {
            prototypes,
            proto_indices: placed.iter().map(|b| used.binary_search(&b.variant).expect("used") as i32).collect(),
            positions: placed.iter().map(|b| b.position).collect(),
            orientations: placed.iter().map(|b| b.orientation).collect(),
            scales: placed.iter().map(|b| b.scale).collect(),
            ids: placed.iter().map(|b| b.id).collect(),
            invisible_ids: Vec::new(),
        };
        w.point_instancer(BOULDERS_PATH, &instances).map_err(usd)?;
        w.save().map_err(usd)?;
        Ok(StageReport::default().with("boulders", placed.len()).with("variants", used.len()))
    }
}

fn asset_file(variant: u32) -> String {
    format!("assets/boulder_{variant}.usdc")
}

struct Placed {
    id: i64,
    variant: u32,
    position: Vec3,
    orientation: Quat,
    scale: Vec3,
}

/// Poisson-disk points over the terrain's extent, each kept by chance, dropped onto the
/// surface, culled to the views, and given its own variant, size and pose from its own seed.
fn place(p: &BoulderScatter, seed: Seed, ground: &[TriMesh], views: &[StageCamera]) -> Vec<Placed> {
    let mut out = Vec::new();
    for mesh in ground {
        let Some((lo, hi)) = mesh.bounds() else { continue };
        // Only the ground within reach of a camera: the terrain reaches to the horizon.
        let reach = p.max_distance as f32;
        let Some((near_lo, near_hi)) = views.iter().map(|c| c.position().as_vec3().truncate()).fold(None, |b, e| {
            let (l, h) = b.unwrap_or((e, e));
            Some((l.min(e), h.max(e)))
        }) else {
            continue;
        };
        let (lo, hi) = (lo.truncate().max(near_lo - reach), hi.truncate().min(near_hi + reach));
        if lo.x >= hi.x || lo.y >= hi.y {
            continue;
        }
        let locator = SurfaceLocator::within(mesh, lo, hi);
        for sample in poisson_disk(seed, p.min_distance as f32, lo, hi) {
            let mut rng = sample.seed.rng();
            if rng.random::<f64>() >= p.keep_fraction {
                continue;
            }
            let Some(hit) = locator.locate(sample.position) else { continue };
            let radius = (p.radius_min * libm::pow(p.radius_max / p.radius_min, rng.random::<f64>())) as f32;
            let at = hit.position.as_dvec3();
            let in_reach = views.iter().any(|c| c.position().distance(at) <= p.max_distance);
            let visible = in_reach && views.iter().any(|c| c.sees(at, p.cull_margin + f64::from(radius)));
            if !visible {
                continue;
            }
            let variant = rng.random_range(0..p.variants as u32);
            let spin = Quat::from_rotation_z(rng.random::<f32>() * std::f32::consts::TAU);
            let tilt_axis = Vec3::new(rng.random::<f32>() - 0.5, rng.random::<f32>() - 0.5, 0.0).normalize_or(Vec3::X);
            let tilt = Quat::from_axis_angle(tilt_axis, (p.max_tilt_deg as f32).to_radians() * rng.random::<f32>());
            // Stand on the ground's normal, then tilt and spin about it.
            let upright = Quat::from_rotation_arc(Vec3::Z, hit.normal);
            let sink = p.sink as f32 * radius;
            out.push(Placed {
                id: sample.id,
                variant,
                position: hit.position - hit.normal * sink,
                orientation: (upright * tilt * spin).normalize(),
                scale: Vec3::splat(radius),
            });
        }
    }
    out
}

fn write_boulder_asset(
    w: &LayerWriter,
    mesh: &TriMesh,
    p: &BoulderScatter,
    seed: Seed,
) -> Result<(), strata_usd::UsdError> {
    w.define("/Boulder", "Xform", Some("component"))?;
    w.set_default_prim("Boulder")?;
    w.semantic_label("/Boulder", "boulder")?;
    provenance(w, "/Boulder", "boulder", 1, seed, &p.shape)?;
    w.mesh("/Boulder/Mesh", mesh)?;
    w.define("/Boulder/Looks", "Scope", None)?;
    let stone = PreviewMaterial {
        diffuse: Vec3::new(0.32, 0.30, 0.28),
        roughness: 0.8,
        metallic: 0.0,
        color_primvar: Some("displayColor".into()),
    };
    w.preview_material("/Boulder/Looks/Stone", &stone)?;
    let family = [
        ("strata:material:family".to_owned(), Value::Token("stone".into())),
        ("strata:material:seed".to_owned(), Value::UInt64(seed.child("material").0)),
        ("strata:material:params:cavityMask".to_owned(), Value::Token("cavity".into())),
    ];
    w.apply_api("/Boulder/Looks/Stone", "StrataMaterialAPI", &family, &[])?;
    w.bind_material("/Boulder/Mesh", "/Boulder/Looks/Stone")
}

fn terrain_digest(ground: &[TriMesh]) -> String {
    let bytes: Vec<u8> = ground
        .iter()
        .flat_map(|m| {
            let points = m.positions.iter().flat_map(|p| p.to_array()).flat_map(f32::to_le_bytes);
            let tris = m.triangles.iter().flatten().flat_map(|i| i.to_le_bytes());
            points.chain(tris).collect::<Vec<_>>()
        })
        .collect();
    Digest::of_bytes(&bytes).to_hex()
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{DMat4, DVec3};

    fn camera() -> StageCamera {
        // At 2 m looking along +x (rotateX 90 then rotateZ -90).
        let to_world = DMat4::from_translation(DVec3::new(0.0, 0.0, 2.0))
            * DMat4::from_rotation_z(-std::f64::consts::FRAC_PI_2)
            * DMat4::from_rotation_x(std::f64::consts::FRAC_PI_2);
        StageCamera {
            path: "/cam".into(),
            to_world,
            focal_length_mm: 24.0,
            horizontal_aperture_mm: 36.0,
            vertical_aperture_mm: 20.25,
            near: 0.1,
            far: 500.0,
        }
    }

    fn params() -> BoulderScatter {
        BoulderScatter {
            min_distance: 3.0,
            keep_fraction: 1.0,
            radius_min: 0.2,
            radius_max: 1.0,
            sink: 0.1,
            max_tilt_deg: 10.0,
            variants: 3,
            cull_margin: 0.0,
            max_distance: 1500.0,
            shape: BoulderParams::default(),
        }
    }

    #[test]
    fn boulders_sit_on_the_ground_in_view() {
        let ground = strata_mesh::height_grid((-100.0, -100.0), (200.0, 200.0), (50, 50), |_, _| 0.0);
        let placed = place(&params(), Seed(5), &[ground], &[camera()]);
        assert!(placed.len() > 50, "{}", placed.len());
        for b in &placed {
            assert!(b.position.x > 0.0, "behind the camera: {:?}", b.position);
            assert!(b.position.z <= 0.0 && b.position.z > -0.11, "sunk by 10% of radius: {}", b.position.z);
            assert!(b.scale.x >= 0.2 && b.scale.x <= 1.0);
        }
        let again = place(
            &params(),
            Seed(5),
            &[strata_mesh::height_grid((-100.0, -100.0), (200.0, 200.0), (50, 50), |_, _| 0.0)],
            &[camera()],
        );
        assert_eq!(placed.iter().map(|b| b.id).collect::<Vec<_>>(), again.iter().map(|b| b.id).collect::<Vec<_>>());
    }

    #[test]
    fn cull_margin_keeps_more() {
        let ground = strata_mesh::height_grid((-100.0, -100.0), (200.0, 200.0), (50, 50), |_, _| 0.0);
        let tight = place(&params(), Seed(5), std::slice::from_ref(&ground), &[camera()]).len();
        let loose = place(&BoulderScatter { cull_margin: 20.0, ..params() }, Seed(5), &[ground], &[camera()]).len();
        assert!(loose > tight, "{loose} <= {tight}");
    }

    #[test]
    fn nothing_past_the_reach_of_every_camera() {
        let ground = strata_mesh::height_grid((-100.0, -100.0), (200.0, 200.0), (50, 50), |_, _| 0.0);
        let all = place(&params(), Seed(5), std::slice::from_ref(&ground), &[camera()]);
        let near = place(&BoulderScatter { max_distance: 40.0, ..params() }, Seed(5), &[ground], &[camera()]);
        let eye = camera().position().as_vec3();
        assert!(!near.is_empty() && near.len() < all.len(), "{} of {}", near.len(), all.len());
        assert!(near.iter().all(|b| b.position.distance(eye) <= 40.0));
        // The same boulders as without the limit, where both have them.
        assert!(near.iter().all(|b| all.iter().any(|a| a.id == b.id && a.position == b.position)));
    }
}
