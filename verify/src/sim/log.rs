//! [`SimLog`]: the time series a simulation run records, one sample per integration step
//! (t = 0, dt, 2 dt, …, duration; the first sample is the initial state).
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
