//! Slice adapters used by generated `Plant` implementations: fixed-size arrays in, row-major
//! slices out, NaN (never a panic) when a slice has the wrong length.

/// `s` as a fixed-size array, `None` when its length is not `N`.
#[inline]
pub fn array<const N: usize>(s: &[f64]) -> Option<&[f64; N]> {
    s.try_into().ok()
}

/// Copy `src` into `out` when the lengths agree, otherwise fill `out` with NaN.
#[inline]
pub fn put(src: &[f64], out: &mut [f64]) {
    if src.len() == out.len() {
        out.copy_from_slice(src);
    } else {
        out.fill(f64::NAN);
    }
}

/// Fill `out` with NaN (an input slice had the wrong length).
#[inline]
pub fn nan(out: &mut [f64]) {
    out.fill(f64::NAN);
}

/// Copy a row-major `[[f64; C]; R]` into `out` (length `R·C`), NaN on a length mismatch.
#[inline]
pub fn put_matrix<const R: usize, const C: usize>(m: &[[f64; C]; R], out: &mut [f64]) {
    put(m.as_flattened(), out)
}
