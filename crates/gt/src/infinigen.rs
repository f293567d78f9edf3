//! Infinigen's annotation layout, `<root>/frames/<Type>/camera_<i>/<Type>_0_0_<frame>_<i>.<ext>`,
//! with the names, shapes, dtypes and axes of its `docs/GroundTruthAnnotations.md`, so that
//! its dataset loader and `tools/ground_truth` scripts read a Strata scene folder unchanged.
//!
//! An Infinigen object is a Blender object; here it is a prim: a mesh, or a PointInstancer
//! with all its instances. `object_index` counts the scene's prim paths in sorted order from 1
//! (0 is sky). An instance is the 3-tuple (low 31 bits of the PointInstancer `ids` entry,
//! prototype index, the id's bits above 31), unique within its object; (0, 0, 0) for a mesh.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use glam::{DMat4, Vec3};
use rayon::prelude::*;
use serde::Serialize;
use strata_imagefiles::{Array, FileError, write_file, write_npy, write_npz, write_png};

use crate::camera::Camera;
use crate::colour::{colour_depth, colour_ids};
use crate::frame::{Flow, Frame};
use crate::jobs::Job;
use crate::raster::NONE;
use crate::scene::{Scene, Shape};

/// The prims of one scene as Infinigen objects.
pub struct Objects<'a> {
    /// By object index - 1: the prim path, and the scene objects (instances) it holds.
    prims: Vec<(&'a str, Vec<u32>)>,
    /// By scene object: its `object_index`.
    index: Vec<i32>,
    /// By scene object: its instance 3-tuple.
    instance: Vec<[i32; 3]>,
    shapes: Vec<Shape>,
}

impl<'a> Objects<'a> {
    pub fn new(scene: &'a Scene) -> Objects<'a> {
        let mut by_path: BTreeMap<&str, Vec<u32>> = BTreeMap::new();
        for (i, o) in scene.objects.iter().enumerate() {
            by_path.entry(o.path.as_str()).or_default().push(i as u32);
        }
        let prims: Vec<(&str, Vec<u32>)> = by_path.into_iter().collect();
        let mut index = vec![0; scene.objects.len()];
        for (k, (_, members)) in prims.iter().enumerate() {
            for &m in members {
                index[m as usize] = k as i32 + 1;
            }
        }
        let shapes = scene.shapes();
        let instance = scene
            .objects
            .iter()
            .zip(&shapes)
            .map(|(o, shape)| {
                let proto = match *shape {
                    Shape::Instance { instancer, index } => {
                        scene.instancers[instancer as usize].instances[index as usize].proto as i32
                    }
                    _ => 0,
                };
                let id = o.instance.unwrap_or(0) as u64;
                [(id & 0x7fff_ffff) as i32, proto, (id >> 31) as i32]
            })
            .collect();
        Objects { prims, index, instance, shapes }
    }
}

/// One entry of `Objects_<...>.json`, with the fields Infinigen's docs list.
#[derive(Serialize)]
struct Entry<'a> {
    object_index: i32,
    name: &'a str,
    num_verts: usize,
    num_faces: usize,
    children: [u32; 0],
    materials: [String; 0],
    unapplied_modifiers: [String; 0],
    tags: Vec<&'a str>,
    min: Option<[f32; 3]>,
    max: Option<[f32; 3]>,
    model_matrices: Vec<[[f64; 4]; 4]>,
    instance_ids: Vec<[i32; 3]>,
}

pub fn path(root: &Path, kind: &str, camera: usize, frame: i64, ext: &str) -> PathBuf {
    root.join(format!("frames/{kind}/camera_{camera}/{kind}_0_0_{frame:04}_{camera}.{ext}"))
}

