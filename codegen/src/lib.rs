//! Fathom's symbolic core and code generator.
//!
//! Data flows one way: validated [`model_spec::Model`] → [`vehicle`] (the equations as an
//! expression graph) → [`emit`] (formatted Rust) or [`interp`] (numeric evaluation of the
//! same graph).

#![warn(missing_docs)]

pub mod build;
pub mod emit;
pub mod expr;
pub mod fingerprint;
pub mod interp;
pub mod tape;
pub mod vehicle;
