//! Ground truth against an analytic stage: a ground plane, a sphere and a box at known places,
//! a camera with known intrinsics, and an independent ray caster written here from those
//! numbers alone. The camera and the sphere move between frames 1 and 2, for flow.

use std::path::Path;

use glam::{DVec3, Vec3};
use strata_gt::{GtOptions, object_id};
use strata_mesh::TriMesh;
use strata_usd::{CameraSpec, LayerWriter, Value, Xform, read_image, write_root};

const W: usize = 192;
const H: usize = 128;
/// 24 mm lens on a 36 mm sensor spanning 192 px.
const F: f64 = 128.0;
const PITCH_DEG: f64 = 20.0;
const CAM_1: DVec3 = DVec3::new(0.0, 0.0, 6.0);
const CAM_2: DVec3 = DVec3::new(0.3, 0.2, 6.1);
const BALL_RADIUS: f64 = 1.0;
const BOX_CENTRE: DVec3 = DVec3::new(4.0, 12.0, 1.0);
const BALL_MOVE: DVec3 = DVec3::new(0.5, 0.0, 0.0);

fn ball_1() -> DVec3 {
    CAM_1 + forward() * 10.0
}

fn forward() -> DVec3 {
    let p = PITCH_DEG.to_radians();
    DVec3::new(0.0, p.cos(), -p.sin())
}

fn up() -> DVec3 {
    let p = PITCH_DEG.to_radians();
    DVec3::new(0.0, p.sin(), p.cos())
}

