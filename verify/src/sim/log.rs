//! [`SimLog`]: the time series a simulation run records, one sample per integration step
//! (t = 0, dt, 2 dt, …, duration; the first sample is the initial state).
//!
//! **Decimation.** A log holds at most [`MAX_LOG_ROWS`] rows: a run of more than
//! `MAX_LOG_ROWS − 1` steps logs every k-th step ([`decimation`]: k = ⌈steps / (MAX_LOG_ROWS −
//! 1)⌉) and always the last one, so its memory is bounded whatever `duration / step` is. The
//! performance indices are still integrated at every step ([`Integrals`], the same
//! trapezoidal sums `metrics` forms from an undecimated log, term by term in the
//! same order), so J and the shaft energy of a decimated run equal the undecimated ones.
//!
//! **Storage.** Every per-sample field is a [`Rows`]: one flat, row-major `Vec<f64>` of
//! fixed row width, reserved for the whole run before the first step, so the step loop
//! writes rows without allocating.
//!
//! Units: SI. Positions m / rad, velocities m/s / rad/s, generalized forces N / N·m (body
//! frame), thrust N, propeller speed rev/s, torque N·m.

use crate::indices::Integrals;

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
    pub x: Rows,
    /// Desired positions η_d per sample (nd; the current position for uncontrolled DOFs'
    /// entries is NOT substituted: an uncontrolled DOF without a reference logs 0).
    pub reference: Rows,
    /// Realised generalized force τ = B T of all thrusters, body frame (nd). For the controlled
    /// rows this equals the commanded force (exact thrust inversion); the uncontrolled rows
    /// hold what the fixed-speed thrusters produce.
    pub tau: Rows,
    /// Thrust per thruster, N (nt). With a motor lag: the thrust at the state speed (the
    /// commanded thrust is reached only in steady state), and `tau` is B times it.
    pub thrust: Rows,
    /// Propeller speed per thruster, rev/s (nt). With a motor lag: the state speed
    /// `n_<thruster>` (the command is the speed the inversion gave), so energy and torque
    /// follow what the shaft turns at.
    pub speed: Rows,
    /// Propeller torque per thruster, N·m (nt).
    pub torque: Rows,
    /// Disturbance estimate as a body-frame generalized force (nd; N, N·m): for the
    /// controlled rows C it is S·d̂, with d̂ the acceleration-level estimate (`d_hat_acc`) and
    /// S = M_θ\[C,C\] − M_θ\[C,F\] M_θ\[F,F\]⁻¹ M_θ\[F,C\] the Schur complement, i.e. the force with
    /// zero uncontrolled components that produces the acceleration d̂ on the controlled axes.
    /// It converges to d_C when the true disturbance has no uncontrolled component.
    /// Zeros for uncontrolled rows and for controllers without an estimator (FL).
    pub d_hat: Rows,
    /// Disturbance estimate at acceleration level (inertial, m/s², rad/s²; nd; zeros for
    /// uncontrolled rows and FL): the d̂ of η̈ = U + d − d̂.
    pub d_hat_acc: Rows,
    /// True disturbance, body-frame generalized force (nd; N, N·m), Eq. 29.
    pub d_true: Rows,
    /// Time each thruster spent clamped to its speed limit (nt; s): dt per step whose
    /// command demanded a thrust no |n| ≤ max_speed gives (the speed is then the limit
    /// nearer the demand).
    pub saturated_time: Vec<f64>,
    /// The first saturation of each thruster (nt), if any.
    pub first_saturation: Vec<Option<Saturation>>,
    /// Every how many steps a row is logged (1: every step; see the module doc).
    pub log_every: usize,
    /// The indices integrated at every step (used by `metrics` when `log_every > 1`).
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
        Some(self.x.column(i))
    }
}

/// A table of equal-width rows stored flat and row-major (one `Vec<f64>`): a per-sample field
/// of [`SimLog`]. `rows[k]` is row k as a slice; [`Rows::push`] appends a row without
/// allocating while the reserved capacity lasts ([`Rows::with_capacity`]).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Rows {
    width: usize,
    rows: usize,
    data: Vec<f64>,
}

