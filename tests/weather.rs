//! The weather layer end to end: clouds as OpenVDB volumes that Blender renders, particles in
//! the view volume falling along the wind, waves on the water, and ground truth that sees
//! through the weather and says where it is.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

use glam::DVec3;
use strata_usd::ComposedStage;

mod common;

fn strata(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_strata")).args(args).output().expect("strata runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn biome(name: &str) -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../stages/biomes/{name}.toml")))
        .unwrap()
}

/// A biome preset whose [weather] is replaced by `weather`.
fn preset_with(dir: &Path, name: &str, base: &str, weather: &str) -> PathBuf {
    let text = biome(base);
    let text = text.split("\n[weather").next().unwrap().to_owned();
    let text = text.lines().filter(|l| !l.starts_with("# Weather")).collect::<Vec<_>>().join("\n");
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, format!("{text}\n{weather}")).unwrap();
    path
}

const STORM: &str = r#"
[weather]
frames = 2

[weather.wind]
speed = 6.0
speed_jitter = 0.0
direction_deg = 40.0
direction_jitter_deg = 0.0

[weather.clouds]
chance = 1.0
kind = "stratocumulus"
extent = 40000.0
voxels = 128

[weather.clouds.params]
coverage = 1.0

[weather.precipitation]
chance = 1.0

[weather.precipitation.params]
kind = "rain"
max_particles = 2000

[weather.ocean]
chance = 1.0
"#;

fn generate(dir: &Path, preset: &Path, extra: &[&str]) {
    let mut args = vec!["generate", "--seed", "2", "--out", dir.to_str().unwrap(), "--biome", preset.to_str().unwrap()];
    args.extend_from_slice(&["--resolution", "160x90", "--no-render"]);
    args.extend_from_slice(extra);
    let out = strata(&args);
    assert!(out.status.success(), "generate: {}", text(&out.stderr));
}

/// A coast with a stratocumulus deck, heavy rain and waves over two frames, with its ground
/// truth; generated once.
fn storm() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let root = tempfile::tempdir().unwrap().keep();
        let preset = preset_with(&root, "storm", "coast", STORM);
        let dir = root.join("storm");
        generate(&dir, &preset, &["--no-gt"]);
        let out = strata(&["gt", dir.to_str().unwrap(), "--frames", "1:2"]);
        assert!(out.status.success(), "gt: {}", text(&out.stderr));
        dir
    })
}

/// A copy of a scene folder without its ground truth, for a variant of it.
fn copy_without_gt(dir: &Path, to: &Path) -> PathBuf {
    let status = Command::new("cp").args(["-r", dir.to_str().unwrap(), to.to_str().unwrap()]).status().unwrap();
    assert!(status.success());
    std::fs::remove_dir_all(to.join("gt")).unwrap();
    to.to_owned()
}

fn stage(dir: &Path) -> ComposedStage {
    ComposedStage::open(&dir.join("scene.usda")).unwrap()
}

#[test]
fn the_vdb_holds_the_grid_the_volume_names() {
    let dir = storm();
    let volumes = stage(dir).volumes_at("/", None).unwrap();
    assert_eq!(volumes.len(), 1, "one cloud volume");
    let v = &volumes[0];
    assert_eq!(v.class, "cloud");
    let field = v.fields.iter().find(|f| f.name == "density").expect("a density field");
    assert!(field.file.ends_with("assets/weather/cloud_0.vdb"), "{}", field.file.display());
    let grids = strata_render::vdb_info(&field.file).unwrap();
    let grid = grids.iter().find(|g| g.name == field.grid).expect("the named grid is in the file");
    assert!(grid.active_voxels > 1000, "{grid:?}");
    // Stratocumulus: a deck between 0.5 and 2.5 km.
    let [lo, hi] = grid.world_bbox.expect("active voxels have a box");
    assert!(lo[2] > 300.0 && hi[2] < 3000.0, "{grid:?}");
    assert!(v.params["density"] > 0.0 && v.params.contains_key("anisotropy"), "{:?}", v.params);
}

