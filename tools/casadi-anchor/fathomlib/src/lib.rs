//! `extern "C"` entry points to the baked testbed's `xdot`, `dfdx`, `dfdn` and
//! `xdot_and_jacobians`, separate and fused, for the C harness of the CasADi comparison. Each
//! is one real call, as CasADi's function is. Matrices are written row-major.

use generated::{testbed_auv_baked as sep, testbed_auv_baked_fma as fma};

/// Write `m` row-major into `out`.
fn put<const R: usize, const C: usize>(m: &[[f64; C]; R], out: &mut [f64]) {
    for (i, row) in m.iter().enumerate() {
        out[i * C..(i + 1) * C].copy_from_slice(row);
    }
}

macro_rules! entry_points {
    ($module:ident, $xdot:ident, $dfdx:ident, $dfdn:ident, $all:ident $(, #[$attr:meta])?) => {
        /// ẋ = f(x, n) into `out` (6).
        ///
        /// # Safety
        /// `x`, `n` point to 6 and 3 doubles, `out` to 6; for the fused module, a CPU with FMA.
        #[no_mangle]
        $(#[$attr])?
        pub unsafe extern "C" fn $xdot(x: *const [f64; 6], n: *const [f64; 3], out: *mut f64) {
            let f = $module::Model.xdot(&*x, &*n);
            std::slice::from_raw_parts_mut(out, 6).copy_from_slice(&f);
        }
        /// ∂f/∂x into `out` (36, row-major).
        ///
        /// # Safety
        /// As the `xdot` entry point, `out` 36 doubles.
        #[no_mangle]
        $(#[$attr])?
        pub unsafe extern "C" fn $dfdx(x: *const [f64; 6], n: *const [f64; 3], out: *mut f64) {
            put(&$module::Model.dfdx(&*x, &*n), std::slice::from_raw_parts_mut(out, 36));
        }
        /// ∂f/∂n into `out` (18, row-major).
        ///
        /// # Safety
        /// As the `xdot` entry point, `out` 18 doubles.
        #[no_mangle]
        $(#[$attr])?
        pub unsafe extern "C" fn $dfdn(x: *const [f64; 6], n: *const [f64; 3], out: *mut f64) {
            put(&$module::Model.dfdn(&*x, &*n), std::slice::from_raw_parts_mut(out, 18));
        }
        /// f, ∂f/∂x, ∂f/∂n from the one fused function into `out` (6 + 36 + 18).
        ///
        /// # Safety
        /// As the `xdot` entry point, `out` 60 doubles.
        #[no_mangle]
        $(#[$attr])?
        pub unsafe extern "C" fn $all(x: *const [f64; 6], n: *const [f64; 3], out: *mut f64) {
            let (f, jx, jn) = $module::Model.xdot_and_jacobians(&*x, &*n);
            let out = std::slice::from_raw_parts_mut(out, 60);
            out[..6].copy_from_slice(&f);
            put(&jx, &mut out[6..42]);
            put(&jn, &mut out[42..]);
        }
    };
}

entry_points!(sep, fathom_xdot, fathom_dfdx, fathom_dfdn, fathom_all);
entry_points!(
    fma,
    fathom_xdot_fma,
    fathom_dfdx_fma,
    fathom_dfdn_fma,
    fathom_all_fma,
    #[target_feature(enable = "fma")]
);
