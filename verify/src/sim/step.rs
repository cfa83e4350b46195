//! ONE control step, generic over the scalar type: reference sample → model terms → control
//! law → allocation → thrust inversion → propeller speeds for the plant. The simulator runs
//! it on `f64` ([`super::run`]); the closed-loop linearization of [`crate::stability`] runs
//! the same code on dual numbers, so its Jacobian is the derivative of exactly what is
//! simulated.
//!
//! At the plant state x (η; ν, body frame, SI) with controller state z and memory m:
//!
//! 1. Model terms of the controller's model at x (`control_terms`, one pass): η̇ = J(η)ν
//!    (kinematic rows of f_τ at τ = 0), M_θ, Λ, inflow V_a (m/s), and the fixed-speed thrusters' force
//!    τ_fix = Σ_k B_{:,k} T_k(n_k, V_a,k) (N, N·m).
//! 2. If the law reads an accelerometer: the PLANT's acceleration map η̈ = P τ + p₀ with the
//!    disturbance, p₀ ← p₀ + P d (an accelerometer measures the plant).
//! 3. The law ([`fathom_control::LawScalar::evaluate`]) gives τ_C, ż and d̂.
//! 4. Allocation: the inverse T_free = B\[C,free\]⁻¹ (τ_C − τ_fix,C)
//!    ([`crate::allocation::InverseAllocator::free_thrusts`]) or, on `f64` only, the QP, or
//!    (the linearization of a QP scenario) the QP's map for a fixed active set
//!    ([`crate::allocation::ActiveSetMap::free_thrusts`]).
//! 5. Thrust inversion n_k = n(T_k, V_a,k) (rev/s, [`fathom_control::invert_predicted`], warm-started and
//!    predicted from the last step's inversion; it also gives T_k(n_k, V_a,k); through
//!    [`fathom_control::command_speed`], as the deployed `Autopilot`).
//! 6. With a sampled memory: the plant's η̈ = P τ_plant + p₀ under these speeds, τ_plant from
//!    the plant's thrust at the plant's inflow.
//! 7. Anti-windup only ([`fathom_control::ControllerInfo::uses_achieved_force`]): the force
//!    the thrusters achieve, τ_ach = B T(n, V_a) (controller's model, commanded speeds), and
//!    the accelerometer under it, P τ_ach + p₀, go back to the law
//!    ([`fathom_control::ControlLaw::achieved`]), which corrects its state derivative
//!    ([`achieved_force`]). Simulator and linearization both pass here.
//!
//! How a scalar carries a model term is the one thing that differs ([`StepScalar`]): `f64`
//! takes the value and never calls a generated Jacobian; a dual number lifts g(x) with its
//! generated Jacobian G(x) onto the seeds of x (chain rule), and the inversion by the implicit
//! function ∂n = (∂T − (∂T/∂V_a) ∂V_a)/(∂T/∂n).

#![allow(clippy::needless_range_loop)] // index loops mirror the matrix formulas

use super::setup::Setup;
use crate::allocation::active_set::{pinned_thrust, ActiveSetMap, Bound};
use crate::allocation::{model_limits, Allocation, Allocator, LimitTable};
use crate::model::VehicleModel;
use crate::scenario::Allocation as Method;
use fathom_control::Dual;
use fathom_control::{command_speed, InversionError, Previous};
use fathom_control::{
    Achieved, ControlError, Controller, LawInput, LawOutput, LawScalar, ModelTerms,
};

/// A scalar the control step runs on: how a model term enters it.
pub trait StepScalar: LawScalar {
    /// Does this scalar carry derivatives (then the generated Jacobians are evaluated and
    /// non-differentiable points are errors)?
    const DERIVATIVES: bool;
    /// g(x) from its value `v` and gradient `grad` = ∂g/∂(independent variables) given as
    /// scalars `x` (chain rule onto their seeds). `f64`: `v`.
    fn lift(v: f64, grad: &[f64], x: &[Self]) -> Self;
    /// v + Σ_i a_i · s_i (the derivative part of a linear combination of scalars with an
    /// f64 value part `v`). `f64`: `v`.
    fn combine(v: f64, terms: &[(f64, Self)]) -> Self;
    /// The propeller speed `n` (rev/s) solving T(n, V_a) = `t` as a scalar: derivative by the
    /// implicit function, ∂n = (∂T − (∂T/∂V_a) ∂V_a)/(∂T/∂n). `f64`: `n`.
    fn inverted(n: f64, t: Self, va: Self, dtdn: f64, dtdva: f64) -> Self;
}

