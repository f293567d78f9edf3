//! Every Python function the Rust side calls, in one table: where it lives in the
//! `strata_usd` package (`python/strata_usd/`) and its parameters in order. Rust calls them
//! only through these entries, which pass exactly the listed arguments; what comes back is a
//! record read by field name (`#[derive(FromPyObject)]`). The tests (`bridge/tests.rs`)
//! check the table against the package's signatures and call every entry on a small stage,
//! so a renamed function, parameter or record field fails there, not in a user's run.

use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyModule, PyTuple};

/// One Python function: its path below the package (`["read", "cameras"]`, or
/// `["write", "LayerWriter", "mesh"]` for a method) and its parameters (a method's without
/// `self`).
pub(crate) struct Function {
    pub path: &'static [&'static str],
    pub params: &'static [&'static str],
}

/// The package's modules, in the order they are loaded (each imports only those before it),
/// with their embedded source: the binary needs no Python files beside it.
pub(crate) const MODULES: &[(&str, &str)] = &[
    ("env", include_str!("../python/strata_usd/env.py")),
    ("inspect", include_str!("../python/strata_usd/inspect.py")),
    ("write", include_str!("../python/strata_usd/write.py")),
    ("read", include_str!("../python/strata_usd/read.py")),
    ("image", include_str!("../python/strata_usd/image.py")),
    ("diff", include_str!("../python/strata_usd/diff.py")),
    ("why", include_str!("../python/strata_usd/why.py")),
];

pub(crate) const PACKAGE_INIT: &str = include_str!("../python/strata_usd/__init__.py");

macro_rules! table {
    ($($id:ident = $($part:ident).+ ($($param:ident),*);)*) => {
        $(pub(crate) const $id: Function =
            Function { path: &[$(stringify!($part)),+], params: &[$(stringify!($param)),*] };)*
        /// Every entry above (what the tests check).
        #[cfg(test)]
        pub(crate) const TABLE: &[&Function] = &[$(&$id),*];
    };
}

table! {
    // inspect.rs
    TAKE_DIAGNOSTICS = inspect.take_diagnostics(last);
    CHECK_STACK = inspect.check_stack(root_path, sublayers);
    VALIDATE = inspect.validate(path);
    MATERIAL_SPECS = inspect.material_specs(path);
    CAT = inspect.cat(path);
    DIFF_TEXT = inspect.diff(label_a, text_a, label_b, text_b);
    // write.rs
    WRITE_ROOT = write.write_root(path, tmp_path, sublayers, fps, start, end, render_settings);
    WRITE_EMPTY_LAYER = write.write_empty_layer(tmp_path, documentation);
    LAYER_WRITER = write.LayerWriter(path, fps);
    DEFINE = write.LayerWriter.define(path, type_name, kind);
    SET_DEFAULT_PRIM = write.LayerWriter.set_default_prim(name);
    OVER = write.LayerWriter.over(path);
    XFORM_OPS = write.LayerWriter.xform_ops(path, translate, rotate_xyz, scale);
    XFORM_SAMPLES = write.LayerWriter.xform_samples(path, samples);
    REFERENCE = write.LayerWriter.reference(path, asset_path, instanceable);
    MESH = write.LayerWriter.mesh(path, points, triangles, normals, colors, uvs, attr_names, attr_values);
    HIDE = write.LayerWriter.hide(path);
    DOUBLE_SIDED = write.LayerWriter.double_sided(path);
    POINT_INSTANCER = write.LayerWriter.point_instancer(
        path, prototypes, proto_indices, positions, orientations, scales, ids, invisible_ids
    );
    POINT_INSTANCER_SAMPLES = write.LayerWriter.point_instancer_samples(path, prototypes, samples);
    POINTS = write.LayerWriter.points(path, samples);
    MESH_POINT_SAMPLES = write.LayerWriter.mesh_point_samples(path, samples);
    MESH_SAMPLES = write.LayerWriter.mesh_samples(path, samples);
    VOLUME = write.LayerWriter.volume(path, fields);
    CAMERA = write.LayerWriter.camera(path, focal_length_mm, h_aperture_mm, v_aperture_mm, near, far, focus_distance);
    RENDER_SETTINGS = write.LayerWriter.render_settings(path, camera_path, width, height);
    RENDER_PRODUCTS = write.LayerWriter.render_products(settings_path, products);
    DISTANT_LIGHT = write.LayerWriter.distant_light(path, intensity, angle_deg, color);
    SPHERE_LIGHT = write.LayerWriter.sphere_light(path, intensity, radius, color);
    DOME_LIGHT = write.LayerWriter.dome_light(path, intensity, color);
    APPLY_API = write.LayerWriter.apply_api(path, schema, attrs, rels);
    SET_ATTRS = write.LayerWriter.set_attrs(path, attrs);
    SEMANTIC_LABEL = write.LayerWriter.semantic_label(path, label);
    PREVIEW_MATERIAL = write.LayerWriter.preview_material(
        path, diffuse, roughness, metallic, emissive, color_primvar, textures
    );
    MATERIAL_SUBSET = write.LayerWriter.material_subset(mesh_path, name, faces, material_path);
    BIND_MATERIAL = write.LayerWriter.bind_material(path, material_path);
    SKEL_ROOT = write.LayerWriter.skel_root(path);
    SKELETON = write.LayerWriter.skeleton(path, joints, bind, rest);
    SKEL_ANIMATION = write.LayerWriter.skel_animation(path, joints, samples);
    ANIMATION_SOURCE = write.LayerWriter.animation_source(skeleton_path, animation_path);
    SKINNED_MESH = write.LayerWriter.skinned_mesh(
        path, points, counts, indices, normals, uvs, joint_indices, joint_weights, element_size, geom_bind,
        skeleton_path, extras
    );
    SKINNED_CURVES = write.LayerWriter.skinned_curves(
        path, points, counts, widths, joint_indices, joint_weights, element_size, skeleton_path, colors
    );
    SAVE = write.LayerWriter.save(tmp_path);
    // read.rs
    OPEN_STAGE = read.open_stage(path);
    OPEN_STACK = read.open_stack(sublayers);
    CAMERAS = read.cameras(stage, time);
    WORLD_POSITION = read.world_position(stage, path, time);
    RENDER_RESOLUTION = read.render_resolution(stage);
    BOUND_MATERIAL = read.bound_material(stage, path);
    IS_ANIMATED = read.is_animated(stage);
    TIME_RANGE = read.time_range(stage);
    MESHES = read.meshes(stage, root, time);
    MESH_VELOCITIES = read.mesh_velocities(stage, root, time);
    SKINNED_MESHES = read.skinned_meshes(stage, root, time);
    SPHERES = read.spheres(stage, root, time);
    READ_POINTS = read.points(stage, root, time);
    VOLUMES = read.volumes(stage, root, time);
    FOGS = read.fogs(stage, root);
    WATERS = read.waters(stage, root);
    INSTANCERS = read.instancers(stage, root, time, precipitation);
    // image.rs, diff.rs, why.rs
    READ_IMAGE = image.read_image(path);
    DIFF_LAYERS = diff.diff_layers(path_a, path_b, tolerance);
    DIFF_COMPOSED = diff.diff_composed(root_a, root_b, properties, tolerance);
    WHY = why.why(root_path, prim_path, prop_name, instance_id);
}

