//! α-filter UDE (Eq. 18–24, derived consistently; the extracted Eq. 19/23/24 are garbled).
//!
//! # Derivation (per controlled axis i; η̃ = η_d − η)
//!
//! Law: τ = Λ + M_θ a with a_C = U − d̂ (Eq. 18), U from Eq. 16. With the exact partial
//! feedback linearization the plant gives η̈_C = a_C + d, where d = (J M⁻¹ d_body)_C is the
//! lumped disturbance at acceleration level, so the convention is
//!
//!   η̈ = U + d − d̂.
//!
//! The estimate is d̂ = G_f d, G_f(s) = ((1 − α) τ_d s + 1)/(1 + τ_d s) (Eq. 20–21). Since
//! d = η̈ − U + d̂, d̂ = G_f/(1 − G_f) (η̈ − U) with 1 − G_f = α τ_d s/(1 + τ_d s):
//!
//!   d̂ = (1 − α)/α · (η̈ − U) + 1/(α τ_d) · (η̇ − ξ),   ξ̇ = U,  ξ(0) = η̇(0),
//!
//! (the integral ∫(η̈ − U) dt = η̇ − ξ starts at 0). α = 1 is the classical first-order UDE,
//! which needs only velocities. The closed loop then obeys exactly (Eq. 25–26 in this sign
//! convention): η̃̈ + k_d η̃̇ + k_p η̃ = −d̃ with d̃ = d − d̂ and d̃̇ = −d̃/τ_d + α ḋ.
//!
//! # Acceleration realisations
//!
//! - `Exact` (default): an ideal accelerometer. η̈ is the true plant acceleration under the
//!   command being computed, η̈ = P τ_total(d̂) + p0, which makes d̂ the solution of an affine
//!   equation r(d̂) = d̂ − c₁(η̈_C(d̂) − U) − c₂(η̇_C − ξ) = 0 (c₁ = (1−α)/α, c₂ = 1/(α τ_d)).
//!   The affine map is identified by evaluating r at d̂ = 0 and at the nC unit vectors, and the
//!   nC×nC system is solved (exact up to rounding, also for dual numbers).
//! - `PreviousStep`: the plant's η̈ at the previous controller evaluation (memory; 0 at the
//!   first step).
//! - `Filtered`: η̈ ≈ (η̇ − v)/τ_f with the filter state v̇ = (η̇ − v)/τ_f, v(0) = η̇(0) (a
//!   dirty derivative; an extra controller state per axis).
//!
//! Controller state z = [ξ (nC); v (nC, `Filtered` only)]; memory = [η̈_C (nC,
//! `PreviousStep` only)].
//!
//! # Scenario table (`type = "alpha_ude"`)
//!
//! `gains.<dof> = { k_p, k_d }` and `filter.<dof> = { tau_d, alpha }` per controlled DOF
//! (τ_d > 0, α ≠ 0); `acceleration = "exact" | "previous_step" | "filtered"` (default
//! `"exact"`), `tau_f` (> 0) with `"filtered"` only; `"previous_step"` needs
//! `controller_evaluation = "zoh"`; `anti_windup = false | true | "achieved_force" |
//! "conditional"` (default false; the exact accelerometer only, see [`AntiWindup`]).

#![allow(clippy::needless_range_loop)] // index loops mirror the matrix formulas

use crate::design::DesignModel;
use crate::gains::Gains;
use crate::law::{
    controlled_state_names, Achieved, ControlError, ControlLaw, ControllerInfo, Eigenvalues,
    LawInput, LawOutput,
};
use crate::pfl::{commanded_acceleration, Pfl, Structure, MAX_DOF};
use crate::poles::{assign, filtered_axis_matrix, pd_roots, DesignedPole, ModeKind};
use crate::scalar::{solve_in_place, Lu, Scalar};
use alloc::string::String;
use alloc::vec::Vec;

