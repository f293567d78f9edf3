//! The generators issue 27 added, by Infinigen's names: the one list the tests over them (and
//! the biomes' check that each is placed somewhere) share.

/// Monocots, dead wood, ground, cover on objects, corals.
pub const ADDED_FOR_INFINIGEN: [&str; 22] = [
    "agave",
    "banana_plant",
    "taro",
    "tall_grass",
    "maize",
    "wheat",
    "tussock",
    "veratrum",
    "fallen_tree",
    "hollow_tree",
    "rotten_tree",
    "stump",
    "dandelion",
    "pebbles",
    "boulder_pile",
    "lichen",
    "ivy",
    "slime_mold",
    "shelf_fungus",
    "elkhorn_coral",
    "fan_coral",
    "star_coral",
];
