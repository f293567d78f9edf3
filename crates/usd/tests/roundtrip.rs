//! Writes layers through usd-core and reads them back composed: what the stages rely on.

use glam::{DVec3, Quat, Vec3};
use strata_mesh::height_grid;
use strata_usd::{
    CameraSpec, ComposedStage, Instances, LayerWriter, PreviewMaterial, Value, Xform, cat, validate, write_root,
};

fn write_scene(dir: &std::path::Path) -> std::path::PathBuf {
    let geo = dir.join("geo.usdc");
    let w = LayerWriter::new(&geo, 24.0).unwrap();
    w.define("/World", "Xform", None).unwrap();
    w.define("/World/Terrain", "Xform", None).unwrap();
    let mut ground = height_grid((0.0, 0.0), (4.0, 4.0), (4, 4), |x, _| 0.5 * x);
    ground.compute_normals();
    ground.colors = vec![Vec3::splat(0.3); ground.positions.len()];
    ground.attributes.push(("altitude".into(), ground.positions.iter().map(|p| p.z).collect()));
    w.mesh("/World/Terrain/Ground", &ground).unwrap();
    w.xform(
        "/World/Terrain",
        &Xform { translate: DVec3::new(10.0, 0.0, 0.0), rotate_xyz_deg: Vec3::ZERO, scale: None },
    )
    .unwrap();
    w.define("/World/Looks", "Scope", None).unwrap();
    let look = PreviewMaterial {
        diffuse: Vec3::splat(0.5),
        roughness: 0.9,
        metallic: 0.0,
        emissive: Vec3::ZERO,
        color_primvar: Some("displayColor".into()),
        textures: None,
    };
    w.preview_material("/World/Looks/Ground", &look).unwrap();
    w.apply_api(
        "/World/Looks/Ground",
        "StrataMaterialAPI",
        &[("strata:material:family".into(), Value::Token("terrainGround".into()))],
        &[],
    )
    .unwrap();
    w.bind_material("/World/Terrain/Ground", "/World/Looks/Ground").unwrap();
    w.semantic_label("/World/Terrain", "terrain").unwrap();

    w.define("/World/Scatter", "Xform", None).unwrap();
    w.define("/World/Scatter/Rocks", "Xform", None).unwrap();
    w.define("/World/Scatter/Rocks/Prototypes", "Scope", None).unwrap();
    w.define("/World/Scatter/Rocks/Prototypes/cube", "Xform", None).unwrap();
    let cube = height_grid((0.0, 0.0), (1.0, 1.0), (1, 1), |_, _| 0.0);
    w.mesh("/World/Scatter/Rocks/Prototypes/cube/Mesh", &cube).unwrap();
    let instances = Instances {
        prototypes: vec!["/World/Scatter/Rocks/Prototypes/cube".into()],
        proto_indices: vec![0, 0, 0],
        positions: vec![Vec3::new(1.0, 0.0, 0.0), Vec3::new(2.0, 0.0, 0.0), Vec3::new(3.0, 0.0, 0.0)],
        orientations: vec![Quat::IDENTITY; 3],
        scales: vec![Vec3::ONE, Vec3::splat(2.0), Vec3::ONE],
        ids: vec![70, 71, 72],
        invisible_ids: vec![71],
    };
    w.point_instancer("/World/Scatter/Rocks/Instancer", &instances).unwrap();
    w.save().unwrap();

    let cam = dir.join("camera.usda");
    let w = LayerWriter::new(&cam, 24.0).unwrap();
    w.define("/World", "Xform", None).unwrap();
    w.define("/World/Cameras", "Scope", None).unwrap();
    let spec = CameraSpec {
        focal_length_mm: 24.0,
        horizontal_aperture_mm: 36.0,
        vertical_aperture_mm: 20.25,
        near: 0.1,
        far: 1000.0,
        focus_distance: 5.0,
    };
    w.define("/World/Cameras/Main", "Camera", None).unwrap();
    w.camera("/World/Cameras/Main", &spec).unwrap();
    w.xform(
        "/World/Cameras/Main",
        &Xform { translate: DVec3::new(1.0, 2.0, 3.0), rotate_xyz_deg: Vec3::new(90.0, 0.0, 0.0), scale: None },
    )
    .unwrap();
    w.render_settings("/Render/Settings", "/World/Cameras/Main", 160, 90).unwrap();
    w.save().unwrap();

    let root = dir.join("scene.usda");
    write_root(&root, &["geo.usdc".into(), "camera.usda".into()], 24.0, (1.0, 1.0), Some("/Render/Settings")).unwrap();
    root
}

