//! Eigenvalues of a real square matrix: nalgebra's real Schur form (the reported values), and
//! faer's eigenvalue solver (an independent implementation, for cross-checks).

use super::StabilityError;
use nalgebra::DMatrix;

/// Eigenvalues (re, im) of `a` from nalgebra's real Schur decomposition (Francis QR),
/// sorted by real part, then imaginary part; from faer's solver when nalgebra's iteration
/// does not converge. Error for a non-square or non-finite matrix, or if both fail.
pub fn eigenvalues(a: &DMatrix<f64>) -> Result<Vec<(f64, f64)>, StabilityError> {
    if !checked(a)? {
        return Ok(Vec::new());
    }
    // nalgebra's deflation test compares a subdiagonal entry with eps·(|h_ii| + |h_jj|): on a
    // block whose diagonal is exactly zero (e.g. an estimator state that is a pure integrator
    // of a zero signal at the trim) it can never deflate, and the iteration runs out. faer's
    // solver (LAPACK-style, an independent implementation) handles those; its values are
    // then the reported ones.
    let Some(schur) = nalgebra::linalg::Schur::try_new(a.clone(), f64::EPSILON, 100_000) else {
        return eigenvalues_faer(a).map_err(|e| {
            StabilityError::Eigen(format!(
                "nalgebra's Schur iteration did not converge, and faer failed too ({e})"
            ))
        });
    };
    let mut out: Vec<(f64, f64)> = schur
        .complex_eigenvalues()
        .iter()
        .map(|c| (c.re, c.im))
        .collect();
    sort(&mut out);
    Ok(out)
}

/// Eigenvalues (re, im) of `a` from faer (`Mat::eigenvalues`), sorted as [`eigenvalues`].
pub fn eigenvalues_faer(a: &DMatrix<f64>) -> Result<Vec<(f64, f64)>, StabilityError> {
    if !checked(a)? {
        return Ok(Vec::new());
    }
    let m = faer::Mat::<f64>::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)]);
    let ev = m
        .eigenvalues()
        .map_err(|e| StabilityError::Eigen(format!("faer: {e:?}")))?;
    let mut out: Vec<(f64, f64)> = ev.iter().map(|c| (c.re, c.im)).collect();
    sort(&mut out);
    Ok(out)
}

/// The input checks both solvers share: an error for a non-square or non-finite matrix;
/// `false` for an empty one (no eigenvalues), `true` otherwise.
fn checked(a: &DMatrix<f64>) -> Result<bool, StabilityError> {
    if !a.is_square() {
        return Err(StabilityError::Eigen(format!(
            "matrix is {}×{}, not square",
            a.nrows(),
            a.ncols()
        )));
    }
    if a.iter().any(|v| !v.is_finite()) {
        return Err(StabilityError::Eigen(
            "the matrix has non-finite entries".into(),
        ));
    }
    Ok(a.nrows() > 0)
}

fn sort(v: &mut [(f64, f64)]) {
    v.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
}
