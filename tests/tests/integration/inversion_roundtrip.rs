//! Thrust inversion round trip on the reference propeller.

use fathom_tests::reference::ReferenceTestbed;
use verify::VehicleModel;
use verify::{invert_thrust, InversionError, THRUST_TOL};

#[test]
fn round_trips_over_the_four_quadrants() {
    let m = ReferenceTestbed::paper();
    let mut count = 0;
    for i in 0..=40 {
        let n = -100.0 + 5.0 * i as f64; // includes 0
        for j in 0..=12 {
            let va = -3.0 + 0.5 * j as f64; // includes 0
            let t = m.thrust(1, n, va);
            for warm in [0.0, n, -n, 50.0] {
                let got = invert_thrust(&m, 1, t, va, warm)
                    .unwrap_or_else(|e| panic!("n {n} va {va}: {e}"));
                let back = m.thrust(1, got, va);
                assert!(
                    (back - t).abs() <= THRUST_TOL,
                    "n {n} va {va} warm {warm}: T {t} -> n {got} -> T {back}"
                );
                count += 1;
            }
        }
    }
    assert_eq!(count, 41 * 13 * 4);
}

#[test]
fn refuses_non_finite_and_unreachable() {
    let m = ReferenceTestbed::paper();
    assert!(matches!(
        invert_thrust(&m, 0, f64::NAN, 0.0, 0.0),
        Err(InversionError::NonFinite { .. })
    ));
    assert!(matches!(
        invert_thrust(&m, 0, 1.0, f64::INFINITY, 0.0),
        Err(InversionError::NonFinite { .. })
    ));
    // More thrust than |n| <= 1000 rev/s can give.
    let t_max = m.thrust(0, 1000.0, 0.0);
    assert!(matches!(
        invert_thrust(&m, 0, 10.0 * t_max, 0.0, 0.0),
        Err(InversionError::NoBracket { .. })
    ));
}

/// A demand beyond T(±max_speed) by less than the tolerance is reached at the limit (the QP
/// asks for exactly the limit thrust, and two generated functions may round it an ulp apart);
/// beyond it by more, it is unreachable. At V_a = 0, T(n) is monotone in n on the reference
/// propeller's bollard curves, so its extremes over |n| ≤ 1000 rev/s are at ±1000.
#[test]
fn a_demand_within_the_tolerance_of_the_limit_thrust_is_reached_at_the_limit() {
    let m = ReferenceTestbed::paper();
    let max = verify::DEFAULT_MAX_SPEED;
    for (sign, n_lim) in [(1.0, max), (-1.0, -max)] {
        let t_lim = m.thrust(1, n_lim, 0.0);
        for warm in [0.0, 0.9 * n_lim, n_lim] {
            let t_d = t_lim + sign * 0.5 * THRUST_TOL;
            let got = invert_thrust(&m, 1, t_d, 0.0, warm)
                .unwrap_or_else(|e| panic!("limit {n_lim}, warm {warm}: {e}"));
            assert!(
                (m.thrust(1, got, 0.0) - t_d).abs() <= THRUST_TOL,
                "limit {n_lim}, warm {warm}: n {got}"
            );
            assert!(
                matches!(
                    invert_thrust(&m, 1, t_lim + sign * 4.0 * THRUST_TOL, 0.0, warm),
                    Err(InversionError::NoBracket { .. })
                ),
                "limit {n_lim}, warm {warm}: 4 tolerances beyond the limit thrust must be refused"
            );
        }
    }
}
