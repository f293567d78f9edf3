//! Authoring layers. A [`LayerWriter`] builds one layer in memory and `save` writes it to a
//! temporary file beside its destination and renames it, so an interrupted run never leaves
//! half a layer behind.

use std::path::{Path, PathBuf};

use glam::{DMat4, DVec3, Quat, Vec3};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyList, PyTuple};
use strata_mesh::TriMesh;

use crate::bridge;
use crate::env::{UsdError, with_module};

/// A prim's local transform as `translate`, then `rotateXYZ` (degrees), then `scale` ops:
/// the form DCC users edit by hand.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Xform {
    pub translate: DVec3,
    pub rotate_xyz_deg: Vec3,
    pub scale: Option<Vec3>,
}

/// A perspective camera, lengths in millimetres as on a real camera; the writer converts to
/// USD's tenths of a scene unit.
#[derive(Clone, Debug, PartialEq)]
pub struct CameraSpec {
    pub focal_length_mm: f64,
    pub horizontal_aperture_mm: f64,
    pub vertical_aperture_mm: f64,
    pub near: f64,
    pub far: f64,
    /// Distance to the subject in scene units; zero leaves it unauthored.
    pub focus_distance: f64,
}

/// Instances of a `UsdGeom.PointInstancer`; all per-instance arrays have the same length.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Instances {
    /// Prototype prim paths (absolute), indexed by `proto_indices`.
    pub prototypes: Vec<String>,
    pub proto_indices: Vec<i32>,
    pub positions: Vec<Vec3>,
    pub orientations: Vec<Quat>,
    pub scales: Vec<Vec3>,
    /// Stable instance ids: the handle for ground truth and for hiding through `invisibleIds`.
    pub ids: Vec<i64>,
    pub invisible_ids: Vec<i64>,
}

/// The `UsdPreviewSurface` network every renderer understands.
#[derive(Clone, Debug, PartialEq)]
pub struct PreviewMaterial {
    pub diffuse: Vec3,
    pub roughness: f32,
    pub metallic: f32,
    /// Emitted radiance (`emissiveColor`); zero for surfaces that do not glow.
    pub emissive: Vec3,
    /// Vertex-colour primvar that drives the diffuse colour (e.g. `displayColor`).
    pub color_primvar: Option<String>,
    /// Baked textures, which replace the constant (and the primvar) where present.
    pub textures: Option<PreviewTextures>,
}

/// Baked UsdPreviewSurface textures: asset paths relative to the layer that names them, one
/// tile of `tile` metres in the mesh's `st` (a UsdTransform2d scales st by 1 / tile).
#[derive(Clone, Debug, PartialEq)]
pub struct PreviewTextures {
    pub diffuse: String,
    pub roughness: String,
    pub normal: String,
    pub tile: f32,
}

/// One time sample of an animated instancer ([`LayerWriter::point_instancer_samples`]).
#[derive(Clone, Copy, Debug)]
pub struct InstancesSample<'a> {
    pub time: f64,
    pub proto_indices: &'a [i32],
    pub positions: &'a [Vec3],
    pub orientations: &'a [Quat],
    pub scales: &'a [Vec3],
    /// m/s.
    pub velocities: &'a [Vec3],
    /// Stable across samples: an instance keeps its id while it lives.
    pub ids: &'a [i64],
}

/// One time sample of a particle set ([`LayerWriter::points`]).
#[derive(Clone, Copy, Debug)]
pub struct PointsSample<'a> {
    pub time: f64,
    pub positions: &'a [Vec3],
    /// Diameters, m.
    pub widths: &'a [f32],
    /// m/s (USD's `velocities` are per second).
    pub velocities: &'a [Vec3],
    /// Stable across samples: a particle keeps its id while it lives.
    pub ids: &'a [i64],
}

/// One time sample of a mesh whose topology may change ([`LayerWriter::mesh_samples`]).
#[derive(Clone, Copy, Debug)]
pub struct MeshSample<'a> {
    pub time: f64,
    /// Points, triangles, normals, float attributes (the same names at every sample) and, if
    /// any, texture coordinates (`st`, at every sample or none).
    pub mesh: &'a TriMesh,
    /// m/s, one per point.
    pub velocities: &'a [Vec3],
}

/// One time sample of a `UsdSkel.Animation`: joint-local transforms in the animation's joint
/// order ([`LayerWriter::skel_animation`]).
#[derive(Clone, Copy, Debug)]
pub struct JointSample<'a> {
    pub time: f64,
    pub translations: &'a [Vec3],
    pub rotations: &'a [Quat],
    /// Stored as half3, as UsdSkel has them.
    pub scales: &'a [Vec3],
}

