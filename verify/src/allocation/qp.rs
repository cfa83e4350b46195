//! Constrained thrust allocation as a convex QP, solved with clarabel.
//!
//! # Problem
//! Variables x = [T; s]: T (n_free) the thrusts of the free thrusters (N), s (nd) the slack
//! per DOF (N or N·m):
//!
//! ```text
//! min ½ Tᵀ W T + ½ sᵀ Q s
//! s.t. B_free T + s = τ_d − τ_fixed        (clarabel ZeroCone, nd rows)
//!       T_k ≤ T_max,k, −T_k ≤ −T_min,k      (NonnegativeCone, two rows per bounded thruster)
//! ```
//!
//! with W = diag(w_k) > 0 (thrust weights, 1/N²) and Q = diag(q_i) > 0 (slack weights per
//! DOF). Thrusters held at a known thrust (the testbed's main thruster) are not variables:
//! they enter through τ_fixed = B_fixed T_fixed. The slack makes the QP feasible for every
//! demand; W ≻ 0 and Q ≻ 0 make it strictly convex, so the solution is unique.
//!
//! # The Q/W tradeoff
//! Without active bounds the optimum is T = (W + B_freeᵀ Q B_free)⁻¹ B_freeᵀ Q (τ_d − τ_fixed)
//! = W⁻¹B_freeᵀ(B_free W⁻¹ B_freeᵀ + Q⁻¹)⁻¹(τ_d − τ_fixed): the slack is never exactly zero,
//! s = Q⁻¹(B_free W⁻¹ B_freeᵀ + Q⁻¹)⁻¹(τ_d − τ_fixed), of relative size ~ w/(q σ²) (σ the
//! singular values of B_free). For the testbed's vertical pair (B_free B_freeᵀ = diag(2,
//! 2·0.585²)) and w = 1: s_heave = τ_heave/(1 + 2q), s_pitch = τ_pitch/(1 + 0.68445 q).
//! The default ratio q/w = [`DEFAULT_SLACK_WEIGHT_RATIO`] = 1e6 puts that residual at
//! ~1.5e-6 relative (1.5e-5 N·m at 10 N·m), below what a thruster can resolve. Larger ratios
//! shrink it further but make the problem numerically lexicographic when the demand is
//! unattainable: on random 3×5 and 6×8 problems with active bounds clarabel solved 400/400
//! at 1e6 (tolerance 1e-8), but failed (InsufficientProgress / MaxIterations) on 2 at 1e7,
//! on 4 at 1e8 and on most at 1e10. A smaller ratio trades demand tracking for thrust
//! economy even when the demand is attainable. Per-DOF priorities are set by making some q_i
//! larger than others: when the demand is unattainable the solution minimises Σ q_i s_i²
//! (plus the small thrust term), so high-q DOFs are served first.
//!
//! # The exact shortcut (no active bound)
//! Before calling clarabel, [`Allocator::solve_into`] evaluates the unconstrained optimum
//! T° = K r, r = τ_d − τ_fixed, K = (W + B_freeᵀ Q B_free)⁻¹ B_freeᵀ Q (the map of the empty
//! active set, [`super::ActiveSetMap`]: one implementation, shared with the linearization),
//! and returns it when every bounded free thruster has T_min,k ≤ T°_k ≤ T_max,k. Proof that
//! T° (with s° = r − B_free T°) is then the QP's solution: eliminating s = r − B_free T, the
//! QP is min f(T) = ½ TᵀWT + ½ (r − B_free T)ᵀ Q (r − B_free T) over the box, with
//! ∇f(T) = W T − B_freeᵀ Q (r − B_free T) = (W + B_freeᵀ Q B_free) T − B_freeᵀ Q r, which
//! vanishes at T°. The KKT conditions of the QP as stated (Lagrangian
//! ½TᵀWT + ½sᵀQs + yᵀ(B_free T + s − r) + μ_hiᵀ(T − T_max) + μ_loᵀ(T_min − T), μ ≥ 0) are
//! W T + B_freeᵀ y + μ_hi − μ_lo = 0, Q s + y = 0, B_free T + s = r, the bounds, and
//! μ_hi,k (T_k − T_max,k) = μ_lo,k (T_min,k − T_k) = 0; they hold at (T°, s°) with
//! y = −Q s° and μ = 0 (the first is then ∇f(T°) = 0, complementarity is trivial, the bounds
//! are what was checked). A convex QP's KKT point is a global minimiser, and W ≻ 0, Q ≻ 0 make
//! the objective strictly convex in (T, s), so it is *the* solution clarabel converges to.
//! The shortcut is therefore exact (to the rounding of one small Cholesky solve, against
//! clarabel's 1e-8 tolerance) wherever it accepts; where a bound would be violated, some
//! μ > 0 and clarabel solves the problem. `verify/tests/integration/allocation_qp.rs` checks both on
//! random demands and inflows. [`QpSettings::shortcut`] turns it off (clarabel alone).
//!
//! # Data updates
//! P and A are built once per configuration with a fixed sparsity pattern (the CSC arrays
//! are written by hand, every entry of B_free kept even when zero), with clarabel's presolve
//! and zero-dropping disabled so that data updates are allowed. Between solves only b
//! changes (τ_d − τ_fixed and the bounds), through `DefaultSolver::update_b`; q is zero and
//! never changes. The per-solve path of this module allocates nothing (clarabel's own
//! internals are clarabel's business).

