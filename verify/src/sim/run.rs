//! The step loop: fixed-step RK4 of the plant ẋ = f(x, n) + [0; M⁻¹ d(t)] under a controller.
//!
//! Under zero-order hold (`controller_evaluation = "zoh"`, the default) the controller is
//! evaluated once at the start of each step t_k: reference sample, model terms, control law,
//! inverse allocation T_free = B[C,free]⁻¹ (τ_C − τ_fix,C) and thrust inversion n = T⁻¹(T, V_a)
//! at the inflow of x_k (warm-started from the previous speeds). The propeller speeds are held
//! over [t_k, t_k + dt] while the plant is integrated by one RK4 step (thrust then follows
//! the inflow within the step, as on a real vehicle with speed-controlled propellers). The
//! controller state is advanced exactly for the held input: ξ_{k+1} = ξ_k + dt U_k (and
//! forward Euler for a filtered-acceleration state). `"per_stage"` evaluates the whole chain
//! at every RK4 stage and integrates the controller state with the plant.
//!
//! With `allocation = "qp"` the QP allocator of [`crate::allocation`] replaces the inverse:
//! it is asked for τ_C on the controlled rows and τ_fix on the others, within the thrust
//! limits of speed-limited thrusters at the current inflow (the law then takes K = 0).
//!
//! The run is deterministic and stops with [`SimError::NonFinite`] at the first non-finite
//! state.

#![allow(clippy::needless_range_loop)] // index loops mirror the matrix formulas

use super::rk4::Rk4;
use super::setup::Setup;
use super::{SimError, SimLog};
use crate::allocation::{model_limits, Allocation, Allocator, QpSettings};
use crate::control::{Controller, LawInput, LawOutput, ModelTerms, MAX_DOF};
use crate::inversion::invert_thrust;
use crate::model::VehicleModel;
use crate::scalar::solve_in_place;
use crate::scenario::{Allocation as ScenarioAllocation, Evaluation};

/// Preallocated buffers for one run.
struct Work {
    eta_d: Vec<f64>,
    eta_d_dot: Vec<f64>,
    eta_d_ddot: Vec<f64>,
    xd0: Vec<f64>,
    zero_tau: Vec<f64>,
    m_theta: Vec<f64>,
    lambda: Vec<f64>,
    tau_fixed: Vec<f64>,
    va: Vec<f64>,
    thrust: Vec<f64>,
    n: Vec<f64>,
    a_jac: Vec<f64>,
    accel_p: Vec<f64>,
    accel_p0: Vec<f64>,
    d: Vec<f64>,
    tau_actual: Vec<f64>,
    plant_acc: Vec<f64>,
    /// τ_C − τ_fix,C (nC) and the free thrusters' thrusts (n_free), N.
    demand: Vec<f64>,
    t_free: Vec<f64>,
    /// QP allocation (`allocation = "qp"`): the allocator and its per-step inputs/outputs.
    qp: Option<Qp>,
}

struct Qp {
    allocator: Allocator,
    tau_d: Vec<f64>,
    limits: Vec<(f64, f64)>,
    fixed: Vec<f64>,
    out: Allocation,
}

impl Work {
    fn new(model: &dyn VehicleModel, s: &Setup) -> Result<Self, SimError> {
        let (nd, ns, nt) = (s.nd, s.ns, s.nt);
        let mut n = vec![0.0; nt];
        for k in 0..nt {
            n[k] = s.fixed_speed[k].unwrap_or(0.0);
        }
        let qp = match s.allocation {
            ScenarioAllocation::Inverse => None,
            ScenarioAllocation::Qp => {
                let fixed: Vec<bool> = s.fixed_speed.iter().map(|f| f.is_some()).collect();
                let allocator = Allocator::for_model_with_priority(
                    model,
                    &fixed,
                    &s.priority,
                    QpSettings::default(),
                )
                .map_err(|e| SimError::Setup(format!("QP allocation: {e}")))?;
                Some(Qp {
                    allocator,
                    tau_d: vec![0.0; nd],
                    limits: vec![(f64::NEG_INFINITY, f64::INFINITY); nt],
                    fixed: vec![0.0; nt],
                    out: Allocation::new(nd, nt),
                })
            }
        };
        Ok(Work {
            qp,
            eta_d: vec![0.0; nd],
            eta_d_dot: vec![0.0; nd],
            eta_d_ddot: vec![0.0; nd],
            xd0: vec![0.0; ns],
            zero_tau: vec![0.0; nd],
            m_theta: vec![0.0; nd * nd],
            lambda: vec![0.0; nd],
            tau_fixed: vec![0.0; nd],
            va: vec![0.0; nt],
            thrust: vec![0.0; nt],
            n,
            a_jac: vec![0.0; ns * ns],
            accel_p: vec![0.0; nd * nd],
            accel_p0: vec![0.0; nd],
            d: vec![0.0; nd],
            tau_actual: vec![0.0; nd],
            plant_acc: vec![0.0; nd],
            demand: vec![0.0; nd],
            t_free: vec![0.0; s.free_thrusters.len()],
        })
    }
}

