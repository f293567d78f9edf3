//! The stack as a tool for people: broken layers stop every command with one line, diffs name
//! what changed in a few lines, and `strata why` says where a value comes from.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

fn strata(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_strata")).args(args).output().expect("strata runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

const SMALL: &[&str] = &["--biome", "desert", "--resolution", "160x90", "--no-render", "--no-gt"];

/// One small desert scene, generated once; each test works on its own copy.
fn base_scene() -> &'static Path {
    static BASE: OnceLock<PathBuf> = OnceLock::new();
    BASE.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap().keep().join("base");
        let mut args = vec!["generate", "--seed", "4", "--out", dir.to_str().unwrap()];
        args.extend_from_slice(SMALL);
        let out = strata(&args);
        assert!(out.status.success(), "generate: {}", text(&out.stderr));
        dir
    })
}

fn copy_scene(to: &Path) -> PathBuf {
    fn copy(from: &Path, to: &Path) {
        std::fs::create_dir_all(to).unwrap();
        for entry in std::fs::read_dir(from).unwrap().flatten() {
            let target = to.join(entry.file_name());
            if entry.path().is_dir() {
                copy(&entry.path(), &target)
            } else {
                std::fs::copy(entry.path(), target).map(|_| ()).unwrap()
            }
        }
    }
    copy(base_scene(), to);
    to.to_owned()
}

fn python() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../.venv/bin/python")
}

/// Authors into a scene's overrides.usda with usd-core, as a DCC user does.
fn edit_overrides(dir: &Path, body: &str) {
    let script = format!(
        "import sys\nfrom pxr import Usd, Sdf, Gf, Vt\nstage = Usd.Stage.Open(sys.argv[1])\n\
         stage.SetEditTarget(next(l for l in stage.GetLayerStack() if l.identifier.endswith('overrides.usda')))\n\
         {body}\nstage.GetEditTarget().GetLayer().Save()\n"
    );
    let schemas = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../schemas");
    let out = Command::new(python())
        .args(["-c", &script, dir.join("scene.usda").to_str().unwrap()])
        .env("PXR_PLUGINPATH_NAME", schemas)
        .output()
        .unwrap();
    assert!(out.status.success(), "usd script: {}", text(&out.stderr));
}

/// A command that must stop: non-zero, one line on stderr naming `expect`, none of USD's raw
/// diagnostics, and no output folder `untouched` written.
fn assert_stops(args: &[&str], expect: &str, untouched: &[PathBuf]) {
    let out = strata(args);
    let stderr = text(&out.stderr);
    assert!(!out.status.success(), "{args:?} succeeded");
    assert_eq!(stderr.trim_end().lines().count(), 1, "one line for {args:?}:\n{stderr}");
    assert!(stderr.starts_with("strata: error: ") && stderr.contains(expect), "{args:?}: `{stderr}` lacks `{expect}`");
    for path in untouched {
        assert!(!path.exists(), "{args:?} wrote {}", path.display());
    }
}

/// Every command a user may run on a scene, each with what it would write.
fn every_command(dir: &Path, broken: &str) -> Vec<(Vec<String>, Vec<PathBuf>)> {
    let d = dir.to_str().unwrap().to_owned();
    let other = base_scene().to_str().unwrap().to_owned();
    let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    vec![
        (s(&["render", &d, "--samples", "1"]), vec![dir.join("render")]),
        (s(&["gt", &d]), vec![dir.join("gt")]),
        (s(&["validate", &d]), vec![]),
        (s(&["diff", &other, &d]), vec![]),
        (s(&["why", "/World/Lights/Sun", &d]), vec![]),
        (s(&["cat", dir.join(broken).to_str().unwrap()]), vec![]),
    ]
}

fn check_every_command(dir: &Path, broken: &str, expect: &str) {
    for (args, writes) in every_command(dir, broken) {
        if args[0] == "cat" && broken.starts_with("assets/") {
            continue; // a missing file: cat's own "no such file" case
        }
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        assert_stops(&args, expect, &writes);
    }
}

#[test]
fn a_corrupt_override_layer_stops_every_command_before_it_writes() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = copy_scene(&tmp.path().join("s"));
    std::fs::write(dir.join("overrides.usda"), "garbage\n").unwrap();
    let before = std::fs::read(dir.join("layers/terrain.usdc")).unwrap();
    let manifest = std::fs::read(dir.join("manifest.json")).unwrap();
    let mut args = vec!["generate", "--seed", "5", "--out", dir.to_str().unwrap()];
    args.extend_from_slice(SMALL);
    assert_stops(&args, "overrides.usda: not a valid usda layer: no `#usda 1.0` header on line 1", &[]);
    assert_eq!(std::fs::read(dir.join("layers/terrain.usdc")).unwrap(), before, "generate rewrote a layer");
    assert_eq!(std::fs::read(dir.join("manifest.json")).unwrap(), manifest, "generate rewrote the manifest");
    check_every_command(&dir, "overrides.usda", "overrides.usda: not a valid usda layer");

    // A syntax error: USD's reason with its line number.
    std::fs::write(dir.join("overrides.usda"), "#usda 1.0\nover \"World\" {\n    float x = \n}\n").unwrap();
    check_every_command(&dir, "overrides.usda", "overrides.usda: not a valid usda layer: line 3:5: Expected }");
}

