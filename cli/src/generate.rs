//! `fathom generate SPEC [-o FILE] [--baked] [--fma] [--stats]`: the Rust the `generated`
//! crate's build script would emit for SPEC, or per-function operation counts before and
//! after CSE.

use super::{bad, CliError, Report};
use codegen::Builder;
use codegen::OpCounts;
use codegen::{emitted_counts_with, function_counts, MulAdd, ParamMode};
use std::fmt::Write as _;
use std::path::PathBuf;
use verify::fmt::count;

/// Arguments of `fathom generate`.
#[derive(clap::Args, Debug)]
pub struct GenerateArgs {
    /// Vehicle spec (TOML).
    pub spec: PathBuf,
    /// Output file for the generated source (default: standard output; with `--stats` the
    /// source is written only when this is given).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Bake the parameters in as constants instead of a runtime `Params` struct.
    #[arg(long)]
    pub baked: bool,
    /// Write every product that feeds a sum as a fused multiply-add (`mul_add`, one
    /// rounding); fast where the target has the instruction (aarch64; x86-64 with
    /// `-C target-feature=+fma`), a library call per operation where it has not.
    #[arg(long)]
    pub fma: bool,
    /// Print, per generated function, the operation counts before and after CSE.
    #[arg(long)]
    pub stats: bool,
}

/// Run `fathom generate`: the source to `-o FILE` or standard output; with `--stats` the
/// operation-count table on standard output (and the source into FILE when `-o` is given).
pub fn run(args: GenerateArgs) -> Result<Report, CliError> {
    let mut report = Report::default();
    if args.stats {
        report.text = stats(&args)?;
    }
    if !args.stats || args.output.is_some() {
        let src = source(&args)?;
        match &args.output {
            Some(path) => {
                crate::output::check_output_file(path).map_err(CliError)?;
                std::fs::write(path, &src)
                    .map_err(|e| CliError(format!("writing {}: {e}", path.display())))?;
                report = report.info(format!("wrote {} ({} bytes)", path.display(), src.len()));
            }
            None => report.data = Some(src),
        }
    }
    Ok(report)
}

/// The generated Rust for the spec (runtime parameters, or baked under the file stem's name).
fn source(args: &GenerateArgs) -> Result<String, CliError> {
    let builder = Builder::new()
        .emit_rerun_if_changed(false)
        .mul_add(mul_add(args));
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
    builder.generate().map(|(src, _)| src).map_err(bad)
}

fn stats(args: &GenerateArgs) -> Result<String, CliError> {
    let model = model_spec::load(&args.spec).map_err(bad)?;
    let mut sys = codegen::vehicle::assemble(&model).map_err(bad)?;
    let module = codegen::vehicle::module(&sys);
    let mode = if args.baked {
        ParamMode::Baked
    } else {
        ParamMode::Runtime
    };
    let emitted = emitted_counts_with(&mut sys.graph, &module, mode, mul_add(args)).map_err(bad)?;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "operation counts of `{}` (add mul div transcendental other); transcendental = sqrt sin cos atan2; \
         a count beyond u64 is shown as > 1.8e19",
        model.name
    );
    let _ = writeln!(
        out,
        "{:<22} {:>62} {:>34} {:>34}",
        "function", "before CSE (expression trees)", "after CSE (shared DAG)", "emitted, per call"
    );
    for (f, (name, per_call)) in module.functions.iter().zip(&emitted.functions) {
        let (before, after) = function_counts(&sys.graph, f);
        debug_assert_eq!(&f.name, name);
        let _ = writeln!(
            out,
            "{:<22} {:>62} {:>34} {:>34}",
            f.name,
            row(&before),
            row(&after),
            row(per_call)
        );
    }
    let _ = writeln!(
        out,
        "{:<22} {:>62} {:>34} {:>34}",
        "Model::new (once)",
        "",
        "",
        row(&emitted.model_new)
    );
    let _ = writeln!(
        out,
        "math-library calls per call of the emitted code (a sin/cos pair of one argument is one sincos)"
    );
    for (name, c) in &emitted.libm {
        let _ = writeln!(out, "{name:<22} {c}");
    }
    if args.fma {
        let _ = writeln!(
            out,
            "fused multiply-adds per call of the emitted code (each one operation, in neither the add nor the mul column above)"
        );
        for (name, n) in &emitted.fma {
            let _ = writeln!(out, "{name:<22} {n}");
        }
    }
    Ok(out)
}

fn mul_add(args: &GenerateArgs) -> MulAdd {
    if args.fma {
        MulAdd::Fused
    } else {
        MulAdd::Separate
    }
}

fn row(c: &OpCounts) -> String {
    format!(
        "{:>12} {:>12} {:>11} {:>12} {:>11}",
        count(c.add),
        count(c.mul),
        count(c.div),
        count(c.transcendental),
        count(c.other)
    )
}
