//! The thrust models beyond the four-quadrant propeller (`quadratic`, `open_water`, `table`)
//! through the whole chain: spec → validated model → expression graph → interpreter (and the
//! compiled T200 model), against hand formulas written here from the spec format's
//! definitions; Jacobians against central differences; the thrust inversion round trip over
//! each model's whole range, reverse branch and V_a ≠ 0 included; malformed model tables as
//! located errors.

use crate::common::Rng;
use codegen::Interpreter;
use fathom_plant::Plant;
use model_spec::{parse_str, ErrorKind, Model};
use std::path::Path;
use verify::{invert_thrust, THRUST_TOL};

const RHO: f64 = 1025.0;

/// A 3-DOF vehicle (surge, heave, pitch) with thruster `a` along x at (−0.5, 0, 0.05) and `b`
/// along z at (0.3, 0, 0), whose thrust-model lines are `a` and `b`.
fn spec(a: &str, b: &str) -> String {
    format!(
        r#"name = "toy"
dofs = ["surge", "heave", "pitch"]
[rigid_body]
mass = 10.0
inertia = {{ I_yy = 2.0 }}
center_of_gravity = [0.0, 0.0, 0.02]
center_of_buoyancy = [0.0, 0.0, 0.0]
weight = 98.1
buoyancy = 98.1
[added_mass]
X_udot = -1.0
Z_wdot = -5.0
M_qdot = -0.5
[damping]
X_u = -2.0
Z_w = -4.0
M_q = -1.0
X_uu = -10.0
[[thruster]]
name = "a"
position = [-0.5, 0.0, 0.05]
direction = [1.0, 0.0, 0.0]
{a}
[[thruster]]
name = "b"
position = [0.3, 0.0, 0.0]
direction = [0.0, 0.0, 1.0]
{b}
"#
    )
}

const QUAD: &str = r#"model = { type = "quadratic", k_forward = 2.1e-3, k_reverse = 1.6e-3, kq_forward = 4.0e-5, kq_reverse = 3.5e-5, k_inflow = 1.0e-3, kq_inflow = 2.0e-5 }
max_speed = 80.0"#;
const OPEN: &str = r#"diameter = 0.2
model = { type = "open_water", kt = [0.4566, -0.4, -0.05], kq = [0.0700, -0.04], valid_j = [-0.3, 0.66] }
max_speed = 40.0"#;
const TABLE: &str = r#"model = { type = "table", speed = [-50.0, -20.0, -5.0, 0.0, 4.0, 25.0, 60.0], thrust = [-30.0, -8.0, -0.6, 0.0, 0.5, 12.0, 55.0], torque = [-0.9, -0.2, -0.02, 0.0, 0.01, 0.3, 1.5] }"#;
const TABLE_POWER: &str = r#"model = { type = "table", speed = [-50.0, 0.0, 60.0], thrust = [-30.0, 0.0, 55.0], power = [300.0, 0.5, 400.0] }"#;

fn model(a: &str, b: &str) -> Model {
    parse_str(&spec(a, b), Path::new("toy.toml")).unwrap_or_else(|e| panic!("{e}"))
}

/// Deterministic pseudo-random numbers in [lo, hi) (xorshift).
fn close(a: f64, b: f64, rel: f64, what: &str) {
    assert!(
        (a - b).abs() <= rel * (1.0 + a.abs().max(b.abs())),
        "{what}: {a} vs {b}"
    );
}

/// Hand formula of the quadratic model (spec format: T = k n|n| − k_inflow |n| V_a).
fn quad_hand(n: f64, va: f64) -> (f64, f64) {
    let (k, kq) = if n > 0.0 {
        (2.1e-3, 4.0e-5)
    } else {
        (1.6e-3, 3.5e-5)
    };
    (
        k * n * n.abs() - 1.0e-3 * n.abs() * va,
        kq * n * n.abs() - 2.0e-5 * n.abs() * va,
    )
}

