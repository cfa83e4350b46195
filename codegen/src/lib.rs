//! Fathom's symbolic core and code generator.
//!
//! Data flows one way: validated [`model_spec::Model`] → [`vehicle`] (the equations as an
//! expression [`Graph`]) → [`emit_file`] / [`emit_module`] (formatted Rust) or [`ParamTapes`]
//! (the same functions as register [`Tape`]s, parameters as inputs) → [`Interpreter`] (their
//! numeric evaluation); [`Builder`] runs the chain for a build script.
//!
//! The modules are private and their API is re-exported here, except two namespaces:
//! [`ops`], the exact `f64` semantics of the graph's operations (its names, `min`, `max`,
//! `abs`, …, mirror `f64`'s own and read best qualified), and [`vehicle`], the equations
//! of a vehicle and the catalogue of the functions generated from them, which the plant
//! trait and the JIT follow.

#![deny(missing_docs)]
// Public items' docs link the private helpers, constants and modules they rest on: those
// links resolve in the developers' docs (`cargo doc --document-private-items`), and in the
// public docs they render as plain names.
#![allow(rustdoc::private_intra_doc_links)]
// Index loops over 3- and 6-vectors and matrices read like the formulas they build (several
// arrays indexed by the same i, j).
#![allow(clippy::needless_range_loop)]

/// The build-script API (`codegen::build::Builder`, as `prost_build` is to `prost`): a
/// crate's `build.rs` runs it on its specs and includes the output. Its items are also
/// re-exported at the crate root.
pub mod build;
mod emit;
mod expr;
mod fingerprint;
mod interp;
mod param_tapes;
mod tape;
pub mod vehicle;

pub use build::{BuildError, Builder};
pub use emit::{
    bake_params, emit_file, emit_file_with, emit_module, emit_module_with, emitted_counts,
    emitted_counts_with, function_counts, Arg, EmitError, EmittedCounts, Function, Module, MulAdd,
    Param, ParamMode, Shape,
};
pub use expr::{
    dag_counts, ops, schedule, tree_counts, Graph, Id, LibmCounts, Node, OpCounts, Operands,
    Piecewise, PiecewiseError,
};
pub use fingerprint::fingerprint;
pub use interp::{InterpError, Interpreter, Plant, PlantError};
pub use param_tapes::{folded_tapes, ParamTapes};
pub use tape::{Op, Tape, TapeError};
