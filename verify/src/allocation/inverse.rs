//! Closed-form allocation for a square, invertible configuration: T_free = B_free⁻¹ (τ_d − τ_fixed).
//!
//! For the testbed (paper Eq. 8, rows heave and pitch, thrusters vf and va, positive thrust
//! along −z at signed x-positions l_vf = 0.585 m, l_va = −0.585 m):
//!
//! ```text
//! [Z]   [ −1     −1   ] [T_vf]         T_vf = −Z/2 + M/(2·0.585)
//! [M] = [ l_vf  −l_vf ] [T_va],  i.e.  T_va = −Z/2 − M/(2·0.585)
//! ```
//!
//! The surge row, when modelled, is served by the main thruster: either it is free (then B_free
//! is 3×3 and invertible) or it is held at a fixed speed (then B_free is not square: use the
//! QP, or model only heave and pitch). Thrusts outside [T_min, T_max] are clipped to the
//! violated limit and flagged as saturated; the slack s = τ_d − B T then shows what was lost
//! (the QP instead redistributes it optimally).

// Index loops over several parallel per-DOF / per-thruster arrays read clearer than zips.
#![allow(clippy::needless_range_loop)]

use super::common::{AllocError, AllocStatus, Allocation, Layout, ThrusterRole};
use crate::model::VehicleModel;
use crate::scalar::Scalar;
use nalgebra::DMatrix;

/// Largest accepted condition number of B_free (2-norm); beyond it the inverse amplifies
/// rounding into meaningless thrusts.
pub const MAX_CONDITION: f64 = 1e12;

/// The inverse allocator for one configuration.
#[derive(Clone, Debug)]
pub struct InverseAllocator {
    layout: Layout,
    /// The rows R of B the inverse serves (all DOFs for [`InverseAllocator::new`], the
    /// controlled DOFs for [`InverseAllocator::for_rows`]).
    rows: Vec<usize>,
    /// B[R, free]⁻¹, row-major n_free × |R| (n_free = |R|).
    inv: Vec<f64>,
    /// Preallocated τ_d − τ_fixed and T_free.
    rhs: Vec<f64>,
    x: Vec<f64>,
}

impl InverseAllocator {
    /// Build from the configuration matrix `b` (nd×nt, row-major) and roles (weights are
    /// ignored). Errors unless the free columns form a square matrix with condition number
    /// ≤ [`MAX_CONDITION`].
    pub fn new(b: &[f64], n_dof: usize, roles: &[ThrusterRole]) -> Result<Self, AllocError> {
        let rows: Vec<usize> = (0..n_dof).collect();
        InverseAllocator::for_rows(b, n_dof, roles, &rows)
    }

    /// The inverse of B restricted to the rows `rows` (DOF indices, in the order the demand
    /// is given to [`InverseAllocator::free_thrusts`]) and the free columns: Eq. 8 inverted on
    /// the controlled DOFs, T_free = B[R, free]⁻¹ (τ_R − τ_fix,R). Errors unless the rows are
    /// distinct DOFs, as many as free thrusters, and B[R, free] has condition number ≤
    /// [`MAX_CONDITION`].
    pub fn for_rows(
        b: &[f64],
        n_dof: usize,
        roles: &[ThrusterRole],
        rows: &[usize],
    ) -> Result<Self, AllocError> {
        let layout = Layout::new(b, n_dof, roles)?;
        let nd = layout.nd;
        let nr = rows.len();
        let nf = layout.free.len();
        if let Some(&r) = rows.iter().find(|&&r| r >= nd) {
            return Err(AllocError::InvalidInput(format!(
                "row {r} of the inverse allocation is not a DOF (only {nd} DOFs)"
            )));
        }
        if (1..nr).any(|i| rows[..i].contains(&rows[i])) {
            return Err(AllocError::InvalidInput(
                "the rows of the inverse allocation repeat a DOF".into(),
            ));
        }
        if nf != nr {
            return Err(AllocError::InvalidInput(if nr == nd {
                format!(
                    "the inverse allocator needs as many free thrusters as DOFs: {nf} free, {nd} DOFs"
                )
            } else {
                format!(
                    "the inverse allocator needs as many free thrusters as allocated DOFs: {nf} free, {nr} DOFs"
                )
            }));
        }
        let bf = DMatrix::from_fn(nr, nf, |i, j| {
            layout.b[rows[i] * layout.nt + layout.free[j]]
        });
        let sv = bf.singular_values();
        let smax = sv.max();
        let smin = sv.min();
        if !(smin > 0.0 && smax / smin <= MAX_CONDITION) {
            return Err(AllocError::InvalidInput(format!(
                "free configuration matrix is singular or ill-conditioned (σ_max = {smax:e}, σ_min = {smin:e})"
            )));
        }
        let inv = bf.lu().try_inverse().ok_or_else(|| {
            AllocError::InvalidInput("free configuration matrix is singular".into())
        })?;
        let inv = (0..nf)
            .flat_map(|j| (0..nr).map(move |i| (j, i)))
            .map(|(j, i)| inv[(j, i)])
            .collect();
        Ok(InverseAllocator {
            inv,
            rows: rows.to_vec(),
            rhs: vec![0.0; nd],
            x: vec![0.0; nf],
            layout,
        })
    }

