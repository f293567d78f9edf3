//! Reading a composed stage: cameras, render settings and world-space geometry at render
//! purpose. Instancers come back as prototypes plus instance transforms, never flattened.

use std::path::{Path, PathBuf};

use glam::{DMat4, Mat4, Vec3};
use numpy::{PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use strata_mesh::TriMesh;

use crate::bridge;
use crate::env::{UsdError, with_module};

/// A camera as the composed stage says, lengths back in millimetres.
#[derive(Clone, Debug, PartialEq)]
pub struct StageCamera {
    pub path: String,
    /// Camera-to-world (column-vector convention); the camera looks down its local -Z.
    pub to_world: DMat4,
    pub focal_length_mm: f64,
    pub horizontal_aperture_mm: f64,
    pub vertical_aperture_mm: f64,
    pub near: f64,
    pub far: f64,
}

impl StageCamera {
    /// Horizontal field of view in radians.
    pub fn horizontal_fov(&self) -> f64 {
        2.0 * libm::atan(0.5 * self.horizontal_aperture_mm / self.focal_length_mm)
    }

    pub fn position(&self) -> glam::DVec3 {
        self.to_world.w_axis.truncate()
    }

    /// Unit view direction in world space.
    pub fn forward(&self) -> glam::DVec3 {
        (-self.to_world.z_axis.truncate()).normalize()
    }

    /// Every number that defines the camera, in a fixed order (for input digests).
    pub fn fingerprint(&self) -> Vec<f64> {
        let mut v = self.to_world.to_cols_array().to_vec();
        v.extend([self.focal_length_mm, self.horizontal_aperture_mm, self.vertical_aperture_mm, self.near, self.far]);
        v
    }
}

#[derive(Clone, Debug, PartialEq, FromPyObject)]
pub struct RenderResolution {
    pub camera: String,
    pub width: u32,
    pub height: u32,
    /// The camera of each render product the settings list, in their order (a stereo rig:
    /// the main camera, then its partner); empty when the settings list no products.
    pub product_cameras: Vec<String>,
}

/// A mesh with its points in world space.
#[derive(Clone, Debug)]
pub struct WorldMesh {
    pub path: String,
    pub mesh: TriMesh,
    /// UsdSemantics `class` label of the prim or its nearest labelled ancestor ("" if none).
    pub class: String,
    /// `strata:generator:name` of the prim or its nearest ancestor ("" if none).
    pub generator: String,
}

/// A mesh that UsdSkel skins, with everything skinning needs at one time code; Rust does the
/// rest ([`SkinnedMesh::posed`]).
#[derive(Clone, Debug)]
pub struct SkinnedMesh {
    pub path: String,
    /// Rest points in the mesh's own space, the faces fan-triangulated, and the authored
    /// vertex normals (empty when there are none).
    pub rest: TriMesh,
    /// Indices into the skeleton's joints (a mesh's own `skel:joints` order already mapped).
    pub influences: strata_mesh::skin::Influences,
    /// Mesh space to skeleton space at bind time (column-vector convention).
    pub geom_bind: DMat4,
    pub skeleton: SkelBinding,
    /// Each joint's animated joint-local transform at the time code; `None` where the
    /// animation does not name the joint (it keeps its rest transform) or there is none.
    pub pose: Vec<Option<strata_mesh::skin::JointTrs>>,
    /// The skeleton's local-to-world at the time code: skinned points are in skeleton space.
    pub skel_to_world: DMat4,
    pub class: String,
    pub generator: String,
}

/// A skeleton as a skinned mesh sees it (column-vector matrices).
#[derive(Clone, Debug)]
pub struct SkelBinding {
    pub path: String,
    pub joints: Vec<String>,
    /// Each joint's parent, always an earlier joint (`None` for a root).
    pub parents: Vec<Option<usize>>,
    /// Joint to skeleton space at bind time.
    pub bind: Vec<DMat4>,
    /// Joint to parent space at rest.
    pub rest: Vec<DMat4>,
}

impl SkinnedMesh {
    /// Joint-local transforms at the time code: the animation's, else the rest transform.
    pub fn local_transforms(&self) -> Vec<DMat4> {
        self.pose.iter().zip(&self.skeleton.rest).map(|(p, rest)| p.map_or(*rest, |p| p.matrix())).collect()
    }

    /// The skinning transforms at the time code, premultiplied by the skeleton's
    /// local-to-world: what carries a bound point to the world.
    pub fn world_skinning_transforms(&self) -> Vec<DMat4> {
        let world = strata_mesh::skin::forward_kinematics(&self.skeleton.parents, &self.local_transforms());
        strata_mesh::skin::skinning_transforms(&world, &self.skeleton.bind)
            .into_iter()
            .map(|x| self.skel_to_world * x)
            .collect()
    }

    /// The mesh posed at the time code in world space (f64 points), through linear blend
    /// skinning: its triangles stay the rest mesh's, triangle for triangle.
    pub fn posed(&self) -> Vec<glam::DVec3> {
        let xforms = self.world_skinning_transforms();
        strata_mesh::skin::skin_points(&self.rest.positions, self.geom_bind, &self.influences, &xforms)
    }

    /// The authored vertex normals posed in world space (empty when none are authored).
    pub fn posed_normals(&self) -> Vec<Vec3> {
        let xforms = self.world_skinning_transforms();
        strata_mesh::skin::skin_normals(&self.rest.normals, self.geom_bind, &self.influences, &xforms)
    }
}

/// An implicit sphere, kept exact for ground truth.
#[derive(Clone, Debug)]
pub struct SphereGeometry {
    pub path: String,
    pub to_world: DMat4,
    pub radius: f64,
    pub class: String,
    pub generator: String,
}

/// A PointInstancer: each prototype's meshes in prototype space, and the visible instances.
#[derive(Clone, Debug)]
pub struct InstancerGeometry {
    pub path: String,
    pub prototypes: Vec<(String, Vec<TriMesh>)>,
    pub proto_indices: Vec<i32>,
    /// Instance-to-world transforms (column-vector convention).
    pub transforms: Vec<Mat4>,
    pub ids: Vec<i64>,
    pub class: String,
    pub generator: String,
}

/// Water as a medium below its surface (the terrain's `strata:water:*`).
#[derive(Clone, Debug, PartialEq, FromPyObject)]
pub struct WaterMedium {
    pub path: String,
    /// Height of the surface, m: the medium fills everything below it.
    pub level: f64,
    /// Per channel (red, green, blue), 1/m.
    pub absorption: [f64; 3],
    pub scattering: [f64; 3],
}

/// Particles: positions in world space, diameters, stable ids.
#[derive(Clone, Debug)]
pub struct PointsGeometry {
    pub path: String,
    pub positions: Vec<Vec3>,
    pub widths: Vec<f32>,
    pub ids: Vec<i64>,
    pub class: String,
}

/// A volume: its fields (OpenVDB files) and the `strata:volume:*` medium parameters.
#[derive(Clone, Debug)]
pub struct VolumeGeometry {
    pub path: String,
    /// Local-to-world (column-vector convention); grids hold their own index-to-local map.
    pub to_world: DMat4,
    pub fields: Vec<VolumeField>,
    pub class: String,
    pub params: std::collections::BTreeMap<String, f64>,
}

#[derive(Clone, Debug, FromPyObject)]
pub struct VolumeField {
    /// The field's name on the Volume (`density`).
    pub name: String,
    /// The resolved file path ("" if it does not resolve).
    pub file: PathBuf,
    /// The grid's name inside the file.
    pub grid: String,
}

pub struct ComposedStage {
    obj: Py<PyAny>,
    label: PathBuf,
}

impl ComposedStage {
    /// Opens a scene's root layer with everything it composes. A layer of the stack that does
    /// not open or resolve is an error naming it ([`crate::check_stack`]), never a stage
    /// composed without it.
    pub fn open(path: &Path) -> Result<ComposedStage, UsdError> {
        if !path.is_file() {
            return Err(UsdError::io(path, "no such layer"));
        }
        with_module(|_, m| {
            let obj = bridge::OPEN_STAGE.call(m, (path.display().to_string(),))?;
            Ok(ComposedStage { obj: obj.unbind(), label: path.to_owned() })
        })
    }

    /// Composes the given layer files (strongest first) without writing a root layer: what a
    /// stage sees of the stages that ran before it. Checked as [`ComposedStage::open`] is.
    pub fn open_stack(layers: &[PathBuf]) -> Result<ComposedStage, UsdError> {
        let paths: Vec<String> = layers.iter().map(|p| p.display().to_string()).collect();
        with_module(|_, m| {
            let obj = bridge::OPEN_STACK.call(m, (paths,))?;
            Ok(ComposedStage { obj: obj.unbind(), label: PathBuf::from("<stack>") })
        })
    }

    pub fn label(&self) -> &Path {
        &self.label
    }

    pub fn cameras(&self) -> Result<Vec<StageCamera>, UsdError> {
        self.cameras_at(None)
    }

    /// Cameras at a time code (`None`: the default, un-animated values).
    pub fn cameras_at(&self, time: Option<f64>) -> Result<Vec<StageCamera>, UsdError> {
        with_module(|py, m| {
            let records: Vec<CameraRecord> = bridge::CAMERAS.call(m, (self.obj.bind(py), time))?.extract()?;
            Ok(records
                .into_iter()
                .map(|c| StageCamera {
                    path: c.path,
                    // USD's row-major, row-vector matrix read as columns is the column-vector matrix.
                    to_world: DMat4::from_cols_slice(&c.to_world),
                    focal_length_mm: c.focal_length_mm,
                    horizontal_aperture_mm: c.horizontal_aperture_mm,
                    vertical_aperture_mm: c.vertical_aperture_mm,
                    near: c.near,
                    far: c.far,
                })
                .collect())
        })
    }

    /// The world-space origin of the xformable prim at `path` at `time`, `None` without one.
    pub fn world_position_at(&self, path: &str, time: Option<f64>) -> Result<Option<glam::DVec3>, UsdError> {
        with_module(|py, m| {
            let found: Option<[f64; 3]> = bridge::WORLD_POSITION.call(m, (self.obj.bind(py), path, time))?.extract()?;
            Ok(found.map(glam::DVec3::from_array))
        })
    }

    pub fn render_resolution(&self) -> Result<Option<RenderResolution>, UsdError> {
        with_module(|py, m| Ok(bridge::RENDER_RESOLUTION.call(m, (self.obj.bind(py),))?.extract()?))
    }

    /// Whether any attribute on the stage has time samples (may vary over time).
    /// The material bound to the prim at `path` (full purpose), if any.
    pub fn bound_material(&self, path: &str) -> Result<Option<String>, UsdError> {
        with_module(|py, m| Ok(bridge::BOUND_MATERIAL.call(m, (self.obj.bind(py), path))?.extract()?))
    }

    pub fn is_animated(&self) -> Result<bool, UsdError> {
        with_module(|py, m| Ok(bridge::IS_ANIMATED.call(m, (self.obj.bind(py),))?.extract()?))
    }

    /// The start and end time codes the stage declares (`(1, 1)` when it declares none).
    pub fn time_range(&self) -> Result<(f64, f64), UsdError> {
        with_module(|py, m| {
            let range: TimeRangeRecord = bridge::TIME_RANGE.call(m, (self.obj.bind(py),))?.extract()?;
            Ok((range.start, range.end))
        })
    }

    /// Meshes under `root` at render purpose, in world space (instancer prototypes excluded).
    pub fn meshes(&self, root: &str) -> Result<Vec<WorldMesh>, UsdError> {
        self.meshes_at(root, None)
    }

    /// Meshes and tessellated implicit shapes (not spheres) at a time code.
    pub fn meshes_at(&self, root: &str, time: Option<f64>) -> Result<Vec<WorldMesh>, UsdError> {
        with_module(|py, m| {
            let records: Vec<WorldMeshRecord<'_>> =
                bridge::MESHES.call(m, (self.obj.bind(py), root, time))?.extract()?;
            records
                .into_iter()
                .map(|r| {
                    let mesh = mesh_from_arrays(&r.points, &r.triangles)?;
                    Ok(WorldMesh { path: r.path, mesh, class: r.semantic_class, generator: r.generator })
                })
                .collect()
        })
    }

    /// World-space velocities of the meshes under `root` that author `velocities`, one per
    /// point, in metres per time code (a liquid surface whose points stay while its water
    /// moves): (path, velocities).
    pub fn mesh_velocities_at(&self, root: &str, time: Option<f64>) -> Result<Vec<(String, Vec<Vec3>)>, UsdError> {
        with_module(|py, m| {
            let records: Vec<MeshVelocitiesRecord<'_>> =
                bridge::MESH_VELOCITIES.call(m, (self.obj.bind(py), root, time))?.extract()?;
            Ok(records.into_iter().map(|r| (r.path, vec3_rows(&r.velocities))).collect())
        })
    }

    /// Meshes under `root` that UsdSkel skins, at a time code (never also in [`Self::meshes_at`]).
    /// A mesh bound to a missing skeleton, a joint index out of range or an animation whose
    /// channels do not match its joints is an error naming the prim.
    pub fn skinned_meshes_at(&self, root: &str, time: Option<f64>) -> Result<Vec<SkinnedMesh>, UsdError> {
        with_module(|py, m| {
            let records: Vec<SkinnedMeshRecord<'_>> =
                bridge::SKINNED_MESHES.call(m, (self.obj.bind(py), root, time))?.extract()?;
            records.into_iter().map(skinned_from_record).collect()
        })
    }

    /// Implicit spheres at a time code.
    pub fn spheres_at(&self, root: &str, time: Option<f64>) -> Result<Vec<SphereGeometry>, UsdError> {
        with_module(|py, m| {
            let records: Vec<SphereRecord> = bridge::SPHERES.call(m, (self.obj.bind(py), root, time))?.extract()?;
            Ok(records
                .into_iter()
                .map(|s| SphereGeometry {
                    path: s.path,
                    to_world: DMat4::from_cols_slice(&s.to_world),
                    radius: s.radius,
                    class: s.semantic_class,
                    generator: s.generator,
                })
                .collect())
        })
    }

    /// Particles at a time code, in world space: `UsdGeom.Points`, and the weather's
    /// precipitation instancers (windy leaves) as their centres and sizes.
    pub fn points_at(&self, root: &str, time: Option<f64>) -> Result<Vec<PointsGeometry>, UsdError> {
        with_module(|py, m| {
            let records: Vec<PointsRecord<'_>> =
                bridge::READ_POINTS.call(m, (self.obj.bind(py), root, time))?.extract()?;
            Ok(records
                .into_iter()
                .map(|p| PointsGeometry {
                    path: p.path,
                    positions: vec3_rows(&p.positions),
                    widths: p.widths.as_array().to_vec(),
                    ids: p.ids.as_array().to_vec(),
                    class: p.semantic_class,
                })
                .collect())
        })
    }

    /// Volumes (`UsdVol.Volume`) at a time code: their fields' files and Strata's medium
    /// parameters.
    pub fn volumes_at(&self, root: &str, time: Option<f64>) -> Result<Vec<VolumeGeometry>, UsdError> {
        with_module(|py, m| {
            let records: Vec<VolumeRecord> = bridge::VOLUMES.call(m, (self.obj.bind(py), root, time))?.extract()?;
            Ok(records
                .into_iter()
                .map(|v| VolumeGeometry {
                    path: v.path,
                    to_world: DMat4::from_cols_slice(&v.to_world),
                    fields: v.fields,
                    class: v.semantic_class,
                    params: v.params,
                })
                .collect())
        })
    }

    /// Height fog (`strata:fog:*` on any prim): (path, density at the base 1/m, falloff
    /// height m, base altitude m).
    pub fn fogs(&self, root: &str) -> Result<Vec<(String, f64, f64, f64)>, UsdError> {
        with_module(|py, m| {
            let records: Vec<FogRecord> = bridge::FOGS.call(m, (self.obj.bind(py), root))?.extract()?;
            Ok(records.into_iter().map(|f| (f.path, f.density, f.falloff_height, f.base_altitude)).collect())
        })
    }

    /// Water media (`strata:water:*` on any prim, shown or not): (path, surface level m,
    /// absorption and scattering per channel 1/m).
    pub fn waters(&self, root: &str) -> Result<Vec<WaterMedium>, UsdError> {
        with_module(|py, m| Ok(bridge::WATERS.call(m, (self.obj.bind(py), root))?.extract()?))
    }

    pub fn instancers(&self, root: &str) -> Result<Vec<InstancerGeometry>, UsdError> {
        self.instancers_at(root, None)
    }

    /// Instancers at `time`, without the weather's precipitation (windy leaves), which are
    /// particles: `precipitation_instancers_at` has them.
    pub fn instancers_at(&self, root: &str, time: Option<f64>) -> Result<Vec<InstancerGeometry>, UsdError> {
        self.instancers_where(root, time, false)
    }

    /// Only the precipitation instancers (windy leaves), as surfaces.
    pub fn precipitation_instancers_at(
        &self,
        root: &str,
        time: Option<f64>,
    ) -> Result<Vec<InstancerGeometry>, UsdError> {
        self.instancers_where(root, time, true)
    }

    fn instancers_where(
        &self,
        root: &str,
        time: Option<f64>,
        precipitation: bool,
    ) -> Result<Vec<InstancerGeometry>, UsdError> {
        with_module(|py, m| {
            let records: Vec<InstancerRecord<'_>> =
                bridge::INSTANCERS.call(m, (self.obj.bind(py), root, time, precipitation))?.extract()?;
            let mut out = Vec::new();
            for r in records {
                let prototypes = r
                    .prototypes
                    .into_iter()
                    .map(|p| {
                        let meshes = p
                            .parts
                            .iter()
                            .map(|part| mesh_from_arrays(&part.points, &part.triangles))
                            .collect::<PyResult<_>>()?;
                        Ok((p.path, meshes))
                    })
                    .collect::<PyResult<Vec<_>>>()?;
                let transforms = r
                    .transforms
                    .as_array()
                    .rows()
                    .into_iter()
                    .map(|row| DMat4::from_cols_slice(row.as_slice().expect("contiguous")).as_mat4())
                    .collect();
                out.push(InstancerGeometry {
                    path: r.path,
                    prototypes,
                    proto_indices: r.proto_indices.as_array().to_vec(),
                    transforms,
                    ids: r.ids.as_array().to_vec(),
                    class: r.semantic_class,
                    generator: r.generator,
                });
            }
            Ok(out)
        })
    }
}

// The records `strata_usd.read` returns (python/strata_usd/read.py), read by field name.

#[derive(FromPyObject)]
struct CameraRecord {
    path: String,
    to_world: Vec<f64>,
    focal_length_mm: f64,
    horizontal_aperture_mm: f64,
    vertical_aperture_mm: f64,
    near: f64,
    far: f64,
}

#[derive(FromPyObject)]
struct TimeRangeRecord {
    start: f64,
    end: f64,
}

#[derive(FromPyObject)]
struct WorldMeshRecord<'py> {
    path: String,
    points: Bound<'py, PyAny>,
    triangles: Bound<'py, PyAny>,
    semantic_class: String,
    generator: String,
}