/// A `materialBind` GeomSubset of a skinned mesh's faces: a part, bound to a material when
/// one is given.
#[derive(Clone, Debug, PartialEq)]
pub struct PartSubset {
    pub name: String,
    pub faces: Vec<i32>,
    pub material: Option<String>,
}

/// A polygon mesh skinned by UsdSkel ([`LayerWriter::skinned_mesh`]), authored as realised
/// geometry (`subdivisionScheme = "none"`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SkinnedMeshSpec {
    /// Rest points in the mesh's own space.
    pub positions: Vec<Vec3>,
    pub face_vertex_counts: Vec<u32>,
    pub face_vertex_indices: Vec<u32>,
    /// Per-vertex normals (may be empty).
    pub normals: Vec<Vec3>,
    /// Face-varying `st`, one per face-vertex (may be empty).
    pub uvs: Vec<glam::Vec2>,
    /// `influences.per_point` is UsdSkel's elementSize; one block for all points is a rigid
    /// binding (constant interpolation).
    pub influences: strata_mesh::skin::Influences,
    /// Mesh space to skeleton space at bind time (column-vector convention).
    pub geom_bind_transform: DMat4,
    pub skeleton: String,
    pub subsets: Vec<PartSubset>,
    /// More vertex primvars of float3 (a rest position for patterns), by name.
    pub vertex_primvars: Vec<(String, Vec<Vec3>)>,
    /// GeomSubsets of family `part` (a partition of the faces, no materials): which faces
    /// make each named part, so that a prim's name says what it is (`.../Body/teeth`).
    pub part_subsets: Vec<(String, Vec<i32>)>,
}

/// Hair as linear BasisCurves skinned by UsdSkel ([`LayerWriter::skinned_curves`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SkinnedCurvesSpec {
    /// Rest points, skeleton space.
    pub points: Vec<Vec3>,
    pub curve_vertex_counts: Vec<u32>,
    /// Per point, m.
    pub widths: Vec<f32>,
    pub influences: strata_mesh::skin::Influences,
    pub skeleton: String,
    /// displayColor: one for every curve (constant), or one per curve (uniform).
    pub colors: Vec<Vec3>,
}

impl SkinnedMeshSpec {
    /// Checks what USD would accept but no reader could skin; returns what is wrong.
    fn check(&self, joints: Option<usize>) -> Result<(), String> {
        let n = self.positions.len();
        if self.positions.iter().any(|p| !p.is_finite()) {
            return Err("a point is not finite".into());
        }
        let corners: u64 = self.face_vertex_counts.iter().map(|&c| u64::from(c)).sum();
        if corners != self.face_vertex_indices.len() as u64 || self.face_vertex_counts.iter().any(|&c| c < 3) {
            return Err(format!(
                "{} face vertex counts (each 3 or more) for {} face vertex indices",
                self.face_vertex_counts.len(),
                self.face_vertex_indices.len()
            ));
        }
        if let Some(&bad) = self.face_vertex_indices.iter().find(|&&i| i as usize >= n) {
            return Err(format!("face vertex index {bad} past {n} points"));
        }
        if let Some((name, _)) = self.vertex_primvars.iter().find(|(_, v)| v.len() != n) {
            return Err(format!("primvar {name} has not one value per point"));
        }
        if !self.normals.is_empty() && self.normals.len() != n {
            return Err(format!("{} normals for {n} points", self.normals.len()));
        }
        if !self.uvs.is_empty() && self.uvs.len() != self.face_vertex_indices.len() {
            return Err(format!("{} uvs for {} face vertices", self.uvs.len(), self.face_vertex_indices.len()));
        }
        let faces = self.face_vertex_counts.len() as i32;
        if let Some(s) = self.subsets.iter().find(|s| s.faces.iter().any(|&f| f < 0 || f >= faces)) {
            return Err(format!("subset {} names a face past {faces} faces", s.name));
        }
        self.influences.check(n, joints.unwrap_or(usize::MAX))
    }
}

/// A typed attribute value for API-schema and custom attributes.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Token(String),
    Str(String),
    Int(i32),
    Int64(i64),
    UInt64(u64),
    Float(f32),
    Double(f64),
    Bool(bool),
    Color3(Vec3),
    Vector3(Vec3),
}