#[test]
fn particles_stay_in_the_view_and_fall_along_the_wind() {
    let dir = storm();
    let stage = stage(dir);
    let camera = &stage.cameras().unwrap()[0];
    let frame = |t: f64| {
        let sets = stage.points_at("/World/Weather", Some(t)).unwrap();
        assert_eq!(sets.len(), 1);
        sets.into_iter().next().unwrap()
    };
    let (a, b) = (frame(1.0), frame(2.0));
    assert_eq!(a.class, "rain");
    assert!(a.positions.len() > 100, "{} drops", a.positions.len());
    for set in [&a, &b] {
        for &p in &set.positions {
            let c = camera.to_world.inverse().transform_point3(p.as_dvec3());
            let depth = -c.z;
            let half_h = 0.5 * camera.vertical_aperture_mm / camera.focal_length_mm;
            let half_w = 0.5 * camera.horizontal_aperture_mm / camera.focal_length_mm;
            assert!(depth >= camera.near - 1e-4, "behind the near plane: {c}");
            assert!(c.x.abs() <= half_w * depth + 1e-3 && c.y.abs() <= half_h * depth + 1e-3, "outside the view: {c}");
        }
    }
    // The drops seen at both frames moved one frame of fall and wind: down, and along 40°.
    let wind = DVec3::new(40f64.to_radians().cos(), 40f64.to_radians().sin(), 0.0);
    let mut common = 0;
    for (k, id) in a.ids.iter().enumerate() {
        let Some(j) = b.ids.iter().position(|x| x == id) else { continue };
        let moved = (b.positions[j] - a.positions[k]).as_dvec3();
        assert!(moved.z < 0.0, "falls: {moved}");
        let horizontal = DVec3::new(moved.x, moved.y, 0.0).normalize();
        assert!(horizontal.dot(wind) > 0.99, "along the wind: {moved}");
        common += 1;
    }
    assert!(common > 10, "{common} drops seen at both frames");
}

#[test]
fn the_waves_move_and_keep_the_waters_level_and_class() {
    let dir = storm();
    let stage = stage(dir);
    assert!(stage.meshes("/World/Terrain/Water").unwrap().is_empty(), "the flat water is hidden");
    let at = |t: f64| stage.meshes_at("/World/Weather/Ocean", Some(t)).unwrap().remove(0);
    let (a, b) = (at(1.0), at(2.0));
    assert_eq!(a.class, "water");
    let eye = stage.cameras().unwrap()[0].position().as_vec3();
    let near: Vec<usize> = (0..a.mesh.positions.len())
        .filter(|&i| a.mesh.positions[i].truncate().distance(eye.truncate()) < 30.0)
        .collect();
    assert!(near.len() > 1000, "fine cells near the camera");
    let heights: Vec<f32> = near.iter().map(|&i| a.mesh.positions[i].z).collect();
    let mean = heights.iter().sum::<f32>() / heights.len() as f32;
    let sd = (heights.iter().map(|h| (h - mean).powi(2)).sum::<f32>() / heights.len() as f32).sqrt();
    assert!(sd > 0.05, "waves near the camera: sd {sd}");
    let moved = near.iter().filter(|&&i| (a.mesh.positions[i] - b.mesh.positions[i]).length() > 1e-3).count();
    assert!(moved > near.len() / 2, "the surface moves between frames ({moved} of {})", near.len());
    let far = a.mesh.positions.iter().map(|p| p.truncate().distance(eye.truncate())).fold(0.0, f32::max);
    assert!(far > 1000.0, "the ocean reaches the whole water ({far} m)");
}

/// One channel of an EXR, through the project's image reader.
fn channel(path: &Path, name: &str) -> Vec<f64> {
    let parts = strata_usd::read_image(path).unwrap();
    parts.iter().find_map(|p| p.channel(name)).unwrap_or_else(|| panic!("{name} in {}", path.display()))
}

