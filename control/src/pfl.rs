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

use crate::scalar::{by_shape, Lu, Scalar};
use alloc::vec::Vec;

/// How DOFs that are not controlled enter the control law.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Uncontrolled {
    /// Their rows of τ are what the fixed-speed thrusters produce; their acceleration a_F is
    /// solved from those rows (exact partial feedback linearization).
    #[default]
    Constrained,
    /// a_F = 0 (naive; the uncontrolled rows of τ are then not consistent with the thrusters).
    ZeroAcceleration,
}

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
    /// The restoring forces g(η) = Λ(η, η̇ = 0) (gravity and buoyancy), nd; empty unless the
    /// law asks for them ([`crate::ControllerInfo::needs_restoring`]).
    pub restoring: &'a [S],
    /// J(η)⁻¹ = M⁻¹ M_θ (nd×nd, the map from η̇ to ν; [`kinematics_inverse`]); empty unless
    /// the law asks for it ([`crate::ControllerInfo::needs_kinematics`]).
    pub j_inv: &'a [S],
}

/// J(η)⁻¹ = M⁻¹ M_θ into `out` (nd×nd row-major; `m_inv` = M⁻¹, the model's constant inverse
/// mass matrix): out\[r,c\] = Σ_k M⁻¹\[r,k\] M_θ\[k,c\], k ascending. The simulator and
/// [`crate::Autopilot`] both compute it here.
pub fn kinematics_inverse<S: Scalar>(m_inv: &[f64], m_theta: &[S], nd: usize, out: &mut [S]) {
    for r in 0..nd {
        for c in 0..nd {
            let mut v = S::zero();
            for k in 0..nd {
                v += m_theta[k * nd + c] * m_inv[r * nd + k];
            }
            out[r * nd + c] = v;
        }
    }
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
///
/// What a realization reads is gathered here once per state, so that the nC + 1
/// realizations of the α-UDE's exact accelerometer index small fixed arrays: the DOF
/// indices of C and F, K (a reference into the structure), and the part of each
/// uncontrolled row's right-hand side that does not depend on a (τ_fix,F − Λ_F). Gathering
/// moves values and forms that one difference, which the realization formed first anyway,
/// so every realization performs the same floating-point operations in the same order as
/// the formulas of the module doc written out (`realizations_are_the_formulas`).
#[derive(Clone, Copy, Debug)]
pub struct Pfl<'a, S> {
    terms: &'a ModelTerms<'a, S>,
    /// M_FF − K M_CF factored (`None` when F is empty or held at zero acceleration).
    lhs: Option<&'a Lu<S, MAX_DOF>>,
    /// nd, nC (nF = nd − nC).
    nd: usize,
    nc: usize,
    /// Model DOF index of the i-th controlled / uncontrolled DOF.
    c: [usize; MAX_DOF],
    f: [usize; MAX_DOF],
    /// K (nF×nC row-major, row r for uncontrolled DOF f\[r\]).
    k: &'a [f64],
    /// τ_fix,F − Λ_F (nF), the first term of each uncontrolled row's right-hand side.
    rhs0: [S; MAX_DOF],
}

