//! The `fathom` command line: clap's definition of the global flags and the subcommands, and
//! [`fathom`], the one entry point the binary (`src/main.rs`) and the tests call.

use super::{finish, Verbosity};
use clap::{Parser, Subcommand};
use std::ffi::OsString;
use verify::Exit;

#[derive(Parser, Debug)]
#[command(
    name = "fathom",
    version,
    about = "Design and verify controllers for thruster-driven underwater vehicles"
)]
struct Cli {
    /// Print only the verdict line and errors (data asked for, JSON or generated source, is
    /// still printed).
    #[arg(short, long, global = true, conflicts_with = "verbose")]
    quiet: bool,
    /// Also print details on standard error: the backend, timings, notes.
    #[arg(short, long, global = true)]
    verbose: bool,
    /// Worker threads for the parts that run in parallel (the controllers of a scenario, the
    /// samples of a Monte Carlo study, the operating points of a sweep), 1 to 1024. Default:
    /// one per logical CPU (or `RAYON_NUM_THREADS`). Results do not depend on it.
    #[arg(
        long,
        global = true,
        value_name = "N",
        value_parser = clap::value_parser!(u16).range(1..=MAX_THREADS)
    )]
    threads: Option<u16>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Validate a vehicle spec and print its mass and configuration matrices.
    Check(super::check::CheckArgs),
    /// Generate Rust code for a vehicle spec.
    Generate(super::generate::GenerateArgs),
    /// Evaluate the dynamics and Jacobians at one state.
    Eval(super::eval::EvalArgs),
    /// Run the paper's scenario (FL and α-UDE on the testbed) and compare with Table I.
    Paper(super::paper::PaperArgs),
    /// Simulate any spec with any scenario.
    Simulate(super::simulate::SimulateArgs),
    /// Join the `--json` reports of the shards of a Monte Carlo simulation.
    Merge(super::merge::MergeArgs),
    /// Linearize the closed loop and check its eigenvalues against the design.
    Stability(super::stability::StabilityArgs),
    /// Solve QP thrust allocation, or report the attainable set.
    Allocate(super::allocate::AllocateArgs),
    /// Print the JSON Schema of an input format (editor support).
    Schema(super::schema::SchemaArgs),
}

/// Run `fathom` on a command line (`args[0]` is the program name, as in
/// [`std::env::args_os`]): parse it, run the subcommand, print its report (standard output:
/// data or text and the verdict line; standard error: errors, failure reasons and, with
/// `--verbose`, details) and return the exit status: 0 ok, 1 a verdict failed, 2 bad input
/// (a usage error included; `--help` and `--version` exit 0).
pub fn fathom<I, T>(args: I) -> Exit
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let started = std::time::Instant::now();
    let cli = match Cli::try_parse_from(args) {
        Ok(c) => c,
        Err(e) => {
            // clap's own rendering; a usage error is bad input (2), --help/--version are not.
            let _ = e.print();
            return if e.use_stderr() {
                Exit::BadInput
            } else {
                Exit::Ok
            };
        }
    };
    let verbosity = if cli.quiet {
        Verbosity::Quiet
    } else if cli.verbose {
        Verbosity::Verbose
    } else {
        Verbosity::Normal
    };
    let command = cli.command;
    let result = match cli.threads {
        None => run(command),
        Some(n) => match rayon::ThreadPoolBuilder::new()
            .num_threads(usize::from(n))
            .build()
        {
            // Every parallel iterator below runs on this pool.
            Ok(pool) => pool.install(|| run(command)),
            Err(e) => Err(super::CliError(format!(
                "--threads {n}: cannot start the worker threads: {e}"
            ))),
        },
    };
    finish(result, verbosity, started)
}

/// Most worker threads `--threads` accepts.
const MAX_THREADS: i64 = 1024;

/// Run the subcommand on the current thread pool; the report's `--verbose` details end with
/// the pool's size.
fn run(command: Command) -> Result<super::Report, super::CliError> {
    let report = match command {
        Command::Check(a) => super::check::run(a),
        Command::Generate(a) => super::generate::run(a),
        Command::Eval(a) => super::eval::run(a),
        Command::Paper(a) => super::paper::run(a),
        Command::Simulate(a) => match (a.monte_carlo, a.sample) {
            (Some(_), None) => super::monte_carlo::run(&a),
            (Some(n), Some(i)) => {
                let t0 = std::time::Instant::now();
                let loaded = super::monte_carlo::run_sample(&a, n, i)?;
                super::simulate::report(a, loaded, t0)
            }
            _ => super::simulate::run(a),
        },
        Command::Merge(a) => super::merge::run(a),
        Command::Stability(a) => super::stability::run(a),
        Command::Allocate(a) => super::allocate::run(a),
        Command::Schema(a) => super::schema::run(a),
    }?;
    Ok(report.info(format!("worker threads: {}", rayon::current_num_threads())))
}
