//! A library material as a stage writes it: the Material prim with its UsdPreviewSurface
//! network over baked textures (what every renderer reads) and StrataMaterialAPI (the family,
//! its parameters and its graph as JSON, which Strata's render side turns into Cycles nodes).
//! Textures are named by the material's digest under `textures/`, so equal materials share
//! one bake and a rerun finds it already there. With `STRATA_TEXTURE_CACHE` set, scenes share
//! their bakes through that folder too (the test suite does, through `.cargo/config.toml`).

use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::time::{Instant, UNIX_EPOCH};
use strata_usd::tokens;

use strata_materials::{Group, Material, ParamValue, bake};
use strata_usd::{LayerWriter, PreviewMaterial, PreviewTextures, Value};

/// Where baked textures go, relative to the scene.
pub const TEXTURE_DIR: &str = "textures";

/// Texels along a baked tile: terrain fills the frame (4 m tiles, 8 mm texels), the rest are
/// small on screen (1 m rock tiles, 4 mm texels; plant parts and sea life).
pub fn texture_size(group: Group) -> usize {
    match group {
        Group::Terrain => 512,
        Group::Rock | Group::Creature => 256,
        Group::Plant | Group::Marine => 128,
    }
}

/// The UsdPreviewSurface `opacity` of a see-through material (one minus its mean
/// transmission, a constant: baked textures carry no alpha); none for an opaque one, whose
/// surface keeps the spec's default of 1.
pub fn preview_opacity(material: &Material) -> Option<f32> {
    material.family.graph.outputs.transmission.is_some().then(|| 1.0 - material.mean_transmission())
}

/// What writing looks cost, for a stage's report.
#[derive(Clone, Copy, Debug, Default)]
pub struct BakeStats {
    pub baked: usize,
    /// Already in the scene's `textures/` (an equal material, or a rerun).
    pub reused: usize,
    /// Copied from the shared cache (`STRATA_TEXTURE_CACHE`).
    pub shared: usize,
    pub seconds: f64,
}

impl BakeStats {
    /// The stage report's bake entries.
    pub fn report(&self, report: crate::StageReport) -> crate::StageReport {
        report
            .with("textures_baked", self.baked)
            .with("textures_reused", self.reused)
            .with("textures_shared", self.shared)
            .with("bake_seconds", self.seconds)
    }
}

/// The folder of bakes that scenes share, when `STRATA_TEXTURE_CACHE` names one: a bake is a
/// pure function of the material and of the code that bakes it, so the folder keeps one
/// subfolder per build of this program (its size and modification time), and a rebuilt
/// binary never reads another build's textures.
fn shared_cache() -> Option<&'static Path> {
    static CACHE: OnceLock<Option<PathBuf>> = OnceLock::new();
    CACHE
        .get_or_init(|| {
            let root = std::env::var_os("STRATA_TEXTURE_CACHE")?;
            let exe = std::env::current_exe().ok()?.metadata().ok()?;
            let built = exe.modified().ok()?.duration_since(UNIX_EPOCH).ok()?.as_nanos();
            let root = PathBuf::from(root);
            let ours = root.join(format!("{built:x}-{:x}", exe.len()));
            if !ours.is_dir() {
                // A new build: older builds' bakes will never be read again.
                for old in std::fs::read_dir(&root).into_iter().flatten().flatten() {
                    let _ = std::fs::remove_dir_all(old.path());
                }
            }
            Some(ours)
        })
        .as_deref()
}

/// Copies `from` to `to` through a temporary name beside it, so that a reader (another scene
/// sharing the cache) never sees half a file.
fn copy_whole(from: &Path, to: &Path) -> std::io::Result<()> {
    if let Some(dir) = to.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let tmp = to.with_extension(format!("tmp{}", std::process::id()));
    std::fs::copy(from, &tmp)?;
    std::fs::rename(&tmp, to)
}

/// Extra StrataMaterialAPI attributes beyond the family's own.
#[derive(Clone, Debug, Default)]
pub struct LookOptions {
    /// The vertex primvar that weighs this material where several blend on one mesh.
    pub weight_primvar: Option<String>,
    /// The vertex primvar holding this family's displacement where it moved the mesh.
    pub relief_primvar: Option<String>,
    /// The vertex primvar holding a deforming surface's rest positions, where the pattern is
    /// evaluated so that it stays on the surface as it moves (a creature's skin).
    pub rest_primvar: Option<String>,
}

