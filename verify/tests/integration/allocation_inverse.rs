//! The inverse allocator (paper Eq. 8 inverted) against the hand-derived closed form and the QP.
//!
//! Testbed vertical pair: rows heave Z, pitch M; thrusters vf, va at x = ±0.585 m pushing
//! along −z: Z = −T_vf − T_va, M = 0.585 T_vf − 0.585 T_va, so
//! T_vf = −Z/2 + M/1.17, T_va = −Z/2 − M/1.17.

// Index loops over several parallel per-DOF / per-thruster arrays read clearer than zips.
#![allow(clippy::needless_range_loop)]

use verify::allocation::{
    AllocError, Allocator, InverseAllocator, QpSettings, Saturation, ThrusterRole,
    DEFAULT_SLACK_WEIGHT_RATIO,
};

const B: [f64; 4] = [-1.0, -1.0, 0.585, -0.585];
const FREE: ThrusterRole = ThrusterRole::Free {
    weight: 1.0,
    bounded: true,
};

fn eq8_inverse(z: f64, m: f64) -> [f64; 2] {
    [-z / 2.0 + m / 1.17, -z / 2.0 - m / 1.17]
}

#[test]
fn inverse_matches_hand_derived_eq8() {
    let mut inv = InverseAllocator::new(&B, 2, &[FREE; 2]).unwrap();
    let limits = [(-100.0, 100.0); 2];
    for &(z, m) in &[(-10.0, 2.0), (35.0, -7.5), (0.0, 11.7), (-4.91, 0.0)] {
        let a = inv.solve(&[z, m], &limits, &[0.0; 2]).unwrap();
        let e = eq8_inverse(z, m);
        assert!((a.thrusts[0] - e[0]).abs() < 1e-12 && (a.thrusts[1] - e[1]).abs() < 1e-12);
        assert!(a.max_abs_slack() < 1e-12);
        assert_eq!(a.saturated, vec![Saturation::None; 2]);
    }
}

#[test]
fn inverse_and_qp_agree_where_no_bound_is_active() {
    let limits = [(-25.0, 32.0); 2];
    let mut inv = InverseAllocator::new(&B, 2, &[FREE; 2]).unwrap();
    // A large Q/W ratio: for this square, attainable problem clarabel handles it, and the
    // slack bias (τ_h/(1 + 2q), τ_p/(1 + 0.68445 q)) is below 1e-9 N.
    let mut qp_tight =
        Allocator::new(&B, 2, &[FREE; 2], &[1e10; 2], QpSettings::default()).unwrap();
    let q = DEFAULT_SLACK_WEIGHT_RATIO;
    let mut qp_default = Allocator::new(&B, 2, &[FREE; 2], &[q; 2], QpSettings::default()).unwrap();
    let mut n = 0;
    for i in 0..21 {
        for j in 0..21 {
            let z = -40.0 + 4.0 * i as f64;
            let m = -12.0 + 1.2 * j as f64;
            let e = eq8_inverse(z, m);
            if e.iter().any(|t| *t < -24.0 || *t > 31.0) {
                continue; // a bound would be active (or nearly)
            }
            n += 1;
            let a = inv.solve(&[z, m], &limits, &[0.0; 2]).unwrap();
            let b = qp_tight.solve(&[z, m], &limits, &[0.0; 2]).unwrap();
            for k in 0..2 {
                assert!(
                    (a.thrusts[k] - b.thrusts[k]).abs() < 1e-6,
                    "({z}, {m}) thruster {k}: {} vs {}",
                    a.thrusts[k],
                    b.thrusts[k]
                );
            }
            // With the default ratio the QP differs from the inverse by exactly the slack bias
            // B⁻¹ s with s = (τ_h/(1 + 2q), τ_p/(1 + 2·0.585² q)).
            let c = qp_default.solve(&[z, m], &limits, &[0.0; 2]).unwrap();
            let s = [z / (1.0 + 2.0 * q), m / (1.0 + 2.0 * 0.585 * 0.585 * q)];
            let bias = eq8_inverse(s[0], s[1]);
            for k in 0..2 {
                let d = a.thrusts[k] - c.thrusts[k];
                assert!(
                    (d - bias[k]).abs() < 1e-7,
                    "({z}, {m}): difference {d:e}, predicted {:e}",
                    bias[k]
                );
            }
        }
    }
    assert!(n > 200, "only {n} demands tested");
}

