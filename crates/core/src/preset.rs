//! Typed presets: TOML read with serde, unknown fields rejected, every named parameter
//! checked against its allowed range; errors name the field's full path.
//!
//! Each parameter block implements [`Params`] once; that single description serves both
//! validation and the `strata params` listing, so a range can never be documented in one
//! place and enforced differently in another. Most blocks derive it (`#[derive(Params)]`):
//! a parameter is then written once, on its field (doc comment, range, default, unit), and
//! the derive also gives `Default`, a range constant per field and `clamped()`, the values
//! generators build from.

use std::fmt;
use std::ops::RangeInclusive;

use serde::de::DeserializeOwned;

pub use strata_params_derive::{Choice, Params};

/// A number clamped into its range (a NaN becomes the lower bound): what `clamped()` of a
/// derived block does to each. Generators build from clamped values so that any input gives
/// valid geometry; reporting values out of range is the validator's job ([`violations`]).
pub fn clamp_number(value: f64, range: RangeInclusive<f64>) -> f64 {
    let (lo, hi) = range.into_inner();
    if value.is_nan() { lo } else { value.clamp(lo, hi) }
}

/// An integer clamped into its range.
pub fn clamp_integer(value: i64, range: RangeInclusive<i64>) -> i64 {
    let (lo, hi) = range.into_inner();
    value.clamp(lo, hi)
}

/// `value` with the fields of `overrides` set over it (nested tables field by field), read
/// back through serde so that an unknown or mistyped field is an error naming its path.
pub fn overridden<T: serde::Serialize + DeserializeOwned>(value: &T, overrides: &toml::Table) -> Result<T, String> {
    let mut table = toml::Table::try_from(value).map_err(|e| e.to_string())?;
    merge_tables(&mut table, overrides);
    serde_path_to_error::deserialize(toml::Value::Table(table)).map_err(|e| format!("{}: {}", e.path(), e.inner()))
}

/// Overlays `over` onto `base`, recursing into tables so a nested field can be set alone.
pub fn merge_tables(base: &mut toml::Table, over: &toml::Table) {
    for (key, value) in over {
        match (base.get_mut(key), value) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge_tables(b, o),
            _ => {
                base.insert(key.clone(), value.clone());
            }
        }
    }
}

/// A block of named parameters (one generator's, or one preset section's). Derived
/// (`#[derive(Params)]`, see `strata_params_derive`) wherever the fields say it all; written by
/// hand only where the listing is dynamic.
pub trait Params {
    fn visit(&self, v: &mut dyn Visitor);
}

/// What a parameter block shows of itself. Implemented by the validator and the lister.
pub trait Visitor {
    /// A real number in `range`, in `unit` (empty for a pure number).
    fn number(&mut self, name: &str, value: f64, range: RangeInclusive<f64>, unit: &str, doc: &str);
    fn integer(&mut self, name: &str, value: i64, range: RangeInclusive<i64>, unit: &str, doc: &str);
    fn section(&mut self, name: &str, params: &dyn Params);
    /// A requirement across fields (`radius_min <= radius_max`), reported against `name`.
    fn rule(&mut self, _name: &str, _holds: bool, _requirement: &str) {}
    /// An on/off switch (nothing to range-check).
    fn flag(&mut self, _name: &str, _value: bool, _doc: &str) {}
    /// One of a fixed set of names (checked when the preset is parsed, listed with the others).
    fn choice(&mut self, _name: &str, _value: &str, _allowed: &[&str], _doc: &str) {}
}

/// The rule on a name that keys a section of its own (`[scatter.generators.<name>]`,
/// `[creatures.groups.<name>]`), reported against the name.
pub fn name_rule(v: &mut dyn Visitor, name: &str) {
    v.rule(
        name,
        name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
            && name.starts_with(|c: char| c.is_ascii_alphabetic()),
        "a name of letters, digits and underscores, starting with a letter",
    );
}

/// An enum preset field with a fixed set of names (`#[derive(Choice)]`: the variants in
/// snake_case, as serde's `rename_all = "snake_case"` reads them).
pub trait Choice {
    /// Every name, in listing order.
    const NAMES: &'static [&'static str];
    fn name(&self) -> &'static str;
}

/// One parameter as `strata params` lists it.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamInfo {
    pub path: String,
    pub value: String,
    /// The allowed values: `lo ..= hi` followed by the unit if there is one, or the names.
    pub range: String,
    /// The unit of a number or integer (`m`, `rad`, ...), empty for none.
    pub unit: String,
    pub doc: String,
    /// Whether the value is an integer (a count, a level) rather than a real number.
    pub integer: bool,
}

impl ParamInfo {
    /// The bounds of a number or integer's range.
    pub fn bounds(&self) -> Option<(f64, f64)> {
        let (lo, hi) = self.range.split_once(" ..= ")?;
        let hi = hi.split(' ').next()?;
        Some((lo.parse().ok()?, hi.parse().ok()?))
    }
}

