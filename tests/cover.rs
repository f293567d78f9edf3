//! Ground cover, measured as `strata bench frame` measures it: the share of the land in the
//! lowest 45 % of the frame that ground truth labels as plants, on small frames of a seed
//! that is not the gallery's. The targets: 85 % on the plain and in the forest, 80 %
//! by the river (whose water is left out).

use std::path::Path;
use std::process::Command;

fn cover(biome: &str) -> f64 {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join(biome);
    let args = ["generate", "--seed", "2", "--biome", biome, "--resolution", "320x180", "--no-render"];
    let out = Command::new(env!("CARGO_BIN_EXE_strata"))
        .args(args)
        .args(["--out", dir.to_str().unwrap()])
        .output()
        .expect("strata runs");
    assert!(out.status.success(), "{biome}: {}", String::from_utf8_lossy(&out.stderr));
    let figures = strata_bench::frame::scene_figures(Path::new(&dir)).unwrap().expect("ground truth");
    figures.plant_cover_of_land.expect("land in the lower frame")
}

#[test]
fn the_plain_is_covered() {
    let share = cover("plain");
    assert!(share >= 0.85, "plants cover {:.1} % of the plain's lower land", 100.0 * share);
}

#[test]
fn the_forest_floor_is_covered() {
    let share = cover("forest");
    assert!(share >= 0.85, "plants cover {:.1} % of the forest's lower land", 100.0 * share);
}

#[test]
fn the_river_banks_are_covered() {
    let share = cover("river");
    assert!(share >= 0.80, "plants cover {:.1} % of the river's lower land", 100.0 * share);
}