/// Hand formula of the open-water model: J = V_a/(nD), K linear beyond valid_j, 0 at n = 0.
fn open_hand(n: f64, va: f64) -> (f64, f64) {
    let d = 0.2;
    if n == 0.0 {
        return (0.0, 0.0);
    }
    let j = va / (n * d);
    let k = |c: &[f64]| {
        let p = |x: f64| {
            c.iter()
                .enumerate()
                .map(|(i, ci)| ci * x.powi(i as i32))
                .sum::<f64>()
        };
        let dp = |x: f64| {
            c.iter()
                .enumerate()
                .skip(1)
                .map(|(i, ci)| i as f64 * ci * x.powi(i as i32 - 1))
                .sum::<f64>()
        };
        let (lo, hi) = (-0.3, 0.66);
        if j > hi {
            p(hi) + dp(hi) * (j - hi)
        } else if j < lo {
            p(lo) + dp(lo) * (j - lo)
        } else {
            p(j)
        }
    };
    (
        RHO * d.powi(4) * k(&[0.4566, -0.4, -0.05]) * n * n.abs(),
        RHO * d.powi(5) * k(&[0.0700, -0.04]) * n * n.abs(),
    )
}

#[test]
fn quadratic_and_open_water_match_hand_formulas_at_random_points() {
    let m = model(QUAD, OPEN);
    let p = Interpreter::new(&m).unwrap();
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    for _ in 0..2000 {
        let n = rng.uniform(-80.0, 80.0);
        let va = rng.uniform(-3.0, 3.0);
        let (t, q) = quad_hand(n, va);
        close(p.thrust(0, n, va), t, 1e-13, "quadratic T");
        close(p.torque(0, n, va), q, 1e-13, "quadratic Q");
        let n = rng.uniform(-40.0, 40.0);
        let (t, q) = open_hand(n, va);
        close(p.thrust(1, n, va), t, 1e-12, "open-water T");
        close(p.torque(1, n, va), q, 1e-12, "open-water Q");
    }
    // n = 0: J undefined, T = Q = 0 at any inflow, and finite derivatives.
    for va in [-2.0, 0.0, 1.5] {
        assert_eq!(p.thrust(1, 0.0, va), 0.0);
        assert_eq!(p.torque(1, 0.0, va), 0.0);
        let (dn, dva) = p.dthrust(1, 0.0, va);
        assert!(dn.is_finite() && dva.is_finite());
    }
    // Near n = 0 the extended form is continuous with T(0) = 0.
    assert!(p.thrust(1, 1e-9, 1.0).abs() < 1e-7);
}

/// PCHIP written again from the spec format's definition (Fritsch–Butland slopes), held.
fn pchip_hand(x: &[f64], y: &[f64], t: f64) -> f64 {
    let m = x.len();
    if t < x[0] {
        return y[0];
    }
    if t >= x[m - 1] {
        return y[m - 1];
    }
    let h: Vec<f64> = (0..m - 1).map(|i| x[i + 1] - x[i]).collect();
    let del: Vec<f64> = (0..m - 1).map(|i| (y[i + 1] - y[i]) / h[i]).collect();
    let mut d = vec![0.0; m];
    for i in 1..m - 1 {
        if del[i - 1] * del[i] > 0.0 {
            let (w1, w2) = (2.0 * h[i] + h[i - 1], h[i] + 2.0 * h[i - 1]);
            d[i] = (w1 + w2) / (w1 / del[i - 1] + w2 / del[i]);
        }
    }
    let edge = |h0: f64, h1: f64, m0: f64, m1: f64| {
        let e = ((2.0 * h0 + h1) * m0 - h0 * m1) / (h0 + h1);
        if e.signum() != m0.signum() {
            0.0
        } else if m0.signum() != m1.signum() && e.abs() > 3.0 * m0.abs() {
            3.0 * m0
        } else {
            e
        }
    };
    d[0] = edge(h[0], h[1], del[0], del[1]);
    d[m - 1] = edge(h[m - 2], h[m - 3], del[m - 2], del[m - 3]);
    let i = (0..m - 1).rev().find(|&i| x[i] <= t).unwrap();
    // Hermite basis on [x_i, x_{i+1}].
    let s = (t - x[i]) / h[i];
    let (h00, h10) = (
        2.0 * s.powi(3) - 3.0 * s * s + 1.0,
        s.powi(3) - 2.0 * s * s + s,
    );
    let (h01, h11) = (-2.0 * s.powi(3) + 3.0 * s * s, s.powi(3) - s * s);
    h00 * y[i] + h10 * h[i] * d[i] + h01 * y[i + 1] + h11 * h[i] * d[i + 1]
}