#[derive(FromPyObject)]
struct MeshVelocitiesRecord<'py> {
    path: String,
    velocities: PyReadonlyArray2<'py, f32>,
}

#[derive(FromPyObject)]
struct SkinnedMeshRecord<'py> {
    path: String,
    points: Bound<'py, PyAny>,
    triangles: Bound<'py, PyAny>,
    normals: Option<PyReadonlyArray2<'py, f32>>,
    joint_indices: PyReadonlyArray1<'py, i32>,
    joint_weights: PyReadonlyArray1<'py, f32>,
    influences_per_point: usize,
    geom_bind: Vec<f64>,
    skeleton: String,
    joints: Vec<String>,
    parents: Vec<i32>,
    bind: PyReadonlyArray2<'py, f64>,
    rest: PyReadonlyArray2<'py, f64>,
    animated: PyReadonlyArray1<'py, bool>,
    translations: PyReadonlyArray2<'py, f32>,
    rotations: PyReadonlyArray2<'py, f32>,
    scales: PyReadonlyArray2<'py, f32>,
    skel_to_world: Vec<f64>,
    semantic_class: String,
    generator: String,
}

#[derive(FromPyObject)]
struct SphereRecord {
    path: String,
    to_world: Vec<f64>,
    radius: f64,
    semantic_class: String,
    generator: String,
}

