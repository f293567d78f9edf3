//! OpenVDB files for the weather's volumes, written and read by `render/strata_vdb.py` with
//! the openvdb module Blender bundles (no OpenVDB in this process, as no Blender either).
//!
//! A grid goes over as raw little-endian f32 (x fastest) plus a JSON spec in a temporary
//! folder; the Python side writes the sparse float fog-volume grid (values <= 0 inactive,
//! pruned) under a temporary name, renames it and reports. The same grids give the same
//! bytes (the Python side replaces OpenVDB's random header UUID by one derived from the file).

use std::path::Path;
use std::process::Command;

use serde::Deserialize;
use serde_json::json;

use crate::process::error_line;
use crate::{RenderError, blender_program};

/// One dense float grid to write as a fog volume.
#[derive(Clone, Copy, Debug)]
pub struct VdbGrid<'a> {
    /// The grid's name in the file ("density" for the weather's clouds).
    pub name: &'a str,
    /// World position of the centre of voxel (0, 0, 0), m.
    pub origin: [f64; 3],
    /// Voxel edge, m.
    pub voxel_size: f64,
    /// Voxels along x, y and z.
    pub dims: [usize; 3],
    /// Values at voxel centres, x fastest: `i + nx * (j + ny * k)`.
    pub values: &'a [f32],
}

/// What `write_vdb` wrote.
#[derive(Clone, Debug, PartialEq, Eq, Deserialize)]
pub struct VdbReport {
    /// Active voxels over all grids (the positive values).
    pub active_voxels: u64,
    /// Size of the file.
    pub bytes: u64,
}

/// One grid of a VDB file, as OpenVDB reads it back.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct VdbGridInfo {
    pub name: String,
    /// OpenVDB's class name: "fog volume", "level set" or "unknown".
    pub class: String,
    /// OpenVDB's value type name ("float").
    pub value_type: String,
    pub active_voxels: u64,
    /// Inclusive index box of the active voxels; `None` when there are none.
    pub index_bbox: Option<[[i64; 3]; 2]>,
    /// Voxel edge per axis, m.
    pub voxel_size: [f64; 3],
    /// World box covering the active voxels (centres +- half a voxel), m; `None` when empty.
    pub world_bbox: Option<[[f64; 3]; 2]>,
}

impl VdbGrid<'_> {
    /// The checks that need no Python: a name, a positive voxel, finite origin, and exactly
    /// one value per voxel.
    fn check(&self) -> Result<(), RenderError> {
        let fail = |what: String| Err(RenderError::Vdb(format!("grid '{}': {what}", self.name)));
        if self.name.is_empty() {
            return Err(RenderError::Vdb("a grid has an empty name".to_owned()));
        }
        if !(self.voxel_size.is_finite() && self.voxel_size > 0.0) {
            return fail(format!("voxel size {} is not positive", self.voxel_size));
        }
        if !self.origin.iter().all(|c| c.is_finite()) {
            return fail(format!("origin {:?} is not finite", self.origin));
        }
        let [nx, ny, nz] = self.dims;
        let voxels = nx.checked_mul(ny).and_then(|n| n.checked_mul(nz));
        match voxels {
            Some(n) if n > 0 && n == self.values.len() => Ok(()),
            _ => fail(format!("dims {nx}x{ny}x{nz} need {} values, got {}", dims_text(voxels), self.values.len())),
        }
    }
}

fn dims_text(voxels: Option<usize>) -> String {
    voxels.map_or("more than usize::MAX".to_owned(), |n| n.to_string())
}

/// Writes `grids` as float fog-volume grids to the VDB file `path` (values <= 0 inactive),
/// whole or not at all.
pub fn write_vdb(path: &Path, grids: &[VdbGrid]) -> Result<VdbReport, RenderError> {
    if grids.is_empty() {
        return Err(RenderError::Vdb(format!("{}: no grids to write", path.display())));
    }
    for grid in grids {
        grid.check()?;
    }
    let out = std::path::absolute(path).map_err(|e| RenderError::Vdb(format!("{}: {e}", path.display())))?;
    let folder = tempfile::Builder::new()
        .prefix("strata-vdb-")
        .tempdir()
        .map_err(|e| RenderError::Vdb(format!("cannot make a temporary folder: {e}")))?;
    let mut entries = Vec::with_capacity(grids.len());
    for (index, grid) in grids.iter().enumerate() {
        let data = folder.path().join(format!("grid_{index}.f32"));
        write_temporary(&data, &little_endian(grid.values))?;
        entries.push(json!({
            "name": grid.name, "class": "fog", "origin": grid.origin, "voxel_size": grid.voxel_size,
            "dims": grid.dims, "data": data,
        }));
    }
    let spec = folder.path().join("spec.json");
    write_temporary(&spec, json!({ "out": out, "grids": entries }).to_string().as_bytes())?;
    run_vdb_tool("write", &spec)
}

