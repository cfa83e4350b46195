//! The JIT's integration tests, as one test binary: one module per area (a test's name is
//! `<module>::<test>`).

mod piecewise;
