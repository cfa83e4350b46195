//! The step loop: fixed-step RK4 of the plant ẋ = f(x, n) + [0; M⁻¹ d(t)] under a controller.
//!
//! Under zero-order hold (`controller_evaluation = "zoh"`, the default) the controller is
//! evaluated once at the start of each step t_k: reference sample, model terms, control law,
//! inverse allocation T_free = B\[C,free\]⁻¹ (τ_C − τ_fix,C) and thrust inversion n = T⁻¹(T, V_a)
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

use super::log::Rows;
use super::rk4::Rk4;
use super::setup::Setup;
use super::step::{step, Models, Qp, Sample, StepError, StepWork};
use super::{SimError, SimLog};
use crate::allocation::{Allocation, Allocator, LimitTable, QpSettings};
use crate::indices::{
    from_integrals, power_integrand, tracking_integrand, tracking_scale, EnergySource, Integrals,
    Metrics, INTEGRANDS,
};
use crate::model::VehicleModel;
use crate::scenario::{Allocation as ScenarioAllocation, Evaluation};
use fathom_control::{by_size, solve_in_place, Lu};
use fathom_control::{Controller, MAX_DOF};

/// Preallocated buffers for one run: created once before the first step, so the step loop
/// itself does not allocate (`verify/tests/sim_no_alloc.rs`).
struct Work {
    eta_d: Vec<f64>,
    eta_d_dot: Vec<f64>,
    eta_d_ddot: Vec<f64>,
    zero_tau: Vec<f64>,
    /// The disturbance d(t) at the time `dist_t` (cached: the RK4 stages and the control
    /// step ask for it at the same times).
    d: Vec<f64>,
    dist_t: Option<f64>,
    /// The plant's M⁻¹ d(t) at the time `forcing_t` (nd; the RK4 stages at t + dt/2 share it).
    m_inv_d: Vec<f64>,
    forcing_t: Option<f64>,
    /// Does the law read the plant (an accelerometer or a sampled memory: d(t) needed)?
    reads_plant: bool,
    /// Has the plant motor-lag speed states ([`super::actuator`])?
    lag: bool,
    /// Thrust-inversion warm starts (the previous speeds), rev/s.
    warm: Vec<f64>,
    /// What a log row or the energy integral records of the thrusters: shaft speeds
    /// (rev/s), thrust (N) and torque (N·m), nt each; generalized force, nd.
    row_n: Vec<f64>,
    row_thrust: Vec<f64>,
    row_torque: Vec<f64>,
    row_tau: Vec<f64>,
    /// d̂ as a force and at acceleration level (nd each), for a log row.
    row_d_hat: Vec<f64>,
    row_d_hat_acc: Vec<f64>,
    /// Per controlled DOF: its model DOF index and the tracking scale (180/π for rotations).
    tracked: Vec<(usize, f64)>,
    /// The control step's buffers and results (speeds, thrusts, inflow, M_θ, plant η̈).
    step: StepWork<f64>,
}

impl Work {
    fn new(model: &dyn VehicleModel, s: &Setup, ctrl: &dyn Controller) -> Result<Self, SimError> {
        let (nd, nt) = (s.nd, s.nt);
        let warm: Vec<f64> = (0..nt).map(|k| s.fixed_speed[k].unwrap_or(0.0)).collect();
        let qp = match s.allocation {
            ScenarioAllocation::Inverse | ScenarioAllocation::PseudoInverse => None,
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
                    limit_table: Some(LimitTable::sharing(model, s.limit_nodes.clone())),
                })
            }
        };
        let mut step = StepWork::new(s, qp);
        step.n.copy_from_slice(&warm);
        let tracked = ctrl
            .structure()
            .controlled
            .iter()
            .map(|&c| (c, tracking_scale(&s.dof_names[c])))
            .collect();
        Ok(Work {
            eta_d: vec![0.0; nd],
            eta_d_dot: vec![0.0; nd],
            eta_d_ddot: vec![0.0; nd],
            zero_tau: vec![0.0; nd],
            d: vec![0.0; nd],
            dist_t: None,
            m_inv_d: vec![0.0; nd],
            forcing_t: None,
            reads_plant: ctrl.needs_accel_map() || ctrl.n_memory() > 0,
            lag: s.speed_state.iter().any(Option::is_some),
            warm,
            row_n: vec![0.0; nt],
            row_thrust: vec![0.0; nt],
            row_torque: vec![0.0; nt],
            row_tau: vec![0.0; nd],
            row_d_hat: vec![0.0; nd],
            row_d_hat_acc: vec![0.0; nd],
            tracked,
            step,
        })
    }

    /// d(t) into `self.d` (recomputed only when `t` differs from the last call's).
    fn disturbance(&mut self, s: &Setup, t: f64) {
        if self.dist_t != Some(t) {
            s.disturbance_at(t, &mut self.d);
            self.dist_t = Some(t);
        }
    }

    /// The plant's M⁻¹ d(t) into `self.m_inv_d` (`ps`: the plant's set-up; recomputed only
    /// when `t` differs from the last call's).
    fn forcing(&mut self, s: &Setup, ps: &Setup, t: f64) {
        if self.forcing_t != Some(t) {
            self.disturbance(s, t);
            let (m_inv, d, out) = (&ps.m_inv, &self.d, &mut self.m_inv_d);
            by_size!(f64, ps.nd, |nd| mat_vec(nd, m_inv, d, out));
            self.forcing_t = Some(t);
        }
    }
}

