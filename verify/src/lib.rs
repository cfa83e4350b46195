//! Fathom's verification library: scenarios, closed-loop simulation, Monte Carlo studies over
//! an uncertainty model, closed-loop linearization and eigenvalue checks, QP thrust
//! allocation, saturation margins and the paper's metrics, as typed results. The `fathom`
//! command line (`fathom-cli`) formats them; a user's program can call them the same way.
//!
//! The controllers it verifies are `fathom-control`'s (re-exported as [`control`]), the very
//! code a vehicle computer embeds; this crate reads their scenario tables
//! ([`scenario::controllers`]) and runs them on `f64` and on dual numbers.
//!
//! Every module of this crate is private unless it is a unit of the API with its own curated
//! re-exports; the single-purpose ones are re-exported at the crate root.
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
//! with located errors ([`scenario::load`]); the controller registry
//! ([`scenario::controllers`]).
//!
//! # Simulation
//! [`sim`]: the one closed loop (`sim::step`), fixed-step RK4, [`sim::simulate`] and
//! [`sim::simulate_all`] into a [`sim::SimLog`], and Monte Carlo studies over perturbed
//! plants with shards and their merge ([`sim::run_study`], [`sim::merge`]).
//!
//! # Thrust allocation
//! [`allocation`]: the inverse allocator (Eq. 8 inverted, built here and applied by
//! `fathom-control`), the QP allocator (clarabel), thrust limits, the attainable set.
//!
//! # Stability
//! [`stability`]: trim, the exact closed-loop Jacobian, eigenvalues judged against the
//! designed spectrum, the sampled loop, sweeps, Monte Carlo, saturation margins.
//!
//! # Vehicle specs
//! [`model_check`]: the summary of a spec (M, M⁻¹, B, its rank, the bollard pull) that
//! `fathom check` prints.
//!
//! # Metrics
//! [`metrics`]: the paper's performance indices J_z, J_θ, J_E and E_total (Eqs. 32–33).
//!
//! # Verdicts and numbers
//! [`Verdict`] and [`Exit`]: the pass/fail of every check and the exit codes; [`fmt`]: the
//! one number formatter of every message and table.

#![deny(missing_docs)]
// Public items' docs link the private helpers, constants and modules they rest on: those
// links resolve in the developers' docs (`cargo doc --document-private-items`), and in the
// public docs they render as plain names.
#![allow(rustdoc::private_intra_doc_links)]

pub mod allocation;
mod backend;
pub mod fmt;
mod indices;
pub mod metrics;
mod model;
pub mod model_check;
pub mod scenario;
pub mod sim;
pub mod stability;
pub mod uncertainty;
mod verdict;

/// The controllers (`fathom-control`): the laws, their scalar, the thrust inversion.
pub use fathom_control as control;

// Vehicle models and backends.
pub use backend::{
    backend_for, compiled_for, interpreted, is_compiled, jitted, load_model, load_model_on,
    model_on, resolve as resolve_backend, Backend, BackendError,
};
pub use model::{Plant, PlantError, PlantExt, VehicleModel};

// Scalars of the generic closed loop (f64 and forward-mode dual numbers).
pub use fathom_control::{Dual, Scalar};

// Thrust inversion.
pub use fathom_control::{
    invert, invert_bracketed, invert_predicted, invert_thrust, saturated_speed, speed_cap,
    InversionError, Inverted, Previous, DEFAULT_MAX_SPEED, FAST_NEWTON_STEPS, THRUST_TOL,
};

// Verdicts and exit codes.
pub use verdict::{Exit, Verdict};
