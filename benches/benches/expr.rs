//! Benchmarks of the symbolic core on the testbed AUV spec: assembling and differentiating
//! the equations, emitting Rust, building tapes, and evaluating them (tape vs the slow
//! reference evaluator); and a bollard table (the BlueROV2 T200's 41 speeds) as one
//! piecewise node against the chain of selects it replaced, on tapes, in the same run; and
//! the interpreter on its runtime-parameter tapes (what it runs) against the folded tapes of
//! `Interpreter::baked` (the folded alternative), `xdot` and a thrust with its
//! derivatives, in the same run.

use codegen::Id;
use codegen::Tape;
use codegen::{bake_params, emit_module, ParamMode};
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use std::path::PathBuf;

fn testbed() -> model_spec::Model {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../specs/testbed_auv.toml");
    match model_spec::load(&path) {
        Ok(m) => m,
        Err(e) => panic!("testbed spec: {e}"),
    }
}

fn symbolic(c: &mut Criterion) {
    let model = testbed();
    c.bench_function("assemble+differentiate testbed", |b| {
        b.iter(|| codegen::vehicle::assemble(black_box(&model)).map(|s| s.graph.len()))
    });
    let sys = codegen::vehicle::assemble(&model).expect("assemble");
    let module = codegen::vehicle::module(&sys);
    for mode in [ParamMode::Runtime, ParamMode::Baked] {
        c.bench_function(&format!("emit_module testbed {mode:?}"), |b| {
            b.iter_batched(
                || sys.graph.clone(),
                |mut g| emit_module(&mut g, &module, mode).map(|s| s.len()),
                criterion::BatchSize::LargeInput,
            )
        });
    }
}

fn numeric(c: &mut Criterion) {
    let model = testbed();
    let mut sys = codegen::vehicle::assemble(&model).expect("assemble");
    let inputs: Vec<Id> = sys.states.iter().chain(&sys.speeds).copied().collect();
    let xdot = bake_params(&mut sys.graph, &sys.params, &sys.xdot);
    let dfdx_ids: Vec<Id> = sys.dfdx.iter().flatten().copied().collect();
    let dfdx = bake_params(&mut sys.graph, &sys.params, &dfdx_ids);
    let g = &sys.graph;
    let x: Vec<f64> = (0..inputs.len()).map(|i| 0.1 * (i as f64 + 1.0)).collect();
    for (name, outs) in [("xdot", &xdot), ("dfdx", &dfdx)] {
        c.bench_function(&format!("Tape::new testbed {name}"), |b| {
            b.iter(|| Tape::new(g, &inputs, outs).map(|t| t.n_outputs()))
        });
        let tape = Tape::new(g, &inputs, outs).expect("tape");
        let mut out = vec![0.0; outs.len()];
        let mut scratch = Vec::new();
        c.bench_function(&format!("Tape::eval testbed {name}"), |b| {
            b.iter(|| {
                tape.eval(black_box(&x), &mut out, &mut scratch);
                out[0]
            })
        });
        c.bench_function(&format!("Graph::eval testbed {name}"), |b| {
            b.iter(|| {
                g.eval(outs, &|s| {
                    x[inputs.iter().position(|&i| i == s).unwrap_or(0)]
                })[0]
            })
        });
    }
}

/// T(n) and ∂T/∂n of the T200 table on one tape: `piecewise` (one node, one segment
/// evaluated) against `select chain` (every segment evaluated); the same bits (test
/// `t200_table_as_one_node_has_the_bits_of_the_select_chain`). Each iteration sweeps 64 speeds
/// across the table.
fn table(c: &mut Criterion) {
    use codegen::vehicle::{pchip, pchip_by_selects};
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../specs/bluerov2_heavy_t200.toml");
    let model = match model_spec::load(&path) {
        Ok(m) => m,
        Err(e) => panic!("T200 spec: {e}"),
    };
    let model_spec::ThrustModel::Table(t) = &model.thrusters[0].model else {
        panic!("the T200 spec's first thruster is a table");
    };
    let mut g = codegen::Graph::new();
    let n = g.symbol("n");
    let speeds: Vec<f64> = (0..64)
        .map(|i| -60.0 + 120.0 * (i as f64 + 0.5) / 64.0)
        .collect();
    for (name, f) in [
        ("piecewise", pchip(&mut g, &t.thrust, n)),
        ("select chain", pchip_by_selects(&mut g, &t.thrust, n)),
    ] {
        let df = g.diff(f, n);
        let tape = Tape::new(&g, &[n], &[f, df]).expect("tape");
        let mut out = [0.0; 2];
        let mut scratch = Vec::new();
        c.bench_function(&format!("T200 table T and dT/dn, 64 speeds: {name}"), |b| {
            b.iter(|| {
                let mut acc = 0.0;
                for &v in black_box(&speeds) {
                    tape.eval(&[v], &mut out, &mut scratch);
                    acc += out[0] + out[1];
                }
                acc
            })
        });
    }
}

/// The interpreter's two kinds of tapes on one call each of `xdot` and of the fused thrust.
fn interpreter(c: &mut Criterion) {
    use codegen::{Interpreter, Plant};
    let model = testbed();
    let (Ok(runtime), Ok(baked)) = (Interpreter::new(&model), Interpreter::baked(&model)) else {
        eprintln!("interpreter bench: the testbed does not build");
        return;
    };
    let x = [0.1, 0.2, 0.05, 0.3, 0.1, 0.02];
    let n = [10.0, 5.0, -5.0];
    for (label, p) in [("runtime tapes", &runtime), ("folded tapes", &baked)] {
        c.bench_function(&format!("interpreter xdot, {label}"), |b| {
            let mut o = [0.0; 6];
            b.iter(|| {
                p.xdot(black_box(&x), black_box(&n), &mut o);
                o[3]
            })
        });
        c.bench_function(&format!("interpreter thrust_and_dthrust, {label}"), |b| {
            b.iter(|| p.thrust_and_dthrust(1, black_box(10.0), black_box(0.1)))
        });
    }
}

criterion_group!(benches, symbolic, numeric, table, interpreter);
criterion_main!(benches);
