//! `fathom schema FORMAT [-o FILE]`: print the JSON Schema (draft-07) of one of Fathom's
//! input formats, derived from the parser's own types so that it cannot drift from what is
//! accepted. `spec` is the vehicle spec format ([`model_spec::spec_schema`]), `propeller` a
//! propeller file ([`model_spec::propeller_schema`]).
//!
//! The committed copies live in `docs/schema/` and are referenced from the shipped TOML
//! files with taplo's `#:schema ../docs/schema/spec.schema.json` first line. After a format
//! change, bless them with `cargo run --release -p verify -- schema spec -o
//! docs/schema/spec.schema.json` and `… schema propeller -o docs/schema/propeller.schema.json`
//! (a test compares the committed files with this output).
//!
//! Exit code 0, or 2 if the output file cannot be written.

use std::io::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

/// The formats that have a schema. Adding one is one variant here and one arm in
/// [`SchemaFormat::schema_json`].
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum SchemaFormat {
    /// The vehicle spec (TOML), `docs/schema/spec.schema.json`.
    Spec,
    /// A propeller file (TOML), `docs/schema/propeller.schema.json`.
    Propeller,
}

impl SchemaFormat {
    /// The schema as pretty-printed JSON with a final newline.
    pub fn schema_json(self) -> String {
        match self {
            SchemaFormat::Spec => model_spec::spec_schema_json(),
            SchemaFormat::Propeller => model_spec::propeller_schema_json(),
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

/// Run `fathom schema`.
pub fn run(args: SchemaArgs) -> ExitCode {
    let text = args.format.schema_json();
    match &args.out {
        Some(path) => {
            if let Err(e) = std::fs::write(path, &text) {
                eprintln!("error: {}: cannot write the schema: {e}", path.display());
                return ExitCode::from(super::EXIT_BAD_INPUT);
            }
            ExitCode::SUCCESS
        }
        None => {
            let mut out = std::io::stdout().lock();
            match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
                // A closed pipe (`fathom schema spec | head`) ends the program quietly.
                Ok(()) => ExitCode::SUCCESS,
                Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => ExitCode::SUCCESS,
                Err(e) => {
                    eprintln!("error: writing the schema: {e}");
                    ExitCode::from(super::EXIT_BAD_INPUT)
                }
            }
        }
    }
}
