//! Integration tests live in `tests/`.

#![deny(missing_docs)]

/// The README's Rust examples, compiled as doctests (`no_run`: they read the shipped files
/// from the repository root, and the tests above check what they compute).
#[cfg(doctest)]
#[doc = include_str!("../../README.md")]
pub struct ReadmeExamples;

pub mod compose;
pub mod nalgebra_testbed;
pub mod reference;
