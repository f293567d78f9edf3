//! A library material for each creature part, by what the part is made of and the template:
//! a big cat's coat is striped, spotted or rosetted, a herbivore's dappled (a giraffe's print
//! only on a long neck), birds feathered, fish scaled with ray-stiffened fins, beetles and
//! dragonflies in chitin, crabs and lobsters in a red or teal shell, reptiles in scales,
//! frogs in wet skin; eyes with cornea, iris and pupil, teeth ivory, tongues pink.

use glam::Vec3;
use rand::RngExt;
use strata_core::Seed;
use strata_creatures::{Creature, Template};
use strata_materials::{Material, ParamValue};

/// A neck at least this long over the body makes a herbivore giraffe-like.
const GIRAFFE_NECK: f32 = 0.6;

fn colour(r: f32, g: f32, b: f32) -> ParamValue {
    ParamValue::Color(Vec3::new(r, g, b))
}

/// The family (and a few values) for a part of `look` ("fur", "feathers", "scales", "chitin",
/// "shell", "skin", "eye", "eyeball", "teeth", "tongue", "horn", "hoof", "claw", "beak",
/// "fin", "membrane") on `creature`.
pub fn part_material(creature: &Creature, look: &str, seed: Seed) -> Result<Material, String> {
    let template = creature.template;
    let mut rng = seed.child("family").rng();
    let (family, given): (&str, Vec<(&str, ParamValue)>) = match (template, look) {
        (_, "eyeball") => {
            let irises = [colour(0.48, 0.32, 0.08), colour(0.62, 0.50, 0.10), colour(0.20, 0.12, 0.05)];
            ("eyeball", vec![("iris_color", irises[rng.random_range(0..3)])])
        }
        (_, "teeth") => ("bone", vec![("color", colour(0.78, 0.74, 0.62))]),
        (_, "tongue") => {
            let pink = vec![
                ("color", colour(0.55, 0.18, 0.20)),
                ("spot_color", colour(0.45, 0.12, 0.14)),
                ("belly_color", colour(0.50, 0.16, 0.18)),
                ("spot_radius", ParamValue::Number(0.1)),
            ];
            ("slimy", pink)
        }
        (_, "membrane") => {
            let clear = vec![("color", colour(0.55, 0.58, 0.52)), ("translucency", ParamValue::Number(0.85))];
            ("fin", clear)
        }
        (Template::Carnivore, "fur" | "skin") => (["tiger", "rosettes", "spots"][rng.random_range(0..3)], vec![]),
        (Template::Herbivore, "fur" | "skin") => {
            if creature.neck_ratio >= GIRAFFE_NECK {
                ("giraffe", vec![])
            } else {
                // A deer's coat: pale dapples on brown.
                let spots = vec![
                    ("color", colour(0.36, 0.22, 0.11)),
                    ("spot_color", colour(0.62, 0.55, 0.45)),
                    ("spot_radius", ParamValue::Number(0.15)),
                ];
                ("spots", spots)
            }
        }
        (Template::Bird, "fur" | "skin" | "feathers") => ("feathers", vec![]),
        (Template::Fish, "fin") => ("fin", vec![]),
        (Template::Fish, _) if look != "eye" => ("fish_scales", vec![]),
        (Template::Beetle | Template::Dragonfly, _) if look != "eye" => ("chitin", vec![]),
        (_, "shell") => {
            // Cooked-red and live teal-blue shells, as Infinigen's crustacean hues.
            let shells = [
                (colour(0.32, 0.06, 0.03), colour(0.45, 0.12, 0.05)),
                (colour(0.04, 0.10, 0.12), colour(0.08, 0.20, 0.22)),
            ];
            let (c, sheen) = shells[usize::from(rng.random::<f32>() < 0.4)];
            ("chitin", vec![("color", c), ("sheen_color", sheen)])
        }
        (Template::Frog, "skin") => ("slimy", vec![]),
        (_, "feathers") => ("feathers", vec![]),
        (_, "fin") => ("fin", vec![]),
        (_, "scales") => ("reptile_scales", vec![]),
        (_, "horn" | "hoof") => ("horn", vec![]),
        (_, "claw" | "beak") => ("bone", vec![("color", colour(0.25, 0.22, 0.18))]),
        // Compound eyes: dark and glossy.
        (_, "eye") => ("chitin", vec![("color", colour(0.03, 0.025, 0.02))]),
        _ => ("bone", vec![]),
    };
    let f = strata_materials::find(family)?;
    let given: Vec<(&str, ParamValue)> = given.into_iter().filter(|(n, _)| f.param(n).is_some()).collect();
    Material::with_values(f, &given, seed)
}
