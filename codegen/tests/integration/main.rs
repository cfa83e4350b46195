//! The codegen crate's integration tests, as one test binary: one module per area (a test's
//! name is `<module>::<test>`, e.g. `cargo test --release -p codegen --test integration
//! golden::`).

/// Helpers of several modules: the pendulum test model and compiling emitted code with rustc.
mod support {
    #[allow(dead_code)]
    pub mod pendulum;
    pub mod rustc;
}

mod emit_errors;
mod emit_fma;
mod emit_pendulum;
mod emit_random;
mod expr_count;
mod expr_diff;
mod expr_piecewise;
mod expr_simplify;
mod expr_support;
mod expr_tape;
mod expr_trig_rules;
mod generate_specs;
mod golden;
mod interp_sharing;
mod motor_lag;
mod vehicle_equations;
