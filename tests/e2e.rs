//! End to end: the `strata` binary from seed to validated stage, as users drive it.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

mod common;
use common::layer_files;

const SMALL: &[&str] = &["--resolution", "320x180", "--no-render", "--no-gt"];

fn strata(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_strata")).args(args).output().expect("strata runs")
}

fn generate(out: &Path, seed: u64, extra: &[&str]) -> Output {
    let seed = seed.to_string();
    let mut args = vec!["generate", "--seed", &seed, "--out", out.to_str().unwrap()];
    args.extend_from_slice(SMALL);
    args.extend_from_slice(extra);
    let output = strata(&args);
    assert!(output.status.success(), "generate failed: {}", String::from_utf8_lossy(&output.stderr));
    output
}

fn python() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../.venv/bin/python")
}

/// Runs a usd-core script with the project's schemas registered, as a DCC user's tool would.
fn usd_script(script: &str, args: &[&str]) -> String {
    let schemas = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../schemas");
    let output = Command::new(python())
        .arg("-c")
        .arg(script)
        .args(args)
        .env("PXR_PLUGINPATH_NAME", schemas)
        .output()
        .expect("python runs");
    assert!(output.status.success(), "script failed: {}", String::from_utf8_lossy(&output.stderr));
    String::from_utf8(output.stdout).unwrap()
}

fn manifest_status(dir: &Path) -> BTreeMap<String, String> {
    let text = std::fs::read_to_string(dir.join("manifest.json")).unwrap();
    let mut out = BTreeMap::new();
    // A tiny reader for the fields tested, so the tests do not trust the writer's own parser.
    let stages = &text[text.find("\"stages\"").unwrap()..];
    for stage in ["camera", "terrain", "scatter", "creatures", "fluids", "weather", "lights"] {
        let at = stages.find(&format!("\"{stage}\": {{")).unwrap_or_else(|| panic!("{stage} in manifest"));
        let rest = &stages[at..];
        let status = rest.split("\"status\": \"").nth(1).unwrap().split('"').next().unwrap();
        out.insert(stage.to_owned(), status.to_owned());
    }
    out
}

