//! The second renderer: Mitsuba 3 reading the composed stage (`strata render --renderer
//! mitsuba`). A stage written by hand with usd-core (no Strata stage) renders, with its
//! depth exact and its untranslatable prim reported; a generated scene agrees with Cycles'
//! UsdPreviewSurface fallback class by class and with the ground truth's depth; a missing
//! environment and a Cycles-only flag are one-line errors.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use strata_usd::read_image;

fn strata(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_strata"));
    cmd.args(args);
    for (k, v) in env {
        cmd.env(k, v);
    }
    cmd.output().unwrap()
}

fn ok(args: &[&str]) -> Output {
    let out = strata(args, &[]);
    assert!(out.status.success(), "strata {args:?}: {}", String::from_utf8_lossy(&out.stderr));
    out
}

fn channel(path: &Path, name: &str) -> Vec<f64> {
    let parts = read_image(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    parts.iter().find_map(|p| p.channel(name)).unwrap_or_else(|| panic!("{name} in {}", path.display()))
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))).unwrap()
}

/// A camera 5 m above a ground quad, looking straight down (so every ground pixel's depth is
/// 5), a sun, a constant dome, a red UsdPreviewSurface on the ground, a Catmull-Clark cube,
/// a sphere, a PointInstancer of three spheres, and a Cylinder, which the translator does not
/// draw and must report.
const HAND_MADE: &str = r#"
import sys
from pxr import Usd, UsdGeom, UsdLux, UsdShade, Sdf, Gf
stage = Usd.Stage.CreateNew(sys.argv[1])
UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.z)
UsdGeom.SetStageMetersPerUnit(stage, 1.0)
world = UsdGeom.Xform.Define(stage, "/World")
stage.SetDefaultPrim(world.GetPrim())
cam = UsdGeom.Camera.Define(stage, "/World/Camera")
cam.CreateFocalLengthAttr(0.35)
cam.CreateHorizontalApertureAttr(0.36)
cam.CreateVerticalApertureAttr(0.27)
cam.CreateClippingRangeAttr(Gf.Vec2f(0.1, 100.0))
cam.AddTranslateOp().Set(Gf.Vec3d(0, 0, 5))
sun = UsdLux.DistantLight.Define(stage, "/World/Sun")
sun.CreateIntensityAttr(3.0)
UsdLux.DomeLight.Define(stage, "/World/Dome").CreateIntensityAttr(0.3)
ground = UsdGeom.Mesh.Define(stage, "/World/Ground")
ground.CreatePointsAttr([(-20, -20, 0), (20, -20, 0), (20, 20, 0), (-20, 20, 0)])
ground.CreateFaceVertexCountsAttr([4])
ground.CreateFaceVertexIndicesAttr([0, 1, 2, 3])
ground.CreateSubdivisionSchemeAttr(UsdGeom.Tokens.none)
mat = UsdShade.Material.Define(stage, "/World/Looks/Red")
sh = UsdShade.Shader.Define(stage, "/World/Looks/Red/Surface")
sh.CreateIdAttr("UsdPreviewSurface")
sh.CreateInput("diffuseColor", Sdf.ValueTypeNames.Color3f).Set(Gf.Vec3f(0.6, 0.05, 0.05))
sh.CreateInput("roughness", Sdf.ValueTypeNames.Float).Set(0.8)
mat.CreateSurfaceOutput().ConnectToSource(sh.ConnectableAPI(), "surface")
UsdShade.MaterialBindingAPI.Apply(ground.GetPrim()).Bind(mat)
cube = UsdGeom.Mesh.Define(stage, "/World/Cube")
pts = [(x, y, z) for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (0.0, 1.0)]
cube.CreatePointsAttr(pts)
cube.CreateFaceVertexCountsAttr([4] * 6)
cube.CreateFaceVertexIndicesAttr([0, 1, 3, 2, 4, 6, 7, 5, 0, 4, 5, 1, 2, 3, 7, 6, 0, 2, 6, 4, 1, 5, 7, 3])
cube.CreateSubdivisionSchemeAttr(UsdGeom.Tokens.catmullClark)
cube.AddTranslateOp().Set(Gf.Vec3d(1.2, 0.8, 0))
ball = UsdGeom.Sphere.Define(stage, "/World/Ball")
ball.CreateRadiusAttr(0.4)
ball.CreateDisplayColorAttr([(0.1, 0.6, 0.1)])
ball.AddTranslateOp().Set(Gf.Vec3d(-1.2, 0.8, 0.4))
pi = UsdGeom.PointInstancer.Define(stage, "/World/Pebbles")
proto = UsdGeom.Sphere.Define(stage, "/World/Pebbles/Prototypes/Pebble")
proto.CreateRadiusAttr(0.2)
pi.CreatePrototypesRel().SetTargets([proto.GetPath()])
pi.CreateProtoIndicesAttr([0, 0, 0])
pi.CreatePositionsAttr([(-1.0, -1.0, 0.2), (0.0, -1.2, 0.2), (1.0, -1.0, 0.2)])
UsdGeom.Cylinder.Define(stage, "/World/Post").AddTranslateOp().Set(Gf.Vec3d(10, 10, 0))
stage.GetRootLayer().Save()
"#;