impl<'a, S: Scalar> Pfl<'a, S> {
    /// Factor M_FF − K M_CF of `terms` into `lhs`; `None` if it is singular.
    #[inline]
    pub fn new(
        st: &'a Structure,
        terms: &'a ModelTerms<'a, S>,
        lhs: &'a mut Lu<S, MAX_DOF>,
    ) -> Option<Self> {
        let nd = st.nd.min(MAX_DOF);
        let nc = st.controlled.len().min(MAX_DOF);
        let nf = st.free.len().min(MAX_DOF);
        let mt = |i: usize, j: usize| terms.m_theta[i * nd + j];
        let mut c = [0; MAX_DOF];
        c[..nc].copy_from_slice(&st.controlled[..nc]);
        let mut f = [0; MAX_DOF];
        f[..nf].copy_from_slice(&st.free[..nf]);
        // K is nF×nC by the structure's construction (None, never reached, if it is not).
        let k = st.coupling.get(..nf * nc)?;
        let mut rhs0 = [S::zero(); MAX_DOF];
        let mut factored = None;
        if nf > 0 && st.uncontrolled == Uncontrolled::Constrained {
            let m = lhs.matrix_mut();
            for r in 0..nf {
                for cidx in 0..nf {
                    let mut v = mt(f[r], f[cidx]);
                    for ci in 0..nc {
                        v -= mt(c[ci], f[cidx]) * k[r * nc + ci];
                    }
                    m[r][cidx] = v;
                }
                rhs0[r] = terms.tau_fixed[f[r]] - terms.lambda[f[r]];
            }
            if !lhs.factor(nf) {
                return None;
            }
            factored = Some(&*lhs);
        }
        Some(Pfl {
            terms,
            lhs: factored,
            nd,
            nc,
            c,
            f,
            k,
            rhs0,
        })
    }

    /// a (a_C as given, a_F solved; nd), τ_C (nC) and τ_total (nd) for the commanded
    /// controlled accelerations `a_c` (nC; module doc; the fields of [`super::LawOutput`]),
    /// written into the caller's arrays: a law's output or a scratch buffer reused
    /// across realizations, so no result is copied. Every entry is written, the ones a
    /// realization does not determine with zero (entries ≥ nd, τ_C beyond nC, a_F when F is
    /// held at zero acceleration): a reused buffer holds exactly what a fresh one would.
    ///
    /// On `f64` the loops are unrolled for the shape (nd, nC) (`by_shape!`).
    #[inline]
    pub fn realize(
        &self,
        a_c: &[S],
        a: &mut [S; MAX_DOF],
        tau_c: &mut [S; MAX_DOF],
        tau_total: &mut [S; MAX_DOF],
    ) {
        by_shape!(S, self.nd, self.nc, |nd, nc| self
            .realize_in(nd, nc, a_c, a, tau_c, tau_total))
    }

