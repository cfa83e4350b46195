//! CSV time series of a [`SimLog`], decimated to a fixed interval (the paper's figures use
//! 0.1 s).
//!
//! Columns: `t`, the states (`x, z, theta, u, w, q`: η in m/rad, ν in m/s, rad/s), the
//! references `<pos>_d`, `tau_<dof>` (realised generalized force, N or N·m), `T_<thruster>` (N),
//! `n_<thruster>` (rev/s), `Q_<thruster>` (N·m), `d_hat_<dof>` (estimate as body-frame force),
//! `d_<dof>` (true body-frame disturbance).

use std::io::Write;
use std::path::Path;
use verify::sim::SimLog;

/// Header row of [`write()`].
pub fn header(log: &SimLog) -> Vec<String> {
    let nd = log.dof_names.len();
    let mut h = vec!["t".to_string()];
    h.extend(log.state_names.iter().cloned());
    h.extend(log.state_names[..nd].iter().map(|s| format!("{s}_d")));
    h.extend(log.dof_names.iter().map(|d| format!("tau_{d}")));
    h.extend(log.thruster_names.iter().map(|k| format!("T_{k}")));
    h.extend(log.thruster_names.iter().map(|k| format!("n_{k}")));
    h.extend(log.thruster_names.iter().map(|k| format!("Q_{k}")));
    h.extend(log.dof_names.iter().map(|d| format!("d_hat_{d}")));
    h.extend(log.dof_names.iter().map(|d| format!("d_{d}")));
    h
}

/// Indices of the samples kept when decimating to `interval` seconds: every
/// round(interval/dt)-th sample (all of them if the log's step is coarser).
pub fn decimation(log: &SimLog, interval: f64) -> Vec<usize> {
    if log.t.len() < 2 {
        return (0..log.t.len()).collect();
    }
    let dt = log.t[1] - log.t[0];
    let stride = if dt > 0.0 {
        ((interval / dt).round() as usize).max(1)
    } else {
        1
    };
    (0..log.t.len()).step_by(stride).collect()
}

/// Write `log` to `out` as CSV, one row every `interval` s.
pub fn write_to(log: &SimLog, interval: f64, out: &mut impl Write) -> std::io::Result<()> {
    writeln!(out, "{}", header(log).join(","))?;
    for k in decimation(log, interval) {
        let mut row: Vec<f64> = vec![log.t[k]];
        row.extend(&log.x[k]);
        row.extend(&log.reference[k]);
        row.extend(&log.tau[k]);
        row.extend(&log.thrust[k]);
        row.extend(&log.speed[k]);
        row.extend(&log.torque[k]);
        row.extend(&log.d_hat[k]);
        row.extend(&log.d_true[k]);
        let cells: Vec<String> = row.iter().map(|v| format!("{v}")).collect();
        writeln!(out, "{}", cells.join(","))?;
    }
    Ok(())
}

/// Write `log` to the file `path` (see [`write_to`]).
pub fn write(log: &SimLog, interval: f64, path: &Path) -> std::io::Result<()> {
    let f = std::fs::File::create(path)?;
    let mut w = std::io::BufWriter::new(f);
    write_to(log, interval, &mut w)?;
    w.flush()
}