#[test]
fn same_seed_gives_identical_layers_at_any_thread_count() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b, c, d) = (tmp.path().join("a"), tmp.path().join("b"), tmp.path().join("c"), tmp.path().join("d"));
    let e = tmp.path().join("e");
    generate(&a, 1, &[]);
    generate(&b, 1, &["--threads", "1"]);
    generate(&c, 1, &["--threads", "2"]);
    generate(&e, 1, &["--threads", "4"]);
    generate(&d, 2, &[]);
    let (la, lb, lc, ld) = (layer_files(&a), layer_files(&b), layer_files(&c), layer_files(&d));
    assert!(la.contains_key("layers/terrain.usdc") && la.keys().any(|k| k.starts_with("assets/")), "{:?}", la.keys());
    assert_eq!(la, lb, "two folders, same seed");
    assert_eq!(lb, lc, "--threads 1 and --threads 2");
    assert_eq!(lc, layer_files(&e), "--threads 2 and --threads 4");
    assert_ne!(la["layers/terrain.usdc"], ld["layers/terrain.usdc"], "seed 2 changes the terrain");
    assert_ne!(la["layers/scatter.usdc"], ld["layers/scatter.usdc"], "seed 2 changes the boulders");

    // Ground-truth ids are stable across reruns, and across seeds for prims that did not change.
    for dir in [&a, &b, &d] {
        let out = strata(&["gt", dir.to_str().unwrap()]);
        assert!(out.status.success(), "gt: {}", String::from_utf8_lossy(&out.stderr));
    }
    let ids = |dir: &Path| {
        std::fs::read(dir.join("frames/InstanceSegmentation/camera_0/InstanceSegmentation_0_0_0001_0.npz")).unwrap()
    };
    assert!(ids(&a) == ids(&b), "instance ids of a rerun");
    let exr = |dir: &Path| std::fs::read(dir.join("gt/camera_0/segmentation_0001.exr")).unwrap();
    assert!(exr(&a) == exr(&b), "ground-truth EXRs are byte-identical (no timestamps)");
    // Ground truth at 1, 2 and 4 worker threads: every file byte-identical.
    let gt_files = |dir: &Path| -> BTreeMap<String, Vec<u8>> {
        std::fs::read_dir(dir)
            .unwrap()
            .flatten()
            .map(|f| (f.file_name().to_string_lossy().into_owned(), std::fs::read(f.path()).unwrap()))
            .collect()
    };
    let at_threads = |threads: &str| {
        let out = tmp.path().join(format!("gt-{threads}"));
        let run = Command::new(env!("CARGO_BIN_EXE_strata"))
            .args(["gt", a.to_str().unwrap(), "--out", out.to_str().unwrap()])
            .env("RAYON_NUM_THREADS", threads)
            .output()
            .unwrap();
        assert!(run.status.success(), "gt at {threads} threads: {}", String::from_utf8_lossy(&run.stderr));
        gt_files(&out.join("camera_0"))
    };
    let one = at_threads("1");
    assert!(one.keys().any(|k| k.starts_with("depth_")) && one.len() >= 5, "{:?}", one.keys());
    assert!(one == at_threads("2") && one == at_threads("4"), "ground truth at 1, 2 and 4 threads");
    let objects = |dir: &Path| std::fs::read_to_string(dir.join("gt/objects.json")).unwrap();
    assert!(objects(&a) == objects(&b), "objects.json of a rerun");
    assert!(objects(&a).contains("\"stage\": \"../scene.usda\""), "no absolute path in objects.json");
    let ground_id = |dir: &Path| {
        let ids = common::ids_by_prim(&common::gt_objects(&dir.join("gt/objects.json")));
        ids.get("/World/Terrain/Ground").copied().expect("ground in objects.json")
    };
    assert_eq!(ground_id(&a), ground_id(&d), "the ground keeps its id across seeds");

    // cat and diff, as a pipeline engineer compares seeds.
    let cat = strata(&["cat", a.join("layers/scatter.usdc").to_str().unwrap()]);
    let text = String::from_utf8(cat.stdout).unwrap();
    assert!(cat.status.success() && text.starts_with("#usda 1.0"), "{}", &text[..text.len().min(200)]);
    assert!(text.contains("def PointInstancer \"boulder\""));
    let same = strata(&["diff", "--text", a.to_str().unwrap(), b.to_str().unwrap()]);
    assert_eq!(same.status.code(), Some(0), "equal scenes exit 0");
    assert!(same.stdout.is_empty(), "{}", String::from_utf8_lossy(&same.stdout));
    let other = strata(&["diff", "--text", a.to_str().unwrap(), d.to_str().unwrap()]);
    let diff = String::from_utf8(other.stdout).unwrap();
    assert_eq!(other.status.code(), Some(1), "different scenes exit 1, as diff does");
    assert!(diff.contains("--- ") && diff.contains("layers/terrain.usdc"), "{}", &diff[..diff.len().min(400)]);
}

