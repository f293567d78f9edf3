//! UsdSkel skinning, end to end on a synthetic asset: a tube of three joints that bends over
//! four frames while its SkelRoot moves and turns. Strata writes it (`LayerWriter`'s skel
//! calls), reads it back (`skinned_meshes_at`), poses it (`strata_mesh::skin`) and grounds
//! truth on it; usd-core's own `UsdSkel.BakeSkinning`, run in a separate `.venv` python, is
//! the reference.

mod common;

use std::path::{Path, PathBuf};

use glam::{DMat4, DVec3, Quat, Vec2, Vec3};
use strata_gt::{Camera, Frame, FrameOptions, GtOptions, Scene};
use strata_mesh::skin::Influences;
use strata_usd::{ComposedStage, JointSample, LayerWriter, PartSubset, PreviewMaterial, SkinnedMeshSpec, Xform};

const FRAMES: (i64, i64) = (1, 4);
const W: usize = 320;
const H: usize = 180;
const RINGS: usize = 27;
const SIDES: usize = 16;
const LENGTH: f32 = 2.6;
const BODY: &str = "/World/Tube/Body";
const SKIN: &str = "/World/Looks/Skin";
/// A flat quad near the tip, bound rigidly to the tip joint.
const FEATHER: &str = "/World/Tube/Feather";

fn joints() -> Vec<String> {
    ["root", "root/mid", "root/mid/tip"].map(String::from).to_vec()
}

/// Joints one metre apart along +Z; bound where they rest.
fn rest_transforms() -> Vec<DMat4> {
    [0.0, 1.0, 1.0].map(|z| DMat4::from_translation(DVec3::Z * z)).to_vec()
}

fn bind_transforms() -> Vec<DMat4> {
    strata_mesh::skin::forward_kinematics(&[None, Some(0), Some(1)], &rest_transforms())
}

/// The bend at `time`: the middle joint turns about Y, the tip half as much again and grows.
fn pose(time: f64) -> (Vec<Vec3>, Vec<Quat>, Vec<Vec3>) {
    let a = 0.1 + 0.25 * (time as f32 - 1.0);
    let translations = vec![Vec3::ZERO, Vec3::Z, Vec3::Z];
    let rotations = vec![Quat::from_rotation_z(0.05), Quat::from_rotation_y(a), Quat::from_rotation_y(0.5 * a)];
    let scales = vec![Vec3::ONE, Vec3::ONE, Vec3::new(1.0, 1.0, 1.0 + 0.1 * (time as f32 - 1.0))];
    (translations, rotations, scales)
}

/// Mesh space sits 0.3 m below skeleton space and turned a little, so geomBindTransform matters.
fn geom_bind() -> DMat4 {
    DMat4::from_translation(DVec3::new(0.0, 0.0, 0.3)) * DMat4::from_rotation_z(0.4)
}

/// A tube of quads around the Z axis, weighted smoothly over the three joints by height.
fn tube(skeleton: &str) -> SkinnedMeshSpec {
    let mut spec = SkinnedMeshSpec {
        geom_bind_transform: geom_bind(),
        skeleton: skeleton.into(),
        influences: Influences { per_point: 3, ..Influences::default() },
        ..SkinnedMeshSpec::default()
    };
    let to_skel = geom_bind();
    for r in 0..RINGS {
        let z = LENGTH * r as f32 / (RINGS - 1) as f32 - 0.3;
        for s in 0..SIDES {
            let angle = std::f32::consts::TAU * s as f32 / SIDES as f32;
            let radial = Vec3::new(angle.cos(), angle.sin(), 0.0);
            spec.positions.push(radial * 0.15 + Vec3::Z * z);
            spec.normals.push(radial);
            let height = to_skel.transform_point3(DVec3::new(0.0, 0.0, f64::from(z))).z as f32;
            let hat = |c: f32| (1.0 - (height - c).abs()).max(0.0);
            let w = [hat(0.0).max(f32::from(height < 0.0)), hat(1.0), if height > 2.0 { 1.0 } else { hat(2.0) }];
            let sum: f32 = w.iter().sum();
            spec.influences.joints.extend([0, 1, 2]);
            spec.influences.weights.extend(w.map(|x| x / sum));
        }
    }
    for r in 0..RINGS - 1 {
        for s in 0..SIDES {
            let (a, b) = ((r * SIDES + s) as u32, (r * SIDES + (s + 1) % SIDES) as u32);
            spec.face_vertex_counts.push(4);
            spec.face_vertex_indices.extend([a, b, b + SIDES as u32, a + SIDES as u32]);
            spec.uvs.extend(
                [(s, r), (s + 1, r), (s + 1, r + 1), (s, r + 1)]
                    .map(|(u, v)| Vec2::new(u as f32 / SIDES as f32, v as f32 / (RINGS - 1) as f32)),
            );
        }
    }
    let faces = spec.face_vertex_counts.len() as i32;
    spec.subsets = vec![
        PartSubset { name: "base".into(), faces: (0..faces / 2).collect(), material: None },
        PartSubset { name: "top".into(), faces: (faces / 2..faces).collect(), material: Some(SKIN.into()) },
    ];
    spec
}

