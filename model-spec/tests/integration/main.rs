//! The model-spec crate's integration tests, as one test binary: one module per area (a
//! test's name is `<module>::<test>`).

mod formats;
mod limits_and_warnings;
mod no_panic;