#[test]
fn generated_scene_validates_with_the_stage_metadata() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("s");
    let out = generate(&dir, 3, &[]);
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert!(stdout.contains("render    skipped: --no-render given"), "{stdout}");
    let validate = strata(&["validate", dir.to_str().unwrap()]);
    assert!(validate.status.success(), "{}", String::from_utf8_lossy(&validate.stderr));
    let root = usd_script(
        "import sys\nfrom pxr import Usd, UsdGeom\ns = Usd.Stage.Open(sys.argv[1])\n\
         print(UsdGeom.GetStageUpAxis(s), UsdGeom.GetStageMetersPerUnit(s), s.GetDefaultPrim().GetPath())\n\
         print(len(s.GetRootLayer().subLayerPaths), *s.GetRootLayer().subLayerPaths[:2])",
        &[dir.join("scene.usda").to_str().unwrap()],
    );
    assert_eq!(root, "Z 1.0 /World\n9 overrides.usda layers/exposure.usda\n");

    // Layers are relocatable: no absolute path, host name or temp folder inside any of them.
    let needle = dir.to_str().unwrap().as_bytes();
    for (file, bytes) in layer_files(&dir) {
        assert!(!bytes.windows(needle.len()).any(|w| w == needle), "{file} holds an absolute path");
    }

    // The sample override layer, dropped in as the user's layer, composes over the stage.
    let sample = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../layers/samples/low-sun.usda");
    std::fs::copy(sample, dir.join("overrides.usda")).unwrap();
    let sun = usd_script(
        "import sys\nfrom pxr import Usd\ns = Usd.Stage.Open(sys.argv[1])\n\
         p = s.GetPrimAtPath('/World/Lights/Sun')\n\
         print(p.GetAttribute('xformOp:rotateXYZ').Get(), p.GetAttribute('inputs:intensity').Get())",
        &[dir.join("scene.usda").to_str().unwrap()],
    );
    assert_eq!(sun, "(82, 0, 270) 1.5\n");
    assert!(strata(&["validate", dir.to_str().unwrap()]).status.success());
}

#[test]
fn overrides_made_in_usd_survive_and_rerun_only_what_reads_them() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("s");
    generate(&dir, 1, &[]);
    assert!(manifest_status(&dir).values().all(|s| s == "ran"));

    // A DCC user's edits, authored with usd-core into overrides.usda.
    let edit = r#"
import sys
from pxr import Usd, UsdGeom, UsdLux, Gf
stage = Usd.Stage.Open(sys.argv[1])
stage.SetEditTarget(next(l for l in stage.GetLayerStack() if l.identifier.endswith("overrides.usda")))
cam = stage.GetPrimAtPath("/World/Cameras/Main")
op = UsdGeom.Xformable(cam).GetOrderedXformOps()[0]
op.Set(op.Get() + Gf.Vec3d(4.0, 1.0, 0.5))
pi = UsdGeom.PointInstancer(stage.GetPrimAtPath("/World/Scatter/boulder"))
hidden = pi.GetIdsAttr().Get()[0]
pi.GetInvisibleIdsAttr().Set([hidden])
UsdLux.DistantLight(stage.GetPrimAtPath("/World/Lights/Sun")).GetIntensityAttr().Set(0.5)
stage.GetEditTarget().GetLayer().Save()
print(hidden)
"#;
    let hidden: i64 = usd_script(edit, &[dir.join("scene.usda").to_str().unwrap()]).trim().parse().unwrap();
    let overrides_before = std::fs::read(dir.join("overrides.usda")).unwrap();
    assert!(String::from_utf8_lossy(&overrides_before).contains("invisibleIds"));

    generate(&dir, 1, &[]);
    assert_eq!(std::fs::read(dir.join("overrides.usda")).unwrap(), overrides_before, "the user's layer is untouched");
    let status = manifest_status(&dir);
    assert_eq!(status["camera"], "skipped", "the camera stage reads no stage, only the field");
    assert_eq!(status["terrain"], "ran", "terrain meshes for the moved camera");
    assert_eq!(status["scatter"], "ran", "scatter culls for the moved camera");
    assert_eq!(status["creatures"], "ran", "creatures stand in the moved camera's view");
    assert_eq!(status["weather"], "ran", "the weather follows the camera's view");
    assert_eq!(status["lights"], "skipped", "the sun does not depend on the camera");

    let composed = usd_script(
        r#"
import sys
from pxr import Usd, UsdGeom, UsdLux
stage = Usd.Stage.Open(sys.argv[1])
translate = lambda s: UsdGeom.Xformable(s.GetPrimAtPath("/World/Cameras/Main")).GetOrderedXformOps()[0].Get()
t, placed = translate(stage), translate(Usd.Stage.Open(sys.argv[2]))
pi = UsdGeom.PointInstancer(stage.GetPrimAtPath("/World/Scatter/boulder"))
sun = UsdLux.DistantLight(stage.GetPrimAtPath("/World/Lights/Sun")).GetIntensityAttr().Get()
print(round(t[0] - placed[0], 6), round(t[1] - placed[1], 6), list(pi.GetInvisibleIdsAttr().Get()), sun)
"#,
        &[dir.join("scene.usda").to_str().unwrap(), dir.join("layers/camera.usda").to_str().unwrap()],
    );
    assert_eq!(composed, format!("4.0 1.0 [{hidden}] 0.5\n"));

    // A second rerun with nothing changed skips everything.
    generate(&dir, 1, &[]);
    assert!(manifest_status(&dir).values().all(|s| s == "skipped"), "{:?}", manifest_status(&dir));
}

