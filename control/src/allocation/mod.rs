//! Thrust allocation on the vehicle: from a demanded generalized force τ_d (body frame, N and
//! N·m, one entry per modelled DOF in spec order) to thruster thrusts T (N, one per thruster
//! in spec order), with τ = B T (B the thruster configuration matrix, Eq. 8 for the testbed).
//!
//! - [`InverseMap`]: the closed form T_free = B[R, free]⁻¹ (τ_R − τ_fix,R) for a square
//!   invertible B restricted to the allocated rows, clipped to the limits; generic over the
//!   scalar for the linearization.
//! - [`lu_inverse`], [`mat_mul`]: the dense work of setting an allocation up (B_free⁻¹, the
//!   coupling K), without `std`.
//! - [`Allocation`], [`AllocError`], [`ThrusterRole`], [`Layout`]: what every allocator (this
//!   one and the verification library's QP) takes and returns.

mod inverse;
mod layout;
mod matrix;

pub use inverse::InverseMap;
pub use layout::{
    AllocError, AllocStatus, Allocation, Layout, Saturation, ThrusterRole, SATURATION_TOL,
};
pub use matrix::{lu_inverse, mat_mul};