impl StepScalar for f64 {
    const DERIVATIVES: bool = false;
    #[inline]
    fn lift(v: f64, _grad: &[f64], _x: &[Self]) -> Self {
        v
    }
    #[inline]
    fn combine(v: f64, _terms: &[(f64, Self)]) -> Self {
        v
    }
    #[inline]
    fn inverted(n: f64, _t: Self, _va: Self, _dtdn: f64, _dtdva: f64) -> Self {
        n
    }
}

impl<const N: usize> StepScalar for Dual<N>
where
    Dual<N>: LawScalar,
{
    const DERIVATIVES: bool = true;
    #[inline]
    fn lift(v: f64, grad: &[f64], x: &[Self]) -> Self {
        let mut d = [0.0; N];
        for (g, xi) in grad.iter().zip(x) {
            if *g != 0.0 {
                for (o, s) in d.iter_mut().zip(xi.d.iter()) {
                    *o += g * s;
                }
            }
        }
        Dual { v, d }
    }
    #[inline]
    fn combine(v: f64, terms: &[(f64, Self)]) -> Self {
        let mut d = [0.0; N];
        for (a, s) in terms {
            for (o, b) in d.iter_mut().zip(s.d.iter()) {
                *o += a * b;
            }
        }
        Dual { v, d }
    }
    #[inline]
    fn inverted(n: f64, t: Self, va: Self, dtdn: f64, dtdva: f64) -> Self {
        let mut d = [0.0; N];
        for (o, (a, b)) in d.iter_mut().zip(t.d.iter().zip(va.d.iter())) {
            *o = (a - dtdva * b) / dtdn;
        }
        Dual { v: n, d }
    }
}

/// Why a control step failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum StepError {
    /// The control law could not be evaluated.
    #[error("{0}")]
    Control(#[from] ControlError),
    /// A demanded thrust could not be inverted.
    #[error("{0}")]
    Inversion(#[from] InversionError),
    /// The QP allocation failed, and why in terms of the demand's reach: whether it lies
    /// beyond what the thrusters can give, and the thrusters it drives past their limits.
    #[error("QP allocation: {}", .0.solver)]
    Shortfall(Box<crate::allocation::Shortfall>),
    /// The step is not differentiable here or not available on this scalar.
    #[error("{0}")]
    Undefined(String),
}

/// The two models of a step: the one the controller believes in (terms, τ_fix, thrust
/// inversion) and the vehicle that moves (accelerometer, the thrust it really makes). The
/// simulator passes the same model twice.
#[derive(Clone, Copy)]
pub struct Models<'a> {
    pub law: &'a dyn VehicleModel,
    pub plant: &'a dyn VehicleModel,
    /// The plant's configuration matrix B (nd×nt, row-major).
    pub plant_b: &'a [f64],
}

/// The reference and disturbance at the step's time.
#[derive(Clone, Copy, Debug)]
pub struct Sample<'a, S> {
    /// η_d, η̇_d, η̈_d (nd each; m, rad and their derivatives).
    pub eta_d: &'a [S],
    pub eta_d_dot: &'a [S],
    pub eta_d_ddot: &'a [S],
    /// Body-frame disturbance d (nd; N, N·m), seen by the accelerometer.
    pub d: &'a [f64],
}

/// The QP allocator and its per-step buffers (`allocation = "qp"`, `f64` only).
pub struct Qp {
    pub allocator: Allocator,
    pub tau_d: Vec<f64>,
    pub limits: Vec<(f64, f64)>,
    pub fixed: Vec<f64>,
    pub out: Allocation,
    /// The thrust limits through a [`LimitTable`] (O(1) per step, the simulator), or, when
    /// `None`, by the exact search [`model_limits`] (the linearization's trim).
    pub limit_table: Option<LimitTable>,
}