#[derive(FromPyObject)]
struct PointsRecord<'py> {
    path: String,
    positions: PyReadonlyArray2<'py, f32>,
    widths: PyReadonlyArray1<'py, f32>,
    ids: PyReadonlyArray1<'py, i64>,
    semantic_class: String,
}

#[derive(FromPyObject)]
struct VolumeRecord {
    path: String,
    to_world: Vec<f64>,
    fields: Vec<VolumeField>,
    semantic_class: String,
    params: std::collections::BTreeMap<String, f64>,
}

#[derive(FromPyObject)]
struct FogRecord {
    path: String,
    density: f64,
    falloff_height: f64,
    base_altitude: f64,
}

#[derive(FromPyObject)]
struct MeshPartRecord<'py> {
    points: Bound<'py, PyAny>,
    triangles: Bound<'py, PyAny>,
}

#[derive(FromPyObject)]
struct PrototypeRecord<'py> {
    path: String,
    parts: Vec<MeshPartRecord<'py>>,
}

#[derive(FromPyObject)]
struct InstancerRecord<'py> {
    path: String,
    prototypes: Vec<PrototypeRecord<'py>>,
    proto_indices: PyReadonlyArray1<'py, i32>,
    transforms: PyReadonlyArray2<'py, f64>,
    ids: PyReadonlyArray1<'py, i64>,
    semantic_class: String,
    generator: String,
}

