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
//!
//! This module computes and checks B_free⁻¹ (condition number by SVD, inverse by LU); the
//! map it builds, [`InverseMap`], is `fathom-control`'s, the code the vehicle runs.

use super::{AllocError, Allocation, ThrusterRole};
use crate::model::VehicleModel;
use fathom_control::allocation::InverseMap;
use fathom_control::Scalar;
use nalgebra::DMatrix;

/// Largest accepted condition number of B_free (2-norm); beyond it the inverse amplifies
/// rounding into meaningless thrusts.
pub const MAX_CONDITION: f64 = 1e12;

/// The inverse allocator for one configuration: B_free⁻¹ computed and checked, applied by
/// [`InverseMap`] (which [`InverseAllocator::map`] hands to a vehicle computer).
#[derive(Clone, Debug)]
pub struct InverseAllocator {
    map: InverseMap,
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
        let layout = InverseMap::layout_for(b, n_dof, roles, rows)?;
        let nf = layout.free.len();
        let nr = rows.len();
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
            map: InverseMap::with_layout(layout, rows, inv)?,
        })
    }

    /// From `model`: thrusters with `fixed[k]` are held; the rest (bounded iff a speed limit
    /// exists) must make B_free square and invertible.
    pub fn for_model(model: &dyn VehicleModel, fixed: &[bool]) -> Result<Self, AllocError> {
        let (b, roles) = super::qp::model_configuration(model, fixed)?;
        InverseAllocator::new(&b, model.n_dof(), &roles)
    }

    /// The map the vehicle runs (`fathom-control`).
    pub fn map(&self) -> &InverseMap {
        &self.map
    }

    /// [`InverseMap::free_thrusts`]: T_free = B[R, free]⁻¹ r, over any scalar, no allocation.
    pub fn free_thrusts<S: Scalar>(&self, r: &[S], out: &mut [S]) {
        self.map.free_thrusts(r, out)
    }

    /// B[R, free]⁻¹ as a matrix (n_free × |R|).
    pub fn inverse(&self) -> DMatrix<f64> {
        let nr = self.map.rows().len();
        let inv = self.map.inverse();
        DMatrix::from_fn(self.map.free().len(), nr, |j, i| inv[j * nr + i])
    }

    /// The DOF rows R the inverse serves.
    pub fn rows(&self) -> &[usize] {
        self.map.rows()
    }

    /// The free thrusters' indices, ascending.
    pub fn free(&self) -> &[usize] {
        self.map.free()
    }

    /// Number of DOFs.
    pub fn n_dof(&self) -> usize {
        self.map.n_dof()
    }
    /// Number of thrusters (free and fixed).
    pub fn n_thrusters(&self) -> usize {
        self.map.n_thrusters()
    }

    /// Same inputs and result as [`super::Allocator::solve`].
    pub fn solve(
        &mut self,
        tau_d: &[f64],
        limits: &[(f64, f64)],
        fixed: &[f64],
    ) -> Result<Allocation, AllocError> {
        let mut out = Allocation::new(self.n_dof(), self.n_thrusters());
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
        self.map.solve_into(tau_d, limits, fixed, out)
    }
}