/// Preallocated buffers of one step; after [`step`] the public fields hold its results.
pub struct StepWork<S> {
    xv: Vec<f64>,
    zero_tau: Vec<f64>,
    /// η̇ = J(η)ν (nd).
    f0: Vec<f64>,
    j0: Vec<f64>,
    mt: Vec<f64>,
    dmt: Vec<f64>,
    la: Vec<f64>,
    dla: Vec<f64>,
    dva: Vec<f64>,
    p: Vec<f64>,
    p0: Vec<f64>,
    dp: Vec<f64>,
    dp0: Vec<f64>,
    pd: Vec<f64>,
    grad: Vec<f64>,
    pva: Vec<f64>,
    pdva: Vec<f64>,
    eta_dot: Vec<S>,
    lambda: Vec<S>,
    va_s: Vec<S>,
    tau_fixed: Vec<S>,
    /// g(η) = Λ(η, 0) for a law that reads it, and its scratch: the state [η; 0], M_θ, Λ
    /// and their Jacobians there.
    restoring: Vec<S>,
    x_rest: Vec<f64>,
    mt_rest: Vec<f64>,
    la_rest: Vec<f64>,
    dmt_rest: Vec<f64>,
    dla_rest: Vec<f64>,
    /// J(η)⁻¹ = M⁻¹ M_θ, for a law that reads it.
    j_inv: Vec<S>,
    accel_p: Vec<S>,
    accel_p0: Vec<S>,
    demand: Vec<S>,
    /// Free thrusts from the allocation (one per free thruster), N.
    pub t_free: Vec<S>,
    tau_plant: Vec<S>,
    tau_ach: Vec<S>,
    acc_ach: Vec<S>,
    /// M_θ at x (nd×nd).
    pub m_theta: Vec<S>,
    /// Inflow of the controller's model at x (nt), m/s.
    pub va: Vec<f64>,
    /// Propeller speeds (nt), rev/s: the fixed ones and the inverted free ones.
    pub n: Vec<S>,
    /// Thrusts of the controller's model at (n, V_a) (nt), N.
    pub thrust: Vec<f64>,
    /// Thrusters clamped to their speed limit at this step (the demand was unreachable;
    /// simulation only).
    pub saturated: Vec<bool>,
    /// The thrust the allocation demanded of each free thruster at this step, N.
    pub demanded: Vec<f64>,
    /// A free thruster is at a limit at this step: clamped by the inversion, or at a bound
    /// of the QP (its solution, or the active set of the linearization's map).
    pub limited: bool,
    /// The plant's η̈ under the command (nd; only computed when the law has memory).
    pub plant_acc: Vec<S>,
    /// The QP allocator, if the scenario asks for it.
    pub qp: Option<Qp>,
    /// The QP as the map of a fixed active set (the linearization of a QP scenario, any
    /// scalar; [`crate::allocation::active_set`]). Set after [`StepWork::new`].
    pub active_set: Option<ActiveSetMap>,
    /// Each thruster's last inversion, the predictor of the next one (nt; used only while
    /// the warm start is still the speed it found, see [`fathom_control::invert_predicted`]).
    prev: Vec<Option<Previous>>,
    /// The law's output at the last [`step`] (τ_C, a, U, d̂, ż; with anti-windup corrected
    /// for the achieved force). Kept here rather than returned, so the step loop reads it in
    /// place instead of moving it through each caller's `Result`.
    pub out: LawOutput<S>,
}

