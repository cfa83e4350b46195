//! Closed-form allocation for a square, invertible configuration: T_free = B_free⁻¹ (τ_d − τ_fixed)
//! ([`InverseMap`]). [`InverseMap::from_configuration`] computes B_free⁻¹ here
//! ([`super::matrix::lu_inverse`]); the verification library's
//! `verify::allocation::InverseAllocator` adds a condition-number check and uses the same
//! inverse, so a vehicle computer and the verification get the same bits.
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

use super::layout::{AllocError, AllocStatus, Allocation, Layout, ThrusterRole};
use super::matrix::{lu_inverse, mat_mul};
use crate::scalar::Scalar;
use alloc::vec;
use alloc::vec::Vec;

/// Eq. 8 inverted on a row subset R of B: T_free = B[R, free]⁻¹ (τ_R − τ_fix,R), with the
/// inverse given. Holds its buffers, so [`InverseMap::solve_into`] and
/// [`InverseMap::free_thrusts`] allocate nothing.
#[derive(Clone, Debug)]
pub struct InverseMap {
    layout: Layout,
    /// The rows R of B the inverse serves.
    rows: Vec<usize>,
    /// B[R, free]⁻¹, row-major n_free × |R| (n_free = |R|).
    inv: Vec<f64>,
    /// Preallocated τ_d − τ_fixed and T_free.
    rhs: Vec<f64>,
    x: Vec<f64>,
}

impl InverseMap {
    /// The map for configuration `b` (nd×nt, row-major; `n_dof` rows), thruster `roles`, the
    /// DOF rows `rows` (distinct, as many as free thrusters) and `inv` = B[rows, free]⁻¹
    /// (row-major n_free × |rows|, finite). Errors name what does not fit; whether `inv` is
    /// the inverse is the caller's (the verification library computes it).
    pub fn new(
        b: &[f64],
        n_dof: usize,
        roles: &[ThrusterRole],
        rows: &[usize],
        inv: Vec<f64>,
    ) -> Result<Self, AllocError> {
        let layout = InverseMap::layout_for(b, n_dof, roles, rows)?;
        InverseMap::with_layout(layout, rows, inv)
    }

    /// The map for configuration `b`, `roles` and `rows` as in [`InverseMap::new`], with
    /// B[rows, free]⁻¹ computed ([`InverseMap::free_inverse`]). No condition-number check:
    /// the verification library refuses an ill-conditioned configuration before it is
    /// deployed.
    pub fn from_configuration(
        b: &[f64],
        n_dof: usize,
        roles: &[ThrusterRole],
        rows: &[usize],
    ) -> Result<Self, AllocError> {
        let layout = InverseMap::layout_for(b, n_dof, roles, rows)?;
        let inv = InverseMap::free_inverse(&layout, rows)?;
        InverseMap::with_layout(layout, rows, inv)
    }

    /// B[rows, free]⁻¹ (row-major n_free × |rows|) on a `layout` from
    /// [`InverseMap::layout_for`] for the same `rows`, by LU with partial pivoting
    /// ([`super::matrix::lu_inverse`]). Errors when it is singular.
    pub fn free_inverse(layout: &Layout, rows: &[usize]) -> Result<Vec<f64>, AllocError> {
        let nf = layout.free.len();
        if rows.len() != nf || rows.iter().any(|&r| r >= layout.nd) {
            return Err(AllocError::InvalidInput(alloc::format!(
                "the rows of the inverse allocation do not fit its layout ({} rows, {nf} free thrusters)",
                rows.len()
            )));
        }
        let mut bf = vec![0.0; nf * nf];
        for (i, &r) in rows.iter().enumerate() {
            for (j, &k) in layout.free.iter().enumerate() {
                bf[i * nf + j] = layout.b[r * layout.nt + k];
            }
        }
        let mut inv = vec![0.0; nf * nf];
        if !lu_inverse(&bf, nf, &mut inv) {
            return Err(AllocError::InvalidInput(
                "free configuration matrix is singular".into(),
            ));
        }
        Ok(inv)
    }