#[test]
fn only_and_from_rerun_what_they_name() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("s");
    let fresh = strata(&["generate", "--seed", "4", "--out", dir.to_str().unwrap(), "--only", "scatter"]);
    assert_eq!(fresh.status.code(), Some(1));
    let err = String::from_utf8(fresh.stderr).unwrap();
    assert!(err.contains("stage camera has no intact output"), "{err}");
    generate(&dir, 4, &[]);
    generate(&dir, 4, &["--only", "scatter"]);
    let status = manifest_status(&dir);
    assert_eq!(
        (status["camera"].as_str(), status["terrain"].as_str(), status["scatter"].as_str(), status["weather"].as_str()),
        ("skipped", "skipped", "ran", "skipped")
    );
    generate(&dir, 4, &["--from", "scatter"]);
    let status = manifest_status(&dir);
    assert_eq!(
        (
            status["terrain"].as_str(),
            status["scatter"].as_str(),
            status["creatures"].as_str(),
            status["lights"].as_str()
        ),
        ("skipped", "ran", "ran", "ran")
    );
}

/// A bad-input case: non-zero exit, one line on stderr that contains `expect`, no layer written.
fn assert_rejected(args: &[&str], env: &[(&str, &str)], out: &Path, expect: &str) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_strata"));
    cmd.args(args);
    for (k, v) in env {
        cmd.env(k, v);
    }
    let output = cmd.output().unwrap();
    let stderr = String::from_utf8(output.stderr).unwrap();
    assert!(!output.status.success(), "{args:?} succeeded");
    assert_eq!(stderr.trim_end().lines().count(), 1, "one line for {args:?}: {stderr}");
    assert!(stderr.contains(expect), "{args:?}: `{stderr}` lacks `{expect}`");
    assert!(layer_files(out).is_empty(), "{args:?} wrote layers");
}