/// How the α-UDE obtains the inertial acceleration η̈.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AccelRealization {
    /// An ideal accelerometer: the algebraic loop η̈ = plant(τ(η̈)) solved exactly. Default.
    Exact,
    /// The plant's η̈ at the previous controller evaluation (0 at the first).
    PreviousStep,
    /// Dirty derivative of η̇ with time constant `tau_f` (s): η̈ ≈ (η̇ − v)/τ_f, v̇ = (η̇ − v)/τ_f.
    Filtered {
        /// The filter's time constant τ_f, s (> 0).
        tau_f: f64,
    },
}

/// α-filter parameters of one controlled DOF (Eq. 21, 31).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AlphaFilter {
    /// s, > 0.
    pub tau_d: f64,
    /// Non-zero (α = 1: classical first-order UDE).
    pub alpha: f64,
}

/// What the α-UDE's estimator is driven by when the thrusters cannot deliver the demand
/// (scenario key `anti_windup`; docs/guide/saturation.md).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum AntiWindup {
    /// The demanded force (the paper's law): ξ̇ = U. `anti_windup = false` (default).
    #[default]
    Off,
    /// The achieved force: ξ̇ = U + δ_C with δ = M_θ⁻¹ (τ_ach − τ_dem), the acceleration the
    /// allocation, limits and thrust inversion took away (0 when the demand is met).
    /// `anti_windup = true` or `"achieved_force"`.
    AchievedForce,
    /// Conditional integration: on an axis where the demand is not met (|δ_i| above
    /// [`SATURATED`]) the estimator's integral part c₂(η̇ − ξ) is held (ξ̇_i = η̈_i, the
    /// accelerometer under the achieved force); elsewhere ξ̇ = U. `anti_windup =
    /// "conditional"`.
    Conditional,
}

/// An axis counts as saturated for [`AntiWindup::Conditional`] when the acceleration the
/// allocation failed to deliver exceeds this (m/s² or rad/s²; the thrust inversion's
/// round-off is ~1e-12).
pub const SATURATED: f64 = 1e-6;

/// The α-UDE's scenario configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct UdeConfig {
    /// Gains per controlled DOF, in the scenario's `controlled` order.
    pub gains: Vec<Gains>,
    /// α-filter per controlled DOF.
    pub filter: Vec<AlphaFilter>,
    /// How the law obtains the plant acceleration the UDE estimator needs.
    pub acceleration: AccelRealization,
    /// What drives the estimator under saturation (`Off` by default).
    pub anti_windup: AntiWindup,
}

impl UdeConfig {
    /// The α-UDE this configuration describes, labelled `name`, on a model's PFL structure.
    pub fn build(&self, name: &str, structure: Structure) -> AlphaUde {
        AlphaUde::new(
            name.into(),
            structure,
            self.gains.iter().map(|g| g.k_p).collect(),
            self.gains.iter().map(|g| g.k_d).collect(),
            self.filter.iter().map(|f| f.tau_d).collect(),
            self.filter.iter().map(|f| f.alpha).collect(),
            self.acceleration,
        )
        .with_anti_windup(self.anti_windup)
    }
}

/// The α-UDE controller.
#[derive(Clone, Debug)]
pub struct AlphaUde {
    /// The scenario name of this controller.
    pub name: String,
    /// The PFL structure it is designed on (controlled and free DOFs, coupling K).
    pub structure: Structure,
    /// k_p per controlled DOF (scenario order), 1/s² (Eq. 25).
    pub k_p: Vec<f64>,
    /// k_d per controlled DOF (scenario order), 1/s (Eq. 25).
    pub k_d: Vec<f64>,
    /// τ_d per controlled DOF, s.
    pub tau_d: Vec<f64>,
    /// α per controlled DOF.
    pub alpha: Vec<f64>,
    /// How the plant acceleration is obtained.
    pub acceleration: AccelRealization,
    /// What drives the estimator under saturation ([`AntiWindup`]; `Off` by default).
    pub anti_windup: AntiWindup,
}

impl AlphaUde {
    /// The controller with `anti_windup` off (see [`AlphaUde::with_anti_windup`]).
    pub fn new(
        name: String,
        structure: Structure,
        k_p: Vec<f64>,
        k_d: Vec<f64>,
        tau_d: Vec<f64>,
        alpha: Vec<f64>,
        acceleration: AccelRealization,
    ) -> Self {
        AlphaUde {
            name,
            structure,
            k_p,
            k_d,
            tau_d,
            alpha,
            acceleration,
            anti_windup: AntiWindup::Off,
        }
    }