impl<S: StepScalar> StepWork<S> {
    /// Buffers for `setup` (and its QP allocator when given).
    pub fn new(setup: &Setup, qp: Option<Qp>) -> Self {
        let (nd, ns, nt) = (setup.nd, setup.ns, setup.nt);
        let z = |n: usize| vec![0.0; n];
        let zs = |n: usize| vec![S::zero(); n];
        StepWork {
            xv: z(ns),
            zero_tau: z(nd),
            f0: z(nd),
            j0: z(if S::DERIVATIVES { ns * ns } else { 0 }),
            mt: z(nd * nd),
            dmt: z(if S::DERIVATIVES { nd * nd * ns } else { 0 }),
            la: z(nd),
            dla: z(if S::DERIVATIVES { nd * ns } else { 0 }),
            dva: z(if S::DERIVATIVES { nt * ns } else { 0 }),
            p: z(nd * nd),
            p0: z(nd),
            dp: z(if S::DERIVATIVES {
                nd * nd * ns
            } else {
                ns * ns
            }),
            dp0: z(if S::DERIVATIVES { nd * ns } else { 0 }),
            pd: z(nd),
            grad: z(ns),
            pva: z(nt),
            pdva: z(if S::DERIVATIVES { nt * ns } else { 0 }),
            eta_dot: zs(nd),
            lambda: zs(nd),
            va_s: zs(nt),
            tau_fixed: zs(nd),
            restoring: zs(nd),
            x_rest: z(ns),
            mt_rest: z(nd * nd),
            la_rest: z(nd),
            dmt_rest: z(if S::DERIVATIVES { nd * nd * ns } else { 0 }),
            dla_rest: z(if S::DERIVATIVES { nd * ns } else { 0 }),
            j_inv: zs(nd * nd),
            accel_p: zs(nd * nd),
            accel_p0: zs(nd),
            demand: zs(nd),
            t_free: zs(setup.free_thrusters.len()),
            tau_plant: zs(nd),
            tau_ach: zs(nd),
            acc_ach: zs(nd),
            m_theta: zs(nd * nd),
            va: z(nt),
            n: zs(nt),
            thrust: z(nt),
            saturated: vec![false; nt],
            demanded: z(nt),
            limited: false,
            plant_acc: zs(nd),
            qp,
            active_set: None,
            prev: vec![None; nt],
            out: LawOutput::zero(),
        }
    }

    /// Are these buffers the sizes `setup` needs (states, DOFs, thrusters, free thrusters)?
    pub fn fits(&self, setup: &Setup) -> bool {
        self.xv.len() == setup.ns
            && self.zero_tau.len() == setup.nd
            && self.va.len() == setup.nt
            && self.t_free.len() == setup.free_thrusters.len()
    }

    /// Ready for a first step again, as [`StepWork::new`] without a QP allocator left it:
    /// clear what [`step`] carries from one step to the next (the inversion predictors, the
    /// saturation flags and demands, the allocation's QP or active-set map). The scratch
    /// buffers keep their contents: `step` writes each before it reads it.
    pub fn reset(&mut self) {
        self.prev.iter_mut().for_each(|p| *p = None);
        self.saturated.iter_mut().for_each(|s| *s = false);
        self.demanded.iter_mut().for_each(|d| *d = 0.0);
        self.qp = None;
        self.active_set = None;
    }

    /// Every scratch value NaN (a test's check that `step` reads nothing it did not write).
    #[cfg(test)]
    pub(crate) fn poison(&mut self) {
        let nan = f64::NAN;
        for v in [
            &mut self.xv,
            &mut self.f0,
            &mut self.j0,
            &mut self.mt,
            &mut self.dmt,
            &mut self.la,
            &mut self.dla,
            &mut self.dva,
            &mut self.p,
            &mut self.p0,
            &mut self.dp,
            &mut self.dp0,
            &mut self.pd,
            &mut self.grad,
            &mut self.pva,
            &mut self.pdva,
            &mut self.x_rest,
            &mut self.mt_rest,
            &mut self.la_rest,
            &mut self.dmt_rest,
            &mut self.dla_rest,
            &mut self.va,
            &mut self.thrust,
        ] {
            v.iter_mut().for_each(|x| *x = nan);
        }
        for v in [
            &mut self.eta_dot,
            &mut self.lambda,
            &mut self.va_s,
            &mut self.tau_fixed,
            &mut self.restoring,
            &mut self.j_inv,
            &mut self.accel_p,
            &mut self.accel_p0,
            &mut self.demand,
            &mut self.t_free,
            &mut self.tau_plant,
            &mut self.tau_ach,
            &mut self.acc_ach,
            &mut self.m_theta,
            &mut self.n,
            &mut self.plant_acc,
        ] {
            v.iter_mut().for_each(|x| *x = S::cst(nan));
        }
        self.out = LawOutput::filled(S::cst(nan));
    }
}

