//! Which scenes a batch makes: seeds against biomes, written down so that every process of the
//! batch (a pool worker, a Slurm task on another node) reads the same list.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

pub const PLAN_FILE: &str = "batch-plan.json";

/// How the seed range meets the biome list.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pairing {
    /// Every seed in every biome (`strata batch`).
    Cross,
    /// Seed k in biome k mod n (`strata bench stability`: one scene per seed, every biome).
    RoundRobin,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Scene {
    pub biome: String,
    pub seed: u64,
}

impl Scene {
    /// The scene's folder name under the batch folder.
    pub fn name(&self) -> String {
        format!("{}-{}", self.biome, self.seed)
    }
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Plan {
    /// The batch folder, absolute (a Slurm task may start elsewhere).
    pub out: PathBuf,
    /// In array order: a Slurm array index is an index into this list.
    pub scenes: Vec<Scene>,
    /// Passed to every `strata generate` after `--seed` and `--biome` (resolution, samples,
    /// `--no-render`, ...): they decide the scenes' content.
    pub generate_args: Vec<String>,
    /// A scene still running after this long is killed and recorded as a hang.
    pub timeout_seconds: f64,
    /// Extra attempts for a scene that failed.
    pub retries: u32,
}

impl Plan {
    pub fn new(out: &Path, seeds: (u64, u64), biomes: &[String], pairing: Pairing) -> Result<Plan, String> {
        if biomes.is_empty() {
            return Err("--biomes: no biome given".into());
        }
        let out = std::path::absolute(out).map_err(|e| format!("--out {}: {e}", out.display()))?;
        let scenes = (seeds.0..=seeds.1)
            .enumerate()
            .flat_map(|(k, seed)| {
                let chosen: Vec<&String> = match pairing {
                    Pairing::Cross => biomes.iter().collect(),
                    Pairing::RoundRobin => vec![&biomes[k % biomes.len()]],
                };
                chosen.into_iter().map(move |b| Scene { biome: b.clone(), seed })
            })
            .collect();
        Ok(Plan { out, scenes, generate_args: Vec::new(), timeout_seconds: 3600.0, retries: 1 })
    }

    pub fn scene_dir(&self, index: usize) -> PathBuf {
        self.out.join(self.scenes[index].name())
    }

    /// The `strata generate` arguments of scene `index`, without `--out` and `--threads`:
    /// what its manifest's done mark must equal for the scene to count as finished.
    pub fn request(&self, index: usize) -> Vec<String> {
        let scene = &self.scenes[index];
        let mut args = vec!["--seed".into(), scene.seed.to_string(), "--biome".into(), scene.biome.clone()];
        args.extend(self.generate_args.iter().cloned());
        args
    }

    /// Writes the plan into the batch folder (through a temporary file: a Slurm task never
    /// reads half a plan). Fails with one line when the folder cannot be written.
    pub fn save(&self) -> Result<PathBuf, String> {
        std::fs::create_dir_all(&self.out).map_err(|e| format!("--out {}: cannot create: {e}", self.out.display()))?;
        let path = self.out.join(PLAN_FILE);
        let text = serde_json::to_string_pretty(self).expect("plan serialises") + "\n";
        strata_imagefiles::write_file(&path, text.as_bytes())
            .map_err(|e| format!("--out {}: cannot write: {}", self.out.display(), e.message))?;
        Ok(path)
    }

    pub fn load(path: &Path) -> Result<Plan, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        serde_json::from_str(&text).map_err(|e| format!("{}: not a batch plan: {e}", path.display()))
    }
}

/// `A..B` (B excluded, as Rust's ranges) or `A..=B`, or a single seed `A`: the first and last
/// seed. An empty range is an error.
pub fn parse_seeds(text: &str) -> Result<(u64, u64), String> {
    let bad = || format!("--seeds {text}: not A..B, A..=B or A (e.g. 1..17)");
    let number = |s: &str| s.trim().parse::<u64>().map_err(|_| bad());
    let (first, last) = if let Some((a, b)) = text.split_once("..=") {
        (number(a)?, number(b)?)
    } else if let Some((a, b)) = text.split_once("..") {
        let (a, b) = (number(a)?, number(b)?);
        if b <= a {
            return Err(format!("--seeds {text}: empty range"));
        }
        (a, b - 1)
    } else {
        let a = number(text)?;
        (a, a)
    };
    if last < first {
        return Err(format!("--seeds {text}: empty range"));
    }
    Ok((first, last))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seed_ranges() {
        assert_eq!(parse_seeds("1..4"), Ok((1, 3)));
        assert_eq!(parse_seeds("1..=4"), Ok((1, 4)));
        assert_eq!(parse_seeds("7"), Ok((7, 7)));
        assert!(parse_seeds("4..4").unwrap_err().contains("empty range"));
        assert!(parse_seeds("5..=4").unwrap_err().contains("empty range"));
        assert!(parse_seeds("a..4").unwrap_err().contains("not A..B"));
    }

    #[test]
    fn cross_and_round_robin() {
        let biomes = vec!["plain".to_string(), "desert".to_string()];
        let cross = Plan::new(Path::new("/tmp/b"), (1, 3), &biomes, Pairing::Cross).unwrap();
        let names: Vec<String> = cross.scenes.iter().map(Scene::name).collect();
        assert_eq!(names, ["plain-1", "desert-1", "plain-2", "desert-2", "plain-3", "desert-3"]);
        let rr = Plan::new(Path::new("/tmp/b"), (1, 3), &biomes, Pairing::RoundRobin).unwrap();
        let names: Vec<String> = rr.scenes.iter().map(Scene::name).collect();
        assert_eq!(names, ["plain-1", "desert-2", "plain-3"]);
        assert_eq!(rr.request(1), ["--seed", "2", "--biome", "desert"]);
    }
}
