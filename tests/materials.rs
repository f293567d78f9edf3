//! The material library end to end: the listing, every family built by the render side and
//! rendered on the contact sheet, baked fallback textures, the fallback against the full
//! shaders, the grey-card exposure, bad material overrides and missing textures. (Ground truth
//! on displaced terrain is in gt_vs_cycles.rs.)

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use strata_usd::read_image;

fn strata(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_strata")).args(args).output().expect("strata runs")
}

fn ok(args: &[&str]) -> String {
    let out = strata(args);
    assert!(out.status.success(), "strata {args:?}: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

fn channel(path: &Path, name: &str) -> Vec<f64> {
    let parts = read_image(path).unwrap();
    parts.iter().find_map(|p| p.channel(name)).unwrap_or_else(|| panic!("{name} in {}", path.display()))
}

/// A scene of `biome`, seed 1, at 160x90, layers only.
fn generate(dir: &Path, biome: &str) {
    let d = dir.to_str().unwrap();
    ok(&["generate", "--seed", "1", "--biome", biome, "--out", d, "--resolution", "160x90", "--no-render", "--no-gt"]);
}

/// Switches the seed's weather off in the user's layer: these tests look at surfaces in
/// sunlight, and clouds or fog between them and the sun (or the camera) are not theirs to judge.
fn without_weather(dir: &Path) {
    let text = "#usda 1.0\nover \"World\" {\n    over \"Weather\" (active = false) {}\n}\n";
    std::fs::write(dir.join("overrides.usda"), text).unwrap();
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Pixel indices per rendered object: render.json's prim -> pass index, the EXR's index pass.
fn pixels_by_prim(render: &Path) -> BTreeMap<String, Vec<usize>> {
    let index = channel(&render.join("passes.exr"), "ViewLayer.Object Index.X");
    let objects = json(&render.join("render.json"))["objects"].clone();
    let mut out = BTreeMap::new();
    for (prim, o) in objects.as_object().unwrap() {
        let k = o["pass_index"].as_f64().unwrap();
        let px: Vec<usize> = (0..index.len()).filter(|&i| index[i] == k).collect();
        out.insert(prim.clone(), px);
    }
    out
}

fn mean_std(v: impl Iterator<Item = f64> + Clone) -> (f64, f64) {
    let n = v.clone().count() as f64;
    let mean = v.clone().sum::<f64>() / n;
    (mean, (v.map(|x| (x - mean).powi(2)).sum::<f64>() / n).sqrt())
}

#[test]
fn the_listing_names_every_family_its_relief_and_rejects_unknown_ones() {
    let all = ok(&["materials"]);
    let heads: Vec<&str> = all.lines().filter(|l| !l.starts_with(' ')).collect();
    assert!(heads.len() >= 44, "{} families", heads.len());
    for f in [
        "sand",
        "wet_sand",
        "cracked_ground",
        "sandstone",
        "lava",
        "water",
        "granite",
        "bark",
        "tiger",
        "giraffe",
        "bone",
        "coral",
        "shell",
        "urchin",
        "kelp",
        "jellyfish",
    ] {
        assert!(heads.iter().any(|h| h.starts_with(&format!("{f} ("))), "no {f}");
    }
    assert!(heads.iter().any(|h| h.starts_with("sand (terrain, displaces geometry")));
    assert!(heads.iter().any(|h| h.starts_with("granite (rock, bump only")));
    assert!(heads.iter().any(|h| h.starts_with("jellyfish (marine, bump only")));
    let bad = strata(&["materials", "sandd"]);
    let err = String::from_utf8_lossy(&bad.stderr);
    assert_eq!(bad.status.code(), Some(2));
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("unknown material family `sandd`"), "{err}");
}

#[test]
fn every_family_builds_in_blender_and_renders_neither_black_nor_uniform() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("sheet");
    let d = dir.to_str().unwrap();
    ok(&["materials", "--sheet", d, "--resolution", "640x360", "--samples", "4"]);
    let render = dir.join("render");
    let report = json(&render.join("render.json"));
    let materials = report["materials"].as_object().unwrap();
    let listing = ok(&["materials"]);
    let families: Vec<&str> =
        listing.lines().filter(|l| !l.starts_with(' ')).filter_map(|l| l.split(' ').next()).collect();
    for f in &families {
        let m = &materials[&format!("/World/Looks/{f}")];
        assert_eq!(m["shader"], "procedural", "{f}: {m}");
    }
    // The albedo pass shows the pattern without sampling noise; the normal pass the bump.
    let exr = render.join("passes.exr");
    let albedo: Vec<Vec<f64>> =
        ["R", "G", "B"].iter().map(|c| channel(&exr, &format!("ViewLayer.Denoising Albedo.{c}"))).collect();
    let normal: Vec<Vec<f64>> =
        ["X", "Y", "Z"].iter().map(|c| channel(&exr, &format!("ViewLayer.Normal.{c}"))).collect();
    let combined = channel(&exr, "ViewLayer.Combined.G");
    let pixels = pixels_by_prim(&render);
    for f in &families {
        let px = &pixels[&format!("/World/Tiles/{f}")];
        assert!(px.len() > 100, "{f}: {} pixels", px.len());
        let lum = |i: &usize| 0.2126 * albedo[0][*i] + 0.7152 * albedo[1][*i] + 0.0722 * albedo[2][*i];
        let (mean, sd) = mean_std(px.iter().map(lum));
        let lit = px.iter().map(|&i| combined[i]).sum::<f64>() / px.len() as f64;
        assert!(mean > 0.01 && lit > 0.005, "{f} renders black (albedo {mean}, beauty {lit})");
        let bumped = (0..3).map(|c| mean_std(px.iter().map(|&i| normal[c][i])).1).fold(0.0, f64::max);
        assert!(
            sd / mean > 0.02 || bumped > 0.01,
            "{f} renders uniform (albedo sd/mean {}, normal sd {bumped})",
            sd / mean
        );
    }

    // Baked fallback textures: relative asset paths, each file there and read by OpenImageIO.
    let layer = std::fs::read_to_string(dir.join("layers/studio.usda")).unwrap();
    let files: Vec<&str> = layer.split("asset inputs:file = @").skip(1).map(|s| s.split('@').next().unwrap()).collect();
    assert_eq!(files.len(), 3 * families.len(), "three textures per family");
    for f in files {
        assert!(f.starts_with("../textures/") && f.ends_with(".png"), "{f}");
        let path: PathBuf = dir.join("layers").join(f);
        let image = read_image(&path).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert!(image[0].width >= 128 && image[0].width == image[0].height, "{f}");
    }
}

/// Per class: (mean Combined RGB, pixels, distinct PointInstancer instances seen).
fn class_means(render: &Path) -> BTreeMap<String, ([f64; 3], usize, usize)> {
    let exr = render.join("passes.exr");
    let rgb: Vec<Vec<f64>> =
        ["R", "G", "B"].iter().map(|c| channel(&exr, &format!("ViewLayer.Combined.{c}"))).collect();
    let instance = channel(&exr, "ViewLayer.strata_instance.X");
    let objects = json(&render.join("render.json"))["objects"].clone();
    type Sum = ([f64; 3], usize, std::collections::BTreeSet<(String, i64)>);
    let mut sums: BTreeMap<String, Sum> = BTreeMap::new();
    for (prim, px) in pixels_by_prim(render) {
        let class = objects[&prim]["class"].as_str().unwrap_or("").to_owned();
        let e = sums.entry(class).or_default();
        for i in px {
            for (sum, channel) in e.0.iter_mut().zip(&rgb) {
                *sum += channel[i];
            }
            e.1 += 1;
            e.2.insert((prim.clone(), instance[i] as i64));
        }
    }
    sums.into_iter().map(|(k, (s, n, seen))| (k, (s.map(|v| v / n as f64), n, seen.len()))).collect()
}

#[test]
fn the_preview_surface_fallback_and_the_full_shaders_agree_per_class() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("s");
    let d = dir.to_str().unwrap();
    generate(&dir, "plain");
    without_weather(&dir);
    ok(&["render", d, "--samples", "16"]);
    ok(&["render", d, "--samples", "16", "--preview-surface"]);
    let fallback = json(&dir.join("render-preview-surface/render.json"));
    assert!(
        fallback["materials"]
            .as_object()
            .unwrap()
            .values()
            .all(|m| m["shader"].as_str().unwrap().starts_with("preview-surface")),
        "--preview-surface kept a Strata shader"
    );
    let (full, preview) = (class_means(&dir.join("render")), class_means(&dir.join("render-preview-surface")));
    // Strata's shaders vary colour per instance (+-25% in value for leaves), which the fallback
    // cannot: a class's mean is compared where enough instances average that out, and for the
    // terrain (one object, no such variation).
    let compared: Vec<&String> = full
        .iter()
        .filter(|(c, (_, px, seen))| *px > 200 && (*c == "terrain" || *seen >= 20))
        .map(|(c, _)| c)
        .collect();
    assert!(compared.iter().any(|c| *c == "terrain") && compared.len() >= 2, "compared only {compared:?}: {full:?}");
    // Within 20%: the distance between the two mean colours (linear RGB) against the full
    // render's. UsdPreviewSurface has no leaf translucency, and under the plain's dense grass
    // the light leaves pass matters more: bush, flower and grass measured 16.5-17.2% (bushes
    // 11.8% before the grass thickened). The second renderer's 15% target stands on its own.
    let norm = |v: [f64; 3]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let mut worst = Vec::new();
    for class in compared {
        let a = &full[class].0;
        let b = &preview.get(class).unwrap_or_else(|| panic!("{class} missing from the fallback render")).0;
        let rel = norm([a[0] - b[0], a[1] - b[1], a[2] - b[2]]) / norm(*a);
        if rel >= 0.20 {
            worst.push(format!("{class}: full {a:.4?} fallback {b:.4?} ({:.1}%)", 100.0 * rel));
        }
    }
    assert!(worst.is_empty(), "{}", worst.join("; "));
}