/// One control step at (x, z, mem) (module doc, steps 1–7). `warm`: thrust-inversion warm
/// starts (nt, rev/s), updated to the speeds found. `continuous`: the continuous-time view
/// of the law (see [`fathom_control::ControlLaw::evaluate`]). Results are in `w`, the law's
/// output in `w.out`.
#[allow(clippy::too_many_arguments)]
pub fn step<S: StepScalar>(
    models: Models<'_>,
    s: &Setup,
    ctrl: &dyn Controller,
    sample: &Sample<'_, S>,
    x: &[S],
    z: &[S],
    mem: &[S],
    continuous: bool,
    warm: &mut [f64],
    w: &mut StepWork<S>,
) -> Result<(), StepError> {
    let (nd, ns, nt) = (s.nd, s.ns, s.nt);
    let lm = models.law;
    for (o, xi) in w.xv.iter_mut().zip(x) {
        *o = xi.value();
    }
    let xv = &w.xv;
    // 1. η̇ = J(η)ν (kinematic rows of f_τ, independent of τ), M_θ, Λ, V_a, in one pass.
    lm.control_terms(xv, &mut w.f0, &mut w.mt, &mut w.la, &mut w.va);
    if S::DERIVATIVES {
        lm.dftau_dx(xv, &w.zero_tau, &mut w.j0);
        lm.fl_terms_jacobian(xv, &mut w.dmt, &mut w.dla);
        lm.dinflow_dx(xv, &mut w.dva);
    }
    for i in 0..nd {
        w.eta_dot[i] = S::lift(w.f0[i], row(&w.j0, i, ns), x);
        w.lambda[i] = S::lift(w.la[i], row(&w.dla, i, ns), x);
    }
    for r in 0..nd * nd {
        w.m_theta[r] = S::lift(w.mt[r], row(&w.dmt, r, ns), x);
    }
    for k in 0..nt {
        w.va_s[k] = S::lift(w.va[k], row(&w.dva, k, ns), x);
    }
    // τ_fix of the fixed-speed thrusters at the current inflow.
    for v in w.tau_fixed.iter_mut() {
        *v = S::zero();
    }
    for k in 0..nt {
        if let Some(nk) = s.fixed_speed[k] {
            let t = lm.thrust(k, nk, w.va[k]);
            let tk = if S::DERIVATIVES {
                let (_, dtdva) = lm.dthrust(k, nk, w.va[k]);
                S::combine(t, &[(dtdva, w.va_s[k])])
            } else {
                S::cst(t)
            };
            for i in 0..nd {
                w.tau_fixed[i] += tk * s.b[i * nt + k];
            }
            w.n[k] = S::cst(nk);
            w.thrust[k] = t;
            warm[k] = nk;
        }
    }
    // g(η) = Λ(η, ν = 0), for a law that compensates the restoring forces (its derivatives
    // through η only).
    let rest = ctrl.needs_restoring();
    if rest {
        w.x_rest.iter_mut().for_each(|v| *v = 0.0);
        w.x_rest[..nd].copy_from_slice(&xv[..nd]);
        lm.fl_terms(&w.x_rest, &mut w.mt_rest, &mut w.la_rest);
        if S::DERIVATIVES {
            lm.fl_terms_jacobian(&w.x_rest, &mut w.dmt_rest, &mut w.dla_rest);
        }
        for i in 0..nd {
            let grad = row(&w.dla_rest, i, ns);
            w.restoring[i] = S::lift(w.la_rest[i], &grad[..grad.len().min(nd)], x);
        }
    }
    // J(η)⁻¹ = M⁻¹ M_θ, for a law that works in the body frame.
    let kin = ctrl.needs_kinematics();
    if kin {
        fathom_control::kinematics_inverse(&s.m_inv, &w.m_theta, nd, &mut w.j_inv);
    }
    // 2. The plant's acceleration map with the disturbance (accelerometer).
    let need_map = ctrl.needs_accel_map() || ctrl.n_memory() > 0;
    if need_map {
        accel_map(models.plant, s, sample.d, x, w)?;
    }
    // 3. The law.
    let map = ctrl.needs_accel_map();
    {
        let inp = LawInput {
            eta: &x[..nd],
            eta_dot: &w.eta_dot,
            eta_d: sample.eta_d,
            eta_d_dot: sample.eta_d_dot,
            eta_d_ddot: sample.eta_d_ddot,
            terms: ModelTerms {
                m_theta: &w.m_theta,
                lambda: &w.lambda,
                tau_fixed: &w.tau_fixed,
                restoring: if rest { &w.restoring } else { &[] },
                j_inv: if kin { &w.j_inv } else { &[] },
            },
            accel_p: if map { &w.accel_p } else { &[] },
            accel_p0: if map { &w.accel_p0 } else { &[] },
        };
        S::evaluate(ctrl, &inp, z, mem, continuous, &mut w.out)?;
    }
    // 4. Allocation of the controlled rows.
    let st = ctrl.structure();
    let nc = st.n_controlled();
    if let Some(qp) = w.qp.as_mut() {
        if S::DERIVATIVES {
            return Err(StepError::Undefined(
                "QP allocation is not linearized yet (use allocation = \"inverse\")".into(),
            ));
        }
        // Demand: τ_C on the controlled rows, τ_fix on the others.
        for i in 0..nd {
            qp.tau_d[i] = w.tau_fixed[i].value();
        }
        for (i, &c) in st.controlled.iter().enumerate() {
            qp.tau_d[c] = w.out.tau_c[i].value();
        }
        for k in 0..nt {
            qp.fixed[k] = if s.fixed_speed[k].is_some() {
                w.thrust[k]
            } else {
                0.0
            };
        }
        match qp.limit_table.as_mut() {
            Some(table) => table.model_limits(lm, &w.va, &mut qp.limits),
            None => model_limits(lm, &w.va, &mut qp.limits),
        }
        if let Err(e) = qp
            .allocator
            .solve_into(&qp.tau_d, &qp.limits, &qp.fixed, &mut qp.out)
        {
            // With the slack the QP is feasible for every demand: a failure is the solver's
            // (in practice a demand far beyond the thrusters' reach). Say which.
            let why = qp.allocator.shortfall(&qp.tau_d, &qp.limits, &qp.fixed, &e);
            return Err(StepError::Shortfall(Box::new(why)));
        }
        w.limited = false;
        for (j, &k) in s.free_thrusters.iter().enumerate() {
            let t = qp.out.thrusts[k];
            w.t_free[j] = S::cst(t);
            let (lo, hi) = qp.limits[k];
            let near = |b: f64| (t - b).abs() <= 1e-9 * (1.0 + b.abs());
            w.limited |= near(lo) || near(hi);
        }
    } else if let Some(map) = w.active_set.as_ref() {
        // The QP's map for its active set at the trim: T_F = K (r − B_P T_P), T_P at its
        // bound T_b(V_a) (derivative ∂T/∂V_a at the bound's speed).
        for (i, &c) in st.controlled.iter().enumerate() {
            w.demand[i] = w.out.tau_c[i] - w.tau_fixed[c];
        }
        let mut t_bound = vec![S::zero(); map.free().len()];
        for (j, &k) in map.free().iter().enumerate() {
            let b = map.set.bounds[j];
            if b != Bound::Free {
                let (t, dtdva) = pinned_thrust(lm, k, b, w.va[k]).map_err(StepError::Undefined)?;
                t_bound[j] = S::combine(t, &[(dtdva, w.va_s[k])]);
            }
        }
        map.free_thrusts(&st.controlled, &w.demand[..nc], &t_bound, &mut w.t_free);
        w.limited = map.set.bounds.iter().any(|&b| b != Bound::Free);
    } else if let Some(inv) = s.inverse.as_ref() {
        for (i, &c) in st.controlled.iter().enumerate() {
            w.demand[i] = w.out.tau_c[i] - w.tau_fixed[c];
        }
        inv.free_thrusts(&w.demand[..nc], &mut w.t_free);
        w.limited = false;
    } else {
        return Err(StepError::Undefined(
            "no allocation: the scenario resolved neither the inverse nor the QP".into(),
        ));
    }
    // 5. Thrust inversion; on f64 (the simulator) a demand beyond the speed limit is clamped
    //    to the limit and flagged in `w.saturated`. The linearization refuses it, except with
    //    the pseudo-inverse, whose allocation clips each thrust at its limit by definition:
    //    there a clipped thruster runs at its limit speed, a constant (zero derivative).
    let clamp = !S::DERIVATIVES || s.allocation == Method::PseudoInverse;
    for (j, &k) in s.free_thrusters.iter().enumerate() {
        let tk = w.t_free[j];
        w.demanded[k] = tk.value();
        let c = command_speed(lm, k, tk.value(), w.va[k], warm[k], &mut w.prev[k], clamp)?;
        w.saturated[k] = c.saturated;
        w.limited |= c.saturated;
        let (nk, thrust_k) = (c.speed, c.thrust);
        w.n[k] = if S::DERIVATIVES && c.saturated {
            S::cst(nk)
        } else if S::DERIVATIVES {
            let (dtdn, dtdva) = lm.dthrust(k, nk, w.va[k]);
            if dtdn.abs() <= 1e-12 || !dtdn.is_finite() || !dtdva.is_finite() {
                return Err(StepError::Undefined(format!(
                    "thruster `{}` runs at n = {nk} rev/s with inflow {} m/s where ∂T/∂n = {dtdn}: \
                     the thrust inversion is not differentiable there (the linearization is undefined)",
                    s.thruster_names[k], w.va[k]
                )));
            }
            // ∂n = (∂T − (∂T/∂V_a) ∂V_a) / (∂T/∂n).
            S::inverted(nk, tk, w.va_s[k], dtdn, dtdva)
        } else {
            S::cst(nk)
        };
        warm[k] = nk;
        w.thrust[k] = thrust_k;
    }
    // 6. The plant's η̈ under this command, for a sampled memory.
    if ctrl.n_memory() > 0 {
        plant_acceleration(models, s, x, w);
    }
    // 7. The achieved force back to an anti-windup law.
    if ctrl.uses_achieved_force() {
        achieved_force(lm, s, ctrl, need_map, w)?;
    }
    Ok(())
}

