//! `extern "C"` entry points to the baked testbed's `xdot`, separate and fused, for the C
//! harness of the CasADi comparison. Each is one real call, as CasADi's function is.

use generated::{testbed_auv_baked, testbed_auv_baked_fma};

/// ẋ = f(x, n) of the baked testbed (separate multiplications and additions, the default).
///
/// # Safety
/// `x`, `n` and `out` point to 6, 3 and 6 doubles.
#[no_mangle]
pub unsafe extern "C" fn fathom_xdot(x: *const [f64; 6], n: *const [f64; 3], out: *mut [f64; 6]) {
    unsafe { *out = testbed_auv_baked::Model.xdot(&*x, &*n) }
}

/// The same with fused multiply-adds, compiled with the `fma` target feature (the harness
/// calls it only where the CPU has FMA).
///
/// # Safety
/// As [`fathom_xdot`], on a CPU with FMA.
#[no_mangle]
#[target_feature(enable = "fma")]
pub unsafe extern "C" fn fathom_xdot_fma(
    x: *const [f64; 6],
    n: *const [f64; 3],
    out: *mut [f64; 6],
) {
    unsafe { *out = testbed_auv_baked_fma::Model.xdot(&*x, &*n) }
}