/// One full controller evaluation at (t, x, z, mem): fills `w.n`, `w.thrust`, `w.va`,
/// `w.tau_actual`, and (when the controller needs it) the plant acceleration map and
/// `w.plant_acc`, the plant's η̈ under this command.
#[allow(clippy::too_many_arguments)]
fn command(
    model: &dyn VehicleModel,
    s: &Setup,
    ctrl: &dyn Controller,
    t: f64,
    x: &[f64],
    z: &[f64],
    mem: &[f64],
    w: &mut Work,
) -> Result<LawOutput<f64>, SimError> {
    let (nd, nt) = (s.nd, s.nt);
    s.reference_at(t, &mut w.eta_d, &mut w.eta_d_dot, &mut w.eta_d_ddot);
    // η̇ = J ν (kinematic rows, independent of τ) and ν̇ at τ = 0.
    model.xdot_tau(x, &w.zero_tau, &mut w.xd0);
    model.fl_terms(x, &mut w.m_theta, &mut w.lambda);
    model.inflow(x, &mut w.va);
    for v in w.tau_fixed.iter_mut() {
        *v = 0.0;
    }
    for k in 0..nt {
        if let Some(n) = s.fixed_speed[k] {
            let tk = model.thrust(k, n, w.va[k]);
            w.n[k] = n;
            w.thrust[k] = tk;
            for i in 0..nd {
                w.tau_fixed[i] += s.b[i * nt + k] * tk;
            }
        }
    }
    let need_map = ctrl.needs_accel_map();
    if need_map {
        s.disturbance_at(t, &mut w.d);
        accel_map(model, s, x, w);
    }
    let inp = LawInput {
        eta: &x[..nd],
        eta_dot: &w.xd0[..nd],
        eta_d: &w.eta_d,
        eta_d_dot: &w.eta_d_dot,
        eta_d_ddot: &w.eta_d_ddot,
        terms: ModelTerms {
            m_theta: &w.m_theta,
            lambda: &w.lambda,
            tau_fixed: &w.tau_fixed,
        },
        accel_p: if need_map { &w.accel_p } else { &[] },
        accel_p0: if need_map { &w.accel_p0 } else { &[] },
    };
    let out = ctrl
        .evaluate_f64(&inp, z, mem, false)
        .map_err(|source| SimError::Control { t, source })?;
    // Allocation of the controlled rows, then thrust inversion.
    let st = ctrl.structure();
    let nc = st.n_controlled();
    if let Some(qp) = w.qp.as_mut() {
        // Demand: τ_C on the controlled rows, τ_fix on the others.
        qp.tau_d.copy_from_slice(&w.tau_fixed);
        for (i, &c) in st.controlled.iter().enumerate() {
            qp.tau_d[c] = out.tau_c[i];
        }
        for k in 0..nt {
            qp.fixed[k] = if s.fixed_speed[k].is_some() {
                w.thrust[k]
            } else {
                0.0
            };
        }
        model_limits(model, &w.va, &mut qp.limits);
        qp.allocator
            .solve_into(&qp.tau_d, &qp.limits, &qp.fixed, &mut qp.out)
            .map_err(|e| SimError::Setup(format!("QP allocation at t = {t} s: {e}")))?;
    }
    if let Some(qp) = w.qp.as_ref() {
        for (j, &k) in s.free_thrusters.iter().enumerate() {
            w.t_free[j] = qp.out.thrusts[k];
        }
    } else if let Some(inv) = s.inverse.as_ref() {
        for (i, &c) in st.controlled.iter().enumerate() {
            w.demand[i] = out.tau_c[i] - w.tau_fixed[c];
        }
        inv.free_thrusts(&w.demand[..nc], &mut w.t_free);
    } else {
        return Err(SimError::Setup(
            "no allocation: the scenario resolved neither the inverse nor the QP".into(),
        ));
    }
    for (j, &k) in s.free_thrusters.iter().enumerate() {
        let n = invert_thrust(model, k, w.t_free[j], w.va[k], w.n[k])
            .map_err(|source| SimError::Inversion { t, source })?;
        w.n[k] = n;
        w.thrust[k] = model.thrust(k, n, w.va[k]);
    }
    for i in 0..nd {
        w.tau_actual[i] = (0..nt).map(|k| s.b[i * nt + k] * w.thrust[k]).sum();
    }
    if need_map {
        for i in 0..nd {
            let mut v = w.accel_p0[i];
            for j in 0..nd {
                v += w.accel_p[i * nd + j] * w.tau_actual[j];
            }
            w.plant_acc[i] = v;
        }
    }
    Ok(out)
}

