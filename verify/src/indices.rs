//! The performance indices' integrands and their running integrals (Eq. 32–33), below the
//! simulation that accumulates them at every step and the log-based
//! [`crate::metrics`] that forms them from logged rows: one definition of each integrand
//! ([`tracking_integrand`], [`power_integrand`]), so that the indices of a run without a log
//! equal those of its log bit for bit.
//!
//! - Tracking, per controlled DOF i: the integrand s_i |η_d,i − η_i| with s_i = 180/π for
//!   rotations (deg), else 1 (m) ([`tracking_scale`]).
//! - Energy: Σ_k P_k over all thrusters, signed and with |P_k| ([`EnergySource::power`]).

use model_spec::Dof;

/// s_i of DOF `name`'s tracking integrand: 180/π for rotations (roll, pitch, yaw; the index
/// is in deg·s), 1 for translations (m·s).
pub fn tracking_scale(name: &str) -> f64 {
    match Dof::from_name(name) {
        Some(d) if d.is_rotational() => 180.0 / std::f64::consts::PI,
        _ => 1.0,
    }
}

/// The tracking integrand s |η_d − η| of one DOF at one sample (Eq. 32).
#[inline]
pub fn tracking_integrand(scale: f64, reference: f64, position: f64) -> f64 {
    scale * (reference - position).abs()
}

/// The energy integrand Σ_k P_k (or Σ_k |P_k| with `abs`) at one sample, from each thruster's
/// speed n_k (rev/s) and torque Q_k (N·m) in spec order (Eq. 33).
#[inline]
pub fn power_integrand(
    energy: &EnergySource,
    speed_torque: impl Iterator<Item = (f64, f64)>,
    abs: bool,
) -> f64 {
    speed_torque
        .enumerate()
        .map(|(k, (n, q))| {
            let p = energy.power(k, n, q);
            if abs {
                p.abs()
            } else {
                p
            }
        })
        .sum()
}

/// Indices of one run.
#[derive(Clone, Debug, PartialEq)]
pub struct Metrics {
    /// (DOF name, ∫|e| dt) per controlled DOF, m·s or deg·s.
    pub tracking: Vec<(String, f64)>,
    /// J_E = Σ tracking.
    pub j_e: f64,
    /// ∫ Σ 2π n Q dt, kW·s.
    pub e_total_kws: f64,
    /// ∫ Σ |2π n Q| dt, kW·s.
    pub e_total_abs_kws: f64,
    /// What the energy integrates: `"shaft power 2πnQ"`, `"electrical power P(n)"`, or
    /// both (`"shaft power 2πnQ + electrical power P(n)"`) when the thrusters differ.
    pub energy_basis: String,
}

/// Per thruster, where its power comes from: the electrical power table P(n) (W) of a
/// `table` thruster with a `power` row, else (`None`) the shaft power 2π n Q.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EnergySource {
    /// Per thruster (spec order): its electrical power table P(n) in W over n in rev/s
    /// (with its coefficients, evaluated at every step of a run), or `None` for the shaft
    /// power 2π n Q.
    electric: Vec<Option<model_spec::SegmentedPchip>>,
}

impl EnergySource {
    /// The sources of `model`'s thrusters, in spec order.
    pub fn of(model: &model_spec::Model) -> Self {
        EnergySource {
            electric: model
                .thrusters
                .iter()
                .map(|t| match &t.model {
                    model_spec::ThrustModel::Table(model_spec::ThrustTable {
                        shaft: model_spec::TableShaft::Power(p),
                        ..
                    }) => Some(model_spec::SegmentedPchip::new(p.clone())),
                    _ => None,
                })
                .collect(),
        }
    }

    /// Power of thruster `k` at speed `n` (rev/s) and torque `q` (N·m), W.
    pub fn power(&self, k: usize, n: f64, q: f64) -> f64 {
        match self.electric.get(k) {
            Some(Some(p)) => p.eval(n),
            _ => 2.0 * std::f64::consts::PI * n * q,
        }
    }

    /// Is every thruster's power the shaft power 2π n Q (no power table)?
    pub fn all_shaft(&self) -> bool {
        self.electric.iter().all(Option::is_none)
    }