    /// The free thrusters' thrusts T_free = B[R, free]⁻¹ r for the demand r = τ_R − τ_fix,R
    /// (one entry per row of [`InverseAllocator::rows`]), over any scalar (the simulator on
    /// `f64`, the linearization on dual numbers). `out[j]` is the thrust of the j-th free
    /// thruster ([`InverseAllocator::free`]), N. No clipping, no allocation.
    pub fn free_thrusts<S: Scalar>(&self, r: &[S], out: &mut [S]) {
        let nr = self.rows.len();
        for (j, o) in out.iter_mut().enumerate().take(self.layout.free.len()) {
            let mut t = S::zero();
            for i in 0..nr {
                t += r[i] * self.inv[j * nr + i];
            }
            *o = t;
        }
    }

    /// B[R, free]⁻¹ as a matrix (n_free × |R|).
    pub fn inverse(&self) -> DMatrix<f64> {
        let nr = self.rows.len();
        DMatrix::from_fn(self.layout.free.len(), nr, |j, i| self.inv[j * nr + i])
    }

    /// The DOF rows R the inverse serves.
    pub fn rows(&self) -> &[usize] {
        &self.rows
    }

    /// The free thrusters' indices, ascending.
    pub fn free(&self) -> &[usize] {
        &self.layout.free
    }

    /// From `model`: thrusters with `fixed[k]` are held; the rest (bounded iff a speed limit
    /// exists) must make B_free square and invertible.
    pub fn for_model(model: &dyn VehicleModel, fixed: &[bool]) -> Result<Self, AllocError> {
        let (b, roles) = super::qp::model_configuration(model, fixed)?;
        InverseAllocator::new(&b, model.n_dof(), &roles)
    }

    /// Number of DOFs.
    pub fn n_dof(&self) -> usize {
        self.layout.nd
    }
    /// Number of thrusters (free and fixed).
    pub fn n_thrusters(&self) -> usize {
        self.layout.nt
    }

    /// Same inputs and result as [`super::Allocator::solve`].
    pub fn solve(
        &mut self,
        tau_d: &[f64],
        limits: &[(f64, f64)],
        fixed: &[f64],
    ) -> Result<Allocation, AllocError> {
        let mut out = Allocation::new(self.layout.nd, self.layout.nt);
        self.solve_into(tau_d, limits, fixed, &mut out)?;
        Ok(out)
    }

    /// As [`InverseAllocator::solve`], into a reused `out` (allocation-free).
    pub fn solve_into(
        &mut self,
        tau_d: &[f64],
        limits: &[(f64, f64)],
        fixed: &[f64],
        out: &mut Allocation,
    ) -> Result<(), AllocError> {
        self.layout.check_inputs(tau_d, limits, fixed)?;
        let nd = self.layout.nd;
        let nr = self.rows.len();
        self.layout.tau_fixed(fixed, &mut self.rhs);
        for i in 0..nd {
            self.rhs[i] = tau_d[i] - self.rhs[i];
        }
        for j in 0..self.layout.free.len() {
            let mut t = 0.0;
            for (i, &r) in self.rows.iter().enumerate() {
                t += self.inv[j * nr + i] * self.rhs[r];
            }
            self.x[j] = t;
        }
        if self.x.iter().any(|v| !v.is_finite()) {
            return Err(AllocError::Numerical(
                "inverse allocation overflowed".into(),
            ));
        }
        self.layout
            .finish(&self.x, tau_d, limits, fixed, AllocStatus::Solved, out);
        Ok(())
    }
}