// Index loops over several parallel per-DOF / per-thruster arrays read clearer than zips.
#![allow(clippy::needless_range_loop)]

use super::active_set::{ActiveSet, ActiveSetMap, QpConfig};
use crate::model::VehicleModel;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use fathom_control::allocation::{AllocError, AllocStatus, Allocation, Layout, ThrusterRole};

/// Default ratio q_i / w_k between the slack and thrust weights (see the module docs).
pub const DEFAULT_SLACK_WEIGHT_RATIO: f64 = 1e6;

/// clarabel settings used by [`Allocator`]. The defaults were tuned on the testbed
/// configuration (`benches/benches/allocation.rs`) and on the random problems of the tests:
/// - tolerances 1e-8 (clarabel's default): 1e-9 and 1e-10 gave more `AlmostSolved`
///   outcomes at the default Q/W ratio without improving the thrusts beyond the tests' needs;
/// - iterative refinement off: it roughly halved the time of a saturating testbed solve
///   (~70 → ~37 µs on the shared 2-core machine) and every accuracy test still passes;
/// - `max_step_fraction` 0.99 (clarabel's default): 0.999 saved an iteration but ended in
///   `InsufficientProgress` on some random unattainable demands;
/// - infeasibility tolerances 1e-14 (clarabel's default 1e-8): the slack makes every demand
///   feasible, yet at the default tolerances clarabel declared `PrimalInfeasible` on demands
///   1.5 times beyond the attainable set of a 2 kN-thruster work-class ROV (1.1e4 N of heave
///   against 7.7e3 N); at 1e-14 it solves them (the slack takes the rest), and a solvable
///   problem's iterates do not change (the tolerance only decides an infeasibility claim);
/// - equilibration on (P's diagonal spans 6 decades); no presolve and no zero-dropping
///   (either would forbid data updates); qdldl (the KKT systems are tiny); at most 100
///   iterations (testbed allocations take 4–10).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QpSettings {
    /// Maximum interior-point iterations.
    pub max_iter: u32,
    /// clarabel's `tol_gap_abs`, `tol_gap_rel` and `tol_feas`.
    pub tol: f64,
    /// clarabel's `equilibrate_enable`.
    pub equilibrate: bool,
    /// clarabel's `iterative_refinement_enable` (of each KKT solve).
    pub iterative_refinement: bool,
    /// clarabel's `max_step_fraction` (interior-point step length, < 1).
    pub max_step_fraction: f64,
    /// Return the closed-form unconstrained optimum when it lies within every bound (module
    /// doc, "The exact shortcut"); clarabel is called only otherwise. On by default.
    pub shortcut: bool,
}

