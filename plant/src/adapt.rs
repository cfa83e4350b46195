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

/// `values[i] = v` after the checks [`crate::Plant::set_param`] promises:
/// [`crate::PlantError::UnknownParameter`] for an index out of range, then
/// [`crate::PlantError::NotFinite`] for a NaN or infinite `v` (`values` unchanged on error).
#[inline]
pub fn set_checked(values: &mut [f64], i: usize, v: f64) -> Result<(), crate::PlantError> {
    if i >= values.len() {
        return Err(crate::PlantError::UnknownParameter);
    }
    if !v.is_finite() {
        return Err(crate::PlantError::NotFinite);
    }
    values[i] = v;
    Ok(())
}

/// Every `(name, v)` of `given` written into `values` through `index` (name → index) and
/// [`set_checked`], in order, stopping at the first unknown name or non-finite value, as
/// [`crate::Plant::set_params_by_name`] promises (a caller passes a copy and keeps it only on
/// `Ok`).
pub fn set_checked_by_name(
    values: &mut [f64],
    given: &[(&str, f64)],
    index: impl Fn(&str) -> Option<usize>,
) -> Result<(), crate::PlantError> {
    for &(name, v) in given {
        let i = index(name).ok_or(crate::PlantError::UnknownParameter)?;
        set_checked(values, i, v)?;
    }
    Ok(())
}
