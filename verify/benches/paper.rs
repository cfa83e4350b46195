//! The whole paper scenario (120 s at 0.01 s, FL and α-UDE) on the compiled model, on the
//! JIT (`fathom-jit`) and on the interpreter, in the same run.

use criterion::{criterion_group, criterion_main, Criterion};
use std::path::Path;
use verify::{load_model, Backend};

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
    }
    group.finish();
}

criterion_group!(benches, paper);
criterion_main!(benches);