/// Every file of one camera and frame, as jobs to run in parallel.
#[allow(clippy::too_many_arguments)]
pub fn jobs<'a>(
    root: &'a Path,
    scene: &'a Scene,
    objects: &'a Objects<'a>,
    camera: &'a Camera,
    c: usize,
    frame: i64,
    gt: &'a Frame,
    flow: &'a Flow,
    lines: &'a [u8],
) -> Vec<Job<'a>> {
    let (w, h) = (gt.width, gt.height);
    let at = move |kind: &str, ext: &str| path(root, kind, c, frame, ext);
    // Sky is object NONE, index 0 and instance (0, 0, 0).
    let object_index = move |o: u32| if o == NONE { 0 } else { objects.index[o as usize] };
    let instance = move |o: u32| if o == NONE { [0; 3] } else { objects.instance[o as usize] };
    vec![
        Box::new(move || write_npy(&at("Depth", "npy"), &Array::F32(&gt.depth, vec![h, w]))),
        Box::new(move || write_png(&at("Depth", "png"), w, h, 3, &colour_depth(&gt.depth))),
        Box::new(move || {
            let n = surface_normals(gt);
            write_npy(&at("SurfaceNormal", "npy"), &Array::F32(&n, vec![h, w, 3]))?;
            // What Infinigen's depth_to_normals writes for its own: round((n + 1) * 255 / 2).
            let png: Vec<u8> = n.iter().map(|&v| ((v + 1.0) * 127.5).round().clamp(0.0, 255.0) as u8).collect();
            write_png(&at("SurfaceNormal", "png"), w, h, 3, &png)
        }),
        Box::new(move || {
            write_compressed(&at("ObjectSegmentation", "npz"), &gt.object, |o| [object_index(o)], &[h, w])?;
            let ids: Vec<u32> = gt.object.par_iter().map(|&o| object_index(o) as u32).collect();
            write_png(&at("ObjectSegmentation", "png"), w, h, 3, &colour_ids(&ids))
        }),
        Box::new(move || {
            write_compressed(&at("InstanceSegmentation", "npz"), &gt.object, instance, &[h, w, 3])?;
            write_png(&at("InstanceSegmentation", "png"), w, h, 3, &colour_ids(&gt.instance_id))
        }),
        Box::new(move || write_png(&at("OcclusionBoundaries", "png"), w, h, 1, lines)),
        Box::new(move || {
            let flow3d: Vec<f32> = flow.pixels.iter().flatten().copied().collect();
            write_npy(&at("Flow3D", "npy"), &Array::F32(&flow3d, vec![h, w, 3]))
        }),
        Box::new(move || {
            let k: Vec<f64> = camera.k().iter().flatten().copied().collect();
            let t: Vec<f64> = camera.opencv_to_world().iter().flatten().copied().collect();
            let hw = [h as f64, w as f64];
            let arrays = [
                ("K", Array::F64(&k, vec![3, 3])),
                ("T", Array::F64(&t, vec![4, 4])),
                ("HW", Array::F64(&hw, vec![2])),
            ];
            write_npz(&at("camview", "npz"), &arrays)
        }),
        Box::new(move || {
            let json = objects_json(scene, objects, gt);
            write_file(&at("Objects", "json"), json.as_bytes())
        }),
    ]
}

/// Infinigen's camera axes: +X right, +Y up, +Z backward (USD's camera axes; Strata's
/// OpenCV-axis normals with y and z flipped). Sky is 0, as depth_to_normals leaves it.
fn surface_normals(gt: &Frame) -> Vec<f32> {
    gt.normal_geometric.iter().flat_map(|n| if n[0].is_finite() { [n[0], -n[1], -n[2]] } else { [0.0; 3] }).collect()
}

/// `compress_masks.compress` of the mask holding `value(object)` at each pixel: the sorted
/// unique rows (`vals`, int32), each pixel's row (`indices`, the smallest unsigned type that
/// holds them) and the mask's `shape` (int64). Rows are found once per object seen, not per
/// pixel.
fn write_compressed<const W: usize>(
    path: &Path,
    pixels: &[u32],
    value: impl Fn(u32) -> [i32; W],
    shape: &[usize],
) -> Result<(), FileError> {
    // Sky (NONE) in slot 0, scene object o in slot o + 1.
    let slot = |o: u32| if o == NONE { 0 } else { o as usize + 1 };
    let slots = pixels.iter().map(|&o| slot(o)).max().map_or(0, |m| m + 1);
    let mut seen = vec![false; slots];
    pixels.iter().for_each(|&o| seen[slot(o)] = true);
    let object_of = |k: usize| if k == 0 { NONE } else { k as u32 - 1 };
    let mut vals: Vec<[i32; W]> = (0..slots).filter(|&k| seen[k]).map(|k| value(object_of(k))).collect();
    vals.sort_unstable();
    vals.dedup();
    let row_of: Vec<usize> = (0..slots)
        .map(|k| if seen[k] { vals.binary_search(&value(object_of(k))).expect("every row is a value") } else { 0 })
        .collect();
    let rows: Vec<usize> = pixels.par_iter().map(|&o| row_of[slot(o)]).collect();
    let flat: Vec<i32> = vals.concat();
    let vals_shape = if W == 1 { vec![vals.len()] } else { vec![vals.len(), W] };
    let shape: Vec<i64> = shape.iter().map(|&d| d as i64).collect();
    let (u8s, u16s, u32s): (Vec<u8>, Vec<u16>, Vec<u32>);
    let indices = if vals.len() <= 1 << 8 {
        u8s = rows.iter().map(|&r| r as u8).collect();
        Array::U8(&u8s, vec![rows.len()])
    } else if vals.len() <= 1 << 16 {
        u16s = rows.iter().map(|&r| r as u16).collect();
        Array::U16(&u16s, vec![rows.len()])
    } else {
        u32s = rows.iter().map(|&r| r as u32).collect();
        Array::U32(&u32s, vec![rows.len()])
    };
    let arrays = [
        ("vals", Array::I32(&flat, vals_shape)),
        ("indices", indices),
        ("shape", Array::I64(&shape, vec![shape.len()])),
    ];
    write_npz(path, &arrays)
}