/// Lists every parameter of a block with its dotted path, current value, range and meaning.
pub fn describe(params: &dyn Params) -> Vec<ParamInfo> {
    let mut lister = Lister::default();
    params.visit(&mut lister);
    lister.out
}

#[derive(Default)]
struct Lister {
    prefix: Vec<String>,
    out: Vec<ParamInfo>,
}

impl Lister {
    fn path(&self, name: &str) -> String {
        dotted(&self.prefix, name)
    }
}

impl Lister {
    fn push(&mut self, name: &str, value: String, range: String, unit: &str, doc: &str, integer: bool) {
        self.out.push(ParamInfo {
            path: self.path(name),
            value,
            range,
            unit: unit.to_owned(),
            doc: doc.to_owned(),
            integer,
        });
    }
}

/// `lo ..= hi`, and the unit after it.
fn bounded<T: fmt::Display>(range: &RangeInclusive<T>, unit: &str) -> String {
    let bounds = format!("{} ..= {}", range.start(), range.end());
    if unit.is_empty() { bounds } else { format!("{bounds} {unit}") }
}

impl Visitor for Lister {
    fn number(&mut self, name: &str, value: f64, range: RangeInclusive<f64>, unit: &str, doc: &str) {
        self.push(name, value.to_string(), bounded(&range, unit), unit, doc, false);
    }
    fn integer(&mut self, name: &str, value: i64, range: RangeInclusive<i64>, unit: &str, doc: &str) {
        self.push(name, value.to_string(), bounded(&range, unit), unit, doc, true);
    }
    fn section(&mut self, name: &str, params: &dyn Params) {
        self.prefix.push(name.to_owned());
        params.visit(self);
        self.prefix.pop();
    }
    fn flag(&mut self, name: &str, value: bool, doc: &str) {
        self.push(name, value.to_string(), "true | false".to_owned(), "", doc, false);
    }
    fn choice(&mut self, name: &str, value: &str, allowed: &[&str], doc: &str) {
        self.push(name, value.to_owned(), allowed.join(" | "), "", doc, false);
    }
}

/// Every out-of-range value of a block, each with its dotted path.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Violations(pub Vec<(String, String)>);

pub fn violations(params: &dyn Params) -> Violations {
    let mut checker = Checker::default();
    params.visit(&mut checker);
    Violations(checker.out)
}

#[derive(Default)]
struct Checker {
    prefix: Vec<String>,
    out: Vec<(String, String)>,
}

impl Visitor for Checker {
    fn number(&mut self, name: &str, value: f64, range: RangeInclusive<f64>, _unit: &str, _doc: &str) {
        if !value.is_finite() || !range.contains(&value) {
            self.out.push((
                dotted(&self.prefix, name),
                format!("{value} is outside {} ..= {}", range.start(), range.end()),
            ));
        }
    }
    fn integer(&mut self, name: &str, value: i64, range: RangeInclusive<i64>, _unit: &str, _doc: &str) {
        if !range.contains(&value) {
            self.out.push((
                dotted(&self.prefix, name),
                format!("{value} is outside {} ..= {}", range.start(), range.end()),
            ));
        }
    }
    fn section(&mut self, name: &str, params: &dyn Params) {
        self.prefix.push(name.to_owned());
        params.visit(self);
        self.prefix.pop();
    }
    fn rule(&mut self, name: &str, holds: bool, requirement: &str) {
        if !holds {
            self.out.push((dotted(&self.prefix, name), format!("must satisfy {requirement}")));
        }
    }
}

fn dotted(prefix: &[String], name: &str) -> String {
    let mut parts = prefix.to_vec();
    parts.push(name.to_owned());
    parts.join(".")
}

/// Blanket validation for every parameter block.
pub trait Validate {
    fn validate(&self) -> Result<(), Violations>;
}

impl<T: Params> Validate for T {
    fn validate(&self) -> Result<(), Violations> {
        let found = violations(self);
        if found.0.is_empty() { Ok(()) } else { Err(found) }
    }
}

#[derive(Debug, thiserror::Error)]
pub struct PresetError {
    /// Where the preset came from: a file path or `biome <name>`.
    pub source_name: String,
    /// Dotted path of the offending field, empty when the text itself is malformed.
    pub field: String,
    pub message: String,
}

impl fmt::Display for PresetError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.field.is_empty() {
            write!(f, "preset {}: {}", self.source_name, self.message)
        } else {
            write!(f, "preset {}: field `{}`: {}", self.source_name, self.field, self.message)
        }
    }
}

