//! Thrust allocation: from a demanded generalized force τ_d (body frame, N and N·m, one entry
//! per modelled DOF in spec order) to thruster thrusts T (N, one per thruster in spec order),
//! with τ = B T (B the thruster configuration matrix, Eq. 8 for the testbed).
//!
//! - [`Allocator`]: the constrained QP, solved with clarabel,
//!   min ½ Tᵀ W T + ½ sᵀ Q s  s.t.  B_free T + s = τ_d − τ_fixed,  T_min ≤ T ≤ T_max.
//! - [`InverseAllocator`]: the closed form T = B⁻¹(τ_d − τ_fixed) for a square invertible B
//!   (the paper's Eq. 8 inverted for the testbed's vertical pair), clipped to the limits.
//! - [`thrust_limits`] / [`limits_for_model`]: T_min(V_a), T_max(V_a) of a speed-limited
//!   thruster at its current axial inflow.
//! - [`dof_extents`], [`attainable_fraction`], [`condition_number`]: per-DOF extents, the attainable fraction of a box and the condition
//!   number of B (used by `fathom allocate --attainable`); [`AttainableSet`]
//!   gathers them.
//! - [`ActiveSetMap`]: the QP's solution map for a fixed active set (linear in τ_d, generic
//!   over the scalar): what the closed-loop linearization differentiates.
//! - [`Problem`]: one allocation's inputs on a model (inflows, fixed-speed thrusters, limits);
//!   [`Requirement`] / [`check_requirements`]: per-DOF attainability requirements as data.
//!
//! Both allocators return the same [`Allocation`] and take the same per-solve inputs, so a
//! simulator can switch between them (`allocation = "qp" | "inverse"`).

pub(crate) mod active_set;
pub(crate) mod attainable;
mod inverse;
mod limits;
mod problem;
mod qp;
mod requirements;

pub use active_set::{identify, ActiveSet, ActiveSetMap, Bound, Identified, QpConfig};
pub use attainable::{
    attainable_fraction, bounding_box, condition_number, dof_extents, is_attainable, AttainableSet,
    Extent, Fraction,
};
pub use fathom_control::allocation::{
    AllocError, AllocStatus, Allocation, InverseMap, Layout, Saturation, ThrusterRole,
};
pub use inverse::InverseAllocator;
pub use limits::{
    limits_for_model, model_limits, speed_limits, thrust_limits, LimitNodes, LimitTable,
    LIMIT_SAMPLES, TABLE_STEP,
};
pub use problem::Problem;
pub use qp::{qp_config, Allocator, QpSettings, Shortfall, DEFAULT_SLACK_WEIGHT_RATIO};
pub use requirements::{check_requirements, Requirement, RequirementCheck};
