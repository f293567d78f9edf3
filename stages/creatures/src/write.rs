//! One creature as USD: its asset (`assets/creatures/<name>.usdc`: a SkelRoot holding the
//! Skeleton, the refined skinned surface with a library material per part, feathers, fur and
//! the control cage at proxy purpose) and its place in `layers/creatures.usdc` (a reference
//! to the asset, the spot's transform, the SkelAnimation bound to the skeleton).

use std::path::Path;

use glam::{DMat4, Vec3};
use strata_core::Seed;
use strata_creatures::{Animation, Creature};
use strata_pipeline::looks::{BakeStats, LookOptions, write_look};
use strata_pipeline::provenance;
use strata_usd::{JointSample, LayerWriter, PartSubset, SkinnedCurvesSpec, SkinnedMeshSpec, Value, Xform};

use crate::boids::PathPoint;
use crate::fur::Fur;
use crate::habitat::Spot;
use crate::looks::part_material;
use crate::params::CreatureGroup;
use crate::surface::Surface;

const ROOT: &str = "/Creature";
const SKELETON: &str = "/Creature/Skeleton";
/// The body's bind-pose points, where its coat pattern is evaluated: the pattern stays on the
/// skin however the skeleton moves it.
const REST_PRIMVAR: &str = "strata_rest";

/// Where a creature comes from: its own seed, the seed its group's looks share (a herd wears
/// one coat, so its textures bake once), and its preset group.
pub struct Origin<'a> {
    pub seed: Seed,
    pub look_seed: Seed,
    pub group: &'a CreatureGroup,
    pub group_name: &'a str,
}

/// Writes the creature's asset into `w` (a layer at `layer_file`, relative to `scene_dir`).
pub fn asset(
    w: &LayerWriter,
    (scene_dir, layer_file): (&Path, &str),
    creature: &Creature,
    surface: &Surface,
    fur: Option<&Fur>,
    origin: &Origin,
    stats: &mut BakeStats,
) -> Result<(), String> {
    let usd = |e: strata_usd::UsdError| e.to_string();
    let template = creature.template.name();
    w.skel_root(ROOT).map_err(usd)?;
    w.set_default_prim("Creature").map_err(usd)?;
    w.semantic_label(ROOT, template).map_err(usd)?;
    let section = format!("creatures.groups.{}", origin.group_name);
    provenance(w, ROOT, template, 1, origin.seed, origin.group, &section).map_err(usd)?;
    let joints: Vec<String> = creature.skeleton.joints.iter().map(|j| j.name.clone()).collect();
    let bind: Vec<DMat4> = creature.skeleton.joints.iter().map(|j| j.bind_world).collect();
    let rest: Vec<DMat4> = creature.skeleton.joints.iter().map(|j| j.rest_local).collect();
    w.skeleton(SKELETON, &joints, &bind, &rest).map_err(usd)?;

    // One material per look (fur, eye, claw, ...): its parts' faces are one subset.
    w.define(&format!("{ROOT}/Looks"), "Scope", None).map_err(usd)?;
    let mut looks: Vec<&str> = creature.parts.iter().map(|p| p.look).collect();
    looks.sort_unstable();
    looks.dedup();
    let mut subsets = Vec::new();
    let mut fur_color = Vec3::splat(0.3);
    for (k, look) in looks.iter().enumerate() {
        let faces: Vec<i32> = (0..surface.face_parts.len())
            .filter(|&f| creature.parts[surface.face_parts[f] as usize].look == *look)
            .map(|f| f as i32)
            .collect();
        if faces.is_empty() {
            continue;
        }
        let path = format!("{ROOT}/Looks/{look}");
        let material = part_material(creature, look, origin.look_seed.child(look))?;
        if *look == "fur" {
            fur_color = material.mean_color();
        }
        let options = LookOptions { rest_primvar: Some(REST_PRIMVAR.to_owned()), ..LookOptions::default() };
        write_look(scene_dir, w, Path::new(layer_file), &path, &material, &options, stats)?;
        subsets.push(PartSubset { name: format!("{look}_{k}"), faces, material: Some(path) });
    }
    let part_subsets = part_subsets(creature, surface, &subsets)?;
    let body = SkinnedMeshSpec {
        positions: surface.positions.clone(),
        face_vertex_counts: surface.face_vertex_counts.clone(),
        face_vertex_indices: surface.face_vertex_indices.clone(),
        normals: surface.normals.clone(),
        uvs: surface.uvs.clone(),
        influences: surface.influences.clone(),
        geom_bind_transform: DMat4::IDENTITY,
        skeleton: SKELETON.to_owned(),
        subsets,
        vertex_primvars: vec![(REST_PRIMVAR.to_owned(), surface.positions.clone())],
        part_subsets,
    };
    w.skinned_mesh(&format!("{ROOT}/Body"), &body, Some(joints.len())).map_err(usd)?;

    if let Some(fur) = fur.filter(|f| !f.curve_vertex_counts.is_empty()) {
        let hair = SkinnedCurvesSpec {
            points: fur.points.clone(),
            curve_vertex_counts: fur.curve_vertex_counts.clone(),
            widths: fur.widths.clone(),
            influences: fur.influences.clone(),
            skeleton: SKELETON.to_owned(),
            colors: fur.shades.iter().map(|&shade| (fur_color * shade).min(Vec3::ONE)).collect(),
        };
        let path = format!("{ROOT}/Fur");
        w.skinned_curves(&path, &hair, Some(joints.len())).map_err(usd)?;
        w.semantic_label(&path, "fur").map_err(usd)?;
    }

    // The control cage rides along for DCC tools, skinned like the surface, never rendered.
    let cage = &creature.cage;
    let proxy = SkinnedMeshSpec {
        positions: cage.positions.clone(),
        face_vertex_counts: cage.face_vertex_counts.clone(),
        face_vertex_indices: cage.face_vertex_indices.clone(),
        influences: creature.skin.clone(),
        geom_bind_transform: DMat4::IDENTITY,
        skeleton: SKELETON.to_owned(),
        ..SkinnedMeshSpec::default()
    };
    let cage_path = format!("{ROOT}/Cage");
    w.skinned_mesh(&cage_path, &proxy, Some(joints.len())).map_err(usd)?;
    w.set_attrs(&cage_path, &[("purpose".to_owned(), Value::Token("proxy".into()))]).map_err(usd)?;
    Ok(())
}