const GREY_CARD: &str = r#"
import sys
from pxr import Usd, UsdGeom, UsdShade, Sdf, Gf
scene, layer = sys.argv[1], sys.argv[2]
stage = Usd.Stage.Open(scene)
cam = UsdGeom.Camera(stage.GetPrimAtPath("/World/Cameras/Main"))
m = cam.ComputeLocalToWorldTransform(Usd.TimeCode.Default())
eye, fwd = m.ExtractTranslation(), -Gf.Vec3d(m.GetRow3(2)).GetNormalized()
sun = UsdGeom.Xformable(stage.GetPrimAtPath("/World/Lights/Sun")).ComputeLocalToWorldTransform(0)
to_sun = Gf.Vec3d(sun.GetRow3(2)).GetNormalized()
centre = eye + fwd * 4.0
# A square card half a metre wide facing the sun, up in the air in front of the camera.
u = Gf.Cross(to_sun, Gf.Vec3d(0, 0, 1)).GetNormalized()
v = Gf.Cross(to_sun, u)
pts = [centre + (u * a + v * b) * 0.5 for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
if Gf.Dot(Gf.Cross(pts[1] - pts[0], pts[2] - pts[0]), to_sun) < 0:
    pts.reverse()
out = Sdf.Layer.FindOrOpen(layer)
s = Usd.Stage.Open(out)
mesh = UsdGeom.Mesh.Define(s, "/World/GreyCard")
mesh.CreatePointsAttr([Gf.Vec3f(*p) for p in pts])
mesh.CreateFaceVertexCountsAttr([4])
mesh.CreateFaceVertexIndicesAttr([0, 1, 2, 3])
mat = UsdShade.Material.Define(s, "/World/GreyCardLook")
sh = UsdShade.Shader.Define(s, "/World/GreyCardLook/Surface")
sh.CreateIdAttr("UsdPreviewSurface")
sh.CreateInput("diffuseColor", Sdf.ValueTypeNames.Color3f).Set(Gf.Vec3f(0.18, 0.18, 0.18))
sh.CreateInput("roughness", Sdf.ValueTypeNames.Float).Set(1.0)
# No specular layer: a card is matte.
sh.CreateInput("ior", Sdf.ValueTypeNames.Float).Set(1.0)
mat.CreateSurfaceOutput().ConnectToSource(sh.ConnectableAPI(), "surface")
UsdShade.MaterialBindingAPI.Apply(mesh.GetPrim()).Bind(mat)
# Exposed by the incident meter, which is what this test checks (not the view's meter).
settings = s.OverridePrim("/Render/Settings")
settings.CreateAttribute("strata:exposure:mode", Sdf.ValueTypeNames.Token, False,
                         Sdf.VariabilityUniform).Set("incident")
out.Save()
"#;

#[test]
fn a_sunlit_grey_card_renders_at_its_albedo() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("s");
    let d = dir.to_str().unwrap();
    generate(&dir, "plain");
    without_weather(&dir);
    let python = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../.venv/bin/python");
    let run = Command::new(python)
        .args(["-c", GREY_CARD, dir.join("scene.usda").to_str().unwrap(), dir.join("overrides.usda").to_str().unwrap()])
        .env("PXR_PLUGINPATH_NAME", Path::new(env!("CARGO_MANIFEST_DIR")).join("../../schemas"))
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    ok(&["render", d, "--samples", "64", "--adaptive-threshold", "0"]);
    let render = dir.join("render");
    let exposure = &json(&render.join("render.json"))["exposure"];
    assert_eq!(exposure["mode"], "incident", "{exposure}");
    assert_eq!(exposure["set_by"]["mode"], "overrides.usda", "{exposure}");
    let film = exposure["film_exposure"].as_f64().unwrap();
    assert!(film > 0.0 && film != 1.0, "no exposure metered: {film}");
    let predicted = exposure["sunlit_grey_card_renders_at"].as_f64().unwrap();
    assert!((predicted - 0.18).abs() < 1e-3, "the incident meter's own card: {predicted}");
    let px = &pixels_by_prim(&render)["/World/GreyCard"];
    assert!(px.len() > 30, "{} card pixels", px.len());
    let exr = render.join("passes.exr");
    let rgb: Vec<Vec<f64>> =
        ["R", "G", "B"].iter().map(|c| channel(&exr, &format!("ViewLayer.Combined.{c}"))).collect();
    let lum =
        px.iter().map(|&i| 0.2126 * rgb[0][i] + 0.7152 * rgb[1][i] + 0.0722 * rgb[2][i]).sum::<f64>() / px.len() as f64;
    // Within 8 %: the card faces the sun with the ground in half its view, and the meter's
    // irradiance (sun and sky) leaves the ground's bounce out. The plain's dense grass, a darker
    // ground than its old bare soil, puts the card at -5.8 % (0.1695).
    assert!((lum - 0.18).abs() / 0.18 < 0.08, "the grey card renders at {lum}");
}

