//! The QP allocation of [`super::Allocator`] for a fixed active set: the linear map its
//! solution follows to first order, which the closed-loop linearization differentiates.
//!
//! # The map
//! The QP of [`super::qp`] is, with r = τ_d − τ_fixed (nd; N, N·m) and the free thrusts T
//! (N, W = diag(w_k), Q = diag(q_i)):
//!
//! ```text
//! min ½ Tᵀ W T + ½ sᵀ Q s   s.t.   B_free T + s = r,   T_min ≤ T ≤ T_max.
//! ```
//!
//! Fix the active set: the pinned thrusters P sit at a bound, T_P = T_bound,P(V_a); the others
//! F are strictly inside their limits. Eliminating s = r − B_F T_F − B_P T_P, stationarity in
//! T_F gives (W_F + B_Fᵀ Q B_F) T_F = B_Fᵀ Q (r − B_P T_P), so
//!
//! ```text
//! T_F = K (r − B_P T_P),   K = (W_F + B_Fᵀ Q B_F)⁻¹ B_Fᵀ Q        (|F| × nd)
//! ```
//!
//! which is linear in r and in the pinned thrusts, hence differentiable exactly. With no
//! pinned thruster K = W⁻¹B_freeᵀ(B_free W⁻¹ B_freeᵀ + Q⁻¹)⁻¹ (push-through identity); as
//! Q → ∞ it tends to the weighted least-norm inverse W⁻¹Bᵀ(BW⁻¹Bᵀ)⁻¹ on the rows B spans.
//!
//! # The bias
//! The force the map achieves is B_F K r = (I − E) r with E = I − B_F K; on the rows the free
//! thrusters span, E = (I + G Q)⁻¹ with G = B_F W_F⁻¹ B_Fᵀ, of size ≈ w/(q σ²) (σ the
//! singular values of B_F on those rows). [`ActiveSetMap::bias`] is ‖E‖₂ restricted to the
//! controlled rows: the relative shortfall of the achieved generalized force, the "slack
//! bias" that moves the closed-loop poles (see `docs/guide/stability.md`).
//!
//! # The active set at a solution
//! [`identify`] starts from the bounds the clarabel solution flags ([`super::Saturation`]),
//! and checks the Karush–Kuhn–Tucker conditions of the map exactly: every F thrust within its
//! limits, and the gradient g = W T − B_freeᵀ Q s pointing out of the box for every pinned one
//! (g_k ≤ 0 at T_max, g_k ≥ 0 at T_min). A violation moves that thruster between P and F
//! (a primal-dual active-set step) until the conditions hold.

#![allow(clippy::needless_range_loop)] // index loops mirror the matrix formulas

use fathom_control::allocation::{AllocError, Allocation, Saturation, ThrusterRole};
use fathom_control::Scalar;
use nalgebra::{DMatrix, DVector};

/// Where one free thruster is in the active set.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Bound {
    /// Strictly inside its limits (or without limits).
    Free,
    /// Pinned at T_min.
    Lower,
    /// Pinned at T_max.
    Upper,
}

impl Bound {
    /// `"free"`, `"lower"` or `"upper"` (the JSON spelling).
    pub fn as_str(self) -> &'static str {
        match self {
            Bound::Free => "free",
            Bound::Lower => "lower",
            Bound::Upper => "upper",
        }
    }
}

/// The QP's active set: one [`Bound`] per free thruster (in the order of the free thrusters,
/// ascending thruster index).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ActiveSet {
    /// One bound per free thruster, in ascending thruster order.
    pub bounds: Vec<Bound>,
}

impl ActiveSet {
    /// No bound active.
    pub fn all_free(n_free: usize) -> Self {
        ActiveSet {
            bounds: vec![Bound::Free; n_free],
        }
    }
}

/// The QP's configuration: B (nd×nt row-major), thruster roles and the slack weights Q (nd).
#[derive(Clone, Debug, PartialEq)]
pub struct QpConfig {
    /// nd, the number of DOFs (rows of B).
    pub nd: usize,
    /// nt, the number of thrusters (columns of B).
    pub nt: usize,
    /// B, nd×nt row-major (τ = B T).
    pub b: Vec<f64>,
    /// Each thruster's role (free with its weight W_kk, or fixed).
    pub roles: Vec<ThrusterRole>,
    /// Slack weights Q_ii per DOF (nd).
    pub q: Vec<f64>,
}

impl QpConfig {
    /// Indices of the free thrusters (ascending).
    pub fn free(&self) -> Vec<usize> {
        (0..self.nt)
            .filter(|&k| matches!(self.roles[k], ThrusterRole::Free { .. }))
            .collect()
    }

