//! Integration tests live in `tests/`.

pub mod nalgebra_testbed;
pub mod reference;
