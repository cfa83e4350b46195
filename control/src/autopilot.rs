//! The control step a vehicle computer runs: measurement and reference in, propeller speeds
//! out, with no heap on the step and no `std`.
//!
//! [`Autopilot::step`] at the measured state x = [η; ν] (body frame x forward / y starboard /
//! z down; m, rad, m/s, rad/s) and the reference sample (η_d, η̇_d, η̈_d):
//!
//! 1. the model terms at x (`Plant::control_terms`): η̇ = J(η)ν, M_θ, Λ and the inflow V_a,
//!    and the fixed-speed thrusters' force τ_fix = Σ_k B_{:,k} T_k(n_k, V_a,k);
//! 2. the law ([`ControlLaw::evaluate`], its sampled view) gives τ_C and the derivative ż of
//!    its states;
//! 3. inverse allocation T_free = B[C, free]⁻¹ (τ_C − τ_fix,C) ([`InverseMap`]);
//! 4. thrust inversion n_k = n(T_k, V_a,k) ([`crate::command_speed`], warm-started and predicted
//!    from the last step); a demand beyond the speed limit is clamped to the limit and
//!    flagged ([`Autopilot::saturated`]);
//! 5. with anti-windup, the force the thrusters achieve, τ_ach = B T(n, V_a), back to the law;
//! 6. the controller state advanced for the held command, z ← z + dt ż.
//!
//! These are the operations, in the same order, of the simulator's control step under
//! zero-order hold with inverse allocation (`verify::sim`), so the speeds are those of
//! `fathom simulate` bit for bit (`examples/deploy-controller`'s test). The first step
//! initialises the law's states from η̇(0) = J(η)ν, as the simulator does from x(0).
//!
//! A law that reads the plant's exact acceleration map or a previous-step accelerometer
//! ([`crate::ControllerInfo::needs_accel_map`], a sampled memory) is refused: the map includes
//! the unknown disturbance, so it exists only in simulation. The α-UDE's filtered
//! accelerometer and FL run here.

// Index loops over several parallel per-DOF / per-thruster arrays read clearer than zips.
#![allow(clippy::needless_range_loop)]

use crate::allocation::{AllocError, InverseMap, ThrusterRole};
use crate::inversion::{command_speed, InversionError, Previous};
use crate::law::{Achieved, ControlError, ControlLaw, LawInput, LawOutput};
use crate::pfl::{kinematics_inverse, ModelTerms, Structure, Uncontrolled, MAX_DOF};
use alloc::format;
use alloc::string::String;
use alloc::vec;
use alloc::vec::Vec;
use core::fmt;
use fathom_plant::Plant;

/// The reference sample of one step (nd entries each, the model's DOF order; entries of
/// uncontrolled DOFs are ignored).
#[derive(Clone, Copy, Debug)]
pub struct Reference<'a> {
    /// η_d (m, rad).
    pub eta_d: &'a [f64],
    /// η̇_d (m/s, rad/s).
    pub eta_d_dot: &'a [f64],
    /// η̈_d (m/s², rad/s²).
    pub eta_d_ddot: &'a [f64],
}

/// Why an autopilot could not be set up or could not compute a command.
#[derive(Clone, Debug, PartialEq)]
pub enum AutopilotError {
    /// The model, law and allocation do not fit together (set-up only).
    Setup(String),
    /// The allocation could not be set up (singular B[C, free], bad sizes).
    Allocation(AllocError),
    /// A measurement or reference entry is NaN or infinite.
    NonFinite {
        /// `"measurement"` or `"reference"`.
        what: &'static str,
        /// The entry.
        index: usize,
    },
    /// A measurement or reference of the wrong length.
    Length {
        /// `"measurement"` or `"reference"`.
        what: &'static str,
        /// Entries expected.
        expected: usize,
        /// Entries given.
        got: usize,
    },
    /// The time step is negative or not finite (s).
    TimeStep(f64),
    /// The control law could not be evaluated.
    Control(ControlError),
    /// A demanded thrust could not be inverted.
    Inversion(InversionError),
}

impl fmt::Display for AutopilotError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AutopilotError::Setup(m) => write!(f, "autopilot set-up: {m}"),
            AutopilotError::Allocation(e) => write!(f, "autopilot allocation: {e}"),
            AutopilotError::NonFinite { what, index } => {
                write!(f, "{what}: entry {index} is not finite")
            }
            AutopilotError::Length {
                what,
                expected,
                got,
            } => write!(f, "{what}: {got} entries, expected {expected}"),
            AutopilotError::TimeStep(dt) => {
                write!(f, "time step {dt} s: must be finite and not negative")
            }
            AutopilotError::Control(e) => write!(f, "{e}"),
            AutopilotError::Inversion(e) => write!(f, "{e}"),
        }
    }
}