fn feather() -> SkinnedMeshSpec {
    let corners = [(0.15, 2.0), (0.6, 2.1), (0.6, 2.4), (0.15, 2.3)];
    SkinnedMeshSpec {
        positions: corners.iter().map(|&(x, z)| Vec3::new(x, 0.0, z)).collect(),
        face_vertex_counts: vec![4],
        face_vertex_indices: vec![0, 1, 2, 3],
        normals: vec![Vec3::NEG_Y; 4],
        influences: Influences::rigid(2),
        geom_bind_transform: DMat4::IDENTITY,
        skeleton: "/World/Tube/Skel".into(),
        ..SkinnedMeshSpec::default()
    }
}

/// The stage: a camera 5 m in front of the tube (looking along +Y), render settings, and the
/// SkelRoot moving along X and turning about Z.
fn write_stage(dir: &Path, mesh: &SkinnedMeshSpec) -> PathBuf {
    write_stage_animating(dir, mesh, &[0, 1, 2])
}

fn side_camera(w: &LayerWriter, eye: DVec3) {
    common::side_camera(w, eye, (W as u32, H as u32));
}

/// The stage with an animation that names only `animated` (skeleton joint indices, in that
/// order): the others keep their rest transforms.
fn write_stage_animating(dir: &Path, mesh: &SkinnedMeshSpec, animated: &[usize]) -> PathBuf {
    let path = dir.join("tube.usda");
    let w = LayerWriter::new(&path, 24.0).unwrap();
    side_camera(&w, DVec3::new(0.3, -5.0, 1.2));
    let skin = PreviewMaterial {
        diffuse: Vec3::new(0.6, 0.4, 0.3),
        roughness: 0.7,
        metallic: 0.0,
        emissive: Vec3::ZERO,
        color_primvar: None,
        textures: None,
    };
    w.preview_material(SKIN, &skin).unwrap();
    w.skel_root("/World/Tube").unwrap();
    let moves: Vec<(f64, Xform)> = (FRAMES.0..=FRAMES.1)
        .map(|f| {
            let t = (f - 1) as f64;
            let x = Xform {
                translate: DVec3::new(0.2 * t, 0.0, 0.0),
                rotate_xyz_deg: Vec3::new(0.0, 0.0, 5.0 * t as f32),
                scale: None,
            };
            (f as f64, x)
        })
        .collect();
    w.xform_samples("/World/Tube", &moves).unwrap();
    w.semantic_label("/World/Tube", "creature").unwrap();
    w.skeleton("/World/Tube/Skel", &joints(), &bind_transforms(), &rest_transforms()).unwrap();
    let pick = |v: Vec<Vec3>| animated.iter().map(|&j| v[j]).collect::<Vec<_>>();
    let poses: Vec<_> = (FRAMES.0..=FRAMES.1)
        .map(|f| {
            let (t, r, s) = pose(f as f64);
            (f as f64, pick(t), animated.iter().map(|&j| r[j]).collect::<Vec<_>>(), pick(s))
        })
        .collect();
    let samples: Vec<JointSample> = poses
        .iter()
        .map(|(time, t, r, s)| JointSample { time: *time, translations: t, rotations: r, scales: s })
        .collect();
    let names: Vec<String> = animated.iter().map(|&j| joints()[j].clone()).collect();
    w.skel_animation("/World/Tube/Skel/Anim", &names, &samples).unwrap();
    w.animation_source("/World/Tube/Skel", "/World/Tube/Skel/Anim").unwrap();
    w.skinned_mesh(BODY, mesh, None).unwrap();
    w.skinned_mesh(FEATHER, &feather(), Some(3)).unwrap();
    w.save().unwrap();
    path
}