const TX: [f64; 7] = [-50.0, -20.0, -5.0, 0.0, 4.0, 25.0, 60.0];
const TY: [f64; 7] = [-30.0, -8.0, -0.6, 0.0, 0.5, 12.0, 55.0];
const QY: [f64; 7] = [-0.9, -0.2, -0.02, 0.0, 0.01, 0.3, 1.5];

#[test]
fn table_reproduces_its_points_is_monotone_and_matches_the_hermite_form() {
    let m = model(TABLE, TABLE_POWER);
    let p = Interpreter::new(&m).unwrap();
    for (i, (&x, &y)) in TX.iter().zip(&TY).enumerate() {
        assert_eq!(p.thrust(0, x, 0.7), y, "knot {i}");
        assert_eq!(p.torque(0, x, 0.0), QY[i], "torque knot {i}");
    }
    let mut prev = f64::NEG_INFINITY;
    for k in 0..=20_000 {
        let n = -70.0 + 140.0 * k as f64 / 20_000.0;
        let t = p.thrust(0, n, 0.0);
        assert!(t >= prev, "not monotone at n = {n}: {t} < {prev}");
        prev = t;
        close(t, pchip_hand(&TX, &TY, n), 1e-12, "table T");
        close(
            p.torque(0, n, -1.0),
            pchip_hand(&TX, &QY, n),
            1e-12,
            "table Q",
        );
        // Bollard data: no inflow dependence.
        assert_eq!(p.dthrust(0, n, 2.0).1, 0.0);
    }
    // Held beyond the table; the default speed limit is the larger end.
    assert_eq!(p.thrust(0, -80.0, 0.0), -30.0);
    assert_eq!(p.thrust(0, 90.0, 0.0), 55.0);
    assert_eq!(m.thrusters[0].max_speed, Some(60.0));
    // A power table: torque 0, power from the table.
    assert_eq!(p.torque(1, 30.0, 0.0), 0.0);
    let e = verify::metrics::EnergySource::of(&m);
    assert_eq!(e.power(1, 60.0, 123.0), 400.0);
    assert_eq!(e.power(1, 0.0, 123.0), 0.5);
    // Thruster 0 has a torque row: shaft power 2π n Q.
    assert_eq!(e.power(0, 2.0, 3.0), 2.0 * std::f64::consts::PI * 6.0);
    assert_eq!(e.basis(2), "shaft power 2πnQ + electrical power P(n)");
}