    /// The same controller with the anti-windup `aw` (implemented for the exact accelerometer).
    pub fn with_anti_windup(mut self, aw: AntiWindup) -> Self {
        self.anti_windup = aw;
        self
    }

    fn c1(&self, i: usize) -> f64 {
        (1.0 - self.alpha[i]) / self.alpha[i]
    }
    fn c2(&self, i: usize) -> f64 {
        1.0 / (self.alpha[i] * self.tau_d[i])
    }

    /// The law over any scalar type, into a new output. `z`: controller state, `mem`: memory
    /// (see module doc).
    pub fn evaluate_generic<S: Scalar>(
        &self,
        inp: &LawInput<'_, S>,
        z: &[S],
        mem: &[S],
    ) -> Result<LawOutput<S>, ControlError> {
        let mut out = LawOutput::zero();
        self.evaluate_with(self.acceleration, inp, z, mem, &mut out)?;
        Ok(out)
    }

    /// The law with the acceleration realisation `acceleration` in place of the configured
    /// one, into `out` (every field written; [`ControlLaw::evaluate`]).
    fn evaluate_with<S: Scalar>(
        &self,
        acceleration: AccelRealization,
        inp: &LawInput<'_, S>,
        z: &[S],
        mem: &[S],
        out: &mut LawOutput<S>,
    ) -> Result<(), ControlError> {
        let st = &self.structure;
        let nc = st.n_controlled();
        let nd = st.nd;
        // c₁ = (1 − α)/α and c₂ = 1/(α τ_d) per controlled DOF, once per evaluation.
        let (mut c1, mut c2) = ([0.0; MAX_DOF], [0.0; MAX_DOF]);
        for i in 0..nc {
            c1[i] = self.c1(i);
            c2[i] = self.c2(i);
        }
        let u = commanded_acceleration(
            st,
            inp.eta,
            inp.eta_dot,
            inp.eta_d,
            inp.eta_d_dot,
            inp.eta_d_ddot,
            &self.k_p,
            &self.k_d,
        );
        // M_FF − K M_CF factored once for every realization at this state.
        let mut lhs = Lu::new();
        let pfl = Pfl::new(st, &inp.terms, &mut lhs).ok_or(ControlError::SingularUncontrolled)?;
        // Velocity part c₂ (η̇ − ξ).
        let mut base = [S::zero(); MAX_DOF];
        for (i, &c) in st.controlled.iter().enumerate() {
            base[i] = (inp.eta_dot[c] - z[i]) * c2[i];
        }
        let mut d_hat = [S::zero(); MAX_DOF];
        out.zdot = [S::zero(); 2 * MAX_DOF];
        let zdot = &mut out.zdot;
        match acceleration {
            AccelRealization::PreviousStep => {
                for i in 0..nc {
                    d_hat[i] = (mem[i] - u[i]) * c1[i] + base[i];
                }
            }
            AccelRealization::Filtered { tau_f } => {
                for (i, &c) in st.controlled.iter().enumerate() {
                    let acc = (inp.eta_dot[c] - z[nc + i]) / tau_f;
                    d_hat[i] = (acc - u[i]) * c1[i] + base[i];
                    zdot[nc + i] = acc;
                }
            }
            AccelRealization::Exact => {
                // r(d̂) = d̂ − c₁(η̈_C(d̂) − U) − base, affine in d̂.
                // One scratch realization (a, τ_C, τ_total) for the nC + 1 evaluations, written
                // in place; the residual reads τ_total.
                let z6 = [S::zero(); MAX_DOF];
                let (mut r_a, mut r_tau_c, mut r_tau_total) = (z6, z6, z6);
                let mut residual = |dh: &[S; MAX_DOF]| -> [S; MAX_DOF] {
                    let mut a_c = [S::zero(); MAX_DOF];
                    for i in 0..nc {
                        a_c[i] = u[i] - dh[i];
                    }
                    pfl.realize(&a_c[..nc], &mut r_a, &mut r_tau_c, &mut r_tau_total);
                    let mut res = [S::zero(); MAX_DOF];
                    for (i, &c) in st.controlled.iter().enumerate() {
                        let row = &inp.accel_p[c * nd..(c + 1) * nd];
                        let mut acc = inp.accel_p0[c];
                        for (&p, &t) in row.iter().zip(&r_tau_total[..nd]) {
                            acc += p * t;
                        }
                        res[i] = dh[i] - (acc - u[i]) * c1[i] - base[i];
                    }
                    res
                };
                let r0 = residual(&[S::zero(); MAX_DOF]);
                let mut jac = [[S::zero(); MAX_DOF]; MAX_DOF];
                for j in 0..nc {
                    let mut e = [S::zero(); MAX_DOF];
                    e[j] = S::one();
                    let rj = residual(&e);
                    for i in 0..nc {
                        jac[i][j] = rj[i] - r0[i];
                    }
                }
                let mut rhs = [S::zero(); MAX_DOF];
                for i in 0..nc {
                    rhs[i] = -r0[i];
                }
                if !solve_in_place(nc, &mut jac, &mut rhs) {
                    return Err(ControlError::SingularAccelerationLoop);
                }
                d_hat = rhs;
            }
        }
        let mut a_c = [S::zero(); MAX_DOF];
        for i in 0..nc {
            a_c[i] = u[i] - d_hat[i];
            zdot[i] = u[i];
        }
        out.realize(&pfl, &a_c[..nc]);
        out.u = u;
        out.d_hat = d_hat;
        Ok(())
    }
}