/// Parses a preset from TOML text, rejecting unknown fields and out-of-range values.
pub fn from_toml<T: DeserializeOwned + Params>(text: &str, source_name: &str) -> Result<T, PresetError> {
    let error = |field: String, message: String| PresetError {
        source_name: source_name.to_owned(),
        field,
        message: one_line(&message),
    };
    let deserializer = toml::Deserializer::parse(text).map_err(|e| error(String::new(), e.message().to_owned()))?;
    let value: T = serde_path_to_error::deserialize(deserializer).map_err(|e| {
        let path = e.path().to_string();
        let field = if path == "." { String::new() } else { path };
        error(field, e.into_inner().message().to_owned())
    })?;
    if let Err(found) = value.validate() {
        let (field, message) = found.0.into_iter().next().expect("violations are non-empty");
        return Err(error(field, message));
    }
    Ok(value)
}

fn one_line(message: &str) -> String {
    message.split_whitespace().collect::<Vec<_>>().join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    #[derive(Clone, Debug, Deserialize, Params)]
    #[serde(deny_unknown_fields, default)]
    #[params(rules = Self::rules)]
    struct Inner {
        /// a size
        #[param(range = 0.0..=10.0, default = 1.0, unit = "m")]
        size: f64,
        /// a count
        #[param(range = 1..=5, default = 1)]
        count: i64,
        /// a switch
        #[param(default = true)]
        on: bool,
        /// a kind
        #[param(choice)]
        kind: Kind,
        #[param(skip)]
        note: String,
    }
    impl Inner {
        fn rules(&self, v: &mut dyn Visitor) {
            v.rule("count", self.count as f64 <= self.size, "count <= size");
        }
    }
    #[derive(Clone, Copy, Debug, Default, PartialEq, Deserialize, Choice)]
    #[serde(rename_all = "snake_case")]
    enum Kind {
        #[default]
        Plain,
        VeryFancy,
    }
    #[derive(Clone, Debug, Deserialize, Params)]
    #[serde(deny_unknown_fields)]
    struct Outer {
        #[param(section)]
        inner: Inner,
        #[param(section)]
        spare: Option<Inner>,
    }

    #[test]
    fn derives_defaults_listing_and_clamps() {
        let p = Outer::default();
        assert_eq!((p.inner.size, p.inner.count, p.inner.on, p.inner.kind), (1.0, 1, true, Kind::Plain));
        assert!(p.spare.is_none() && p.inner.note.is_empty());
        let listed = describe(&p);
        let paths: Vec<&str> = listed.iter().map(|i| i.path.as_str()).collect();
        assert_eq!(paths, ["inner.size", "inner.count", "inner.on", "inner.kind"]);
        assert_eq!((listed[0].range.as_str(), listed[0].unit.as_str()), ("0 ..= 10 m", "m"));
        assert_eq!(listed[0].bounds(), Some((0.0, 10.0)));
        assert_eq!(listed[3].range, "plain | very_fancy");
        assert_eq!(Inner::SIZE, 0.0..=10.0);

        let wild = Inner { size: f64::NAN, count: 9, ..Inner::default() };
        let clamped = Outer { inner: wild.clone(), spare: Some(Inner { size: 12.0, ..wild }) }.clamped();
        assert_eq!((clamped.inner.size, clamped.inner.count), (0.0, 5));
        assert_eq!(clamped.spare.map(|s| s.size), Some(10.0));
    }

    #[test]
    fn accepts_valid() {
        let p: Outer = from_toml("[inner]\nsize = 3.5\ncount = 3\nkind = \"very_fancy\"\n", "t").unwrap();
        assert_eq!(p.inner.kind, Kind::VeryFancy);
        assert_eq!(p.inner.count, 3);
        let listed = describe(&p);
        assert_eq!(listed[0].path, "inner.size");
        assert_eq!(listed[1].range, "1 ..= 5");
    }

    #[test]
    fn names_unknown_field() {
        let e = from_toml::<Outer>("[inner]\nsize = 2.5\ncount = 3\ncolour = 1\n", "t").err().unwrap();
        assert_eq!(e.field, "inner.colour");
        assert!(e.to_string().contains("unknown field `colour`"), "{e}");
    }

    #[test]
    fn names_out_of_range_field() {
        let e = from_toml::<Outer>("[inner]\nsize = 12.0\ncount = 3\n", "t").err().unwrap();
        assert_eq!(e.field, "inner.size");
        assert_eq!(e.to_string(), "preset t: field `inner.size`: 12 is outside 0 ..= 10");
    }

    #[test]
    fn names_broken_rule() {
        let e = from_toml::<Outer>("[inner]\nsize = 2.0\ncount = 3\n", "t").err().unwrap();
        assert_eq!(e.to_string(), "preset t: field `inner.count`: must satisfy count <= size");
    }

    #[test]
    fn names_mistyped_field() {
        let e = from_toml::<Outer>("[inner]\nsize = \"big\"\ncount = 3\n", "t").err().unwrap();
        assert_eq!(e.field, "inner.size");
    }

    #[test]
    fn malformed_text_is_one_line() {
        let e = from_toml::<Outer>("[inner\nsize = 1", "t").err().unwrap();
        assert!(!e.to_string().contains('\n'), "{e}");
    }
}