/// ∂T/∂n, ∂T/∂V_a, ∂ẋ/∂x and ∂ẋ/∂n against central differences.
#[test]
fn jacobians_match_central_differences_for_every_model() {
    for (a, b) in [(QUAD, OPEN), (TABLE, QUAD), (OPEN, TABLE_POWER)] {
        let m = model(a, b);
        let p = Interpreter::new(&m).unwrap();
        let mut rng = Rng(12345);
        for _ in 0..200 {
            for k in 0..2 {
                let n = rng.uniform(-35.0, 35.0);
                let va = rng.uniform(-2.0, 2.0);
                if n.abs() < 0.5 {
                    continue; // |n| kink of the inflow term at 0
                }
                let h = 1e-6 * (1.0 + n.abs());
                let (dn, dva) = p.dthrust(k, n, va);
                let fd_n = (p.thrust(k, n + h, va) - p.thrust(k, n - h, va)) / (2.0 * h);
                let fd_va = (p.thrust(k, n, va + 1e-6) - p.thrust(k, n, va - 1e-6)) / 2e-6;
                close(dn, fd_n, 1e-5, "dT/dn");
                close(dva, fd_va, 1e-5, "dT/dva");
            }
            let x: Vec<f64> = (0..6).map(|_| rng.uniform(-0.5, 0.5)).collect();
            let n = [rng.uniform(5.0, 30.0), rng.uniform(-30.0, -5.0)];
            let (ns, nt) = (6, 2);
            let mut dfdx = vec![0.0; ns * ns];
            let mut dfdn = vec![0.0; ns * nt];
            p.dfdx(&x, &n, &mut dfdx);
            p.dfdn(&x, &n, &mut dfdn);
            let f = |x: &[f64], n: &[f64]| {
                let mut o = vec![0.0; ns];
                p.xdot(x, n, &mut o);
                o
            };
            for j in 0..ns {
                let h = 1e-6;
                let (mut xp, mut xm) = (x.clone(), x.clone());
                xp[j] += h;
                xm[j] -= h;
                let (fp, fm) = (f(&xp, &n), f(&xm, &n));
                for i in 0..ns {
                    close(dfdx[i * ns + j], (fp[i] - fm[i]) / (2.0 * h), 1e-5, "dfdx");
                }
            }
            for j in 0..nt {
                let h = 1e-5;
                let (mut np, mut nm) = (n, n);
                np[j] += h;
                nm[j] -= h;
                let (fp, fm) = (f(&x, &np), f(&x, &nm));
                for i in 0..ns {
                    close(dfdn[i * nt + j], (fp[i] - fm[i]) / (2.0 * h), 1e-5, "dfdn");
                }
            }
        }
    }
}

/// T(n, V_a) → invert → T over each model's whole speed range (reverse included), at
/// V_a ≠ 0, from several warm starts.
#[test]
fn inversion_round_trips_for_every_model() {
    for (a, b) in [(QUAD, OPEN), (TABLE, TABLE_POWER)] {
        let m = model(a, b);
        let p = Interpreter::new(&m).unwrap();
        for k in 0..2 {
            let n_max = m.thrusters[k].max_speed.unwrap();
            for i in 0..=40 {
                let n = -n_max + 2.0 * n_max * i as f64 / 40.0;
                for va in [-1.5, 0.0, 0.8] {
                    let t = p.thrust(k, n, va);
                    for warm in [0.0, n, -n, 0.5 * n_max] {
                        let got = invert_thrust(&p, k, t, va, warm).unwrap_or_else(|e| {
                            panic!("{} n {n} va {va} warm {warm}: {e}", m.thrusters[k].name)
                        });
                        let back = p.thrust(k, got, va);
                        assert!(
                            (back - t).abs() <= THRUST_TOL,
                            "n {n} va {va}: {t} -> {got} -> {back}"
                        );
                        // Strictly monotone in n, with slope > 0 everywhere (tables) or away
                        // from the flat n|n| at 0 (quadratic at V_a = 0, where |T| ≤ 1e-9 N
                        // leaves |n| ≤ 7e-4): the speed itself comes back.
                        let tol = if a == TABLE {
                            1e-6 * (1.0 + n.abs())
                        } else {
                            1e-3
                        };
                        // (A table is held, so not invertible, beyond its speeds.)
                        let inside = m.thrusters[k]
                            .model
                            .table_range()
                            .is_none_or(|(lo, hi)| n >= lo && n <= hi);
                        let monotone = inside && (a == TABLE || (va == 0.0 && k == 0));
                        if monotone && n.abs() < n_max {
                            assert!((got - n).abs() < tol, "n {n}: got {got}");
                        }
                    }
                }
            }
        }
    }
}