impl ControllerInfo for AlphaUde {
    fn name(&self) -> &str {
        &self.name
    }
    fn structure(&self) -> &Structure {
        &self.structure
    }
    /// ξ per controlled DOF, and the dirty-derivative state v per controlled DOF when the
    /// accelerometer is filtered.
    fn n_states(&self) -> usize {
        let nc = self.structure.n_controlled();
        match self.acceleration {
            AccelRealization::Filtered { .. } => 2 * nc,
            _ => nc,
        }
    }
    /// The previous step's η̈_C per controlled DOF (previous-step accelerometer only).
    fn n_memory(&self) -> usize {
        match self.acceleration {
            AccelRealization::PreviousStep => self.structure.n_controlled(),
            _ => 0,
        }
    }
    fn needs_accel_map(&self) -> bool {
        !matches!(self.acceleration, AccelRealization::Filtered { .. })
    }
    fn uses_achieved_force(&self) -> bool {
        self.anti_windup != AntiWindup::Off
    }
    fn state_names(&self, dof_names: &[String]) -> Vec<String> {
        let mut out = controlled_state_names("xi", &self.structure, dof_names);
        if let AccelRealization::Filtered { .. } = self.acceleration {
            out.extend(controlled_state_names("v", &self.structure, dof_names));
        }
        out
    }
    fn init(&self, eta_dot0: &[f64], z: &mut [f64], mem: &mut [f64]) {
        let nc = self.structure.n_controlled();
        for (i, &c) in self.structure.controlled.iter().enumerate() {
            z[i] = eta_dot0[c];
            if let AccelRealization::Filtered { .. } = self.acceleration {
                z[nc + i] = eta_dot0[c];
            }
        }
        for m in mem.iter_mut() {
            *m = 0.0;
        }
    }
    fn update_memory(&self, plant_eta_ddot: &[f64], mem: &mut [f64]) {
        if let AccelRealization::PreviousStep = self.acceleration {
            for (i, &c) in self.structure.controlled.iter().enumerate() {
                mem[i] = plant_eta_ddot[c];
            }
        }
    }
    /// Per controlled DOF the roots of s² + k_d s + k_p (Eq. 25) and the filter pole −1/τ_d
    /// (Eq. 26); with the filtered accelerometer the four eigenvalues of the per-axis
    /// design-level loop, assigned to the PD roots, −1/τ_d and −1/τ_f (see
    /// [`crate::poles`]).
    fn designed_poles(
        &self,
        dof_names: &[String],
        _design: &DesignModel,
        eigenvalues: Eigenvalues<'_>,
    ) -> Vec<DesignedPole> {
        let (k_p, k_d) = (&self.k_p, &self.k_d);
        let mut out = Vec::new();
        let mut filters = Vec::new();
        for (i, &c) in self.structure.controlled.iter().enumerate() {
            let dof = dof_names[c].clone();
            if let AccelRealization::Filtered { tau_f } = self.acceleration {
                let a = filtered_axis_matrix(k_p[i], k_d[i], self.tau_d[i], self.alpha[i], tau_f);
                let p = eigenvalues(&a, 4);
                let r = pd_roots(k_p[i], k_d[i]);
                let ideal = [r[0], r[1], (-1.0 / self.tau_d[i], 0.0), (-1.0 / tau_f, 0.0)];
                let who = assign(&p, &ideal);
                for (j, &pi) in who.iter().enumerate() {
                    if let Some(&(re, im)) = p.get(pi) {
                        let kind = if j < 2 {
                            ModeKind::Designed
                        } else {
                            ModeKind::Filter
                        };
                        let pole = DesignedPole {
                            re,
                            im,
                            kind,
                            dof: dof.clone(),
                        };
                        if j < 2 {
                            out.push(pole)
                        } else {
                            filters.push(pole)
                        }
                    }
                }
            } else {
                for (re, im) in pd_roots(k_p[i], k_d[i]) {
                    out.push(DesignedPole {
                        re,
                        im,
                        kind: ModeKind::Designed,
                        dof: dof.clone(),
                    });
                }
                filters.push(DesignedPole {
                    re: -1.0 / self.tau_d[i],
                    im: 0.0,
                    kind: ModeKind::Filter,
                    dof: dof.clone(),
                });
            }
        }
        out.extend(filters);
        out
    }
}