/// The plant acceleration map η̈ = P τ + p0 including the disturbance in `w.d`
/// (p0 += P d). From [`VehicleModel::accel_map`]; for a model that does not provide it (NaN),
/// from the kinematic rows of ∂f_τ/∂x: J = ∂(Jν)/∂ν, J̇ν = ∂(Jν)/∂η · η̇, P = J M⁻¹,
/// p0 = J̇ν + J ν̇|_{τ=0}.
fn accel_map(model: &dyn VehicleModel, s: &Setup, x: &[f64], w: &mut Work) {
    let (nd, ns) = (s.nd, s.ns);
    model.accel_map(x, &mut w.accel_p, &mut w.accel_p0);
    if w.accel_p
        .iter()
        .chain(w.accel_p0.iter())
        .any(|v| !v.is_finite())
    {
        model.dftau_dx(x, &w.zero_tau, &mut w.a_jac);
        for i in 0..nd {
            let mut p0 = 0.0;
            for j in 0..nd {
                p0 += w.a_jac[i * ns + j] * w.xd0[j] + w.a_jac[i * ns + nd + j] * w.xd0[nd + j];
            }
            w.accel_p0[i] = p0;
            for j in 0..nd {
                let mut v = 0.0;
                for l in 0..nd {
                    v += w.a_jac[i * ns + nd + l] * s.m_inv[l * nd + j];
                }
                w.accel_p[i * nd + j] = v;
            }
        }
    }
    for i in 0..nd {
        let mut v = 0.0;
        for j in 0..nd {
            v += w.accel_p[i * nd + j] * w.d[j];
        }
        w.accel_p0[i] += v;
    }
}

/// ẋ = f(x, n) + [0; M⁻¹ d(t)].
fn plant(
    model: &dyn VehicleModel,
    s: &Setup,
    t: f64,
    x: &[f64],
    n: &[f64],
    d: &mut [f64],
    out: &mut [f64],
) {
    let nd = s.nd;
    model.xdot(x, n, out);
    s.disturbance_at(t, d);
    for i in 0..nd {
        let mut v = 0.0;
        for j in 0..nd {
            v += s.m_inv[i * nd + j] * d[j];
        }
        out[nd + i] += v;
    }
}