/// Step 7: τ_ach = B T_k(n_k, V_a,k) over all thrusters (controller's model; on duals T_k
/// carries ∂T/∂n ∂n + ∂T/∂V_a ∂V_a), the accelerometer P τ_ach + p₀ (+ P d) when the map was
/// built, then the law's [`fathom_control::ControlLaw::achieved`] correction of `w.out`.
fn achieved_force<S: StepScalar>(
    lm: &dyn VehicleModel,
    s: &Setup,
    ctrl: &dyn Controller,
    have_map: bool,
    w: &mut StepWork<S>,
) -> Result<(), StepError> {
    let (nd, nt) = (s.nd, s.nt);
    for v in w.tau_ach.iter_mut() {
        *v = S::zero();
    }
    for k in 0..nt {
        let tk = if S::DERIVATIVES {
            let (dtdn, dtdva) = lm.dthrust(k, w.n[k].value(), w.va[k]);
            S::combine(w.thrust[k], &[(dtdn, w.n[k]), (dtdva, w.va_s[k])])
        } else {
            S::cst(w.thrust[k])
        };
        for i in 0..nd {
            w.tau_ach[i] += tk * s.b[i * nt + k];
        }
    }
    if have_map {
        for i in 0..nd {
            let mut a = w.accel_p0[i];
            for j in 0..nd {
                a += w.accel_p[i * nd + j] * w.tau_ach[j];
            }
            w.acc_ach[i] = a;
        }
    }
    let ach = Achieved {
        tau: &w.tau_ach,
        eta_ddot: if have_map { &w.acc_ach } else { &[] },
        terms: ModelTerms {
            m_theta: &w.m_theta,
            lambda: &w.lambda,
            tau_fixed: &w.tau_fixed,
            restoring: if ctrl.needs_restoring() {
                &w.restoring
            } else {
                &[]
            },
            j_inv: if ctrl.needs_kinematics() {
                &w.j_inv
            } else {
                &[]
            },
        },
        limited: w.limited,
    };
    S::achieved(ctrl, &ach, &mut w.out)?;
    Ok(())
}