impl core::error::Error for AutopilotError {}

impl From<AllocError> for AutopilotError {
    fn from(e: AllocError) -> Self {
        AutopilotError::Allocation(e)
    }
}

/// The PFL structure and the inverse allocation of a vehicle for the DOFs `controlled`
/// (indices into the model's DOFs, in the order the law takes them), the thrusters held at
/// `fixed_speed` (rev/s, one entry per thruster, `None` for the free ones): the free DOFs F,
/// K = B[F, free] B[C, free]⁻¹ and the map T_free = B[C, free]⁻¹ r, as the simulator resolves
/// a scenario with `allocation = "inverse"`.
pub fn inverse_allocation<M: Plant>(
    model: &M,
    controlled: &[usize],
    uncontrolled: Uncontrolled,
    fixed_speed: &[Option<f64>],
) -> Result<(Structure, InverseMap), AutopilotError> {
    let (nd, nt) = (model.n_dof(), model.n_thrusters());
    if nd > MAX_DOF {
        return Err(AutopilotError::Setup(format!(
            "{nd} DOFs: at most {MAX_DOF} supported"
        )));
    }
    if fixed_speed.len() != nt {
        return Err(AutopilotError::Setup(format!(
            "{} fixed-speed entries for {nt} thrusters",
            fixed_speed.len()
        )));
    }
    let mut b = vec![0.0; nd * nt];
    model.configuration_matrix(&mut b);
    let roles = ThrusterRole::of_fixed_speeds(fixed_speed);
    let map = InverseMap::from_configuration(&b, nd, &roles, controlled)?;
    let free: Vec<usize> = (0..nd).filter(|i| !controlled.contains(i)).collect();
    let coupling = map.coupling(&free);
    let structure = Structure {
        nd,
        controlled: controlled.to_vec(),
        free,
        uncontrolled,
        coupling,
    };
    Ok((structure, map))
}

/// A control law with its model, inverse allocation and thrust inversion: the code a vehicle
/// computer runs each sample (module doc). Built once (it allocates its buffers then);
/// [`Autopilot::step`] allocates nothing.
#[derive(Debug)]
pub struct Autopilot<M: Plant, L: ControlLaw> {
    model: M,
    law: L,
    map: InverseMap,
    fixed_speed: Vec<Option<f64>>,
    /// The law's continuous states z (integrated here) and its (empty) memory.
    z: Vec<f64>,
    mem: Vec<f64>,
    started: bool,
    zero_tau: Vec<f64>,
    xd: Vec<f64>,
    f0: Vec<f64>,
    mt: Vec<f64>,
    la: Vec<f64>,
    va: Vec<f64>,
    tau_fixed: Vec<f64>,
    /// g(η) = Λ(η, 0) and its scratch (state [η; 0], M_θ there), for a law that reads it.
    restoring: Vec<f64>,
    x_rest: Vec<f64>,
    mt_rest: Vec<f64>,
    /// M⁻¹ and J(η)⁻¹ = M⁻¹ M_θ, for a law that reads J⁻¹.
    m_inv: Vec<f64>,
    j_inv: Vec<f64>,
    demand: Vec<f64>,
    t_free: Vec<f64>,
    tau_ach: Vec<f64>,
    warm: Vec<f64>,
    prev: Vec<Option<Previous>>,
    n: Vec<f64>,
    thrust: Vec<f64>,
    saturated: Vec<bool>,
    out: LawOutput<f64>,
}

