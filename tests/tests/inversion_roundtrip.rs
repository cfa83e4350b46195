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
