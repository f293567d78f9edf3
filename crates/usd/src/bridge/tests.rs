//! The table against the package: every entry has the signature the table gives it, and
//! every entry, called through the crate's own API on a small stage, returns what the Rust
//! side reads.

use std::cell::RefCell;
use std::collections::BTreeSet;
use std::path::Path;

use glam::{DMat4, DVec3, Quat, Vec3};
use pyo3::prelude::*;
use pyo3::types::PyModule;
use strata_mesh::TriMesh;
use strata_mesh::skin::Influences;

use super::{Function, TABLE};
use crate::env::with_module;
use crate::*;

thread_local! {
    /// The entries this thread has called (each test runs on its own thread).
    pub(super) static CALLED: RefCell<BTreeSet<String>> = const { RefCell::new(BTreeSet::new()) };
}

/// How `f` differs from the package: a missing function, or other parameters.
fn mismatch(py: Python<'_>, package: &Bound<'_, PyModule>, f: &Function) -> Option<String> {
    let found = || -> PyResult<Vec<String>> {
        let mut object = package.clone().into_any();
        for part in f.path {
            object = object.getattr(*part)?;
        }
        let signature = py.import("inspect")?.getattr("signature")?.call1((object,))?;
        let mut names: Vec<String> =
            py.import("builtins")?.getattr("list")?.call1((signature.getattr("parameters")?,))?.extract()?;
        // A method's entry leaves out `self`.
        if f.path.len() == 3 && names.first().is_some_and(|n| n == "self") {
            names.remove(0);
        }
        Ok(names)
    };
    match found() {
        Ok(names) if names == f.params => None,
        Ok(names) => {
            Some(format!("{}: the table has ({}), Python ({})", f.qualified(), f.params.join(", "), names.join(", ")))
        }
        Err(e) => Some(format!("{}: {e}", f.qualified())),
    }
}

#[test]
fn every_entry_has_its_python_signature() {
    let (mismatches, checks) = with_module(|py, m| {
        let mismatches: Vec<String> = TABLE.iter().filter_map(|f| mismatch(py, m, f)).collect();
        // And the check itself can fail: a lost parameter, a renamed function.
        let checks = [
            mismatch(py, m, &Function { path: &["read", "cameras"], params: &["stage"] }),
            mismatch(py, m, &Function { path: &["read", "no_such_function"], params: &[] }),
        ];
        Ok((mismatches, checks))
    })
    .unwrap();
    assert_eq!(mismatches, Vec::<String>::new());
    assert!(checks.iter().all(Option::is_some), "{checks:?}");
    // One name per entry: two entries for one function would be a table drifting apart.
    let names: BTreeSet<String> = TABLE.iter().map(|f| f.qualified()).collect();
    assert_eq!(names.len(), TABLE.len());
}

fn triangle() -> TriMesh {
    let mut mesh =
        TriMesh { positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y], triangles: vec![[0, 1, 2]], ..TriMesh::default() };
    mesh.compute_normals();
    mesh
}

fn at(x: f64) -> Xform {
    Xform { translate: DVec3::new(x, 0.0, 0.0), rotate_xyz_deg: Vec3::ZERO, scale: None }
}