    fn weight(&self, k: usize) -> f64 {
        match self.roles[k] {
            ThrusterRole::Free { weight, .. } => weight,
            ThrusterRole::Fixed => 0.0,
        }
    }

    fn bounded(&self, k: usize) -> bool {
        matches!(self.roles[k], ThrusterRole::Free { bounded: true, .. })
    }
}

/// The allocation map of one active set (module doc).
#[derive(Clone, Debug, PartialEq)]
pub struct ActiveSetMap {
    /// The QP it is the map of.
    pub config: QpConfig,
    /// The active set it is the map for.
    pub set: ActiveSet,
    /// Free thrusters (thruster indices, ascending).
    free: Vec<usize>,
    /// Positions (in `free`) of the unpinned thrusters F and of the pinned ones P.
    unpinned: Vec<usize>,
    pinned: Vec<usize>,
    /// K (|F| × nd, row-major).
    k: Vec<f64>,
    /// K B_P (|F| × |P|, row-major).
    kp: Vec<f64>,
}

impl ActiveSetMap {
    /// The map of `set` on `config`. Errors when W_F + B_Fᵀ Q B_F is not invertible (it is
    /// SPD for positive weights, so only on non-finite data) or the set has the wrong size.
    pub fn new(config: &QpConfig, set: &ActiveSet) -> Result<Self, AllocError> {
        let free = config.free();
        if set.bounds.len() != free.len() {
            return Err(AllocError::InvalidInput(format!(
                "active set of {} thrusters for {} free thrusters",
                set.bounds.len(),
                free.len()
            )));
        }
        let (nd, nt) = (config.nd, config.nt);
        let unpinned: Vec<usize> = (0..free.len())
            .filter(|&j| set.bounds[j] == Bound::Free)
            .collect();
        let pinned: Vec<usize> = (0..free.len())
            .filter(|&j| set.bounds[j] != Bound::Free)
            .collect();
        let nf = unpinned.len();
        let bf = DMatrix::from_fn(nd, nf, |i, j| config.b[i * nt + free[unpinned[j]]]);
        let bp = DMatrix::from_fn(nd, pinned.len(), |i, j| config.b[i * nt + free[pinned[j]]]);
        let qd = DMatrix::from_diagonal(&DVector::from_column_slice(&config.q));
        let w = DMatrix::from_fn(nf, nf, |i, j| {
            if i == j {
                config.weight(free[unpinned[i]])
            } else {
                0.0
            }
        });
        let h = &w + bf.transpose() * &qd * &bf;
        let (k, kp) = if nf == 0 {
            (Vec::new(), Vec::new())
        } else {
            let chol = h.cholesky().ok_or_else(|| {
                AllocError::Numerical("W_F + B_Fᵀ Q B_F is not positive definite".into())
            })?;
            let kmat = chol.solve(&(bf.transpose() * &qd));
            let kpm = &kmat * &bp;
            (
                (0..nf)
                    .flat_map(|j| (0..nd).map(move |i| (j, i)))
                    .map(|(j, i)| kmat[(j, i)])
                    .collect(),
                (0..nf)
                    .flat_map(|j| (0..pinned.len()).map(move |i| (j, i)))
                    .map(|(j, i)| kpm[(j, i)])
                    .collect(),
            )
        };
        if k.iter().chain(&kp).any(|v| !v.is_finite()) {
            return Err(AllocError::Numerical(
                "the active-set allocation map is not finite".into(),
            ));
        }
        Ok(ActiveSetMap {
            config: config.clone(),
            set: set.clone(),
            free,
            unpinned,
            pinned,
            k,
            kp,
        })
    }

    /// Free thrusters (thruster indices, ascending), the order of [`ActiveSet::bounds`].
    pub fn free(&self) -> &[usize] {
        &self.free
    }

