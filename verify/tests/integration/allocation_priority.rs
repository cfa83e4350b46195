//! Per-DOF priorities of the QP (the scenario's `thrusters.priority`): on an unattainable
//! demand the lower-priority DOF gives way, by the amount the weighted least-squares optimum
//! derived by hand predicts.

use std::path::PathBuf;
use verify::allocation::{limits_for_model, Allocator, QpSettings, DEFAULT_SLACK_WEIGHT_RATIO};
use verify::load_model;

fn spec(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../specs")
        .join(name)
}

#[test]
fn pitch_priority_holds_pitch_when_thrust_runs_out() {
    let model = load_model(&spec("testbed_auv_limited.toml"), None).expect("spec loads");
    let (t_min, t_max) = limits_for_model(model.as_ref(), 1, 0.0).expect("vf is limited");
    let fixed = [true, false, false];
    let limits = [
        (f64::NEG_INFINITY, f64::INFINITY),
        (t_min, t_max),
        (t_min, t_max),
    ];
    let t_p = model.thrust(0, 12.5, 0.0);
    let fixed_thrust = [t_p, 0.0, 0.0];
    // Demand 200 N up (heave −200) and 10 N·m nose up: far beyond two thrusters of ≈ 32 N.
    let tau = [t_p, -200.0, 10.0];

    let mut equal = Allocator::for_model_with_priority(
        model.as_ref(),
        &fixed,
        &[1.0, 1.0, 1.0],
        QpSettings::default(),
    )
    .unwrap();
    let mut pitch_first = Allocator::for_model_with_priority(
        model.as_ref(),
        &fixed,
        &[1.0, 1.0, 100.0],
        QpSettings::default(),
    )
    .unwrap();
    let a = equal.solve(&tau, &limits, &fixed_thrust).unwrap();
    let b = pitch_first.solve(&tau, &limits, &fixed_thrust).unwrap();

    // Hand derivation: T_vf sits at T_max; heave = −T_max − T_va, pitch = 0.585 (T_max − T_va);
    // minimizing q_h (heave + 200)² + q_θ (pitch − 10)² over T_va gives
    // T_va = (q_h (200 − T_max) + 0.585 q_θ (0.585 T_max − 10)) / (q_h + 0.585² q_θ), clipped.
    let l = 0.585;
    let t_va = |qh: f64, qt: f64| {
        ((qh * (200.0 - t_max) + l * qt * (l * t_max - 10.0)) / (qh + l * l * qt))
            .clamp(t_min, t_max)
    };
    let q = DEFAULT_SLACK_WEIGHT_RATIO;
    for (alloc, (qh, qt)) in [(&a, (q, q)), (&b, (q / 100.0, q))] {
        let tva = t_va(qh, qt);
        let want_pitch = l * (t_max - tva);
        assert!(
            (alloc.thrusts[1] - t_max).abs() < 1e-3,
            "T_vf {} vs T_max {t_max}",
            alloc.thrusts[1]
        );
        assert!(
            (alloc.thrusts[2] - tva).abs() < 1e-3,
            "T_va {} vs {tva}",
            alloc.thrusts[2]
        );
        assert!((alloc.tau_achieved[2] - want_pitch).abs() < 1e-3);
    }
    // With equal priorities pitch gives way completely (T_va saturates too); with priority it
    // keeps most of its demand.
    assert!(a.tau_achieved[2].abs() < 1e-3, "{:?}", a.tau_achieved);
    assert!(b.tau_achieved[2] > 7.0, "{:?}", b.tau_achieved);
    assert!(b.slack[2].abs() < a.slack[2].abs() / 3.0);
}

#[test]
fn bad_priorities_are_refused() {
    let model = load_model(&spec("testbed_auv_limited.toml"), None).unwrap();
    let fixed = [true, false, false];
    for p in [
        vec![1.0, 1.0],
        vec![1.0, 0.0, 1.0],
        vec![1.0, f64::NAN, 1.0],
        vec![-1.0, 1.0, 1.0],
    ] {
        assert!(
            Allocator::for_model_with_priority(model.as_ref(), &fixed, &p, QpSettings::default())
                .is_err(),
            "{p:?}"
        );
    }
}

#[test]
fn priority_needs_qp_allocation() {
    let text = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper.toml"),
    )
    .unwrap();
    let bad = text.replace(
        "allocation = \"inverse\"",
        "allocation = \"inverse\"\npriority = { pitch = 10.0 }",
    );
    let line = bad.lines().position(|l| l.starts_with("priority")).unwrap() + 1;
    let err = verify::scenario::parse_str(&bad, std::path::Path::new("bad.toml")).unwrap_err();
    assert_eq!(err.line, line);
    assert!(err.to_string().contains("qp"), "{err}");
    let unknown = text.replace(
        "allocation = \"inverse\"",
        "allocation = \"qp\"\npriority = { depth = 10.0 }",
    );
    let err = verify::scenario::parse_str(&unknown, std::path::Path::new("bad.toml")).unwrap_err();
    assert!(err.to_string().contains("not a DOF"), "{err}");
    let ok = text.replace(
        "allocation = \"inverse\"",
        "allocation = \"qp\"\npriority = { pitch = 10.0 }",
    );
    let sc = verify::scenario::parse_str(&ok, std::path::Path::new("ok.toml")).unwrap();
    assert_eq!(sc.priority.len(), 1);
}
