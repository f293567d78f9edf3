//! Writing ground truth: Strata's own files under `out` (OpenEXR with standard channel names,
//! readable by oiiotool; `objects.json`) and Infinigen's tree under
//! `root/frames` (`infinigen.rs`). Files are independent, so each frame's are written in
//! parallel, in pure Rust.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::Serialize;
use strata_imagefiles::{ExrCompression, FileError, Plane, write_exr, write_file};

use crate::camera::Camera;
use crate::frame::{Flow, Frame};
use crate::infinigen;
use crate::jobs::{Job, run_all};
use crate::raster::NONE;
use crate::scene::{Scene, class_id};

pub struct Writer {
    out: PathBuf,
    /// The folder that holds Infinigen's `frames/`.
    root: PathBuf,
    exr: ExrCompression,
    objects: BTreeMap<u32, ObjectEntry>,
}

#[derive(Serialize)]
struct ObjectEntry {
    id: u32,
    prim_path: String,
    /// The PointInstancer `ids` entry, for instances.
    instance: Option<i64>,
    class: String,
    class_id: u32,
    generator: String,
    /// World-space axis-aligned box at the first frame: [min, max].
    bbox_3d: [[f64; 3]; 2],
    /// Pixel boxes [x_min, y_min, x_max, y_max) where the object is visible, by
    /// "camera_<i>/<frame>".
    bbox_2d: BTreeMap<String, [usize; 4]>,
}

impl Writer {
    pub fn new(out: &Path, root: &Path, exr: ExrCompression) -> Writer {
        Writer { out: out.to_owned(), root: root.to_owned(), exr, objects: BTreeMap::new() }
    }

    /// Every file of one frame, all cameras of the rig at once.
    pub fn frame(&mut self, scene: &Scene, views: &[(&Camera, &Frame, &Flow)], frame: i64) -> Result<(), FileError> {
        let objects = infinigen::Objects::new(scene);
        let lines: Vec<Vec<u8>> =
            views.iter().map(|(_, gt, _)| gt.occlusion_boundary.iter().map(|&b| b * 255).collect()).collect();
        let mut jobs = Vec::new();
        for (c, &(camera, gt, flow)) in views.iter().enumerate() {
            jobs.extend(self.strata_jobs(c, frame, gt, flow));
            jobs.extend(infinigen::jobs(&self.root, scene, &objects, camera, c, frame, gt, flow, &lines[c]));
        }
        run_all(jobs)?;
        for (c, (_, gt, _)) in views.iter().enumerate() {
            self.record_objects(scene, gt, &format!("camera_{c}/{frame:04}"));
        }
        Ok(())
    }

    fn strata_jobs<'a>(&self, index: usize, frame: i64, gt: &'a Frame, flow: &'a Flow) -> Vec<Job<'a>> {
        let (w, h, exr) = (gt.width, gt.height, self.exr);
        let dir = self.out.join(format!("camera_{index}"));
        let name = move |q: &str| dir.join(format!("{q}_{frame:04}.exr"));
        let (depth, normal, segmentation, boundary, flow_exr) =
            (name("depth"), name("normal"), name("segmentation"), name("boundary"), name("flow"));
        vec![
            Box::new(move || {
                let valid = gt.depth.iter().map(|d| f32::from(u8::from(d.is_finite()))).collect();
                let channels = vec![
                    ("Z", Plane::F32(gt.depth.clone())),
                    ("distance", Plane::F32(gt.range.clone())),
                    ("A", Plane::F32(valid)),
                ];
                write_exr(&depth, w, h, channels, exr)
            }),
            Box::new(move || {
                const NAMES: [[&str; 3]; 3] = [
                    ["geometric.X", "geometric.Y", "geometric.Z"],
                    ["fitted.X", "fitted.Y", "fitted.Z"],
                    ["fittedOcclusionAware.X", "fittedOcclusionAware.Y", "fittedOcclusionAware.Z"],
                ];
                let normals = [&gt.normal_geometric, &gt.normal_fitted, &gt.normal_fitted_occlusion_aware];
                let channels = NAMES
                    .iter()
                    .zip(normals)
                    .flat_map(|(names, n)| {
                        (0..3).map(move |k| (names[k], Plane::F32(n.iter().map(|v| v[k]).collect())))
                    })
                    .collect();
                write_exr(&normal, w, h, channels, exr)
            }),
            Box::new(move || {
                let channels = vec![
                    ("instance", Plane::U32(gt.instance_id.clone())),
                    ("semantic", Plane::U32(gt.semantic_id.clone())),
                ];
                write_exr(&segmentation, w, h, channels, exr)
            }),
            Box::new(move || {
                let values = gt.occlusion_boundary.iter().map(|&b| f32::from(b)).collect();
                write_exr(&boundary, w, h, vec![("Y", Plane::F32(values))], exr)
            }),
            Box::new(move || {
                let axis = |v: &[[f32; 3]], k: usize| Plane::F32(v.iter().map(|p| p[k]).collect());
                let channels = vec![
                    ("flow.X", axis(&flow.pixels, 0)),
                    ("flow.Y", axis(&flow.pixels, 1)),
                    ("flow.dZ", axis(&flow.pixels, 2)),
                    ("scene.X", axis(&flow.scene, 0)),
                    ("scene.Y", axis(&flow.scene, 1)),
                    ("scene.Z", axis(&flow.scene, 2)),
                ];
                write_exr(&flow_exr, w, h, channels, exr)
            }),
        ]
    }

