//! Skipping the back faces of closed prototypes, and instances hidden behind nearer
//! surfaces, must not change what any sample sees.

use glam::{DMat4, DVec3, Mat4, Quat, Vec3};
use strata_core::Seed;
use strata_gt::{Camera, Instance, InstancerObject, MeshObject, Object, Prototype, Scene, rasterize, rasterize_with};
use strata_usd::StageCamera;

fn rock(cull: bool) -> Prototype {
    let rock = strata_assets::boulder(&strata_assets::BoulderParams { detail: 3, ..Default::default() }, Seed(3));
    let mut proto = Prototype::merge(vec![rock]);
    assert!(proto.closed_winding.is_some(), "boulders are closed and consistently wound");
    if !cull {
        proto.closed_winding = None;
    }
    proto
}

/// 96x64, `height` metres up, looking 10 degrees below the horizon along +Y.
fn camera(height: f64) -> Camera {
    let stage = StageCamera {
        path: "/c".into(),
        to_world: DMat4::from_translation(DVec3::new(0.0, 0.0, height)) * DMat4::from_rotation_x(80f64.to_radians()),
        focal_length_mm: 24.0,
        horizontal_aperture_mm: 36.0,
        vertical_aperture_mm: 24.0,
        near: 0.05,
        far: 1000.0,
    };
    Camera::from_stage(&stage, 96, 64)
}

fn scene(cull: bool, mirror: bool, enclose: bool) -> Scene {
    let proto = rock(cull);
    let mut scene = Scene::default();
    let mut instances = Vec::new();
    for k in 0..40u32 {
        let scale = if mirror && k % 2 == 0 { Vec3::new(-1.0, 1.0, 1.0) } else { Vec3::ONE };
        let at = Vec3::new((k % 8) as f32 * 2.5 - 9.0, 6.0 + (k / 8) as f32 * 3.0, 0.0);
        let transform = Mat4::from_scale_rotation_translation(scale, Quat::from_rotation_z(k as f32 * 0.7), at);
        scene.objects.push(Object {
            path: "/Rocks".into(),
            instance: Some(i64::from(k)),
            class: String::new(),
            generator: String::new(),
            id: 0,
        });
        instances.push(Instance { object: k, proto: 0, transform });
    }
    if enclose {
        // One rock around the camera: culling must be off for it.
        let transform =
            Mat4::from_scale_rotation_translation(Vec3::splat(3.0), Quat::IDENTITY, Vec3::new(0.0, 0.0, 0.2));
        scene.objects.push(Object {
            path: "/Rocks".into(),
            instance: Some(99),
            class: String::new(),
            generator: String::new(),
            id: 0,
        });
        instances.push(Instance { object: 40, proto: 0, transform });
    }
    scene.instancers.push(InstancerObject { prototypes: vec![proto], instances });
    scene.assign_ids();
    scene
}

#[test]
fn back_face_culling_is_exact() {
    let camera = camera(1.0);
    for (mirror, enclose) in [(false, false), (true, false), (false, true)] {
        let culled = rasterize(&scene(true, mirror, enclose), &camera, &[1, 2]);
        let full = rasterize(&scene(false, mirror, enclose), &camera, &[1, 2]);
        for (a, b) in culled.iter().zip(&full) {
            assert_eq!(a.object, b.object, "mirror {mirror}");
            assert_eq!(a.triangle, b.triangle, "mirror {mirror}");
            assert_eq!(a.inv_depth, b.inv_depth, "mirror {mirror}");
        }
        let seen = |o: u32| full[0].object.iter().filter(|&&x| x == o).count();
        if enclose {
            assert!(seen(40) > 1000, "the enclosing rock fills the view");
        } else {
            let in_view = (0..40).filter(|&o| seen(o) > 10).count();
            assert!(in_view > 5, "{in_view} rocks in view");
        }
    }
}

/// A field of rocks in rows running away from the camera, from 3 m (one crossing the near
/// plane) to 400 m, with a wall at 57 m drawn first: the rows behind it and most of each row
/// behind nearer ones are skipped unexpanded, the rocks just in front of the wall (a few
/// percent nearer) are not, and no sample at either scale changes.
#[test]
fn occlusion_culling_is_exact() {
    let camera = camera(2.5);
    let mut scene = Scene::default();
    let object = |path: &str, instance: Option<i64>| Object {
        path: path.into(),
        instance,
        class: String::new(),
        generator: String::new(),
        id: 0,
    };
    let mut instances = Vec::new();
    for k in 0..600u32 {
        let (column, row) = ((k % 12) as f32, (k / 12) as f32);
        let at = Vec3::new(column * 1.9 - 11.0, 3.0 + row * row * 0.16, (row * 0.7).sin() * 0.3);
        let scale = Vec3::splat(0.9 + 0.02 * (k % 7) as f32);
        let transform = Mat4::from_scale_rotation_translation(scale, Quat::from_rotation_z(k as f32 * 1.3), at);
        scene.objects.push(object("/Rocks", Some(i64::from(k))));
        instances.push(Instance { object: k, proto: 0, transform });
    }
    scene.instancers.push(InstancerObject { prototypes: vec![rock(true)], instances });
    scene.objects.push(object("/Wall", None));
    let wall = [(-40.0, -2.0), (40.0, -2.0), (40.0, 30.0), (-40.0, 30.0)].map(|(x, z)| Vec3::new(x, 57.0, z));
    scene.meshes.push(MeshObject { object: 600, positions: wall.to_vec(), triangles: vec![[0, 1, 2], [0, 2, 3]] });
    scene.assign_ids();
    let (culled, skipped) = rasterize_with(&scene, &camera, &[1, 2], true);
    let (full, none) = rasterize_with(&scene, &camera, &[1, 2], false);
    assert_eq!(none, 0);
    assert!(skipped > 200, "only {skipped} hidden draws skipped");
    for (a, b) in culled.iter().zip(&full) {
        assert_eq!(a.object, b.object, "scale {}", a.scale);
        assert_eq!(a.triangle, b.triangle, "scale {}", a.scale);
        assert_eq!(a.inv_depth, b.inv_depth, "scale {}", a.scale);
    }
    let front_of_wall = (12 * 17..12 * 19).filter(|&o| full[1].object.contains(&o)).count();
    assert!(front_of_wall > 3, "rocks just in front of the wall are seen ({front_of_wall})");
    assert!(full[0].object.contains(&600), "the wall shows between them");
}
