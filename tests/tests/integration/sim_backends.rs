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

/// The JIT and the tape interpreter evaluate the tapes of the compiled runtime-parameter
/// code's operations (parameters as inputs, the same hoisting), so the paper's runs on them
/// are the compiled runs to the bit: every logged state, force, thrust, speed and torque.
#[test]
fn every_backend_gives_the_compiled_runs_bits() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let sc = verify::scenario::load(&root.join("scenarios/paper.toml")).unwrap();
    let run = |backend| {
        let model = load_model(&root.join("specs/testbed_auv.toml"), Some(backend))
            .unwrap_or_else(|e| panic!("{e}"));
        verify::sim::simulate_all(model.as_ref(), &sc).unwrap()
    };
    let bits = |log: &verify::sim::SimLog| -> Vec<u64> {
        [&log.x, &log.tau, &log.thrust, &log.speed, &log.torque]
            .iter()
            .flat_map(|r| r.as_flat())
            .map(|v| v.to_bits())
            .collect()
    };
    let compiled = run(Backend::Compiled);
    for backend in [Backend::Jit, Backend::Interpreter] {
        for (a, b) in run(backend).iter().zip(&compiled) {
            assert_eq!(a.len(), b.len());
            assert!(
                bits(a) == bits(b),
                "{backend:?} {}: not the compiled bits",
                a.controller
            );
        }
    }
}
