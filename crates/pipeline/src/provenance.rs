//! Provenance on generated prims: `StrataGeneratorAPI` with the generator's name, version,
//! seed and every parameter value, so a DCC user can see what made a prim and with what, and
//! the preset section the parameters came from (`strata why` reads them back).

use strata_core::Seed;
use strata_core::preset::{Params, describe};
use strata_usd::tokens;
use strata_usd::{LayerWriter, UsdError, Value};

pub fn provenance(
    writer: &LayerWriter,
    path: &str,
    generator: &str,
    version: u32,
    seed: Seed,
    params: &dyn Params,
    preset_section: &str,
) -> Result<(), UsdError> {
    let mut attrs = vec![
        (tokens::generator::NAME.to_owned(), Value::Token(generator.to_owned())),
        (tokens::generator::VERSION.to_owned(), Value::Int(version as i32)),
        (tokens::generator::SEED.to_owned(), Value::UInt64(seed.0)),
        (tokens::generator::PRESET.to_owned(), Value::Str(preset_section.to_owned())),
    ];
    for p in describe(params) {
        let value = match (p.integer, p.value.parse::<i64>(), p.value.parse::<f64>()) {
            (true, Ok(i), _) => Value::Int64(i),
            (_, _, Ok(x)) => Value::Double(x),
            _ => Value::Str(p.value),
        };
        attrs.push((format!("strata:generator:params:{}", p.path.replace('.', ":")), value));
    }
    writer.apply_api(path, tokens::generator::API, &attrs, &[])
}
