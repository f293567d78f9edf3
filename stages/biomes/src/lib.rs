//! Scene-type presets. Each biome is one TOML file in this folder, compiled in; a user can
//! also pass the path of their own preset file. Every field is typed and range-checked.

use std::path::Path;

use serde::{Deserialize, Serialize};
use strata_core::preset::{Params, PresetError, Visitor, from_toml};
use strata_gt::GtParams;
use strata_placement::ScatterParams;
use strata_stage_camera::{CameraParams, Policy};
use strata_stage_creatures::{CreaturesParams, Habitat};
use strata_stage_fluids::FluidsParams;
use strata_stage_lights::LightsParams;
use strata_stage_terrain::TerrainParams;
use strata_stage_weather::WeatherParams;

/// The built-in biomes, by name.
const BUILTIN: &[(&str, &str)] = &[
    ("plain", include_str!("../plain.toml")),
    ("mountain", include_str!("../mountain.toml")),
    ("desert", include_str!("../desert.toml")),
    ("canyon", include_str!("../canyon.toml")),
    ("cave", include_str!("../cave.toml")),
    ("coast", include_str!("../coast.toml")),
    ("arctic", include_str!("../arctic.toml")),
    ("islands", include_str!("../islands.toml")),
    ("forest", include_str!("../forest.toml")),
    ("snowy_forest", include_str!("../snowy_forest.toml")),
    ("tropical", include_str!("../tropical.toml")),
    ("volcanic", include_str!("../volcanic.toml")),
    ("cliff", include_str!("../cliff.toml")),
    ("river", include_str!("../river.toml")),
    ("simulated_river", include_str!("../simulated_river.toml")),
    ("tilted_river", include_str!("../tilted_river.toml")),
    ("under_water", include_str!("../under_water.toml")),
    ("coral_reef", include_str!("../coral_reef.toml")),
    ("kelp_forest", include_str!("../kelp_forest.toml")),
];

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default, rules = Self::rules)]
pub struct Preset {
    #[param(skip)]
    pub description: String,
    #[param(section)]
    pub camera: CameraParams,
    #[param(section)]
    pub terrain: TerrainParams,
    #[param(section)]
    pub scatter: ScatterParams,
    /// Creatures by group; optional in a preset file (none: no animals). Listed by hand (the
    /// groups are named by the preset), so not clamped here.
    #[serde(default)]
    #[param(section, unclamped)]
    pub creatures: CreaturesParams,
    #[param(section)]
    pub lights: LightsParams,
    /// Simulated flows; optional in a preset file (none: nothing flows).
    #[serde(default)]
    #[param(section)]
    pub fluids: FluidsParams,
    /// Weather; optional in a preset file (none: a clear, calm day).
    #[serde(default)]
    #[param(section)]
    pub weather: WeatherParams,
    /// Ground truth settings; optional in a preset file.
    #[serde(default)]
    #[param(section)]
    pub gt: GtParams,
}

impl Preset {
    fn rules(&self, v: &mut dyn Visitor) {
        let walker = self.creatures.groups.values().any(|g| g.count > 0 && g.habitat() == Habitat::Ground);
        v.rule(
            "camera.trajectory.policy",
            self.camera.trajectory.policy != Policy::Follow || walker,
            "\"follow\" only with a [creatures] group that walks on open ground (carnivores, herbivores)",
        );
    }
}

/// Names and one-line descriptions of the built-in biomes.
pub fn builtin() -> Vec<(&'static str, String)> {
    BUILTIN
        .iter()
        .map(|(name, text)| (*name, from_toml::<Preset>(text, name).map(|p| p.description).unwrap_or_default()))
        .collect()
}

/// A built-in biome by name, or a preset file when `name` is a path to a `.toml` file.
pub fn load(name: &str) -> Result<Preset, PresetError> {
    let text = source(name)?;
    let label = if BUILTIN.iter().any(|(n, _)| *n == name) { format!("biome {name}") } else { name.to_owned() };
    from_toml(&text, &label)
}

