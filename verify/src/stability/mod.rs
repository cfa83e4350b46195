//! Closed-loop linearization and eigenvalue checks (issue #5).
//!
//! The closed loop of a scenario's controller and a vehicle is one autonomous system
//! Ẋ = F(X), X = [x (plant, ns); z (controller continuous states)], at an operating point
//! ([`OperatingPoint`]: constant η_d, zero reference derivatives, a constant body-frame
//! disturbance d₀, the fixed-speed thrusters' speeds):
//!
//! controller (the generic law of [`crate::control`]) → τ_C → inverse allocation
//! T_free = B[C,free]⁻¹ (τ_C − τ_fix,C) (or the QP's map for its active set at the trim,
//! [`qp`]) → thrust inversion n_k = n(T_k, V_a,k(x)) → plant ẋ = f(x, n) + [0; M⁻¹ d₀].
//! [`margin`]: the saturation margins at the trim.
//!
//! Its Jacobian A = ∂F/∂X is exact ([`ClosedLoop::jacobian`]): the plant's generated
//! Jacobians (`dfdx`, `dfdn`), the model terms the law reads (M_θ, Λ, τ_fix, the acceleration
//! map P, p₀ + P d₀) lifted to forward-mode dual numbers from their generated Jacobians, the
//! law itself differentiated by dual numbers, and the implicit-function derivative of the
//! thrust inversion ∂n/∂T = 1/(∂T/∂n), ∂n/∂V_a = −(∂T/∂V_a)/(∂T/∂n).
//!
//! [`ClosedLoop::trim`] finds the steady motion (Newton), [`analyse`] computes the eigenvalues
//! (nalgebra's Schur form; [`eigen::eigenvalues_faer`] cross-checks) and matches them to the
//! designed spectrum ([`spectrum`]: the roots of s² + k_d s + k_p per controlled DOF, Eq. 17/25;
//! −1/τ_d per controlled DOF for the α-UDE, Eq. 26; the uncontrolled surge mode and the free x
//! integrator; −1/T_m per thruster with a motor lag, [`actuator`]). Every eigenvalue is judged except the free integrators proven from A's columns
//! ([`judged`]); repeated designed roots are matched as clusters ([`cluster`]). [`discrete`] is the sampled loop's one-step map; [`sweep`] the operating-point
//! grid and the Monte Carlo over plant-parameter uncertainty.

pub mod actuator;
pub mod analysis;
pub mod closed_loop;
pub mod cluster;
pub mod discrete;
pub mod eigen;
pub mod judged;
pub mod margin;
pub mod operating;
pub mod params;
pub mod qp;
pub mod report;
pub mod spectrum;
pub mod sweep;

pub use analysis::{analyse, Analysis, Criteria};
pub use closed_loop::{ClosedLoop, Trim};
pub use operating::OperatingPoint;
pub use spectrum::{Mode, ModeKind};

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
    /// The eigenvalue iteration did not converge.
    #[error("eigenvalues: {0}")]
    Eigen(String),
}