/// out = M d for the row-major nd×nd `m` (each row's sum from 0, in column order; nd a
/// constant where `by_size!` passes one).
#[inline(always)]
fn mat_vec(nd: usize, m: &[f64], d: &[f64], out: &mut [f64]) {
    let (m, d, out) = (&m[..nd * nd], &d[..nd], &mut out[..nd]);
    for i in 0..nd {
        let mut v = 0.0;
        for j in 0..nd {
            v += m[i * nd + j] * d[j];
        }
        out[i] = v;
    }
}

/// One full controller evaluation at (t, x, z, mem) by the one control step of
/// [`super::step`] (the plant is the controller's model here): fills `w.step` (the law's
/// output, speeds, thrusts, inflow, M_θ and, with a sampled memory, the plant's η̈).
#[allow(clippy::too_many_arguments)]
fn command(
    model: &dyn VehicleModel,
    s: &Setup,
    plant: Plant<'_>,
    ctrl: &dyn Controller,
    t: f64,
    x: &[f64],
    z: &[f64],
    mem: &[f64],
    w: &mut Work,
) -> Result<(), SimError> {
    s.reference_at(t, &mut w.eta_d, &mut w.eta_d_dot, &mut w.eta_d_ddot);
    if w.reads_plant {
        w.disturbance(s, t);
    }
    let models = Models {
        law: model,
        plant: plant.model,
        plant_b: &plant.setup.b,
    };
    let sample = Sample {
        eta_d: &w.eta_d,
        eta_d_dot: &w.eta_d_dot,
        eta_d_ddot: &w.eta_d_ddot,
        d: &w.d,
    };
    step(
        models,
        s,
        ctrl,
        &sample,
        x,
        z,
        mem,
        false,
        &mut w.warm,
        &mut w.step,
    )
    .map_err(|e| match e {
        StepError::Control(source) => SimError::Control { t, source },
        StepError::Inversion(source) => SimError::Inversion {
            t,
            thruster: fathom_control::thruster_of(&source)
                .and_then(|k| s.thruster_names.get(k).cloned())
                .unwrap_or_default(),
            source,
        },
        StepError::Shortfall(why) => shortfall_error(s, t, &why),
        StepError::Undefined(message) => SimError::Allocation {
            t,
            reason: "the allocation is undefined at this state".into(),
            message,
        },
    })
}

/// A failed QP solve at time `t` as what it is: [`SimError::Saturated`] when the demand lies
/// beyond what the thrusters can give, else [`SimError::Allocation`] (the solver failed on a
/// demand within reach, or attainability is undecided).
fn shortfall_error(s: &Setup, t: f64, why: &crate::allocation::Shortfall) -> SimError {
    match why.attainable {
        Some(false) => SimError::Saturated {
            t,
            demand: s
                .dof_names
                .iter()
                .cloned()
                .zip(why.tau_d.iter().copied())
                .collect(),
            reach: s
                .dof_names
                .iter()
                .zip(why.tau_d.iter().zip(&why.reach))
                .filter(|(_, (v, (lo, hi)))| **v < *lo || **v > *hi)
                .map(|(d, (_, (lo, hi)))| (d.clone(), *lo, *hi))
                .collect(),
            thrusters: why
                .beyond_limits
                .iter()
                .map(|&(k, tk, lo, hi)| (s.thruster_names[k].clone(), tk, lo, hi))
                .collect(),
            solver: why.solver.clone(),
        },
        Some(true) => SimError::Allocation {
            t,
            reason: "the demand is within the thrusters' reach".into(),
            message: why.solver.clone(),
        },
        None => SimError::Allocation {
            t,
            reason: "whether the thrusters can give the demand is undecided".into(),
            message: why.solver.clone(),
        },
    }
}