/// The objects seen in this frame, with only their visible instances (a scene of 100k
/// instances would otherwise write ~10 MB of JSON per frame and camera).
fn objects_json(scene: &Scene, objects: &Objects<'_>, gt: &Frame) -> String {
    let mut seen = vec![false; scene.objects.len()];
    for &o in &gt.object {
        if o != NONE {
            seen[o as usize] = true;
        }
    }
    let mut entries = Vec::new();
    for (k, (name, members)) in objects.prims.iter().enumerate() {
        let visible: Vec<u32> = members.iter().copied().filter(|&m| seen[m as usize]).collect();
        let Some(&first) = visible.first() else { continue };
        let (num_verts, num_faces, bounds) = geometry(scene, objects.shapes[first as usize]);
        let model_matrices = visible.iter().map(|&m| rows(model_matrix(scene, objects.shapes[m as usize]))).collect();
        let class = scene.objects[first as usize].class.as_str();
        entries.push(Entry {
            object_index: k as i32 + 1,
            name,
            num_verts,
            num_faces,
            children: [],
            materials: [],
            unapplied_modifiers: [],
            tags: if class.is_empty() { vec![] } else { vec![class] },
            min: bounds.map(|b| b.0.to_array()),
            max: bounds.map(|b| b.1.to_array()),
            model_matrices,
            instance_ids: visible.iter().map(|&m| objects.instance[m as usize]).collect(),
        });
    }
    serde_json::to_string(&entries).expect("serialises") + "\n"
}

/// Vertices, faces and the object-space box of a prim: a mesh (stored in world space, so its
/// object space is the world), or every prototype of an instancer together.
fn geometry(scene: &Scene, shape: Shape) -> (usize, usize, Option<(Vec3, Vec3)>) {
    match shape {
        Shape::Mesh(m) => {
            let mesh = &scene.meshes[m as usize];
            let bounds = mesh.positions.iter().fold(None, |acc: Option<(Vec3, Vec3)>, &p| {
                Some(acc.map_or((p, p), |(lo, hi)| (lo.min(p), hi.max(p))))
            });
            (mesh.positions.len(), mesh.triangles.len(), bounds)
        }
        Shape::Instance { instancer, .. } => {
            let protos = &scene.instancers[instancer as usize].prototypes;
            let verts = protos.iter().map(|p| p.positions.len()).sum();
            let faces = protos.iter().map(|p| p.triangles.len()).sum();
            let bounds = protos
                .iter()
                .filter(|p| !p.positions.is_empty())
                .map(|p| p.bounds)
                .reduce(|(a, b), (c, d)| (a.min(c), b.max(d)));
            (verts, faces, bounds)
        }
        Shape::Sphere(s) => {
            let r = scene.spheres[s as usize].radius as f32;
            (0, 0, Some((Vec3::splat(-r), Vec3::splat(r))))
        }
    }
}

fn model_matrix(scene: &Scene, shape: Shape) -> DMat4 {
    match shape {
        Shape::Mesh(_) => DMat4::IDENTITY,
        Shape::Instance { instancer, index } => {
            scene.instancers[instancer as usize].instances[index as usize].transform.as_dmat4()
        }
        Shape::Sphere(s) => scene.spheres[s as usize].to_world,
    }
}

/// Row-major, as numpy reads nested lists.
fn rows(m: DMat4) -> [[f64; 4]; 4] {
    let c = m.to_cols_array_2d();
    std::array::from_fn(|r| std::array::from_fn(|col| c[col][r]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn instance_tuples_keep_every_bit_of_the_id() {
        let mut scene = Scene::default();
        for (path, instance) in [("/b", Some((1i64 << 40) + 5)), ("/a", None), ("/b", Some(5))] {
            scene.objects.push(crate::scene::Object {
                path: path.into(),
                instance,
                class: String::new(),
                generator: String::new(),
                id: 0,
            });
        }
        let objects = Objects::new(&scene);
        assert_eq!(objects.index, [2, 1, 2]);
        assert_eq!(objects.instance[0], [5, 0, 1 << 9]);
        assert_eq!(objects.instance[2], [5, 0, 0]);
        assert_ne!(objects.instance[0], objects.instance[2]);
    }
}