impl Value {
    fn type_name(&self) -> &'static str {
        match self {
            Value::Token(_) => "token",
            Value::Str(_) => "string",
            Value::Int(_) => "int",
            Value::Int64(_) => "int64",
            Value::UInt64(_) => "uint64",
            Value::Float(_) => "float",
            Value::Double(_) => "double",
            Value::Bool(_) => "bool",
            Value::Color3(_) => "color3f",
            Value::Vector3(_) => "vector3f",
        }
    }

    fn to_python<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(match self {
            Value::Token(s) | Value::Str(s) => s.into_pyobject(py)?.into_any(),
            Value::Int(v) => v.into_pyobject(py)?.into_any(),
            Value::Int64(v) => v.into_pyobject(py)?.into_any(),
            Value::UInt64(v) => v.into_pyobject(py)?.into_any(),
            Value::Float(v) => v.into_pyobject(py)?.into_any(),
            Value::Double(v) => v.into_pyobject(py)?.into_any(),
            Value::Bool(v) => v.into_pyobject(py)?.to_owned().into_any(),
            Value::Color3(c) | Value::Vector3(c) => c.to_array().into_pyobject(py)?.into_any(),
        })
    }
}

pub struct LayerWriter {
    obj: Py<PyAny>,
    path: PathBuf,
}