/// Every grid of the VDB file `path`.
pub fn vdb_info(path: &Path) -> Result<Vec<VdbGridInfo>, RenderError> {
    #[derive(Deserialize)]
    struct Info {
        grids: Vec<VdbGridInfo>,
    }
    run_vdb_tool::<Info>("info", path).map(|info| info.grids)
}

/// A grid read back whole over its active box.
#[derive(Clone, Debug, PartialEq)]
pub struct DenseVdb {
    /// World position of the centre of voxel (0, 0, 0) of the box, m.
    pub origin: [f64; 3],
    pub voxel_size: f64,
    pub dims: [usize; 3],
    /// x fastest: `i + nx * (j + ny * k)`; inactive voxels read as 0.
    pub values: Vec<f32>,
}

/// The grid `grid` of the VDB file `path`, dense over its active voxels' box.
pub fn read_vdb_dense(path: &Path, grid: &str) -> Result<DenseVdb, RenderError> {
    #[derive(Deserialize)]
    struct Answer {
        origin: [f64; 3],
        voxel_size: f64,
        dims: [usize; 3],
    }
    let folder = tempfile::Builder::new()
        .prefix("strata-vdb-")
        .tempdir()
        .map_err(|e| RenderError::Vdb(format!("cannot make a temporary folder: {e}")))?;
    let (request, data) = (folder.path().join("request.json"), folder.path().join("grid.f32"));
    let file = std::path::absolute(path).map_err(|e| RenderError::Vdb(format!("{}: {e}", path.display())))?;
    write_temporary(&request, json!({ "file": file, "grid": grid, "out": data }).to_string().as_bytes())?;
    let answer: Answer = run_vdb_tool("dense", &request)?;
    let bytes = std::fs::read(&data).map_err(|e| RenderError::Vdb(format!("cannot read {}: {e}", data.display())))?;
    let values: Vec<f32> = bytes.chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect();
    if values.len() != answer.dims.iter().product::<usize>() {
        return Err(RenderError::Vdb(format!(
            "{}: grid {grid} came back with {} values",
            path.display(),
            values.len()
        )));
    }
    Ok(DenseVdb { origin: answer.origin, voxel_size: answer.voxel_size, dims: answer.dims, values })
}

fn little_endian(values: &[f32]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_le_bytes()).collect()
}

fn write_temporary(path: &Path, bytes: &[u8]) -> Result<(), RenderError> {
    std::fs::write(path, bytes).map_err(|e| RenderError::Vdb(format!("cannot write {}: {e}", path.display())))
}

