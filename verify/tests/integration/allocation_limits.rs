//! Thrust limits T_min(V_a), T_max(V_a) over |n| ≤ n_max.

use std::f64::consts::PI;
use verify::allocation::thrust_limits;

#[test]
fn interior_extreme_is_found_between_samples() {
    // Concave parabola peaking at n = 13.37 (between the 0.25 rev/s samples), 5 N.
    let f = |n: f64, _va: f64| 5.0 - (n - 13.37) * (n - 13.37);
    let (lo, hi) = thrust_limits(&f, 50.0, 0.0);
    assert!((hi - 5.0).abs() < 1e-12, "max {hi}");
    assert_eq!(lo, f(-50.0, 0.0));
    // A sharp bump: sampling alone would miss its top by ~1 %.
    let g = |n: f64, _va: f64| 1.0 / (1.0 + 100.0 * (n - 0.1234) * (n - 0.1234));
    let (_, hi) = thrust_limits(&g, 50.0, 0.0);
    assert!((hi - 1.0).abs() < 1e-12, "max {hi}");
}

#[test]
fn degenerate_and_bad_inputs() {
    let f = |n: f64, va: f64| n + va;
    assert_eq!(thrust_limits(&f, 0.0, 2.0), (2.0, 2.0));
    assert_eq!(thrust_limits(&f, -3.0, 0.0), (-3.0, 3.0)); // |n_max| is used
    assert!(thrust_limits(&f, f64::NAN, 0.0).0.is_nan());
    assert!(thrust_limits(&f, 10.0, f64::INFINITY).1.is_nan());
    let bad = |_n: f64, _va: f64| f64::NAN;
    assert!(thrust_limits(&bad, 10.0, 0.0).0.is_nan());
}

/// The stand-in propeller (Wageningen B4-70, specs/propellers), D = 0.073 m, ρ = 1025 kg/m³, as
/// Eq. 9–12 directly: T = C_T*(β) π/8 ρ (V_a² + (0.7πnD)²) D², β = atan2(V_a, 0.7πnD).
fn standin() -> impl Fn(f64, f64) -> f64 {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../specs/propellers/wageningen-b4-70-pd1.0.toml"
    );
    let text = std::fs::read_to_string(path).unwrap();
    let v: toml::Table = toml::from_str(&text).unwrap();
    let arr = |k: &str| -> Vec<f64> {
        v[k].as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_float().unwrap())
            .collect()
    };
    let (at, bt) = (arr("AT"), arr("BT"));
    let (d, rho) = (0.073, 1025.0);
    move |n: f64, va: f64| {
        let vr = 0.7 * PI * n * d;
        let beta = va.atan2(vr);
        let ct: f64 = (0..at.len())
            .map(|k| at[k] * (k as f64 * beta).cos() + bt[k] * (k as f64 * beta).sin())
            .sum();
        ct * PI / 8.0 * rho * (va * va + vr * vr) * d * d
    }
}

#[test]
fn standin_propeller_at_zero_inflow_is_bollard_pull() {
    let t = standin();
    let (lo, hi) = thrust_limits(&t, 50.0, 0.0);
    // V_a = 0: β = 0 ahead, π astern, T ∝ n² on each side, so the extremes are at ±n_max:
    // T_max = K_T0 ρ n² D⁴ with K_T0 = C_T*(0)·0.49π³/8 = 0.445 (the data file's check).
    let kt0 = 0.445;
    let t_max = kt0 * 1025.0 * 2500.0 * 0.073f64.powi(4);
    assert!(
        (hi - t_max).abs() < 1e-3 * t_max,
        "T_max {hi} vs bollard pull {t_max}"
    );
    assert_eq!(hi, t(50.0, 0.0));
    assert_eq!(lo, t(-50.0, 0.0));
    assert!(lo < 0.0 && lo > -hi);
}

#[test]
fn standin_propeller_monotonicity_and_extremes() {
    let t = standin();
    let n_max = 50.0;
    for &va in &[-3.0, -1.5, -0.5, 0.0, 0.5, 1.5, 3.0, 6.0] {
        // Brute force on 100 001 speeds.
        let m = 100_000;
        let samples: Vec<f64> = (0..=m)
            .map(|i| t(-n_max + 2.0 * n_max * i as f64 / m as f64, va))
            .collect();
        let b_lo = samples.iter().cloned().fold(f64::INFINITY, f64::min);
        let b_hi = samples.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let monotone = samples.windows(2).all(|w| w[1] >= w[0]);
        let (lo, hi) = thrust_limits(&t, n_max, va);
        // Never worse than the brute force (and every value returned is attained by some n).
        assert!(
            lo <= b_lo + 1e-12 && hi >= b_hi - 1e-12,
            "va {va}: ({lo}, {hi}) vs brute ({b_lo}, {b_hi})"
        );
        assert!(
            (lo - b_lo).abs() < 1e-6 * b_hi.abs().max(1.0)
                && (hi - b_hi).abs() < 1e-6 * b_hi.abs().max(1.0)
        );
        let at_ends = lo == t(-n_max, va) && hi == t(n_max, va);
        eprintln!(
            "V_a = {va:5.1} m/s: T ∈ [{lo:9.4}, {hi:9.4}] N, monotone in n: {monotone}, extremes at ±n_max: {at_ends}"
        );
        if monotone {
            assert!(at_ends);
        }
        // Stand-in data fact (printed above): T is monotone in n only at V_a = 0; at 3 m/s
        // an extreme lies strictly inside (−n_max, n_max), so sampling + refinement matters.
        if va == 0.0 {
            assert!(monotone);
        }
        if va == 3.0 {
            assert!(!at_ends);
        }
    }
}
