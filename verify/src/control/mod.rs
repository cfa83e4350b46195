//! Controllers behind one extension point: feedback linearization (FL, Eq. 15–16, [`fl`])
//! and the α-filter UDE (Eq. 18–24, [`ude`]), both on top of the exact partial feedback
//! linearization of [`pfl`].
//!
//! A controller is one file that implements [`ControlLaw`]: its scenario configuration
//! (built from its `[[controller]]` table by the function its [`registry`] line names), its
//! continuous-state and memory counts and names, its law generic over
//! [`crate::scalar::Scalar`], and its designed poles. The blanket impl turns every
//! [`ControlLaw`] into the object-safe [`Controller`] the simulator and the linearization hold
//! (`Box<dyn Controller>`); they call the law through [`LawScalar::evaluate`], which picks the
//! instantiation for their scalar (`f64`, or the dual widths 0/8/16/32/64 of the
//! linearization). Adding a controller is one new file plus one line in
//! [`registry::CONTROLLERS`]. Nothing allocates per call.
//!
//! A controller sees: positions η and inertial velocities η̇ = J(η)ν, the reference sample
//! (η_d, η̇_d, η̈_d), the model terms M_θ, Λ and the fixed-speed thrusters' force τ_fix, and —
//! when its acceleration realisation needs it — the plant's acceleration map
//! η̈ = P τ + p0 (P = J M⁻¹, p0 = J̇ν + J(ν̇|_{τ=0} + M⁻¹ d)). It returns the controlled rows
//! τ_C of the generalized force, the derivative of its continuous states and the disturbance
//! estimate.

pub mod fl;
pub mod pfl;
pub mod registry;
pub mod ude;

pub use fl::FeedbackLinearization;
pub use pfl::{ModelTerms, Structure, MAX_DOF};
pub use registry::{build, CONTROLLERS};
pub use ude::AlphaUde;

use crate::scalar::{Dual, Scalar};
use crate::stability::spectrum::DesignedPole;

/// Everything a control law reads at one evaluation (slices in the model's DOF order).
#[derive(Clone, Copy, Debug)]
pub struct LawInput<'a, S> {
    /// η, nd.
    pub eta: &'a [S],
    /// η̇ = J(η)ν, nd.
    pub eta_dot: &'a [S],
    /// η_d, η̇_d, η̈_d, nd each (entries of uncontrolled DOFs are ignored).
    pub eta_d: &'a [S],
    pub eta_d_dot: &'a [S],
    pub eta_d_ddot: &'a [S],
    pub terms: ModelTerms<'a, S>,
    /// Plant acceleration map η̈ = P τ_total + p0: P (nd×nd) and p0 (nd). Empty slices when the
    /// controller does not need it ([`Controller::needs_accel_map`]).
    pub accel_p: &'a [S],
    pub accel_p0: &'a [S],
}

/// What a control law returns.
#[derive(Clone, Copy, Debug)]
pub struct LawOutput<S> {
    /// Commanded generalized force on the controlled rows (nC, scenario order).
    pub tau_c: [S; MAX_DOF],
    /// Force the thrusters will produce on every row (nd), see [`pfl::Realized`].
    pub tau_total: [S; MAX_DOF],
    /// Imposed acceleration a (nd).
    pub a: [S; MAX_DOF],
    /// Commanded acceleration U (nC).
    pub u: [S; MAX_DOF],
    /// Disturbance estimate d̂ at acceleration level (nC; zeros for FL).
    pub d_hat: [S; MAX_DOF],
    /// Derivative of the continuous controller states (`n_states` entries).
    pub zdot: [S; 2 * MAX_DOF],
}

impl<S: Scalar> LawOutput<S> {
    pub(crate) fn from_realized(r: pfl::Realized<S>, u: [S; MAX_DOF], d_hat: [S; MAX_DOF]) -> Self {
        LawOutput {
            tau_c: r.tau_c,
            tau_total: r.tau_total,
            a: r.a,
            u,
            d_hat,
            zdot: [S::zero(); 2 * MAX_DOF],
        }
    }
}

/// A control law could not be evaluated.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ControlError {
    /// The uncontrolled-row system M_FF − K M_CF is singular.
    #[error("the uncontrolled rows of the control law are singular (M_FF - K M_CF)")]
    SingularUncontrolled,
    /// The exact acceleration loop of the α-UDE is singular.
    #[error("the α-UDE acceleration loop is singular")]
    SingularAccelerationLoop,
}