impl ControlLaw for AlphaUde {
    /// In the continuous-time view the previous-step accelerometer is its dt → 0 limit, the
    /// exact one.
    fn evaluate<S: Scalar>(
        &self,
        inp: &LawInput<'_, S>,
        z: &[S],
        mem: &[S],
        continuous: bool,
        out: &mut LawOutput<S>,
    ) -> Result<(), ControlError> {
        let acceleration = match self.acceleration {
            AccelRealization::PreviousStep if continuous => AccelRealization::Exact,
            a => a,
        };
        self.evaluate_with(acceleration, inp, z, mem, out)
    }
    /// Anti-windup (docs/guide/saturation.md): δ = M_θ⁻¹ (τ_ach − τ_dem) is the acceleration
    /// the allocation, limits and thrust inversion did not deliver (all nd rows, τ_dem the
    /// force the law realised). With the exact accelerometer the law read η̈ under τ_dem, so
    /// the estimator d̂ = G_f (η̈ − a) driven by the achieved a_ach = a + δ needs only the
    /// integrator corrected: ξ̇_C = U + δ_C (achieved force), or ξ̇_i = η̈_i where |δ_i| >
    /// [`SATURATED`] (conditional integration: c₂(η̇ − ξ) held).
    fn achieved<S: Scalar>(
        &self,
        ach: &Achieved<'_, S>,
        out: &mut LawOutput<S>,
    ) -> Result<(), ControlError> {
        if self.anti_windup == AntiWindup::Off {
            return Ok(());
        }
        let st = &self.structure;
        let nd = st.nd;
        let mut m = [[S::zero(); MAX_DOF]; MAX_DOF];
        let mut delta = [S::zero(); MAX_DOF];
        for r in 0..nd {
            for c in 0..nd {
                m[r][c] = ach.terms.m_theta[r * nd + c];
            }
            delta[r] = ach.tau[r] - out.tau_total[r];
        }
        if !solve_in_place(nd, &mut m, &mut delta) {
            return Err(ControlError::SingularUncontrolled);
        }
        for (i, &c) in st.controlled.iter().enumerate() {
            match self.anti_windup {
                AntiWindup::Off => {}
                AntiWindup::AchievedForce => out.zdot[i] += delta[c],
                AntiWindup::Conditional => {
                    if delta[c].value().abs() > SATURATED {
                        out.zdot[i] = ach.eta_ddot[c];
                    }
                }
            }
        }
        Ok(())
    }
}
