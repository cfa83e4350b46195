//! FL on the reference testbed: analytic error integrals and steady offsets.

use fathom_tests::reference::ReferenceTestbed;
use std::path::Path;
use verify::metrics;
use verify::scenario::parse_str;

const GAINS: &str = r#"
[thrusters]
fixed_speed = { p = 12.5 }
allocation = "inverse"
"#;

fn scenario(body: &str, controller: &str) -> verify::scenario::Scenario {
    let text = format!("{body}\n{GAINS}\n{controller}");
    parse_str(&text, Path::new("test.toml")).unwrap_or_else(|e| panic!("{e}"))
}

const FL: &str = r#"
[[controller]]
type = "fl"
gains.heave = { k_p = 1.0, k_d = 2.5 }
gains.pitch = { k_p = 1.0, k_d = 2.0 }
"#;

/// ∫₀ᵀ |e| dt for e = c1 e^{r1 t} + c2 e^{r2 t} (real distinct roots), splitting at the sign
/// change if there is one in (0, T).
fn abs_integral_two_exp(c1: f64, r1: f64, c2: f64, r2: f64, t_end: f64) -> f64 {
    let prim = |t: f64| c1 * ((r1 * t).exp() - 1.0) / r1 + c2 * ((r2 * t).exp() - 1.0) / r2;
    let mut cuts = vec![0.0];
    let ratio = -c2 / c1;
    if ratio > 0.0 {
        let ts = ratio.ln() / (r1 - r2);
        if ts > 0.0 && ts < t_end {
            cuts.push(ts);
        }
    }
    cuts.push(t_end);
    cuts.windows(2)
        .map(|w| (prim(w[1]) - prim(w[0])).abs())
        .sum()
}

#[test]
fn fl_depth_step_matches_second_order_error_integral() {
    // No disturbance, depth step of 2 m at t = 0, pitch held at 0.
    let t_end = 30.0;
    let body = format!(
        "duration = {t_end}\nstep = 0.01\ncontrolled = [\"heave\", \"pitch\"]\n\
         [[reference.z]]\nfrom = 0.0\nvalue = 2.0\n"
    );
    let sc = scenario(&body, FL);
    let log = verify::sim::simulate(&ReferenceTestbed::paper(), &sc, &sc.controllers[0]).unwrap();
    let m = metrics::compute(&log);
    // s² + k_d s + k_p with k_p = 1, k_d = 2.5: r = −0.5, −2. e(0) = 1, ė(0) = 0 per metre:
    // c1 + c2 = 1, c1 r1 + c2 r2 = 0.
    let (kp, kd) = (1.0_f64, 2.5_f64);
    let disc = (kd * kd - 4.0 * kp).sqrt();
    let (r1, r2) = ((-kd + disc) / 2.0, (-kd - disc) / 2.0);
    let c1 = r2 / (r2 - r1);
    let c2 = -r1 / (r2 - r1);
    let expected_per_m = abs_integral_two_exp(c1, r1, c2, r2, t_end);
    assert!(
        (expected_per_m - 2.5).abs() < 1e-6,
        "closed form ∫ = k_d/k_p = 2.5, got {expected_per_m}"
    );
    let got = m.tracking_of("heave").unwrap();
    let rel = (got / 2.0 - expected_per_m).abs() / expected_per_m;
    assert!(
        rel < 0.01,
        "J_z per metre {} vs analytic {expected_per_m} (rel {rel})",
        got / 2.0
    );
    // Pitch is decoupled by the exact linearization in continuous time; under zero-order
    // hold the held propeller speeds leave an O(dt) coupling (the inflow of the vertical
    // thrusters changes within a step), small against the depth error.
    assert!(m.tracking_of("pitch").unwrap() < 0.2, "{:?}", m);
    // Evaluated at every RK4 stage (continuous-time controller) the decoupling is exact up to
    // the integration error.
    let body_ps = format!("controller_evaluation = \"per_stage\"\n{body}");
    let sc = scenario(&body_ps, FL);
    let log = verify::sim::simulate(&ReferenceTestbed::paper(), &sc, &sc.controllers[0]).unwrap();
    let m = metrics::compute(&log);
    let rel = (m.tracking_of("heave").unwrap() / 2.0 - expected_per_m).abs() / expected_per_m;
    assert!(rel < 0.01, "per-stage J_z rel error {rel}");
    assert!(m.tracking_of("pitch").unwrap() < 1e-3, "per-stage {:?}", m);
    // And the surge thruster keeps pushing the vehicle forward.
    assert!(log.x.last().unwrap()[3] > 0.1);
}

#[test]
fn fl_steady_pitch_offset_under_constant_moment() {
    // d_θ = 2 N·m. Error dynamics η̃̈ + k_d η̃̇ + k_p η̃ = −d_acc with d_acc = (J M⁻¹ d)_θ =
    // (M⁻¹)_θθ · 2 (the θ row of J is [0, 0, 1]), so θ_ss = d_acc / k_p.
    let body = "duration = 60.0\nstep = 0.01\ncontrolled = [\"heave\", \"pitch\"]\n\
                [disturbance.pitch]\nconstant = 2.0\n";
    let sc = scenario(body, FL);
    let model = ReferenceTestbed::paper();
    let log = verify::sim::simulate(&model, &sc, &sc.controllers[0]).unwrap();
    let m_inv = model.m_inv();
    let expected = m_inv[2][2] * 2.0 / 1.0;
    let theta = log.x.last().unwrap()[2];
    assert!(
        (theta - expected).abs() < 0.01 * expected.abs(),
        "θ_ss {theta} vs {expected}"
    );
    // FL has no estimate.
    assert!(log.d_hat.iter().all(|r| r.iter().all(|v| *v == 0.0)));
}