/// One controller: configuration, state layout, the law over any [`Scalar`], designed
/// poles. Implement this (not [`Controller`], which every `ControlLaw` gets for free).
pub trait ControlLaw: Send + Sync + std::fmt::Debug + 'static {
    /// Label (the scenario's `name`).
    fn name(&self) -> &str;
    /// The PFL structure.
    fn structure(&self) -> &Structure;
    /// Number of continuous controller states (integrated with the plant).
    fn n_states(&self) -> usize;
    /// Number of sampled memory entries (updated once per step by
    /// [`ControlLaw::update_memory`]; only the discrete-time view has them).
    fn n_memory(&self) -> usize;
    /// Does [`LawInput::accel_p`]/`accel_p0` have to be provided (at every evaluation)?
    fn needs_accel_map(&self) -> bool;
    /// Names of the `n_states` controller states, e.g. `xi_heave`, `v_pitch`, given the
    /// model's DOF names.
    fn state_names(&self, dof_names: &[String]) -> Vec<String>;
    /// Initial controller state and memory, from the initial inertial velocity η̇(0) (nd).
    fn init(&self, eta_dot0: &[f64], z: &mut [f64], mem: &mut [f64]);
    /// After a step: store what sampled realisations need (`plant_eta_ddot`: the plant's η̈,
    /// nd, at the evaluation just used).
    fn update_memory(&self, plant_eta_ddot: &[f64], mem: &mut [f64]);
    /// The eigenvalues the design puts on the controlled DOFs (1/s): every
    /// [`crate::stability::ModeKind::Designed`] pole (DOF by DOF, in `structure().controlled` order), then every
    /// [`crate::stability::ModeKind::Filter`] pole, one per controller state beyond the plant's. `dof_names`:
    /// the model's DOF names.
    fn designed_poles(&self, dof_names: &[String]) -> Vec<DesignedPole>;
    /// Evaluate the law at (inputs, z, mem). `continuous`: the continuous-time view, in which
    /// a sampled realisation is replaced by its dt → 0 limit (memory ignored).
    fn evaluate<S: Scalar>(
        &self,
        inp: &LawInput<'_, S>,
        z: &[S],
        mem: &[S],
        continuous: bool,
    ) -> Result<LawOutput<S>, ControlError>;
}

/// The object-safe face of a [`ControlLaw`] (blanket impl): the metadata, and the law
/// instantiated for every scalar the workspace uses. Call the law through
/// [`LawScalar::evaluate`] (generic code) rather than the `evaluate_*` methods.
pub trait Controller: Send + Sync + std::fmt::Debug {
    /// See [`ControlLaw::name`].
    fn name(&self) -> &str;
    /// See [`ControlLaw::structure`].
    fn structure(&self) -> &Structure;
    /// See [`ControlLaw::n_states`].
    fn n_states(&self) -> usize;
    /// See [`ControlLaw::n_memory`].
    fn n_memory(&self) -> usize;
    /// See [`ControlLaw::needs_accel_map`].
    fn needs_accel_map(&self) -> bool;
    /// See [`ControlLaw::state_names`].
    fn state_names(&self, dof_names: &[String]) -> Vec<String>;
    /// See [`ControlLaw::init`].
    fn init(&self, eta_dot0: &[f64], z: &mut [f64], mem: &mut [f64]);
    /// See [`ControlLaw::update_memory`].
    fn update_memory(&self, plant_eta_ddot: &[f64], mem: &mut [f64]);
    /// See [`ControlLaw::designed_poles`].
    fn designed_poles(&self, dof_names: &[String]) -> Vec<DesignedPole>;
    /// The law on `f64` (the simulator).
    fn evaluate_f64(
        &self,
        inp: &LawInput<'_, f64>,
        z: &[f64],
        mem: &[f64],
        continuous: bool,
    ) -> LawResult<f64>;
    /// The law on `Dual<0>` (plain values inside the linearization).
    fn evaluate_d0(
        &self,
        inp: &LawInput<'_, Dual<0>>,
        z: &[Dual<0>],
        mem: &[Dual<0>],
        continuous: bool,
    ) -> LawResult<Dual<0>>;
    /// The law on `Dual<8>`.
    fn evaluate_d8(
        &self,
        inp: &LawInput<'_, Dual<8>>,
        z: &[Dual<8>],
        mem: &[Dual<8>],
        continuous: bool,
    ) -> LawResult<Dual<8>>;
    /// The law on `Dual<16>`.
    fn evaluate_d16(
        &self,
        inp: &LawInput<'_, Dual<16>>,
        z: &[Dual<16>],
        mem: &[Dual<16>],
        continuous: bool,
    ) -> LawResult<Dual<16>>;
    /// The law on `Dual<32>`.
    fn evaluate_d32(
        &self,
        inp: &LawInput<'_, Dual<32>>,
        z: &[Dual<32>],
        mem: &[Dual<32>],
        continuous: bool,
    ) -> LawResult<Dual<32>>;
    /// The law on `Dual<64>`.
    fn evaluate_d64(
        &self,
        inp: &LawInput<'_, Dual<64>>,
        z: &[Dual<64>],
        mem: &[Dual<64>],
        continuous: bool,
    ) -> LawResult<Dual<64>>;
}

