// The binary embeds the project's `.venv` Python: point the loader at its libpython (see
// crates/usd/build.rs for why).
fn main() {
    pyo3_build_config::add_libpython_rpath_link_args();
}
