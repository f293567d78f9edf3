//! Corals grown by simulation (after Infinigen's coral templates, supplement 7.3.6, and the
//! "Diff. Growth", "Reaction Diffusion" and "Laplacian" coral parameters of Table 7):
//!
//! | generator | grown by | step budget |
//! | --- | --- | --- |
//! | `leather_coral`, `table_coral` | differential growth of a colony of discs ([`colony`]), then smoothed, Loop-subdivided (Near) and solidified | [`colony::STEP_BUDGET`] |
//! | `brain_coral`, `honeycomb_coral` | Gray-Scott reaction-diffusion on an icosphere's vertex graph ([`gray_scott`]), displacing a lumpy dome | the `timesteps` parameter, at most 2,000 |
//! | `cauliflower_coral` | Kobayashi's phase-field dendritic growth on a 41 x 41 x 31 grid ([`phase_field`]), meshed by marching cubes | [`cauliflower::STEP_BUDGET`] |
//!
//! Every coral is one closed `Body` in the `coral` family, z up, metres, resting on the
//! origin. The simulations do not depend on the detail level: `Detail::Far` meshes the same
//! grown shape more coarsely.

mod cauliflower;
mod colony;
mod diff_growth;
mod gray_scott;
mod look;
mod noise;
mod phase_field;
mod reaction_diffusion;
mod sheet;

use strata_plants::PlantGenerator;

pub fn generators() -> Vec<Box<dyn PlantGenerator>> {
    vec![
        Box::new(diff_growth::leather()),
        Box::new(diff_growth::table()),
        Box::new(reaction_diffusion::brain()),
        Box::new(reaction_diffusion::honeycomb()),
        Box::new(cauliflower::species()),
    ]
}

/// Steps and time of each simulation alone, at the defaults:
/// `cargo test -p strata-corals --release --lib report_simulations -- --ignored --nocapture`.
#[cfg(test)]
#[test]
#[ignore]
fn report_simulations() {
    use std::time::Instant;
    use strata_core::Seed;
    for seed in 0..3 {
        for species in [diff_growth::leather(), diff_growth::table()] {
            let start = Instant::now();
            let grown = colony::grow(&diff_growth::settings(&species.params, Seed(seed)), Seed(seed).child("growth"));
            let ms = start.elapsed().as_secs_f64() * 1e3;
            println!(
                "{:18} seed {seed}: {:4} steps, {:5} faces, {ms:6.1} ms",
                species.name,
                grown.steps,
                grown.triangles.len()
            );
        }
        for species in [reaction_diffusion::brain(), reaction_diffusion::honeycomb()] {
            let start = Instant::now();
            let (_, steps) = reaction_diffusion::grown_field(&species.params, Seed(seed));
            println!(
                "{:18} seed {seed}: {steps:4} steps, {:6.1} ms",
                species.name,
                start.elapsed().as_secs_f64() * 1e3
            );
        }
        let start = Instant::now();
        let field = cauliflower::grown(&cauliflower::LaplacianParams::default(), Seed(seed));
        let ms = start.elapsed().as_secs_f64() * 1e3;
        println!("cauliflower_coral  seed {seed}: {:4} steps of {:.5}, {ms:6.1} ms", field.steps, field.step_size);
    }
}
