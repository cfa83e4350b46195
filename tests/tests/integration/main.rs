//! Fathom's workspace integration tests, as one test binary: one module per area (a test's
//! name is `<module>::<test>`, e.g. `cargo test --release -p fathom-tests --test integration
//! spec_fuzz::`), and `common`, the helpers they share.

// Index loops mirror the matrix formulas the tests check.
#![allow(clippy::needless_range_loop)]

mod common;
mod spec_fuzz_entry;

mod allocation_model;
mod compiled_vs_interpreter;
mod control_alpha_ude;
mod control_anti_windup;
mod control_dual;
mod control_fl;
mod doc_links;
mod inversion_predicted;
mod inversion_roundtrip;
mod merge_fuzz;
mod motor_lag;
mod nalgebra_reference;
mod plant_interface;
mod sim_backends;
mod sim_paper;
mod sim_scenario;
mod spec_cli;
mod spec_errors;
mod spec_fuzz;
mod spec_schema;
mod spec_testbed;
mod stability_linearization;
mod stability_monte_carlo;
mod stability_verdicts;
mod thrust_models;
