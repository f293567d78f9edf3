//! A library material for each creature part, by what the part is made of and the template:
//! a big cat's coat is striped, spotted or rosetted, a herbivore's patched or spotted in
//! browns, birds feathered, fish scaled with ray-stiffened fins, beetles in chitin.

use glam::Vec3;
use rand::RngExt;
use strata_core::Seed;
use strata_creatures::Template;
use strata_materials::{Material, ParamValue};

/// The family (and a few values) for a part of `look` ("fur", "feathers", "scales", "chitin",
/// "skin", "eye", "horn", "hoof", "claw", "beak", "fin") on a creature of `template`.
pub fn part_material(template: Template, look: &str, seed: Seed) -> Result<Material, String> {
    let mut rng = seed.child("family").rng();
    let (family, given): (&str, Vec<(&str, ParamValue)>) = match (template, look) {
        (Template::Carnivore, "fur" | "skin") => (["tiger", "rosettes", "spots"][rng.random_range(0..3)], vec![]),
        (Template::Herbivore, "fur" | "skin") => {
            if rng.random::<f32>() < 0.5 {
                ("giraffe", vec![])
            } else {
                // A deer's coat: pale dapples on brown.
                let spots = vec![
                    ("color", ParamValue::Color(Vec3::new(0.36, 0.22, 0.11))),
                    ("spot_color", ParamValue::Color(Vec3::new(0.62, 0.55, 0.45))),
                    ("spot_radius", ParamValue::Number(0.15)),
                ];
                ("spots", spots)
            }
        }
        (Template::Bird, "fur" | "skin" | "feathers") => ("feathers", vec![]),
        (Template::Fish, "fin") => ("fin", vec![]),
        (Template::Fish, _) if look != "eye" => ("fish_scales", vec![]),
        (Template::Beetle, _) if look != "eye" => ("chitin", vec![]),
        (_, "feathers") => ("feathers", vec![]),
        (_, "fin") => ("fin", vec![]),
        (_, "scales") => ("reptile_scales", vec![]),
        (_, "horn" | "hoof") => ("horn", vec![]),
        (_, "claw" | "beak") => ("bone", vec![("color", ParamValue::Color(Vec3::new(0.25, 0.22, 0.18)))]),
        // A dark, glossy eye.
        (_, "eye") => ("chitin", vec![("color", ParamValue::Color(Vec3::new(0.03, 0.025, 0.02)))]),
        _ => ("bone", vec![]),
    };
    let f = strata_materials::find(family)?;
    let given: Vec<(&str, ParamValue)> = given.into_iter().filter(|(n, _)| f.param(n).is_some()).collect();
    Material::with_values(f, &given, seed)
}
