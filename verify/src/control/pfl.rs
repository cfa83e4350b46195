//! Partial feedback linearization: the part of the control law shared by FL and α-UDE,
//! generic over [`Scalar`].
//!
//! # Derivation
//!
//! With η̈ = J ν̇ + J̇ ν and Eq. 3, τ = Λ + M_θ a, M_θ = M J⁻¹, Λ = −M_θ J̇ ν + C(ν)ν + D(ν)ν + g(η)
//! (docs/guide/model.md) gives η̈ = a for the nominal model (and η̈ = a + J M⁻¹ d with a body-frame
//! disturbance d).
//!
//! Only the controlled DOFs C (heave, pitch) are commanded. The other DOFs F (surge) are not
//! free to choose: their rows of τ are what the thrusters actually produce. With the fixed-speed
//! thrusters' generalized force τ_fix (at the current inflow) and the free thrusters allocated
//! by T_free = B\[C,free\]⁻¹ (τ_C − τ_fix,C), the uncontrolled rows are
//! τ_F = τ_fix,F + K (τ_C − τ_fix,C), K = B\[F,free\] B\[C,free\]⁻¹ (K = 0 on the testbed, whose
//! vertical thrusters have no surge component). Requiring τ = Λ + M_θ a in every row:
//!
//!   (M_FF − K M_CF) a_F = τ_fix,F − K τ_fix,C − Λ_F + K Λ_C − (M_FC − K M_CC) a_C,
//!   τ_C = Λ_C + M_θ\[C,:\] a,
//!
//! so that η̈_C = a_C exactly for the nominal model (exact partial feedback linearization;
//! `Uncontrolled::Constrained`). For K = 0 this is M_FF a_F = τ_fix,F − Λ_F − M_FC a_C.
//! `Uncontrolled::ZeroAcceleration` sets a_F = 0 instead (the naive choice: η̈_C then differs
//! from a_C by the M_θ\[C,F\] coupling the uncontrolled motion really has).
//!
//! The commanded acceleration (Eq. 16) per controlled axis i, with η̃ = η_d − η:
//! U_i = η̈_d,i + k_d,i (η̇_d,i − η̇_i) + k_p,i (η_d,i − η_i).

#![allow(clippy::needless_range_loop)] // index loops mirror the matrix formulas

use crate::scalar::{Lu, Scalar};
use crate::scenario::Uncontrolled;

/// Largest number of DOFs (Fossen's 6).
pub const MAX_DOF: usize = 6;

/// The fixed structure of the law: which DOFs are controlled, how the rest is treated, and
/// the allocation coupling K.
#[derive(Clone, Debug, PartialEq)]
pub struct Structure {
    /// Number of modelled DOFs.
    pub nd: usize,
    /// Indices (into the model's DOFs) of the controlled DOFs C, in scenario order.
    pub controlled: Vec<usize>,
    /// Indices of the uncontrolled DOFs F, ascending.
    pub free: Vec<usize>,
    /// What the uncontrolled DOFs F do (free motion, or held at zero acceleration).
    pub uncontrolled: Uncontrolled,
    /// K = B\[F,free\] B\[C,free\]⁻¹, row-major nF×nC (zeros when the allocation is not linear).
    pub coupling: Vec<f64>,
}

impl Structure {
    /// nC.
    pub fn n_controlled(&self) -> usize {
        self.controlled.len()
    }
}

/// The model terms at the current state (all row-major, DOF order of the model).
#[derive(Clone, Copy, Debug)]
pub struct ModelTerms<'a, S> {
    /// M_θ = M J⁻¹, nd×nd.
    pub m_theta: &'a [S],
    /// Λ, nd.
    pub lambda: &'a [S],
    /// Generalized force of the fixed-speed thrusters at the current inflow, nd.
    pub tau_fixed: &'a [S],
}

/// U (nC, scenario order) from positions η, inertial velocities η̇ and the reference sample
/// (all nd, model DOF order) and the gains (nC).
#[allow(clippy::too_many_arguments)]
pub fn commanded_acceleration<S: Scalar>(
    st: &Structure,
    eta: &[S],
    eta_dot: &[S],
    eta_d: &[S],
    eta_d_dot: &[S],
    eta_d_ddot: &[S],
    k_p: &[f64],
    k_d: &[f64],
) -> [S; MAX_DOF] {
    let mut u = [S::zero(); MAX_DOF];
    for (i, &c) in st.controlled.iter().enumerate() {
        u[i] = eta_d_ddot[c] + (eta_d_dot[c] - eta_dot[c]) * k_d[i] + (eta_d[c] - eta[c]) * k_p[i];
    }
    u
}