#[test]
fn bad_input_is_one_line_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("s");
    let o = out.to_str().unwrap();
    assert_rejected(&["generate", "--seed", "1", "--out", o, "--biome", "tundra"], &[], &out, "unknown biome");

    let plain =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../stages/biomes/plain.toml")).unwrap();
    let unknown = tmp.path().join("unknown.toml");
    std::fs::write(&unknown, plain.replace("[lights]\n", "[lights]\nsun_colour = 3.0\n")).unwrap();
    assert_rejected(
        &["generate", "--seed", "1", "--out", o, "--biome", unknown.to_str().unwrap()],
        &[],
        &out,
        "field `lights.sun_colour`: unknown field",
    );
    let range = tmp.path().join("range.toml");
    std::fs::write(&range, plain.replace("keep_fraction = 0.5", "keep_fraction = 1.5")).unwrap();
    assert_rejected(
        &["generate", "--seed", "1", "--out", o, "--biome", range.to_str().unwrap()],
        &[],
        &out,
        "field `scatter.generators.boulder.keep_fraction`: 1.5 is outside 0 ..= 1",
    );
    assert_rejected(&["generate", "--seed", "1", "--out", o, "--resolution", "8x8"], &[], &out, "camera.width");
    assert_rejected(&["generate", "--seed", "1", "--out", o, "--samples", "0"], &[], &out, "--samples");

    let file = tmp.path().join("a-file");
    std::fs::write(&file, b"").unwrap();
    let under_file = file.join("scene");
    assert_rejected(
        &["generate", "--seed", "1", "--out", under_file.to_str().unwrap()],
        &[],
        &under_file,
        "cannot create output folder",
    );
    assert_rejected(
        &["generate", "--seed", "1", "--out", o],
        &[("STRATA_VENV", "/nonexistent/.venv")],
        &out,
        "Python environment /nonexistent/.venv is missing",
    );
    assert!(!out.exists(), "no scene folder for rejected runs");
    assert_rejected(&["cat", "/nonexistent/layer.usdc"], &[], &out, "/nonexistent/layer.usdc");
    assert_rejected(&["params", "nonesuch"], &[], &out, "unknown generator `nonesuch`");
    assert_rejected(
        &["asset", "nonesuch", "--out", o],
        &[],
        &out,
        "unknown generator `nonesuch` (one of boulder, crystal, broadleaf",
    );
    let plant = tmp.path().join("plant.toml");
    std::fs::write(&plant, plain.replace("generator = \"grass\"", "generator = \"grasss\"")).unwrap();
    assert_rejected(
        &["generate", "--seed", "1", "--out", o, "--biome", plant.to_str().unwrap()],
        &[],
        &out,
        "unknown generator `grasss`",
    );
    let shape = tmp.path().join("shape.toml");
    // The plain's grass (its first generator with a blade count) asks for far too many blades.
    let blades = plain.replacen("num_blades = ", "num_blades = 9999\n# was ", 1);
    assert_ne!(blades, plain, "the plain's grass sets num_blades");
    std::fs::write(&shape, blades).unwrap();
    assert_rejected(
        &["generate", "--seed", "1", "--out", o, "--biome", shape.to_str().unwrap()],
        &[],
        &out,
        "scatter.generators.grass.shape.num_blades",
    );
    assert_rejected(&["bench", "terrain", "--out", o, "--biomes", "plain,tundra"], &[], &out, "unknown biome");
    assert!(!out.exists(), "a rejected benchmark writes nothing");
}

/// A reader that stops early (`strata params | head`) ends a listing quietly: no panic,
/// nothing on stderr. The pipe's reading end is closed before the listing starts, so every write
/// meets it closed.
#[test]
fn a_closed_pipe_ends_a_listing_quietly() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_strata"))
        .args(["params"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked") && stderr.trim().is_empty(), "{stderr}");
}

/// Each class of malformed preset, and each range check of the command line, tried as a new
/// user would: one line naming what and where, a non-zero exit, nothing written.
#[test]
fn malformed_presets_and_out_of_range_arguments_are_one_line() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("s");
    let o = out.to_str().unwrap();
    let plain =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../stages/biomes/plain.toml")).unwrap();
    let preset = |name: &str, text: &str| {
        let path = tmp.path().join(name);
        std::fs::write(&path, text).unwrap();
        path.to_str().unwrap().to_owned()
    };
    let syntax = preset("syntax.toml", &plain.replace("[lights]\n", "[lights\n"));
    let wrong_type = preset("type.toml", &plain.replace("pitch_deg = -8.0", "pitch_deg = \"down\""));
    let empty = preset("empty.toml", "");
    let missing = tmp.path().join("missing.toml").to_str().unwrap().to_owned();
    let look = preset("look.toml", &plain.replace("[camera.exposure]\n", "[camera.exposure]\nmode = \"bright\"\n"));
    for (biome, expect) in [
        (syntax.as_str(), "syntax.toml"),
        (wrong_type.as_str(), "camera.pitch_deg"),
        (empty.as_str(), "missing field `description`"),
        (missing.as_str(), "cannot read"),
        (look.as_str(), "camera.exposure.mode"),
    ] {
        assert_rejected(&["generate", "--seed", "1", "--out", o, "--biome", biome], &[], &out, expect);
    }
    assert_rejected(&["batch", "--seeds", "1", "--out", o, "--biomes", &missing], &[], &out, "--biomes: cannot read");
    assert_rejected(&["batch", "--seeds", "1", "--out", o, "--biomes", &syntax], &[], &out, "is a preset file");
    assert_rejected(&["batch", "--seeds", "1", "--out", o, "--biomes", "plain,tundra"], &[], &out, "tundra");
    for args in [
        &["gt", o, "--resolution", "0x0"][..],
        &["gt", o, "--resolution", "99999x99999"],
        &["render", o, "--resolution", "0x90"],
        &["generate", "--seed", "1", "--out", o, "--resolution", "20000x90"],
    ] {
        assert_rejected(args, &[], &out, "--resolution");
    }
    assert_rejected(&["generate", "--seed", "1", "--out", o, "--threads", "0"], &[], &out, "--threads");
    assert_rejected(&["batch", "--seeds", "1", "--out", o, "--jobs", "0"], &[], &out, "--jobs");
    assert!(!out.exists(), "no scene folder for rejected runs");
}

