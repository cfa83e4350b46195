//! The paper run on the compiled model (and the JIT and the interpreter) agrees with the
//! independent reference model.

use fathom_tests::reference::ReferenceTestbed;
use std::path::Path;
use verify::metrics;
use verify::{load_model, Backend};

#[test]
fn compiled_and_interpreted_paper_runs_match_the_reference() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let sc = verify::scenario::load(&root.join("scenarios/paper.toml")).unwrap();
    let reference = verify::sim::simulate_all(&ReferenceTestbed::paper(), &sc).unwrap();
    for backend in [Backend::Compiled, Backend::Jit, Backend::Interpreter] {
        let model = load_model(&root.join("specs/testbed_auv.toml"), Some(backend))
            .unwrap_or_else(|e| panic!("{e}"));
        let logs = verify::sim::simulate_all(model.as_ref(), &sc).unwrap();
        for (a, b) in logs.iter().zip(&reference) {
            let (ma, mb) = (metrics::compute(a), metrics::compute(b));
            let close = |x: f64, y: f64| (x - y).abs() <= 1e-6 * (1.0 + y.abs());
            assert!(
                close(ma.j_e, mb.j_e),
                "{backend:?} {}: {ma:?} vs {mb:?}",
                a.controller
            );
            assert!(
                close(ma.e_total_kws, mb.e_total_kws),
                "{backend:?} {}: {ma:?} vs {mb:?}",
                a.controller
            );
            let (xa, xb) = (a.x.last().unwrap(), b.x.last().unwrap());
            for i in 0..6 {
                assert!(
                    (xa[i] - xb[i]).abs() < 1e-6,
                    "{backend:?} {}: state {i}: {} vs {}",
                    a.controller,
                    xa[i],
                    xb[i]
                );
            }
        }
    }
}
