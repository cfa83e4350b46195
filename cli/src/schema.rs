//! `fathom schema FORMAT [-o FILE]`: print the JSON Schema (draft-07) of one of Fathom's
//! input formats, derived from the parser's own types so that it cannot drift from what is
//! accepted. `spec` is the vehicle spec format ([`model_spec::spec_schema`]), `propeller` a
//! propeller file ([`model_spec::propeller_schema`]), `scenario` a scenario
//! ([`verify::scenario::scenario_schema`], one entry per registered controller).
//!
//! The committed copies live in `docs/schema/` and are referenced from the shipped TOML
//! files with taplo's `#:schema ../docs/schema/spec.schema.json` first line. After a format
//! change, bless them with `cargo run --release -p fathom-cli -- schema spec -o
//! docs/schema/spec.schema.json`, `… schema propeller -o docs/schema/propeller.schema.json` and
//! `… schema scenario -o docs/schema/scenario.schema.json`
//! (a test compares the committed files with this output).
//!
//! Exit code 0, or 2 if the output file cannot be written.

use super::{CliError, Report};
use std::path::PathBuf;

/// The formats that have a schema. Adding one is one variant here and one arm in
/// [`SchemaFormat::schema_json`].
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum SchemaFormat {
    /// The vehicle spec (TOML), `docs/schema/spec.schema.json`.
    Spec,
    /// A propeller file (TOML), `docs/schema/propeller.schema.json`.
    Propeller,
    /// A scenario (TOML), `docs/schema/scenario.schema.json`, with one entry per registered
    /// controller type.
    Scenario,
}

impl SchemaFormat {
    /// The schema as pretty-printed JSON with a final newline.
    pub fn schema_json(self) -> String {
        match self {
            SchemaFormat::Spec => model_spec::spec_schema_json(),
            SchemaFormat::Propeller => model_spec::propeller_schema_json(),
            SchemaFormat::Scenario => verify::scenario::scenario_schema_json(),
        }
    }
}

/// Arguments of `fathom schema`.
#[derive(clap::Args, Debug)]
pub struct SchemaArgs {
    /// Which format's schema to print.
    #[arg(value_enum)]
    pub format: SchemaFormat,
    /// Write the schema to this file instead of standard output.
    #[arg(short, long)]
    pub out: Option<PathBuf>,
}

/// Run `fathom schema`: the schema as data on standard output, or written to `--out`.
pub fn run(args: SchemaArgs) -> Result<Report, CliError> {
    let text = args.format.schema_json();
    match &args.out {
        Some(path) => {
            crate::output::check_output_file(path).map_err(CliError)?;
            std::fs::write(path, &text).map_err(|e| {
                CliError(format!("{}: cannot write the schema: {e}", path.display()))
            })?;
            Ok(Report::text(format!("wrote {}\n", path.display())))
        }
        None => Ok(Report {
            data: Some(text),
            ..Report::default()
        }),
    }
}