/// The partial feedback linearization at one state: the structure, the model terms and
/// M_FF − K M_CF factored once (in the caller's [`Lu`]), for any number of
/// [`Pfl::realize`] calls. Each call is equal bit for bit to the same call on a `Pfl` of its
/// own (the factorization replays the same elimination).
#[derive(Clone, Copy, Debug)]
pub struct Pfl<'a, S> {
    st: &'a Structure,
    terms: &'a ModelTerms<'a, S>,
    /// M_FF − K M_CF factored (`None` when F is empty or held at zero acceleration).
    lhs: Option<&'a Lu<S, MAX_DOF>>,
}

impl<'a, S: Scalar> Pfl<'a, S> {
    /// Factor M_FF − K M_CF of `terms` into `lhs`; `None` if it is singular.
    #[inline]
    pub fn new(
        st: &'a Structure,
        terms: &'a ModelTerms<'a, S>,
        lhs: &'a mut Lu<S, MAX_DOF>,
    ) -> Option<Self> {
        let nd = st.nd;
        let nc = st.controlled.len();
        let nf = st.free.len();
        let mt = |i: usize, j: usize| terms.m_theta[i * nd + j];
        let mut factored = None;
        if nf > 0 && st.uncontrolled == Uncontrolled::Constrained {
            let m = lhs.matrix_mut();
            for (r, &fr) in st.free.iter().enumerate() {
                let k = &st.coupling[r * nc..(r + 1) * nc];
                for (cidx, &fc) in st.free.iter().enumerate() {
                    let mut v = mt(fr, fc);
                    for (&cr, &kk) in st.controlled.iter().zip(k) {
                        v -= mt(cr, fc) * kk;
                    }
                    m[r][cidx] = v;
                }
            }
            if !lhs.factor(nf) {
                return None;
            }
            factored = Some(&*lhs);
        }
        Some(Pfl {
            st,
            terms,
            lhs: factored,
        })
    }

    /// a (a_C as given, a_F solved; nd), τ_C (nC) and τ_total (nd) for the commanded
    /// controlled accelerations `a_c` (nC; module doc; the fields of [`super::LawOutput`]),
    /// written into the caller's arrays: a law's output or a scratch buffer reused
    /// across realizations, so no result is copied. Every entry is written, the ones a
    /// realization does not determine with zero (entries ≥ nd, τ_C beyond nC, a_F when F is
    /// held at zero acceleration): a reused buffer holds exactly what a fresh one would.
    #[inline]
    pub fn realize(
        &self,
        a_c: &[S],
        a: &mut [S; MAX_DOF],
        tau_c: &mut [S; MAX_DOF],
        tau_total: &mut [S; MAX_DOF],
    ) {
        let (st, terms) = (self.st, self.terms);
        let nd = st.nd;
        let nc = st.controlled.len();
        let mt = |i: usize, j: usize| terms.m_theta[i * nd + j];
        for v in a[nd.min(MAX_DOF)..].iter_mut() {
            *v = S::zero();
        }
        for (&c, &v) in st.controlled.iter().zip(a_c) {
            a[c] = v;
        }
        if let Some(lu) = self.lhs {
            let mut rhs = [S::zero(); MAX_DOF];
            for (r, &fr) in st.free.iter().enumerate() {
                let k = &st.coupling[r * nc..(r + 1) * nc];
                let mut v = terms.tau_fixed[fr] - terms.lambda[fr];
                for (&cr, &kk) in st.controlled.iter().zip(k) {
                    v += (terms.lambda[cr] - terms.tau_fixed[cr]) * kk;
                    // − (M_FC − K M_CC) a_C
                    for &cc in st.controlled.iter() {
                        v += mt(cr, cc) * a[cc] * kk;
                    }
                }
                for &cc in st.controlled.iter() {
                    v -= mt(fr, cc) * a[cc];
                }
                rhs[r] = v;
            }
            lu.solve(&mut rhs);
            for (r, &fr) in st.free.iter().enumerate() {
                a[fr] = rhs[r];
            }
        } else {
            for &fr in st.free.iter() {
                a[fr] = S::zero();
            }
        }
        for v in tau_c[nc.min(MAX_DOF)..].iter_mut() {
            *v = S::zero();
        }
        for v in tau_total[nd.min(MAX_DOF)..].iter_mut() {
            *v = S::zero();
        }
        for (i, &c) in st.controlled.iter().enumerate() {
            let row = &terms.m_theta[c * nd..(c + 1) * nd];
            let mut v = terms.lambda[c];
            for (&m, &aj) in row.iter().zip(&a[..nd]) {
                v += m * aj;
            }
            tau_c[i] = v;
            tau_total[c] = v;
        }
        for (r, &fr) in st.free.iter().enumerate() {
            let k = &st.coupling[r * nc..(r + 1) * nc];
            let mut v = terms.tau_fixed[fr];
            for (ci, (&cr, &kk)) in st.controlled.iter().zip(k).enumerate() {
                v += (tau_c[ci] - terms.tau_fixed[cr]) * kk;
            }
            tau_total[fr] = v;
        }
    }
}
