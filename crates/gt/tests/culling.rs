//! Skipping the back faces of closed prototypes must not change what any sample sees.

use glam::{DMat4, DVec3, Mat4, Quat, Vec3};
use strata_core::Seed;
use strata_gt::{Camera, Instance, InstancerObject, Object, Prototype, Scene, rasterize};
use strata_usd::StageCamera;

fn scene(cull: bool, mirror: bool, enclose: bool) -> Scene {
    let rock = strata_assets::boulder(&strata_assets::BoulderParams { detail: 3, ..Default::default() }, Seed(3));
    let mut proto = Prototype::merge(vec![rock]);
    assert!(proto.closed_winding.is_some(), "boulders are closed and consistently wound");
    if !cull {
        proto.closed_winding = None;
    }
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
    let stage = StageCamera {
        path: "/c".into(),
        to_world: DMat4::from_translation(DVec3::new(0.0, 0.0, 1.0)) * DMat4::from_rotation_x(80f64.to_radians()),
        focal_length_mm: 24.0,
        horizontal_aperture_mm: 36.0,
        vertical_aperture_mm: 24.0,
        near: 0.05,
        far: 1000.0,
    };
    let camera = Camera::from_stage(&stage, 96, 64);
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