impl Rows {
    /// An empty table of rows `width` wide with room for `rows` rows.
    pub fn with_capacity(width: usize, rows: usize) -> Self {
        Rows {
            width,
            rows: 0,
            data: Vec::with_capacity(width * rows),
        }
    }
    /// The row width (0 before the first row of a [`Rows::default`]).
    pub fn width(&self) -> usize {
        self.width
    }
    /// Number of rows.
    pub fn len(&self) -> usize {
        self.rows
    }
    /// No rows?
    pub fn is_empty(&self) -> bool {
        self.rows == 0
    }
    /// Append a row. The first row of an empty table sets its width.
    ///
    /// # Panics
    /// If the row's width differs from the table's (a programming error, not bad input).
    pub fn push(&mut self, row: impl AsRef<[f64]>) {
        let row = row.as_ref();
        if self.rows == 0 && self.data.is_empty() {
            self.width = row.len();
        }
        assert_eq!(
            row.len(),
            self.width,
            "Rows::push: a row of {} values in a table {} wide",
            row.len(),
            self.width
        );
        self.data.extend_from_slice(row);
        self.rows += 1;
    }
    /// Keep the first `rows` rows.
    pub fn truncate(&mut self, rows: usize) {
        if rows < self.rows {
            self.rows = rows;
            self.data.truncate(rows * self.width);
        }
    }
    /// Row `k`, if it exists.
    pub fn get(&self, k: usize) -> Option<&[f64]> {
        (k < self.rows).then(|| &self.data[k * self.width..(k + 1) * self.width])
    }
    /// The first row.
    pub fn first(&self) -> Option<&[f64]> {
        self.get(0)
    }
    /// The last row.
    pub fn last(&self) -> Option<&[f64]> {
        self.rows.checked_sub(1).and_then(|k| self.get(k))
    }
    /// The rows in order.
    pub fn iter(&self) -> RowIter<'_> {
        RowIter {
            rows: self,
            front: 0,
            back: self.rows,
        }
    }
    /// The rows in order, mutable.
    pub fn iter_mut(&mut self) -> std::slice::ChunksExactMut<'_, f64> {
        let w = self.width.max(1);
        self.data.chunks_exact_mut(w)
    }
    /// Column `i` of every row (NaN where a row is narrower).
    pub fn column(&self, i: usize) -> Vec<f64> {
        self.iter()
            .map(|r| r.get(i).copied().unwrap_or(f64::NAN))
            .collect()
    }
    /// All values, row after row.
    pub fn as_flat(&self) -> &[f64] {
        &self.data
    }
}

impl From<Vec<Vec<f64>>> for Rows {
    fn from(v: Vec<Vec<f64>>) -> Self {
        let mut r = Rows::with_capacity(v.first().map_or(0, Vec::len), v.len());
        for row in v {
            r.push(row);
        }
        r
    }
}

impl std::ops::Index<usize> for Rows {
    type Output = [f64];
    fn index(&self, k: usize) -> &[f64] {
        assert!(k < self.rows, "row {k} of {} rows", self.rows);
        &self.data[k * self.width..(k + 1) * self.width]
    }
}

impl std::ops::IndexMut<usize> for Rows {
    fn index_mut(&mut self, k: usize) -> &mut [f64] {
        assert!(k < self.rows, "row {k} of {} rows", self.rows);
        &mut self.data[k * self.width..(k + 1) * self.width]
    }
}

/// The rows of a [`Rows`] in order ([`Rows::iter`]).
#[derive(Clone, Debug)]
pub struct RowIter<'a> {
    rows: &'a Rows,
    front: usize,
    back: usize,
}

impl<'a> Iterator for RowIter<'a> {
    type Item = &'a [f64];
    fn next(&mut self) -> Option<&'a [f64]> {
        if self.front >= self.back {
            return None;
        }
        let k = self.front;
        self.front += 1;
        self.rows.get(k)
    }
    fn size_hint(&self) -> (usize, Option<usize>) {
        let n = self.back - self.front;
        (n, Some(n))
    }
}

impl DoubleEndedIterator for RowIter<'_> {
    fn next_back(&mut self) -> Option<Self::Item> {
        if self.front >= self.back {
            return None;
        }
        self.back -= 1;
        self.rows.get(self.back)
    }
}

impl ExactSizeIterator for RowIter<'_> {}

impl<'a> IntoIterator for &'a Rows {
    type Item = &'a [f64];
    type IntoIter = RowIter<'a>;
    fn into_iter(self) -> RowIter<'a> {
        self.iter()
    }
}

impl<'a> IntoIterator for &'a mut Rows {
    type Item = &'a mut [f64];
    type IntoIter = std::slice::ChunksExactMut<'a, f64>;
    fn into_iter(self) -> Self::IntoIter {
        self.iter_mut()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_flat_and_push_within_capacity_does_not_reallocate() {
        let mut r = Rows::with_capacity(3, 2);
        let p = r.as_flat().as_ptr();
        r.push([1.0, 2.0, 3.0]);
        r.push(vec![4.0, 5.0, 6.0]);
        assert_eq!(r.as_flat().as_ptr(), p);
        assert_eq!((r.len(), r.width()), (2, 3));
        assert_eq!(&r[1], &[4.0, 5.0, 6.0]);
        assert_eq!(r.last(), Some(&[4.0, 5.0, 6.0][..]));
        assert_eq!(r.column(1), vec![2.0, 5.0]);
        assert_eq!(r.iter().next_back(), Some(&[4.0, 5.0, 6.0][..]));
        for row in &mut r {
            row[0] = 0.0;
        }
        assert_eq!(r.column(0), vec![0.0, 0.0]);
        assert_eq!(r.get(2), None);
        assert_eq!(
            Rows::from(vec![vec![1.0], vec![2.0]]).column(0),
            vec![1.0, 2.0]
        );
    }

    #[test]
    fn integrals_are_the_trapezoid() {
        let mut i = Integrals::new(1);
        for (t, e, p) in [(0.0, 1.0, 2.0), (0.5, 3.0, -2.0), (1.0, 5.0, 4.0)] {
            i.add(t, &[e, p, f64::abs(p)]);
        }
        // ∫ e: 0.25·(1+3) + 0.25·(3+5) = 3; ∫ p: 0.25·0 + 0.25·2 = 0.5; ∫ |p|: 0.25·4 + 0.25·6.
        assert_eq!(i.tracking, vec![3.0]);
        assert_eq!(i.shaft_energy, 0.5);
        assert_eq!(i.shaft_energy_abs, 2.5);
    }
}
