//! Integration tests of the verification library: allocation, linearization through the QP,
//! saturation margins and the step-by-step indices, through its public API.

// Index loops mirror the matrix formulas the tests check.
#![allow(clippy::needless_range_loop)]

mod allocation_attainable;
mod allocation_inverse;
mod allocation_limits;
mod allocation_priority;
mod allocation_pseudo;
mod allocation_qp;
mod field_controllers;
mod qp_linearization;
mod saturation_margin;
mod sim_indices;
