//! The whole paper scenario on the reference model.

use fathom_tests::reference::ReferenceTestbed;
use std::path::Path;
use verify::metrics;

fn scenario_path() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper.toml")
}

#[test]
fn paper_run_completes_and_alpha_ude_beats_fl() {
    let model = ReferenceTestbed::paper();
    let sc = verify::scenario::load(&scenario_path()).expect("paper.toml parses");
    let logs = verify::sim::simulate_all(&model, &sc).expect("paper run");
    assert_eq!(logs.len(), 2);
    let m: Vec<_> = logs.iter().map(metrics::compute).collect();
    for (l, mm) in logs.iter().zip(&m) {
        let u = l.x.last().unwrap()[3];
        eprintln!("{}: {:?} final u = {u}", l.controller, mm);
    }
    assert_eq!(logs[0].controller, "fl");
    assert_eq!(logs[1].controller, "alpha_ude");
    assert!(
        m[1].j_e < m[0].j_e,
        "alpha-UDE J_E {} >= FL J_E {}",
        m[1].j_e,
        m[0].j_e
    );
}

#[test]
fn qp_allocation_reproduces_the_inverse_without_limits() {
    // The testbed has no speed limits, so the QP (slack weight ≫ thrust weight) should give
    // nearly the closed-form inverse of Eq. 8.
    let model = ReferenceTestbed::paper();
    let text = std::fs::read_to_string(scenario_path())
        .unwrap()
        .replace("allocation = \"inverse\"", "allocation = \"qp\"");
    let sc_qp = verify::scenario::parse_str(
        &text.replace("duration = 120.0", "duration = 20.0"),
        Path::new("qp.toml"),
    )
    .unwrap();
    let inv_text = std::fs::read_to_string(scenario_path())
        .unwrap()
        .replace("duration = 120.0", "duration = 20.0");
    let sc_inv = verify::scenario::parse_str(&inv_text, Path::new("inv.toml")).unwrap();
    assert_eq!(sc_qp.allocation.value, verify::scenario::Allocation::Qp);
    let a = verify::sim::simulate_all(&model, &sc_qp).unwrap_or_else(|e| panic!("{e}"));
    let b = verify::sim::simulate_all(&model, &sc_inv).unwrap();
    for (la, lb) in a.iter().zip(&b) {
        let (ma, mb) = (metrics::compute(la), metrics::compute(lb));
        assert!((ma.j_e - mb.j_e).abs() < 1e-3 * mb.j_e, "{ma:?} vs {mb:?}");
    }
}

/// `simulate_all` runs the controllers in parallel: each log is equal bit for bit to the
/// controller's own `simulate`, in scenario order.
#[test]
fn parallel_simulate_all_equals_the_runs_one_by_one() {
    let model = ReferenceTestbed::paper();
    let text = std::fs::read_to_string(scenario_path())
        .unwrap()
        .replace("duration = 120.0", "duration = 20.0");
    let sc = verify::scenario::parse_str(&text, Path::new("short.toml")).unwrap();
    let all = verify::sim::simulate_all(&model, &sc).unwrap();
    assert_eq!(all.len(), sc.controllers.len());
    for (log, c) in all.iter().zip(&sc.controllers) {
        assert_eq!(log, &verify::sim::simulate(&model, &sc, c).unwrap());
    }
}