impl Default for QpSettings {
    fn default() -> Self {
        QpSettings {
            max_iter: 100,
            tol: 1e-8,
            equilibrate: true,
            iterative_refinement: false,
            max_step_fraction: 0.99,
            shortcut: true,
        }
    }
}

impl QpSettings {
    fn clarabel(&self) -> Result<DefaultSettings<f64>, AllocError> {
        if self.max_iter == 0
            || !(self.tol.is_finite() && self.tol > 0.0)
            || !(self.max_step_fraction > 0.0 && self.max_step_fraction < 1.0)
        {
            return Err(AllocError::InvalidInput(format!(
                "QP settings: need max_iter ≥ 1, tol finite > 0, 0 < max_step_fraction < 1; got {}, {}, {}",
                self.max_iter, self.tol, self.max_step_fraction
            )));
        }
        DefaultSettingsBuilder::default()
            .verbose(false)
            .presolve_enable(false)
            .input_sparse_dropzeros(false)
            .equilibrate_enable(self.equilibrate)
            .iterative_refinement_enable(self.iterative_refinement)
            .max_step_fraction(self.max_step_fraction)
            .max_iter(self.max_iter)
            .tol_gap_abs(self.tol)
            .tol_gap_rel(self.tol)
            .tol_feas(self.tol)
            .tol_infeas_abs(1e-14)
            .tol_infeas_rel(1e-14)
            .direct_solve_method("qdldl".to_string())
            .build()
            .map_err(|e| AllocError::Setup(format!("clarabel settings: {e}")))
    }
}

/// The QP allocator for one configuration (B, roles, weights). Build once, then call
/// [`Allocator::solve`] / [`Allocator::solve_into`] every control step.
pub struct Allocator {
    layout: Layout,
    /// Free thrusters that have bound rows, in order (indices into the thruster list).
    bounded: Vec<usize>,
    solver: DefaultSolver<f64>,
    /// Preallocated right-hand side b (nd + 2·n_bounded).
    rhs: Vec<f64>,
    /// Preallocated τ_fixed (nd).
    tau_fixed: Vec<f64>,
    /// The exact shortcut, if enabled.
    shortcut: Option<Shortcut>,
    /// Whether the last solve was the shortcut's.
    last_shortcut: bool,
    /// The slack weights Q (nd), for [`Allocator::shortfall`].
    dof_weights: Vec<f64>,
}

/// Why the QP found no allocation for a demand, in the terms of the demand's reach
/// ([`Allocator::shortfall`]): what was asked, what the thrusters can give, and which
/// thrusters the demand drives past their limits.
#[derive(Clone, Debug, PartialEq)]
pub struct Shortfall {
    /// The demanded generalized force τ_d per DOF (N, N·m).
    pub tau_d: Vec<f64>,
    /// The bounding box of the attainable set per DOF, (lo, hi) (±∞ where a thruster
    /// without thrust limits acts).
    pub reach: Vec<(f64, f64)>,
    /// Is τ_d attainable ([`super::attainable::is_attainable`]): `Some(false)` when it lies
    /// beyond what the thrusters can give, `None` undecided.
    pub attainable: Option<bool>,
    /// The free thrusters whose least-squares thrust (the QP's optimum without thrust
    /// limits, T° = (W + BᵀQB)⁻¹BᵀQ(τ_d − τ_fixed)) lies outside their limits: (thruster,
    /// T°, T_min, T_max), N.
    pub beyond_limits: Vec<(usize, f64, f64, f64)>,
    /// The solver's failure.
    pub solver: String,
}