/// What a law evaluation returns.
pub type LawResult<S> = Result<LawOutput<S>, ControlError>;

impl<T: ControlLaw> Controller for T {
    fn name(&self) -> &str {
        ControlLaw::name(self)
    }
    fn structure(&self) -> &Structure {
        ControlLaw::structure(self)
    }
    fn n_states(&self) -> usize {
        ControlLaw::n_states(self)
    }
    fn n_memory(&self) -> usize {
        ControlLaw::n_memory(self)
    }
    fn needs_accel_map(&self) -> bool {
        ControlLaw::needs_accel_map(self)
    }
    fn state_names(&self, dof_names: &[String]) -> Vec<String> {
        ControlLaw::state_names(self, dof_names)
    }
    fn init(&self, eta_dot0: &[f64], z: &mut [f64], mem: &mut [f64]) {
        ControlLaw::init(self, eta_dot0, z, mem)
    }
    fn update_memory(&self, plant_eta_ddot: &[f64], mem: &mut [f64]) {
        ControlLaw::update_memory(self, plant_eta_ddot, mem)
    }
    fn designed_poles(&self, dof_names: &[String]) -> Vec<DesignedPole> {
        ControlLaw::designed_poles(self, dof_names)
    }
    fn evaluate_f64(
        &self,
        inp: &LawInput<'_, f64>,
        z: &[f64],
        mem: &[f64],
        continuous: bool,
    ) -> LawResult<f64> {
        ControlLaw::evaluate(self, inp, z, mem, continuous)
    }
    fn evaluate_d0(
        &self,
        inp: &LawInput<'_, Dual<0>>,
        z: &[Dual<0>],
        mem: &[Dual<0>],
        continuous: bool,
    ) -> LawResult<Dual<0>> {
        ControlLaw::evaluate(self, inp, z, mem, continuous)
    }
    fn evaluate_d8(
        &self,
        inp: &LawInput<'_, Dual<8>>,
        z: &[Dual<8>],
        mem: &[Dual<8>],
        continuous: bool,
    ) -> LawResult<Dual<8>> {
        ControlLaw::evaluate(self, inp, z, mem, continuous)
    }
    fn evaluate_d16(
        &self,
        inp: &LawInput<'_, Dual<16>>,
        z: &[Dual<16>],
        mem: &[Dual<16>],
        continuous: bool,
    ) -> LawResult<Dual<16>> {
        ControlLaw::evaluate(self, inp, z, mem, continuous)
    }
    fn evaluate_d32(
        &self,
        inp: &LawInput<'_, Dual<32>>,
        z: &[Dual<32>],
        mem: &[Dual<32>],
        continuous: bool,
    ) -> LawResult<Dual<32>> {
        ControlLaw::evaluate(self, inp, z, mem, continuous)
    }
    fn evaluate_d64(
        &self,
        inp: &LawInput<'_, Dual<64>>,
        z: &[Dual<64>],
        mem: &[Dual<64>],
        continuous: bool,
    ) -> LawResult<Dual<64>> {
        ControlLaw::evaluate(self, inp, z, mem, continuous)
    }
}

/// A scalar a `dyn Controller` can be evaluated on: dispatches to the matching
/// instantiation of the generic law.
pub trait LawScalar: Scalar {
    /// `ctrl`'s law on this scalar type.
    fn evaluate(
        ctrl: &dyn Controller,
        inp: &LawInput<'_, Self>,
        z: &[Self],
        mem: &[Self],
        continuous: bool,
    ) -> LawResult<Self>;
}

macro_rules! law_scalar {
    ($t:ty, $m:ident) => {
        impl LawScalar for $t {
            #[inline]
            fn evaluate(
                ctrl: &dyn Controller,
                inp: &LawInput<'_, Self>,
                z: &[Self],
                mem: &[Self],
                continuous: bool,
            ) -> LawResult<Self> {
                ctrl.$m(inp, z, mem, continuous)
            }
        }
    };
}
law_scalar!(f64, evaluate_f64);
law_scalar!(Dual<0>, evaluate_d0);
law_scalar!(Dual<8>, evaluate_d8);
law_scalar!(Dual<16>, evaluate_d16);
law_scalar!(Dual<32>, evaluate_d32);
law_scalar!(Dual<64>, evaluate_d64);

/// Names `xi_<dof>` for the controlled DOFs (the integral-like states of the UDE family).
pub fn controlled_state_names(prefix: &str, st: &Structure, dof_names: &[String]) -> Vec<String> {
    st.controlled
        .iter()
        .map(|&c| format!("{prefix}_{}", dof_names[c]))
        .collect()
}
