//! The only crate that talks to Python. It embeds the project's `.venv` through pyo3 and
//! uses Pixar's usd-core to write layers, read the composed stage, validate, cat and diff.
//! Geometry crosses into Python as numpy buffers, never element by element.

mod env;
mod inspect;
mod read;
mod write;

pub use env::{UsdError, environment, environment_ready};
pub use inspect::{Finding, cat, diff_text, validate};
pub use read::{ComposedStage, InstancerGeometry, RenderResolution, StageCamera, WorldMesh};
pub use write::{CameraSpec, Instances, LayerWriter, PreviewMaterial, Value, Xform, write_empty_overrides, write_root};
