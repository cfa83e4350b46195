//! The whole paper scenario (120 s at 0.01 s, FL and α-UDE) on the compiled model, on the
//! JIT (`fathom-jit`) and on the interpreter, in the same run; and its floor: the plant's RK4
//! alone for the same 2 × 12,000 steps (four `xdot` calls a step through `dyn VehicleModel`,
//! speeds held, no controller), one run after the other. No closed-loop simulation of this
//! model with this integrator can take less than that on one core, nor less than half of it
//! with the two controllers' runs in parallel on two (as `simulate_all` runs them).

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use std::path::Path;
use verify::sim::rk4::Rk4;
use verify::{load_model, Backend, VehicleModel};

/// RK4 steps of one controller's run of the paper scenario (120 s at 0.01 s).
const STEPS: usize = 12_000;

/// The plant alone under held speeds for `runs` × [`STEPS`] RK4 steps from rest: the floor
/// of the closed loop (module doc). Returns the final depth, m.
fn plant_only(model: &dyn VehicleModel, runs: usize) -> f64 {
    // the main thruster at its fixed 12.5 rev/s, the vertical ones pushing down together
    let n = [12.5, 40.0, 40.0];
    let mut depth = 0.0;
    for _ in 0..runs {
        let mut rk = Rk4::<f64>::new(6);
        let mut y = [0.0; 6];
        for i in 0..STEPS {
            let t = i as f64 * 0.01;
            let Ok(()) = rk.step(t, 0.01, &mut y, |_, _, x, k| {
                model.xdot(x, &n, k);
                Ok::<(), std::convert::Infallible>(())
            });
        }
        depth += y[1];
    }
    depth
}

fn paper(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let spec = root.join("specs/testbed_auv.toml");
    let scenario = match verify::scenario::load(&root.join("scenarios/paper.toml")) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("paper bench: {e}");
            return;
        }
    };
    let mut group = c.benchmark_group("paper_scenario");
    group.sample_size(10);
    for (label, backend) in [
        ("compiled", Backend::Compiled),
        ("jit", Backend::Jit),
        ("interpreter", Backend::Interpreter),
    ] {
        let model = match load_model(&spec, Some(backend)) {
            Ok(m) => m,
            Err(e) => {
                eprintln!("paper bench: {label}: {e}");
                continue;
            }
        };
        group.bench_function(label, |b| {
            b.iter(|| verify::sim::simulate_all(model.as_ref(), &scenario).map(|logs| logs.len()))
        });
        if backend == Backend::Compiled {
            // each controller's run on its own (one core), as a per-controller comparison
            // with another implementation times it
            for c in &scenario.controllers {
                group.bench_function(format!("compiled_{}_alone", c.name), |b| {
                    b.iter(|| verify::sim::simulate(model.as_ref(), &scenario, c).is_ok())
                });
            }
            let runs = scenario.controllers.len();
            let depth = plant_only(model.as_ref(), runs);
            assert!(depth.is_finite(), "the open-loop plant diverged");
            group.bench_function("compiled_plant_rk4_only", |b| {
                b.iter(|| plant_only(black_box(model.as_ref()), runs))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, paper);
criterion_main!(benches);