/// The TOML text of a built-in biome, or of the preset file at `name`.
pub fn source(name: &str) -> Result<String, PresetError> {
    if let Some((_, text)) = BUILTIN.iter().find(|(n, _)| *n == name) {
        return Ok((*text).to_owned());
    }
    let path = Path::new(name);
    if path.extension().is_some_and(|e| e == "toml") {
        return std::fs::read_to_string(path).map_err(|e| PresetError {
            source_name: name.to_owned(),
            field: String::new(),
            message: format!("cannot read: {e}"),
        });
    }
    let known: Vec<&str> = BUILTIN.iter().map(|(n, _)| *n).collect();
    Err(PresetError {
        source_name: name.to_owned(),
        field: String::new(),
        message: format!("unknown biome (built-in: {}; or give the path of a .toml preset)", known.join(", ")),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_builtin_biome_loads() {
        for (name, _) in BUILTIN {
            load(name).unwrap_or_else(|e| panic!("{e}"));
        }
    }

    /// The camera stands on the ground of every biome, not on a rock mass or a floating
    /// island, for a few scene seeds.
    #[test]
    fn every_biome_has_ground_under_the_camera() {
        use strata_sdf::{Element, TerrainSdf};
        for (name, _) in BUILTIN {
            let preset = load(name).unwrap();
            for seed in 0..3 {
                let field = TerrainSdf::for_scene(&preset.terrain.shape, strata_core::Seed(seed));
                let anchor = field.camera_anchor();
                let (floor, _) = field.floor_below(anchor).unwrap_or_else(|e| panic!("{name}: {e:?}"));
                let element = field.attributes(floor).element;
                assert!(!matches!(element, Element::Islands | Element::ErodedRocks), "{name} {seed}: on {element:?}");
                if element != Element::Cave {
                    let ground = field.height(floor.x, floor.y);
                    assert!((floor.z - ground).abs() < 0.1, "{name} {seed}: floor {} over ground {ground}", floor.z);
                }
            }
        }
    }

    /// Under-water scenes: the camera stands below the water surface and above the floor, as
    /// the camera stage places it, for a few scene seeds.
    #[test]
    fn under_water_cameras_are_between_the_surface_and_the_floor() {
        use strata_sdf::TerrainSdf;
        let mut checked = 0;
        for (name, _) in BUILTIN {
            let preset = load(name).unwrap();
            if !preset.camera.under_water {
                continue;
            }
            for seed in 0..4 {
                let scene = strata_core::Seed(seed);
                let field = TerrainSdf::for_scene(&preset.terrain.shape, scene);
                let placed = strata_stage_camera::place(
                    &preset.camera,
                    &field,
                    &preset.scatter,
                    scene,
                    strata_pipeline::stage_seed(scene, "camera"),
                )
                .unwrap_or_else(|e| panic!("{name} {seed}: {e}"));
                let eye = placed.position.as_vec3();
                let level = field.water_level().expect("water");
                let (floor, _) = field.floor_below(eye).unwrap();
                assert!(eye.z < level - 0.4, "{name} {seed}: camera at {} under a surface at {level}", eye.z);
                assert!(eye.z > floor.z + 0.4, "{name} {seed}: camera at {} over a floor at {}", eye.z, floor.z);
                checked += 1;
            }
        }
        assert!(checked >= 12, "three under-water biomes, four seeds each: {checked}");
    }

    /// A 4-frame walk on the default scene: above the terrain by the clearance, away from
    /// every obstacle placement the scatter stage may make, within the speed and turn-rate
    /// bounds, moving, and the same on a second run.
    /// `follow` needs someone to follow: a preset without a walking group is refused, naming
    /// the field.
    #[test]
    fn follow_needs_a_walker() {
        use strata_core::preset::Validate;
        let mut preset = load("plain").unwrap();
        preset.camera.trajectory.policy = Policy::Follow;
        assert!(preset.validate().is_ok(), "the plain has deer");
        for group in preset.creatures.groups.values_mut() {
            if group.habitat() == Habitat::Ground {
                group.count = 0;
            }
        }
        let err = preset.validate().unwrap_err().0;
        assert_eq!(err.len(), 1, "{err:?}");
        assert!(err[0].0 == "camera.trajectory.policy" && err[0].1.contains("follow"), "{err:?}");
    }

    #[test]
    fn a_four_frame_walk_on_the_plain_keeps_its_bounds() {
        use strata_sdf::TerrainSdf;
        use strata_stage_camera::{place, view_frame, walk};
        let preset = load("plain").unwrap();
        let (scene, fps) = (strata_core::Seed(1), 24.0);
        let field = TerrainSdf::for_scene(&preset.terrain.shape, scene);
        let seed = strata_pipeline::stage_seed(scene, "camera");
        let start = place(&preset.camera, &field, &preset.scatter, scene, seed).unwrap();
        let run = || walk(&preset.camera, &field, &preset.scatter, (1, 4), fps, scene, seed, &start).unwrap();
        let t = run();
        assert_eq!(t, run(), "deterministic");
        let p = &preset.camera.trajectory;
        assert_eq!(t.poses.len(), 4);
        assert_eq!(t.poses[0].position, start.position, "starts at the static placement");
        // Every obstacle placement within 100 m, independently of the walk's own reach.
        let obstacles = strata_placement::obstacles(
            &preset.scatter,
            &field,
            strata_placement::scatter_seed(scene),
            start.position.as_vec3(),
            100.0,
        );
        assert!(obstacles.len() > 10, "the plain has boulders, bushes and trees near: {}", obstacles.len());
        for (k, pose) in t.poses.iter().enumerate() {
            let eye = pose.position.as_vec3();
            let ground = f64::from(field.distance(eye));
            assert!(ground >= p.clearance.max(preset.camera.near), "frame {k}: {ground} m from the terrain");
            let closest = obstacles.iter().map(|o| f64::from(o.distance(eye))).fold(f64::INFINITY, f64::min);
            assert!(closest >= p.min_obstacle_distance, "frame {k}: {closest} m from an obstacle");
        }
        for pair in t.poses.windows(2) {
            let speed = (pair[1].position - pair[0].position).length() * fps;
            let (a, b) =
                (view_frame(pair[0].pitch_deg, pair[0].yaw_deg).0, view_frame(pair[1].pitch_deg, pair[1].yaw_deg).0);
            let turn = a.angle_between(b).to_degrees() * fps;
            assert!(speed > 0.1 && speed <= p.speed + 1e-9, "speed {speed} m/s");
            assert!(turn <= p.turn_rate_deg + 1e-9, "turn {turn} deg/s");
        }
        assert!(t.length > 0.05, "the camera moves: {} m", t.length);
    }

    #[test]
    fn unknown_biome_is_named() {
        let e = load("tundra").unwrap_err().to_string();
        assert_eq!(
            e,
            "preset tundra: unknown biome (built-in: plain, mountain, desert, canyon, cave, coast, arctic, islands, forest, snowy_forest, tropical, volcanic, cliff, river, simulated_river, tilted_river, under_water, coral_reef, kelp_forest; or give the path of a .toml preset)"
        );
    }

    #[test]
    fn preset_file_errors_name_the_field() {
        let dir = std::env::temp_dir().join(format!("strata-biome-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("bad.toml");
        let text = BUILTIN[0].1.replace("pitch_deg = -8.0", "pitch_deg = -95.0");
        std::fs::write(&file, text).unwrap();
        let e = load(file.to_str().unwrap()).unwrap_err();
        assert_eq!(e.field, "camera.pitch_deg");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// The new elements' parameters are range-checked and typo-checked like the rest.
    #[test]
    fn element_parameter_errors_name_the_field() {
        let dir = std::env::temp_dir().join(format!("strata-biome-elements-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let text = |name: &str| BUILTIN.iter().find(|(n, _)| *n == name).unwrap().1;
        let cases = [
            ("desert", "coverage = 0.08", "coverage = 1.5", "terrain.shape.voronoi_rocks.coverage"),
            ("canyon", "layering = 3.0", "layering = 0.5", "terrain.shape.eroded_rocks.layering"),
            ("islands", "count = 14", "count = 0", "terrain.shape.islands.count"),
            ("arctic", "blend = 160.0", "blend = 600.0", "terrain.shape.tiles.blend"),
            ("arctic", "snow_iterations = 80", "snow_iterations = 1900", "terrain.shape.tiles.snow_iterations"),
            ("mountain", "max_slope = 1.3", "max_slope = 0.0", "terrain.shape.snow.max_slope"),
        ];
        for (biome, from, to, field) in cases {
            assert!(text(biome).contains(from), "{biome} has no `{from}`");
            let file = dir.join(format!("{biome}.toml"));
            std::fs::write(&file, text(biome).replace(from, to)).unwrap();
            let e = load(file.to_str().unwrap()).unwrap_err();
            assert_eq!(e.field, field, "{e}");
        }
        let file = dir.join("typo.toml");
        std::fs::write(&file, text("islands").replace("num_scales = 5", "num_scale = 5")).unwrap();
        assert!(load(file.to_str().unwrap()).is_err(), "an unknown island field is rejected");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
