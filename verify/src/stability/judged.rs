//! Which eigenvalues the verdict judges: all of them except proven free integrators.
//!
//! A free integrator is a position p that nothing depends on. It is *proven* from the
//! closed-loop Jacobian A itself, not from its name: p is free when column p of A is exactly
//! zero outside the rows of the free integrators found before it (x and y of a vehicle with
//! free surge and sway, then a free yaw on which only ẋ and ẏ depend). The derivatives are
//! exact (dual numbers through generated Jacobians) derivatives of the rounded computation, so
//! a structural zero is 0.0 where no terms cancel, and the rounding of a cancellation where
//! they do: the α-UDE's law on the BlueROV2 at hover forms ψ-dependent products of J(η)⁻¹
//! whose ψ-derivatives cancel only to rounding. "Zero" is therefore
//! |A_ip| ≤ [`STRUCTURAL_ZERO`] · max |A| (that is ≈ 4,500 ulps of the largest entry; a
//! physical dependence that weak moves no eigenvalue beyond the eigensolver's own rounding
//! for a simple root, and the proof below then holds for A with those entries set to 0).
//!
//! **Proof that the rest of the spectrum is exactly the spectrum of the reduced matrix.** Let
//! p₁, …, p_k be the free integrators in the order found, F = {p₁ … p_k}, R the other
//! indices. Column p_j of A is non-zero only in rows p₁ … p_{j−1}, so A[R, F] = 0 and A[F, F]
//! is strictly upper triangular in the order p₁ … p_k (nilpotent). With the rows and columns
//! permuted to (F, R), A = [[A\[F,F\], A\[F,R\]], [0, A\[R,R\]]] is block upper triangular, and
//! det(sI − A) = s^k · det(sI − A\[R,R\]). The k free integrators are exactly the eigenvalue 0
//! (k-fold); every other eigenvalue of A is an eigenvalue of A\[R,R\], which is what the verdict
//! judges (no eigenvalue "near 0" is dropped by proximity).
//!
//! The sampled loop's one-step map Φ is judged the same way on Φ − I (a free integrator is
//! the eigenvalue 1 of Φ).

use nalgebra::DMatrix;

/// Entries of A (or Φ − I) at most this times its largest |entry| are rounding of a
/// structural zero (module doc).
pub const STRUCTURAL_ZERO: f64 = 1e-12;

/// The free integrators among `candidates` (positions), proven from the columns of `m`
/// (see the module doc), in the order found. `m` is A (continuous) or Φ − I (sampled).
pub fn free_integrators(m: &DMatrix<f64>, candidates: &[usize]) -> Vec<usize> {
    let n = m.nrows().min(m.ncols());
    let zero = STRUCTURAL_ZERO * m.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
    let mut found: Vec<usize> = Vec::new();
    loop {
        let next = candidates.iter().copied().find(|&p| {
            p < n
                && !found.contains(&p)
                && (0..m.nrows())
                    .filter(|i| !found.contains(i))
                    .all(|i| m[(i, p)].abs() <= zero)
        });
        match next {
            Some(p) => found.push(p),
            None => return found,
        }
    }
}

/// `m` without the rows and columns in `drop`.
pub fn reduced(m: &DMatrix<f64>, drop: &[usize]) -> DMatrix<f64> {
    let keep: Vec<usize> = (0..m.nrows()).filter(|i| !drop.contains(i)).collect();
    DMatrix::from_fn(keep.len(), keep.len(), |i, j| m[(keep[i], keep[j])])
}

/// Φ − I.
pub fn minus_identity(phi: &DMatrix<f64>) -> DMatrix<f64> {
    let n = phi.nrows();
    phi - DMatrix::<f64>::identity(n, n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stability::eigen::eigenvalues;

    #[test]
    fn chained_free_positions_are_found_in_order_and_the_rest_is_exact() {
        // States (x, y, psi, u): ẋ = u + 2ψ, ẏ = 3ψ, ψ̇ = 0, u̇ = −0.5 u + 0.1.
        // Column x and y are zero; column ψ is non-zero only in rows x and y (found before it).
        let a = DMatrix::from_row_slice(
            4,
            4,
            &[
                0.0, 0.0, 2.0, 1.0, //
                0.0, 0.0, 3.0, 0.0, //
                0.0, 0.0, 0.0, 0.0, //
                0.0, 0.0, 0.0, -0.5,
            ],
        );
        let f = free_integrators(&a, &[0, 1, 2]);
        assert_eq!(f, vec![0, 1, 2]);
        let r = reduced(&a, &f);
        assert_eq!(r.nrows(), 1);
        assert_eq!(eigenvalues(&r).unwrap(), vec![(-0.5, 0.0)]);
    }

    #[test]
    fn a_position_something_depends_on_is_not_free() {
        // ẋ = u, u̇ = −x − u: x is a position with a non-zero column (a spring): judged.
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -1.0, -1.0]);
        assert!(free_integrators(&a, &[0]).is_empty());
        // A weak but real dependence (1e-9 of the largest entry) is judged too.
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -1e-9, -1.0]);
        assert!(free_integrators(&a, &[0]).is_empty());
    }

    #[test]
    fn the_rounding_of_a_cancellation_is_a_structural_zero() {
        // ẋ = u, u̇ = −u + δ x with δ the rounding residue of a cancellation (1e-17, as on the
        // BlueROV2's α-UDE loop at hover): x is free, and the reduced spectrum is −1.
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 1e-17, -1.0]);
        assert_eq!(free_integrators(&a, &[0]), vec![0]);
        assert_eq!(eigenvalues(&reduced(&a, &[0])).unwrap(), vec![(-1.0, 0.0)]);
        // The threshold is relative to the matrix's scale: at 1e-13 of max |A| still zero,
        // at 1e-11 not.
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 100.0, 1e-11, -1.0]);
        assert_eq!(free_integrators(&a, &[0]), vec![0]);
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 100.0, 1e-9, -1.0]);
        assert!(free_integrators(&a, &[0]).is_empty());
    }

    #[test]
    fn sampled_map_free_integrator_is_the_eigenvalue_one() {
        // Φ = [[1, dt], [0, 0.9]]: x_{k+1} = x_k + dt u_k.
        let phi = DMatrix::from_row_slice(2, 2, &[1.0, 0.01, 0.0, 0.9]);
        let f = free_integrators(&minus_identity(&phi), &[0]);
        assert_eq!(f, vec![0]);
        assert_eq!(eigenvalues(&reduced(&phi, &f)).unwrap(), vec![(0.9, 0.0)]);
    }
}
