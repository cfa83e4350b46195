//! Performance indices of a run (Eq. 32–33), integrated by the trapezoidal rule over the
//! per-step samples of a [`SimLog`].
//!
//! - Tracking, per controlled DOF i: J_i = ∫ |η_d,i − η_i| dt, in m·s for translations and in
//!   deg·s for rotations (Eq. 32 integrates the pitch error in degrees: J_θ = ∫ (180/π)|θ_d − θ| dt).
//!   J_E = Σ_i J_i (= J_z + J_θ for the paper).
//! - Energy (Eq. 33): E = ∫ Σ_k P_k dt over ALL thrusters (the fixed-speed main one
//!   included), reported in kW·s both signed (as Eq. 33 reads) and with |P_k| (power can be
//!   negative in some quadrants; the paper does not say which it integrates). P_k is the
//!   shaft power 2π n_k Q_k (n in rev/s, Q in N·m) for every thrust model with a torque, and
//!   the tabulated electrical power P_k(n_k) (W) for a `table` thruster given with a `power`
//!   row ([`EnergySource`]); [`Metrics::energy_basis`] says which.
//!
//! The samples are those logged at the start of each step (speeds held over the step); the
//! trapezoidal rule is second order in dt for the tracking integrals; the |·| kinks at sign
//! changes of the error cost O(dt²) each.

pub use crate::indices::{
    from_integrals, power_integrand, tracking_integrand, tracking_scale, EnergySource, Integrals,
    Metrics, INTEGRANDS,
};
use crate::sim::SimLog;
use model_spec::Dof;

/// The unit of DOF `name`'s tracking index: `deg·s` for rotations (roll, pitch, yaw), `m·s`
/// for translations.
pub fn tracking_unit(name: &str) -> &'static str {
    match Dof::from_name(name) {
        Some(d) if d.is_rotational() => "deg·s",
        _ => "m·s",
    }
}

/// The display name of DOF `name`'s tracking index: `∫|e_<dof>| dt`, with the paper's symbol
/// for heave (`J_z`) and pitch (`J_θ`).
pub fn tracking_label(name: &str) -> String {
    match name {
        "heave" => "∫|e_heave| dt (J_z)".to_string(),
        "pitch" => "∫|e_pitch| dt (J_θ)".to_string(),
        _ => format!("∫|e_{name}| dt"),
    }
}

/// Trapezoidal ∫ y dt over the samples.
pub fn trapezoid(t: &[f64], y: impl Fn(usize) -> f64) -> f64 {
    let mut s = 0.0;
    let mut prev = if t.is_empty() { 0.0 } else { y(0) };
    for k in 1..t.len() {
        let cur = y(k);
        s += 0.5 * (t[k] - t[k - 1]) * (prev + cur);
        prev = cur;
    }
    s
}

/// Compute the indices of a run, every thruster's power being the shaft power 2π n Q.
pub fn compute(log: &SimLog) -> Metrics {
    compute_with(log, &EnergySource::default())
}

/// Compute the indices of a run with the power of each thruster from `energy`.
///
/// A decimated log (`log_every > 1`, [`crate::sim::log`]) takes the tracking integrals and
/// the shaft energy from the integrals accumulated at every step; only the electrical
/// energy of a power-table thruster is then integrated over the logged rows.
pub fn compute_with(log: &SimLog, energy: &EnergySource) -> Metrics {
    if log.log_every > 1 {
        let mut m = compute_rows(log, energy);
        let n = log.controlled.len().min(log.integrals.tracking.len());
        for (k, v) in log.integrals.tracking[..n].iter().enumerate() {
            m.tracking[k].1 = *v;
        }
        m.j_e = m.tracking.iter().map(|(_, v)| v).sum();
        if energy.all_shaft() {
            m.e_total_kws = log.integrals.shaft_energy / 1000.0;
            m.e_total_abs_kws = log.integrals.shaft_energy_abs / 1000.0;
        }
        return m;
    }
    compute_rows(log, energy)
}

/// The indices by the trapezoidal rule over the logged rows.
fn compute_rows(log: &SimLog, energy: &EnergySource) -> Metrics {
    let mut tracking = Vec::new();
    for name in &log.controlled {
        let Some(i) = log.dof_index(name) else {
            continue;
        };
        let scale = tracking_scale(name);
        let j = trapezoid(&log.t, |k| {
            tracking_integrand(scale, log.reference[k][i], log.x[k][i])
        });
        tracking.push((name.clone(), j));
    }
    let j_e = tracking.iter().map(|(_, v)| v).sum();
    let power = |k: usize, abs: bool| -> f64 {
        let row = log.speed[k].iter().zip(&log.torque[k]);
        power_integrand(energy, row.map(|(n, q)| (*n, *q)), abs)
    };
    Metrics {
        tracking,
        j_e,
        e_total_kws: trapezoid(&log.t, |k| power(k, false)) / 1000.0,
        e_total_abs_kws: trapezoid(&log.t, |k| power(k, true)) / 1000.0,
        energy_basis: energy.basis(log.thruster_names.len()),
    }
}

/// The paper's Table I columns.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TableRow {
    /// J_θ = ∫ |θ_d − θ| dt, rad·s (Eq. 32).
    pub j_theta: f64,
    /// J_z = ∫ |z_d − z| dt, m·s (Eq. 32).
    pub j_z: f64,
    /// J_E = ∫ Σ_k n_k² dt, (rev/s)²·s (Eq. 33).
    pub j_e: f64,
    /// E_total = ∫ Σ_k P_k dt in kW·s, signed (regeneration subtracts).
    pub e_total_kws: f64,
    /// Not in the paper (NaN for the paper's rows).
    pub e_total_abs_kws: f64,
}

impl TableRow {
    /// From a run's metrics (heave and pitch tracking; 0 if not controlled).
    pub fn from_metrics(m: &Metrics) -> Self {
        TableRow {
            j_theta: m.tracking_of("pitch").unwrap_or(0.0),
            j_z: m.tracking_of("heave").unwrap_or(0.0),
            j_e: m.j_e,
            e_total_kws: m.e_total_kws,
            e_total_abs_kws: m.e_total_abs_kws,
        }
    }
}

/// Table I of the paper, FL row.
pub const PAPER_FL: TableRow = TableRow {
    j_theta: 423.055,
    j_z: 55.613,
    j_e: 478.669,
    e_total_kws: 318.816,
    e_total_abs_kws: f64::NAN,
};
/// Table I of the paper, α-UDE row.
pub const PAPER_ALPHA_UDE: TableRow = TableRow {
    j_theta: 73.436,
    j_z: 51.328,
    j_e: 124.764,
    e_total_kws: 323.820,
    e_total_abs_kws: f64::NAN,
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_of_the_tracking_indices() {
        assert_eq!(tracking_unit("yaw"), "deg·s");
        assert_eq!(tracking_unit("pitch"), "deg·s");
        assert_eq!(tracking_unit("heave"), "m·s");
        assert_eq!(tracking_unit("sway"), "m·s");
        assert_eq!(tracking_label("heave"), "∫|e_heave| dt (J_z)");
        assert_eq!(tracking_label("yaw"), "∫|e_yaw| dt");
    }

    #[test]
    fn trapezoid_is_exact_for_lines() {
        let t: Vec<f64> = (0..=10).map(|k| k as f64 * 0.1).collect();
        let v = trapezoid(&t, |k| 3.0 * t[k] + 1.0);
        assert!((v - 2.5).abs() < 1e-12);
    }
}