#[test]
fn terrain_bench_writes_csv_and_chart() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("bench");
    let args = ["bench", "terrain", "--quick", "--resolution", "64x36", "--biomes", "plain,desert"];
    let o = strata(&[&args[..], &["--compare-distance", "120", "--out", out.to_str().unwrap()]].concat());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out.join("terrain.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv.lines().skip(1).map(|l| l.split(',').collect()).collect();
    for biome in ["plain", "desert"] {
        for mesher in ["spherical", "uniform", "stage"] {
            let of = |r: &&Vec<&str>| r[0] == biome && r[1] == mesher;
            let n = rows.iter().filter(of).count();
            assert_eq!(n, if mesher == "stage" { 1 } else { 3 }, "{biome} {mesher} rows in\n{csv}");
            // Every mesh is non-empty, and finer cells mean more triangles and less error.
            let measured: Vec<(u64, f64)> =
                rows.iter().filter(of).map(|r| (r[3].parse().unwrap(), r[8].parse().unwrap())).collect();
            assert!(measured.iter().all(|&(t, e)| t > 0 && e.is_finite()), "{biome} {mesher}: {measured:?}");
            match mesher {
                "stage" => assert!(measured[0].1 < 2.0, "{biome}: the stage's mesh errs by {} px", measured[0].1),
                // Spherical rows go from fine to coarse cells, uniform rows from coarse to fine.
                "spherical" => {
                    assert!(measured.windows(2).all(|w| w[0].0 > w[1].0 && w[0].1 <= w[1].1), "{measured:?}")
                }
                _ => assert!(measured.windows(2).all(|w| w[0].0 < w[1].0 && w[0].1 >= w[1].1), "{measured:?}"),
            }
        }
    }
    let png = std::fs::read(out.join("terrain.png")).unwrap();
    assert!(png.starts_with(b"\x89PNG") && png.len() > 10_000, "chart of {} bytes", png.len());
}

#[test]
fn biomes_and_params_list_presets() {
    let biomes = String::from_utf8(strata(&["biomes"]).stdout).unwrap();
    assert!(biomes.starts_with("plain "), "{biomes}");
    let params = strata(&["params", "boulder"]);
    let text = String::from_utf8(params.stdout).unwrap();
    assert!(params.status.success());
    assert!(text.contains("scatter.generators.boulder.min_distance") && text.contains("0.05 ..= 1000"), "{text}");
    assert!(!text.contains("camera."), "only the boulder generator: {text}");
}