/// Row `i` of a row-major matrix with `cols` columns, or `&[]` if it was not evaluated.
#[inline]
fn row(m: &[f64], i: usize, cols: usize) -> &[f64] {
    m.get(i * cols..(i + 1) * cols).unwrap_or(&[])
}

/// P, p₀ + P d of the plant into `w.accel_p`, `w.accel_p0`. On `f64`, a model that does not
/// provide the map (NaN) gets it from the kinematic rows of ∂f_τ/∂x: J = ∂(Jν)/∂ν,
/// J̇ν = ∂(Jν)/∂η · η̇, P = J M⁻¹, p₀ = J̇ν + J ν̇|_{τ=0}; with derivatives it is an error.
fn accel_map<S: StepScalar>(
    plant: &dyn VehicleModel,
    s: &Setup,
    d: &[f64],
    x: &[S],
    w: &mut StepWork<S>,
) -> Result<(), StepError> {
    let (nd, ns) = (s.nd, s.ns);
    let xv = &w.xv;
    plant.accel_map(xv, &mut w.p, &mut w.p0);
    if S::DERIVATIVES {
        plant.accel_map_jacobian(xv, &mut w.dp, &mut w.dp0);
        if w.p
            .iter()
            .chain(&w.p0)
            .chain(&w.dp)
            .chain(&w.dp0)
            .any(|v| !v.is_finite())
        {
            return Err(StepError::Undefined(
                "the plant model provides no (finite) acceleration map P, p0 for the exact accelerometer".into(),
            ));
        }
    } else if w.p.iter().chain(w.p0.iter()).any(|v| !v.is_finite()) {
        // Fallback from ∂f_τ/∂x (the plant is the law's model on this path: the simulator).
        let a_jac = &mut w.dp;
        plant.dftau_dx(xv, &w.zero_tau, a_jac);
        plant.xdot_tau(xv, &w.zero_tau, &mut w.grad);
        let xd0 = &w.grad;
        for i in 0..nd {
            let mut p0 = 0.0;
            for j in 0..nd {
                p0 += a_jac[i * ns + j] * xd0[j] + a_jac[i * ns + nd + j] * xd0[nd + j];
            }
            w.p0[i] = p0;
            for j in 0..nd {
                let mut v = 0.0;
                for l in 0..nd {
                    v += a_jac[i * ns + nd + l] * s.m_inv[l * nd + j];
                }
                w.p[i * nd + j] = v;
            }
        }
    }
    // p₀ + P d (and its gradient ∂p₀ + Σ_j ∂P_ij d_j).
    for i in 0..nd {
        let mut v = 0.0;
        for j in 0..nd {
            v += w.p[i * nd + j] * d[j];
        }
        w.pd[i] = w.p0[i] + v;
    }
    for r in 0..nd * nd {
        w.accel_p[r] = S::lift(w.p[r], row(&w.dp, r, ns), x);
    }
    for i in 0..nd {
        if S::DERIVATIVES {
            for c in 0..ns {
                let mut g = 0.0;
                for j in 0..nd {
                    g += w.dp[(i * nd + j) * ns + c] * d[j];
                }
                w.grad[c] = w.dp0[i * ns + c] + g;
            }
        }
        w.accel_p0[i] = S::lift(w.pd[i], &w.grad, x);
    }
    Ok(())
}

