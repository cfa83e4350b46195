//! α-UDE on the reference testbed: rejection of a constant moment, convergence of the
//! estimate, and the designed error dynamics (Eq. 25–26).

use fathom_tests::reference::ReferenceTestbed;
use std::path::Path;
use verify::scenario::parse_str;

fn run(accel: &str, disturbance: &str, duration: f64) -> verify::sim::SimLog {
    let text = format!(
        "duration = {duration}\nstep = 0.01\ncontrolled = [\"heave\", \"pitch\"]\n{disturbance}\n\
         [thrusters]\nfixed_speed = {{ p = 12.5 }}\n\
         [[controller]]\ntype = \"alpha_ude\"\n{accel}\n\
         gains.heave = {{ k_p = 1.0, k_d = 2.5 }}\ngains.pitch = {{ k_p = 1.0, k_d = 2.0 }}\n\
         filter.heave = {{ tau_d = 2.5, alpha = 0.9 }}\nfilter.pitch = {{ tau_d = 2.5, alpha = 0.85 }}\n"
    );
    let sc = parse_str(&text, Path::new("t.toml")).unwrap_or_else(|e| panic!("{e}"));
    verify::sim::simulate(&ReferenceTestbed::paper(), &sc, &sc.controllers[0])
        .unwrap_or_else(|e| panic!("{e}"))
}

const MOMENT: &str = "[disturbance.pitch]\nconstant = 2.0\n";

#[test]
fn alpha_ude_rejects_constant_pitch_moment_and_estimates_it() {
    let log = run("acceleration = \"exact\"", MOMENT, 60.0);
    let last = log.x.last().unwrap();
    assert!(last[2].abs() < 1e-3, "θ = {}", last[2]);
    assert!(last[1].abs() < 1e-3, "z = {}", last[1]);
    let pitch = log.dof_index("pitch").unwrap();
    let heave = log.dof_index("heave").unwrap();
    let d_hat = log.d_hat.last().unwrap();
    // The force-level estimate converges to the applied body-frame moment (and 0 in heave).
    assert!((d_hat[pitch] - 2.0).abs() < 1e-4, "d̂_θ = {}", d_hat[pitch]);
    assert!(d_hat[heave].abs() < 1e-4, "d̂_z = {}", d_hat[heave]);
    // Acceleration level: d_acc = (J M⁻¹ d)_θ = (M⁻¹)_θθ · 2.
    let m_inv = ReferenceTestbed::paper().m_inv();
    let d_acc = log.d_hat_acc.last().unwrap()[pitch];
    assert!((d_acc - 2.0 * m_inv[2][2]).abs() < 1e-6, "{d_acc}");
}

#[test]
fn other_acceleration_realisations_also_reject_the_moment() {
    for accel in [
        "acceleration = \"previous_step\"",
        "acceleration = \"filtered\"\ntau_f = 0.05",
    ] {
        let log = run(accel, MOMENT, 60.0);
        let last = log.x.last().unwrap();
        assert!(last[2].abs() < 1e-3, "{accel}: θ = {}", last[2]);
    }
}

#[test]
fn exact_alpha_ude_error_obeys_eq_25_26() {
    // Constant d from t = 0 on the pitch axis, vehicle at rest, reference 0. Per Eq. 25–26 in
    // our convention: ë + k_d ė + k_p e = −d̃, d̃̇ = −d̃/τ_d (ḋ = 0), d̃(0) = d − d̂(0) = α d
    // (the filter's instantaneous gain is 1 − α). Integrate this linear system independently
    // (RK4, fine step) and compare θ = −e.
    let (kp, kd, tau, alpha) = (1.0, 2.0, 2.5, 0.85);
    let d = 2.0 * ReferenceTestbed::paper().m_inv()[2][2];
    let log = run("acceleration = \"exact\"", MOMENT, 10.0);
    let f = |s: [f64; 3]| [s[1], -kd * s[1] - kp * s[0] - s[2], -s[2] / tau];
    let mut s = [0.0, 0.0, alpha * d];
    let h = 0.001;
    let mut max_err: f64 = 0.0;
    for k in 0..=10_000 {
        let t = k as f64 * h;
        if k % 10 == 0 {
            let i = (t / 0.01).round() as usize;
            max_err = max_err.max((log.x[i][2] + s[0]).abs());
        }
        let k1 = f(s);
        let k2 = f([0, 1, 2].map(|j| s[j] + 0.5 * h * k1[j]));
        let k3 = f([0, 1, 2].map(|j| s[j] + 0.5 * h * k2[j]));
        let k4 = f([0, 1, 2].map(|j| s[j] + h * k3[j]));
        s = [0, 1, 2].map(|j| s[j] + h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]));
    }
    let peak = log.x.iter().map(|r| r[2].abs()).fold(0.0, f64::max);
    assert!(
        max_err < 0.01 * peak,
        "max |θ − θ_design| = {max_err}, peak {peak}"
    );
}