/// Writes `material` at `path` in `w` (a layer at `layer_file`, relative to `scene_dir`),
/// baking its textures unless they exist.
pub fn write_look(
    scene_dir: &Path,
    w: &LayerWriter,
    layer_file: &Path,
    path: &str,
    material: &Material,
    options: &LookOptions,
    stats: &mut BakeStats,
) -> Result<(), String> {
    let family = material.family;
    let stem = format!("{}_{}", family.name, material.digest());
    let names = ["diffuse", "roughness", "normal"].map(|k| format!("{TEXTURE_DIR}/{stem}_{k}.png"));
    let files = names.clone().map(|n| scene_dir.join(n));
    let cached = shared_cache().map(|dir| names.clone().map(|n| dir.join(Path::new(&n).file_name().unwrap())));
    if files.iter().all(|f| f.is_file()) {
        stats.reused += 1;
    } else if let Some(cached) = cached.as_ref().filter(|c| c.iter().all(|f| f.is_file())) {
        for (from, to) in cached.iter().zip(&files) {
            copy_whole(from, to).map_err(|e| format!("copying {} to {}: {e}", from.display(), to.display()))?;
        }
        stats.shared += 1;
    } else {
        let started = Instant::now();
        let size = texture_size(family.group);
        let baked = bake::bake(material, size);
        let (diffuse, roughness, normal) = baked.images();
        for (file, (pixels, channels)) in files.iter().zip([(&diffuse, 3), (&roughness, 1), (&normal, 3)]) {
            strata_imagefiles::write_png(file, size, size, channels, pixels).map_err(|e| e.to_string())?;
        }
        stats.baked += 1;
        stats.seconds += started.elapsed().as_secs_f64();
        if let Some(cached) = &cached {
            // Best effort: a cache that cannot be written only costs later scenes a bake.
            for (from, to) in files.iter().zip(cached) {
                let _ = copy_whole(from, to);
            }
        }
    }
    // Asset paths are relative to the layer that holds them.
    let up = layer_file.parent().map_or(0, |p| p.components().count());
    let relative = |n: &String| format!("{}{n}", "../".repeat(up));
    let mean = material.mean_color();
    let preview = PreviewMaterial {
        diffuse: mean,
        roughness: material.values.get("roughness").map_or(0.8, |v| match v {
            ParamValue::Number(r) => *r,
            ParamValue::Color(_) => 0.8,
        }),
        metallic: family.graph.outputs.metallic,
        // A constant glow: renderers without the graph still see lava and crystals light up.
        emissive: material.mean_emission(),
        color_primvar: None,
        textures: Some(PreviewTextures {
            diffuse: relative(&names[0]),
            roughness: relative(&names[1]),
            normal: relative(&names[2]),
            tile: family.tile,
        }),
    };
    let usd = |e: strata_usd::UsdError| e.to_string();
    w.preview_material(path, &preview).map_err(usd)?;
    if let Some(opacity) = preview_opacity(material) {
        let input = [("inputs:opacity".to_owned(), Value::Float(opacity))];
        w.set_attrs(&format!("{path}/PreviewSurface"), &input).map_err(usd)?;
    }
    let mut attrs = vec![
        (tokens::material::FAMILY.to_owned(), Value::Token(family.name.to_owned())),
        (tokens::material::SEED.to_owned(), Value::UInt64(material.seed.0)),
        (tokens::material::GRAPH.to_owned(), Value::Str(family.graph.to_json())),
        (tokens::material::TILE_SIZE.to_owned(), Value::Float(family.tile)),
        (
            tokens::material::DISPLACEMENT.to_owned(),
            Value::Token(if family.displaces() { "geometry" } else { "bump" }.to_owned()),
        ),
    ];
    if let Some(weight) = &options.weight_primvar {
        attrs.push((tokens::material::WEIGHT_PRIMVAR.to_owned(), Value::Token(weight.clone())));
    }
    if let Some(relief) = &options.relief_primvar {
        attrs.push((tokens::material::RELIEF_PRIMVAR.to_owned(), Value::Token(relief.clone())));
    }
    if let Some(rest) = &options.rest_primvar {
        attrs.push((tokens::material::REST_PRIMVAR.to_owned(), Value::Token(rest.clone())));
    }
    for (name, v) in &material.values {
        let value = match v {
            ParamValue::Number(x) => Value::Float(*x),
            ParamValue::Color(c) => Value::Color3(*c),
        };
        attrs.push((format!("strata:material:params:{name}"), value));
    }
    w.apply_api(path, tokens::material::API, &attrs, &[]).map_err(usd)
}

#[cfg(test)]
mod tests {
    use super::*;
    use strata_core::Seed;

    /// The layer `write_look` writes for `family` (defaults, seed 1), as text.
    fn look_layer(family: &str) -> String {
        let dir = tempfile::tempdir().unwrap();
        let layer = Path::new("looks.usda");
        let w = LayerWriter::new(&dir.path().join(layer), 24.0).unwrap();
        w.define("/World", "Xform", None).unwrap();
        let material = Material::with_values(strata_materials::find(family).unwrap(), &[], Seed(1)).unwrap();
        let mut stats = BakeStats::default();
        write_look(dir.path(), &w, layer, "/World/Look", &material, &LookOptions::default(), &mut stats).unwrap();
        w.save().unwrap();
        std::fs::read_to_string(dir.path().join(layer)).unwrap()
    }

    fn authored_opacity(layer: &str) -> Option<f32> {
        let line = layer.lines().find(|l| l.contains("inputs:opacity"))?;
        Some(line.rsplit('=').next().unwrap().trim().parse().unwrap())
    }

    #[test]
    fn a_see_through_material_gives_its_preview_surface_an_opacity_below_one() {
        let jelly = authored_opacity(&look_layer("jellyfish")).expect("the jellyfish's surface has an opacity");
        assert!(jelly > 0.02 && jelly < 0.5, "jellyfish opacity {jelly}");
        assert_eq!(authored_opacity(&look_layer("leaf")), None, "an opaque leaf authors no opacity");
    }
}