/// η̈ = P τ_plant + p₀ + P d with τ_plant = B_plant T_plant(n, V_a,plant(x)) into
/// `w.plant_acc` (all nd rows).
fn plant_acceleration<S: StepScalar>(models: Models<'_>, s: &Setup, x: &[S], w: &mut StepWork<S>) {
    let (nd, ns, nt) = (s.nd, s.ns, s.nt);
    let plant = models.plant;
    plant.inflow(&w.xv, &mut w.pva);
    if S::DERIVATIVES {
        plant.dinflow_dx(&w.xv, &mut w.pdva);
    }
    for v in w.tau_plant.iter_mut() {
        *v = S::zero();
    }
    for k in 0..nt {
        let nk = w.n[k].value();
        let t = plant.thrust(k, nk, w.pva[k]);
        let tk = if S::DERIVATIVES {
            let vak = S::lift(w.pva[k], row(&w.pdva, k, ns), x);
            let (dn, dv) = plant.dthrust(k, nk, w.pva[k]);
            S::combine(t, &[(dn, w.n[k]), (dv, vak)])
        } else {
            S::cst(t)
        };
        for i in 0..nd {
            w.tau_plant[i] += tk * models.plant_b[i * nt + k];
        }
    }
    for i in 0..nd {
        let mut a = w.accel_p0[i];
        for j in 0..nd {
            a += w.accel_p[i * nd + j] * w.tau_plant[j];
        }
        w.plant_acc[i] = a;
    }
}
