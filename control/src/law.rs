//! Controllers behind one extension point: feedback linearization (FL, Eq. 15–16, [`FeedbackLinearization`])
//! and the α-filter UDE (Eq. 18–24, [`AlphaUde`]), both on top of the exact partial feedback
//! linearization ([`Structure`], [`ModelTerms`]).
//!
//! A controller is one file with: its typed configuration; its metadata ([`ControllerInfo`]:
//! label, structure, continuous-state and memory counts and names, designed poles); and its
//! law generic over [`crate::Scalar`] ([`ControlLaw`]). (Reading its `[[controller]]` table
//! from a scenario is the verification library's: `verify::scenario`'s controller registry.) The
//! blanket impl turns every [`ControlLaw`] into the object-safe [`Controller`] the simulator and
//! the linearization hold (`Box<dyn Controller>`), which adds only the scalar dispatch; they
//! call the law through [`LawScalar::evaluate`], which picks the instantiation for their scalar
//! (`f64`, or the dual widths 0/8/16/24/32/64 of the linearization). Nothing allocates per
//! call.
//!
//! A controller sees: positions η and inertial velocities η̇ = J(η)ν, the reference sample
//! (η_d, η̇_d, η̈_d), the model terms M_θ, Λ and the fixed-speed thrusters' force τ_fix, and —
//! when its acceleration realisation needs it — the plant's acceleration map
//! η̈ = P τ + p0 (P = J M⁻¹, p0 = J̇ν + J(ν̇|_{τ=0} + M⁻¹ d)). It returns the controlled rows
//! τ_C of the generalized force, the derivative of its continuous states and the disturbance
//! estimate.

use crate::design::DesignModel;
use crate::pfl::{self, ModelTerms, Structure, MAX_DOF};
use crate::poles::DesignedPole;
use crate::scalar::{Dual, Scalar};
use alloc::format;
use alloc::string::String;
use alloc::vec::Vec;
use core::fmt;

/// An eigensolver: the eigenvalues (Re, Im) of the row-major n×n matrix `a`, empty when they
/// cannot be computed. A law whose designed error dynamics are a matrix rather than known
/// roots (the α-UDE with a filtered accelerometer) hands it that matrix; the caller supplies
/// the solver, so this crate carries none.
pub type Eigenvalues<'a> = &'a dyn Fn(&[f64], usize) -> Vec<(f64, f64)>;

/// Everything a control law reads at one evaluation (slices in the model's DOF order).
#[derive(Clone, Copy, Debug)]
pub struct LawInput<'a, S> {
    /// η, nd.
    pub eta: &'a [S],
    /// η̇ = J(η)ν, nd.
    pub eta_dot: &'a [S],
    /// η_d, η̇_d, η̈_d, nd each (entries of uncontrolled DOFs are ignored).
    pub eta_d: &'a [S],
    /// η̇_d, nd (see `eta_d`).
    pub eta_d_dot: &'a [S],
    /// η̈_d, nd (see `eta_d`).
    pub eta_d_ddot: &'a [S],
    /// The model terms the law is designed on (M_θ, Λ, τ_fix), at this state.
    pub terms: ModelTerms<'a, S>,
    /// Plant acceleration map η̈ = P τ_total + p0: P (nd×nd) and p0 (nd). Empty slices when the
    /// controller does not need it ([`ControllerInfo::needs_accel_map`]).
    pub accel_p: &'a [S],
    /// p0 = J̇ν + J(ν̇|_{τ=0} + M⁻¹ d), nd (empty with `accel_p`).
    pub accel_p0: &'a [S],
}

/// What a control law returns.
#[derive(Clone, Copy, Debug)]
pub struct LawOutput<S> {
    /// Commanded generalized force on the controlled rows (nC, scenario order).
    pub tau_c: [S; MAX_DOF],
    /// Force the thrusters will produce on every row (nd), τ = B T of the realised acceleration.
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
    /// Every entry zero (the buffer before the first evaluation).
    pub fn zero() -> Self {
        let z = [S::zero(); MAX_DOF];
        LawOutput {
            tau_c: z,
            tau_total: z,
            a: z,
            u: z,
            d_hat: z,
            zdot: [S::zero(); 2 * MAX_DOF],
        }
    }
    /// Every entry `v` (e.g. NaN: a poisoned buffer, to test that a law writes every entry).
    pub fn filled(v: S) -> Self {
        LawOutput {
            tau_c: [v; MAX_DOF],
            tau_total: [v; MAX_DOF],
            a: [v; MAX_DOF],
            u: [v; MAX_DOF],
            d_hat: [v; MAX_DOF],
            zdot: [v; 2 * MAX_DOF],
        }
    }