/// Every biome generates, validates, renders at 160x90, and its ground truth sees the class
/// of every instancer that kept an instance.
#[test]
fn every_biome_generates_renders_and_sees_its_classes() {
    let tmp = tempfile::tempdir().unwrap();
    let listing = String::from_utf8(strata(&["biomes"]).stdout).unwrap();
    let names: Vec<&str> = listing.lines().filter_map(|l| l.split_whitespace().next()).collect();
    assert!(names.len() >= 11, "{listing}");
    for name in names {
        let dir = tmp.path().join(name);
        let d = dir.to_str().unwrap();
        let run = strata(&[
            "generate",
            "--seed",
            "2",
            "--out",
            d,
            "--biome",
            name,
            "--resolution",
            "160x90",
            "--samples",
            "1",
        ]);
        assert!(run.status.success(), "{name}: {}", String::from_utf8_lossy(&run.stderr));
        let validate = strata(&["validate", d]);
        assert!(validate.status.success(), "{name}: {}", String::from_utf8_lossy(&validate.stdout));
        let terrain =
            String::from_utf8(strata(&["cat", dir.join("layers/terrain.usdc").to_str().unwrap()]).stdout).unwrap();
        assert!(terrain.contains("def Mesh \"Ground\""), "{name}: no ground mesh");
        // Only the cave needs a lamp: no sunlight reaches its camera.
        let lights =
            String::from_utf8(strata(&["cat", dir.join("layers/lights.usda").to_str().unwrap()]).stdout).unwrap();
        assert_eq!(lights.contains("def SphereLight \"Lamp\""), name == "cave", "{name}: lamp in\n{lights}");
        // The cave's explorer also carries a flashlight: a sphere light with a cone.
        assert_eq!(lights.contains("def SphereLight \"Flashlight\""), name == "cave", "{name}: flashlight");
        if name == "cave" {
            assert!(lights.contains("inputs:shaping:cone:angle = 22"), "{name}: the flashlight's cone in\n{lights}");
        }

        // Neither black nor blown out (one sample in a lamp-lit cave leaves most pixels
        // unlit, so the metered 125 is not reached here: tests/exposure.rs checks that), and
        // with structure that survives averaging 8x8 blocks: a flat frame's one-sample noise
        // averages away, sky against ground and shade against sun do not.
        let image = &strata_usd::read_image(&dir.join("render/preview.png")).unwrap()[0];
        let luma = strata_bench::frame::image_luma(image);
        let mean = strata_bench::frame::image_figures(&luma, image.width, image.height).mean_luma;
        assert!((30.0..=200.0).contains(&mean), "{name}: mean luma {mean:.1}");
        let (blocks, bw, bh) = block_means(&luma, image.width, image.height, 8);
        let spread = strata_bench::frame::image_figures(&blocks, bw, bh).luma_spread;
        assert!(spread > 6.0, "{name}: a flat render (8x8 block spread {spread:.1} of 255)");

        let manifest: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap();
        let scattered: Vec<&str> = manifest["stages"]["scatter"]["report"]
            .as_object()
            .unwrap()
            .values()
            .filter(|e| e["kept"].as_u64().is_some_and(|k| k > 0))
            .map(|e| e["class"].as_str().unwrap())
            .collect();
        assert!(!scattered.is_empty(), "{name}: nothing scattered in view");
        let objects = common::gt_objects(&dir.join("gt/objects.json"));
        for class in scattered {
            assert!(objects["classes"].get(class).is_some(), "{name}: ground truth has no {class}");
        }
    }
}