/// One layer with a prim for every writer method, and an asset layer it references.
fn write_layers(dir: &Path) -> Result<(), UsdError> {
    let asset = LayerWriter::new(&dir.join("asset.usda"), 24.0)?;
    asset.define("/Rock", "Xform", Some("component"))?;
    asset.set_default_prim("Rock")?;
    asset.save()?;

    let w = LayerWriter::new(&dir.join("geo.usda"), 24.0)?;
    w.define("/World", "Xform", None)?;
    w.define("/World/Ground", "Xform", None)?;
    w.over("/World/Ground")?;
    w.xform("/World/Ground", &at(1.0))?;
    let ground = triangle();
    w.mesh("/World/Ground/Mesh", &ground)?;
    w.double_sided("/World/Ground/Mesh")?;
    w.semantic_label("/World/Ground", "terrain")?;
    w.set_attrs("/World/Ground/Mesh", &[("strata:water:absorption".into(), Value::Color3(Vec3::splat(0.1)))])?;
    w.define("/World/Moving", "Xform", None)?;
    w.xform_samples("/World/Moving", &[(1.0, at(0.0)), (2.0, at(1.0))])?;
    w.define("/World/Asset", "Xform", None)?;
    w.reference("/World/Asset", "asset.usda", false)?;
    w.define("/World/Hidden", "Xform", None)?;
    w.hide("/World/Hidden")?;
    w.define("/World/Ball", "Sphere", None)?;
    w.define("/World/Fog", "Xform", None)?;
    w.set_attrs("/World/Fog", &[("strata:fog:density".into(), Value::Float(0.01))])?;

    w.define("/World/Looks", "Scope", None)?;
    let look = PreviewMaterial {
        diffuse: Vec3::splat(0.5),
        roughness: 0.9,
        metallic: 0.0,
        emissive: Vec3::ZERO,
        color_primvar: None,
        textures: None,
    };
    w.preview_material("/World/Looks/Ground", &look)?;
    let family = [("strata:material:family".to_owned(), Value::Token("terrainGround".into()))];
    w.apply_api("/World/Looks/Ground", "StrataMaterialAPI", &family, &[])?;
    w.material_subset("/World/Ground/Mesh", "ground", &[0], "/World/Looks/Ground")?;
    w.bind_material("/World/Ground/Mesh", "/World/Looks/Ground")?;

    w.define("/World/Rocks", "Xform", None)?;
    w.define("/World/Rocks/Prototypes", "Scope", None)?;
    w.mesh("/World/Rocks/Prototypes/rock", &ground)?;
    let rocks = Instances {
        prototypes: vec!["/World/Rocks/Prototypes/rock".into()],
        proto_indices: vec![0, 0],
        positions: vec![Vec3::X, Vec3::Y],
        orientations: vec![Quat::IDENTITY; 2],
        scales: vec![Vec3::ONE; 2],
        ids: vec![70, 71],
        invisible_ids: vec![],
    };
    w.point_instancer("/World/Rocks/Instancer", &rocks)?;
    let sample = InstancesSample {
        time: 1.0,
        proto_indices: &[0],
        positions: &[Vec3::Z],
        orientations: &[Quat::IDENTITY],
        scales: &[Vec3::ONE],
        velocities: &[Vec3::X],
        ids: &[5],
    };
    w.point_instancer_samples("/World/Rocks/Falling", &rocks.prototypes, &[sample])?;
    let (positions, velocities) = ([Vec3::ZERO, Vec3::Z], [Vec3::X; 2]);
    let drops =
        PointsSample { time: 1.0, positions: &positions, widths: &[0.01; 2], velocities: &velocities, ids: &[1, 2] };
    w.points("/World/Rain", &[drops])?;
    w.mesh("/World/Swell", &ground)?;
    w.mesh_point_samples("/World/Swell", &[(1.0, &ground), (2.0, &ground)])?;
    let water = MeshSample { time: 1.0, mesh: &ground, velocities: &[Vec3::X; 3] };
    w.mesh_samples("/World/River", &[water])?;
    w.volume("/World/Cloud", &[("density", "cloud.vdb")])?;

    let lens = CameraSpec {
        focal_length_mm: 24.0,
        horizontal_aperture_mm: 36.0,
        vertical_aperture_mm: 20.25,
        near: 0.1,
        far: 1000.0,
        focus_distance: 5.0,
    };
    w.define("/World/Cameras", "Scope", None)?;
    w.define("/World/Cameras/Main", "Camera", None)?;
    w.camera("/World/Cameras/Main", &lens)?;
    w.render_settings("/Render/Settings", "/World/Cameras/Main", 16, 9)?;
    w.render_products("/Render/Settings", &[("/Render/camera_0", "/World/Cameras/Main", "camera_0")])?;
    w.define("/World/Lights", "Scope", None)?;
    w.distant_light("/World/Lights/Sun", 3.0, 0.5, Vec3::ONE)?;
    w.sphere_light("/World/Lights/Lamp", 10.0, 0.1, Vec3::ONE)?;
    w.dome_light("/World/Lights/Sky", 1.0, Vec3::ONE)?;

    w.skel_root("/World/Critter")?;
    let joints = ["root".to_owned(), "root/tail".to_owned()];
    w.skeleton("/World/Critter/Skeleton", &joints, &[DMat4::IDENTITY; 2], &[DMat4::IDENTITY; 2])?;
    let pose = JointSample { time: 1.0, translations: &[Vec3::X], rotations: &[Quat::IDENTITY], scales: &[Vec3::ONE] };
    w.skel_animation("/World/Critter/Animation", &joints[1..], &[pose])?;
    w.animation_source("/World/Critter/Skeleton", "/World/Critter/Animation")?;
    let body = SkinnedMeshSpec {
        positions: ground.positions.clone(),
        face_vertex_counts: vec![3],
        face_vertex_indices: vec![0, 1, 2],
        influences: Influences { per_point: 1, joints: vec![0, 1, 1], weights: vec![1.0; 3] },
        geom_bind_transform: DMat4::IDENTITY,
        skeleton: "/World/Critter/Skeleton".into(),
        ..SkinnedMeshSpec::default()
    };
    w.skinned_mesh("/World/Critter/Body", &body, Some(2))?;
    let fur = SkinnedCurvesSpec {
        points: vec![Vec3::ZERO, Vec3::Z],
        curve_vertex_counts: vec![2],
        widths: vec![0.01; 2],
        influences: Influences { per_point: 1, joints: vec![0, 0], weights: vec![1.0; 2] },
        skeleton: "/World/Critter/Skeleton".into(),
        colors: vec![Vec3::ONE],
    };
    w.skinned_curves("/World/Critter/Fur", &fur, Some(2))?;
    w.save()?;

    write_empty_layer(&dir.join("overrides.usda"), "the user's layer")?;
    write_root(
        &dir.join("scene.usda"),
        &["overrides.usda".into(), "geo.usda".into()],
        24.0,
        (1.0, 2.0),
        Some("/Render/Settings"),
    )
}