    /// The [`Metrics::energy_basis`] of `nt` thrusters.
    pub fn basis(&self, nt: usize) -> String {
        let electric = (0..nt)
            .filter(|&k| matches!(self.electric.get(k), Some(Some(_))))
            .count();
        match electric {
            0 => "shaft power 2πnQ".into(),
            e if e == nt => "electrical power P(n)".into(),
            _ => "shaft power 2πnQ + electrical power P(n)".into(),
        }
    }
}

impl Metrics {
    /// The tracking index of DOF `name`, if controlled.
    pub fn tracking_of(&self, name: &str) -> Option<f64> {
        self.tracking
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| *v)
    }
}

/// Trapezoidal integrals of the performance indices, accumulated at every step:
/// ∫ s_i |η_d,i − η_i| dt per controlled DOF (s_i = 180/π for rotations, else 1) and the
/// energy ∫ Σ_k P_k dt (signed and with |·|), J and W·s. P_k is the shaft power 2π n_k Q_k in a
/// logged run; the indices-only run (`sim::run_indices`) takes it from the run's
/// [`EnergySource`] (the electrical power P(n) of a power-table thruster).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Integrals {
    /// Per controlled DOF, in the order of `SimLog::controlled`.
    pub tracking: Vec<f64>,
    /// ∫ Σ_k P_k dt, W·s.
    pub shaft_energy: f64,
    /// ∫ Σ_k |P_k| dt, W·s.
    pub shaft_energy_abs: f64,
    /// The previous step's time, if any.
    prev_t: Option<f64>,
    /// The previous step's integrands (tracking…, power, |power|).
    prev: [f64; INTEGRANDS],
}

/// Most integrands of [`Integrals`]: a tracking index per DOF plus the signed and absolute
/// power.
pub const INTEGRANDS: usize = fathom_control::MAX_DOF + 2;

impl Integrals {
    /// Zero integrals of `n_controlled` tracking indices (reserved here, so that
    /// [`Integrals::add`] never allocates).
    pub fn new(n_controlled: usize) -> Self {
        Integrals {
            tracking: vec![0.0; n_controlled],
            ..Integrals::default()
        }
    }

    /// Add the step at time `t` with integrands `y` (tracking per controlled DOF, then the
    /// signed and absolute power; at most [`INTEGRANDS`]): the trapezoid
    /// ½ (t − t_prev)(y_prev + y) from the previous step, term by term as
    /// [`crate::metrics::trapezoid`] sums it.
    pub fn add(&mut self, t: f64, y: &[f64]) {
        let y = &y[..y.len().min(INTEGRANDS)];
        let nc = y.len().saturating_sub(2);
        if self.tracking.len() != nc {
            self.tracking = vec![0.0; nc];
        }
        if let Some(t0) = self.prev_t {
            let h = 0.5 * (t - t0);
            let y0 = &self.prev;
            for i in 0..nc {
                self.tracking[i] += h * (y0[i] + y[i]);
            }
            self.shaft_energy += h * (y0[nc] + y[nc]);
            self.shaft_energy_abs += h * (y0[nc + 1] + y[nc + 1]);
        }
        self.prev_t = Some(t);
        self.prev[..y.len()].copy_from_slice(y);
    }
}

/// The indices from the integrals a run accumulated at every step
/// (`sim::run_indices`; `controlled`: the controlled DOFs' names in the order of
/// `integrals.tracking`, `nt` thrusters). The integrals are the sums `metrics::compute_rows` forms
/// from the rows, term by term, so the values equal those of [`crate::metrics::compute_with`] on the log of
/// the same run bit for bit.
pub fn from_integrals(
    controlled: &[String],
    integrals: &Integrals,
    energy: &EnergySource,
    nt: usize,
) -> Metrics {
    let tracking: Vec<(String, f64)> = controlled
        .iter()
        .cloned()
        .zip(integrals.tracking.iter().copied())
        .collect();
    let j_e = tracking.iter().map(|(_, v)| v).sum();
    Metrics {
        tracking,
        j_e,
        e_total_kws: integrals.shaft_energy / 1000.0,
        e_total_abs_kws: integrals.shaft_energy_abs / 1000.0,
        energy_basis: energy.basis(nt),
    }
}
