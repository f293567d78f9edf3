//! Cover that grows on ground, logs and rocks, after Infinigen's scatters of the same names:
//! lichen rosettes, creeping ivy, slime mold networks and shelf fungus brackets. Each is an
//! instance the scatter stage places like any plant (the moss cushion's reasoning: one mesh
//! serves every surface it stands on).

pub mod ivy;
pub mod lichen;
pub mod shelf_fungus;
pub mod slime_mold;
