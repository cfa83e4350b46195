//! Fathom's JIT: the register tapes of `codegen::tape` compiled to native code with
//! [Cranelift](https://cranelift.dev), as a [`fathom_plant::Plant`] ([`JitPlant`]).
//!
//! It is the engine for specs that were not compiled into the `generated` crate (the `fathom`
//! CLI's default backend for them, `--backend jit`); `--backend interpreter` keeps the tape
//! interpreter (`codegen::interp`). The invariant: every compiled function is bit-identical to
//! [`codegen::Tape::try_eval`] on the same tape (same IEEE operations in the same order,
//! no FMA contraction, the same `f64::sin`/`cos`/`sin_cos`/`atan2`), checked on random inputs
//! and edge cases for every function of every shipped spec (`jit/src/plant/tests.rs`).
//!
//! - the tapes are [`codegen::ParamTapes`] (re-exported here): the model
//!   parameters as inputs (one compilation serves every parameter value), parameter-only
//!   subexpressions hoisted out of the per-call tapes; the interpreter evaluates the same.
//! - [`compile`]: one tape → one Cranelift function (registers as SSA values).
//! - [`plant`]: [`JitPlant`], the spec's interpreter plus the machine code of its tapes,
//!   shared by every plant of the spec.
//!
//! This crate is apart from `codegen` because `codegen` is a build-dependency of `generated`:
//! Cranelift would otherwise be built a second time for that build script.

#![deny(missing_docs)]

pub mod compile;
pub mod plant;

pub use codegen::ParamTapes;
pub use compile::JitError;
pub use plant::{BuildTime, JitPlant};