/// The rows of an (n, 3) array as vectors.
fn vec3_rows(a: &PyReadonlyArray2<'_, f32>) -> Vec<Vec3> {
    a.as_array().rows().into_iter().map(|r| Vec3::new(r[0], r[1], r[2])).collect()
}

fn skinned_from_record(r: SkinnedMeshRecord<'_>) -> Result<SkinnedMesh, UsdError> {
    let path = r.path;
    let mut rest_mesh = mesh_from_arrays(&r.points, &r.triangles)?;
    if let Some(n) = &r.normals {
        rest_mesh.normals = vec3_rows(n);
    }
    let matrices = |a: &PyReadonlyArray2<'_, f64>| -> Vec<DMat4> {
        a.as_array().rows().into_iter().map(|r| DMat4::from_cols_slice(&r.to_vec())).collect()
    };
    let influences = strata_mesh::skin::Influences {
        per_point: r.influences_per_point,
        joints: r.joint_indices.as_array().iter().map(|&j| j as u32).collect(),
        weights: r.joint_weights.as_array().to_vec(),
    };
    let (skel_path, joints) = (r.skeleton, r.joints);
    let parents: Vec<Option<usize>> = r.parents.iter().map(|&p| usize::try_from(p).ok()).collect();
    let invalid = |e: String| UsdError::Invalid(format!("mesh {path}: {e}"));
    influences.check(rest_mesh.positions.len(), joints.len()).map_err(invalid)?;
    strata_mesh::skin::check_parents(&parents).map_err(|e| UsdError::Invalid(format!("skeleton {skel_path}: {e}")))?;
    let (t, q, s) = (r.translations.as_array(), r.rotations.as_array(), r.scales.as_array());
    let pose = r
        .animated
        .as_array()
        .iter()
        .enumerate()
        .map(|(j, &a)| {
            a.then(|| strata_mesh::skin::JointTrs {
                translation: Vec3::new(t[[j, 0]], t[[j, 1]], t[[j, 2]]),
                rotation: glam::Quat::from_xyzw(q[[j, 0]], q[[j, 1]], q[[j, 2]], q[[j, 3]]),
                scale: Vec3::new(s[[j, 0]], s[[j, 1]], s[[j, 2]]),
            })
        })
        .collect();
    let skeleton = SkelBinding { path: skel_path, joints, parents, bind: matrices(&r.bind), rest: matrices(&r.rest) };
    Ok(SkinnedMesh {
        path,
        rest: rest_mesh,
        influences,
        geom_bind: DMat4::from_cols_slice(&r.geom_bind),
        skeleton,
        pose,
        skel_to_world: DMat4::from_cols_slice(&r.skel_to_world),
        class: r.semantic_class,
        generator: r.generator,
    })
}