    /// The coupling K = B[dofs, free] B[R, free]⁻¹ (row-major |dofs| × |R|) of the partial
    /// feedback linearization: the force the free thrusters put on the DOFs `dofs` (the
    /// uncontrolled ones) per unit of allocated demand ([`crate::Structure::coupling`]).
    pub fn coupling(&self, dofs: &[usize]) -> Vec<f64> {
        let (nf, nr, nt) = (self.layout.free.len(), self.rows.len(), self.layout.nt);
        let mut b_f = vec![0.0; dofs.len() * nf];
        for (i, &d) in dofs.iter().enumerate() {
            for (j, &k) in self.layout.free.iter().enumerate() {
                b_f[i * nf + j] = self.layout.b[d * nt + k];
            }
        }
        let mut k = vec![0.0; dofs.len() * nr];
        mat_mul(&b_f, &self.inv, dofs.len(), nf, nr, &mut k);
        k
    }

    /// The checks of [`InverseMap::new`] on the configuration and the rows alone: `b` and
    /// `roles` valid, `rows` distinct DOFs, as many as free thrusters. The layout it returns
    /// is the one to compute B[rows, free]⁻¹ from and to pass to [`InverseMap::with_layout`].
    pub fn layout_for(
        b: &[f64],
        n_dof: usize,
        roles: &[ThrusterRole],
        rows: &[usize],
    ) -> Result<Layout, AllocError> {
        let layout = Layout::new(b, n_dof, roles)?;
        let nd = layout.nd;
        let nr = rows.len();
        let nf = layout.free.len();
        if let Some(&r) = rows.iter().find(|&&r| r >= nd) {
            return Err(AllocError::InvalidInput(alloc::format!(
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
                alloc::format!(
                    "the inverse allocator needs as many free thrusters as DOFs: {nf} free, {nd} DOFs"
                )
            } else {
                alloc::format!(
                    "the inverse allocator needs as many free thrusters as allocated DOFs: {nf} free, {nr} DOFs"
                )
            }));
        }
        Ok(layout)
    }

    /// The map on a `layout` from [`InverseMap::layout_for`] for the same `rows`, with `inv` =
    /// B[rows, free]⁻¹ (row-major n_free × |rows|, finite).
    pub fn with_layout(layout: Layout, rows: &[usize], inv: Vec<f64>) -> Result<Self, AllocError> {
        let (nd, nr, nf) = (layout.nd, rows.len(), layout.free.len());
        if nr != nf || rows.iter().any(|&r| r >= nd) {
            return Err(AllocError::InvalidInput(alloc::format!(
                "the rows of the inverse allocation do not fit its layout ({nr} rows, {nf} free thrusters, {nd} DOFs)"
            )));
        }
        if inv.len() != nf * nr || inv.iter().any(|v| !v.is_finite()) {
            return Err(AllocError::InvalidInput(alloc::format!(
                "the inverse of the free configuration matrix must be {nf}×{nr} finite numbers"
            )));
        }
        Ok(InverseMap {
            inv,
            rows: rows.to_vec(),
            rhs: vec![0.0; nd],
            x: vec![0.0; nf],
            layout,
        })
    }

    /// The validated configuration (B, roles, free thrusters).
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// The free thrusters' thrusts T_free = B[R, free]⁻¹ r for the demand r = τ_R − τ_fix,R
    /// (one entry per row of [`InverseMap::rows`]), over any scalar (the simulator on
    /// `f64`, the linearization on dual numbers). `out[j]` is the thrust of the j-th free
    /// thruster ([`InverseMap::free`]), N. No clipping, no allocation.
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

    /// B[R, free]⁻¹, row-major n_free × |R|.
    pub fn inverse(&self) -> &[f64] {
        &self.inv
    }

    /// The DOF rows R the inverse serves.
    pub fn rows(&self) -> &[usize] {
        &self.rows
    }

    /// The free thrusters' indices, ascending.
    pub fn free(&self) -> &[usize] {
        &self.layout.free
    }

    /// Number of DOFs.
    pub fn n_dof(&self) -> usize {
        self.layout.nd
    }
    /// Number of thrusters (free and fixed).
    pub fn n_thrusters(&self) -> usize {
        self.layout.nt
    }

    /// The allocation of demand `tau_d` (nd) with thrust `limits` (per thruster; (−∞, ∞) for
    /// an unbounded one) and the `fixed` thrusts (per thruster; read for fixed ones), into a
    /// reused `out` (allocation-free): T_free from the inverse, clipped to the limits, with
    /// the saturation flags, τ_achieved and the slack.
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