impl Function {
    /// `module.name` or `module.Class.name`, as Python spells it.
    pub(crate) fn qualified(&self) -> String {
        self.path.join(".")
    }

    /// Calls a module function (or class) of the package with exactly its parameters.
    pub(crate) fn call<'py, A>(&self, package: &Bound<'py, PyModule>, args: A) -> PyResult<Bound<'py, PyAny>>
    where
        A: IntoPyObject<'py, Target = PyTuple, Output = Bound<'py, PyTuple>>,
        A::Error: Into<PyErr>,
    {
        let args = self.arguments(package.py(), args)?;
        let mut function = package.clone().into_any();
        for part in self.path {
            function = function.getattr(*part)?;
        }
        function.call1(args)
    }

    /// Calls this method on `object`, an instance of the entry's class.
    pub(crate) fn call_method<'py, A>(&self, object: &Bound<'py, PyAny>, args: A) -> PyResult<Bound<'py, PyAny>>
    where
        A: IntoPyObject<'py, Target = PyTuple, Output = Bound<'py, PyTuple>>,
        A::Error: Into<PyErr>,
    {
        debug_assert_eq!(self.path.len(), 3, "{} is not a method", self.qualified());
        let args = self.arguments(object.py(), args)?;
        object.call_method1(self.path[self.path.len() - 1], args)
    }

    fn arguments<'py, A>(&self, py: Python<'py>, args: A) -> PyResult<Bound<'py, PyTuple>>
    where
        A: IntoPyObject<'py, Target = PyTuple, Output = Bound<'py, PyTuple>>,
        A::Error: Into<PyErr>,
    {
        let args = args.into_pyobject(py).map_err(Into::into)?;
        if args.len() != self.params.len() {
            return Err(PyTypeError::new_err(format!(
                "{} takes ({}); Rust passed {} argument(s)",
                self.qualified(),
                self.params.join(", "),
                args.len()
            )));
        }
        #[cfg(test)]
        tests::CALLED.with(|called| called.borrow_mut().insert(self.qualified()));
        Ok(args)
    }
}

#[cfg(test)]
mod tests;
