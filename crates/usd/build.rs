// The embedded interpreter is the project's `.venv` (PYO3_PYTHON, set in .cargo/config.toml).
// Its libpython lives outside the system's library path, so executables get an rpath to it;
// without one the loader would silently pick up a system libpython of another build.
fn main() {
    pyo3_build_config::add_libpython_rpath_link_args();
    println!("cargo:rerun-if-changed=build.rs");
}
