//! Integration tests live in `tests/`.

#![deny(missing_docs)]

pub mod compose;
pub mod nalgebra_testbed;
pub mod reference;