    /// `pfl`'s realization of `a_c` (nC) into `a`, `tau_c` and `tau_total`, in place
    /// ([`pfl::Pfl::realize`]).
    #[inline]
    pub(crate) fn realize(&mut self, pfl: &pfl::Pfl<'_, S>, a_c: &[S]) {
        pfl.realize(a_c, &mut self.a, &mut self.tau_c, &mut self.tau_total);
    }

    /// The commanded acceleration `a_c` (nC entries, `structure.controlled` order; m/s²,
    /// rad/s²) realized exactly through the partial feedback linearization of `structure` on
    /// the model `terms`: writes `a` (the imposed acceleration of every DOF), `tau_c` (the
    /// controlled rows of τ, N and N·m) and `tau_total` (τ = B T on every row). What FL and the
    /// α-UDE do with their U; a law of your own computes its a_c and calls this. Errors when
    /// the uncontrolled-row system M_FF − K M_CF is singular.
    pub fn realize_acceleration(
        &mut self,
        structure: &Structure,
        terms: &ModelTerms<'_, S>,
        a_c: &[S],
    ) -> Result<(), ControlError> {
        let mut lhs = crate::scalar::Lu::new();
        let pfl =
            pfl::Pfl::new(structure, terms, &mut lhs).ok_or(ControlError::SingularUncontrolled)?;
        self.realize(&pfl, a_c);
        Ok(())
    }
}

/// A control law could not be evaluated.
#[derive(Clone, Debug, PartialEq)]
pub enum ControlError {
    /// The uncontrolled-row system M_FF − K M_CF is singular.
    SingularUncontrolled,
    /// The exact acceleration loop of the α-UDE is singular.
    SingularAccelerationLoop,
}

impl fmt::Display for ControlError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            ControlError::SingularUncontrolled => {
                "the uncontrolled rows of the control law are singular (M_FF - K M_CF)"
            }
            ControlError::SingularAccelerationLoop => "the α-UDE acceleration loop is singular",
        })
    }
}

impl core::error::Error for ControlError {}

/// What every controller tells about itself, whatever the scalar: label, structure, state
/// layout, designed poles. Object-safe; the supertrait of both [`ControlLaw`] (implemented by
/// each controller) and [`Controller`] (the face the simulator and the linearization hold).
pub trait ControllerInfo: Send + Sync + core::fmt::Debug {
    /// Label (the scenario's `name`).
    fn name(&self) -> &str;
    /// The PFL structure.
    fn structure(&self) -> &Structure;
    /// Number of continuous controller states (integrated with the plant). Default: none.
    fn n_states(&self) -> usize {
        0
    }
    /// Number of sampled memory entries (updated once per step by
    /// [`ControllerInfo::update_memory`]; only the discrete-time view has them). Default:
    /// none.
    fn n_memory(&self) -> usize {
        0
    }
    /// Does [`LawInput::accel_p`]/`accel_p0` have to be provided (at every evaluation)?
    /// Default: no.
    fn needs_accel_map(&self) -> bool {
        false
    }
    /// Does [`ModelTerms::restoring`] have to be provided (at every evaluation)? Default: no.
    fn needs_restoring(&self) -> bool {
        false
    }
    /// Does [`ModelTerms::j_inv`] have to be provided (at every evaluation)? Default: no.
    fn needs_kinematics(&self) -> bool {
        false
    }
    /// Does the law want the generalized force the thrusters actually achieve after
    /// allocation, limits and thrust inversion ([`ControlLaw::achieved`])? Default: no.
    fn uses_achieved_force(&self) -> bool {
        false
    }
    /// Names of the `n_states` controller states, e.g. `xi_heave`, `v_pitch`, given the
    /// model's DOF names. Default: none (a law without states).
    fn state_names(&self, _dof_names: &[String]) -> Vec<String> {
        Vec::new()
    }
    /// Initial controller state and memory, from the initial inertial velocity η̇(0) (nd).
    /// Default: nothing (a law without states and memory).
    fn init(&self, _eta_dot0: &[f64], _z: &mut [f64], _mem: &mut [f64]) {}
    /// A first guess of the controller states z at a trim where the vehicle rests at its
    /// reference: `restoring` = g(η_d) and `hold` = g(η_d) − d₀, the generalized force (nd, N
    /// and N·m) the thrusters must produce there (d₀ the constant disturbance). Fathom's trim
    /// starts its Newton iteration from it. Default: leave z at zero (right for a law whose
    /// states are zero at rest; an integrator that carries the steady force is not).
    fn trim_guess(&self, _restoring: &[f64], _hold: &[f64], _z: &mut [f64]) {}
    /// After a step: store what sampled realisations need (`plant_eta_ddot`: the plant's η̈,
    /// nd, at the evaluation just used). Default: nothing.
    fn update_memory(&self, _plant_eta_ddot: &[f64], _mem: &mut [f64]) {}
    /// The eigenvalues the design puts on the controlled DOFs (1/s): every
    /// [`crate::ModeKind::Designed`] pole (DOF by DOF, in `structure().controlled` order),
    /// then every [`crate::ModeKind::Filter`] pole, one per controller state beyond the
    /// plant's. `dof_names`: the model's DOF names; `eigenvalues`: the eigensolver for a law
    /// whose design is a matrix; `design`: the vehicle linearized at the operating point, for
    /// a law whose poles depend on the plant (the PID family; FL, the α-UDE and sliding mode
    /// cancel it and ignore it).
    fn designed_poles(
        &self,
        dof_names: &[String],
        design: &DesignModel,
        eigenvalues: Eigenvalues<'_>,
    ) -> Vec<DesignedPole>;
}

