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
    /// `user` (never rewritten) or `stage` (written by the stage of the same name).
    pub owner: String,
}

impl StackContract {
    pub fn layer(&self, name: &str) -> Option<&LayerContract> {
        self.layers.iter().find(|l| l.name == name)
    }

    pub fn user_layer(&self) -> &LayerContract {
        self.layers.iter().find(|l| l.owner == "user").expect("the contract has a user layer")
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
        for l in &c.layers {
            assert!(l.owner == "user" || l.owner == "stage", "{}: owner {}", l.name, l.owner);
            assert!(l.file.ends_with(".usda") || l.file.ends_with(".usdc"), "{}", l.file);
        }
    }
}