/// The empty active set's map K and its preallocated work vectors (module doc, "The exact
/// shortcut").
struct Shortcut {
    map: ActiveSetMap,
    /// 0..nd: the rows the demand is given on.
    rows: Vec<usize>,
    /// Pinned thrusts (none are pinned: zeros, never read).
    pinned: Vec<f64>,
    /// T° per free thruster (free order).
    t: Vec<f64>,
}

impl std::fmt::Debug for Allocator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Allocator")
            .field("n_dof", &self.layout.nd)
            .field("n_thrusters", &self.layout.nt)
            .field("free", &self.layout.free)
            .field("bounded", &self.bounded)
            .finish()
    }
}

impl Allocator {
    /// Build the QP for the configuration matrix `b` (nd×nt, row-major: `b[i*nt + k]` is the
    /// generalized force in DOF i per newton of thruster k), the thruster `roles` (nt) and the
    /// slack weights `dof_weights` (Q diagonal, nd, finite > 0).
    pub fn new(
        b: &[f64],
        n_dof: usize,
        roles: &[ThrusterRole],
        dof_weights: &[f64],
        settings: QpSettings,
    ) -> Result<Self, AllocError> {
        let layout = Layout::new(b, n_dof, roles)?;
        if dof_weights.len() != n_dof {
            return Err(AllocError::InvalidInput(format!(
                "{} slack weights for {n_dof} DOFs",
                dof_weights.len()
            )));
        }
        if let Some(i) = dof_weights
            .iter()
            .position(|q| !(q.is_finite() && *q > 0.0))
        {
            return Err(AllocError::InvalidInput(format!(
                "slack weight of DOF {i} must be finite and > 0, got {}",
                dof_weights[i]
            )));
        }
        let nd = layout.nd;
        let nt = layout.nt;
        let nf = layout.free.len();
        let bounded: Vec<usize> = layout
            .free
            .iter()
            .copied()
            .filter(|&k| layout.bounded(k))
            .collect();
        let nb = bounded.len();
        let nx = nf + nd;
        let m = nd + 2 * nb;

        // P = diag(W, Q), upper triangle = the diagonal.
        let mut p_val = Vec::with_capacity(nx);
        for &k in &layout.free {
            if let ThrusterRole::Free { weight, .. } = layout.roles[k] {
                p_val.push(weight);
            }
        }
        p_val.extend_from_slice(dof_weights);
        let p = CscMatrix::new(nx, nx, (0..=nx).collect(), (0..nx).collect(), p_val);

        // A by columns: free thruster j: rows 0..nd (B, zeros kept), then its two bound rows;
        // slack i: row i.
        let mut colptr = Vec::with_capacity(nx + 1);
        let mut rowval = Vec::new();
        let mut nzval = Vec::new();
        colptr.push(0);
        for &k in &layout.free {
            for i in 0..nd {
                rowval.push(i);
                nzval.push(layout.b[i * nt + k]);
            }
            if let Some(bi) = bounded.iter().position(|&x| x == k) {
                rowval.push(nd + 2 * bi);
                nzval.push(1.0);
                rowval.push(nd + 2 * bi + 1);
                nzval.push(-1.0);
            }
            colptr.push(rowval.len());
        }
        for i in 0..nd {
            rowval.push(i);
            nzval.push(1.0);
            colptr.push(rowval.len());
        }
        let a = CscMatrix::new(m, nx, colptr, rowval, nzval);

        let q = vec![0.0; nx];
        // Placeholder right-hand side (zero demand, limits ±1 N); replaced before every solve.
        let mut rhs = vec![0.0; m];
        for bi in 0..nb {
            rhs[nd + 2 * bi] = 1.0;
            rhs[nd + 2 * bi + 1] = 1.0;
        }
        let mut cones = vec![SupportedConeT::ZeroConeT(nd)];
        if nb > 0 {
            cones.push(SupportedConeT::NonnegativeConeT(2 * nb));
        }
        let solver = DefaultSolver::new(&p, &q, &a, &rhs, &cones, settings.clarabel()?)
            .map_err(|e| AllocError::Setup(format!("clarabel: {e}")))?;
        if !solver.is_data_update_allowed() {
            return Err(AllocError::Setup(
                "clarabel does not allow data updates for this problem".into(),
            ));
        }
        let shortcut = if settings.shortcut {
            let config = QpConfig {
                nd,
                nt,
                b: layout.b.clone(),
                roles: layout.roles.clone(),
                q: dof_weights.to_vec(),
            };
            Some(Shortcut {
                map: ActiveSetMap::new(&config, &ActiveSet::all_free(nf))?,
                rows: (0..nd).collect(),
                pinned: vec![0.0; nf],
                t: vec![0.0; nf],
            })
        } else {
            None
        };
        Ok(Allocator {
            tau_fixed: vec![0.0; nd],
            layout,
            bounded,
            solver,
            rhs,
            shortcut,
            last_shortcut: false,
            dof_weights: dof_weights.to_vec(),
        })
    }

