//! Every generator added after Infinigen (issue 27) is placed by at least one built-in biome.

#[test]
fn every_added_generator_is_placed_by_a_biome() {
    let placed: Vec<String> = strata_biomes::builtin()
        .into_iter()
        .flat_map(|(name, _)| {
            let preset = strata_biomes::load(name).unwrap_or_else(|e| panic!("{e}"));
            preset.scatter.generators.into_values().map(|p| p.generator).collect::<Vec<_>>()
        })
        .collect();
    for name in strata_placement::ADDED_FOR_INFINIGEN {
        assert!(placed.iter().any(|g| g == name), "no biome places {name}");
    }
}