/// Malformed model tables are errors at the line of the offending key.
#[test]
fn malformed_models_are_located_errors() {
    let line_of =
        |text: &str, needle: &str| text.lines().position(|l| l.contains(needle)).unwrap() + 1;
    let cases: [(&str, ErrorKind, &str, &str); 10] = [
        (
            r#"model = { type = "quadratic", k_forward = -2.1e-3, k_reverse = 1.6e-3, kq_forward = 4.0e-5, kq_reverse = 3.5e-5 }"#,
            ErrorKind::NonPositive,
            "thruster[0].model.k_forward",
            "k_forward",
        ),
        (
            r#"model = { type = "quadratic", k_forward = 2.1e-3, k_reverse = 1.6e-3, kq_forward = -4.0e-5, kq_reverse = 3.5e-5 }"#,
            ErrorKind::Negative,
            "thruster[0].model.kq_forward",
            "kq_forward",
        ),
        (
            r#"model = { type = "quadratic", k_forward = 2.1e-3, kq_forward = 4.0e-5, kq_reverse = 3.5e-5 }"#,
            ErrorKind::MissingField,
            "thruster[0].model.k_reverse",
            "quadratic",
        ),
        (
            r#"model = { type = "quadratic", k_forward = 2.1e-3, k_reverse = 1.6e-3, kq_forward = 4.0e-5, kq_reverse = 3.5e-5, kt = [0.4] }"#,
            ErrorKind::UnknownKey,
            "thruster[0].model.kt",
            "quadratic",
        ),
        (
            "diameter = 0.2\nmodel = { type = \"open_water\", kt = [0.4566, -0.4], kq = [0.07, -0.04], valid_j = [0.1, 0.66] }",
            ErrorKind::InvalidValue,
            "thruster[0].model.valid_j",
            "open_water",
        ),
        (
            r#"model = { type = "open_water", kt = [0.4566, -0.4], kq = [0.07, -0.04], valid_j = [0.0, 0.66] }"#,
            ErrorKind::MissingField,
            "thruster[0].diameter",
            "[[thruster]]",
        ),
        (
            r#"model = { type = "table", speed = [-50.0, 0.0, 60.0], thrust = [-30.0, 0.0, -1.0], torque = [0.0, 0.0, 0.0] }"#,
            ErrorKind::NotMonotone,
            "thruster[0].model.thrust[2]",
            "table",
        ),
        (
            r#"model = { type = "table", speed = [-50.0, 0.0, 60.0], thrust = [-30.0, 0.0], torque = [0.0, 0.0, 0.0] }"#,
            ErrorKind::UnequalLengths,
            "thruster[0].model.thrust",
            "table",
        ),
        (
            r#"model = { type = "table", speed = [-50.0, 0.0, 60.0], thrust = [-30.0, 0.0, 1.0], power = [1.0, -1.0, 2.0] }"#,
            ErrorKind::Negative,
            "thruster[0].model.power[1]",
            "table",
        ),
        (
            r#"model = { type = "jet", k = 1.0 }"#,
            ErrorKind::UnknownKey,
            "thruster[0].model.k",
            "jet",
        ),
    ];
    for (bad, kind, field, needle) in cases {
        let text = spec(bad, QUAD);
        let e = parse_str(&text, Path::new("bad.toml")).unwrap_err();
        assert_eq!((e.kind, e.field.as_str()), (kind, field), "{e}");
        let want = line_of(&text, needle.split('.').next().unwrap());
        assert!(
            e.line == want || e.line == line_of(&text, "model = "),
            "{e}: line {} (expected {want})",
            e.line
        );
        assert!(e.line > 0);
    }
    // Both `model` and the four-quadrant keys: a conflict.
    let text = spec(
        "diameter = 0.07\npropeller_file = \"x.toml\"\nmodel = { type = \"quadratic\", k_forward = 1.0, k_reverse = 1.0, kq_forward = 0.0, kq_reverse = 0.0 }",
        QUAD,
    );
    let e = parse_str(&text, Path::new("bad.toml")).unwrap_err();
    assert_eq!(e.kind, ErrorKind::Conflict, "{e}");
}