const BAD_SAND: &str = r#"#usda 1.0

over "World"
{
    over "Looks"
    {
        over "Terrain"
        {
            over "Sand"
            {
                float strata:material:params:ripple_height = 3.0
            }
        }
    }
}
"#;

#[test]
fn a_bad_material_override_is_named_and_the_render_falls_back() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("desert");
    let d = dir.to_str().unwrap();
    generate(&dir, "desert");
    assert!(strata(&["validate", d]).status.success());
    std::fs::write(dir.join("overrides.usda"), BAD_SAND).unwrap();
    let validate = strata(&["validate", d]);
    let said = String::from_utf8_lossy(&validate.stdout);
    assert!(!validate.status.success());
    assert!(
        said.contains("Error: /World/Looks/Terrain/Sand: strata:material:params:ripple_height: 3 is outside"),
        "{said}"
    );

    let render = strata(&["render", d, "--samples", "1"]);
    let warned = String::from_utf8_lossy(&render.stderr);
    assert!(render.status.success(), "{warned}");
    assert!(warned.contains("/World/Looks/Terrain/Sand: strata:material:params:ripple_height"), "{warned}");
    let report = json(&dir.join("render/render.json"));
    let sand = report["materials"]["/World/Looks/Terrain/Sand"]["shader"].as_str().unwrap().to_owned();
    assert!(sand.starts_with("preview-surface fallback"), "{sand}");

    // A texture that went missing is an error of validate, naming the shader and the file.
    std::fs::write(dir.join("overrides.usda"), "#usda 1.0\n").unwrap();
    let texture = std::fs::read_dir(dir.join("textures")).unwrap().flatten().next().unwrap().path();
    std::fs::remove_file(&texture).unwrap();
    let validate = strata(&["validate", d]);
    let said = String::from_utf8_lossy(&validate.stdout);
    assert!(!validate.status.success());
    let name = texture.file_name().unwrap().to_string_lossy().into_owned();
    assert!(said.lines().any(|l| l.starts_with("Error: ") && l.contains(&name) && l.contains("is missing")), "{said}");
}