/// Runs `strata_vdb.py <command> <argument>` and parses the JSON line it prints; its
/// `vdb: error:` line becomes the error.
fn run_vdb_tool<T: for<'de> Deserialize<'de>>(command: &str, argument: &Path) -> Result<T, RenderError> {
    let (python, program) = blender_program("strata_vdb.py")?;
    let output = Command::new(&python)
        .arg(&program)
        .arg(command)
        .arg(argument)
        .output()
        .map_err(|e| RenderError::Vdb(format!("cannot start {}: {e}", python.display())))?;
    if !output.status.success() {
        return Err(RenderError::Vdb(error_line(&String::from_utf8_lossy(&output.stderr), "vdb: error:")));
    }
    let stdout = String::from_utf8_lossy(&output.stdout);
    let line = stdout.lines().rev().find(|l| !l.trim().is_empty()).unwrap_or("");
    serde_json::from_str(line)
        .map_err(|e| RenderError::Vdb(format!("strata_vdb.py {command}: unreadable answer {line:?}: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    const DIMS: [usize; 3] = [24, 20, 16];
    const ORIGIN: [f64; 3] = [10.0, -5.0, 100.0];
    const VOXEL: f64 = 0.5;

    /// 1 - r / 6 voxels around (11.5, 9.5, 7.5): positive inside the ball, negative outside
    /// (negative values must be inactive too).
    fn ball() -> Vec<f32> {
        let [nx, ny, nz] = DIMS;
        let mut values = Vec::with_capacity(nx * ny * nz);
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    let d = [i as f64 - 11.5, j as f64 - 9.5, k as f64 - 7.5];
                    values.push((1.0 - (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() / 6.0) as f32);
                }
            }
        }
        values
    }

    fn grid(values: &[f32]) -> VdbGrid<'_> {
        VdbGrid { name: "density", origin: ORIGIN, voxel_size: VOXEL, dims: DIMS, values }
    }

    /// The inclusive index box of the positive values.
    fn positive_box(values: &[f32]) -> [[i64; 3]; 2] {
        let [nx, ny, _] = DIMS;
        let mut bbox = [[i64::MAX; 3], [i64::MIN; 3]];
        for (index, _) in values.iter().enumerate().filter(|(_, v)| **v > 0.0) {
            let ijk = [index % nx, (index / nx) % ny, index / (nx * ny)].map(|c| c as i64);
            for axis in 0..3 {
                bbox[0][axis] = bbox[0][axis].min(ijk[axis]);
                bbox[1][axis] = bbox[1][axis].max(ijk[axis]);
            }
        }
        bbox
    }

    #[test]
    fn a_ball_reads_back_with_its_voxels_in_world_space() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("cloud_0.vdb");
        let values = ball();
        let positive = values.iter().filter(|v| **v > 0.0).count() as u64;
        let report = write_vdb(&path, &[grid(&values)]).unwrap();
        assert_eq!(report.active_voxels, positive);
        assert_eq!(report.bytes, std::fs::metadata(&path).unwrap().len());

        let info = vdb_info(&path).unwrap();
        assert_eq!(info.len(), 1);
        let g = &info[0];
        assert_eq!((g.name.as_str(), g.class.as_str(), g.value_type.as_str()), ("density", "fog volume", "float"));
        assert_eq!(g.active_voxels, positive);
        let index_box = positive_box(&values);
        assert_eq!(g.index_bbox, Some(index_box));
        assert_eq!(g.voxel_size, [VOXEL; 3]);
        let world = g.world_bbox.unwrap();
        for axis in 0..3 {
            let lo = ORIGIN[axis] + (index_box[0][axis] as f64 - 0.5) * VOXEL;
            let hi = ORIGIN[axis] + (index_box[1][axis] as f64 + 0.5) * VOXEL;
            assert!((world[0][axis] - lo).abs() < 1e-9 && (world[1][axis] - hi).abs() < 1e-9, "{world:?}");
        }
    }

    #[test]
    fn mismatched_dims_are_refused_before_python_runs() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad.vdb");
        let values = vec![1.0; 10];
        let err = write_vdb(&path, &[VdbGrid { dims: [2, 2, 2], ..grid(&values) }]).unwrap_err().to_string();
        assert_eq!(err, "vdb: grid 'density': dims 2x2x2 need 8 values, got 10");
        assert!(!path.exists());
    }

    #[test]
    fn an_unwritable_path_is_one_line_naming_it() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("no-such-folder/cloud.vdb");
        let values = ball();
        let err = write_vdb(&path, &[grid(&values)]).unwrap_err().to_string();
        assert!(err.starts_with("vdb: cannot write ") && err.contains(&path.display().to_string()), "{err}");
        assert!(!err.contains('\n'), "{err}");
    }

    #[test]
    fn the_same_grid_gives_the_same_bytes() {
        let dir = tempfile::tempdir().unwrap();
        let values = ball();
        let (a, b) = (dir.path().join("a.vdb"), dir.path().join("b.vdb"));
        assert_eq!(write_vdb(&a, &[grid(&values)]).unwrap(), write_vdb(&b, &[grid(&values)]).unwrap());
        assert!(std::fs::read(&a).unwrap() == std::fs::read(&b).unwrap(), "the two files differ");
        // And the temporary name is gone after the rename.
        let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names.len(), 2, "{names:?}");
    }
}
