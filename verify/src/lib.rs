//! Fathom's verification layer: closed-loop simulation, controllers, metrics, closed-loop
//! linearization and eigenvalue checks, QP thrust allocation, plots, and the `fathom`
//! command-line tool.
//!
//! Every module of this crate is private; its API is what this file re-exports. A module
//! that is a unit of the API is public and re-exports its own curated items (its submodules
//! stay private); the single-purpose ones are re-exported at the crate root.
//!
//! Conventions everywhere: SI units, body frame x forward / y starboard / z down, states
//! x = [η; ν] (η inertial positions and Euler angles, ν body velocities) over the spec's
//! modelled DOFs in Fossen's order, thrusters in spec order, SNAME parameter names.
//!
//! # Vehicle models and backends
//! A model is a [`VehicleModel`] (the `fathom-plant` [`Plant`] trait), compiled code from the
//! `generated` crate or the interpreter over the same expression graph: [`load_model`],
//! [`model_on`], [`Backend`].
//!
//! # Scenarios
//! [`scenario`]: scenario files (references, disturbances, controllers, allocation), loaded
//! with located errors ([`scenario::load`]).
//!
//! # Simulation
//! [`sim`]: the one closed loop (`sim::step`), fixed-step RK4, [`sim::simulate`] and
//! [`sim::simulate_all`] into a [`sim::SimLog`], and Monte Carlo studies over perturbed
//! plants with shards and their merge ([`sim::run_study`], [`sim::merge`]).
//!
//! # Controllers
//! [`control`]: the controller extension point ([`control::ControlLaw`],
//! [`control::Controller`]), feedback linearization and the α-UDE, their registry.
//!
//! # Thrust inversion and allocation
//! [`invert_thrust`]: the propeller speed for a demanded thrust. [`allocation`]: the inverse
//! allocator (Eq. 8 inverted), the QP allocator (clarabel), thrust limits, the attainable set.
//!
//! # Stability
//! [`stability`]: trim, the exact closed-loop Jacobian, eigenvalues judged against the
//! designed spectrum, the sampled loop, sweeps, Monte Carlo, saturation margins.
//!
//! # Metrics
//! [`metrics`]: the paper's performance indices J_z, J_θ, J_E and E_total (Eqs. 32–33).
//!
//! # Plots
//! [`plots`]: SVG figures (the paper's Figs. 4–7, pole maps, histograms).
//!
//! # Verdicts and output
//! [`Verdict`] and [`Exit`]: the pass/fail of every check and the exit codes; [`output`]: the
//! CSV time series of a log and the one number formatter.
//!
//! # Command line
//! [`fathom`]: the `fathom` tool, run on a command line (the binary is `fathom(args_os())`).

#![warn(missing_docs)]
// Public items' docs link the private helpers, constants and modules they rest on: those
// links resolve in the developers' docs (`cargo doc --document-private-items`), and in the
// public docs they render as plain names.
#![allow(rustdoc::private_intra_doc_links)]

pub mod allocation;
mod backend;
mod cli;
pub mod control;
mod inversion;
pub mod metrics;
mod model;
pub mod output;
pub mod plots;
mod scalar;
pub mod scenario;
pub mod sim;
pub mod stability;
mod verdict;

// Vehicle models and backends.
pub use backend::{
    backend_for, compiled_for, interpreted, is_compiled, jitted, load_model, load_model_on,
    model_on, resolve as resolve_backend, Backend, BackendError,
};
pub use model::{Plant, PlantError, PlantExt, VehicleModel};

// Scalars of the generic closed loop (f64 and forward-mode dual numbers).
pub use scalar::{Dual, Scalar};

// Thrust inversion.
pub use inversion::{
    invert, invert_bracketed, invert_predicted, invert_thrust, saturated_speed, InversionError,
    Inverted, Previous, DEFAULT_MAX_SPEED, FAST_NEWTON_STEPS, THRUST_TOL,
};

// Verdicts and exit codes.
pub use verdict::{Exit, Verdict};

// Command line.
pub use cli::fathom;