/// usd-core in its own process: `UsdSkel.Cache` must find the skinning, then
/// `UsdSkel.BakeSkinning` bakes every frame; the baked points come back in world space.
const BAKE: &str = r#"
import sys
import numpy as np
from pxr import Gf, Usd, UsdGeom, UsdSkel
path, out, body, first, last = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4]), int(sys.argv[5])
stage = Usd.Stage.Open(path)
prim = stage.GetPrimAtPath(body)
cache = UsdSkel.Cache()
cache.Populate(UsdSkel.Root.Find(prim), Usd.PrimDefaultPredicate)
query = cache.GetSkinningQuery(prim)
if not query or not query.HasJointInfluences():
    sys.exit("UsdSkel.Cache found no skinning for " + body)
skel = cache.GetSkelQuery(UsdSkel.BindingAPI(prim).GetInheritedSkeleton())
if not skel or not skel.GetAnimQuery():
    sys.exit("UsdSkel.Cache found no skeleton or animation query")
if not UsdSkel.BakeSkinning(stage.Traverse(), Gf.Interval(first, last)):
    sys.exit("UsdSkel.BakeSkinning failed")
mesh = UsdGeom.Mesh(prim)
frames = []
for t in range(first, last + 1):
    p = np.asarray(mesh.GetPointsAttr().Get(t), dtype=np.float64)
    n = np.asarray(mesh.GetNormalsAttr().Get(t), dtype=np.float64)
    m = np.asarray(UsdGeom.XformCache(t).GetLocalToWorldTransform(prim), dtype=np.float64)
    n = n @ np.linalg.inv(m[:3, :3]).T
    frames += [p @ m[:3, :3] + m[3, :3], n / np.linalg.norm(n, axis=1, keepdims=True)]
np.stack(frames).astype("<f8").tofile(out)
"#;

/// usd-core's skinned world points and unit normals of one mesh, per frame of `FRAMES`.
struct Baked {
    points: Vec<Vec<DVec3>>,
    normals: Vec<Vec<DVec3>>,
}

fn baked_prim(stage: &Path, prim: &str) -> Baked {
    let out = stage.with_extension("baked.f64");
    let python = strata_usd::environment().venv.join("bin/python");
    let frames = [FRAMES.0.to_string(), FRAMES.1.to_string()];
    let status = std::process::Command::new(python)
        .args(["-c", BAKE])
        .arg(stage)
        .arg(&out)
        .arg(prim)
        .args(frames)
        .status()
        .unwrap();
    assert!(status.success(), "the usd-core bake failed");
    let bytes = std::fs::read(&out).unwrap();
    let values: Vec<f64> = bytes.chunks_exact(8).map(|b| f64::from_le_bytes(b.try_into().unwrap())).collect();
    let frames = (FRAMES.1 - FRAMES.0 + 1) as usize;
    let per_frame = values.len() / (2 * frames);
    assert_eq!(values.len(), 2 * per_frame * frames);
    let mut arrays = values.chunks(per_frame).map(|f| f.chunks(3).map(|p| DVec3::new(p[0], p[1], p[2])).collect());
    let (mut points, mut normals) = (Vec::new(), Vec::new());
    while let (Some(p), Some(n)) = (arrays.next(), arrays.next()) {
        points.push(p);
        normals.push(n);
    }
    Baked { points, normals }
}

