//! Named, range-checked parameter blocks shared by the tree, bush and litter presets. Each
//! block lists its ranges once (in `visit`); generators clamp into the same ranges so that
//! any value, even an unvalidated one, gives valid geometry.

use serde::{Deserialize, Serialize};
use strata_core::preset::{Params, Visitor};

/// Trunks, main branches (recursive paths) and the crown filled by space colonisation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SkeletonParams {
    pub growth_height: f64,
    pub trunk_warp: f64,
    pub num_trunks: i64,
    pub branching_start: f64,
    pub branching_angle: f64,
    pub branching_density: f64,
    pub whorl_size: i64,
    pub branch_length: f64,
    pub branch_warp: f64,
    pub pull_dir_vertical: f64,
    pub pull_dir_horizontal: f64,
    pub outgrowth: f64,
    pub branch_thickness: f64,
    pub space_colonization_shape: i64,
    pub crown_radius: f64,
    pub attractor_count: i64,
    pub colonization_steps: i64,
}

impl Params for SkeletonParams {
    fn visit(&self, v: &mut dyn Visitor) {
        v.number("growth_height", self.growth_height, 0.2..=40.0, "height of the crown top above the ground (m)");
        v.number("trunk_warp", self.trunk_warp, 0.0..=1.0, "weight of the random direction in each trunk step");
        v.integer("num_trunks", self.num_trunks, 1..=8, "stems rising from the ground");
        v.number("branching_start", self.branching_start, 0.0..=0.9, "fraction of the trunk below the first branch");
        v.number("branching_angle", self.branching_angle, 10.0..=100.0, "angle of a branch from its parent (degrees)");
        v.number("branching_density", self.branching_density, 0.0..=1.0, "chance that a trunk node branches");
        v.integer("whorl_size", self.whorl_size, 1..=8, "branches sprouting together at one node (a whorl)");
        v.number("branch_length", self.branch_length, 0.05..=1.0, "main branch length as a fraction of its parent");
        v.number("branch_warp", self.branch_warp, 0.0..=1.5, "weight of the random direction in each branch step");
        v.number("pull_dir_vertical", self.pull_dir_vertical, -0.5..=0.5, "upward pull on branches (negative droops)");
        v.number("pull_dir_horizontal", self.pull_dir_horizontal, -0.5..=0.5, "outward pull on branches");
        v.number("outgrowth", self.outgrowth, 0.0..=1.0, "how much lower branches outgrow upper ones (1: a cone)");
        v.number("branch_thickness", self.branch_thickness, 0.003..=0.08, "trunk base radius as a fraction of height");
        v.integer(
            "space_colonization_shape",
            self.space_colonization_shape,
            0..=4,
            "crown volume of the attractors: 0 ellipsoid, 1 cone, 2 cylinder, 3 ball, 4 cube",
        );
        v.number("crown_radius", self.crown_radius, 0.1..=12.0, "horizontal radius of the crown volume (m)");
        v.integer("attractor_count", self.attractor_count, 0..=4000, "space colonisation attractor points");
        v.integer("colonization_steps", self.colonization_steps, 0..=60, "space colonisation growth steps");
    }
}

/// Twig templates (grown like the tree, smaller and more branched) and their placement.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TwigParams {
    pub twig_density: f64,
    pub twig_scale: f64,
    pub twig_pts: i64,
    pub twig_branching_start: f64,
    pub twig_branching_density: f64,
    pub twig_rot_randomness: f64,
    pub twig_pull_factor: f64,
    pub twig_size_decay: f64,
}

impl Params for TwigParams {
    fn visit(&self, v: &mut dyn Visitor) {
        v.number("twig_density", self.twig_density, 0.0..=1.0, "chance that an outer branch node carries a twig");
        v.number("twig_scale", self.twig_scale, 0.03..=1.5, "twig length (m)");
        v.integer("twig_pts", self.twig_pts, 3..=16, "nodes along a twig's main stem");
        v.number("twig_branching_start", self.twig_branching_start, 0.0..=0.9, "fraction of a twig before it forks");
        v.number("twig_branching_density", self.twig_branching_density, 0.0..=1.0, "chance that a twig node forks");
        v.number("twig_rot_randomness", self.twig_rot_randomness, 0.0..=1.0, "random turn of each placed twig");
        v.number("twig_pull_factor", self.twig_pull_factor, -1.0..=1.0, "downward pull on twigs (negative lifts)");
        v.number("twig_size_decay", self.twig_size_decay, 0.2..=0.9, "sub-twig length as a fraction of its parent");
    }
}

/// Leaf shape, size, bend and colour.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LeafParams {
    pub leaf_shape: i64,
    pub leaf_size: f64,
    pub leaf_density: f64,
    pub leaf_fold: f64,
    pub leaf_curl: f64,
    pub autumn: f64,
    pub color_jitter: f64,
}