/// A GeomSubset per part, named by the part (`teeth`, `eyelid_upper_left`, `claw_2_front_left`),
/// so that a prim path says which part a face belongs to. A part's name never equals a look
/// subset's (`<look>_<k>`): both are GeomSubsets of the same mesh.
fn part_subsets(
    creature: &Creature,
    surface: &Surface,
    looks: &[PartSubset],
) -> Result<Vec<(String, Vec<i32>)>, String> {
    let mut faces: Vec<Vec<i32>> = vec![Vec::new(); creature.parts.len()];
    for (f, &part) in surface.face_parts.iter().enumerate() {
        faces[part as usize].push(f as i32);
    }
    let mut out = Vec::new();
    for (label, faces) in creature.parts.iter().zip(faces).filter(|(_, f)| !f.is_empty()) {
        if looks.iter().any(|l| l.name == label.name) {
            return Err(format!("part {} has the name of a material subset", label.name));
        }
        out.push((label.name.clone(), faces));
    }
    Ok(out)
}

/// The creature's prim in the stage's layer: the asset referenced, moved to its spot, and its
/// animation bound to its skeleton.
pub fn placement(
    w: &LayerWriter,
    path: &str,
    asset_file: &str,
    (spot, route): (&Spot, Option<&[PathPoint]>),
    creature: &Creature,
    animation: &Animation,
) -> Result<(), String> {
    let usd = |e: strata_usd::UsdError| e.to_string();
    w.define(path, "SkelRoot", None).map_err(usd)?;
    // Relative to layers/creatures.usdc.
    w.reference(path, &format!("../{asset_file}"), false).map_err(usd)?;
    match route {
        // A school's or flock's member moves by its prim: nose-up pitch is a turn about -Y.
        Some(route) => {
            let samples: Vec<(f64, Xform)> = route
                .iter()
                .map(|p| {
                    let rotate = Vec3::new(0.0, -p.pitch.to_degrees(), p.yaw.to_degrees());
                    (p.frame as f64, Xform { translate: p.position.as_dvec3(), rotate_xyz_deg: rotate, scale: None })
                })
                .collect();
            w.xform_samples(path, &samples).map_err(usd)?;
        }
        None => {
            let xform = Xform {
                translate: spot.position.as_dvec3(),
                rotate_xyz_deg: Vec3::new(0.0, 0.0, spot.heading.to_degrees()),
                scale: None,
            };
            w.xform(path, &xform).map_err(usd)?;
        }
    }
    let anim = format!("{path}/Animation");
    let joints: Vec<String> = creature.skeleton.joints.iter().map(|j| j.name.clone()).collect();
    let samples: Vec<JointSample> = animation
        .samples
        .iter()
        .map(|p| JointSample {
            time: p.time,
            translations: &p.translations,
            rotations: &p.rotations,
            scales: &p.scales,
        })
        .collect();
    w.skel_animation(&anim, &joints, &samples).map_err(usd)?;
    let skeleton = format!("{path}/Skeleton");
    w.over(&skeleton).map_err(usd)?;
    w.animation_source(&skeleton, &anim).map_err(usd)?;
    Ok(())
}