#[test]
fn skinning_matches_usd_bake_skinning_and_the_stage_validates() {
    let dir = tempfile::tempdir().unwrap();
    let path = write_stage(dir.path(), &tube("/World/Tube/Skel"));
    let findings = strata_usd::validate(&path).unwrap();
    eprintln!("UsdValidation: {findings:?}");
    let errors: Vec<_> = findings.into_iter().filter(|f| f.is_error()).collect();
    assert!(errors.is_empty(), "{errors:?}");
    // What every strata command checks first: no opinion without effect.
    assert_eq!(strata_usd::check_stack(&path).unwrap(), Vec::<String>::new());
    let (error, normal_error) = largest_bake_error(&path, BODY);
    eprintln!(
        "largest difference to UsdSkel.BakeSkinning over frames {FRAMES:?}: {error:.3e} m, normals {normal_error:.3e}"
    );
    assert!(error < 1e-5, "{error} m from UsdSkel.BakeSkinning");
    assert!(normal_error < 1e-5, "normals {normal_error} from UsdSkel.BakeSkinning's");
    // The comparison means something only if the tube really bends and moves.
    let stage = ComposedStage::open(&path).unwrap();
    let [first, last] = [FRAMES.0, FRAMES.1].map(|f| stage.skinned_meshes_at("/", Some(f as f64)).unwrap().remove(0));
    assert_eq!(first.path, BODY);
    assert_eq!(first.class, "creature");
    let motion = first.posed().iter().zip(last.posed()).map(|(a, b)| (*a - b).length()).fold(0.0, f64::max);
    assert!(motion > 0.5, "the tube moved only {motion} m");
    assert_eq!(stage.bound_material(&format!("{BODY}/top")).unwrap().as_deref(), Some(SKIN));
    assert_eq!(stage.bound_material(&format!("{BODY}/base")).unwrap(), None);
    // A skinned mesh is never also a rigid one.
    assert!(stage.meshes_at("/", Some(1.0)).unwrap().iter().all(|m| m.path != BODY));
}

/// Strata's posed points and normals against usd-core's bake at every frame: the largest
/// distance (m) and the largest normal difference.
fn largest_bake_error(path: &Path, prim: &str) -> (f64, f64) {
    let reference = baked_prim(path, prim);
    let stage = ComposedStage::open(path).unwrap();
    let (mut worst, mut worst_normal) = (0.0f64, 0.0f64);
    for (k, frame) in (FRAMES.0..=FRAMES.1).enumerate() {
        let found = stage.skinned_meshes_at("/", Some(frame as f64)).unwrap();
        let mesh = found.into_iter().find(|m| m.path == prim).unwrap();
        let posed = mesh.posed();
        worst = posed.iter().zip(&reference.points[k]).map(|(a, b)| (*a - *b).length()).fold(worst, f64::max);
        let normals = mesh.posed_normals();
        assert_eq!(normals.len(), posed.len());
        worst_normal = normals
            .iter()
            .zip(&reference.normals[k])
            .map(|(a, b)| (a.as_dvec3() - *b).length())
            .fold(worst_normal, f64::max);
    }
    (worst, worst_normal)
}

#[test]
fn a_sparse_reordered_animation_leaves_the_other_joints_at_rest_as_usd_does() {
    let dir = tempfile::tempdir().unwrap();
    let path = write_stage_animating(dir.path(), &tube("/World/Tube/Skel"), &[2, 0]);
    let stage = ComposedStage::open(&path).unwrap();
    let mesh = &stage.skinned_meshes_at("/", Some(2.0)).unwrap()[0];
    assert!(mesh.pose[0].is_some() && mesh.pose[1].is_none() && mesh.pose[2].is_some());
    let (error, normal_error) = largest_bake_error(&path, BODY);
    assert!(error < 1e-5, "{error} m from UsdSkel.BakeSkinning");
    assert!(normal_error < 1e-5, "normals {normal_error} from UsdSkel.BakeSkinning's");
}

