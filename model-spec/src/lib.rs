//! Fathom's vehicle spec format (TOML) and its physical validation.
//!
//! [`load`] reads a spec file, resolves propeller files relative to it, validates it and
//! returns a [`Model`]; [`parse_str`] does the same for text in memory. Every failure is a
//! [`SpecError`] naming the file, the 1-based line and column, the dotted key path and what
//! was expected, with an [`ErrorKind`] per rule. No input, whatever its bytes, makes these
//! functions panic. [`warnings()`] lists non-fatal findings about a valid model.
//!
//! The format is documented field by field in [`mod@format`].
//!
//! The modules are private and their API is re-exported here, except two namespaces: the
//! doc module [`mod@format`] and [`limits`], the size limits the format documents (by their
//! path, `model_spec::limits::…`).
//!
//! ```
//! let spec = concat!(env!("CARGO_MANIFEST_DIR"), "/../specs/testbed_auv.toml");
//! let model = model_spec::load(std::path::Path::new(spec)).unwrap();
//! let m = model.mass_matrix();
//! assert!((m[(0, 0)] - 84.118).abs() < 1e-9); // Eq. 4: m − X_udot
//! ```

#![deny(missing_docs)]
// Public items' docs link the private helpers, constants and modules they rest on: those
// links resolve in the developers' docs (`cargo doc --document-private-items`), and in the
// public docs they render as plain names.
#![allow(rustdoc::private_intra_doc_links)]

mod coefficients;
mod derived;
mod error;
mod fields;
pub mod format;
mod input;
pub mod limits;
mod locate;
mod model;
mod names;
mod parse;
mod propeller;
mod raw;
mod raw_values;
/// The DOF names of the formats (`dofs` here, `controlled` and per-DOF tables in a scenario),
/// for their JSON Schemas.
pub use raw::DofName;
mod schema;
mod thrust;
mod validate;
mod warnings;

pub use coefficients::{parse_added_mass_key, parse_damping_key, DampingKey};
pub use error::{write_located, ErrorKind, SpecError};
pub use input::{read_input_file, read_input_file_limited, MAX_INPUT_BYTES};
pub use model::*;
pub use names::check_identifier;
pub use propeller::parse_propeller_str;
pub use schema::{propeller_schema, propeller_schema_json, spec_schema, spec_schema_json};
pub use thrust::{extended, poly};
pub use validate::{
    ADDED_MASS_SYMMETRIZE_TOLERANCE, SYMMETRY_TOLERANCE, UNIT_VECTOR_TOLERANCE, ZERO_ROW_TOLERANCE,
};
pub use warnings::{notes, warnings, WEIGHT_MISMATCH};

use error::Source;
use std::path::Path;

/// Read, resolve and validate the spec at `path`. Propeller files are resolved relative to
/// the spec's directory. The returned model's `source` is `Some(path)`.
pub fn load(path: &Path) -> Result<Model, SpecError> {
    load_noted(path).map(|(m, _)| m)
}

/// [`load`], and what validation changed in the spec's values (an added-mass pair
/// symmetrized within [`ADDED_MASS_SYMMETRIZE_TOLERANCE`]), one sentence each: the notes
/// `fathom check` adds to those of [`notes()`].
pub fn load_noted(path: &Path) -> Result<(Model, Vec<String>), SpecError> {
    let text = read_input_file(path, "spec")?;
    let (mut model, notes) = parse_str_noted(&text, path)?;
    model.source = Some(path.to_path_buf());
    Ok((model, notes))
}

/// Parse and validate spec text. `file` names the text in error messages and its directory
/// is the base for `propeller_file` references (the current directory if it has none). The
/// returned model's `source` is `None`.
pub fn parse_str(source: &str, file: &Path) -> Result<Model, SpecError> {
    parse_str_noted(source, file).map(|(m, _)| m)
}

/// [`parse_str`], and what validation changed (see [`load_noted`]).
pub fn parse_str_noted(source: &str, file: &Path) -> Result<(Model, Vec<String>), SpecError> {
    let src = Source::new(source, file);
    let raw: raw::RawSpec = parse::deserialize(&src)?;
    let base_dir = file.parent().unwrap_or(Path::new(""));
    let mut notes = Vec::new();
    let model = validate::build(&raw, &src, base_dir, &mut notes)?;
    Ok((model, notes))
}
