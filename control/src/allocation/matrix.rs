//! The small dense matrix work of setting up an allocation, without `std`: the inverse of the
//! free configuration matrix B[R, free] and the coupling K = B[F, free] B[R, free]⁻¹ of the
//! partial feedback linearization.
//!
//! The inverse is LU with partial pivoting, in the operation order of nalgebra's
//! `LU::try_inverse` (pivot: the first row of largest |a| in the column; multipliers a_rc ·
//! (1/a_cc); rows updated a_rk − a_ck·f; forward substitution with the unit lower factor,
//! back substitution x_i = b_i / u_ii subtracted from the rows above in descending i), so a
//! vehicle computer gets the same bits as the verification library, which computes the
//! inverse with this function too (compared with nalgebra's in `verify`'s tests).

// Index loops mirror the elimination formulas.
#![allow(clippy::needless_range_loop)]

use crate::pfl::MAX_DOF;

/// `inv` = A⁻¹ for the row-major n×n `a` (n ≤ [`MAX_DOF`]), row-major. `false` (and `inv`
/// unspecified) when n is out of range, an entry is not finite, a pivot is zero or the
/// inverse is not finite.
pub fn lu_inverse(a: &[f64], n: usize, inv: &mut [f64]) -> bool {
    if n == 0 || n > MAX_DOF || a.len() != n * n || inv.len() != n * n {
        return false;
    }
    if a.iter().any(|v| !v.is_finite()) {
        return false;
    }
    let mut lu = [[0.0; MAX_DOF]; MAX_DOF];
    for r in 0..n {
        lu[r][..n].copy_from_slice(&a[r * n..(r + 1) * n]);
    }
    let mut swaps = [(0usize, 0usize); MAX_DOF];
    let mut n_swaps = 0;
    for i in 0..n {
        // The first row of largest |a_ri|, r ≥ i.
        let mut piv = i;
        let mut best = lu[i][i].abs();
        for (r, row) in lu.iter().enumerate().take(n).skip(i + 1) {
            if row[i].abs() > best {
                best = row[i].abs();
                piv = r;
            }
        }
        let diag = lu[piv][i];
        if diag == 0.0 {
            return false;
        }
        if piv != i {
            swaps[n_swaps] = (i, piv);
            n_swaps += 1;
            lu.swap(i, piv);
        }
        let inv_diag = 1.0 / diag;
        for r in i + 1..n {
            lu[r][i] *= inv_diag;
        }
        for k in i + 1..n {
            let p = lu[i][k];
            for r in i + 1..n {
                lu[r][k] += -p * lu[r][i];
            }
        }
    }
    // Columns of the identity, permuted, through L (unit diagonal) then U.
    for col in 0..n {
        let mut b = [0.0; MAX_DOF];
        b[col] = 1.0;
        for &(i, p) in &swaps[..n_swaps] {
            b.swap(i, p);
        }
        for i in 0..n.saturating_sub(1) {
            let c = b[i];
            for j in i + 1..n {
                b[j] += -c * lu[j][i];
            }
        }
        for i in (0..n).rev() {
            let d = lu[i][i];
            if d == 0.0 {
                return false;
            }
            let c = b[i] / d;
            b[i] = c;
            for j in 0..i {
                b[j] += -c * lu[j][i];
            }
        }
        for r in 0..n {
            inv[r * n + col] = b[r];
        }
    }
    inv.iter().all(|v| v.is_finite())
}

/// `out` = A B for the row-major `a` (m×l) and `b` (l×n), row-major m×n: each entry the
/// products a_ik b_kj summed over k in ascending order, starting from the first product.
pub fn mat_mul(a: &[f64], b: &[f64], m: usize, l: usize, n: usize, out: &mut [f64]) {
    for i in 0..m {
        for j in 0..n {
            let mut s = if l > 0 { a[i * l] * b[j] } else { 0.0 };
            for k in 1..l {
                s += a[i * l + k] * b[k * n + j];
            }
            out[i * n + j] = s;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A A⁻¹ = I to rounding on a matrix that needs row swaps, and the testbed's B[C, free]
    /// gives the closed form of the module doc of `inverse.rs` exactly.
    #[test]
    fn inverse_of_pivoted_and_testbed_matrices() {
        let a = [0.5, 2.0, -1.0, 4.0, 0.25, 3.0, -2.0, 1.5, 0.75];
        let mut inv = [0.0; 9];
        assert!(lu_inverse(&a, 3, &mut inv));
        let mut prod = [0.0; 9];
        mat_mul(&a, &inv, 3, 3, 3, &mut prod);
        for r in 0..3 {
            for c in 0..3 {
                let want = if r == c { 1.0 } else { 0.0 };
                assert!((prod[r * 3 + c] - want).abs() < 1e-14, "{prod:?}");
            }
        }
        let l = 0.585;
        let b = [-1.0, -1.0, l, -l];
        let mut inv = [0.0; 4];
        assert!(lu_inverse(&b, 2, &mut inv));
        assert_eq!(inv[0], -0.5);
        assert_eq!(inv[2], -0.5);
        assert!((inv[1] - 1.0 / (2.0 * l)).abs() < 1e-15);
        assert!((inv[3] + 1.0 / (2.0 * l)).abs() < 1e-15);
    }

    #[test]
    fn singular_and_bad_inputs_are_refused() {
        let mut inv = [0.0; 4];
        assert!(!lu_inverse(&[1.0, 2.0, 2.0, 4.0], 2, &mut inv));
        assert!(!lu_inverse(&[1.0, f64::NAN, 0.0, 1.0], 2, &mut inv));
        assert!(!lu_inverse(&[1.0, 0.0, 0.0], 2, &mut inv));
        assert!(!lu_inverse(&[], 0, &mut []));
    }
}