#[test]
fn a_rigidly_bound_feather_follows_its_joint_as_usd_does() {
    let dir = tempfile::tempdir().unwrap();
    let path = write_stage(dir.path(), &tube("/World/Tube/Skel"));
    // Written as UsdSkel's rigid binding: one constant block of influences.
    assert!(std::fs::read_to_string(&path).unwrap().contains(r#"interpolation = "constant""#));
    let (error, normal_error) = largest_bake_error(&path, FEATHER);
    assert!(error < 1e-5, "{error} m from UsdSkel.BakeSkinning");
    assert!(normal_error < 1e-5, "normals {normal_error} from UsdSkel.BakeSkinning's");
}

#[test]
fn flow_follows_the_skinned_surface_to_the_next_frame() {
    let dir = tempfile::tempdir().unwrap();
    let path = write_stage(dir.path(), &tube("/World/Tube/Skel"));
    let (pixels, largest_flow, worst) = largest_flow_error(&path, BODY);
    eprintln!("{pixels} tube pixels, flow up to {largest_flow:.2} px, end-point error up to {worst:.3e} px");
    assert!(pixels > 2000, "the tube covers only {pixels} pixels");
    assert!(largest_flow > 3.0, "the tube barely moves: {largest_flow} px");
    assert!(worst < 0.01, "end-point error {worst} px");
}

/// Over `FRAMES`, on every pixel of `prim`: the ground truth's flow against the same surface
/// point (same triangle, same barycentrics) skinned by usd-core at t+1 and projected. Returns
/// the pixels compared, the largest flow and the largest end-point error (px).
fn largest_flow_error(path: &Path, prim: &str) -> (usize, f64, f64) {
    let reference = baked_prim(path, prim);
    let stage = ComposedStage::open(path).unwrap();
    let camera_at = |t: f64| {
        let cams = stage.cameras_at(Some(t)).unwrap();
        Camera::from_stage(&cams[0], W, H)
    };
    let mut worst = 0.0f64;
    let (mut pixels, mut largest_flow) = (0, 0.0f64);
    for frame in FRAMES.0..FRAMES.1 {
        let t = frame as f64;
        let scene = Scene::load(&stage, t, false).unwrap();
        let next = Scene::load(&stage, t + 1.0, false).unwrap();
        let (camera, next_camera) = (camera_at(t), camera_at(t + 1.0));
        let gt = Frame::compute(&scene, &camera, &FrameOptions::default());
        let flow = gt.flow(&scene, &camera, &next, &next_camera);
        let body = scene.meshes.iter().find(|m| scene.objects[m.object as usize].path == prim).unwrap();
        let after = &reference.points[(frame + 1 - FRAMES.0) as usize];
        for (i, hit) in gt.hits.iter().enumerate() {
            let Some(hit) = hit.filter(|h| h.object == body.object) else { continue };
            let tri = body.triangles[hit.triangle as usize];
            let moved: DVec3 = (0..3).map(|c| after[tri[c] as usize] * hit.bary[c]).sum();
            let (x1, y1) = next_camera.project(next_camera.to_camera(moved));
            let (x0, y0) = ((i % W) as f64 + 0.5, (i / W) as f64 + 0.5);
            let [dx, dy, _] = flow.pixels[i];
            worst = worst.max((x0 + f64::from(dx) - x1).hypot(y0 + f64::from(dy) - y1));
            largest_flow = largest_flow.max(f64::from(dx).hypot(f64::from(dy)));
            pixels += 1;
        }
    }
    (pixels, largest_flow, worst)
}

/// A walking big cat as the creatures stage writes it, seen side on from 4 m.
fn creature_stage(dir: &Path) -> PathBuf {
    let spot = strata_stage_creatures::Spot { position: Vec3::ZERO, heading: 0.0, travel: 0.0 };
    let cat =
        common::Cast { prim: "/World/Cat".into(), template: strata_creatures::Template::Carnivore, seed: 3, spot };
    common::creature_stage(dir, &[cat], 2, FRAMES, DVec3::new(0.4, -4.0, 0.6), (W as u32, H as u32))
}

#[test]
fn a_walking_creature_skins_and_flows_as_usd_bakes_it() {
    let dir = tempfile::tempdir().unwrap();
    let path = creature_stage(dir.path());
    let body = "/World/Cat/Body";
    let (error, normal_error) = largest_bake_error(&path, body);
    eprintln!("walking cat: {error:.3e} m from UsdSkel.BakeSkinning, normals {normal_error:.3e}");
    assert!(error < 1e-5, "{error} m from UsdSkel.BakeSkinning");
    assert!(normal_error < 1e-4, "normals {normal_error} from UsdSkel.BakeSkinning's");
    let (pixels, largest_flow, worst) = largest_flow_error(&path, body);
    eprintln!("{pixels} cat pixels, flow up to {largest_flow:.2} px, end-point error up to {worst:.3e} px");
    assert!(pixels > 2000, "the cat covers only {pixels} pixels");
    assert!(largest_flow > 1.0, "the cat barely moves: {largest_flow} px");
    assert!(worst < 0.01, "end-point error {worst} px");
}

#[test]
fn skinned_meshes_get_stable_ids_and_their_class_in_ground_truth() {
    let dir = tempfile::tempdir().unwrap();
    let path = write_stage(dir.path(), &tube("/World/Tube/Skel"));
    let stage = ComposedStage::open(&path).unwrap();
    let ids: Vec<_> = [1.0, 3.0]
        .map(|t| {
            let scene = Scene::load(&stage, t, false).unwrap();
            let o = scene.objects.iter().find(|o| o.path == BODY).unwrap().clone();
            (o.id, o.class)
        })
        .to_vec();
    assert_eq!(ids[0], ids[1]);
    assert_eq!(ids[0].1, "creature");
    // The posed surface differs between the frames.
    let a = Scene::load(&stage, 1.0, false).unwrap();
    let b = Scene::load(&stage, 3.0, false).unwrap();
    assert_eq!(a.meshes.len(), 2);
    assert_ne!(a.meshes[0].positions, b.meshes[0].positions);
}

#[test]
fn a_mesh_bound_to_a_missing_skeleton_is_one_line_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let path = write_stage(dir.path(), &tube("/World/Tube/Nowhere"));
    let stage = ComposedStage::open(&path).unwrap();
    let err = stage.skinned_meshes_at("/", Some(1.0)).unwrap_err().to_string();
    assert_eq!(err, "mesh /World/Tube/Body: skel:skeleton targets /World/Tube/Nowhere, which is not a Skeleton");
    // Ground truth stops on it and writes nothing.
    let out = dir.path().join("gt");
    let options = GtOptions { frames: Some((1, 1)), ..GtOptions::default() };
    let err = strata_gt::run(&path, &out, &options).unwrap_err().to_string();
    assert!(!err.contains('\n') && err.contains("/World/Tube/Nowhere"), "{err}");
    assert!(!out.exists() || std::fs::read_dir(&out).unwrap().next().is_none());
}

#[test]
fn a_joint_index_out_of_range_is_one_line_naming_the_mesh() {
    let mut mesh = tube("/World/Tube/Skel");
    mesh.influences.joints[7] = 3;
    // The writer refuses it when it knows the skeleton ...
    let dir = tempfile::tempdir().unwrap();
    let w = LayerWriter::new(&dir.path().join("refused.usda"), 24.0).unwrap();
    let err = w.skinned_mesh(BODY, &mesh, Some(3)).unwrap_err().to_string();
    assert_eq!(err, "skinned mesh /World/Tube/Body: joint index 3 out of range (3 joints)");
    // ... and the reader refuses a layer that has one anyway.
    let path = write_stage(dir.path(), &mesh);
    let stage = ComposedStage::open(&path).unwrap();
    let err = stage.skinned_meshes_at("/", Some(1.0)).unwrap_err().to_string();
    assert_eq!(err, "mesh /World/Tube/Body: joint index 3 out of range (3 joints)");
}

#[test]
fn a_skeleton_whose_parent_comes_after_its_child_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let w = LayerWriter::new(&dir.path().join("skeleton.usda"), 24.0).unwrap();
    let joints = ["root/mid", "root"].map(String::from);
    let err = w.skeleton("/Skel", &joints, &[DMat4::IDENTITY; 2], &[DMat4::IDENTITY; 2]).unwrap_err().to_string();
    eprintln!("{err}");
    assert!(err.starts_with("skeleton /Skel: ") && !err.contains('\n'), "{err}");
}

#[test]
fn the_skel_layer_is_byte_identical_when_written_again() {
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let mesh = tube("/World/Tube/Skel");
    let (first, second) = (write_stage(a.path(), &mesh), write_stage(b.path(), &mesh));
    assert_eq!(std::fs::read(first).unwrap(), std::fs::read(second).unwrap());
}

#[test]
fn strata_gt_writes_the_skinned_tube_with_its_class() {
    let dir = tempfile::tempdir().unwrap();
    let path = write_stage(dir.path(), &tube("/World/Tube/Skel"));
    let out = dir.path().join("gt");
    let options = GtOptions { frames: Some((1, 2)), infinigen_root: Some(dir.path().into()), ..GtOptions::default() };
    let report = strata_gt::run(&path, &out, &options).unwrap();
    assert_eq!(report.frames, vec![1, 2]);
    let objects = std::fs::read_to_string(out.join("objects.json")).unwrap();
    assert!(objects.contains(BODY) && objects.contains(FEATHER) && objects.contains("creature"), "{objects}");
}
