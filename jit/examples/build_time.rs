//! How long the JIT takes to build a spec's native code (the cost paid once per `fathom` run
//! of a spec that is not compiled in): the first plant (equations, tapes, one probe function)
//! and then every function, which `fathom` compiles only on first use:
//! `cargo run --release -p fathom-jit --example build_time -- specs/testbed_auv.toml ...`

use fathom_jit::JitPlant;

fn main() {
    let paths: Vec<String> = std::env::args().skip(1).collect();
    if paths.is_empty() {
        eprintln!("usage: build_time SPEC...");
        std::process::exit(2);
    }
    for p in paths {
        let model = match model_spec::load(std::path::Path::new(&p)) {
            Ok(m) => m,
            Err(e) => {
                eprintln!("{e}");
                std::process::exit(2);
            }
        };
        let t0 = std::time::Instant::now();
        match JitPlant::new(&model) {
            Ok(plant) => {
                let first = t0.elapsed();
                let t1 = std::time::Instant::now();
                let failed = plant.compile_all();
                let all = t1.elapsed();
                let b = plant.build_time();
                let tapes = plant.tapes();
                let ops: usize = tapes
                    .functions
                    .iter()
                    .flatten()
                    .map(|t| t.n_instructions())
                    .sum();
                println!(
                    "{p}: first plant {:.1} ms (equations and tapes {:.1} ms); every function \
                     {:.1} ms more ({} functions, {ops} tape instructions, Cranelift {:.1} ms \
                     in all, {failed} interpreted)",
                    first.as_secs_f64() * 1e3,
                    b.tapes.as_secs_f64() * 1e3,
                    all.as_secs_f64() * 1e3,
                    b.compiled,
                    b.compile.as_secs_f64() * 1e3,
                );
            }
            Err(e) => {
                eprintln!("{p}: {e}");
                std::process::exit(1);
            }
        }
    }
}