#[test]
fn a_truncated_layer_and_a_missing_asset_stop_every_command() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = copy_scene(&tmp.path().join("s"));
    let layer = dir.join("layers/scatter.usdc");
    let bytes = std::fs::read(&layer).unwrap();
    std::fs::write(&layer, &bytes[..bytes.len() / 2]).unwrap();
    check_every_command(&dir, "layers/scatter.usdc", "layers/scatter.usdc: not a valid usdc layer: ");
    std::fs::write(&layer, &bytes).unwrap();

    let asset = std::fs::read_dir(dir.join("assets")).unwrap().flatten().map(|e| e.file_name()).min().unwrap();
    let asset = format!("assets/{}", asset.to_string_lossy());
    std::fs::remove_file(dir.join(&asset)).unwrap();
    check_every_command(&dir, &asset, &format!("{asset}: missing (reference or payload"));

    // generate owns the layers it writes: it makes a missing or broken one again.
    let mut args = vec!["generate", "--seed", "4", "--out", dir.to_str().unwrap()];
    args.extend_from_slice(SMALL);
    let out = strata(&args);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(dir.join(&asset).is_file());
}

#[test]
fn an_override_of_a_prim_no_layer_defines_is_a_warning() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = copy_scene(&tmp.path().join("s"));
    edit_overrides(
        &dir,
        "stage.OverridePrim('/World/Nothing')\nstage.GetPrimAtPath('/World/Lights/Sun').CreateAttribute('inputs:intensty', Sdf.ValueTypeNames.Float).Set(2.0)",
    );
    for args in [vec!["validate", dir.to_str().unwrap()], vec!["gt", dir.to_str().unwrap()]] {
        let out = strata(&args);
        // validate lists them among its findings on stdout; other commands warn on stderr.
        let stderr = text(&out.stderr) + &text(&out.stdout);
        assert!(out.status.success(), "{args:?}: {stderr}");
        assert!(stderr.contains("overrides.usda: /World/Nothing overrides a prim that no layer defines"), "{stderr}");
        assert!(stderr.contains("/World/Lights/Sun.inputs:intensty: no other layer and no schema"), "{stderr}");
        assert!(!stderr.contains("Warning: in ") && !stderr.contains("Error in "), "raw USD diagnostics: {stderr}");
    }
    assert!(dir.join("gt").is_dir());
}

fn diff(a: &Path, b: &Path, extra: &[&str]) -> (Option<i32>, String) {
    let mut args = vec!["diff", a.to_str().unwrap(), b.to_str().unwrap()];
    args.extend_from_slice(extra);
    let out = strata(&args);
    (out.status.code(), text(&out.stdout))
}

#[test]
fn moving_one_boulder_gives_a_diff_of_a_few_lines_naming_it() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = copy_scene(&tmp.path().join("s"));
    assert_eq!(diff(base_scene(), &dir, &[]).0, Some(0), "a copy is equal");
    edit_overrides(
        &dir,
        "a = stage.GetPrimAtPath('/World/Scatter/boulder').GetAttribute('positions')\n\
         p = list(a.Get())\np[0] = p[0] + Gf.Vec3f(1.5, 0, 0)\na.Set(Vt.Vec3fArray(p))",
    );
    let (code, out) = diff(base_scene(), &dir, &[]);
    assert_eq!(code, Some(1), "{out}");
    assert!(out.contains("/World/Scatter/boulder.positions: Vec3fArray["), "{out}");
    assert!(out.contains("]: 1 changed, largest 1.5") && out.contains("; [0] ("), "{out}");
    assert!(out.lines().count() <= 12, "a few lines:\n{out}");
    assert!(!out.contains("layers/"), "only the user's layer changed:\n{out}");

    let (_, json) = diff(base_scene(), &dir, &["--json"]);
    let json: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(json["composed"].as_array().unwrap().len(), 1, "{json}");
    assert_eq!(json["composed"][0]["array"]["changed"], 1);
    assert_eq!(json["composed"][0]["array"]["first"][0][0], 0);
}

