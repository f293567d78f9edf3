//! Genome sampling and building per template: `cargo bench -p strata-creatures`.

use strata_core::Seed;
use strata_creatures::{Gait, Genome, Template, TemplateParams, animate};

fn main() {
    divan::main();
}

#[divan::bench(args = Template::ALL)]
fn build(template: Template) -> usize {
    let genome = Genome::sample(template, &TemplateParams::defaults(template), Seed(1)).unwrap();
    genome.build().cage.positions.len()
}

#[divan::bench(args = Template::ALL)]
fn walk_24_frames(bencher: divan::Bencher, template: Template) {
    let creature = Genome::sample(template, &TemplateParams::defaults(template), Seed(1)).unwrap().build();
    let gait = if template == Template::Fish { Gait::Swim } else { Gait::Walk };
    bencher.bench(|| animate(&creature, gait, (0, 23), 24.0, 0.5, &|_| 0.0, &[]).samples.len());
}
