//! Named, range-checked parameter blocks shared by the tree, bush and litter presets. Each
//! block lists its ranges once (in `visit`); generators clamp into the same ranges so that
//! any value, even an unvalidated one, gives valid geometry.

use serde::{Deserialize, Serialize};
use strata_core::preset::Params;

/// Trunks, main branches (recursive paths) and the crown filled by space colonisation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct SkeletonParams {
    /// height of the crown top above the ground (m)
    #[param(range = 0.2..=40.0, unit = "m")]
    pub growth_height: f64,
    /// weight of the random direction in each trunk step
    #[param(range = 0.0..=1.0)]
    pub trunk_warp: f64,
    /// stems rising from the ground
    #[param(range = 1..=8)]
    pub num_trunks: i64,
    /// fraction of the trunk below the first branch
    #[param(range = 0.0..=0.9)]
    pub branching_start: f64,
    /// angle of a branch from its parent (degrees)
    #[param(range = 10.0..=100.0, unit = "deg")]
    pub branching_angle: f64,
    /// chance that a trunk node branches
    #[param(range = 0.0..=1.0)]
    pub branching_density: f64,
    /// branches sprouting together at one node (a whorl)
    #[param(range = 1..=8)]
    pub whorl_size: i64,
    /// main branch length as a fraction of its parent
    #[param(range = 0.05..=1.0)]
    pub branch_length: f64,
    /// weight of the random direction in each branch step
    #[param(range = 0.0..=1.5)]
    pub branch_warp: f64,
    /// upward pull on branches (negative droops)
    #[param(range = -0.5..=0.5)]
    pub pull_dir_vertical: f64,
    /// outward pull on branches
    #[param(range = -0.5..=0.5)]
    pub pull_dir_horizontal: f64,
    /// how much lower branches outgrow upper ones (1: a cone)
    #[param(range = 0.0..=1.0)]
    pub outgrowth: f64,
    /// trunk base radius as a fraction of height
    #[param(range = 0.003..=0.08)]
    pub branch_thickness: f64,
    /// crown volume of the attractors: 0 ellipsoid, 1 cone, 2 cylinder, 3 ball, 4 cube
    #[param(range = 0..=4)]
    pub space_colonization_shape: i64,
    /// horizontal radius of the crown volume (m)
    #[param(range = 0.1..=12.0, unit = "m")]
    pub crown_radius: f64,
    /// space colonisation attractor points
    #[param(range = 0..=4000)]
    pub attractor_count: i64,
    /// space colonisation growth steps
    #[param(range = 0..=60)]
    pub colonization_steps: i64,
}

/// Twig templates (grown like the tree, smaller and more branched) and their placement.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct TwigParams {
    /// chance that an outer branch node carries a twig
    #[param(range = 0.0..=1.0)]
    pub twig_density: f64,
    /// twig length (m)
    #[param(range = 0.03..=1.5, unit = "m")]
    pub twig_scale: f64,
    /// nodes along a twig's main stem
    #[param(range = 3..=16)]
    pub twig_pts: i64,
    /// fraction of a twig before it forks
    #[param(range = 0.0..=0.9)]
    pub twig_branching_start: f64,
    /// chance that a twig node forks
    #[param(range = 0.0..=1.0)]
    pub twig_branching_density: f64,
    /// random turn of each placed twig
    #[param(range = 0.0..=1.0)]
    pub twig_rot_randomness: f64,
    /// downward pull on twigs (negative lifts)
    #[param(range = -1.0..=1.0)]
    pub twig_pull_factor: f64,
    /// sub-twig length as a fraction of its parent
    #[param(range = 0.2..=0.9)]
    pub twig_size_decay: f64,
}

/// Leaf shape, size, bend and colour.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct LeafParams {
    /// 0 ovate, 1 serrated, 2 maple, 3 ginkgo, 4 pine needles, 5 spray
    #[param(range = 0..=5)]
    pub leaf_shape: i64,
    /// leaf (or needle) length (m)
    #[param(range = 0.01..=0.4, unit = "m")]
    pub leaf_size: f64,
    /// leaves (needle clusters) per twig node
    #[param(range = 0.1..=4.0)]
    pub leaf_density: f64,
    /// fold of each half about the midrib (radians)
    #[param(range = 0.0..=1.2, unit = "rad")]
    pub leaf_fold: f64,
    /// bend along the leaf's length (radians)
    #[param(range = -1.5..=1.5, unit = "rad")]
    pub leaf_curl: f64,
    /// colour from summer green to autumn yellow-red
    #[param(range = 0.0..=1.0)]
    pub autumn: f64,
    /// per-leaf variation of hue and value
    #[param(range = 0.0..=0.5)]
    pub color_jitter: f64,
}

/// Bark material.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct BarkParams {
    /// linear albedo of the bark
    #[param(range = 0.03..=0.7)]
    pub bark_albedo: f64,
    /// size of the bark furrows (m), for the material
    #[param(range = 0.002..=0.5, unit = "m")]
    pub furrow_scale: f64,
}

/// A tree or bush with leaves.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct TreeParams {
    #[param(section)]
    pub skeleton: SkeletonParams,
    #[param(section)]
    pub twigs: TwigParams,
    #[param(section)]
    pub leaves: LeafParams,
    #[param(section)]
    pub bark: BarkParams,
}

/// A bare tree: branches and twigs, no leaves.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct BareTreeParams {
    #[param(section)]
    pub skeleton: SkeletonParams,
    #[param(section)]
    pub twigs: TwigParams,
    #[param(section)]
    pub bark: BarkParams,
}

/// A palm: a tall curved bare trunk and a crown of fronds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct PalmParams {
    /// trunk height (m)
    #[param(range = 2.0..=30.0, unit = "m")]
    pub growth_height: f64,
    /// sideways curve of the trunk
    #[param(range = 0.0..=1.0)]
    pub trunk_warp: f64,
    /// trunk base radius as a fraction of height
    #[param(range = 0.005..=0.05)]
    pub branch_thickness: f64,
    /// fronds in the crown
    #[param(range = 4..=40)]
    pub frond_count: i64,
    /// frond length (m)
    #[param(range = 0.5..=6.0, unit = "m")]
    pub frond_length: f64,
    /// leaflets on each side of a frond
    #[param(range = 6..=80)]
    pub leaflet_count: i64,
    /// leaflet width (m)
    #[param(range = 0.01..=0.1, unit = "m")]
    pub leaflet_width: f64,
    /// how far a frond arches down towards its tip (radians)
    #[param(range = 0.0..=2.0, unit = "rad")]
    pub frond_droop: f64,
    /// fold of each leaflet about its midrib (radians)
    #[param(range = 0.0..=1.2, unit = "rad")]
    pub leaf_fold: f64,
    /// per-frond variation of hue and value
    #[param(range = 0.0..=0.5)]
    pub color_jitter: f64,
    #[param(section)]
    pub bark: BarkParams,
}

/// A patch of fallen pieces (leaves, twigs or needles) on the ground.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct LitterParams {
    /// radius of the patch (m)
    #[param(range = 0.1..=0.6, unit = "m")]
    pub patch_radius: f64,
    /// pieces in the patch (leaves, twigs, or needle bunches)
    #[param(range = 1..=120)]
    pub count: i64,
    /// length of one piece (m)
    #[param(range = 0.01..=0.5, unit = "m")]
    pub piece_size: f64,
    /// how much a dried piece curls (radians)
    #[param(range = 0.0..=1.5, unit = "rad")]
    pub curl: f64,
    /// colour from fresh-fallen to dark and weathered
    #[param(range = 0.0..=1.0)]
    pub dryness: f64,
}