/// Disturbance estimate as the body-frame force with zero uncontrolled components that
/// produces the acceleration d̂ on the controlled axes: f_C = ((M_θ⁻¹)_CC)⁻¹ d̂.
fn d_hat_force(
    s: &Setup,
    ctrl: &dyn Controller,
    m_theta: &[f64],
    d_hat: &[f64; MAX_DOF],
    out: &mut [f64],
) {
    let nd = s.nd;
    let st = ctrl.structure();
    let nc = st.n_controlled();
    for v in out.iter_mut() {
        *v = 0.0;
    }
    if d_hat[..nc].iter().all(|v| *v == 0.0) {
        return;
    }
    // Columns of M_θ⁻¹ for the controlled DOFs.
    let mut inv_cc = [[0.0; MAX_DOF]; MAX_DOF];
    for (j, &cj) in st.controlled.iter().enumerate() {
        let mut a = [[0.0; MAX_DOF]; MAX_DOF];
        for r in 0..nd {
            for c in 0..nd {
                a[r][c] = m_theta[r * nd + c];
            }
        }
        let mut e = [0.0; MAX_DOF];
        e[cj] = 1.0;
        if !solve_in_place(nd, &mut a, &mut e) {
            return;
        }
        for (i, &ci) in st.controlled.iter().enumerate() {
            inv_cc[i][j] = e[ci];
        }
    }
    let mut f = *d_hat;
    if solve_in_place(nc, &mut inv_cc, &mut f) {
        for (i, &ci) in st.controlled.iter().enumerate() {
            out[ci] = f[i];
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn push_sample(
    log: &mut SimLog,
    model: &dyn VehicleModel,
    s: &Setup,
    ctrl: &dyn Controller,
    t: f64,
    x: &[f64],
    out: &LawOutput<f64>,
    w: &mut Work,
) {
    let nd = s.nd;
    let st = ctrl.structure();
    log.t.push(t);
    log.x.push(x.to_vec());
    log.reference.push(w.eta_d.clone());
    log.tau.push(w.tau_actual.clone());
    log.thrust.push(w.thrust.clone());
    log.speed.push(w.n.clone());
    log.torque.push(
        (0..s.nt)
            .map(|k| model.torque(k, w.n[k], w.va[k]))
            .collect(),
    );
    let mut acc = vec![0.0; nd];
    for (i, &c) in st.controlled.iter().enumerate() {
        acc[c] = out.d_hat[i];
    }
    let mut force = vec![0.0; nd];
    d_hat_force(s, ctrl, &w.m_theta, &out.d_hat, &mut force);
    log.d_hat.push(force);
    log.d_hat_acc.push(acc);
    s.disturbance_at(t, &mut w.d);
    log.d_true.push(w.d.clone());
}

fn check_finite(s: &Setup, t: f64, x: &[f64]) -> Result<(), SimError> {
    if let Some(i) = x.iter().position(|v| !v.is_finite()) {
        return Err(SimError::NonFinite {
            t,
            state: s.state_names[i].clone(),
            value: x[i],
        });
    }
    Ok(())
}

/// Run one controller on a resolved scenario.
pub fn run(
    model: &dyn VehicleModel,
    s: &Setup,
    ctrl: &dyn Controller,
    evaluation: Evaluation,
) -> Result<SimLog, SimError> {
    let (nd, ns) = (s.nd, s.ns);
    let nz = ctrl.n_states();
    let ny = ns + nz;
    let dt = s.dt;
    let mut w = Work::new(model, s)?;
    let mut y = vec![0.0; ny];
    y[..ns].copy_from_slice(&s.x0);
    let mut mem = vec![0.0; ctrl.n_memory()];
    {
        let mut xd = vec![0.0; ns];
        model.xdot_tau(&s.x0, &w.zero_tau, &mut xd);
        let (_, z) = y.split_at_mut(ns);
        ctrl.init(&xd[..nd], z, &mut mem);
    }
    check_finite(s, 0.0, &y[..ns])?;
    let mut log = SimLog {
        controller: ctrl.name().to_string(),
        state_names: s.state_names.clone(),
        dof_names: s.dof_names.clone(),
        controlled: ctrl
            .structure()
            .controlled
            .iter()
            .map(|&c| s.dof_names[c].clone())
            .collect(),
        thruster_names: s.thruster_names.clone(),
        ..SimLog::default()
    };
    let cap = s.n_steps + 1;
    for v in [
        &mut log.x,
        &mut log.reference,
        &mut log.tau,
        &mut log.thrust,
        &mut log.speed,
        &mut log.torque,
        &mut log.d_hat,
        &mut log.d_hat_acc,
        &mut log.d_true,
    ] {
        v.reserve(cap);
    }
    log.t.reserve(cap);
    // One integrator over the plant state (ZOH) or over plant and controller (per stage).
    let mut rk4 = Rk4::<f64>::new(match evaluation {
        Evaluation::Zoh => ns,
        Evaluation::PerStage => ny,
    });
    let mut dbuf = vec![0.0; nd];
    let mut n_held = vec![0.0; s.nt];

    for step in 0..=s.n_steps {
        let t = step as f64 * dt;
        let (x, z) = y.split_at(ns);
        let out = command(model, s, ctrl, t, x, z, &mem, &mut w)?;
        push_sample(&mut log, model, s, ctrl, t, x, &out, &mut w);
        if step == s.n_steps {
            break;
        }
        match evaluation {
            Evaluation::Zoh => {
                n_held.copy_from_slice(&w.n);
                rk4.step(t, dt, &mut y[..ns], |_, ts, xs, k| {
                    plant(model, s, ts, xs, &n_held, &mut dbuf, k);
                    Ok::<(), SimError>(())
                })?;
                for j in 0..nz {
                    y[ns + j] += dt * out.zdot[j];
                }
            }
            Evaluation::PerStage => {
                // Stage 1 is the evaluation just logged.
                rk4.step(t, dt, &mut y, |i, ts, ys, k| {
                    let o = if i == 0 {
                        out
                    } else {
                        command(model, s, ctrl, ts, &ys[..ns], &ys[ns..], &mem, &mut w)?
                    };
                    n_held.copy_from_slice(&w.n);
                    plant(model, s, ts, &ys[..ns], &n_held, &mut dbuf, &mut k[..ns]);
                    k[ns..].copy_from_slice(&o.zdot[..nz]);
                    Ok::<(), SimError>(())
                })?;
            }
        }
        if ctrl.n_memory() > 0 {
            ctrl.update_memory(&w.plant_acc, &mut mem);
        }
        check_finite(s, t + dt, &y[..ns])?;
    }
    Ok(log)
}