#[test]
fn every_entry_is_called_on_a_small_stage() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path().join("scene.usda");
    write_layers(dir.path()).unwrap();

    let stage = ComposedStage::open(&root).unwrap();
    assert_eq!(ComposedStage::open_stack(&[dir.path().join("geo.usda")]).unwrap().cameras().unwrap().len(), 1);
    let cameras = stage.cameras_at(Some(1.0)).unwrap();
    // Lengths are stored as floats in tenths of a unit.
    assert_eq!(cameras[0].path, "/World/Cameras/Main");
    assert!((cameras[0].focal_length_mm - 24.0).abs() < 1e-5, "{}", cameras[0].focal_length_mm);
    assert_eq!(stage.world_position_at("/World/Ground", None).unwrap(), Some(DVec3::X));
    let settings = stage.render_resolution().unwrap().unwrap();
    assert_eq!((settings.width, settings.height, settings.product_cameras.len()), (16, 9, 1));
    assert_eq!(stage.bound_material("/World/Ground/Mesh").unwrap().as_deref(), Some("/World/Looks/Ground"));
    assert!(stage.is_animated().unwrap());
    assert_eq!(stage.time_range().unwrap(), (1.0, 2.0));
    let meshes = stage.meshes_at("/World/Ground", None).unwrap();
    assert_eq!((meshes.len(), meshes[0].class.as_str()), (1, "terrain"));
    let river = stage.mesh_velocities_at("/World/River", Some(1.0)).unwrap();
    assert_eq!(river[0].1.len(), 3);
    let critters = stage.skinned_meshes_at("/World/Critter", Some(1.0)).unwrap();
    assert_eq!((critters.len(), critters[0].skeleton.joints.len()), (1, 2));
    assert!(critters[0].pose[1].is_some() && critters[0].pose[0].is_none());
    assert_eq!(stage.spheres_at("/World/Ball", None).unwrap()[0].radius, 1.0);
    assert_eq!(stage.points_at("/World/Rain", Some(1.0)).unwrap()[0].ids, vec![1, 2]);
    assert_eq!(stage.volumes_at("/World/Cloud", None).unwrap()[0].fields[0].name, "density");
    assert_eq!(stage.fogs("/World").unwrap().len(), 1);
    assert_eq!(stage.waters("/World").unwrap()[0].absorption, [0.1f32 as f64; 3]);
    let rocks = stage.instancers_at("/World/Rocks", Some(1.0)).unwrap();
    assert_eq!(rocks.iter().map(|r| r.ids.len()).sum::<usize>(), 3);

    check_stack(&root).unwrap();
    check_layers(&[dir.path().join("overrides.usda")]).unwrap();
    validate(&root).unwrap();
    assert_eq!(material_specs(&root).unwrap()[0].family, "terrainGround");
    assert!(cat(&dir.path().join("geo.usda")).unwrap().contains("def Sphere \"Ball\""));
    assert!(!diff_text("a", "x\n", "b", "y\n").unwrap().is_empty());
    let _ = take_diagnostics(false);
    let image = dir.path().join("tiny.ppm");
    std::fs::write(&image, b"P6\n2 1\n255\n\xff\x00\x00\x00\xff\x00").unwrap();
    assert_eq!(read_image(&image).unwrap()[0].channel("G").unwrap(), vec![0.0, 255.0]);
    let geo = dir.path().join("geo.usda");
    assert!(diff_layers(Some(&geo), Some(&dir.path().join("asset.usda")), 0.0).is_ok());
    let sun = ["/World/Lights/Sun.inputs:intensity".to_owned()];
    assert!(diff_composed(&root, &root, &sun, 0.0).unwrap().is_empty());
    assert!(why(&root, "/World/Rocks/Instancer", None, Some(71)).is_ok());

    let called = CALLED.with(|c| c.borrow().clone());
    let missed: Vec<String> = TABLE.iter().map(|f| f.qualified()).filter(|n| !called.contains(n)).collect();
    assert_eq!(missed, Vec::<String>::new(), "entries this test does not call");
}