fn hand_made_stage(dir: &Path) -> PathBuf {
    let stage = dir.join("stage.usda");
    let python = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../.venv/bin/python");
    let out = Command::new(python).args(["-c", HAND_MADE, stage.to_str().unwrap()]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    stage
}

/// The translator's own numerics, in Mitsuba's environment: the specular layer's mean albedo
/// (a smooth dielectric of index 1.5 reflects 9.2 % of diffuse light, a rough one less), a
/// white dielectric within 10 % of energy balance at any view angle (its base is weighted by
/// the mean albedo, so it gains at grazing views: 1.09 at a cosine of 0.15), and a NaN pixel
/// repaired from its neighbours.
const NUMERICS: &str = r#"
import sys
sys.path.insert(0, sys.argv[1])
import numpy as np
import mitsuba as mi
mi.set_variant("scalar_rgb")
from strata_mitsuba.materials import specular_albedo, _constant
from strata_mitsuba.output import repair_non_finite
smooth, rough = specular_albedo(1e-3, 1.5), specular_albedo(0.81, 1.5)
assert abs(smooth - 0.092) < 0.004, smooth
assert 0.005 < rough < smooth, (rough, smooth)
w = 2.0 * (1.0 - specular_albedo(0.25, 1.5))
bsdf = mi.load_dict({"type": "blendbsdf", "weight": 0.5,
    "bsdf_0": {"type": "diffuse", "reflectance": _constant((w, w, w))},
    "bsdf_1": {"type": "roughconductor", "distribution": "ggx", "alpha": 0.25, "eta": 1.5,
               "k": 0.0, "specular_reflectance": _constant((2.0, 2.0, 2.0))}})
rng = np.random.default_rng(1)
for mu in (1.0, 0.7, 0.4, 0.15):
    si = mi.SurfaceInteraction3f()
    si.wi, si.sh_frame = mi.Vector3f(np.sqrt(1 - mu * mu), 0, mu), mi.Frame3f([0, 0, 1])
    albedo = np.mean([bsdf.sample(mi.BSDFContext(), si, float(rng.random()),
                                  mi.Point2f(*rng.random(2)))[1][0] for _ in range(4000)])
    assert 0.9 < albedo < 1.1, (mu, albedo)
rgb = np.full((3, 3, 3), 0.5)
rgb[1, 1] = np.nan
fixed, count = repair_non_finite(rgb)
assert count == 1 and np.allclose(fixed, 0.5), (count, fixed)
"#;

#[test]
fn the_translators_numerics_hold() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let python = root.join(".venv-mitsuba/bin/python");
    let render = root.join("render");
    let out = Command::new(python).args(["-c", NUMERICS, render.to_str().unwrap()]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn a_hand_written_stage_renders_with_exact_depth_and_its_gaps_named() {
    let tmp = tempfile::tempdir().unwrap();
    let stage = hand_made_stage(tmp.path());
    let s = stage.to_str().unwrap();
    let out = ok(&["render", s, "--renderer", "mitsuba", "--resolution", "64x48", "--samples", "4"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    let render = tmp.path().join("render-mitsuba");
    for f in ["preview.png", "image.exr", "depth.exr", "render.json"] {
        assert!(render.join(f).is_file(), "{f} missing");
    }
    let report = json(&render.join("render.json"));
    // The Cylinder is reported, once, in render.json and on one line of stderr.
    let gaps = report["untranslated"].as_object().unwrap();
    let cylinder = &gaps["prim type Cylinder"];
    assert_eq!(cylinder["prims"], serde_json::json!(["/World/Post"]), "{gaps:?}");
    let lines: Vec<&str> = stderr.lines().filter(|l| l.contains("untranslated")).collect();
    assert_eq!(lines.len(), 1, "{stderr}");
    assert!(lines[0].contains("/World/Post"), "{}", lines[0]);
    assert_eq!(report["scene"]["instances"], 3);
    assert_eq!(report["scene"]["subdivided_meshes"], 1);

    // Every ground pixel is 5 m down the view axis; the objects stand nearer.
    let depth = channel(&render.join("depth.exr"), "Z");
    let ground: Vec<f64> = depth.iter().copied().filter(|d| (d - 5.0).abs() < 0.05).collect();
    assert!(ground.len() > depth.len() / 2, "{} of {} pixels see the ground", ground.len(), depth.len());
    let worst = ground.iter().map(|d| (d - 5.0).abs() / 5.0).fold(0.0, f64::max);
    assert!(worst < 1e-4, "ground depth off by {worst}");
    assert!(depth.iter().any(|d| *d < 4.5), "no object nearer than the ground");
    // The red ground is red, the sun lights it.
    let (r, g) = (channel(&render.join("image.exr"), "R"), channel(&render.join("image.exr"), "G"));
    let corner = 2 * 64 + 2;
    assert!(r[corner] > 0.02 && r[corner] > 4.0 * g[corner], "ground colour {} {}", r[corner], g[corner]);
}

#[test]
fn the_same_stage_and_seed_render_the_same_image() {
    let tmp = tempfile::tempdir().unwrap();
    let stage = hand_made_stage(tmp.path());
    let s = stage.to_str().unwrap();
    let args = ["render", s, "--renderer", "mitsuba", "--resolution", "32x24", "--samples", "2"];
    ok(&args);
    let first = std::fs::read(tmp.path().join("render-mitsuba/image.exr")).unwrap();
    ok(&args);
    assert!(first == std::fs::read(tmp.path().join("render-mitsuba/image.exr")).unwrap(), "image differs");
}

#[test]
fn a_missing_environment_or_a_cycles_flag_is_one_line() {
    let tmp = tempfile::tempdir().unwrap();
    let stage = tmp.path().join("stage.usda");
    std::fs::write(&stage, "#usda 1.0\n").unwrap();
    let s = stage.to_str().unwrap();
    let out = strata(&["render", s, "--renderer", "mitsuba"], &[("STRATA_VENV_MITSUBA", "/nonexistent/venv-mitsuba")]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(stderr.contains("/nonexistent/venv-mitsuba") && stderr.contains("scripts/bootstrap"), "{stderr}");
    for flag in [&["--denoise"][..], &["--preview-surface"], &["--adaptive-threshold", "0.1"], &["--device", "optix"]] {
        let mut args = vec!["render", s, "--renderer", "mitsuba"];
        args.extend_from_slice(flag);
        let out = strata(&args, &[]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{flag:?}: {stderr}");
        assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
        assert!(stderr.contains("Cycles-only"), "{stderr}");
    }
    assert!(!tmp.path().join("render-mitsuba").exists(), "a refused render wrote output");
}

/// Seed 1's plain at 320x180 (at 160x90 its dense grass leaves too few pixels away from every
/// edge), its weather off (Mitsuba does not draw the clouds, a stated gap,
/// and their shadow darkened Cycles' ground threefold on seed 3), rendered by Cycles' fallback
/// and by Mitsuba: the comparison per class (classes over 200 pixels) and of depth.
fn plain_against_cycles() -> strata_bench::mitsuba::Comparison {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("s");
    let d = dir.to_str().unwrap();
    ok(&["generate", "--seed", "1", "--out", d, "--resolution", "320x180", "--no-render"]);
    let muted = "#usda 1.0\nover \"World\" {\n    over \"Weather\" (active = false) {}\n}\n";
    std::fs::write(dir.join("overrides.usda"), muted).unwrap();
    ok(&["render", d, "--preview-surface", "--samples", "8"]);
    ok(&["render", d, "--renderer", "mitsuba", "--samples", "8"]);
    let cmp = strata_bench::mitsuba::compare(
        &dir.join("gt"),
        &dir.join("render-preview-surface"),
        &dir.join("render-mitsuba"),
    )
    .unwrap();
    let compared = cmp.classes.iter().filter(|c| c.pixels > 200).count();
    assert!(cmp.classes.iter().any(|c| c.class == "terrain" && c.pixels > 200) && compared >= 2, "{:?}", cmp.classes);
    cmp
}

/// The classes whose mean radiance differs from Cycles' by `limit` or more, described.
fn classes_off_by(cmp: &strata_bench::mitsuba::Comparison, limit: f64) -> Vec<String> {
    cmp.classes
        .iter()
        .filter(|c| c.pixels > 200 && c.relative_difference() >= limit)
        .map(|c| {
            format!(
                "{}: cycles {:.4?} mitsuba {:.4?} ({:.1}%)",
                c.class,
                c.cycles,
                c.mitsuba,
                100.0 * c.relative_difference()
            )
        })
        .collect()
}

/// The second renderer's target: depth within 1e-3 of the ground truth's (median over pixels
/// away from edges) and each class's mean radiance within 15 % of Cycles' fallback render of
/// the same stage. A lost texture, a light or a BSDF translated wrong fails it (Mitsuba's own
/// principled BSDF put the plain's trees 15.3 % and its ground 13.2 % over Cycles').
#[test]
fn a_generated_scene_has_ground_truth_depth_and_cycles_colours_within_15_percent() {
    let cmp = plain_against_cycles();
    assert!(cmp.depth_pixels > 1000, "{} interior pixels", cmp.depth_pixels);
    assert!(cmp.depth_median < 1e-3, "median relative depth difference {}", cmp.depth_median);
    let off = classes_off_by(&cmp, 0.15);
    assert!(off.is_empty(), "{}", off.join("; "));
}
