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
    /// B[R, free]⁻¹, row-major n_free × |R| (n_free = |R|), or the pseudo-inverse's P
    /// (n_free ≥ |R|).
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

    /// The weighted pseudo-inverse allocation on the rows `rows`: T_free = P r with
    /// P = W⁻¹ B_Rᵀ (B_R W⁻¹ B_Rᵀ)⁻¹, B_R = B[rows, free] and W = diag(w_k) the free
    /// thrusters' weights ([`ThrusterRole::Free`], 1/N²): of all thrusts that produce the
    /// demand r exactly, the one of least Σ w_k T_k² (the minimum-norm solution; with all DOFs
    /// controlled it is the field's pseudo-inverse of the configuration matrix, B⁺ τ). Needs
    /// at least as many free thrusters as rows and B_R of full row rank; a square B_R gives
    /// B_R⁻¹ (to rounding). Thrusts beyond a limit are clipped by the caller, thruster by
    /// thruster (no redistribution: that is the QP's).
    pub fn pseudo_inverse(
        b: &[f64],
        n_dof: usize,
        roles: &[ThrusterRole],
        rows: &[usize],
    ) -> Result<Self, AllocError> {
        InverseMap::pseudo_inverse_on(Layout::new(b, n_dof, roles)?, rows)
    }

    /// [`InverseMap::pseudo_inverse`] on a validated `layout` (which the verification
    /// library also reads for its condition-number check).
    pub fn pseudo_inverse_on(layout: Layout, rows: &[usize]) -> Result<Self, AllocError> {
        let (nt, nf, nr) = (layout.nt, layout.free.len(), rows.len());
        check_rows(rows, layout.nd)?;
        if nr == 0 || nf < nr {
            return Err(AllocError::InvalidInput(alloc::format!(
                "the pseudo-inverse allocator needs at least one allocated DOF and as many free thrusters: {nf} free, {nr} DOFs"
            )));
        }
        let w_inv: Vec<f64> = layout.free_weights().iter().map(|w| 1.0 / w).collect();
        let b_r = |i: usize, j: usize| layout.b[rows[i] * nt + layout.free[j]];
        // G = B_R W⁻¹ B_Rᵀ (nr×nr, symmetric positive definite at full row rank).
        let mut g = vec![0.0; nr * nr];
        for i in 0..nr {
            for l in 0..nr {
                let mut v = 0.0;
                for j in 0..nf {
                    v += b_r(i, j) * w_inv[j] * b_r(l, j);
                }
                g[i * nr + l] = v;
            }
        }
        let mut g_inv = vec![0.0; nr * nr];
        if !lu_inverse(&g, nr, &mut g_inv) {
            return Err(AllocError::InvalidInput(
                "the free thrusters cannot produce the allocated forces independently: B[rows, free] W⁻¹ B[rows, free]ᵀ is singular".into(),
            ));
        }
        // P = W⁻¹ B_Rᵀ G⁻¹ (nf×nr).
        let mut p = vec![0.0; nf * nr];
        for j in 0..nf {
            for c in 0..nr {
                let mut v = 0.0;
                for i in 0..nr {
                    v += b_r(i, j) * g_inv[i * nr + c];
                }
                p[j * nr + c] = w_inv[j] * v;
            }
        }
        // B_R P = I, or G was singular in all but rounding.
        for i in 0..nr {
            for c in 0..nr {
                let v: f64 = (0..nf).map(|j| b_r(i, j) * p[j * nr + c]).sum();
                let want = if i == c { 1.0 } else { 0.0 };
                if !((v - want).abs() <= 1e-9) {
                    return Err(AllocError::InvalidInput(
                        "the free thrusters cannot produce the allocated forces independently: B[rows, free] is rank-deficient".into(),
                    ));
                }
            }
        }
        InverseMap::with_matrix(layout, rows, p)
    }

    /// The map with any linear P = `m` (row-major n_free × |rows|, finite): the inverse's
    /// B[rows, free]⁻¹ or the pseudo-inverse's P.
    fn with_matrix(layout: Layout, rows: &[usize], m: Vec<f64>) -> Result<Self, AllocError> {
        let (nd, nr, nf) = (layout.nd, rows.len(), layout.free.len());
        if m.len() != nf * nr || m.iter().any(|v| !v.is_finite()) || rows.iter().any(|&r| r >= nd) {
            return Err(AllocError::InvalidInput(alloc::format!(
                "the allocation map must be {nf}×{nr} finite numbers on DOF rows"
            )));
        }
        Ok(InverseMap {
            inv: m,
            rows: rows.to_vec(),
            rhs: vec![0.0; nd],
            x: vec![0.0; nf],
            layout,
        })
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
        check_rows(rows, nd)?;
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
        InverseMap::with_matrix(layout, rows, inv)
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

    /// The map's matrix: B[R, free]⁻¹ (inverse) or P (pseudo-inverse), row-major n_free × |R|.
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

/// `rows` are distinct DOFs of the `nd` (the rows of an inverse or pseudo-inverse map).
fn check_rows(rows: &[usize], nd: usize) -> Result<(), AllocError> {
    if let Some(&r) = rows.iter().find(|&&r| r >= nd) {
        return Err(AllocError::InvalidInput(alloc::format!(
            "row {r} of the inverse allocation is not a DOF (only {nd} DOFs)"
        )));
    }
    if (1..rows.len()).any(|i| rows[..i].contains(&rows[i])) {
        return Err(AllocError::InvalidInput(
            "the rows of the inverse allocation repeat a DOF".into(),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn free(weight: f64) -> ThrusterRole {
        ThrusterRole::Free {
            weight,
            bounded: false,
        }
    }

    /// On a square B[C, free] (the testbed's heave and pitch rows with vf, va) the
    /// pseudo-inverse is the inverse, to rounding.
    #[test]
    fn square_pseudo_inverse_is_the_inverse() {
        // Rows surge, heave, pitch; thrusters p (fixed), vf, va.
        let l = 0.585;
        let b = [1.0, 0.0, 0.0, 0.0, -1.0, -1.0, 0.0, l, -l];
        let roles = [ThrusterRole::Fixed, free(1.0), free(1.0)];
        let inv = InverseMap::from_configuration(&b, 3, &roles, &[1, 2]).unwrap();
        let pinv = InverseMap::pseudo_inverse(&b, 3, &roles, &[1, 2]).unwrap();
        for (a, p) in inv.inverse().iter().zip(pinv.inverse()) {
            assert!((a - p).abs() <= 1e-15 * (1.0 + a.abs()), "{a} vs {p}");
        }
    }

    /// On 2 rows and 4 weighted thrusters: B_R P = I (the demand is produced exactly), and
    /// P r is W-orthogonal to the null space of B_R (Σ w_k (P r)_k v_k = 0 for B_R v = 0), the
    /// condition for the least Σ w_k T_k².
    #[test]
    fn weighted_pseudo_inverse_is_the_minimum_weighted_norm_right_inverse() {
        // Rows: heave (all push −z), pitch (lever arms 0.4, 0.1, −0.2, −0.5).
        let b = [-1.0, -1.0, -1.0, -1.0, 0.4, 0.1, -0.2, -0.5];
        let w = [1.0, 2.0, 0.5, 4.0];
        let roles = w.map(free);
        let m = InverseMap::pseudo_inverse(&b, 2, &roles, &[0, 1]).unwrap();
        let p = m.inverse();
        for i in 0..2 {
            for c in 0..2 {
                let v: f64 = (0..4).map(|j| b[i * 4 + j] * p[j * 2 + c]).sum();
                let want = if i == c { 1.0 } else { 0.0 };
                assert!((v - want).abs() < 1e-14, "(B P)[{i}][{c}] = {v}");
            }
        }
        // Two null vectors of B_R, by hand: B_R v = 0.
        for v in [[1.0, -2.0, 1.0, 0.0], [1.0, -1.5, 0.0, 0.5]] {
            for c in 0..2 {
                let bv: f64 = (0..2)
                    .map(|i| (0..4).map(|j| b[i * 4 + j] * v[j]).sum::<f64>().abs())
                    .sum();
                assert!(bv < 1e-15, "not a null vector: {bv}");
                let dot: f64 = (0..4).map(|j| w[j] * p[j * 2 + c] * v[j]).sum();
                assert!(dot.abs() < 1e-14, "column {c}: W-inner product {dot}");
            }
        }
        // Equal weights spread a heave demand equally.
        let m = InverseMap::pseudo_inverse(&b, 2, &[1.0; 4].map(free), &[0]).unwrap();
        for j in 0..4 {
            assert!((m.inverse()[j] + 0.25).abs() < 1e-15);
        }
    }

    #[test]
    fn pseudo_inverse_refuses_what_it_cannot_allocate() {
        let b = [-1.0, -1.0, 0.4, 0.4];
        let roles = [free(1.0), free(1.0)];
        // The two thrusters have one lever arm: pitch and heave are not independent.
        assert!(InverseMap::pseudo_inverse(&b, 2, &roles, &[0, 1]).is_err());
        // More rows than free thrusters.
        let one = [ThrusterRole::Fixed, free(1.0)];
        assert!(InverseMap::pseudo_inverse(&b, 2, &one, &[0, 1]).is_err());
        // Repeated or out-of-range rows.
        assert!(InverseMap::pseudo_inverse(&b, 2, &roles, &[0, 0]).is_err());
        assert!(InverseMap::pseudo_inverse(&b, 2, &roles, &[2]).is_err());
    }
}