/// The vehicle that moves, with its set-up (B and M⁻¹ of its own parameters). The simulator
/// of a nominal run passes the controller's model; a Monte Carlo sample a perturbed one.
#[derive(Clone, Copy)]
pub struct Plant<'a> {
    /// The model whose dynamics are integrated (perturbed parameters in a Monte Carlo).
    pub model: &'a dyn VehicleModel,
    /// Its set-up: B, M⁻¹ and the scenario's indices for this model.
    pub setup: &'a Setup,
}

/// ẋ = f(x, n) + [0; M⁻¹ d(t)] of the plant (`m_inv_d`: M⁻¹ d(t), nd, [`Work::forcing`]).
fn plant_xdot(model: &dyn VehicleModel, x: &[f64], n: &[f64], m_inv_d: &[f64], out: &mut [f64]) {
    model.xdot(x, n, out);
    let nd = m_inv_d.len();
    for (o, v) in out[nd..2 * nd].iter_mut().zip(m_inv_d) {
        *o += v;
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
    // Columns of M_θ⁻¹ for the controlled DOFs (M_θ factored once).
    let mut lu = Lu::<f64, MAX_DOF>::new();
    let a = lu.matrix_mut();
    for r in 0..nd {
        a[r][..nd].copy_from_slice(&m_theta[r * nd..(r + 1) * nd]);
    }
    if !lu.factor(nd) {
        return;
    }
    let mut inv_cc = [[0.0; MAX_DOF]; MAX_DOF];
    for (j, &cj) in st.controlled.iter().enumerate() {
        let mut e = [0.0; MAX_DOF];
        e[cj] = 1.0;
        lu.solve(&mut e);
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

/// Add dt to the saturated time of every thruster clamped at this step; note the first.
fn record_saturation(log: &mut SimLog, w: &StepWork<f64>, t: f64, dt: f64) {
    for (k, &sat) in w.saturated.iter().enumerate() {
        if sat {
            log.saturated_time[k] += dt;
            if log.first_saturation[k].is_none() {
                log.first_saturation[k] = Some(super::log::Saturation {
                    t,
                    demand: w.demanded[k],
                    speed: w.n[k],
                    thrust: w.thrust[k],
                });
            }
        }
    }
}

/// The thrusters as a log row records them, into `w.row_n`, `w.row_torque` (and, with a
/// motor lag, `w.row_thrust`): the commanded speeds, or with a motor lag the shaft speeds of
/// the state ([`super::actuator`]) and the plant's thrust there; the plant's torque
/// Q_k(n_k, V_a,k) at the inflow of the control step. Called once per step that is logged or
/// integrated (the torque is needed nowhere else).
fn thruster_row(plant: &dyn VehicleModel, s: &Setup, x: &[f64], w: &mut Work) {
    if w.lag {
        super::actuator::shaft_speeds(&s.speed_state, x, &w.step.n, &mut w.row_n);
        for k in 0..s.nt {
            w.row_thrust[k] = plant.thrust(k, w.row_n[k], w.step.va[k]);
        }
    } else {
        w.row_n.copy_from_slice(&w.step.n);
    }
    for k in 0..s.nt {
        w.row_torque[k] = plant.torque(k, w.row_n[k], w.step.va[k]);
    }
}

/// Append the row of step time `t` to the log (after [`thruster_row`]).
#[allow(clippy::too_many_arguments)]
fn push_sample(
    log: &mut SimLog,
    s: &Setup,
    ctrl: &dyn Controller,
    t: f64,
    x: &[f64],
    w: &mut Work,
) {
    let (nd, nt) = (s.nd, s.nt);
    let st = ctrl.structure();
    log.t.push(t);
    log.x.push(x);
    log.reference.push(&w.eta_d);
    // τ = B T of the thrust the row records (with a motor lag: at the shaft speeds).
    let thrust: &[f64] = if w.lag { &w.row_thrust } else { &w.step.thrust };
    for i in 0..nd {
        w.row_tau[i] = (0..nt).map(|k| s.b[i * nt + k] * thrust[k]).sum();
    }
    log.tau.push(&w.row_tau);
    log.thrust.push(thrust);
    log.speed.push(&w.row_n);
    log.torque.push(&w.row_torque);
    for v in w.row_d_hat_acc.iter_mut() {
        *v = 0.0;
    }
    for (i, &c) in st.controlled.iter().enumerate() {
        w.row_d_hat_acc[c] = w.step.out.d_hat[i];
    }
    d_hat_force(
        s,
        ctrl,
        &w.step.m_theta,
        &w.step.out.d_hat,
        &mut w.row_d_hat,
    );
    log.d_hat.push(&w.row_d_hat);
    log.d_hat_acc.push(&w.row_d_hat_acc);
    w.disturbance(s, t);
    log.d_true.push(&w.d);
}

/// Add this step to the log's running index integrals ([`super::log::Integrals`], after
/// [`thruster_row`]): the integrands `metrics` forms from a logged row, the power
/// of each thruster from `energy`.
fn integrate(log: &mut SimLog, energy: &EnergySource, s: &Setup, t: f64, x: &[f64], w: &Work) {
    let mut y = [0.0; INTEGRANDS];
    let nc = w.tracked.len();
    for (j, &(i, scale)) in w.tracked.iter().enumerate() {
        y[j] = tracking_integrand(scale, w.eta_d[i], x[i]);
    }
    let power = |abs: bool| -> f64 {
        let row = (0..s.nt).map(|k| (w.row_n[k], w.row_torque[k]));
        power_integrand(energy, row, abs)
    };
    y[nc] = power(false);
    y[nc + 1] = power(true);
    log.integrals.add(t, &y[..nc + 2]);
}

/// Refuse a state that is non-finite ([`SimError::NonFinite`]) or beyond the range of the
/// model's kinematics (`pitch`: the index of θ when roll or yaw is modelled alongside it,
/// [`euler_pitch`]; [`SimError::Attitude`] once cos θ ≤ 0).
fn check_state(s: &Setup, pitch: Option<usize>, t: f64, x: &[f64]) -> Result<(), SimError> {
    if let Some(i) = x.iter().position(|v| !v.is_finite()) {
        return Err(SimError::NonFinite {
            t,
            state: s.state_names[i].clone(),
            value: x[i],
        });
    }
    if let Some(i) = pitch {
        if x[i].cos() <= 0.0 {
            return Err(SimError::Attitude {
                t,
                state: s.state_names[i].clone(),
                value: x[i],
            });
        }
    }
    Ok(())
}

/// The state index of θ when the model's kinematics are singular at |θ| = 90°: pitch modelled
/// with roll or yaw (zyx Euler angles, T(Θ) with tan θ and 1/cos θ). With pitch alone
/// (θ̇ = q) every θ is in range.
fn euler_pitch(model: &dyn VehicleModel) -> Option<usize> {
    use crate::model::PlantExt;
    use model_spec::Dof;
    let dofs = model.dofs();
    let pitch = dofs.iter().position(|d| *d == Dof::Pitch)?;
    dofs.iter()
        .any(|d| matches!(d, Dof::Roll | Dof::Yaw))
        .then_some(pitch)
}

/// Run one controller on a resolved scenario (the plant is the controller's model).
pub fn run(
    model: &dyn VehicleModel,
    s: &Setup,
    ctrl: &dyn Controller,
    evaluation: Evaluation,
) -> Result<SimLog, SimError> {
    run_on_plant(model, s, Plant { model, setup: s }, ctrl, evaluation)
}

/// Run one controller designed on `model` (its terms, τ_fix and thrust inversion) against
/// another `plant` (its dynamics, thrust, torque and the disturbance's M⁻¹): the Monte Carlo
/// of [`super::monte_carlo`]. `plant.setup` must come from the same scenario.
pub fn run_on_plant(
    model: &dyn VehicleModel,
    s: &Setup,
    plant: Plant<'_>,
    ctrl: &dyn Controller,
    evaluation: Evaluation,
) -> Result<SimLog, SimError> {
    let every = super::log::decimation(s.n_steps);
    run_on_plant_every(model, s, plant, ctrl, evaluation, every)
}

/// [`run_on_plant`] logging a row every `log_every` steps (and the last step; at least 1),
/// the indices still integrated at every step when `log_every > 1` ([`super::log`]).
pub fn run_on_plant_every(
    model: &dyn VehicleModel,
    s: &Setup,
    plant: Plant<'_>,
    ctrl: &dyn Controller,
    evaluation: Evaluation,
    log_every: usize,
) -> Result<SimLog, SimError> {
    run_logged(model, s, plant, ctrl, evaluation, log_every).map_err(|e| e.error)
}

/// A run that stopped before its end: why, and the log of the steps before the failure
/// (`None` when it failed before its first step).
#[derive(Clone, Debug)]
pub struct Stopped {
    /// Why the run stopped.
    pub error: SimError,
    /// The rows logged before the failure (the last row is the last step whose control
    /// command and state were complete).
    pub log: Option<Box<SimLog>>,
}

/// [`run_on_plant`] keeping the log of a run that fails ([`Stopped`]): what `fathom
/// simulate --monte-carlo N --sample I` writes for a failed sample.
pub fn run_on_plant_until_failure(
    model: &dyn VehicleModel,
    s: &Setup,
    plant: Plant<'_>,
    ctrl: &dyn Controller,
    evaluation: Evaluation,
) -> Result<SimLog, Stopped> {
    let every = super::log::decimation(s.n_steps);
    run_logged(model, s, plant, ctrl, evaluation, every)
}

/// The step loop logging a row every `log_every` steps.
fn run_logged(
    model: &dyn VehicleModel,
    s: &Setup,
    plant: Plant<'_>,
    ctrl: &dyn Controller,
    evaluation: Evaluation,
    log_every: usize,
) -> Result<SimLog, Stopped> {
    let shaft = EnergySource::default();
    run_loop(
        model,
        s,
        plant,
        ctrl,
        evaluation,
        Keep::Rows(log_every.max(1)),
        &shaft,
    )
}

/// The indices of one run without its log: what a Monte Carlo sample needs.
#[derive(Clone, Debug, PartialEq)]
pub struct RunIndices {
    /// J per controlled DOF, J_E and the energy ([`Metrics`]), equal bit for
    /// bit to `metrics::compute_with` on the log of the same run.
    pub metrics: Metrics,
    /// Time each thruster spent clamped to its speed limit (nt; s), as
    /// [`SimLog::saturated_time`].
    pub saturated_time: Vec<f64>,
}

/// [`run_on_plant`] keeping no rows: the indices are integrated in the
/// step loop (the same trapezoidal sums, term by term, as `metrics::compute_with` forms
/// from the logged rows, so the values are equal bit for bit) with each thruster's power from
/// `energy`. The Monte Carlo of [`super::monte_carlo`] runs this.
pub fn run_indices(
    model: &dyn VehicleModel,
    s: &Setup,
    plant: Plant<'_>,
    ctrl: &dyn Controller,
    evaluation: Evaluation,
    energy: &EnergySource,
) -> Result<RunIndices, SimError> {
    let log =
        run_loop(model, s, plant, ctrl, evaluation, Keep::Indices, energy).map_err(|e| e.error)?;
    Ok(RunIndices {
        metrics: from_integrals(&log.controlled, &log.integrals, energy, s.nt),
        saturated_time: log.saturated_time,
    })
}

/// What the step loop keeps besides the saturation record.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Keep {
    /// A row every k-th step (k ≥ 1) and the last; the integrals too when k > 1.
    Rows(usize),
    /// Only the integrals of the indices, at every step.
    Indices,
}

/// The step loop. Everything it writes is allocated before the first step (the rows reserved
/// for every logged step, the buffers of [`Work`]); the loop itself allocates nothing on the
/// inverse-allocation path (the QP path: clarabel's solve allocates internally).
fn run_loop(
    model: &dyn VehicleModel,
    s: &Setup,
    plant: Plant<'_>,
    ctrl: &dyn Controller,
    evaluation: Evaluation,
    keep: Keep,
    energy: &EnergySource,
) -> Result<SimLog, Stopped> {
    let ps = plant.setup;
    let (nd, ns, nt) = (s.nd, s.ns, s.nt);
    let nz = ctrl.n_states();
    let ny = ns + nz;
    let dt = s.dt;
    let stopped = |error| Stopped { error, log: None };
    let mut w = Work::new(model, s, ctrl).map_err(stopped)?;
    let pitch = euler_pitch(plant.model);
    let mut y = vec![0.0; ny];
    y[..ns].copy_from_slice(&s.x0);
    let mut mem = vec![0.0; ctrl.n_memory()];
    {
        let mut xd = vec![0.0; ns];
        plant.model.xdot_tau(&s.x0, &w.zero_tau, &mut xd);
        let (_, z) = y.split_at_mut(ns);
        ctrl.init(&xd[..nd], z, &mut mem);
    }
    check_state(s, pitch, 0.0, &y[..ns]).map_err(stopped)?;
    let (rows, log_every) = match keep {
        Keep::Rows(k) => (true, k.max(1)),
        Keep::Indices => (false, 1),
    };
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
        saturated_time: vec![0.0; nt],
        first_saturation: vec![None; nt],
        log_every,
        integrals: Integrals::new(w.tracked.len()),
        ..SimLog::default()
    };
    // Integrate the indices at every step unless every step is logged (then
    // crate::metrics forms them from the rows).
    let integrating = !rows || log_every > 1;
    if rows {
        // At most MAX_LOG_ROWS rows (decimated above that, super::log), reserved here.
        let cap = s.n_steps / log_every + 2;
        log.t.reserve(cap);
        log.x = Rows::with_capacity(ns, cap);
        log.reference = Rows::with_capacity(nd, cap);
        log.tau = Rows::with_capacity(nd, cap);
        log.thrust = Rows::with_capacity(nt, cap);
        log.speed = Rows::with_capacity(nt, cap);
        log.torque = Rows::with_capacity(nt, cap);
        log.d_hat = Rows::with_capacity(nd, cap);
        log.d_hat_acc = Rows::with_capacity(nd, cap);
        log.d_true = Rows::with_capacity(nd, cap);
    }
    // One integrator over the plant state (ZOH) or over plant and controller (per stage).
    let mut rk4 = Rk4::<f64>::new(match evaluation {
        Evaluation::Zoh => ns,
        Evaluation::PerStage => ny,
    });
    let mut n_held = vec![0.0; nt];

    // The steps, in a closure so that a failure keeps the log of the steps before it.
    let mut steps = || -> Result<(), SimError> {
        for step in 0..=s.n_steps {
            let t = step as f64 * dt;
            let (x, z) = y.split_at(ns);
            command(model, s, plant, ctrl, t, x, z, &mem, &mut w)?;
            let logged = rows && log.keeps(step, s.n_steps);
            if integrating || logged {
                thruster_row(plant.model, s, x, &mut w);
            }
            if integrating {
                integrate(&mut log, energy, s, t, x, &w);
            }
            if logged {
                push_sample(&mut log, s, ctrl, t, x, &mut w);
            }
            if step == s.n_steps {
                break;
            }
            record_saturation(&mut log, &w.step, t, dt);
            match evaluation {
                Evaluation::Zoh => {
                    n_held.copy_from_slice(&w.step.n);
                    rk4.step(t, dt, &mut y[..ns], |_, ts, xs, k| {
                        w.forcing(s, ps, ts);
                        plant_xdot(plant.model, xs, &n_held, &w.m_inv_d, k);
                        Ok::<(), SimError>(())
                    })?;
                    for j in 0..nz {
                        y[ns + j] += dt * w.step.out.zdot[j];
                    }
                }
                Evaluation::PerStage => {
                    // Stage 1 is the evaluation just logged.
                    rk4.step(t, dt, &mut y, |i, ts, ys, k| {
                        if i > 0 {
                            command(
                                model,
                                s,
                                plant,
                                ctrl,
                                ts,
                                &ys[..ns],
                                &ys[ns..],
                                &mem,
                                &mut w,
                            )?;
                        }
                        n_held.copy_from_slice(&w.step.n);
                        w.forcing(s, ps, ts);
                        plant_xdot(plant.model, &ys[..ns], &n_held, &w.m_inv_d, &mut k[..ns]);
                        k[ns..].copy_from_slice(&w.step.out.zdot[..nz]);
                        Ok::<(), SimError>(())
                    })?;
                }
            }
            if ctrl.n_memory() > 0 {
                ctrl.update_memory(&w.step.plant_acc, &mut mem);
            }
            check_state(s, pitch, t + dt, &y[..ns])?;
        }
        Ok(())
    };
    match steps() {
        Ok(()) => Ok(log),
        Err(error) => Err(Stopped {
            error,
            log: Some(Box::new(log)),
        }),
    }
}
