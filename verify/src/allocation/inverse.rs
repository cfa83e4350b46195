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
//! This module checks B_free (condition number by SVD); the inverse (by LU) and the map it
//! builds, [`InverseMap`], are `fathom-control`'s, the code the vehicle runs.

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
        // The inverse the vehicle computer computes too (fathom-control, nalgebra's LU order).
        let inv = InverseMap::free_inverse(&layout, rows)?;
        Ok(InverseAllocator {
            map: InverseMap::with_layout(layout, rows, inv)?,
        })
    }

    /// The weighted pseudo-inverse on the rows `rows`
    /// ([`InverseMap::pseudo_inverse`]: P = W⁻¹ B_Rᵀ (B_R W⁻¹ B_Rᵀ)⁻¹, the least Σ w_k T_k²
    /// producing the demand, each thrust clipped at its limit by the caller). Errors unless
    /// the rows are distinct DOFs, at most as many as free thrusters, and B_R W^(−1/2) has
    /// full row rank with condition number ≤ [`MAX_CONDITION`].
    pub fn pseudo_for_rows(
        b: &[f64],
        n_dof: usize,
        roles: &[ThrusterRole],
        rows: &[usize],
    ) -> Result<Self, AllocError> {
        let layout = fathom_control::allocation::Layout::new(b, n_dof, roles)?;
        let (nt, nr, nf) = (layout.nt, rows.len(), layout.free.len());
        if nr <= nf && rows.iter().all(|&r| r < layout.nd) {
            let w = layout.free_weights();
            let scaled = DMatrix::from_fn(nr, nf, |i, j| {
                layout.b[rows[i] * nt + layout.free[j]] / w[j].sqrt()
            });
            let sv = scaled.singular_values();
            let (smax, smin) = (sv.max(), sv.min());
            if !(smin > 0.0 && smax / smin <= MAX_CONDITION) {
                return Err(AllocError::InvalidInput(format!(
                    "the free thrusters cannot produce the allocated forces independently:                      B[rows, free] W^(-1/2) is rank-deficient or ill-conditioned (σ_max = {smax:e}, σ_min = {smin:e})"
                )));
            }
        }
        Ok(InverseAllocator {
            map: InverseMap::pseudo_inverse_on(layout, rows)?,
        })
    }

    /// The pseudo-inverse on every DOF of `model` ([`InverseAllocator::pseudo_for_rows`]):
    /// thrusters with `fixed[k]` are held, the others have weight 1.
    pub fn pseudo_for_model(model: &dyn VehicleModel, fixed: &[bool]) -> Result<Self, AllocError> {
        let (b, roles) = super::qp::model_configuration(model, fixed)?;
        let rows: Vec<usize> = (0..model.n_dof()).collect();
        InverseAllocator::pseudo_for_rows(&b, model.n_dof(), &roles, &rows)
    }

    /// From `model`: thrusters with `fixed[k]` are held; the rest (bounded by their speed
    /// limit or the inversion's speed cap, [`super::speed_limits`]) must make B_free square
    /// and invertible.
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

#[cfg(test)]
mod tests {
    use fathom_control::allocation::{lu_inverse, mat_mul};
    use nalgebra::DMatrix;

    /// A deterministic stream of test numbers in [-1, 1) (xorshift).
    fn numbers(seed: u64) -> impl FnMut() -> f64 {
        let mut s = seed;
        move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        }
    }

    /// fathom-control's no-std LU inverse and product give nalgebra's bits (`LU::try_inverse`,
    /// `DMatrix` product) on random matrices of every size up to 6, with scattered zeros and
    /// wide magnitudes: the vehicle computer's B_free⁻¹ and K are the verified ones.
    #[test]
    fn control_inverse_and_product_equal_nalgebra_bit_for_bit() {
        let mut next = numbers(0x9e37_79b9_7f4a_7c15);
        for trial in 0..600 {
            let n = 1 + trial % 6;
            let a: Vec<f64> = (0..n * n)
                .map(|_| {
                    let v = next();
                    if v.abs() < 0.15 {
                        0.0
                    } else {
                        v * 10f64.powi((next() * 4.0) as i32)
                    }
                })
                .collect();
            let m = DMatrix::from_row_slice(n, n, &a);
            let mut inv = vec![0.0; n * n];
            let ours = lu_inverse(&a, n, &mut inv);
            match m.clone().lu().try_inverse() {
                Some(want) if want.iter().all(|v| v.is_finite()) => {
                    assert!(ours, "trial {trial}: nalgebra inverts, ours refuses");
                    for r in 0..n {
                        for c in 0..n {
                            assert_eq!(
                                inv[r * n + c].to_bits(),
                                want[(r, c)].to_bits(),
                                "trial {trial}, entry ({r}, {c})"
                            );
                        }
                    }
                    let l = 1 + trial % 4;
                    let b: Vec<f64> = (0..l * n).map(|_| next()).collect();
                    let mut k = vec![0.0; l * n];
                    mat_mul(&b, &inv, l, n, n, &mut k);
                    let want_k = DMatrix::from_row_slice(l, n, &b) * &want;
                    for r in 0..l {
                        for c in 0..n {
                            assert_eq!(k[r * n + c].to_bits(), want_k[(r, c)].to_bits());
                        }
                    }
                }
                _ => assert!(!ours, "trial {trial}: singular for nalgebra, not for ours"),
            }
        }
    }
}