#[test]
fn ground_truth_sees_through_the_weather_and_says_where_it_is() {
    let dir = storm();
    // The same scene with the weather's clouds and rain switched off in the user's layer.
    let tmp = tempfile::tempdir().unwrap();
    let clear = copy_without_gt(dir, &tmp.path().join("clear"));
    std::fs::write(
        clear.join("overrides.usda"),
        "#usda 1.0\nover \"World\" {\n over \"Weather\" {\n  over \"Clouds\" (active = false) {}\n  over \"Precipitation\" (active = false) {}\n }\n}\n",
    )
    .unwrap();
    let out = strata(&["gt", clear.to_str().unwrap(), "--frames", "1:2"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    for name in ["depth", "normal", "segmentation"] {
        let file = format!("gt/camera_0/{name}_0001.exr");
        assert!(std::fs::read(dir.join(&file)).unwrap() == std::fs::read(clear.join(&file)).unwrap(), "{file} differs");
    }
    // The waves stay in both: only the clouds and rain were switched off.
    let media = dir.join("gt/camera_0/media_0001.exr");
    let (optical, mask) = (channel(&media, "opticalDepth"), channel(&media, "precipitation"));
    let depth = channel(&dir.join("gt/camera_0/depth_0001.exr"), "Z");
    let sky: Vec<usize> = (0..depth.len()).filter(|&i| !depth[i].is_finite()).collect();
    assert!(!sky.is_empty(), "the camera sees sky");
    let clouded = sky.iter().filter(|&&i| optical[i] > 0.0).count();
    assert!(clouded > sky.len() / 2, "the deck lies in front of most of the sky ({clouded} of {})", sky.len());
    // The ground near the camera lies below the clouds: nothing in front of it.
    let near_ground = (0..depth.len()).filter(|&i| depth[i] < 50.0).collect::<Vec<_>>();
    assert!(near_ground.iter().all(|&i| optical[i] == 0.0), "no volume in front of the near ground");
    let covered = mask.iter().filter(|&&m| m > 0.0).count();
    assert!(covered > 0 && covered < mask.len() * 9 / 10, "the rain covers some pixels ({covered})");
    // Every drop in front of the surface marks the pixel it falls in.
    let stage = stage(dir);
    let camera = &stage.cameras().unwrap()[0];
    let drops = stage.points_at("/World/Weather", Some(1.0)).unwrap().remove(0);
    let (w, h) = (160.0, 90.0);
    let fx = camera.focal_length_mm / camera.horizontal_aperture_mm * w;
    let mut checked = 0;
    for p in &drops.positions {
        let c = camera.to_world.inverse().transform_point3(p.as_dvec3());
        let (x, y) = (w / 2.0 + fx * c.x / -c.z, h / 2.0 - fx * c.y / -c.z);
        let i = y.floor() as usize * 160 + x.floor() as usize;
        if x >= 0.0 && y >= 0.0 && x < w && y < h && -c.z < depth[i] {
            assert_eq!(mask[i], 1.0, "the drop at pixel ({x:.1}, {y:.1}) is in the mask");
            checked += 1;
        }
    }
    assert!(checked > 10, "{checked} drops checked");
    assert!(!clear.join("gt/camera_0/media_0001.exr").exists(), "no media without clouds and particles");

    // --particles: the drops become objects in depth and segmentation.
    let out = strata(&["gt", dir.to_str().unwrap(), "--particles", "--out", tmp.path().join("with").to_str().unwrap()]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(has_class(&tmp.path().join("with/objects.json"), "rain"), "rain among the objects");
}

#[test]
fn an_overcast_sky_renders_darker_and_greyer_than_a_clear_one() {
    let tmp = tempfile::tempdir().unwrap();
    let overcast = r#"
[weather.clouds]
chance = 1.0
kind = "stratocumulus"
extent = 40000.0
voxels = 128

[weather.clouds.params]
coverage = 1.0
density = 1.0
"#;
    let mut means = Vec::new();
    for (name, weather) in [("clear", "[weather]\n"), ("overcast", overcast)] {
        let preset = preset_with(tmp.path(), name, "plain", weather);
        // One exposure for both, the incident meter's: metering each view would undo the
        // difference this test measures. And the view from the anchor, the most open way,
        // whose top fifth is sky.
        let source = std::fs::read_to_string(&preset).unwrap();
        assert!(source.contains("[camera.exposure]\n"), "the plain preset sets its look");
        let pinned = source.replace(
            "[camera.exposure]\n",
            "[camera.view]\npositions = 1\ncontent_weight = 0.0\n\n[camera.exposure]\nmode = \"incident\"\n",
        );
        std::fs::write(&preset, pinned).unwrap();
        let dir = tmp.path().join(name);
        generate(&dir, &preset, &["--no-gt"]);
        let out = strata(&["render", dir.to_str().unwrap(), "--samples", "4"]);
        assert!(out.status.success(), "render {name}: {}", text(&out.stderr));
        means.push(sky_colour(&dir.join("render/passes.exr")));
    }
    let (clear, overcast) = (means[0], means[1]);
    let luminance = |c: [f32; 3]| 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
    let saturation = |c: [f32; 3]| {
        let (max, min) = (c.iter().copied().fold(0.0, f32::max), c.iter().copied().fold(f32::INFINITY, f32::min));
        (max - min) / max.max(1e-6)
    };
    assert!(luminance(overcast) < 0.9 * luminance(clear), "darker: {overcast:?} against {clear:?}");
    assert!(saturation(overcast) < 0.8 * saturation(clear), "greyer: {overcast:?} against {clear:?}");
}

/// The mean colour of the image's top fifth (the sky), from the render's combined pass.
fn sky_colour(passes: &Path) -> [f32; 3] {
    let rgb: Vec<Vec<f64>> =
        ["R", "G", "B"].iter().map(|c| channel(passes, &format!("ViewLayer.Combined.{c}"))).collect();
    let top = rgb[0].len() / 5;
    std::array::from_fn(|c| (rgb[c][..top].iter().sum::<f64>() / top as f64) as f32)
}

#[test]
fn bad_weather_input_is_one_line_naming_the_field() {
    let tmp = tempfile::tempdir().unwrap();
    let out_dir = tmp.path().join("s");
    for (weather, expect) in [
        ("[weather.clouds]\nchance = 1.0\nkind = \"nimbus\"\n", "unknown cloud type `nimbus`"),
        ("[weather.fog]\nchance = 1.0\n\n[weather.fog.params]\ndensity = 5.0\n", "weather.fog.params.density"),
    ] {
        let preset = preset_with(tmp.path(), "bad", "plain", weather);
        let out = strata(&[
            "generate",
            "--seed",
            "1",
            "--out",
            out_dir.to_str().unwrap(),
            "--biome",
            preset.to_str().unwrap(),
        ]);
        let stderr = text(&out.stderr);
        assert!(!out.status.success());
        assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
        assert!(stderr.contains(expect), "`{stderr}` lacks `{expect}`");
        assert!(!out_dir.join("layers").exists(), "no layer for a bad preset");
    }

    // A volume that cannot be written leaves no weather layer.
    let preset = preset_with(tmp.path(), "cloudy", "plain", "[weather.clouds]\nchance = 1.0\nvoxels = 32\n");
    let dir = tmp.path().join("blocked");
    std::fs::create_dir_all(dir.join("assets")).unwrap();
    std::fs::write(dir.join("assets/weather"), b"a file where the folder goes").unwrap();
    let out = strata(&[
        "generate",
        "--seed",
        "1",
        "--out",
        dir.to_str().unwrap(),
        "--biome",
        preset.to_str().unwrap(),
        "--resolution",
        "160x90",
        "--no-render",
        "--no-gt",
    ]);
    let stderr = text(&out.stderr);
    assert!(!out.status.success() && stderr.contains("assets/weather"), "{stderr}");
    assert!(!dir.join("layers/weather.usdc").exists(), "no half layer");
}

#[test]
fn a_camera_under_water_sees_the_waves_from_below() {
    let dir = storm();
    let tmp = tempfile::tempdir().unwrap();
    let below = copy_without_gt(dir, &tmp.path().join("below"));
    let water = stage(dir).meshes("/World/Weather/Ocean").unwrap().remove(0);
    let level = water.mesh.positions.iter().map(|p| p.z).sum::<f32>() / water.mesh.positions.len() as f32;
    let eye = stage(dir).cameras().unwrap()[0].position();
    // Two metres under the mean surface, looking 60 degrees up.
    std::fs::write(
        below.join("overrides.usda"),
        format!(
            "#usda 1.0\nover \"World\" {{\n over \"Cameras\" {{\n  over \"Main\" {{\n   double3 xformOp:translate = ({}, {}, {})\n   float3 xformOp:rotateXYZ = (150, 0, 0)\n  }}\n }}\n}}\n",
            eye.x,
            eye.y,
            level - 2.0
        ),
    )
    .unwrap();
    let out = strata(&["gt", below.to_str().unwrap(), "--frames", "1:1"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let depth = channel(&below.join("gt/camera_0/depth_0001.exr"), "Z");
    let seen = depth.iter().filter(|d| d.is_finite()).count();
    assert!(seen == depth.len(), "the surface above covers the whole view ({seen} of {})", depth.len());
    let distance = channel(&below.join("gt/camera_0/depth_0001.exr"), "distance");
    let median = {
        let mut d = distance.clone();
        d.sort_by(f64::total_cmp);
        d[d.len() / 2]
    };
    assert!(median > 1.0 && median < 20.0, "the surface is metres above, not the sky ({median} m)");
    let objects = objects_of(&below.join("gt/objects.json"));
    assert!(objects.iter().any(|o| o["prim_path"] == "/World/Weather/Ocean"), "the waves are an object");
}

const LEAVES: &str = r#"
[weather]
frames = 2

[weather.wind]
speed = 5.0
speed_jitter = 0.0

[weather.precipitation]
chance = 1.0

[weather.precipitation.params]
kind = "leaves"
density = 2.0
max_particles = 3000
"#;

#[test]
fn windy_leaves_are_instanced_surfaces_that_ground_truth_keeps_apart() {
    let tmp = tempfile::tempdir().unwrap();
    let preset = preset_with(tmp.path(), "leaves", "plain", LEAVES);
    let dir = tmp.path().join("leaves");
    generate(&dir, &preset, &["--no-gt"]);
    let stage = stage(&dir);
    assert!(stage.instancers_at("/World/Weather", Some(1.0)).unwrap().is_empty(), "leaves are not scenery");
    let at = |t: f64| stage.precipitation_instancers_at("/World/Weather", Some(t)).unwrap().remove(0);
    let (a, b) = (at(1.0), at(2.0));
    assert_eq!(a.class, "leaves");
    assert_eq!(a.prototypes.len(), 4, "a few leaf shapes");
    assert!(a.prototypes.iter().all(|(_, parts)| !parts.is_empty() && parts[0].triangles.len() > 4));
    assert!(a.ids.len() > 50, "{} leaves", a.ids.len());
    // A leaf seen at both frames keeps its id and prototype, and falls and turns.
    let (mut common, mut turned) = (0, 0);
    for (k, id) in a.ids.iter().enumerate() {
        let Some(j) = b.ids.iter().position(|x| x == id) else { continue };
        assert_eq!(a.proto_indices[k], b.proto_indices[j]);
        let (ma, mb) = (a.transforms[k], b.transforms[j]);
        assert!(mb.w_axis.z < ma.w_axis.z, "falls");
        // The instance's rotation, its uniform scale divided out.
        let rotation = |m: glam::Mat4| {
            let axes = [m.x_axis, m.y_axis, m.z_axis].map(|a| a.truncate().normalize());
            glam::Quat::from_mat3(&glam::Mat3::from_cols(axes[0], axes[1], axes[2]))
        };
        let (qa, qb) = (rotation(ma), rotation(mb));
        turned += usize::from(qa.angle_between(qb) > 0.01);
        common += 1;
    }
    assert!(common > 20, "{common} leaves seen at both frames");
    assert!(turned > common / 2, "leaves tumble: {turned} of {common} turned");
    // As particles: their centres and sizes (5 cm +-25 %).
    let particles = stage.points_at("/World/Weather", Some(1.0)).unwrap().remove(0);
    assert_eq!(particles.positions.len(), a.ids.len());
    assert!(particles.widths.iter().all(|&w| (0.03..0.07).contains(&w)), "{:?}", &particles.widths[..5]);

    // Ground truth leaves them out of the objects, marks them in the mask, and with
    // --particles has each leaf as its own surface.
    let out = strata(&["gt", dir.to_str().unwrap(), "--frames", "1:1"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(!objects_of(&dir.join("gt/objects.json")).is_empty(), "objects.json lists the scene");
    assert!(!has_class(&dir.join("gt/objects.json"), "leaves"), "no leaves among the objects by default");
    let mask = channel(&dir.join("gt/camera_0/media_0001.exr"), "precipitation");
    assert!(mask.iter().any(|&m| m > 0.0), "the leaves are in the precipitation mask");
    let with = tmp.path().join("with");
    let out = strata(&["gt", dir.to_str().unwrap(), "--particles", "--frames", "1:1", "--out", with.to_str().unwrap()]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(has_class(&with.join("objects.json"), "leaves"), "leaves among the objects with --particles");
}

#[test]
fn the_waves_carry_foam_for_the_water_material() {
    let dir = storm();
    let out = strata(&["cat", dir.join("layers/weather.usdc").to_str().unwrap()]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let layer = text(&out.stdout);
    let line = layer.lines().find(|l| l.contains("primvars:foam.timeSamples")).expect("foam sampled per frame");
    assert!(line.contains("float[]"), "{}", &line[..line.len().min(200)]);
    // The water family reads it.
    let water = strata_materials::find("water").unwrap();
    assert!(water.param("foam_color").is_some());
}

/// The entries of a ground-truth `objects.json`.
fn objects_of(path: &Path) -> Vec<serde_json::Value> {
    common::gt_objects(path)["objects"].as_array().expect("an objects list").clone()
}

fn has_class(path: &Path, class: &str) -> bool {
    objects_of(path).iter().any(|o| o["class"] == class)
}