    /// `media_<frame>.exr`: the optical depth in front of each pixel's surface, and the
    /// precipitation mask (1 where a particle covers the pixel).
    pub fn media(
        &self,
        index: usize,
        frame: i64,
        w: usize,
        h: usize,
        optical_depth: &[f32],
        mask: &[u8],
    ) -> Result<(), FileError> {
        let exr = self.exr;
        let path = self.out.join(format!("camera_{index}/media_{frame:04}.exr"));
        let mask = mask.iter().map(|&m| f32::from(m)).collect();
        let channels = vec![("opticalDepth", Plane::F32(optical_depth.to_vec())), ("precipitation", Plane::F32(mask))];
        write_exr(&path, w, h, channels, exr)
    }

    fn record_objects(&mut self, scene: &Scene, gt: &Frame, key: &str) {
        let shapes = scene.shapes();
        // By object index; an empty box (x_max 0) for objects out of sight.
        let mut boxes = vec![[usize::MAX, usize::MAX, 0, 0]; scene.objects.len()];
        for (i, &o) in gt.object.iter().enumerate() {
            if o == NONE {
                continue;
            }
            let (x, y) = (i % gt.width, i / gt.width);
            let b = &mut boxes[o as usize];
            *b = [b[0].min(x), b[1].min(y), b[2].max(x + 1), b[3].max(y + 1)];
        }
        // Bounds of objects not seen before, in parallel: each transforms a whole prototype.
        let new: Vec<(u32, ObjectEntry)> = scene
            .objects
            .par_iter()
            .enumerate()
            .filter(|(_, object)| !self.objects.contains_key(&object.id))
            .map(|(index, object)| {
                let (lo, hi) = scene.world_bounds(shapes[index]).unwrap_or_default();
                let entry = ObjectEntry {
                    id: object.id,
                    prim_path: object.path.clone(),
                    instance: object.instance,
                    class: object.class.clone(),
                    class_id: class_id(&object.class),
                    generator: object.generator.clone(),
                    bbox_3d: [lo.to_array(), hi.to_array()],
                    bbox_2d: BTreeMap::new(),
                };
                (object.id, entry)
            })
            .collect();
        self.objects.extend(new);
        for (object, b) in scene.objects.iter().zip(boxes).filter(|(_, b)| b[2] > 0) {
            let entry = self.objects.get_mut(&object.id).expect("recorded above");
            entry.bbox_2d.insert(key.to_owned(), b);
        }
    }

    /// `objects.json`: every object by id, with its classes and boxes, one object per line
    /// (a scene of 100k instances is then about 15 MB, read as fast as any JSON, and its
    /// lines are serialised in parallel).
    pub fn finish(&self, stage: &str) -> Result<(), FileError> {
        let classes: BTreeMap<&str, u32> =
            self.objects.values().filter(|o| !o.class.is_empty()).map(|o| (o.class.as_str(), o.class_id)).collect();
        let entries: Vec<&ObjectEntry> = self.objects.values().collect();
        let lines: Vec<String> = entries.par_iter().map(|o| serde_json::to_string(o).expect("serialises")).collect();
        let objects = if lines.is_empty() { "[]".to_owned() } else { format!("[\n    {}\n  ]", lines.join(",\n    ")) };
        let text = format!(
            "{{\n  \"stage\": {},\n  \"background_id\": 0,\n  \"classes\": {},\n  \"objects\": {objects}\n}}\n",
            serde_json::to_string(stage).expect("serialises"),
            serde_json::to_string(&classes).expect("serialises"),
        );
        write_file(&self.out.join("objects.json"), text.as_bytes())
    }
}
