//! The tree, bush and litter species: default parameters and the fixed look of each.

use glam::Vec3;
use strata_core::Seed;

use crate::litter::{self, Piece};
use crate::params::*;
use crate::trees::{self, Look};
use crate::{Detail, Plant, PlantGenerator, Species, palm};

const NEAR_TREE_TWIGS: usize = 240_000;

const BROADLEAF: Look = Look {
    species: 0.0,
    bark_family: "bark",
    bark_tint: Vec3::new(1.0, 0.85, 0.7),
    twig_budget: NEAR_TREE_TWIGS,
    bark_budget: 60_000,
};
const CONIFER: Look = Look {
    species: 1.0,
    bark_family: "bark",
    bark_tint: Vec3::new(1.0, 0.75, 0.6),
    twig_budget: NEAR_TREE_TWIGS,
    bark_budget: 60_000,
};
const PALM: Look =
    Look { species: 2.0, bark_family: "bark", bark_tint: Vec3::new(1.0, 0.9, 0.75), twig_budget: 0, bark_budget: 0 };
const BIRCH: Look = Look {
    species: 3.0,
    bark_family: "birch_bark",
    bark_tint: Vec3::new(1.0, 0.98, 0.93),
    twig_budget: NEAR_TREE_TWIGS,
    bark_budget: 60_000,
};
const DEAD: Look = Look {
    species: 4.0,
    bark_family: "bark",
    bark_tint: Vec3::new(1.0, 0.95, 0.88),
    twig_budget: 120_000,
    bark_budget: 90_000,
};
const BUSH: Look = Look {
    species: 5.0,
    bark_family: "bark",
    bark_tint: Vec3::new(1.0, 0.85, 0.7),
    twig_budget: 55_000,
    bark_budget: 40_000,
};
const DRY_SHRUB: Look = Look {
    species: 6.0,
    bark_family: "bark",
    bark_tint: Vec3::new(1.0, 0.92, 0.82),
    twig_budget: 40_000,
    bark_budget: 30_000,
};
const LITTER: Look =
    Look { species: 7.0, bark_family: "bark", bark_tint: Vec3::new(1.0, 0.85, 0.7), twig_budget: 0, bark_budget: 0 };

/// The broadleaf's skeleton: the base the other trees and bushes change a few fields of.
fn broadleaf_skeleton() -> SkeletonParams {
    SkeletonParams {
        growth_height: 14.0,
        trunk_warp: 0.3,
        num_trunks: 1,
        branching_start: 0.3,
        branching_angle: 50.0,
        branching_density: 0.35,
        whorl_size: 1,
        branch_length: 0.45,
        branch_warp: 0.5,
        pull_dir_vertical: 0.04,
        pull_dir_horizontal: 0.05,
        outgrowth: 0.3,
        branch_thickness: 0.022,
        space_colonization_shape: 0,
        crown_radius: 5.0,
        attractor_count: 2500,
        colonization_steps: 11,
    }
}

fn broadleaf_twigs() -> TwigParams {
    TwigParams {
        twig_density: 0.8,
        twig_scale: 0.5,
        twig_pts: 8,
        twig_branching_start: 0.2,
        twig_branching_density: 0.4,
        twig_rot_randomness: 0.5,
        twig_pull_factor: 0.3,
        twig_size_decay: 0.55,
    }
}

fn broadleaf_leaves() -> LeafParams {
    LeafParams {
        leaf_shape: 0,
        leaf_size: 0.22,
        leaf_density: 1.2,
        leaf_fold: 0.35,
        leaf_curl: 0.5,
        autumn: 0.05,
        color_jitter: 0.15,
    }
}

fn bark(bark_albedo: f64, furrow_scale: f64) -> BarkParams {
    BarkParams { bark_albedo, furrow_scale }
}

fn leafy(p: &TreeParams, look: &Look, seed: Seed, detail: Detail) -> Plant {
    trees::build(&p.skeleton, &p.twigs, Some(&p.leaves), &p.bark, look, seed, detail)
}

fn broadleaf(p: &TreeParams, seed: Seed, detail: Detail) -> Plant {
    leafy(p, &BROADLEAF, seed, detail)
}
fn conifer(p: &TreeParams, seed: Seed, detail: Detail) -> Plant {
    leafy(p, &CONIFER, seed, detail)
}
fn birch(p: &TreeParams, seed: Seed, detail: Detail) -> Plant {
    leafy(p, &BIRCH, seed, detail)
}
fn bush(p: &TreeParams, seed: Seed, detail: Detail) -> Plant {
    leafy(p, &BUSH, seed, detail)
}
fn dry_shrub(p: &TreeParams, seed: Seed, detail: Detail) -> Plant {
    leafy(p, &DRY_SHRUB, seed, detail)
}
fn dead_tree(p: &BareTreeParams, seed: Seed, detail: Detail) -> Plant {
    trees::build(&p.skeleton, &p.twigs, None, &p.bark, &DEAD, seed, detail)
}
fn palm_tree(p: &PalmParams, seed: Seed, detail: Detail) -> Plant {
    palm::build(p, &PALM, seed, detail)
}
fn leaf_litter(p: &LitterParams, seed: Seed, detail: Detail) -> Plant {
    litter::build(p, Piece::Leaves, &LITTER, seed, detail)
}
fn twig_litter(p: &LitterParams, seed: Seed, detail: Detail) -> Plant {
    litter::build(p, Piece::Twigs, &LITTER, seed, detail)
}
fn needle_litter(p: &LitterParams, seed: Seed, detail: Detail) -> Plant {
    litter::build(p, Piece::Needles, &LITTER, seed, detail)
}

