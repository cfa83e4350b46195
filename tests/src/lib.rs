//! Integration tests live in `tests/`.

pub mod compose;
pub mod nalgebra_testbed;
pub mod reference;
