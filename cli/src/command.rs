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
    /// one per logical CPU (or `RAYON_NUM_THREADS`, 1 to 1024). Results do not depend on it.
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
    let threads = match cli.threads {
        Some(n) => Ok(Some(usize::from(n))),
        None => threads_from_env(),
    };
    let result = match threads {
        Err(e) => Err(e),
        Ok(None) => run(command),
        Ok(Some(n)) => match rayon::ThreadPoolBuilder::new().num_threads(n).build() {
            // Every parallel iterator below runs on this pool.
            Ok(pool) => pool.install(|| run(command)),
            Err(e) => Err(super::CliError(format!(
                "{n} worker threads: cannot start them: {e}"
            ))),
        },
    };
    finish(result, verbosity, started)
}

/// Most worker threads `--threads` (and `RAYON_NUM_THREADS`) accepts.
const MAX_THREADS: i64 = 1024;

/// The worker threads `RAYON_NUM_THREADS` asks for, checked as `--threads` is (rayon would
/// otherwise try to start any number it is given): unset, empty or 0 is rayon's default (one
/// per logical CPU); 1 to [`MAX_THREADS`] that many; anything else bad input.
fn threads_from_env() -> Result<Option<usize>, super::CliError> {
    let Some(raw) = std::env::var_os("RAYON_NUM_THREADS") else {
        return Ok(None);
    };
    let text = raw.to_string_lossy();
    match text.trim().parse::<i64>() {
        _ if text.trim().is_empty() => Ok(None),
        Ok(0) => Ok(None),
        Ok(n) if (1..=MAX_THREADS).contains(&n) => Ok(usize::try_from(n).ok()),
        _ => Err(super::CliError(format!(
            "RAYON_NUM_THREADS={text:?}: expected a number of worker threads from 1 to {MAX_THREADS} \
             (0 or unset: one per logical CPU)"
        ))),
    }
}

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
