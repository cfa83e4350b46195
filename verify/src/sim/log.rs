//! [`SimLog`]: the time series a simulation run records, one sample per integration step
//! (t = 0, dt, 2 dt, …, duration; the first sample is the initial state).
//!
//! **Decimation.** A log holds at most [`MAX_LOG_ROWS`] rows: a run of more than
//! `MAX_LOG_ROWS − 1` steps logs every k-th step ([`decimation`]: k = ⌈steps / (MAX_LOG_ROWS −
//! 1)⌉) and always the last one, so its memory is bounded whatever `duration / step` is. The
//! performance indices are still integrated at every step ([`Integrals`], the same
//! trapezoidal sums [`crate::metrics`] forms from an undecimated log, term by term in the
//! same order), so J and the shaft energy of a decimated run equal the undecimated ones.
//!
//! Units: SI. Positions m / rad, velocities m/s / rad/s, generalized forces N / N·m (body
//! frame), thrust N, propeller speed rev/s, torque N·m.

/// Everything recorded by one simulation run (see the module doc for units).
///
/// Every per-sample field has `t.len()` rows; row `k` is the sample at `t[k]`. The command
/// columns (`tau`, `thrust`, `speed`, `torque`, `d_hat`, …) hold the values the controller
/// commanded at `t[k]` (held over `[t[k], t[k+1])` under zero-order hold); the last row
/// repeats the command evaluated at the final state.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct SimLog {
    /// Controller name (`"fl"`, `"alpha_ude"`, or the scenario's label).
    pub controller: String,
    /// State names, e.g. `["x","z","theta","u","w","q"]` (ns).
    pub state_names: Vec<String>,
    /// DOF names, e.g. `["surge","heave","pitch"]` (nd).
    pub dof_names: Vec<String>,
    /// Names of the controlled DOFs (subset of `dof_names`, e.g. `["heave","pitch"]`).
    pub controlled: Vec<String>,
    /// Thruster names in spec order (nt).
    pub thruster_names: Vec<String>,
    /// Sample times, s.
    pub t: Vec<f64>,
    /// State x = [η; ν] per sample (ns).
    pub x: Vec<Vec<f64>>,
    /// Desired positions η_d per sample (nd; the current position for uncontrolled DOFs'
    /// entries is NOT substituted: an uncontrolled DOF without a reference logs 0).
    pub reference: Vec<Vec<f64>>,
    /// Realised generalized force τ = B T of all thrusters, body frame (nd). For the controlled
    /// rows this equals the commanded force (exact thrust inversion); the uncontrolled rows
    /// hold what the fixed-speed thrusters produce.
    pub tau: Vec<Vec<f64>>,
    /// Thrust per thruster, N (nt). With a motor lag: the thrust at the state speed (the
    /// commanded thrust is reached only in steady state), and `tau` is B times it.
    pub thrust: Vec<Vec<f64>>,
    /// Propeller speed per thruster, rev/s (nt). With a motor lag: the state speed
    /// `n_<thruster>` (the command is the speed the inversion gave), so energy and torque
    /// follow what the shaft turns at.
    pub speed: Vec<Vec<f64>>,
    /// Propeller torque per thruster, N·m (nt).
    pub torque: Vec<Vec<f64>>,
    /// Disturbance estimate as a body-frame generalized force (nd; N, N·m): for the
    /// controlled rows C it is S·d̂, with d̂ the acceleration-level estimate (`d_hat_acc`) and
    /// S = M_θ[C,C] − M_θ[C,F] M_θ[F,F]⁻¹ M_θ[F,C] the Schur complement, i.e. the force with
    /// zero uncontrolled components that produces the acceleration d̂ on the controlled axes.
    /// It converges to d_C when the true disturbance has no uncontrolled component.
    /// Zeros for uncontrolled rows and for controllers without an estimator (FL).
    pub d_hat: Vec<Vec<f64>>,
    /// Disturbance estimate at acceleration level (inertial, m/s², rad/s²; nd; zeros for
    /// uncontrolled rows and FL): the d̂ of η̈ = U + d − d̂.
    pub d_hat_acc: Vec<Vec<f64>>,
    /// True disturbance, body-frame generalized force (nd; N, N·m), Eq. 29.
    pub d_true: Vec<Vec<f64>>,
    /// Time each thruster spent clamped to its speed limit (nt; s): dt per step whose
    /// command demanded a thrust no |n| ≤ max_speed gives (the speed is then the limit
    /// nearer the demand).
    pub saturated_time: Vec<f64>,
    /// The first saturation of each thruster (nt), if any.
    pub first_saturation: Vec<Option<Saturation>>,
    /// Every how many steps a row is logged (1: every step; see the module doc).
    pub log_every: usize,
    /// The indices integrated at every step (used by [`crate::metrics`] when `log_every > 1`).
    pub integrals: Integrals,
}