#[test]
fn inverse_clips_to_limits_and_reports_the_loss() {
    let mut inv = InverseAllocator::new(&B, 2, &[FREE; 2]).unwrap();
    let limits = [(-20.0, 30.0); 2];
    // Z = −80 N needs 40 N each: clipped to 30 N, heave −60 N, slack −20 N.
    let a = inv.solve(&[-80.0, 0.0], &limits, &[0.0; 2]).unwrap();
    assert_eq!(a.thrusts, vec![30.0, 30.0]);
    assert_eq!(a.saturated, vec![Saturation::Upper, Saturation::Upper]);
    assert!((a.tau_achieved[0] + 60.0).abs() < 1e-12 && (a.slack[0] + 20.0).abs() < 1e-12);
    // Pitch 30 N·m: T_vf = 25.64, T_va = −25.64 → va clipped at −20.
    let a = inv.solve(&[0.0, 30.0], &limits, &[0.0; 2]).unwrap();
    assert!((a.thrusts[0] - 30.0 / 1.17).abs() < 1e-12);
    assert_eq!(a.thrusts[1], -20.0);
    assert_eq!(a.saturated, vec![Saturation::None, Saturation::Lower]);
}

#[test]
fn three_dof_testbed_with_free_main_thruster() {
    // surge, heave, pitch × main, vf, va (Eq. 8 in full).
    let b = [1.0, 0.0, 0.0, 0.0, -1.0, -1.0, 0.0, 0.585, -0.585];
    let mut inv = InverseAllocator::new(&b, 3, &[FREE; 3]).unwrap();
    let a = inv
        .solve(&[12.0, -10.0, 2.0], &[(-50.0, 50.0); 3], &[0.0; 3])
        .unwrap();
    let e = eq8_inverse(-10.0, 2.0);
    assert!((a.thrusts[0] - 12.0).abs() < 1e-12);
    assert!((a.thrusts[1] - e[0]).abs() < 1e-12 && (a.thrusts[2] - e[1]).abs() < 1e-12);
    // With the main thruster fixed, B_free is 3×2: not square.
    let roles = [ThrusterRole::Fixed, FREE, FREE];
    assert!(matches!(
        InverseAllocator::new(&b, 3, &roles),
        Err(AllocError::InvalidInput(_))
    ));
}

#[test]
fn inverse_rejects_bad_configurations_and_inputs() {
    // Singular: both thrusters at the same place.
    let singular = [-1.0, -1.0, 0.585, 0.585];
    assert!(matches!(
        InverseAllocator::new(&singular, 2, &[FREE; 2]),
        Err(AllocError::InvalidInput(_))
    ));
    assert!(InverseAllocator::new(&[f64::NAN, -1.0, 0.585, -0.585], 2, &[FREE; 2]).is_err());
    let mut inv = InverseAllocator::new(&B, 2, &[FREE; 2]).unwrap();
    let ok = [(-20.0, 30.0); 2];
    assert!(inv.solve(&[f64::NAN, 0.0], &ok, &[0.0; 2]).is_err());
    assert!(inv
        .solve(&[0.0, f64::NEG_INFINITY], &ok, &[0.0; 2])
        .is_err());
    assert!(inv
        .solve(&[0.0, 0.0], &[(1.0, -1.0), (-1.0, 1.0)], &[0.0; 2])
        .is_err());
    assert!(inv
        .solve(&[0.0, 0.0], &[(f64::NAN, 1.0), (-1.0, 1.0)], &[0.0; 2])
        .is_err());
    assert!(inv.solve(&[0.0], &ok, &[0.0; 2]).is_err());
}