/// Instance ids and positions are a function of seed and preset, never of the resolution.
#[test]
fn placements_do_not_follow_the_resolution() {
    let tmp = tempfile::tempdir().unwrap();
    let read = r#"
import sys
from pxr import Usd, UsdGeom
stage = Usd.Stage.Open(sys.argv[1])
for prim in stage.Traverse():
    if prim.IsA(UsdGeom.PointInstancer):
        pi = UsdGeom.PointInstancer(prim)
        for i, p in zip(pi.GetIdsAttr().Get(), pi.GetPositionsAttr().Get()):
            print(prim.GetName(), i, p[0], p[1], p[2])
"#;
    let mut runs = Vec::new();
    // Four times the pixels each way: the terrain mesh, culling and detail all change with it.
    for resolution in ["320x180", "1280x720"] {
        let dir = tmp.path().join(resolution);
        let out = strata(&[
            "generate",
            "--seed",
            "1",
            "--biome",
            "desert",
            "--out",
            dir.to_str().unwrap(),
            "--resolution",
            resolution,
            "--no-render",
            "--no-gt",
        ]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let rows: BTreeMap<(String, i64), [f64; 3]> = usd_script(read, &[dir.join("scene.usda").to_str().unwrap()])
            .lines()
            .map(|l| {
                let f: Vec<&str> = l.split_whitespace().collect();
                let p = [f[2], f[3], f[4]].map(|v| v.parse::<f64>().unwrap());
                ((f[0].to_owned(), f[1].parse().unwrap()), p)
            })
            .collect();
        runs.push(rows);
    }
    assert!(runs[0].len() > 100, "{} instances", runs[0].len());
    assert_eq!(runs[0].keys().collect::<Vec<_>>(), runs[1].keys().collect::<Vec<_>>(), "the same instances");
    for (key, a) in &runs[0] {
        let b = runs[1][key];
        let moved = (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt();
        assert!(moved < 0.01, "{key:?} moved {moved} m");
    }
}

/// Culling leaves out only what no pixel shows: the ground truth of a culled scene equals
/// that of the same scene with every instance kept.
#[test]
fn culling_leaves_the_ground_truth_as_it_is() {
    let tmp = tempfile::tempdir().unwrap();
    let plain = include_str!("../stages/biomes/plain.toml");
    let mut counts = Vec::new();
    let mut images = Vec::new();
    for cull in [true, false] {
        let preset = tmp.path().join(format!("cull-{cull}.toml"));
        std::fs::write(
            &preset,
            plain.replace(
                "[scatter.generators.grass]",
                &format!("[scatter]\ncull_occluded = {cull}\n\n[scatter.generators.grass]"),
            ),
        )
        .unwrap();
        let dir = tmp.path().join(format!("scene-{cull}"));
        let d = dir.to_str().unwrap();
        let out = strata(&[
            "generate",
            "--seed",
            "3",
            "--biome",
            preset.to_str().unwrap(),
            "--out",
            d,
            "--resolution",
            "160x90",
            "--no-render",
        ]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let manifest: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap();
        let kept: u64 = manifest["stages"]["scatter"]["report"]
            .as_object()
            .unwrap()
            .values()
            .filter_map(|e| e["kept"].as_u64())
            .sum();
        counts.push(kept);
        let frame = |q: &str| std::fs::read(dir.join(format!("gt/camera_0/{q}_0001.exr"))).unwrap();
        images.push([frame("depth"), frame("segmentation"), frame("normal")]);
    }
    assert!(counts[0] < counts[1], "occlusion culling dropped nothing: {counts:?}");
    for (k, q) in ["depth", "segmentation", "normal"].iter().enumerate() {
        assert!(images[0][k] == images[1][k], "{q} differs between the culled and the unculled scene");
    }
}

/// The means of `k` x `k` blocks of a `width` x `height` image (whole blocks only).
fn block_means(values: &[f64], width: usize, height: usize, k: usize) -> (Vec<f64>, usize, usize) {
    let (bw, bh) = (width / k, height / k);
    let mut out = vec![0.0; bw * bh];
    for (b, mean) in out.iter_mut().enumerate() {
        let (bx, by) = (b % bw, b / bw);
        let sum: f64 = (0..k)
            .flat_map(|y| (0..k).map(move |x| (x, y)))
            .map(|(x, y)| values[(by * k + y) * width + bx * k + x])
            .sum();
        *mean = sum / (k * k) as f64;
    }
    (out, bw, bh)
}