    /// An allocator for `model`'s configuration matrix: thrusters with `fixed[k] == true` are
    /// held at a given thrust; the others are free with weight 1 N⁻², bounded by
    /// [`super::speed_limits`] (the spec's `max_speed`, else the inversion's speed cap); slack
    /// weights q_i = [`DEFAULT_SLACK_WEIGHT_RATIO`].
    pub fn for_model(
        model: &dyn VehicleModel,
        fixed: &[bool],
        settings: QpSettings,
    ) -> Result<Self, AllocError> {
        let (b, roles) = model_configuration(model, fixed)?;
        let q = vec![DEFAULT_SLACK_WEIGHT_RATIO; model.n_dof()];
        Allocator::new(&b, model.n_dof(), &roles, &q, settings)
    }

    /// As [`Allocator::for_model`] with relative per-DOF priorities (nd, positive): the slack
    /// weights are Q_i = DEFAULT_SLACK_WEIGHT_RATIO · p_i / max_j p_j, so the highest-priority
    /// DOF keeps the default ratio (larger ratios make clarabel fail on unattainable demands)
    /// and the others give way first.
    pub fn for_model_with_priority(
        model: &dyn VehicleModel,
        fixed: &[bool],
        priority: &[f64],
        settings: QpSettings,
    ) -> Result<Self, AllocError> {
        if priority.len() != model.n_dof() || priority.iter().any(|p| !(p.is_finite() && *p > 0.0))
        {
            return Err(AllocError::InvalidInput(format!(
                "priorities must be {} positive finite numbers, got {priority:?}",
                model.n_dof()
            )));
        }
        let c = qp_config(model, fixed, priority)?;
        Allocator::new(&c.b, c.nd, &c.roles, &c.q, settings)
    }

    /// Number of DOFs.
    pub fn n_dof(&self) -> usize {
        self.layout.nd
    }
    /// Interior-point iterations of the last solve (diagnostics; 0 when it was the shortcut's).
    pub fn last_iterations(&self) -> u32 {
        if self.last_shortcut {
            0
        } else {
            self.solver.solution.iterations
        }
    }
    /// Whether the last solve was the exact shortcut's (no bound active; module doc).
    pub fn last_used_shortcut(&self) -> bool {
        self.last_shortcut
    }
    /// Number of thrusters (free and fixed).
    pub fn n_thrusters(&self) -> usize {
        self.layout.nt
    }

    /// Solve for the demand `tau_d` (nd), with `limits[k] = (T_min, T_max)` (nt; N; used for
    /// bounded free thrusters, must be `(-inf, inf)` for unbounded free thrusters, ignored for
    /// fixed ones) and `fixed[k]` the thrust of each fixed thruster (nt; N; other entries
    /// ignored).
    pub fn solve(
        &mut self,
        tau_d: &[f64],
        limits: &[(f64, f64)],
        fixed: &[f64],
    ) -> Result<Allocation, AllocError> {
        let mut out = Allocation::new(self.layout.nd, self.layout.nt);
        self.solve_into(tau_d, limits, fixed, &mut out)?;
        Ok(out)
    }