/// Most rows of one [`SimLog`] (the rows of a 6-DOF, 8-thruster vehicle take about 1 kB each,
/// so a log stays near 100 MB).
pub const MAX_LOG_ROWS: usize = 100_001;

/// Every how many steps a run of `n_steps` steps logs a row: ⌈n_steps / (MAX_LOG_ROWS − 1)⌉,
/// at least 1.
pub fn decimation(n_steps: usize) -> usize {
    n_steps.div_ceil(MAX_LOG_ROWS - 1).max(1)
}

/// Trapezoidal integrals of the performance indices, accumulated at every step:
/// ∫ s_i |η_d,i − η_i| dt per controlled DOF (s_i = 180/π for rotations, else 1) and the
/// shaft energy ∫ Σ_k 2π n_k Q_k dt (signed and with |·|), J and W·s.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Integrals {
    /// Per controlled DOF, in the order of [`SimLog::controlled`].
    pub tracking: Vec<f64>,
    /// ∫ Σ_k 2π n_k Q_k dt, W·s.
    pub shaft_energy: f64,
    /// ∫ Σ_k |2π n_k Q_k| dt, W·s.
    pub shaft_energy_abs: f64,
    /// The previous step's time and integrands (tracking…, power, |power|).
    prev: Option<(f64, Vec<f64>)>,
}

impl Integrals {
    /// Add the step at time `t` with integrands `y` (tracking per controlled DOF, then the
    /// signed and absolute power): the trapezoid from the previous step.
    pub fn add(&mut self, t: f64, y: Vec<f64>) {
        let nc = y.len().saturating_sub(2);
        if self.tracking.len() != nc {
            self.tracking = vec![0.0; nc];
        }
        if let Some((t0, y0)) = &self.prev {
            let h = 0.5 * (t - t0);
            for i in 0..nc {
                self.tracking[i] += h * (y0[i] + y[i]);
            }
            self.shaft_energy += h * (y0[nc] + y[nc]);
            self.shaft_energy_abs += h * (y0[nc + 1] + y[nc + 1]);
        }
        self.prev = Some((t, y));
    }
}

/// A thruster's first clamp to its speed limit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Saturation {
    /// Time, s.
    pub t: f64,
    /// The demanded thrust, N.
    pub demand: f64,
    /// The speed it was clamped to, rev/s.
    pub speed: f64,
    /// The thrust produced there, N.
    pub thrust: f64,
}

impl SimLog {
    /// Is step `step` of `n_steps` logged (every [`SimLog::log_every`]-th and the last)?
    pub fn keeps(&self, step: usize, n_steps: usize) -> bool {
        step == n_steps || step % self.log_every.max(1) == 0
    }
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }
    /// No samples?
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
    /// Index of a state by name (`"z"`, `"theta"`, `"u"`, …).
    pub fn state_index(&self, name: &str) -> Option<usize> {
        self.state_names.iter().position(|n| n == name)
    }
    /// Index of a DOF by name (`"heave"`, …).
    pub fn dof_index(&self, name: &str) -> Option<usize> {
        self.dof_names.iter().position(|n| n == name)
    }
    /// Index of a thruster by name.
    pub fn thruster_index(&self, name: &str) -> Option<usize> {
        self.thruster_names.iter().position(|n| n == name)
    }
    /// The time series of state `name`, if it exists.
    pub fn state_series(&self, name: &str) -> Option<Vec<f64>> {
        let i = self.state_index(name)?;
        Some(self.x.iter().map(|r| r[i]).collect())
    }
}
