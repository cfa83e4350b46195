//! The indices integrated in the step loop without a log (`sim::run_indices`, what a Monte
//! Carlo sample runs) equal, bit for bit, the indices `metrics::compute_with` forms from the
//! logged rows of the same run: the paper scenario (FL, α-UDE), the QP scenario with
//! anti-windup on the speed-limited testbed, the motor-lag testbed (the energy follows the
//! shaft speeds of the state), and the BlueROV2 with T200 tables (electrical power P(n)).

use std::path::{Path, PathBuf};
use verify::metrics::{compute_with, EnergySource, Metrics};
use verify::scenario::Scenario;

fn root(rel: &str) -> PathBuf {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/..")).join(rel)
}

fn scenario(file: &str, duration: Option<f64>) -> Scenario {
    let mut sc = verify::scenario::load(&root(file)).unwrap();
    if let Some(d) = duration {
        sc.duration = d;
    }
    sc
}

/// Bit-for-bit equality of every index (f64 `==`, NaN-free by the assertion on J_E).
fn assert_same(a: &Metrics, b: &Metrics, what: &str) {
    assert!(a.j_e.is_finite(), "{what}: J_E finite");
    assert_eq!(a.tracking, b.tracking, "{what}: tracking");
    assert_eq!(a.j_e.to_bits(), b.j_e.to_bits(), "{what}: J_E");
    assert_eq!(
        a.e_total_kws.to_bits(),
        b.e_total_kws.to_bits(),
        "{what}: E_total"
    );
    assert_eq!(
        a.e_total_abs_kws.to_bits(),
        b.e_total_abs_kws.to_bits(),
        "{what}: |E|_total"
    );
    assert_eq!(a.energy_basis, b.energy_basis, "{what}: basis");
}

fn check(spec: &str, file: &str, duration: Option<f64>) -> usize {
    let model_spec = model_spec::load(&root(spec)).unwrap();
    let model = verify::load_model(&root(spec), None).unwrap();
    let energy = EnergySource::of(&model_spec);
    let sc = scenario(file, duration);
    for c in &sc.controllers {
        let log = verify::sim::simulate(model.as_ref(), &sc, c).unwrap();
        let from_rows = compute_with(&log, &energy);
        let run = verify::sim::simulate_indices(model.as_ref(), &sc, c, &energy).unwrap();
        assert_same(
            &run.metrics,
            &from_rows,
            &format!("{spec} {file} {}", c.name),
        );
        assert_eq!(run.saturated_time, log.saturated_time, "{}", c.name);
    }
    sc.controllers.len()
}

#[test]
fn paper_scenario_indices_without_the_log_are_the_logged_ones() {
    assert_eq!(
        check("specs/testbed_auv.toml", "scenarios/paper.toml", None),
        2
    );
    // Table I (README.md, docs/guide/paper.md) from the indices-only run, to the digits
    // printed there.
    let model = verify::load_model(&root("specs/testbed_auv.toml"), None).unwrap();
    let sc = scenario("scenarios/paper.toml", None);
    let energy = EnergySource::default();
    let row = |c: usize| {
        let r = verify::sim::simulate_indices(model.as_ref(), &sc, &sc.controllers[c], &energy)
            .unwrap();
        let m = r.metrics;
        [
            m.tracking_of("pitch").unwrap(),
            m.tracking_of("heave").unwrap(),
            m.j_e,
            m.e_total_kws,
        ]
        .map(|v| format!("{v:.3}"))
    };
    assert_eq!(row(0), ["430.414", "25.407", "455.822", "12.787"]);
    assert_eq!(row(1), ["8.583", "23.471", "32.054", "12.599"]);
}

#[test]
fn qp_lag_and_power_table_indices_without_the_log_are_the_logged_ones() {
    check(
        "specs/testbed_auv_limited.toml",
        "scenarios/paper_qp_anti_windup.toml",
        Some(20.0),
    );
    check(
        "specs/testbed_auv_lag.toml",
        "scenarios/paper_lag.toml",
        Some(30.0),
    );
    check(
        "specs/bluerov2_heavy_t200.toml",
        "scenarios/bluerov2_t200_hold.toml",
        Some(10.0),
    );
}