    /// As [`Allocator::solve`], writing into a reused `out` (no allocation in this module).
    pub fn solve_into(
        &mut self,
        tau_d: &[f64],
        limits: &[(f64, f64)],
        fixed: &[f64],
        out: &mut Allocation,
    ) -> Result<(), AllocError> {
        self.layout.check_inputs(tau_d, limits, fixed)?;
        let nd = self.layout.nd;
        self.layout.tau_fixed(fixed, &mut self.tau_fixed);
        for i in 0..nd {
            self.rhs[i] = tau_d[i] - self.tau_fixed[i];
        }
        for (bi, &k) in self.bounded.iter().enumerate() {
            let (lo, hi) = limits[k];
            self.rhs[nd + 2 * bi] = hi;
            self.rhs[nd + 2 * bi + 1] = -lo;
        }
        if let Some(i) = self.rhs.iter().position(|v| !v.is_finite()) {
            return Err(AllocError::InvalidInput(format!(
                "right-hand side entry {i} overflowed ({})",
                self.rhs[i]
            )));
        }
        self.last_shortcut = false;
        if let Some(sc) = &mut self.shortcut {
            sc.map
                .free_thrusts(&sc.rows, &self.rhs[..nd], &sc.pinned, &mut sc.t);
            let inside = self.layout.free.iter().zip(&sc.t).all(|(&k, &t)| {
                t.is_finite() && (!self.layout.bounded(k) || (limits[k].0 <= t && t <= limits[k].1))
            });
            if inside {
                self.last_shortcut = true;
                self.layout
                    .finish(&sc.t, tau_d, limits, fixed, AllocStatus::Solved, out);
                return Ok(());
            }
        }
        self.solver
            .update_b(&self.rhs)
            .map_err(|e| AllocError::Setup(format!("clarabel data update: {e}")))?;
        self.solver.solve();
        let status = map_status(self.solver.solution.status, self.solver.solution.iterations)?;
        let nf = self.layout.free.len();
        let x = &self.solver.solution.x[..nf];
        if x.iter().any(|v| !v.is_finite()) {
            return Err(AllocError::Numerical(
                "clarabel returned a non-finite thrust".into(),
            ));
        }
        self.layout.finish(x, tau_d, limits, fixed, status, out);
        Ok(())
    }
}

impl Allocator {
    /// The demand's reach after a failed solve of (`tau_d`, `limits`, `fixed`) with the
    /// solver's `error` ([`Shortfall`]): the bounding box of the attainable set, whether τ_d
    /// is attainable, and the thrusters its least-squares thrusts drive past their limits.
    /// Not on the per-step path (it allocates and may solve a feasibility LP).
    pub fn shortfall(
        &self,
        tau_d: &[f64],
        limits: &[(f64, f64)],
        fixed: &[f64],
        error: &AllocError,
    ) -> Shortfall {
        let l = &self.layout;
        let reach = super::attainable::bounding_box(&l.b, l.nd, &l.roles, limits, fixed)
            .unwrap_or_else(|_| vec![(f64::NAN, f64::NAN); l.nd]);
        let attainable =
            super::attainable::is_attainable(&l.b, l.nd, &l.roles, limits, fixed, tau_d)
                .ok()
                .flatten();
        let mut beyond_limits = Vec::new();
        let config = QpConfig {
            nd: l.nd,
            nt: l.nt,
            b: l.b.clone(),
            roles: l.roles.clone(),
            q: self.dof_weights.clone(),
        };
        let nf = l.free.len();
        if let Ok(map) = ActiveSetMap::new(&config, &ActiveSet::all_free(nf)) {
            let mut tau_fixed = vec![0.0; l.nd];
            l.tau_fixed(fixed, &mut tau_fixed);
            let r: Vec<f64> = tau_d.iter().zip(&tau_fixed).map(|(t, f)| t - f).collect();
            let rows: Vec<usize> = (0..l.nd).collect();
            let mut t = vec![0.0; nf];
            map.free_thrusts(&rows, &r, &vec![0.0; nf], &mut t);
            for (&k, &tk) in l.free.iter().zip(&t) {
                let (lo, hi) = limits[k];
                if l.bounded(k) && !(lo <= tk && tk <= hi) {
                    beyond_limits.push((k, tk, lo, hi));
                }
            }
        }
        Shortfall {
            tau_d: tau_d.to_vec(),
            reach,
            attainable,
            beyond_limits,
            solver: error.to_string(),
        }
    }
}