fn tree_species(
    name: &'static str,
    class: &'static str,
    description: &'static str,
    params: TreeParams,
    build: fn(&TreeParams, Seed, Detail) -> Plant,
) -> Box<dyn PlantGenerator> {
    Box::new(Species { name, class, description, params, build })
}

fn litter_species(
    name: &'static str,
    description: &'static str,
    params: LitterParams,
    build: fn(&LitterParams, Seed, Detail) -> Plant,
) -> Box<dyn PlantGenerator> {
    Box::new(Species { name, class: "litter", description, params, build })
}

fn litter_params(patch_radius: f64, count: i64, piece_size: f64, curl: f64, dryness: f64) -> LitterParams {
    LitterParams { patch_radius, count, piece_size, curl, dryness }
}

/// Every tree, bush and litter generator, in a fixed order.
pub fn generators() -> Vec<Box<dyn PlantGenerator>> {
    vec![
        tree_species(
            "broadleaf",
            "tree",
            "deciduous broadleaf tree (8-20 m): spreading branches, ovate leaves on twigs",
            TreeParams {
                skeleton: broadleaf_skeleton(),
                twigs: broadleaf_twigs(),
                leaves: broadleaf_leaves(),
                bark: bark(0.16, 0.03),
            },
            broadleaf,
        ),
        tree_species(
            "conifer",
            "tree",
            "conifer (10-25 m): straight trunk, whorled drooping branches, a cone of needles",
            TreeParams {
                skeleton: SkeletonParams {
                    growth_height: 18.0,
                    trunk_warp: 0.1,
                    branching_start: 0.15,
                    branching_angle: 80.0,
                    branching_density: 0.5,
                    whorl_size: 5,
                    branch_length: 0.35,
                    branch_warp: 0.25,
                    pull_dir_vertical: -0.06,
                    pull_dir_horizontal: 0.0,
                    outgrowth: 0.9,
                    branch_thickness: 0.018,
                    space_colonization_shape: 1,
                    crown_radius: 3.5,
                    attractor_count: 1500,
                    colonization_steps: 8,
                    ..broadleaf_skeleton()
                },
                twigs: TwigParams {
                    twig_density: 1.0,
                    twig_scale: 0.5,
                    twig_pts: 9,
                    twig_branching_start: 0.1,
                    twig_branching_density: 0.5,
                    twig_rot_randomness: 0.3,
                    twig_pull_factor: 0.4,
                    twig_size_decay: 0.5,
                },
                leaves: LeafParams {
                    leaf_shape: 5,
                    leaf_size: 0.2,
                    leaf_density: 3.0,
                    leaf_fold: 0.15,
                    leaf_curl: 0.2,
                    autumn: 0.0,
                    ..broadleaf_leaves()
                },
                bark: bark(0.11, 0.05),
            },
            conifer,
        ),
        Box::new(Species {
            name: "palm",
            class: "tree",
            description: "palm (8-15 m): tall curved bare trunk with a crown of arching fronds",
            params: PalmParams {
                growth_height: 11.0,
                trunk_warp: 0.35,
                branch_thickness: 0.018,
                frond_count: 18,
                frond_length: 3.2,
                leaflet_count: 40,
                leaflet_width: 0.035,
                frond_droop: 1.2,
                leaf_fold: 0.4,
                color_jitter: 0.1,
                bark: bark(0.2, 0.08),
            },
            build: palm_tree,
        }),
        tree_species(
            "birch",
            "tree",
            "birch (10-18 m): slender white trunk, fine drooping twigs, small serrated leaves",
            TreeParams {
                skeleton: SkeletonParams {
                    trunk_warp: 0.2,
                    branching_start: 0.35,
                    branching_angle: 40.0,
                    branch_length: 0.35,
                    pull_dir_vertical: 0.0,
                    pull_dir_horizontal: 0.0,
                    outgrowth: 0.4,
                    branch_thickness: 0.012,
                    crown_radius: 3.0,
                    attractor_count: 1800,
                    ..broadleaf_skeleton()
                },
                twigs: TwigParams {
                    twig_scale: 0.4,
                    twig_pts: 9,
                    twig_branching_start: 0.15,
                    twig_branching_density: 0.35,
                    twig_pull_factor: 0.7,
                    twig_size_decay: 0.5,
                    ..broadleaf_twigs()
                },
                leaves: LeafParams {
                    leaf_shape: 1,
                    leaf_size: 0.15,
                    leaf_density: 1.3,
                    leaf_fold: 0.3,
                    leaf_curl: 0.3,
                    autumn: 0.1,
                    ..broadleaf_leaves()
                },
                bark: bark(0.55, 0.02),
            },
            birch,
        ),
        Box::new(Species {
            name: "dead_tree",
            class: "tree",
            description: "dead tree (6-16 m): bare grey branches and twigs, no leaves",
            params: BareTreeParams {
                skeleton: SkeletonParams {
                    growth_height: 11.0,
                    trunk_warp: 0.4,
                    branching_density: 0.4,
                    branch_warp: 0.7,
                    pull_dir_vertical: 0.0,
                    branch_thickness: 0.025,
                    crown_radius: 4.0,
                    attractor_count: 1200,
                    colonization_steps: 10,
                    ..broadleaf_skeleton()
                },
                twigs: TwigParams {
                    twig_density: 0.35,
                    twig_scale: 0.4,
                    twig_pts: 7,
                    twig_rot_randomness: 0.6,
                    twig_pull_factor: 0.1,
                    twig_size_decay: 0.5,
                    ..broadleaf_twigs()
                },
                bark: bark(0.14, 0.04),
            },
            build: dead_tree,
        }),
        tree_species(
            "bush",
            "bush",
            "bush (1-2.5 m): several stems, a dense ball-, cone- or box-shaped crown",
            TreeParams {
                skeleton: SkeletonParams {
                    growth_height: 1.6,
                    trunk_warp: 0.4,
                    num_trunks: 5,
                    branching_start: 0.05,
                    branching_angle: 45.0,
                    branching_density: 0.2,
                    branch_length: 0.4,
                    branch_warp: 0.6,
                    pull_dir_vertical: 0.05,
                    pull_dir_horizontal: 0.1,
                    outgrowth: 0.2,
                    branch_thickness: 0.02,
                    space_colonization_shape: 3,
                    crown_radius: 0.9,
                    attractor_count: 1500,
                    colonization_steps: 5,
                    ..broadleaf_skeleton()
                },
                twigs: TwigParams {
                    twig_density: 0.6,
                    twig_scale: 0.18,
                    twig_pts: 6,
                    twig_branching_start: 0.1,
                    twig_branching_density: 0.5,
                    twig_rot_randomness: 0.6,
                    twig_pull_factor: 0.2,
                    twig_size_decay: 0.6,
                },
                leaves: LeafParams {
                    leaf_size: 0.1,
                    leaf_density: 1.5,
                    leaf_fold: 0.3,
                    leaf_curl: 0.4,
                    autumn: 0.02,
                    ..broadleaf_leaves()
                },
                bark: bark(0.15, 0.01),
            },
            bush,
        ),
        tree_species(
            "dry_shrub",
            "bush",
            "desert shrub (0.4-1.2 m): sparse brown-grey twigs with few small leaves",
            TreeParams {
                skeleton: SkeletonParams {
                    growth_height: 0.8,
                    trunk_warp: 0.6,
                    num_trunks: 6,
                    branching_start: 0.05,
                    branching_angle: 40.0,
                    branching_density: 0.25,
                    branch_length: 0.5,
                    branch_warp: 0.9,
                    pull_dir_vertical: 0.02,
                    pull_dir_horizontal: 0.15,
                    outgrowth: 0.2,
                    branch_thickness: 0.025,
                    crown_radius: 0.55,
                    attractor_count: 400,
                    colonization_steps: 4,
                    ..broadleaf_skeleton()
                },
                twigs: TwigParams {
                    twig_density: 0.3,
                    twig_scale: 0.12,
                    twig_pts: 5,
                    twig_branching_start: 0.1,
                    twig_branching_density: 0.4,
                    twig_rot_randomness: 0.7,
                    twig_pull_factor: 0.0,
                    twig_size_decay: 0.5,
                },
                leaves: LeafParams {
                    leaf_size: 0.015,
                    leaf_density: 0.4,
                    leaf_fold: 0.2,
                    leaf_curl: 0.2,
                    autumn: 0.35,
                    ..broadleaf_leaves()
                },
                bark: bark(0.2, 0.005),
            },
            dry_shrub,
        ),
        litter_species(
            "leaf_litter",
            "fallen, curled, dried leaves in a patch on the ground",
            litter_params(0.35, 40, 0.08, 0.6, 0.4),
            leaf_litter,
        ),
        litter_species(
            "twig_litter",
            "a few fallen twigs on the ground",
            litter_params(0.35, 6, 0.3, 0.3, 0.5),
            twig_litter,
        ),
        litter_species(
            "needle_litter",
            "scattered fallen pine needles on the ground",
            litter_params(0.3, 80, 0.06, 0.3, 0.3),
            needle_litter,
        ),
    ]
}