fn mesh_from_arrays(points: &Bound<'_, PyAny>, tris: &Bound<'_, PyAny>) -> PyResult<TriMesh> {
    let points: PyReadonlyArray2<'_, f32> = points.extract()?;
    let no_copy = pyo3::types::PyDict::new(tris.py());
    no_copy.set_item("copy", false)?;
    let tris = tris.call_method("astype", ("int32",), Some(&no_copy))?;
    let tris: PyReadonlyArray2<'_, i32> = tris.extract()?;
    // The Python side hands over fresh (C-contiguous) arrays: read them as flat slices.
    let contiguous = |_| pyo3::exceptions::PyValueError::new_err("mesh arrays must be C-contiguous");
    let (p, t) = (points.as_slice().map_err(contiguous)?, tris.as_slice().map_err(contiguous)?);
    let positions = p.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect();
    let triangles = t.chunks_exact(3).map(|c| [c[0] as u32, c[1] as u32, c[2] as u32]).collect();
    Ok(TriMesh { positions, triangles, ..TriMesh::default() })
}

impl StageCamera {
    /// Vertical field of view in radians.
    pub fn vertical_fov(&self) -> f64 {
        2.0 * libm::atan(0.5 * self.vertical_aperture_mm / self.focal_length_mm)
    }

