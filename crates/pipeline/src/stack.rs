//! The layer-stack contract, `layers/stack.toml`, compiled into the binary.

use std::sync::OnceLock;

use serde::Deserialize;

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StackContract {
    pub root: String,
    pub render_settings: String,
    #[serde(rename = "layer")]
    pub layers: Vec<LayerContract>,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LayerContract {
    pub name: String,
    /// Path relative to the scene folder.
    pub file: String,
    /// `user` (never rewritten), `stage` (written by the stage of the same name) or `render`
    /// (the exposure the render step metered: `crate::exposure`).
    pub owner: String,
}

impl StackContract {
    pub fn layer(&self, name: &str) -> Option<&LayerContract> {
        self.layers.iter().find(|l| l.name == name)
    }

    pub fn user_layer(&self) -> &LayerContract {
        self.layers.iter().find(|l| l.owner == "user").expect("the contract has a user layer")
    }

    /// The layer the render step stores its metered exposure in.
    pub fn exposure_layer(&self) -> &LayerContract {
        self.layers.iter().find(|l| l.owner == "render").expect("the contract has an exposure layer")
    }

    /// Stage layers weakest first: the order stages run in.
    pub fn run_order(&self) -> impl Iterator<Item = &LayerContract> {
        self.layers.iter().rev().filter(|l| l.owner == "stage")
    }
}

pub fn contract() -> &'static StackContract {
    static CONTRACT: OnceLock<StackContract> = OnceLock::new();
    CONTRACT
        .get_or_init(|| toml::from_str(include_str!("../../../layers/stack.toml")).expect("layers/stack.toml is valid"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn contract_is_consistent() {
        let c = contract();
        assert_eq!(c.layers[0].owner, "user", "the user's layer is strongest");
        let order: Vec<_> = c.run_order().map(|l| l.name.as_str()).collect();
        assert_eq!(order.first(), Some(&"camera"), "the camera runs first: terrain meshes for it");
        assert_eq!(c.layers[1].name, c.exposure_layer().name, "a stored exposure yields only to the user");
        for l in &c.layers {
            assert!(["user", "stage", "render"].contains(&l.owner.as_str()), "{}: owner {}", l.name, l.owner);
            assert!(l.file.ends_with(".usda") || l.file.ends_with(".usdc"), "{}", l.file);
        }
    }
}