/// The world ray through the centre of pixel (x, y), scaled so its forward component is 1
/// (so the ray parameter is planar depth).
fn ray(x: usize, y: usize) -> DVec3 {
    let u = (x as f64 + 0.5 - W as f64 / 2.0) / F;
    let v = (y as f64 + 0.5 - H as f64 / 2.0) / F;
    forward() + DVec3::X * u - up() * v
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Thing {
    Sky,
    Ground,
    Ball,
    Boxed,
}

/// Nearest analytic hit: (what, planar depth, world normal).
fn cast(origin: DVec3, d: DVec3, ball: DVec3) -> (Thing, f64, DVec3) {
    let mut best = (Thing::Sky, f64::INFINITY, DVec3::ZERO);
    if d.z < 0.0 {
        let t = -origin.z / d.z;
        let p = origin + d * t;
        if p.x.abs() <= 500.0 && p.y.abs() <= 500.0 {
            best = (Thing::Ground, t, DVec3::Z);
        }
    }
    let oc = origin - ball;
    let (a, b, c) = (d.length_squared(), oc.dot(d), oc.length_squared() - BALL_RADIUS * BALL_RADIUS);
    let disc = b * b - a * c;
    if disc >= 0.0 {
        let t = (-b - disc.sqrt()) / a;
        if t > 0.0 && t < best.1 {
            best = (Thing::Ball, t, (origin + d * t - ball).normalize());
        }
    }
    // Slabs of the box [centre - 1, centre + 1].
    let (lo, hi) = (BOX_CENTRE - DVec3::ONE, BOX_CENTRE + DVec3::ONE);
    let (mut t0, mut t1, mut axis) = (0.0f64, f64::INFINITY, 0);
    for k in 0..3 {
        let (o, dk) = (origin[k], d[k]);
        let (a, b) = ((lo[k] - o) / dk, (hi[k] - o) / dk);
        let (near, far) = (a.min(b), a.max(b));
        if near > t0 {
            t0 = near;
            axis = k;
        }
        t1 = t1.min(far);
    }
    if t0 <= t1 && t0 > 0.0 && t0 < best.1 {
        let mut n = DVec3::ZERO;
        n[axis] = -d[axis].signum();
        best = (Thing::Boxed, t0, n);
    }
    best
}

fn to_opencv(n: DVec3) -> DVec3 {
    DVec3::new(n.dot(DVec3::X), -n.dot(up()), n.dot(forward()))
}

fn project(cam: DVec3, p: DVec3) -> (f64, f64) {
    let c = p - cam;
    let depth = c.dot(forward());
    (W as f64 / 2.0 + F * c.dot(DVec3::X) / depth, H as f64 / 2.0 - F * c.dot(up()) / depth)
}

fn write_stage(dir: &Path) -> std::path::PathBuf {
    let layer = dir.join("analytic.usda");
    let w = LayerWriter::new(&layer, 24.0).unwrap();
    w.define("/World", "Xform", None).unwrap();
    let ground = TriMesh {
        positions: vec![
            Vec3::new(-500.0, -500.0, 0.0),
            Vec3::new(500.0, -500.0, 0.0),
            Vec3::new(500.0, 500.0, 0.0),
            Vec3::new(-500.0, 500.0, 0.0),
        ],
        triangles: vec![[0, 1, 2], [0, 2, 3]],
        ..TriMesh::default()
    };
    w.mesh("/World/Ground", &ground).unwrap();
    w.semantic_label("/World/Ground", "ground").unwrap();
    w.define("/World/Ball", "Sphere", None).unwrap();
    w.set_attrs("/World/Ball", &[("radius".into(), Value::Double(BALL_RADIUS))]).unwrap();
    let at = |p: DVec3| Xform { translate: p, rotate_xyz_deg: Vec3::ZERO, scale: None };
    w.xform_samples("/World/Ball", &[(1.0, at(ball_1())), (2.0, at(ball_1() + BALL_MOVE))]).unwrap();
    w.semantic_label("/World/Ball", "ball").unwrap();
    w.define("/World/Box", "Cube", None).unwrap();
    w.set_attrs("/World/Box", &[("size".into(), Value::Double(2.0))]).unwrap();
    w.xform("/World/Box", &at(BOX_CENTRE)).unwrap();
    w.define("/World/Cam", "Camera", None).unwrap();
    let spec = CameraSpec {
        focal_length_mm: 24.0,
        horizontal_aperture_mm: 36.0,
        vertical_aperture_mm: 24.0,
        near: 0.1,
        far: 10_000.0,
        focus_distance: 0.0,
    };
    w.camera("/World/Cam", &spec).unwrap();
    let tilt = Vec3::new((90.0 - PITCH_DEG) as f32, 0.0, 0.0);
    let cam = |p: DVec3| Xform { translate: p, rotate_xyz_deg: tilt, scale: None };
    w.xform_samples("/World/Cam", &[(1.0, cam(CAM_1)), (2.0, cam(CAM_2))]).unwrap();
    w.define("/Render", "Scope", None).unwrap();
    w.render_settings("/Render/Settings", "/World/Cam", W as u32, H as u32).unwrap();
    w.save().unwrap();
    let root = dir.join("scene.usda");
    write_root(&root, &["analytic.usda".into()], 24.0, (1.0, 2.0), Some("/Render/Settings")).unwrap();
    root
}

struct Gt {
    depth: Vec<f64>,
    normal: [Vec<f64>; 3],
    fitted: [Vec<f64>; 3],
    aware: [Vec<f64>; 3],
    instance: Vec<f64>,
    boundary: Vec<f64>,
    flow: [Vec<f64>; 2],
}

fn read(out: &Path, frame: u32) -> Gt {
    let part = |name: &str| read_image(&out.join(format!("camera_0/{name}_{frame:04}.exr"))).unwrap().remove(0);
    let (depth, normal, seg, boundary, flow) =
        (part("depth"), part("normal"), part("segmentation"), part("boundary"), part("flow"));
    assert_eq!((depth.width, depth.height), (W, H));
    Gt {
        depth: depth.channel("Z").unwrap(),
        normal: ["geometric.X", "geometric.Y", "geometric.Z"].map(|c| normal.channel(c).unwrap()),
        fitted: ["fitted.X", "fitted.Y", "fitted.Z"].map(|c| normal.channel(c).unwrap()),
        aware: ["fittedOcclusionAware.X", "fittedOcclusionAware.Y", "fittedOcclusionAware.Z"]
            .map(|c| normal.channel(c).unwrap()),
        instance: seg.channel("instance").unwrap(),
        boundary: boundary.channel("Y").unwrap(),
        flow: ["flow.X", "flow.Y"].map(|c| flow.channel(c).unwrap()),
    }
}

/// Pixels whose 3x3 neighbourhood all see the same analytic thing (away from edges).
fn interior(things: &[Thing]) -> Vec<bool> {
    (0..W * H)
        .map(|i| {
            let (x, y) = (i % W, i / W);
            x > 0
                && y > 0
                && x + 1 < W
                && y + 1 < H
                && (0..9).all(|k| things[(y + k / 3 - 1) * W + x + k % 3 - 1] == things[i])
        })
        .collect()
}

#[test]
fn depth_normals_ids_boundaries_and_flow_match_the_analytic_scene() {
    let tmp = tempfile::tempdir().unwrap();
    let root = write_stage(tmp.path());
    let out = tmp.path().join("gt");
    let report = strata_gt::run(&root, &out, &GtOptions::default()).unwrap();
    assert_eq!(report.frames, vec![1, 2]);
    let gt = read(&out, 1);

    let casts: Vec<(Thing, f64, DVec3)> = (0..W * H).map(|i| cast(CAM_1, ray(i % W, i / W), ball_1())).collect();
    let things: Vec<Thing> = casts.iter().map(|c| c.0).collect();
    for t in [Thing::Sky, Thing::Ground, Thing::Ball, Thing::Boxed] {
        assert!(things.iter().filter(|&&x| x == t).count() > 50, "{t:?} is in view");
    }
    let inner = interior(&things);
    let id_of = |t: Thing| match t {
        Thing::Sky => 0,
        Thing::Ground => object_id("/World/Ground", None, 0),
        Thing::Ball => object_id("/World/Ball", None, 0),
        Thing::Boxed => object_id("/World/Box", None, 0),
    };
    let (mut worst_depth, mut worst_angle, mut checked) = (0.0f64, 0.0f64, 0);
    for i in (0..W * H).filter(|&i| inner[i]) {
        let (thing, depth, normal) = casts[i];
        assert_eq!(gt.instance[i] as u32, id_of(thing), "instance id at pixel {i}");
        if thing == Thing::Sky {
            assert!(gt.depth[i].is_infinite(), "sky is +inf");
            continue;
        }
        worst_depth = worst_depth.max((gt.depth[i] - depth).abs() / depth);
        let n = DVec3::new(gt.normal[0][i], gt.normal[1][i], gt.normal[2][i]);
        worst_angle = worst_angle.max(n.angle_between(to_opencv(normal)).to_degrees());
        checked += 1;
    }
    assert!(checked > 10_000, "{checked}");
    assert!(worst_depth < 1e-5, "relative depth error {worst_depth}");
    assert!(worst_angle < 0.1, "normal error {worst_angle} degrees");

    // Depth-fitted normals on the flat ground: the occlusion-aware fit never mixes in the
    // ball or the box, so it stays exact up to their silhouettes; the plain fit does not.
    let vec = |n: &[Vec<f64>; 3], i: usize| DVec3::new(n[0][i], n[1][i], n[2][i]);
    let (mut aware_worst, mut plain_off, mut aware_valid) = (0.0f64, 0, 0);
    for i in (0..W * H).filter(|&i| things[i] == Thing::Ground && gt.instance[i] as u32 == id_of(Thing::Ground)) {
        let truth = to_opencv(DVec3::Z);
        let aware = vec(&gt.aware, i);
        if aware.is_finite() {
            aware_valid += 1;
            aware_worst = aware_worst.max(aware.angle_between(truth).to_degrees());
        }
        if vec(&gt.fitted, i).angle_between(truth).to_degrees() > 5.0 {
            plain_off += 1;
        }
    }
    assert!(aware_valid > 10_000, "{aware_valid}");
    assert!(aware_worst < 0.5, "occlusion-aware fitted normal off by {aware_worst} degrees");
    assert!(plain_off > 20, "the plain fit mixes across silhouettes ({plain_off} pixels)");

    // The sphere sits on the optical axis: its silhouette is a circle about the image centre.
    let radius = F * (BALL_RADIUS / (100.0 - BALL_RADIUS * BALL_RADIUS).sqrt());
    let centre = (W as f64 / 2.0, H as f64 / 2.0);
    let distance = |i: usize| {
        let (x, y) = ((i % W) as f64 + 0.5 - centre.0, (i / W) as f64 + 0.5 - centre.1);
        (x * x + y * y).sqrt()
    };
    let near_circle: Vec<usize> =
        (0..W * H).filter(|&i| gt.boundary[i] > 0.5 && (distance(i) - radius).abs() < 3.0).collect();
    for &i in &near_circle {
        assert!(
            (distance(i) - radius).abs() <= 1.0,
            "boundary pixel {i} is {} px from the circle",
            distance(i) - radius
        );
    }
    for k in 0..64 {
        let a = k as f64 / 64.0 * std::f64::consts::TAU;
        let p = (centre.0 + radius * a.cos(), centre.1 + radius * a.sin());
        let covered = near_circle.iter().any(|&i| {
            let (x, y) = ((i % W) as f64 + 0.5, (i / W) as f64 + 0.5);
            (x - p.0).hypot(y - p.1) <= 1.5
        });
        assert!(covered, "no boundary pixel near the silhouette at angle {a}");
    }

    // Flow: reproject frame 1's depth with the two camera poses (the ball also moves).
    let mut errors = Vec::new();
    for i in (0..W * H).filter(|&i| inner[i] && things[i] != Thing::Sky) {
        let world = CAM_1 + ray(i % W, i / W) * gt.depth[i];
        let moved = if things[i] == Thing::Ball { world + BALL_MOVE } else { world };
        let (x, y) = project(CAM_2, moved);
        let (fx, fy) = (x - ((i % W) as f64 + 0.5), y - ((i / W) as f64 + 0.5));
        errors.push((fx - gt.flow[0][i]).hypot(fy - gt.flow[1][i]));
    }
    errors.sort_by(f64::total_cmp);
    let median = errors[errors.len() / 2];
    assert!(median < 0.01, "median end-point error {median} px");
    assert!(errors[errors.len() * 99 / 100] < 0.05, "99th percentile {}", errors[errors.len() * 99 / 100]);

    // Frame 2 sees the ball where it moved to.
    let gt2 = read(&out, 2);
    let ball_id = f64::from(object_id("/World/Ball", None, 0));
    let (x, y) = project(CAM_2, ball_1() + BALL_MOVE);
    assert_eq!(gt2.instance[y as usize * W + x as usize], ball_id);
}

#[test]
fn infinigen_layout_and_objects_are_written() {
    let tmp = tempfile::tempdir().unwrap();
    let root = write_stage(tmp.path());
    let out = tmp.path().join("gt");
    strata_gt::run(&root, &out, &GtOptions { stereo_baseline: Some(0.075), ..GtOptions::default() }).unwrap();
    let types = [
        ("Depth", "npy"),
        ("Depth", "png"),
        ("SurfaceNormal", "npy"),
        ("SurfaceNormal", "png"),
        ("InstanceSegmentation", "npz"),
        ("InstanceSegmentation", "png"),
        ("ObjectSegmentation", "npz"),
        ("ObjectSegmentation", "png"),
        ("Flow3D", "npy"),
        ("OcclusionBoundaries", "png"),
        ("camview", "npz"),
        ("Objects", "json"),
    ];
    for (kind, ext) in types {
        for (cam, frame) in [(0, 1), (1, 1), (0, 2)] {
            let f = out.join(format!("frames/{kind}/camera_{cam}/{kind}_0_0_{frame:04}_{cam}.{ext}"));
            assert!(f.is_file(), "{}", f.display());
        }
    }
    // Nothing else under frames/: Infinigen's loader takes every folder there for a type.
    let mut folders: Vec<String> = std::fs::read_dir(out.join("frames"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    folders.sort();
    let mut expected: Vec<&str> = types.iter().map(|t| t.0).collect();
    expected.dedup();
    expected.sort();
    assert_eq!(folders, expected);
    let json = std::fs::read_to_string(out.join("frames/Objects/camera_0/Objects_0_0_0001_0.json")).unwrap();
    let list: serde_json::Value = serde_json::from_str(&json).unwrap();
    let ball = list.as_array().unwrap().iter().find(|o| o["name"] == "/World/Ball").expect("the ball is seen");
    assert!(ball["object_index"].as_i64().unwrap() >= 1, "0 is sky");
    assert_eq!(ball["instance_ids"], serde_json::json!([[0, 0, 0]]));
    assert_eq!(ball["model_matrices"][0][3], serde_json::json!([0.0, 0.0, 0.0, 1.0]));
    assert_eq!(ball["tags"], serde_json::json!(["ball"]));
    let text = std::fs::read_to_string(out.join("objects.json")).unwrap();
    let objects: serde_json::Value = serde_json::from_str(&text).unwrap();
    let entry = objects["objects"].as_array().unwrap().iter().find(|o| o["prim_path"] == "/World/Ball");
    let entry = entry.unwrap_or_else(|| panic!("no ball in {text}"));
    let ball = object_id("/World/Ball", None, 0);
    assert_eq!(entry["id"], ball, "{text}");
    assert_eq!(entry["class"], "ball");
    assert_eq!(objects["classes"]["ball"], entry["class_id"]);
    // One object per line.
    assert_eq!(
        text.lines().filter(|l| l.contains("\"prim_path\"")).count(),
        objects["objects"].as_array().unwrap().len()
    );

    // The stereo partner sees the ball shifted left by f * baseline / depth.
    let left = read_image(&out.join("camera_0/segmentation_0001.exr")).unwrap().remove(0).channel("instance").unwrap();
    let right = read_image(&out.join("camera_1/segmentation_0001.exr")).unwrap().remove(0).channel("instance").unwrap();
    let centroid = |ids: &[f64]| {
        let xs: Vec<f64> = (0..W * H).filter(|&i| ids[i] as u32 == ball).map(|i| (i % W) as f64).collect();
        xs.iter().sum::<f64>() / xs.len() as f64
    };
    let shift = centroid(&left) - centroid(&right);
    let expected = F * 0.075 / 10.0;
    assert!((shift - expected).abs() < 0.3, "disparity {shift} px, expected about {expected}");
}

#[test]
fn a_stage_without_a_camera_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let layer = tmp.path().join("empty.usda");
    let w = LayerWriter::new(&layer, 24.0).unwrap();
    w.define("/World", "Xform", None).unwrap();
    w.save().unwrap();
    let err = strata_gt::run(&layer, &tmp.path().join("gt"), &GtOptions::default()).err().unwrap().to_string();
    assert!(err.ends_with("the stage has no camera"), "{err}");
    assert!(!tmp.path().join("gt").exists(), "nothing written");
}
