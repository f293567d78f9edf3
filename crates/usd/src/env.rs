//! Finding and starting the embedded interpreter, and turning Python errors into one line.

use std::ffi::CString;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use pyo3::prelude::*;
use pyo3::types::PyModule;

use crate::bridge;

#[derive(Debug, thiserror::Error)]
pub enum UsdError {
    #[error("{0}")]
    Environment(String),
    #[error("usd: {0}")]
    Python(String),
    /// A layer of the stack that does not open or resolve, already one line naming it.
    #[error("{0}")]
    Stack(String),
    /// A prim whose data no reader could use as its schema says (a mesh bound to a missing
    /// skeleton, a joint index out of range), one line naming it.
    #[error("{0}")]
    Invalid(String),
    #[error("{path}: {message}")]
    Io { path: PathBuf, message: String },
}

impl UsdError {
    pub(crate) fn io(path: &Path, err: impl std::fmt::Display) -> UsdError {
        UsdError::Io { path: path.to_owned(), message: err.to_string() }
    }
}

impl From<PyErr> for UsdError {
    fn from(err: PyErr) -> UsdError {
        Python::attach(|py| {
            let text = err.value(py).to_string();
            let first = text.lines().find(|l| !l.trim().is_empty()).unwrap_or("").trim().to_owned();
            let kind = err.get_type(py).name().map(|n| n.to_string()).unwrap_or_default();
            match kind.as_str() {
                "StackError" => UsdError::Stack(text),
                "BadPrim" => UsdError::Invalid(first),
                _ => UsdError::Python(format!("{kind}: {first}")),
            }
        })
    }
}

/// Where the Python side lives: the `.venv` and the schema plugin folder.
#[derive(Clone, Debug)]
pub struct Environment {
    pub venv: PathBuf,
    pub schemas: PathBuf,
}

/// The environment this process uses: `STRATA_VENV` and `STRATA_SCHEMAS` when set, else the
/// source tree's `.venv` and `schemas/`.
pub fn environment() -> Environment {
    // The source tree, through a variable cargo itself tracks: a build script's output would be
    // reused by a copy of the target folder in another checkout, naming the first one.
    let tree = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."));
    let root = tree.canonicalize().unwrap_or_else(|_| tree.to_path_buf());
    let pick = |var: &str, default: PathBuf| std::env::var_os(var).map(PathBuf::from).unwrap_or(default);
    Environment { venv: pick("STRATA_VENV", root.join(".venv")), schemas: pick("STRATA_SCHEMAS", root.join("schemas")) }
}

static MODULE: OnceLock<Result<Py<PyModule>, String>> = OnceLock::new();

/// One caller at a time. usd-core releases the GIL inside many calls, and two threads then
/// inside USD's Python wrappers at once can crash (seen with parallel tests), so the GIL
/// alone is not enough. Never nest `with_module` calls.
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// Runs `f` with the GIL and the `strata_usd` package, starting Python on first use.
pub(crate) fn with_module<R>(
    f: impl FnOnce(Python<'_>, &Bound<'_, PyModule>) -> Result<R, UsdError>,
) -> Result<R, UsdError> {
    let _serial = SERIAL.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
    let module = MODULE.get_or_init(|| start(&environment()));
    let module = module.as_ref().map_err(|e| UsdError::Environment(e.clone()))?;
    Python::attach(|py| f(py, module.bind(py)))
}

fn start(env: &Environment) -> Result<Py<PyModule>, String> {
    let version = Python::attach(|py| {
        let v = py.version_info();
        format!("{}.{}", v.major, v.minor)
    });
    let site = env.venv.join(format!("lib/python{version}/site-packages"));
    if !site.join("pxr").is_dir() {
        return Err(format!(
            "Python environment {} is missing or lacks usd-core for Python {version}: run scripts/bootstrap",
            env.venv.display()
        ));
    }
    if !env.schemas.join("plugInfo.json").is_file() {
        return Err(format!("schema plugin folder {} has no plugInfo.json", env.schemas.display()));
    }
    Python::attach(|py| -> PyResult<Py<PyModule>> {
        let os = py.import("os")?;
        let environ = os.getattr("environ")?;
        // Plug reads PXR_PLUGINPATH_NAME once, when pxr is first imported.
        let existing: Option<String> = environ.call_method1("get", ("PXR_PLUGINPATH_NAME",))?.extract()?;
        let mut plugin_path = env.schemas.display().to_string();
        if let Some(existing) = existing.filter(|e| !e.is_empty()) {
            plugin_path = format!("{plugin_path}:{existing}");
        }
        environ.set_item("PXR_PLUGINPATH_NAME", plugin_path)?;
        // numpy's OpenBLAS would start a spinning thread per core that competes with the
        // Rust side's own pool; the arrays handed over here need no BLAS threads.
        environ.call_method1("setdefault", ("OPENBLAS_NUM_THREADS", "1"))?;
        py.import("site")?.call_method1("addsitedir", (site.display().to_string(),))?;
        Ok(load_package(py)?.unbind())
    })
    .map_err(|e| UsdError::from(e).to_string())
}

/// Builds the `strata_usd` package from its embedded modules, in `bridge::MODULES` order: each
/// is registered in `sys.modules` as it loads, so the later ones import the earlier ones by
/// their full names, as they do from the source folder.
fn load_package(py: Python<'_>) -> PyResult<Bound<'_, PyModule>> {
    let code = |source: &str| CString::new(source).expect("Python source has no NUL");
    let package = PyModule::from_code(py, &code(bridge::PACKAGE_INIT), c"strata_usd/__init__.py", c"strata_usd")?;
    package.setattr("__path__", pyo3::types::PyList::empty(py))?;
    for (name, source) in bridge::MODULES {
        let file = CString::new(format!("strata_usd/{name}.py")).expect("no NUL");
        let full = CString::new(format!("strata_usd.{name}")).expect("no NUL");
        let module = PyModule::from_code(py, &code(source), &file, &full)?;
        package.setattr(*name, module)?;
    }
    Ok(package)
}

/// Whether this process has started Python (commands that never touch USD do not).
pub(crate) fn started() -> bool {
    MODULE.get().is_some_and(|m| m.is_ok())
}

/// Starts Python and imports usd-core now, so that a missing environment is reported before
/// anything is written.
pub fn environment_ready() -> Result<(), UsdError> {
    with_module(|_, _| Ok(()))
}