/// Map a clarabel status to an outcome.
fn map_status(status: SolverStatus, iterations: u32) -> Result<AllocStatus, AllocError> {
    let msg = || format!("clarabel status {status:?} after {iterations} iterations");
    match status {
        SolverStatus::Solved => Ok(AllocStatus::Solved),
        SolverStatus::AlmostSolved => Ok(AllocStatus::AlmostSolved),
        SolverStatus::PrimalInfeasible
        | SolverStatus::AlmostPrimalInfeasible
        | SolverStatus::DualInfeasible
        | SolverStatus::AlmostDualInfeasible => Err(AllocError::Infeasible(msg())),
        SolverStatus::MaxIterations | SolverStatus::MaxTime => {
            Err(AllocError::IterationLimit(msg()))
        }
        SolverStatus::NumericalError | SolverStatus::InsufficientProgress => {
            Err(AllocError::Numerical(msg()))
        }
        SolverStatus::Unsolved | SolverStatus::CallbackTerminated => {
            Err(AllocError::Numerical(msg()))
        }
    }
}

/// The QP's data for `model` with `fixed` thrusters and per-DOF `priority` (nd, positive,
/// checked by the caller): B, roles (see [`model_configuration`]) and the slack weights
/// Q_i = [`DEFAULT_SLACK_WEIGHT_RATIO`] · p_i / max_j p_j. The one definition of the QP's
/// weights, shared by [`Allocator::for_model_with_priority`] and the linearization of the QP
/// ([`super::active_set`]).
pub fn qp_config(
    model: &dyn VehicleModel,
    fixed: &[bool],
    priority: &[f64],
) -> Result<QpConfig, AllocError> {
    let (b, roles) = model_configuration(model, fixed)?;
    let pmax = priority.iter().cloned().fold(0.0, f64::max);
    let q: Vec<f64> = priority
        .iter()
        .map(|p| DEFAULT_SLACK_WEIGHT_RATIO * p / pmax)
        .collect();
    Ok(QpConfig {
        nd: model.n_dof(),
        nt: model.n_thrusters(),
        b,
        roles,
        q,
    })
}

/// B (row-major nd×nt) of `model` and roles: `fixed[k]` → Fixed, else Free with weight 1 and
/// bounded (by [`super::speed_limits`]: the spec's `max_speed`, else the thrust inversion's
/// speed cap [`fathom_control::DEFAULT_MAX_SPEED`]).
pub(crate) fn model_configuration(
    model: &dyn VehicleModel,
    fixed: &[bool],
) -> Result<(Vec<f64>, Vec<ThrusterRole>), AllocError> {
    let nt = model.n_thrusters();
    if fixed.len() != nt {
        return Err(AllocError::InvalidInput(format!(
            "{} fixed flags for {nt} thrusters",
            fixed.len()
        )));
    }
    let mut b = vec![0.0; model.n_dof() * nt];
    model.configuration_matrix(&mut b);
    let roles = (0..nt)
        .map(|k| {
            if fixed[k] {
                ThrusterRole::Fixed
            } else {
                // Bounded by its speed limit, or by the inversion's speed cap without one.
                ThrusterRole::Free {
                    weight: 1.0,
                    bounded: true,
                }
            }
        })
        .collect();
    Ok((b, roles))
}