/// What the control step knows after allocation and thrust inversion (slices in the model's
/// DOF order): the generalized force the thrusters achieve, τ_ach = B T(n, V_a) (N, N·m,
/// body frame; the controller's thrust model at the commanded speeds), and the model terms
/// of the evaluation.
#[derive(Clone, Copy, Debug)]
pub struct Achieved<'a, S> {
    /// τ_ach, nd.
    pub tau: &'a [S],
    /// The plant's η̈ under τ_ach and the disturbance (the accelerometer's reading, nd), when
    /// the law reads an accelerometer ([`ControllerInfo::needs_accel_map`]); else empty.
    pub eta_ddot: &'a [S],
    /// The model terms at the same state (as in [`LawInput::terms`]).
    pub terms: ModelTerms<'a, S>,
    /// Is a free thruster at a limit at this step (its speed clamped, or a QP bound
    /// active)? A demand the allocation meets only approximately without any limit (the QP's
    /// slack bias) is not saturation.
    pub limited: bool,
}

/// One controller: its law over any [`Scalar`] (the metadata is [`ControllerInfo`]).
/// Implement this (not [`Controller`], which every `ControlLaw` gets for free).
pub trait ControlLaw: ControllerInfo + 'static {
    /// Evaluate the law at (inputs, z, mem) into `out`. `continuous`: the continuous-time
    /// view, in which a sampled realisation is replaced by its dt → 0 limit (memory ignored).
    ///
    /// On success every field of `out` is written (the entries a law does not determine
    /// with zero: `out` is the caller's buffer, reused from one evaluation to the next, and
    /// holds the previous evaluation's values on entry). It is written in place because on
    /// the dual numbers of the linearization a [`LawOutput`] is kilobytes (about 11 kB at
    /// 32 derivatives). On error `out` is unspecified.
    fn evaluate<S: Scalar>(
        &self,
        inp: &LawInput<'_, S>,
        z: &[S],
        mem: &[S],
        continuous: bool,
        out: &mut LawOutput<S>,
    ) -> Result<(), ControlError>;
    /// After allocation and thrust inversion (only called when
    /// [`ControllerInfo::uses_achieved_force`]): correct `out` (typically the derivative of
    /// the controller states) for the force actually achieved. Default: nothing.
    fn achieved<S: Scalar>(
        &self,
        _achieved: &Achieved<'_, S>,
        _out: &mut LawOutput<S>,
    ) -> Result<(), ControlError> {
        Ok(())
    }
}