#[test]
fn changing_one_parameter_names_that_parameter_and_the_tolerance_hides_small_changes() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = copy_scene(&tmp.path().join("s"));
    let desert =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../stages/biomes/desert.toml")).unwrap();
    assert!(desert.contains("sun_angle_deg = 0.53\n"));
    let preset = tmp.path().join("desert.toml");
    std::fs::write(&preset, desert.replace("sun_angle_deg = 0.53\n", "sun_angle_deg = 0.6\n")).unwrap();
    let out = strata(&[
        "generate",
        "--seed",
        "4",
        "--out",
        dir.to_str().unwrap(),
        "--biome",
        preset.to_str().unwrap(),
        "--resolution",
        "160x90",
        "--no-render",
        "--no-gt",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));

    let (code, out) = diff(base_scene(), &dir, &[]);
    assert_eq!(code, Some(1));
    assert!(out.contains("stages with other inputs: lights\n"), "{out}");
    assert!(out.contains("generators with other output (prims): sun (1)\n"), "{out}");
    assert!(
        out.contains("inputs:angle: 0.53 -> 0.6") && out.contains("strata:generator:params:sun_angle_deg: 0.53 -> 0.6"),
        "{out}"
    );

    assert!(out.lines().count() <= 12, "a few lines:\n{out}");

    // Two copies whose suns differ by 0.00005 degrees: equal within a tolerance, not without.
    let (a, b) = (copy_scene(&tmp.path().join("a")), copy_scene(&tmp.path().join("b")));
    edit_overrides(&a, "stage.GetPrimAtPath('/World/Lights/Sun').GetAttribute('inputs:angle').Set(0.6)");
    edit_overrides(&b, "stage.GetPrimAtPath('/World/Lights/Sun').GetAttribute('inputs:angle').Set(0.60005)");
    let (code, out) = diff(&a, &b, &[]);
    assert_eq!(code, Some(1));
    assert!(out.contains("inputs:angle: 0.6 -> 0.60005"), "{out}");
    let (code, out) = diff(&a, &b, &["--tolerance", "0.001"]);
    assert_eq!(code, Some(0), "{out}");
}

#[test]
fn seed_against_seed_is_summarised_per_layer() {
    let tmp = tempfile::tempdir().unwrap();
    let other = tmp.path().join("other");
    let mut args = vec!["generate", "--seed", "5", "--out", other.to_str().unwrap()];
    args.extend_from_slice(SMALL);
    assert!(strata(&args).status.success());
    let (code, out) = diff(base_scene(), &other, &[]);
    assert_eq!(code, Some(1));
    assert!(out.len() < 100_000, "{} bytes", out.len());
    assert!(
        out.contains("--- ") && out.contains("(seed 4, desert)") && out.contains("(seed 5, desert)"),
        "{}",
        &out[..300]
    );
    assert!(
        out.contains("stages with other inputs: camera, creatures, fluids, lights, scatter, terrain, weather"),
        "{}",
        &out[..600]
    );
    assert!(out.contains("terrain_sdf (") && out.contains("boulder ("), "generators named: {}", &out[..600]);
    assert!(out.contains("/World/Terrain/Ground") && out.contains("points: Vec3fArray["), "terrain summarised");
    for line in out.lines() {
        assert!(line.len() < 1200, "a line holds a summary, not the data: {}", &line[..200]);
    }
    let (_, err) = (0, strata(&["diff", base_scene().to_str().unwrap(), "/nonexistent"]));
    assert_eq!(err.status.code(), Some(2), "errors exit 2");
}

#[test]
fn why_names_every_layer_and_value_and_the_generator() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = copy_scene(&tmp.path().join("s"));
    let d = dir.to_str().unwrap();
    let before = text(&strata(&["why", "/World/Lights/Sun.inputs:intensity", d]).stdout);
    assert!(!before.contains("overrides.usda"), "{before}");
    edit_overrides(&dir, "stage.GetPrimAtPath('/World/Lights/Sun').GetAttribute('inputs:intensity').Set(7.25)");
    let out = strata(&["why", "/World/Lights/Sun.inputs:intensity", d]);
    let why = text(&out.stdout);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(why.starts_with("/World/Lights/Sun.inputs:intensity = 7.25\n"), "{why}");
    let overrides = why.find("overrides.usda  ").expect("the override layer");
    let lights = why.find("layers/lights.usda").expect("the lights layer");
    assert!(overrides < lights, "strongest first: {why}");
    assert!(why[overrides..].lines().next().unwrap().ends_with("7.25"), "{why}");
    let weaker = why[lights..].lines().next().unwrap();
    assert!(
        before.contains(&format!(" = {}\n", weaker.split_whitespace().last().unwrap())),
        "the lights layer's value: {why}"
    );
    assert!(why.contains("made by sun v") && why.contains(", seed "), "{why}");
    assert!(why.contains("lights.sun_intensity, set in preset.toml"), "{why}");
    assert!(why.contains("lights.lamp_power, default (not in preset.toml)"), "{why}");

    let scatter = text(&strata(&["cat", dir.join("layers/scatter.usdc").to_str().unwrap()]).stdout);
    let boulder = scatter.split("PointInstancer \"boulder\"").nth(1).expect("the boulder instancer");
    let ids = boulder.split("int64[] ids = [").nth(1).expect("the boulders' ids");
    let first_id = ids.split([',', ']']).next().unwrap().trim().to_owned();
    let out = strata(&["why", "/World/Scatter/boulder", d, "--instance", &first_id]);
    let instance = text(&out.stdout);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        instance.contains(&format!("instance id {first_id} (index 0) of /World/Scatter/boulder/Prototypes/")),
        "{instance}"
    );
    assert!(
        instance.contains("prototype made by boulder v1") && instance.contains("scatter.generators.boulder.shape."),
        "{instance}"
    );
    assert!(instance.contains("made by boulder_scatter"), "{instance}");

    let missing = strata(&["why", "/World/Nope", d]);
    assert!(!missing.status.success() && text(&missing.stderr).contains("/World/Nope: no such prim"));
}