#[test]
fn layers_round_trip_through_the_composed_stage() {
    let dir = tempfile::tempdir().unwrap();
    let root = write_scene(dir.path());
    let stage = ComposedStage::open(&root).unwrap();

    let cams = stage.cameras().unwrap();
    assert_eq!(cams.len(), 1);
    let cam = &cams[0];
    assert!((cam.focal_length_mm - 24.0).abs() < 1e-4, "{}", cam.focal_length_mm);
    assert!((cam.horizontal_aperture_mm - 36.0).abs() < 1e-4);
    assert!((cam.position() - DVec3::new(1.0, 2.0, 3.0)).length() < 1e-9);
    // rotateX(90) turns the camera's -Z view axis to +Y.
    assert!((cam.forward() - DVec3::Y).length() < 1e-6, "{:?}", cam.forward());
    let res = stage.render_resolution().unwrap().unwrap();
    assert_eq!((res.width, res.height, res.camera.as_str()), (160, 90, "/World/Cameras/Main"));

    let meshes = stage.meshes("/World/Terrain").unwrap();
    assert_eq!(meshes.len(), 1);
    let (lo, hi) = meshes[0].mesh.bounds().unwrap();
    assert_eq!((lo.x, hi.x, hi.z), (10.0, 14.0, 2.0), "world space includes the parent's translate");
    assert_eq!(meshes[0].mesh.triangle_count(), 32);

    let inst = stage.instancers("/World").unwrap();
    assert_eq!(inst.len(), 1);
    assert_eq!(inst[0].ids, vec![70, 72], "invisibleIds hides instance 71");
    assert_eq!(inst[0].transforms[1].w_axis.truncate(), Vec3::new(3.0, 0.0, 0.0));
    assert_eq!(inst[0].prototypes[0].1[0].triangle_count(), 2);
}

#[test]
fn written_scene_validates_and_cats() {
    let dir = tempfile::tempdir().unwrap();
    let root = write_scene(dir.path());
    let errors: Vec<_> = validate(&root).unwrap().into_iter().filter(|f| f.is_error()).collect();
    assert!(errors.is_empty(), "{errors:?}");
    let text = cat(&dir.path().join("geo.usdc")).unwrap();
    assert!(text.starts_with("#usda 1.0"), "{}", &text[..40]);
    assert!(text.contains("int64[] invisibleIds = [71]"), "{text}");
    assert!(text.contains("token strata:material:family = \"terrainGround\""));
    assert!(!text.contains(dir.path().to_str().unwrap()), "no absolute paths in layers");
}

#[test]
fn missing_metadata_is_reported() {
    let dir = tempfile::tempdir().unwrap();
    let bare = dir.path().join("bare.usda");
    std::fs::write(&bare, "#usda 1.0\ndef Xform \"World\" {}\n").unwrap();
    let findings = validate(&bare).unwrap();
    assert!(findings.iter().any(|f| f.is_error() && f.message.contains("metersPerUnit")), "{findings:?}");
}

#[test]
fn unreadable_layer_names_its_path() {
    let err = cat(std::path::Path::new("/nonexistent/x.usdc")).unwrap_err().to_string();
    assert!(err.starts_with("/nonexistent/x.usdc:"), "{err}");
}

/// A fog authored by hand with only its density reads with StrataFogAPI's fallbacks, the values
/// the render side reads too (schemas/schema.usda states them once); an applied schema with a
/// value overrides them.
#[test]
fn unauthored_fog_values_are_the_schemas_fallbacks() {
    let dir = tempfile::tempdir().unwrap();
    let layer = dir.path().join("fog.usda");
    let w = LayerWriter::new(&layer, 24.0).unwrap();
    w.define("/World", "Xform", None).unwrap();
    w.define("/World/HandFog", "Scope", None).unwrap();
    w.set_attrs("/World/HandFog", &[(strata_usd::tokens::fog::DENSITY.into(), Value::Float(0.02))]).unwrap();
    w.define("/World/Fog", "Scope", None).unwrap();
    let attrs = [
        (strata_usd::tokens::fog::DENSITY.into(), Value::Float(0.01)),
        (strata_usd::tokens::fog::FALLOFF_HEIGHT.into(), Value::Float(35.0)),
    ];
    w.apply_api("/World/Fog", strata_usd::tokens::fog::API, &attrs, &[]).unwrap();
    w.save().unwrap();

    let stage = ComposedStage::open(&layer).unwrap();
    let fogs = stage.fogs("/World").unwrap();
    let by_path = |p: &str| fogs.iter().find(|f| f.0 == p).unwrap_or_else(|| panic!("{p} in {fogs:?}"));
    let hand = by_path("/World/HandFog");
    assert_eq!((hand.1 as f32, hand.2, hand.3), (0.02, 200.0, 0.0), "density as authored, the rest the schema's");
    let applied = by_path("/World/Fog");
    assert_eq!((applied.1 as f32, applied.2, applied.3), (0.01, 35.0, 0.0));
}
