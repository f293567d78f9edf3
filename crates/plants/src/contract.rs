//! What every plant crate's tests check of its generators, in one place: parameters set by
//! path, random in-range overrides, Far lighter than Near, and every named parameter
//! mattering. Each crate adds its own geometry checks on top.

use strata_core::Seed;
use strata_core::preset::{ParamInfo, describe};

use crate::{Detail, PlantGenerator};

/// A TOML table setting one parameter by its dotted path (`tentacles.density`).
pub fn set(info: &ParamInfo, value: f64) -> toml::Table {
    let leaf = if info.integer { toml::Value::Integer(value.round() as i64) } else { toml::Value::Float(value) };
    let mut keys: Vec<&str> = info.path.split('.').collect();
    let last = keys.pop().unwrap_or_default();
    let mut table = toml::Table::new();
    table.insert(last.to_owned(), leaf);
    for key in keys.into_iter().rev() {
        let mut outer = toml::Table::new();
        outer.insert(key.to_owned(), toml::Value::Table(table));
        table = outer;
    }
    table
}

/// Overlays `from` onto `into`, recursing into tables.
pub fn merge(into: &mut toml::Table, from: toml::Table) {
    strata_core::preset::merge_tables(into, &from);
}

/// A parameter's range as `strata params` lists it.
pub fn range(info: &ParamInfo) -> (f64, f64) {
    info.bounds().expect("a range")
}

/// Every parameter of `g` set to `lo + t (hi - lo)`, the `t`s taken in turn from `draws`.
pub fn random_overrides(g: &dyn PlantGenerator, draws: &[f64]) -> toml::Table {
    let mut overrides = toml::Table::new();
    for (info, t) in describe(g.params()).iter().zip(draws.iter().cycle()) {
        let (lo, hi) = range(info);
        merge(&mut overrides, set(info, lo + t * (hi - lo)));
    }
    overrides
}

/// Another value of a parameter: a count one step away, a real number halfway to the
/// farther end of its range.
pub fn nudged(info: &ParamInfo, value: f64) -> f64 {
    let (lo, _) = range(info);
    if info.integer { if value > lo { value - 1.0 } else { value + 1.0 } } else { halfway(info, value) }
}

/// Halfway to the farther end of the range (rounded for counts): for counts a single step
/// may not show (a face budget one lower can end on the same split).
pub fn halfway(info: &ParamInfo, value: f64) -> f64 {
    let (lo, hi) = range(info);
    let other = if hi - value > value - lo { value + 0.5 * (hi - value) } else { value - 0.5 * (value - lo) };
    if info.integer { other.round() } else { other }
}

/// Panics unless every named parameter of `g`, moved by `other` from its value in `g`,
/// changes the Near plant of `seed`.
pub fn assert_every_parameter_matters(g: &dyn PlantGenerator, seed: Seed, other: fn(&ParamInfo, f64) -> f64) {
    let base = g.generate(seed, Detail::Near);
    for info in describe(g.params()) {
        let value: f64 = info.value.parse().expect("a number");
        let to = other(&info, value);
        let changed = g.with_overrides(&set(&info, to)).expect("an in-range override");
        assert!(changed.generate(seed, Detail::Near) != base, "{}: {} = {to} changes nothing", g.name(), info.path);
    }
}

/// Panics unless Far has at most a quarter of Near's triangles, for seeds `0..seeds`.
pub fn assert_far_is_at_most_a_quarter(g: &dyn PlantGenerator, seeds: u64) {
    for seed in 0..seeds {
        let near = g.generate(Seed(seed), Detail::Near).triangle_count();
        let far = g.generate(Seed(seed), Detail::Far).triangle_count();
        assert!(far * 4 <= near, "{}: far {far} vs near {near}", g.name());
    }
}

/// `g` with every parameter drawn in range from `draws`, checked by `validate` at each level
/// of detail and for Far at most a quarter of Near; the failure names the overrides.
pub fn check_random_parameters(
    g: &dyn PlantGenerator,
    seed: Seed,
    draws: &[f64],
    validate: impl Fn(&dyn PlantGenerator, &crate::Plant, Detail) -> Result<(), String>,
) -> Result<(), String> {
    let overrides = random_overrides(g, draws);
    let g = g.with_overrides(&overrides)?;
    let mut triangles = Vec::new();
    for detail in Detail::ALL {
        let plant = g.generate(seed, detail);
        validate(g.as_ref(), &plant, detail).map_err(|e| format!("{e} with {overrides}"))?;
        triangles.push(plant.triangle_count());
    }
    if triangles[1] * 4 > triangles[0] {
        return Err(format!("{}: far {triangles:?} with {overrides}", g.name()));
    }
    Ok(())
}
