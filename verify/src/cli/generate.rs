//! `fathom generate SPEC [-o FILE] [--baked] [--stats]`: the Rust the `generated` crate's
//! build script would emit for SPEC, or per-function operation counts before and after CSE.

use codegen::build::Builder;
use codegen::emit::{emitted_counts, function_counts, ParamMode};
use codegen::expr::OpCounts;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `fathom generate`.
#[derive(clap::Args, Debug)]
pub struct GenerateArgs {
    /// Vehicle spec (TOML).
    pub spec: PathBuf,
    /// Output file (default: standard output).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Bake the parameters in as constants instead of a runtime `Params` struct.
    #[arg(long)]
    pub baked: bool,
    /// Print, per generated function, the operation counts before and after CSE.
    #[arg(long)]
    pub stats: bool,
}

/// Run `fathom generate`.
pub fn run(args: GenerateArgs) -> ExitCode {
    if args.stats {
        return stats(&args);
    }
    let builder = Builder::new().emit_rerun_if_changed(false);
    let builder = if args.baked {
        let name = args
            .spec
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        builder.spec_baked(&args.spec, &name)
    } else {
        builder.spec(&args.spec)
    };
    let src = match builder.generate() {
        Ok((src, _)) => src,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(super::EXIT_BAD_INPUT);
        }
    };
    match &args.output {
        Some(path) => {
            if let Err(e) = std::fs::write(path, src) {
                eprintln!("error: writing {}: {e}", path.display());
                return ExitCode::from(super::EXIT_BAD_INPUT);
            }
        }
        None => print!("{src}"),
    }
    ExitCode::SUCCESS
}

fn stats(args: &GenerateArgs) -> ExitCode {
    let model = match model_spec::load(&args.spec) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(super::EXIT_BAD_INPUT);
        }
    };
    let mut sys = match codegen::vehicle::assemble(&model) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(super::EXIT_BAD_INPUT);
        }
    };
    let module = codegen::vehicle::module(&sys);
    let mode = if args.baked {
        ParamMode::Baked
    } else {
        ParamMode::Runtime
    };
    let emitted = match emitted_counts(&mut sys.graph, &module, mode) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(super::EXIT_BAD_INPUT);
        }
    };
    println!(
        "operation counts of `{}` (add mul div transcendental other); transcendental = sqrt sin cos atan2",
        model.name
    );
    println!(
        "{:<22} {:>62} {:>34} {:>34}",
        "function", "before CSE (expression trees)", "after CSE (shared DAG)", "emitted, per call"
    );
    for (f, (name, per_call)) in module.functions.iter().zip(&emitted.functions) {
        let (before, after) = function_counts(&sys.graph, f);
        debug_assert_eq!(&f.name, name);
        println!(
            "{:<22} {:>62} {:>34} {:>34}",
            f.name,
            row(&before),
            row(&after),
            row(per_call)
        );
    }
    println!(
        "{:<22} {:>62} {:>34} {:>34}",
        "Model::new (once)",
        "",
        "",
        row(&emitted.model_new)
    );
    println!("math-library calls per call of the emitted code (a sin/cos pair of one argument is one sincos)");
    for (name, c) in &emitted.libm {
        println!("{name:<22} {c}");
    }
    ExitCode::SUCCESS
}

fn row(c: &OpCounts) -> String {
    format!(
        "{:>12} {:>12} {:>11} {:>12} {:>11}",
        c.add, c.mul, c.div, c.transcendental, c.other
    )
}