impl<M: Plant, L: ControlLaw> Autopilot<M, L> {
    /// `law` on `model` with the inverse allocation `map` (from [`inverse_allocation`]: on the
    /// model's B, with the structure the law was built with) and the thrusters held at
    /// `fixed_speed` (rev/s).
    pub fn new(
        model: M,
        law: L,
        map: InverseMap,
        fixed_speed: &[Option<f64>],
    ) -> Result<Self, AutopilotError> {
        let (nd, nt, ns) = (model.n_dof(), model.n_thrusters(), model.n_states());
        let st = law.structure();
        if st.nd != nd || map.n_dof() != nd || map.n_thrusters() != nt {
            return Err(AutopilotError::Setup(format!(
                "the law has {} DOFs and the allocation {} DOFs × {} thrusters; the model {nd} × {nt}",
                st.nd,
                map.n_dof(),
                map.n_thrusters()
            )));
        }
        if map.rows() != st.controlled.as_slice() {
            return Err(AutopilotError::Setup(
                "the allocation's rows are not the law's controlled DOFs".into(),
            ));
        }
        if law.needs_accel_map() || law.n_memory() > 0 {
            return Err(AutopilotError::Setup(format!(
                "controller `{}` reads the plant's exact acceleration or a previous-step \
                 accelerometer, which exist only in simulation; use a law on η and η̇ (FL, or the \
                 α-UDE with a filtered accelerometer)",
                law.name()
            )));
        }
        if fixed_speed.len() != nt
            || fixed_speed.iter().flatten().any(|v| !v.is_finite())
            || (0..nt).any(|k| fixed_speed[k].is_some() == map.free().contains(&k))
        {
            return Err(AutopilotError::Setup(format!(
                "fixed speeds must be {nt} entries, finite, `None` exactly for the allocation's \
                 free thrusters"
            )));
        }
        let mut b = vec![0.0; nd * nt];
        model.configuration_matrix(&mut b);
        if map.layout().b != b {
            return Err(AutopilotError::Setup(
                "the allocation was built on another configuration matrix than the model's".into(),
            ));
        }
        let warm: Vec<f64> = fixed_speed.iter().map(|f| f.unwrap_or(0.0)).collect();
        let z = |n: usize| vec![0.0; n];
        let rest = |n: usize| {
            if law.needs_restoring() {
                z(n)
            } else {
                Vec::new()
            }
        };
        let (m_inv, j_inv) = if law.needs_kinematics() {
            let mut m_inv = z(nd * nd);
            model.mass_matrix_inv(&mut m_inv);
            (m_inv, z(nd * nd))
        } else {
            (Vec::new(), Vec::new())
        };
        Ok(Autopilot {
            m_inv,
            j_inv,
            restoring: rest(nd),
            x_rest: rest(ns),
            mt_rest: rest(nd * nd),
            z: z(law.n_states()),
            mem: Vec::new(),
            started: false,
            zero_tau: z(nd),
            xd: z(ns),
            f0: z(nd),
            mt: z(nd * nd),
            la: z(nd),
            va: z(nt),
            tau_fixed: z(nd),
            demand: z(nd),
            t_free: z(map.free().len()),
            tau_ach: z(nd),
            n: warm.clone(),
            warm,
            prev: vec![None; nt],
            thrust: z(nt),
            saturated: vec![false; nt],
            out: LawOutput::zero(),
            fixed_speed: fixed_speed.to_vec(),
            model,
            law,
            map,
        })
    }