    /// The thruster indices pinned at a bound, with the bound.
    pub fn pinned(&self) -> impl Iterator<Item = (usize, Bound)> + '_ {
        self.pinned
            .iter()
            .map(|&j| (self.free[j], self.set.bounds[j]))
    }

    /// The free thrusts (one per free thruster, in [`ActiveSetMap::free`] order) for the
    /// demand r = τ_d − τ_fixed given on the rows `rows` (r is 0 on the other rows, as the
    /// simulator asks the QP for τ_fix there), and the thrusts `t_bound` of the thrusters
    /// (indexed like `out`; only the pinned entries are read): T_F = K (r − B_P T_P), T_P =
    /// t_bound. Over any scalar (f64, dual numbers); no allocation.
    pub fn free_thrusts<S: Scalar>(&self, rows: &[usize], r: &[S], t_bound: &[S], out: &mut [S]) {
        let nd = self.config.nd;
        let np = self.pinned.len();
        for &j in &self.pinned {
            out[j] = t_bound[j];
        }
        for (f, &j) in self.unpinned.iter().enumerate() {
            let mut t = S::zero();
            for (i, &row) in rows.iter().enumerate() {
                t += r[i] * self.k[f * nd + row];
            }
            for (p, &jp) in self.pinned.iter().enumerate() {
                t -= t_bound[jp] * self.kp[f * np + p];
            }
            out[j] = t;
        }
    }

    /// As [`ActiveSetMap::free_thrusts`] for a full demand r (nd) on `f64`, with the limits
    /// (nt; the pinned thrusters take their bound).
    pub fn solve(&self, r: &[f64], limits: &[(f64, f64)]) -> Vec<f64> {
        let rows: Vec<usize> = (0..self.config.nd).collect();
        let tb: Vec<f64> = self
            .free
            .iter()
            .enumerate()
            .map(|(j, &k)| match self.set.bounds[j] {
                Bound::Lower => limits[k].0,
                Bound::Upper => limits[k].1,
                Bound::Free => 0.0,
            })
            .collect();
        let mut out = vec![0.0; self.free.len()];
        self.free_thrusts(&rows, r, &tb, &mut out);
        out
    }

    /// ‖E‖₂ on the rows `rows`, E = I − B_F K: the relative shortfall of the generalized force
    /// the map achieves (module doc, "The bias").
    pub fn bias(&self, rows: &[usize]) -> f64 {
        let (nd, nt) = (self.config.nd, self.config.nt);
        let nf = self.unpinned.len();
        let e = DMatrix::from_fn(rows.len(), rows.len(), |a, c| {
            let (i, l) = (rows[a], rows[c]);
            let mut bk = 0.0;
            for f in 0..nf {
                bk += self.config.b[i * nt + self.free[self.unpinned[f]]] * self.k[f * nd + l];
            }
            (if i == l { 1.0 } else { 0.0 }) - bk
        });
        e.singular_values().max()
    }

    /// Whether the demand r (nd) needs the slack beyond the bias: r − B_P T_P is not in the
    /// range of B_F (least-squares residual above 1e-9 (1 + ‖r − B_P T_P‖)), i.e. τ_d is not
    /// attained even as Q → ∞. `thrusts`: the free thrusts of [`ActiveSetMap::solve`].
    pub fn slack_used(&self, r: &[f64], thrusts: &[f64]) -> bool {
        let (nd, nt) = (self.config.nd, self.config.nt);
        let mut rp = DVector::from_column_slice(r);
        for &j in &self.pinned {
            for i in 0..nd {
                rp[i] -= self.config.b[i * nt + self.free[j]] * thrusts[j];
            }
        }
        let nf = self.unpinned.len();
        let scale = 1.0 + rp.norm();
        if nf == 0 {
            return rp.norm() > 1e-9 * scale;
        }
        let bf = DMatrix::from_fn(nd, nf, |i, j| {
            self.config.b[i * nt + self.free[self.unpinned[j]]]
        });
        let svd = bf.clone().svd(true, true);
        match svd.solve(&rp, 1e-12 * svd.singular_values.max()) {
            Ok(x) => (&rp - &bf * x).norm() > 1e-9 * scale,
            Err(_) => true,
        }
    }
}

/// What [`identify`] found at one demand.
#[derive(Clone, Debug, PartialEq)]
pub struct Identified {
    /// The active set found at the demand and its map.
    pub map: ActiveSetMap,
    /// The map's free thrusts at the demand (free order), N.
    pub thrusts: Vec<f64>,
    /// max |T_map − T_clarabel| over the free thrusters, N.
    pub clarabel_difference: f64,
    /// The slack s = r − B_free T (nd).
    pub slack: Vec<f64>,
    /// Whether the slack is used beyond the bias ([`ActiveSetMap::slack_used`]).
    pub slack_used: bool,
    /// Active-set corrections made to clarabel's flags.
    pub corrections: usize,
}