/// The shipped T200 spec against Blue Robotics' 16 V sheet: peak forward 5.245035 kgf at
/// 1900 µs and reverse −4.069476 kgf at 1100 µs (× 9.80665 N/kgf), and the compiled model
/// equal to the interpreter.
#[test]
fn t200_spec_peaks_are_the_datasheet_values() {
    let specs = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs");
    let m = model_spec::load(&specs.join("bluerov2_heavy_t200.toml")).unwrap();
    let p = Interpreter::new(&m).unwrap();
    let n_max = m.thrusters[0].max_speed.unwrap();
    assert!((n_max - 3533.0 / 60.0).abs() < 1e-3);
    for k in 0..8 {
        close(
            p.thrust(k, n_max, 0.0),
            5.245035 * 9.80665,
            1e-5,
            "peak forward",
        );
        close(
            p.thrust(k, -n_max, 0.0),
            -4.069476 * 9.80665,
            1e-5,
            "peak reverse",
        );
        let (lo, hi) = verify::allocation::limits_for_model(&p, k, 0.0).unwrap();
        close(hi, 51.4362, 1e-5, "T_max");
        close(lo, -39.9079, 1e-5, "T_min");
    }
    // The quadratic fit: within 1 % / 2.5 % of the table's peaks.
    let q = model_spec::load(&specs.join("bluerov2_heavy_t200_quadratic.toml")).unwrap();
    let pq = Interpreter::new(&q).unwrap();
    let n = q.thrusters[0].max_speed.unwrap();
    assert!((pq.thrust(0, n, 0.0) / 51.4362 - 1.0).abs() < 0.01);
    assert!((pq.thrust(0, -n, 0.0) / -39.9079 - 1.0).abs() < 0.025);
}

/// The table model's emitted code: the compiled T200 spec (in `generated`, found by
/// fingerprint) against the interpreter of the same spec, to the bit, for T, Q, ∂T/∂n,
/// ∂T/∂V_a (the fused `thrust_and_dthrust` too) across and beyond the table's speeds (where it
/// holds its end values), and for ẋ and ∂f/∂n at random states and speeds.
#[test]
fn t200_compiled_table_model_equals_the_interpreter() {
    let specs = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs");
    let m = model_spec::load(&specs.join("bluerov2_heavy_t200.toml")).unwrap();
    let c = verify::compiled_for(&m).expect("bluerov2_heavy_t200 is compiled in");
    let p = Interpreter::new(&m).unwrap();
    let eq = |a: f64, b: f64, what: &str| {
        assert!(
            a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
            "{what}: compiled {a:e} vs interpreter {b:e}"
        );
    };
    for k in 0..8 {
        for i in 0..=400 {
            let n = -65.0 + 130.0 * i as f64 / 400.0 + 0.013;
            for va in [-0.7, 0.0, 0.4] {
                eq(c.thrust(k, n, va), p.thrust(k, n, va), "T");
                eq(c.torque(k, n, va), p.torque(k, n, va), "Q");
                let (a, b) = (c.dthrust(k, n, va), p.dthrust(k, n, va));
                eq(a.0, b.0, "dT/dn");
                eq(a.1, b.1, "dT/dVa");
                let (a, b) = (
                    c.thrust_and_dthrust(k, n, va),
                    p.thrust_and_dthrust(k, n, va),
                );
                eq(a.0, b.0, "fused T");
                eq(a.1, b.1, "fused dT/dn");
                eq(a.2, b.2, "fused dT/dVa");
            }
        }
    }
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let (ns, nt) = (p.n_states(), p.n_thrusters());
    for _ in 0..50 {
        let x: Vec<f64> = (0..ns).map(|_| rng.uniform(-0.8, 0.8)).collect();
        let n: Vec<f64> = (0..nt).map(|_| rng.uniform(-60.0, 60.0)).collect();
        let (mut a, mut b) = (vec![0.0; ns], vec![0.0; ns]);
        c.xdot(&x, &n, &mut a);
        p.xdot(&x, &n, &mut b);
        a.iter().zip(&b).for_each(|(a, b)| eq(*a, *b, "xdot"));
        let (mut a, mut b) = (vec![0.0; ns * nt], vec![0.0; ns * nt]);
        c.dfdn(&x, &n, &mut a);
        p.dfdn(&x, &n, &mut b);
        a.iter().zip(&b).for_each(|(a, b)| eq(*a, *b, "dfdn"));
    }
}