    /// [`Pfl::realize`] for nd DOFs of which nC are controlled (the same as `self`'s; constants
    /// where a caller's `by_shape!` arm passes them, so that the loops unroll).
    #[inline(always)]
    fn realize_in(
        &self,
        nd: usize,
        nc: usize,
        a_c: &[S],
        a: &mut [S; MAX_DOF],
        tau_c: &mut [S; MAX_DOF],
        tau_total: &mut [S; MAX_DOF],
    ) {
        let nf = nd.saturating_sub(nc); // C and F partition the DOFs
        let terms = self.terms;
        let (c, f) = (&self.c, &self.f);
        let m = &terms.m_theta[..nd * nd];
        let (lambda, tau_fixed) = (&terms.lambda[..nd], &terms.tau_fixed[..nd]);
        let a_c = &a_c[..nc];
        *a = [S::zero(); MAX_DOF];
        for i in 0..nc {
            a[c[i]] = a_c[i];
        }
        if let Some(lu) = self.lhs {
            // τ_fix,F − Λ_F + K (Λ_C − τ_fix,C) − (M_FC − K M_CC) a_C, row by row.
            let mut rhs = [S::zero(); MAX_DOF];
            for r in 0..nf {
                let k = &self.k[r * nc..r * nc + nc];
                let mut v = self.rhs0[r];
                for ci in 0..nc {
                    let (cr, kk) = (c[ci], k[ci]);
                    v += (lambda[cr] - tau_fixed[cr]) * kk;
                    for cj in 0..nc {
                        v += m[cr * nd + c[cj]] * a[c[cj]] * kk;
                    }
                }
                let row = f[r] * nd;
                for cj in 0..nc {
                    v -= m[row + c[cj]] * a[c[cj]];
                }
                rhs[r] = v;
            }
            lu.solve(&mut rhs);
            for r in 0..nf {
                a[f[r]] = rhs[r];
            }
        }
        // τ_C = Λ_C + M_θ[C,:] a; τ_F = τ_fix,F + K (τ_C − τ_fix,C).
        *tau_c = [S::zero(); MAX_DOF];
        *tau_total = [S::zero(); MAX_DOF];
        for i in 0..nc {
            let row = &m[c[i] * nd..c[i] * nd + nd];
            let mut v = lambda[c[i]];
            for j in 0..nd {
                v += row[j] * a[j];
            }
            tau_c[i] = v;
            tau_total[c[i]] = v;
        }
        for r in 0..nf {
            let k = &self.k[r * nc..r * nc + nc];
            let mut v = tau_fixed[f[r]];
            for ci in 0..nc {
                v += (tau_c[ci] - tau_fixed[c[ci]]) * k[ci];
            }
            tau_total[f[r]] = v;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scalar::Dual;
    use alloc::vec;
    use alloc::vec::Vec;
    use proptest::prelude::*;

    /// The module doc's formulas written out on the structure's own index lists, term by
    /// term in the order the doc states them (the realization before its inputs were
    /// gathered): the oracle of `realizations_are_the_formulas`.
    fn formulas<S: Scalar>(
        st: &Structure,
        terms: &ModelTerms<'_, S>,
        a_c: &[S],
    ) -> Option<([S; MAX_DOF], [S; MAX_DOF], [S; MAX_DOF])> {
        let nd = st.nd;
        let nc = st.controlled.len();
        let mt = |i: usize, j: usize| terms.m_theta[i * nd + j];
        let (mut a, mut tau_c, mut tau_total) = (
            [S::zero(); MAX_DOF],
            [S::zero(); MAX_DOF],
            [S::zero(); MAX_DOF],
        );
        for (&c, &v) in st.controlled.iter().zip(a_c) {
            a[c] = v;
        }
        if !st.free.is_empty() && st.uncontrolled == Uncontrolled::Constrained {
            let mut lu = Lu::<S, MAX_DOF>::new();
            let mut rhs = [S::zero(); MAX_DOF];
            for (r, &fr) in st.free.iter().enumerate() {
                let k = &st.coupling[r * nc..(r + 1) * nc];
                for (cidx, &fc) in st.free.iter().enumerate() {
                    let mut v = mt(fr, fc);
                    for (&cr, &kk) in st.controlled.iter().zip(k) {
                        v -= mt(cr, fc) * kk;
                    }
                    lu.matrix_mut()[r][cidx] = v;
                }
                // τ_fix,F − Λ_F + K (Λ_C − τ_fix,C) − (M_FC − K M_CC) a_C
                let mut v = terms.tau_fixed[fr] - terms.lambda[fr];
                for (&cr, &kk) in st.controlled.iter().zip(k) {
                    v += (terms.lambda[cr] - terms.tau_fixed[cr]) * kk;
                    for &cc in st.controlled.iter() {
                        v += mt(cr, cc) * a[cc] * kk;
                    }
                }
                for &cc in st.controlled.iter() {
                    v -= mt(fr, cc) * a[cc];
                }
                rhs[r] = v;
            }
            if !lu.factor(st.free.len()) {
                return None;
            }
            lu.solve(&mut rhs);
            for (r, &fr) in st.free.iter().enumerate() {
                a[fr] = rhs[r];
            }
        }
        // τ_C = Λ_C + M_θ[C,:] a; τ_F = τ_fix,F + K (τ_C − τ_fix,C).
        for (i, &c) in st.controlled.iter().enumerate() {
            let mut v = terms.lambda[c];
            for j in 0..nd {
                v += mt(c, j) * a[j];
            }
            tau_c[i] = v;
            tau_total[c] = v;
        }
        for (r, &fr) in st.free.iter().enumerate() {
            let mut v = terms.tau_fixed[fr];
            for (ci, &cr) in st.controlled.iter().enumerate() {
                v += (tau_c[ci] - terms.tau_fixed[cr]) * st.coupling[r * nc + ci];
            }
            tau_total[fr] = v;
        }
        Some((a, tau_c, tau_total))
    }

    fn bits<S: Scalar>(v: &[S; MAX_DOF]) -> Vec<u64> {
        v.iter().map(|x| x.value().to_bits()).collect()
    }

    /// A structure of `nd` DOFs whose controlled set is the bits of `mask` (at least one),
    /// in the order `rotate` gives them, with coupling entries from `k`.
    fn structure(nd: usize, mask: u8, rotate: usize, free_mode: bool, k: &[f64]) -> Structure {
        let mut controlled: Vec<usize> = (0..nd).filter(|i| mask & (1 << i) != 0).collect();
        if controlled.is_empty() {
            controlled.push(0);
        }
        let len = controlled.len();
        controlled.rotate_left(rotate % len);
        let free: Vec<usize> = (0..nd).filter(|i| !controlled.contains(i)).collect();
        let coupling = (0..free.len() * controlled.len())
            .map(|i| k[i % k.len()])
            .collect();
        Structure {
            nd,
            controlled,
            free,
            uncontrolled: if free_mode {
                Uncontrolled::ZeroAcceleration
            } else {
                Uncontrolled::Constrained
            },
            coupling,
        }
    }

    proptest! {
        /// Every realization, the first and the ones after it on the same `Pfl`, is equal
        /// bit for bit to the formulas written out on the structure's index lists, for any
        /// number of DOFs and choice of controlled DOFs, with and without coupling K, with
        /// the uncontrolled DOFs constrained or held at zero acceleration; on `f64` and on
        /// the value part of dual numbers.
        #[test]
        fn realizations_are_the_formulas(
            nd in 1usize..=MAX_DOF,
            mask in 0u8..64,
            rotate in 0usize..6,
            free_mode in any::<bool>(),
            coupled in any::<bool>(),
            vals in proptest::collection::vec(-3.0f64..3.0, 48),
            a_cs in proptest::collection::vec(-2.0f64..2.0, 18),
        ) {
            let k: Vec<f64> = if coupled { vals[..5].to_vec() } else { vec![0.0] };
            let st = structure(nd, mask, rotate, free_mode, &k);
            // M_θ diagonally dominant (the uncontrolled block is invertible).
            let mut m: Vec<f64> = vals[..nd * nd].to_vec();
            for i in 0..nd {
                m[i * nd + i] += 20.0;
            }
            let (la, tf) = (vals[36..36 + nd].to_vec(), vals[42..42 + nd].to_vec());
            let nc = st.controlled.len();
            check::<f64>(&st, &m, &la, &tf, &a_cs, nc)?;
            check::<Dual<3>>(&st, &m, &la, &tf, &a_cs, nc)?;
        }
    }

    fn check<S: Scalar>(
        st: &Structure,
        m: &[f64],
        la: &[f64],
        tf: &[f64],
        a_cs: &[f64],
        nc: usize,
    ) -> Result<(), TestCaseError> {
        let s = |v: &[f64]| v.iter().map(|&x| S::cst(x)).collect::<Vec<S>>();
        let (m, la, tf) = (s(m), s(la), s(tf));
        let terms = ModelTerms {
            m_theta: &m,
            lambda: &la,
            tau_fixed: &tf,
            restoring: &[],
            j_inv: &[],
        };
        let mut lu = Lu::new();
        let pfl = Pfl::new(st, &terms, &mut lu).expect("M_FF is diagonally dominant");
        let (mut a, mut tau_c, mut tau_total) = (
            [S::cst(f64::NAN); MAX_DOF],
            [S::cst(f64::NAN); MAX_DOF],
            [S::cst(f64::NAN); MAX_DOF],
        );
        for a_c in a_cs.chunks(MAX_DOF).map(|c| s(&c[..nc])) {
            pfl.realize(&a_c, &mut a, &mut tau_c, &mut tau_total);
            let (ea, etc, ett) = formulas(st, &terms, &a_c).expect("factorable");
            prop_assert_eq!(bits(&a), bits(&ea));
            prop_assert_eq!(bits(&tau_c), bits(&etc));
            prop_assert_eq!(bits(&tau_total), bits(&ett));
        }
        Ok(())
    }
}