/// The active set at the demand `tau_d` (nd) with thrust `limits` (nt), `fixed` thrusts (nt)
/// and clarabel's solution `qp` of the same problem (module doc, "The active set at a
/// solution").
pub fn identify(
    config: &QpConfig,
    tau_d: &[f64],
    limits: &[(f64, f64)],
    fixed: &[f64],
    qp: &Allocation,
) -> Result<Identified, AllocError> {
    let (nd, nt) = (config.nd, config.nt);
    let free = config.free();
    let mut r = tau_d.to_vec();
    for i in 0..nd {
        for k in 0..nt {
            if config.roles[k] == ThrusterRole::Fixed {
                r[i] -= config.b[i * nt + k] * fixed[k];
            }
        }
    }
    let mut set = ActiveSet {
        bounds: free
            .iter()
            .map(|&k| match qp.saturated[k] {
                Saturation::None => Bound::Free,
                Saturation::Lower => Bound::Lower,
                Saturation::Upper => Bound::Upper,
            })
            .collect(),
    };
    let mut corrections = 0;
    for _ in 0..(4 * free.len() + 4) {
        let map = ActiveSetMap::new(config, &set)?;
        let t = map.solve(&r, limits);
        // s = r − B_free T, g = W T − B_freeᵀ Q s.
        let mut s = r.clone();
        for (j, &k) in free.iter().enumerate() {
            for i in 0..nd {
                s[i] -= config.b[i * nt + k] * t[j];
            }
        }
        let g: Vec<f64> = free
            .iter()
            .enumerate()
            .map(|(j, &k)| {
                let mut v = config.weight(k) * t[j];
                for i in 0..nd {
                    v -= config.b[i * nt + k] * config.q[i] * s[i];
                }
                v
            })
            .collect();
        let gscale = 1.0
            + free
                .iter()
                .enumerate()
                .map(|(j, &k)| (config.weight(k) * t[j]).abs())
                .fold(0.0, f64::max);
        let gtol = 1e-7 * gscale;
        // The worst violation, if any.
        let mut worst: Option<(usize, Bound, f64)> = None;
        for (j, &k) in free.iter().enumerate() {
            let (lo, hi) = limits[k];
            let ttol = 1e-9 * (1.0 + (hi - lo).abs().min(1e12));
            let (v, to) = match set.bounds[j] {
                Bound::Free if config.bounded(k) && t[j] > hi + ttol => (t[j] - hi, Bound::Upper),
                Bound::Free if config.bounded(k) && t[j] < lo - ttol => (lo - t[j], Bound::Lower),
                Bound::Upper if g[j] > gtol => (g[j] / gscale, Bound::Free),
                Bound::Lower if g[j] < -gtol => (-g[j] / gscale, Bound::Free),
                _ => continue,
            };
            if worst.is_none_or(|(_, _, w)| v > w) {
                worst = Some((j, to, v));
            }
        }
        match worst {
            Some((j, to, _)) => {
                set.bounds[j] = to;
                corrections += 1;
            }
            None => {
                let diff = free
                    .iter()
                    .enumerate()
                    .map(|(j, &k)| (t[j] - qp.thrusts[k]).abs())
                    .fold(0.0, f64::max);
                let slack_used = map.slack_used(&r, &t);
                return Ok(Identified {
                    map,
                    thrusts: t,
                    clarabel_difference: diff,
                    slack: s,
                    slack_used,
                    corrections,
                });
            }
        }
    }
    Err(AllocError::Numerical(
        "the QP's active set could not be identified (the KKT conditions cycle)".into(),
    ))
}

/// The thrust of thruster `k` of `model` pinned at `bound` at inflow `va` (m/s), and its
/// derivative along the inflow: T_b(V_a) = T(n*, V_a) at the speed n* that attains the bound
/// (|n*| ≤ n_max), dT_b/dV_a = ∂T/∂V_a(n*, V_a) (envelope theorem: at an extreme over n,
/// moving n* changes T only to second order). `Err` for a free or unlimited thruster or when
/// n* cannot be found.
pub fn pinned_thrust(
    model: &dyn crate::model::VehicleModel,
    k: usize,
    bound: Bound,
    va: f64,
) -> Result<(f64, f64), String> {
    let (lo, hi) = super::speed_limits(model, k, va);
    let t = match bound {
        Bound::Lower => lo,
        Bound::Upper => hi,
        Bound::Free => return Err(format!("thruster {k} is not pinned")),
    };
    let n_max = fathom_control::speed_cap(model, k).abs();
    // The extreme is usually at an end of the speed range; else find n* by inversion.
    let n_star = [n_max, -n_max]
        .into_iter()
        .find(|&n| (model.thrust(k, n, va) - t).abs() <= 1e-12 * (1.0 + t.abs()))
        .map(Ok)
        .unwrap_or_else(|| {
            fathom_control::invert_thrust(model, k, t, va, if t >= 0.0 { n_max } else { -n_max })
                .map_err(|e| e.to_string())
        })?;
    let (_, dtdva) = model.dthrust(k, n_star, va);
    if !(t.is_finite() && dtdva.is_finite()) {
        return Err(format!(
            "thruster {k}: the bound thrust at V_a = {va} m/s is not finite"
        ));
    }
    Ok((t, dtdva))
}
