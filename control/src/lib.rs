//! Fathom's control laws: the code a vehicle computer embeds and the code Fathom verifies.
//!
//! `#![no_std]` (with `alloc` for the controllers' names and tables, built once; the laws'
//! evaluation allocates nothing), generic over the scalar ([`Scalar`]: `f64` on the vehicle,
//! forward-mode [`Dual`] numbers in Fathom's exact linearization), with no dependency but
//! `fathom-plant` (the generated models' interface) and `libm`.
//!
//! - [`ControlLaw`], [`ControllerInfo`] and their object-safe face [`Controller`]: the
//!   controller extension point. Feedback linearization ([`FeedbackLinearization`], Eq.
//!   15–16) and the α-filter UDE ([`AlphaUde`], Eq. 18–24), both on the exact partial
//!   feedback linearization ([`Structure`], [`ModelTerms`]); the PID family ([`Pid`]: PID,
//!   PD with restoring compensation, nonlinear PID) and sliding-mode control with a boundary
//!   layer ([`SlidingMode`]).
//! - [`DesignedPole`], [`ModeKind`], [`pd_roots`]: the error dynamics each law is designed
//!   for, which Fathom's stability check compares with the closed loop's eigenvalues;
//!   [`DesignModel`]: the vehicle linearized at the operating point, which the PID family's
//!   design reads.
//! - [`invert_thrust`] and its relatives: the propeller speed for a demanded thrust, for every
//!   thrust model (through the generated T(n, V_a) and ∂T/∂n).
//! - [`allocation`]: Eq. 8 inverted ([`allocation::InverseMap`], B⁻¹ by LU without `std`) and
//!   the types every allocator shares.
//! - [`Autopilot`]: a law with its model, inverse allocation and thrust inversion, the step a
//!   vehicle computer runs (measured state and reference in, propeller speeds out, no heap on
//!   the step), the simulator's zero-order-hold control step operation for operation.
//!
//! Conventions: SI units, body frame x forward / y starboard / z down, states x = [η; ν] over
//! the spec's modelled DOFs in Fossen's order, thrusters in spec order, SNAME names.
//!
//! Features: `std` (default) takes sin and cos from the platform's math library, as the
//! `std` build of the generated models does; without it they come from `libm`. Every other
//! operation is IEEE arithmetic and the same in both.

#![no_std]
#![deny(missing_docs)]
#![allow(rustdoc::private_intra_doc_links)]

extern crate alloc;
#[cfg(feature = "std")]
extern crate std;

pub mod allocation;
mod autopilot;
mod design;
mod fl;
mod gains;
mod inversion;
mod law;
mod math;
mod pfl;
mod pid;
mod poles;
mod scalar;
mod smc;
mod ude;

pub use autopilot::{inverse_allocation, Autopilot, AutopilotError, Reference};
pub use design::{polynomial_roots, Axis, DesignModel};
pub use fl::{FeedbackLinearization, FlConfig};
pub use gains::Gains;
pub use inversion::{
    command_speed, invert, invert_bracketed, invert_predicted, invert_thrust, saturated_speed,
    speed_cap, thruster_of, Commanded, InversionError, Inverted, Previous, DEFAULT_MAX_SPEED,
    FAST_NEWTON_STEPS, THRUST_TOL,
};
pub use law::{
    controlled_state_names, Achieved, ControlError, ControlLaw, Controller, ControllerInfo,
    Eigenvalues, LawInput, LawOutput, LawScalar,
};
pub use pfl::{kinematics_inverse, ModelTerms, Structure, Uncontrolled, MAX_DOF};
pub use pid::{Feedforward, Frame, Pid, PidConfig, PidGains, SATURATED_FORCE};
pub use poles::{assign, filtered_axis_matrix, pd_roots, DesignedPole, ModeKind};
pub use scalar::{solve_in_place, Dual, Lu, Scalar};
pub use smc::{SlidingGains, SlidingMode, SmcConfig};
pub use ude::{AccelRealization, AlphaFilter, AlphaUde, AntiWindup, UdeConfig};

/// The model interface the laws read (re-exported from `fathom-plant`).
pub use fathom_plant::Plant;