macro_rules! controller_face {
    ($(($t:ty, $ev:ident, $ach:ident)),* $(,)?) => {
        /// The object-safe face of a [`ControlLaw`] (blanket impl): the law and its
        /// achieved-force correction instantiated for every scalar the workspace uses (`f64`,
        /// the dual widths 0/8/16/24/32/64 of the linearization). Call them through
        /// [`LawScalar`] (generic code) rather than by these names.
        pub trait Controller: ControllerInfo {
            $(
                /// [`ControlLaw::evaluate`] on this scalar.
                fn $ev(
                    &self,
                    inp: &LawInput<'_, $t>,
                    z: &[$t],
                    mem: &[$t],
                    continuous: bool,
                    out: &mut LawOutput<$t>,
                ) -> Result<(), ControlError>;
                /// [`ControlLaw::achieved`] on this scalar.
                fn $ach(
                    &self,
                    achieved: &Achieved<'_, $t>,
                    out: &mut LawOutput<$t>,
                ) -> Result<(), ControlError>;
            )*
        }

        impl<T: ControlLaw> Controller for T {
            $(
                fn $ev(
                    &self,
                    inp: &LawInput<'_, $t>,
                    z: &[$t],
                    mem: &[$t],
                    continuous: bool,
                    out: &mut LawOutput<$t>,
                ) -> Result<(), ControlError> {
                    ControlLaw::evaluate(self, inp, z, mem, continuous, out)
                }
                fn $ach(
                    &self,
                    achieved: &Achieved<'_, $t>,
                    out: &mut LawOutput<$t>,
                ) -> Result<(), ControlError> {
                    ControlLaw::achieved(self, achieved, out)
                }
            )*
        }

        $(
            impl LawScalar for $t {
                #[inline]
                fn evaluate(
                    ctrl: &dyn Controller,
                    inp: &LawInput<'_, Self>,
                    z: &[Self],
                    mem: &[Self],
                    continuous: bool,
                    out: &mut LawOutput<Self>,
                ) -> Result<(), ControlError> {
                    ctrl.$ev(inp, z, mem, continuous, out)
                }
                #[inline]
                fn achieved(
                    ctrl: &dyn Controller,
                    achieved: &Achieved<'_, Self>,
                    out: &mut LawOutput<Self>,
                ) -> Result<(), ControlError> {
                    ctrl.$ach(achieved, out)
                }
            }
        )*
    };
}

controller_face!(
    (f64, evaluate_f64, achieved_f64),
    (Dual<0>, evaluate_d0, achieved_d0),
    (Dual<8>, evaluate_d8, achieved_d8),
    (Dual<16>, evaluate_d16, achieved_d16),
    (Dual<24>, evaluate_d24, achieved_d24),
    (Dual<32>, evaluate_d32, achieved_d32),
    (Dual<64>, evaluate_d64, achieved_d64),
);

/// A scalar a `dyn Controller` can be evaluated on: dispatches to the matching
/// instantiation of the generic law (impls generated with [`Controller`]).
pub trait LawScalar: Scalar {
    /// `ctrl`'s law on this scalar type, into `out` ([`ControlLaw::evaluate`]).
    fn evaluate(
        ctrl: &dyn Controller,
        inp: &LawInput<'_, Self>,
        z: &[Self],
        mem: &[Self],
        continuous: bool,
        out: &mut LawOutput<Self>,
    ) -> Result<(), ControlError>;
    /// `ctrl`'s achieved-force correction on this scalar type.
    fn achieved(
        ctrl: &dyn Controller,
        achieved: &Achieved<'_, Self>,
        out: &mut LawOutput<Self>,
    ) -> Result<(), ControlError>;
}

