//! The only crate that talks to Python. It embeds the project's `.venv` through pyo3 and
//! uses Pixar's usd-core to write layers, read the composed stage, validate, cat and diff.
//! Geometry crosses into Python as numpy buffers, never element by element.

mod bridge;
mod diff;
mod env;
mod image;
mod inspect;
mod read;
pub mod tokens;
mod why;
mod write;

pub use diff::{
    ArrayChange, Change, FieldChange, LayerDiff, PrimChange, PrimEntry, SamplesChange, diff_composed, diff_layers,
};
pub use env::{UsdError, environment, environment_ready};
pub use image::{ImagePart, read_image};
pub use inspect::{
    Finding, MaterialSpec, cat, check_layers, check_stack, diff_text, material_specs, take_diagnostics, validate,
};
pub use read::{
    ComposedStage, InstancerGeometry, PointsGeometry, RenderResolution, SkelBinding, SkinnedMesh, SphereGeometry,
    StageCamera, VolumeField, VolumeGeometry, WaterMedium, WorldMesh,
};
pub use why::{GeneratorInfo, InstanceWhy, Opinion, PrimOpinion, PropertyOpinions, Why, why};
pub use write::{
    CameraSpec, Instances, InstancesSample, JointSample, LayerWriter, MeshSample, PartSubset, PointsSample,
    PreviewMaterial, PreviewTextures, SkinnedCurvesSpec, SkinnedMeshSpec, Value, Xform, write_empty_layer, write_root,
};
