//! Fathom's symbolic core and code generator.
//!
//! Data flows one way: validated [`model_spec::Model`] → [`vehicle`] (the equations as an
//! expression graph) → [`emit`] (formatted Rust) or [`param_tapes`] (the same functions as
//! register tapes, parameters as inputs) → [`interp`] (their numeric evaluation).

#![warn(missing_docs)]
// Public items' docs link the private helpers, constants and modules they rest on: those
// links resolve in the developers' docs (`cargo doc --document-private-items`), and in the
// public docs they render as plain names.
#![allow(rustdoc::private_intra_doc_links)]

pub mod build;
pub mod emit;
pub mod expr;
pub mod fingerprint;
pub mod interp;
pub mod param_tapes;
pub mod tape;
pub mod vehicle;