    /// The propeller speeds (rev/s, one per thruster in spec order) to hold until the next
    /// step, at the measured state `x` (the model's states) and the reference sample; `dt`
    /// (s) is the time to the next step, over which the law's states advance. Module doc for
    /// what it computes.
    pub fn step(
        &mut self,
        x: &[f64],
        reference: Reference<'_>,
        dt: f64,
    ) -> Result<&[f64], AutopilotError> {
        let (nd, nt) = (self.model.n_dof(), self.model.n_thrusters());
        check_finite("measurement", x, self.xd.len())?;
        for r in [reference.eta_d, reference.eta_d_dot, reference.eta_d_ddot] {
            check_finite("reference", r, nd)?;
        }
        if !(dt >= 0.0 && dt.is_finite()) {
            return Err(AutopilotError::TimeStep(dt));
        }
        let model: &dyn Plant = &self.model;
        if !self.started {
            // The simulator's initialisation: η̇(0) from ẋ at τ = 0.
            model.xdot_tau(x, &self.zero_tau, &mut self.xd);
            self.law.init(&self.xd[..nd], &mut self.z, &mut self.mem);
            self.started = true;
        }
        // 1. Model terms and τ_fix.
        model.control_terms(x, &mut self.f0, &mut self.mt, &mut self.la, &mut self.va);
        self.tau_fixed.iter_mut().for_each(|v| *v = 0.0);
        for k in 0..nt {
            if let Some(nk) = self.fixed_speed[k] {
                let t = model.thrust(k, nk, self.va[k]);
                for i in 0..nd {
                    self.tau_fixed[i] += t * self.map.layout().b[i * nt + k];
                }
                self.n[k] = nk;
                self.thrust[k] = t;
                self.warm[k] = nk;
            }
        }
        if !self.restoring.is_empty() {
            // g(η) = Λ(η, ν = 0).
            self.x_rest.iter_mut().for_each(|v| *v = 0.0);
            self.x_rest[..nd].copy_from_slice(&x[..nd]);
            model.fl_terms(&self.x_rest, &mut self.mt_rest, &mut self.restoring);
        }
        if !self.j_inv.is_empty() {
            kinematics_inverse(&self.m_inv, &self.mt, nd, &mut self.j_inv);
        }
        // 2. The law.
        let inp = LawInput {
            eta: &x[..nd],
            eta_dot: &self.f0,
            eta_d: reference.eta_d,
            eta_d_dot: reference.eta_d_dot,
            eta_d_ddot: reference.eta_d_ddot,
            terms: ModelTerms {
                m_theta: &self.mt,
                lambda: &self.la,
                tau_fixed: &self.tau_fixed,
                restoring: &self.restoring,
                j_inv: &self.j_inv,
            },
            accel_p: &[],
            accel_p0: &[],
        };
        self.law
            .evaluate(&inp, &self.z, &self.mem, false, &mut self.out)
            .map_err(AutopilotError::Control)?;
        // 3. Inverse allocation.
        let st = self.law.structure();
        let nc = st.n_controlled();
        for (i, &c) in st.controlled.iter().enumerate() {
            self.demand[i] = self.out.tau_c[i] - self.tau_fixed[c];
        }
        self.map.free_thrusts(&self.demand[..nc], &mut self.t_free);
        // 4. Thrust inversion, clamped at the speed limit.
        for (j, &k) in self.map.free().iter().enumerate() {
            let (tk, va) = (self.t_free[j], self.va[k]);
            let c = command_speed(model, k, tk, va, self.warm[k], &mut self.prev[k], true)
                .map_err(AutopilotError::Inversion)?;
            self.saturated[k] = c.saturated;
            self.n[k] = c.speed;
            self.warm[k] = c.speed;
            self.thrust[k] = c.thrust;
        }
        // 5. The achieved force back to an anti-windup law.
        if self.law.uses_achieved_force() {
            self.tau_ach.iter_mut().for_each(|v| *v = 0.0);
            for k in 0..nt {
                for i in 0..nd {
                    self.tau_ach[i] += self.thrust[k] * self.map.layout().b[i * nt + k];
                }
            }
            let ach = Achieved {
                tau: &self.tau_ach,
                eta_ddot: &[],
                terms: ModelTerms {
                    m_theta: &self.mt,
                    lambda: &self.la,
                    tau_fixed: &self.tau_fixed,
                    restoring: &self.restoring,
                    j_inv: &self.j_inv,
                },
                limited: self.saturated.iter().any(|&s| s),
            };
            self.law
                .achieved(&ach, &mut self.out)
                .map_err(AutopilotError::Control)?;
        }
        // 6. The law's states over the held step.
        for j in 0..self.z.len() {
            self.z[j] += dt * self.out.zdot[j];
        }
        Ok(&self.n)
    }

    /// Thrusters clamped to their speed limit at the last step (the demand was unreachable).
    pub fn saturated(&self) -> &[bool] {
        &self.saturated
    }

    /// The thrust each thruster makes at the last step's speeds and inflow (model), N.
    pub fn thrusts(&self) -> &[f64] {
        &self.thrust
    }

    /// The law's output at the last step (τ_C, the commanded acceleration, d̂, ż).
    pub fn output(&self) -> &LawOutput<f64> {
        &self.out
    }

    /// The law's states z (after the last step's update).
    pub fn states(&self) -> &[f64] {
        &self.z
    }

    /// The law.
    pub fn law(&self) -> &L {
        &self.law
    }

    /// The model.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// Start again: the next step initialises the law's states and the inversion's warm
    /// starts as the first did.
    pub fn reset(&mut self) {
        self.started = false;
        for k in 0..self.warm.len() {
            self.warm[k] = self.fixed_speed[k].unwrap_or(0.0);
            self.n[k] = self.warm[k];
            self.prev[k] = None;
            self.saturated[k] = false;
        }
    }
}

/// `v` has `len` entries, all finite.
fn check_finite(what: &'static str, v: &[f64], len: usize) -> Result<(), AutopilotError> {
    if v.len() != len {
        return Err(AutopilotError::Length {
            what,
            expected: len,
            got: v.len(),
        });
    }
    match v.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(AutopilotError::NonFinite { what, index }),
        None => Ok(()),
    }
}
