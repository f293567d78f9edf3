//! Corals built by construction: tree corals by three levels of branching (bush, twig), tube
//! corals by extruding faces of a lumpy base into hollow tubes, star corals as domes pitted
//! with polyp cups, and tentacles (polyps) scattered over any coral's body.

mod look;
mod poly;
mod star;
mod sweep;
pub mod tentacles;
mod tree;
mod tube;

use strata_plants::PlantGenerator;
use strata_plants::random;

/// The built corals, in a fixed order.
pub fn generators() -> Vec<Box<dyn PlantGenerator>> {
    vec![
        Box::new(tree::bush_coral()),
        Box::new(tree::twig_coral()),
        Box::new(tube::tube_coral()),
        Box::new(tree::elkhorn_coral()),
        Box::new(tree::fan_coral()),
        Box::new(star::star_coral()),
    ]
}
