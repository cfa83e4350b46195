//! Fathom's verification layer: simulation, controllers, metrics, closed-loop linearization,
//! QP thrust allocation, plots, and the `fathom` command-line tool (`src/main.rs`, `src/cli/`).

pub mod allocation;
pub mod backend;
pub mod cli;
pub mod control;
pub mod inversion;
pub mod metrics;
pub mod model;
pub mod plots;
pub mod scalar;
pub mod scenario;
pub mod sim;
pub mod output {
    pub mod csv;
    pub mod fmt;
}
pub mod stability;
pub mod verdict;