impl Params for LeafParams {
    fn visit(&self, v: &mut dyn Visitor) {
        v.integer(
            "leaf_shape",
            self.leaf_shape,
            0..=5,
            "0 ovate, 1 serrated, 2 maple, 3 ginkgo, 4 pine needles, 5 spray",
        );
        v.number("leaf_size", self.leaf_size, 0.01..=0.4, "leaf (or needle) length (m)");
        v.number("leaf_density", self.leaf_density, 0.1..=4.0, "leaves (needle clusters) per twig node");
        v.number("leaf_fold", self.leaf_fold, 0.0..=1.2, "fold of each half about the midrib (radians)");
        v.number("leaf_curl", self.leaf_curl, -1.5..=1.5, "bend along the leaf's length (radians)");
        v.number("autumn", self.autumn, 0.0..=1.0, "colour from summer green to autumn yellow-red");
        v.number("color_jitter", self.color_jitter, 0.0..=0.5, "per-leaf variation of hue and value");
    }
}

/// Bark material.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BarkParams {
    pub bark_albedo: f64,
    pub furrow_scale: f64,
}

impl Params for BarkParams {
    fn visit(&self, v: &mut dyn Visitor) {
        v.number("bark_albedo", self.bark_albedo, 0.03..=0.7, "linear albedo of the bark");
        v.number("furrow_scale", self.furrow_scale, 0.002..=0.5, "size of the bark furrows (m), for the material");
    }
}

/// A tree or bush with leaves.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TreeParams {
    pub skeleton: SkeletonParams,
    pub twigs: TwigParams,
    pub leaves: LeafParams,
    pub bark: BarkParams,
}

impl Params for TreeParams {
    fn visit(&self, v: &mut dyn Visitor) {
        v.section("skeleton", &self.skeleton);
        v.section("twigs", &self.twigs);
        v.section("leaves", &self.leaves);
        v.section("bark", &self.bark);
    }
}

/// A bare tree: branches and twigs, no leaves.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BareTreeParams {
    pub skeleton: SkeletonParams,
    pub twigs: TwigParams,
    pub bark: BarkParams,
}

impl Params for BareTreeParams {
    fn visit(&self, v: &mut dyn Visitor) {
        v.section("skeleton", &self.skeleton);
        v.section("twigs", &self.twigs);
        v.section("bark", &self.bark);
    }
}

/// A palm: a tall curved bare trunk and a crown of fronds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PalmParams {
    pub growth_height: f64,
    pub trunk_warp: f64,
    pub branch_thickness: f64,
    pub frond_count: i64,
    pub frond_length: f64,
    pub leaflet_count: i64,
    pub leaflet_width: f64,
    pub frond_droop: f64,
    pub leaf_fold: f64,
    pub color_jitter: f64,
    pub bark: BarkParams,
}

impl Params for PalmParams {
    fn visit(&self, v: &mut dyn Visitor) {
        v.number("growth_height", self.growth_height, 2.0..=30.0, "trunk height (m)");
        v.number("trunk_warp", self.trunk_warp, 0.0..=1.0, "sideways curve of the trunk");
        v.number("branch_thickness", self.branch_thickness, 0.005..=0.05, "trunk base radius as a fraction of height");
        v.integer("frond_count", self.frond_count, 4..=40, "fronds in the crown");
        v.number("frond_length", self.frond_length, 0.5..=6.0, "frond length (m)");
        v.integer("leaflet_count", self.leaflet_count, 6..=80, "leaflets on each side of a frond");
        v.number("leaflet_width", self.leaflet_width, 0.01..=0.1, "leaflet width (m)");
        v.number("frond_droop", self.frond_droop, 0.0..=2.0, "how far a frond arches down towards its tip (radians)");
        v.number("leaf_fold", self.leaf_fold, 0.0..=1.2, "fold of each leaflet about its midrib (radians)");
        v.number("color_jitter", self.color_jitter, 0.0..=0.5, "per-frond variation of hue and value");
        v.section("bark", &self.bark);
    }
}

/// A patch of fallen pieces (leaves, twigs or needles) on the ground.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LitterParams {
    pub patch_radius: f64,
    pub count: i64,
    pub piece_size: f64,
    pub curl: f64,
    pub dryness: f64,
}

impl Params for LitterParams {
    fn visit(&self, v: &mut dyn Visitor) {
        v.number("patch_radius", self.patch_radius, 0.1..=0.6, "radius of the patch (m)");
        v.integer("count", self.count, 1..=120, "pieces in the patch (leaves, twigs, or needle bunches)");
        v.number("piece_size", self.piece_size, 0.01..=0.5, "length of one piece (m)");
        v.number("curl", self.curl, 0.0..=1.5, "how much a dried piece curls (radians)");
        v.number("dryness", self.dryness, 0.0..=1.0, "colour from fresh-fallen to dark and weathered");
    }
}