/// Names `xi_<dof>` for the controlled DOFs (the integral-like states of the UDE family).
pub fn controlled_state_names(prefix: &str, st: &Structure, dof_names: &[String]) -> Vec<String> {
    st.controlled
        .iter()
        .map(|&c| format!("{prefix}_{}", dof_names[c]))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pfl::Uncontrolled;
    use crate::{AccelRealization, AlphaUde, FeedbackLinearization};
    use alloc::vec;
    use alloc::vec::Vec;

    /// A scalar the test evaluates laws on: `f64` and duals, each entry seeded.
    trait Probe: LawScalar {
        /// Entry `i` of an input, value `v`.
        fn seeded(v: f64, i: usize) -> Self;
        /// Every bit: the value, and the derivatives of a dual.
        fn bits(&self) -> Vec<u64>;
    }
    impl Probe for f64 {
        fn seeded(v: f64, _i: usize) -> Self {
            v
        }
        fn bits(&self) -> Vec<u64> {
            vec![self.to_bits()]
        }
    }
    impl Probe for Dual<8> {
        fn seeded(v: f64, i: usize) -> Self {
            Dual::variable(v, i % 8)
        }
        fn bits(&self) -> Vec<u64> {
            std::iter::once(self.v)
                .chain(self.d)
                .map(f64::to_bits)
                .collect()
        }
    }

    /// Every bit of every entry of every field of `o`.
    fn bits<S: Probe>(o: &LawOutput<S>) -> Vec<u64> {
        [&o.tau_c[..], &o.tau_total, &o.a, &o.u, &o.d_hat, &o.zdot]
            .iter()
            .flat_map(|v| v.iter())
            .flat_map(Probe::bits)
            .collect()
    }

    /// `law` at the point `at` (η's heave entry; the rest fixed) into `out`.
    fn evaluate<S: Probe>(law: &dyn Controller, at: f64, out: &mut LawOutput<S>) {
        // A diagonally dominant M_θ and arbitrary Λ, τ_fix, P, p0 (row-major, nd = 3).
        let d = |v: &[f64]| -> Vec<S> {
            v.iter()
                .enumerate()
                .map(|(i, &x)| S::seeded(x, i))
                .collect()
        };
        let mt = d(&[80.0, 1.5, -2.0, 0.7, 95.0, 3.0, -1.1, 2.5, 40.0]);
        let la = d(&[3.0, -7.5, 1.25]);
        let tf = d(&[12.0, 0.5, -0.25]);
        let p = d(&[
            0.012, -0.001, 0.002, 0.0005, 0.01, -0.003, 0.001, 0.002, 0.025,
        ]);
        let p0 = d(&[0.1, -0.2, 0.05]);
        let (eta, eta_dot, eta_d) = (
            d(&[1.0, at, 0.1]),
            d(&[0.3, -0.05, 0.02]),
            d(&[0.0, 5.0, 0.0]),
        );
        let zero = d(&[0.0; 3]);
        let z = d(&[0.03, -0.01, 0.2, -0.1][..law.n_states()]);
        let mem = d(&[0.05, -0.02][..law.n_memory()]);
        let inp = LawInput {
            eta: &eta,
            eta_dot: &eta_dot,
            eta_d: &eta_d,
            eta_d_dot: &zero,
            eta_d_ddot: &zero,
            terms: ModelTerms {
                m_theta: &mt,
                lambda: &la,
                tau_fixed: &tf,
                restoring: &la,
                j_inv: &[],
            },
            accel_p: &p,
            accel_p0: &p0,
        };
        S::evaluate(law, &inp, &z, &mem, false, out).unwrap();
    }

    /// Into a NaN-filled buffer and into one that held another state's output, `law` gives
    /// the bits of a zeroed buffer.
    fn writes_every_entry<S: Probe>(law: &dyn Controller, what: &str) {
        let mut fresh = LawOutput::zero();
        evaluate::<S>(law, 2.5, &mut fresh);
        assert!(fresh.tau_c[..2]
            .iter()
            .all(|v| v.value().is_finite() && v.value() != 0.0));
        let mut poisoned = LawOutput::filled(S::cst(f64::NAN));
        evaluate::<S>(law, 2.5, &mut poisoned);
        assert_eq!(bits(&poisoned), bits(&fresh), "{what}, NaN-filled");
        let mut reused = LawOutput::zero();
        evaluate::<S>(law, -3.0, &mut reused);
        assert_ne!(bits(&reused), bits(&fresh));
        evaluate::<S>(law, 2.5, &mut reused);
        assert_eq!(bits(&reused), bits(&fresh), "{what}, reused");
    }

    /// A law writes every field of its output: evaluated into a buffer that holds NaN, or
    /// another state's output, it gives the bits of a zeroed one, entries it does not
    /// determine included (they are zero). FL and the α-UDE with each accelerometer, on
    /// the testbed's structure (one free DOF, K = 0), with the free DOF held at zero
    /// acceleration, and with a non-zero coupling K; on plain values and on duals.
    #[test]
    fn a_law_writes_every_entry_of_its_output() {
        let structures = [
            (Uncontrolled::Constrained, vec![0.0, 0.0]),
            (Uncontrolled::ZeroAcceleration, vec![0.0, 0.0]),
            (Uncontrolled::Constrained, vec![0.3, -0.2]),
        ];
        for (uncontrolled, coupling) in structures {
            let st = Structure {
                nd: 3,
                controlled: vec![1, 2],
                free: vec![0],
                uncontrolled,
                coupling,
            };
            let (k_p, k_d) = (vec![1.0, 1.0], vec![2.5, 2.0]);
            let fl = FeedbackLinearization::new("fl".into(), st.clone(), k_p.clone(), k_d.clone());
            let udes = [
                AccelRealization::Exact,
                AccelRealization::PreviousStep,
                AccelRealization::Filtered { tau_f: 0.2 },
            ]
            .map(|acc| {
                let (tau_d, alpha) = (vec![2.5, 2.5], vec![0.9, 0.85]);
                AlphaUde::new(
                    "ude".into(),
                    st.clone(),
                    k_p.clone(),
                    k_d.clone(),
                    tau_d,
                    alpha,
                    acc,
                )
            });
            let mut laws: Vec<&dyn Controller> = vec![&fl];
            laws.extend(udes.iter().map(|u| u as &dyn Controller));
            for law in laws {
                let what = format!("{uncontrolled:?}, {} states", law.n_states());
                writes_every_entry::<f64>(law, &what);
                writes_every_entry::<Dual<8>>(law, &what);
            }
        }
    }
}
