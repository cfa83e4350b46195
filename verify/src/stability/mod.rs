//! Closed-loop linearization and eigenvalue checks.
//!
//! The closed loop of a scenario's controller and a vehicle is one autonomous system
//! Ẋ = F(X), X = [x (plant, ns); z (controller continuous states)], at an operating point
//! ([`OperatingPoint`]: constant η_d, zero reference derivatives, a constant body-frame
//! disturbance d₀, the fixed-speed thrusters' speeds):
//!
//! controller (the generic law of [`crate::control`]) → τ_C → inverse allocation
//! T_free = B\[C,free\]⁻¹ (τ_C − τ_fix,C) (or the QP's map for its active set at the trim,
//! `qp.rs`) → thrust inversion n_k = n(T_k, V_a,k(x)) → plant ẋ = f(x, n) + [0; M⁻¹ d₀].
//! [`saturation_margins`]: the saturation margins at the trim.
//!
//! Its Jacobian A = ∂F/∂X is exact ([`ClosedLoop::jacobian`]): the plant's generated
//! Jacobians (`dfdx`, `dfdn`), the model terms the law reads (M_θ, Λ, τ_fix, the acceleration
//! map P, p₀ + P d₀) lifted to forward-mode dual numbers from their generated Jacobians, the
//! law itself differentiated by dual numbers, and the implicit-function derivative of the
//! thrust inversion ∂n/∂T = 1/(∂T/∂n), ∂n/∂V_a = −(∂T/∂V_a)/(∂T/∂n).
//!
//! [`ClosedLoop::trim`] finds the steady motion (Newton), [`analyse`] computes the eigenvalues
//! (nalgebra's Schur form; [`eigenvalues_faer`] cross-checks) and matches them to the
//! designed spectrum ([`DesignedPole`]: the roots of s² + k_d s + k_p per controlled DOF, Eq. 17/25;
//! −1/τ_d per controlled DOF for the α-UDE, Eq. 26; the uncontrolled surge mode and the free x
//! integrator; −1/T_m per thruster with a motor lag). Every eigenvalue is judged except the free integrators proven from A's columns
//! ([`free_integrators`]); repeated designed roots are matched as clusters ([`Cluster`]).
//! [`DiscreteView`] is the sampled loop's one-step map; [`grid`] the operating-point grid and
//! [`monte_carlo`] the samples of plant-parameter uncertainty. [`check_point`] and
//! [`check_study`] run the whole check of a scenario's controllers (the single-point
//! analysis with margins, or a sweep / Monte Carlo study) into typed results with verdicts.

pub(crate) mod actuator;
pub(crate) mod analysis;
pub(crate) mod check;
pub(crate) mod closed_loop;
pub(crate) mod cluster;
mod construct;
pub(crate) mod criterion;
pub(crate) mod design;
pub(crate) mod design_loop;
pub(crate) mod discrete;
pub(crate) mod eigen;
pub(crate) mod judged;
pub(crate) mod margin;
pub(crate) mod operating;
pub(crate) mod qp;
pub(crate) mod spectrum;
pub(crate) mod sweep;

pub use crate::uncertainty::{
    draws, perturbed_plant, uncertain_parameters, Group, SplitMix64, UncertainParameter,
    Uncertainty,
};
pub use actuator::actuator_poles;
pub use analysis::{analyse, designed_poles, Analysis, Criteria, DiscreteMode, DiscreteView};
pub use check::{
    abscissa_mode_text, check_point, check_study, worst_summary, ActiveSetAtTrim, CheckError,
    CheckInput, ControllerCheck, PointCheck, SampleInfo, Study, StudyCheck,
};
pub use closed_loop::{ClosedLoop, QpTrim, Trim};
pub use cluster::{Cluster, CLUSTER_RESOLUTION};
pub use criterion::{Criterion, Failure};
pub use design::design_model;
pub use design_loop::{
    analyse_law_loops, analyse_loops, ideal_actuator_model, without_motor_lag, DesignLoopCheck,
    Loops,
};
pub use eigen::{eigenvalues, eigenvalues_faer};
pub use judged::free_integrators;
pub use margin::{saturation_margins, Directed, DofMargin, SaturationMargin};
pub use operating::OperatingPoint;
pub use qp::{design_tolerance, BIAS_SAFETY};
pub use spectrum::{pd_roots, DesignedPole, Mode, ModeKind};
pub use sweep::{
    default_vars, grid, monte_carlo, run_cases, sample_case, sweep_names, sweep_var, worst, Case,
    CaseResult, CaseSummary, SweepVar, Worst, MAX_SWEEP_POINTS,
};

/// Why a stability analysis could not be carried out (bad input or an undefined
/// linearization; a failed verdict is not an error).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum StabilityError {
    /// The scenario or operating point does not fit the model.
    #[error("{0}")]
    Input(String),
    /// The trim (steady motion) could not be found.
    #[error("trim: {0}")]
    Trim(String),
    /// The closed loop could not be evaluated at some state.
    #[error("{0}")]
    Evaluation(String),
    /// The control step failed at some state (kept as the step's error, not formatted: the
    /// trim's line search and the margin search meet and discard thousands of them, where
    /// the thrust inversion has no solution).
    #[error("{0}")]
    Step(crate::sim::StepError),
    /// The eigenvalue iteration did not converge.
    #[error("eigenvalues: {0}")]
    Eigen(String),
}