impl LayerWriter {
    /// A new empty layer destined for `path` (`.usda` or `.usdc`), with Strata's stage
    /// metadata (Z up, metres, default prim `World`) and `fps` time codes per second.
    pub fn new(path: &Path, fps: f64) -> Result<LayerWriter, UsdError> {
        with_module(|_, m| {
            let obj = bridge::LAYER_WRITER.call(m, (path.display().to_string(), fps))?;
            Ok(LayerWriter { obj: obj.unbind(), path: path.to_owned() })
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Calls one of the Python writer's methods (an entry of the bridge table).
    fn call(
        &self,
        method: &bridge::Function,
        args: impl for<'py> FnOnce(Python<'py>) -> PyResult<Bound<'py, PyTuple>>,
    ) -> Result<(), UsdError> {
        with_module(|py, _| {
            method.call_method(self.obj.bind(py), args(py)?)?;
            Ok(())
        })
    }

    /// Defines a typed prim (`Xform`, `Scope`, ...) with an optional model kind.
    pub fn define(&self, path: &str, type_name: &str, kind: Option<&str>) -> Result<(), UsdError> {
        self.call(&bridge::DEFINE, |py| (path, type_name, kind).into_pyobject(py))
    }

    /// The prim a reference to this layer lands on (asset layers name their own root).
    pub fn set_default_prim(&self, name: &str) -> Result<(), UsdError> {
        self.call(&bridge::SET_DEFAULT_PRIM, |py| (name,).into_pyobject(py))
    }

    /// An `over`: opinions on a prim defined in a weaker layer.
    pub fn over(&self, path: &str) -> Result<(), UsdError> {
        self.call(&bridge::OVER, |py| (path,).into_pyobject(py))
    }

    pub fn xform(&self, path: &str, xform: &Xform) -> Result<(), UsdError> {
        let t = xform.translate.to_array();
        let r = xform.rotate_xyz_deg.to_array();
        let s = xform.scale.map(|s| s.to_array());
        self.call(&bridge::XFORM_OPS, |py| (path, t, r, s).into_pyobject(py))
    }

    /// An animated transform: the same ops as [`LayerWriter::xform`], sampled at each time code.
    pub fn xform_samples(&self, path: &str, samples: &[(f64, Xform)]) -> Result<(), UsdError> {
        let rows: Vec<_> = samples
            .iter()
            .map(|(t, x)| (*t, x.translate.to_array(), x.rotate_xyz_deg.to_array(), x.scale.map(|s| s.to_array())))
            .collect();
        self.call(&bridge::XFORM_SAMPLES, |py| (path, rows).into_pyobject(py))
    }

    /// References another layer's default prim (relative paths stay relative).
    pub fn reference(&self, path: &str, asset_path: &str, instanceable: bool) -> Result<(), UsdError> {
        self.call(&bridge::REFERENCE, |py| (path, asset_path, instanceable).into_pyobject(py))
    }

    pub fn mesh(&self, path: &str, mesh: &TriMesh) -> Result<(), UsdError> {
        mesh.check().map_err(|e| UsdError::Python(format!("mesh {path}: {e}")))?;
        self.call(&bridge::MESH, |py| {
            let points = vec3_array(py, &mesh.positions)?;
            let tris: Vec<i32> = mesh.triangles.iter().flatten().map(|&i| i as i32).collect();
            let tris = PyArray1::from_vec(py, tris).reshape([mesh.triangles.len(), 3])?;
            let normals = optional_vec3_array(py, &mesh.normals)?;
            let colors = optional_vec3_array(py, &mesh.colors)?;
            let uvs = if mesh.uvs.is_empty() {
                None
            } else {
                let flat: Vec<f32> = mesh.uvs.iter().flat_map(|t| t.to_array()).collect();
                Some(PyArray1::from_vec(py, flat).reshape([mesh.uvs.len(), 2])?)
            };
            let names = PyList::new(py, mesh.attributes.iter().map(|(n, _)| n.as_str()))?;
            let values = PyList::new(py, mesh.attributes.iter().map(|(_, v)| PyArray1::from_slice(py, v)))?;
            (path, points, tris, normals, colors, uvs, names, values).into_pyobject(py)
        })
    }

    /// Makes a prim of a weaker layer invisible (an `over` with `visibility = invisible`): this
    /// layer replaces it, and muting this layer brings it back.
    pub fn hide(&self, path: &str) -> Result<(), UsdError> {
        self.call(&bridge::HIDE, |py| (path,).into_pyobject(py))
    }

    /// Marks a mesh as seen from both sides (leaves, blades, petals: open, thin surfaces).
    pub fn double_sided(&self, path: &str) -> Result<(), UsdError> {
        self.call(&bridge::DOUBLE_SIDED, |py| (path,).into_pyobject(py))
    }

    pub fn point_instancer(&self, path: &str, instances: &Instances) -> Result<(), UsdError> {
        let n = instances.positions.len();
        let lengths =
            [instances.proto_indices.len(), instances.orientations.len(), instances.scales.len(), instances.ids.len()];
        if lengths.iter().any(|&l| l != n) {
            return Err(UsdError::Python(format!("instancer {path}: per-instance arrays differ in length")));
        }
        self.call(&bridge::POINT_INSTANCER, |py| {
            let quats: Vec<f32> = instances.orientations.iter().flat_map(|q| q.to_array()).collect();
            (
                path,
                instances.prototypes.clone(),
                PyArray1::from_slice(py, &instances.proto_indices),
                vec3_array(py, &instances.positions)?,
                PyArray1::from_vec(py, quats).reshape([n, 4])?,
                vec3_array(py, &instances.scales)?,
                PyArray1::from_slice(py, &instances.ids),
                PyArray1::from_slice(py, &instances.invisible_ids),
            )
                .into_pyobject(py)
        })
    }

    /// A `UsdGeom.Points` (particles): each sample's positions, widths, velocities and ids at
    /// its time code. The first sample is also the default value, so readers that ask for no
    /// time see the first frame.
    pub fn points(&self, path: &str, samples: &[PointsSample]) -> Result<(), UsdError> {
        for s in samples {
            let n = s.positions.len();
            if s.widths.len() != n || s.velocities.len() != n || s.ids.len() != n {
                return Err(UsdError::Python(format!("points {path} at {}: arrays differ in length", s.time)));
            }
        }
        self.call(&bridge::POINTS, |py| {
            let rows = samples
                .iter()
                .map(|s| {
                    let arrays = (
                        vec3_array(py, s.positions)?,
                        PyArray1::from_slice(py, s.widths),
                        vec3_array(py, s.velocities)?,
                        PyArray1::from_slice(py, s.ids),
                    );
                    (s.time, arrays).into_pyobject(py)
                })
                .collect::<PyResult<Vec<_>>>()?;
            (path, rows).into_pyobject(py)
        })
    }

    /// An animated `UsdGeom.PointInstancer` of `prototypes` (absolute prim paths): each
    /// sample's per-instance arrays at its time code, the first also as the default value.
    pub fn point_instancer_samples(
        &self,
        path: &str,
        prototypes: &[String],
        samples: &[InstancesSample],
    ) -> Result<(), UsdError> {
        for s in samples {
            let n = s.positions.len();
            let lengths =
                [s.proto_indices.len(), s.orientations.len(), s.scales.len(), s.velocities.len(), s.ids.len()];
            if lengths.iter().any(|&l| l != n) {
                return Err(UsdError::Python(format!("instancer {path} at {}: arrays differ in length", s.time)));
            }
        }
        self.call(&bridge::POINT_INSTANCER_SAMPLES, |py| {
            let rows = samples
                .iter()
                .map(|s| {
                    let quats: Vec<f32> = s.orientations.iter().flat_map(|q| q.to_array()).collect();
                    let arrays = (
                        PyArray1::from_slice(py, s.proto_indices),
                        vec3_array(py, s.positions)?,
                        PyArray1::from_vec(py, quats).reshape([s.orientations.len(), 4])?,
                        vec3_array(py, s.scales)?,
                        vec3_array(py, s.velocities)?,
                        PyArray1::from_slice(py, s.ids),
                    );
                    (s.time, arrays).into_pyobject(py)
                })
                .collect::<PyResult<Vec<_>>>()?;
            (path, prototypes.to_vec(), rows).into_pyobject(py)
        })
    }

    /// Time samples of a mesh's points, normals and float primvars (an animated surface whose
    /// topology stays, written before by `mesh`); the first sample is also the default value.
    pub fn mesh_point_samples(&self, path: &str, samples: &[(f64, &TriMesh)]) -> Result<(), UsdError> {
        self.call(&bridge::MESH_POINT_SAMPLES, |py| {
            let rows = samples
                .iter()
                .map(|(t, m)| {
                    let names = PyList::new(py, m.attributes.iter().map(|(n, _)| n.as_str()))?;
                    let values = PyList::new(py, m.attributes.iter().map(|(_, v)| PyArray1::from_slice(py, v)))?;
                    (*t, vec3_array(py, &m.positions)?, vec3_array(py, &m.normals)?, names, values).into_pyobject(py)
                })
                .collect::<PyResult<Vec<_>>>()?;
            (path, rows).into_pyobject(py)
        })
    }

    /// A mesh whose points, faces, normals, `velocities` and float primvars are all sampled
    /// at each time code (a liquid surface: its topology follows the water); the first sample
    /// is also the default value.
    pub fn mesh_samples(&self, path: &str, samples: &[MeshSample]) -> Result<(), UsdError> {
        for s in samples {
            s.mesh.check().map_err(|e| UsdError::Python(format!("mesh {path} at {}: {e}", s.time)))?;
            if s.velocities.len() != s.mesh.positions.len() || s.mesh.normals.len() != s.mesh.positions.len() {
                return Err(UsdError::Python(format!(
                    "mesh {path} at {}: not one velocity and normal per point",
                    s.time
                )));
            }
        }
        self.call(&bridge::MESH_SAMPLES, |py| {
            let rows = samples
                .iter()
                .map(|s| {
                    let m = s.mesh;
                    let tris: Vec<i32> = m.triangles.iter().flatten().map(|&i| i as i32).collect();
                    let tris = PyArray1::from_vec(py, tris).reshape([m.triangles.len(), 3])?;
                    let names = PyList::new(py, m.attributes.iter().map(|(n, _)| n.as_str()))?;
                    let values = PyList::new(py, m.attributes.iter().map(|(_, v)| PyArray1::from_slice(py, v)))?;
                    let st = if m.uvs.is_empty() {
                        None
                    } else {
                        let flat: Vec<f32> = m.uvs.iter().flat_map(|t| t.to_array()).collect();
                        Some(PyArray1::from_vec(py, flat).reshape([m.uvs.len(), 2])?)
                    };
                    let arrays = (vec3_array(py, &m.positions)?, tris, vec3_array(py, &m.normals)?);
                    (s.time, arrays.0, arrays.1, arrays.2, vec3_array(py, s.velocities)?, names, values, st)
                        .into_pyobject(py)
                })
                .collect::<PyResult<Vec<_>>>()?;
            (path, rows).into_pyobject(py)
        })
    }

    /// A `UsdVol.Volume` whose fields are OpenVDB grids: each (field name, file path relative
    /// to this layer) becomes an `OpenVDBAsset` child named after the field, related through
    /// `field:<name>`.
    pub fn volume(&self, path: &str, fields: &[(&str, &str)]) -> Result<(), UsdError> {
        self.call(&bridge::VOLUME, |py| (path, fields.to_vec()).into_pyobject(py))
    }

    pub fn camera(&self, path: &str, camera: &CameraSpec) -> Result<(), UsdError> {
        let c = camera.clone();
        self.call(&bridge::CAMERA, |py| {
            (path, c.focal_length_mm, c.horizontal_aperture_mm, c.vertical_aperture_mm, c.near, c.far, c.focus_distance)
                .into_pyobject(py)
        })
    }

    /// A `UsdRender.Settings` prim naming the camera and resolution, and the layer metadata
    /// that points renderers at it.
    pub fn render_settings(&self, path: &str, camera_path: &str, width: u32, height: u32) -> Result<(), UsdError> {
        self.call(&bridge::RENDER_SETTINGS, |py| (path, camera_path, width, height).into_pyobject(py))
    }

    /// A `UsdRender.Product` per `(product path, camera path, product name)`, listed in that
    /// order by the settings at `settings_path` (written first by [`Self::render_settings`]).
    pub fn render_products(&self, settings_path: &str, products: &[(&str, &str, &str)]) -> Result<(), UsdError> {
        let products: Vec<(String, String, String)> =
            products.iter().map(|(p, c, n)| (p.to_string(), c.to_string(), n.to_string())).collect();
        self.call(&bridge::RENDER_PRODUCTS, |py| (settings_path, products).into_pyobject(py))
    }

    pub fn distant_light(&self, path: &str, intensity: f32, angle_deg: f32, color: Vec3) -> Result<(), UsdError> {
        self.call(&bridge::DISTANT_LIGHT, |py| (path, intensity, angle_deg, color.to_array()).into_pyobject(py))
    }

    /// A SphereLight of `radius` m; `intensity` is its radiance (UsdLux, normalize off).
    pub fn sphere_light(&self, path: &str, intensity: f32, radius: f32, color: Vec3) -> Result<(), UsdError> {
        self.call(&bridge::SPHERE_LIGHT, |py| (path, intensity, radius, color.to_array()).into_pyobject(py))
    }

    pub fn dome_light(&self, path: &str, intensity: f32, color: Vec3) -> Result<(), UsdError> {
        self.call(&bridge::DOME_LIGHT, |py| (path, intensity, color.to_array()).into_pyobject(py))
    }

    /// Applies an API schema by name and sets attributes (`name`, value) and relationships
    /// (`name`, target path) on the prim.
    pub fn apply_api(
        &self,
        path: &str,
        schema: &str,
        attrs: &[(String, Value)],
        rels: &[(&str, &str)],
    ) -> Result<(), UsdError> {
        self.call(&bridge::APPLY_API, |py| {
            let attrs = attribute_list(py, attrs)?;
            (path, schema, attrs, rels.to_vec()).into_pyobject(py)
        })
    }

    /// Sets attributes that are not part of any schema (declared as uniform custom data).
    pub fn set_attrs(&self, path: &str, attrs: &[(String, Value)]) -> Result<(), UsdError> {
        self.call(&bridge::SET_ATTRS, |py| (path, attribute_list(py, attrs)?).into_pyobject(py))
    }

    /// `UsdSemantics.LabelsAPI` with the `class` taxonomy.
    pub fn semantic_label(&self, path: &str, label: &str) -> Result<(), UsdError> {
        self.call(&bridge::SEMANTIC_LABEL, |py| (path, label).into_pyobject(py))
    }

    pub fn preview_material(&self, path: &str, material: &PreviewMaterial) -> Result<(), UsdError> {
        let m = material.clone();
        let textures = m.textures.map(|t| (t.diffuse, t.roughness, t.normal, t.tile));
        self.call(&bridge::PREVIEW_MATERIAL, |py| {
            (path, m.diffuse.to_array(), m.roughness, m.metallic, m.emissive.to_array(), m.color_primvar, textures)
                .into_pyobject(py)
        })
    }

    /// A `UsdGeom.Subset` of the mesh's faces (family `materialBind`), bound to a material.
    pub fn material_subset(&self, mesh: &str, name: &str, faces: &[i32], material_path: &str) -> Result<(), UsdError> {
        self.call(&bridge::MATERIAL_SUBSET, |py| {
            (mesh, name, PyArray1::from_slice(py, faces), material_path).into_pyobject(py)
        })
    }

    pub fn bind_material(&self, path: &str, material_path: &str) -> Result<(), UsdError> {
        self.call(&bridge::BIND_MATERIAL, |py| (path, material_path).into_pyobject(py))
    }

    /// A `UsdSkel.Root`: the prim under which skeletons pose their meshes.
    pub fn skel_root(&self, path: &str) -> Result<(), UsdError> {
        self.call(&bridge::SKEL_ROOT, |py| (path,).into_pyobject(py))
    }

    /// A `UsdSkel.Skeleton`: joint paths ("root", "root/spine_0", ..., parents first), each
    /// joint's bind transform (skeleton space) and rest transform (parent space).
    pub fn skeleton(&self, path: &str, joints: &[String], bind: &[DMat4], rest: &[DMat4]) -> Result<(), UsdError> {
        if bind.len() != joints.len() || rest.len() != joints.len() {
            return Err(UsdError::Invalid(format!(
                "skeleton {path}: {} joints, {} bind and {} rest transforms",
                joints.len(),
                bind.len(),
                rest.len()
            )));
        }
        self.call(&bridge::SKELETON, |py| {
            (path, joints.to_vec(), matrix_array(py, bind)?, matrix_array(py, rest)?).into_pyobject(py)
        })
    }

    /// A `UsdSkel.Animation` over `joints` (a subset of a skeleton's, any order): each
    /// sample's joint-local translations, rotations and scales at its time code, the first
    /// also as the default value.
    pub fn skel_animation(&self, path: &str, joints: &[String], samples: &[JointSample]) -> Result<(), UsdError> {
        let n = joints.len();
        if let Some(s) = samples.iter().find(|s| [s.translations.len(), s.rotations.len(), s.scales.len()] != [n; 3]) {
            return Err(UsdError::Invalid(format!("animation {path} at {}: channels differ from {n} joints", s.time)));
        }
        self.call(&bridge::SKEL_ANIMATION, |py| {
            let rows = samples
                .iter()
                .map(|s| {
                    let quats: Vec<f32> = s.rotations.iter().flat_map(|q| q.to_array()).collect();
                    let rotations = PyArray1::from_vec(py, quats).reshape([n, 4])?;
                    (s.time, vec3_array(py, s.translations)?, rotations, vec3_array(py, s.scales)?).into_pyobject(py)
                })
                .collect::<PyResult<Vec<_>>>()?;
            (path, joints.to_vec(), rows).into_pyobject(py)
        })
    }

    /// Binds an animation to a skeleton (`skel:animationSource`).
    pub fn animation_source(&self, skeleton: &str, animation: &str) -> Result<(), UsdError> {
        self.call(&bridge::ANIMATION_SOURCE, |py| (skeleton, animation).into_pyobject(py))
    }

    /// A skinned polygon mesh (SkelBindingAPI: joint influences, geomBindTransform,
    /// `skel:skeleton`), its vertex normals, face-varying `st` and a GeomSubset per part.
    /// `joints` is the skeleton's joint count when known, to check the joint indices.
    pub fn skinned_mesh(&self, path: &str, mesh: &SkinnedMeshSpec, joints: Option<usize>) -> Result<(), UsdError> {
        mesh.check(joints).map_err(|e| UsdError::Invalid(format!("skinned mesh {path}: {e}")))?;
        self.call(&bridge::SKINNED_MESH, |py| {
            let ints = |v: &[u32]| PyArray1::from_vec(py, v.iter().map(|&i| i as i32).collect::<Vec<_>>());
            let uvs = if mesh.uvs.is_empty() {
                None
            } else {
                let flat: Vec<f32> = mesh.uvs.iter().flat_map(|t| t.to_array()).collect();
                Some(PyArray1::from_vec(py, flat).reshape([mesh.uvs.len(), 2])?)
            };
            let primvars = mesh
                .vertex_primvars
                .iter()
                .map(|(name, values)| Ok((name.clone(), vec3_array(py, values)?)))
                .collect::<PyResult<Vec<_>>>()?;
            let subsets: Vec<_> = mesh
                .subsets
                .iter()
                .map(|s| (s.name.clone(), PyArray1::from_slice(py, &s.faces), s.material.clone()))
                .collect();
            let parts: Vec<_> =
                mesh.part_subsets.iter().map(|(name, faces)| (name.clone(), PyArray1::from_slice(py, faces))).collect();
            (
                path,
                vec3_array(py, &mesh.positions)?,
                ints(&mesh.face_vertex_counts),
                ints(&mesh.face_vertex_indices),
                optional_vec3_array(py, &mesh.normals)?,
                uvs,
                ints(&mesh.influences.joints),
                PyArray1::from_slice(py, &mesh.influences.weights),
                mesh.influences.per_point,
                mesh.geom_bind_transform.to_cols_array_2d(),
                mesh.skeleton.as_str(),
                (subsets, primvars, parts),
            )
                .into_pyobject(py)
        })
    }

    /// Linear hair curves skinned by UsdSkel (SkelBindingAPI with per-point influences),
    /// `widths` per point, and `colors` as their displayColor (constant or per curve).
    pub fn skinned_curves(
        &self,
        path: &str,
        curves: &SkinnedCurvesSpec,
        joints: Option<usize>,
    ) -> Result<(), UsdError> {
        let invalid = |e: String| UsdError::Invalid(format!("skinned curves {path}: {e}"));
        let points: u64 = curves.curve_vertex_counts.iter().map(|&c| u64::from(c)).sum();
        if points != curves.points.len() as u64 || curves.widths.len() != curves.points.len() {
            return Err(invalid(format!(
                "{} points and {} widths for curves of {points} points",
                curves.points.len(),
                curves.widths.len()
            )));
        }
        curves.influences.check(curves.points.len(), joints.unwrap_or(usize::MAX)).map_err(invalid)?;
        if curves.colors.len() != 1 && curves.colors.len() != curves.curve_vertex_counts.len() {
            let (n, c) = (curves.colors.len(), curves.curve_vertex_counts.len());
            return Err(invalid(format!("{n} colours for {c} curves (one, or one per curve)")));
        }
        self.call(&bridge::SKINNED_CURVES, |py| {
            let ints = |v: &[u32]| PyArray1::from_vec(py, v.iter().map(|&i| i as i32).collect::<Vec<_>>());
            (
                path,
                vec3_array(py, &curves.points)?,
                ints(&curves.curve_vertex_counts),
                PyArray1::from_slice(py, &curves.widths),
                ints(&curves.influences.joints),
                PyArray1::from_slice(py, &curves.influences.weights),
                curves.influences.per_point,
                curves.skeleton.as_str(),
                vec3_array(py, &curves.colors)?,
            )
                .into_pyobject(py)
        })
    }

    /// Writes the layer: to a temporary file beside the destination, then renamed over it.
    pub fn save(self) -> Result<PathBuf, UsdError> {
        let tmp = temporary_path(&self.path);
        let result = self.call(&bridge::SAVE, |py| (tmp.display().to_string(),).into_pyobject(py));
        finish_atomic(&tmp, &self.path, result)?;
        Ok(self.path)
    }
}

/// The scene's root layer: stage metadata and `subLayers` (strongest first), written
/// atomically. `render_settings` names the `UsdRender.Settings` prim renderers should use.
pub fn write_root(
    path: &Path,
    sublayers: &[String],
    fps: f64,
    frames: (f64, f64),
    render_settings: Option<&str>,
) -> Result<(), UsdError> {
    let tmp = temporary_path(path);
    let result = with_module(|_, m| {
        bridge::WRITE_ROOT.call(
            m,
            (
                path.display().to_string(),
                tmp.display().to_string(),
                sublayers.to_vec(),
                fps,
                frames.0,
                frames.1,
                render_settings,
            ),
        )?;
        Ok(())
    });
    finish_atomic(&tmp, path, result)
}

/// A layer with no opinions, only `documentation` (the user's layer before any edit, the
/// exposure layer before a render meters). Replaces whatever is at `path`.
pub fn write_empty_layer(path: &Path, documentation: &str) -> Result<(), UsdError> {
    let tmp = temporary_path(path);
    let result = with_module(|_, m| {
        bridge::WRITE_EMPTY_LAYER.call(m, (tmp.display().to_string(), documentation))?;
        Ok(())
    });
    finish_atomic(&tmp, path, result)
}

/// `dir/.name.tmp.ext`: same folder (so the rename is atomic), same extension (so USD picks
/// the same file format).
pub(crate) fn temporary_path(path: &Path) -> PathBuf {
    let name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let ext = path.extension().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp.{ext}"))
}

pub(crate) fn finish_atomic(tmp: &Path, path: &Path, written: Result<(), UsdError>) -> Result<(), UsdError> {
    if let Err(e) = written {
        let _ = std::fs::remove_file(tmp);
        return Err(e);
    }
    std::fs::rename(tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(tmp);
        UsdError::io(path, e)
    })
}

fn vec3_array<'py>(py: Python<'py>, v: &[Vec3]) -> PyResult<Bound<'py, PyAny>> {
    let flat: Vec<f32> = v.iter().flat_map(|p| p.to_array()).collect();
    Ok(PyArray1::from_vec(py, flat).reshape([v.len(), 3])?.into_any())
}

/// Column-vector matrices as USD's row-vector (n, 4, 4) layout: glam's column-major array is
/// exactly USD's row-major one.
fn matrix_array<'py>(py: Python<'py>, m: &[DMat4]) -> PyResult<Bound<'py, PyAny>> {
    let flat: Vec<f64> = m.iter().flat_map(|m| m.to_cols_array()).collect();
    Ok(PyArray1::from_vec(py, flat).reshape([m.len(), 4, 4])?.into_any())
}

fn optional_vec3_array<'py>(py: Python<'py>, v: &[Vec3]) -> PyResult<Option<Bound<'py, PyAny>>> {
    if v.is_empty() { Ok(None) } else { vec3_array(py, v).map(Some) }
}

fn attribute_list<'py>(py: Python<'py>, attrs: &[(String, Value)]) -> PyResult<Bound<'py, PyList>> {
    let items = attrs
        .iter()
        .map(|(name, value)| (name.as_str(), value.type_name(), value.to_python(py)?).into_pyobject(py))
        .collect::<PyResult<Vec<_>>>()?;
    PyList::new(py, items)
}