    /// World-space unit direction of the ray through image point (u, v), each in -1..1
    /// (u to the right, v up).
    pub fn ray(&self, u: f64, v: f64) -> glam::DVec3 {
        let x = u * 0.5 * self.horizontal_aperture_mm / self.focal_length_mm;
        let y = v * 0.5 * self.vertical_aperture_mm / self.focal_length_mm;
        self.to_world.transform_vector3(glam::DVec3::new(x, y, -1.0)).normalize()
    }

    /// Whether a world point lies in the view frustum grown by `margin` metres on every side
    /// (so that objects just outside the frame still cast their shadows into it).
    pub fn sees(&self, point: glam::DVec3, margin: f64) -> bool {
        let local = self.to_world.inverse().transform_point3(point);
        let depth = -local.z;
        if depth < -margin || depth > self.far + margin {
            return false;
        }
        let half_w = 0.5 * self.horizontal_aperture_mm / self.focal_length_mm;
        let half_h = 0.5 * self.vertical_aperture_mm / self.focal_length_mm;
        // Distance outside each side plane, measured perpendicular to the plane.
        let side = |coord: f64, half: f64| (coord.abs() - half * depth) / (1.0 + half * half).sqrt();
        side(local.x, half_w) <= margin && side(local.y, half_h) <= margin
    }
}
