//! `fathom`: check, generate, evaluate, simulate and verify thruster-driven underwater vehicles.
//!
//! A thin layer: clap parses the command line, each subcommand's `run` returns a report, and
//! [`verify::cli::finish`] renders it and sets the exit code (0 ok, 1 verdict failed, 2 bad
//! input) the same way for every subcommand.

use clap::{Parser, Subcommand};
use std::process::ExitCode;
use verify::cli::{self, Verbosity};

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
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Validate a vehicle spec and print its mass and configuration matrices.
    Check(cli::check::CheckArgs),
    /// Generate Rust code for a vehicle spec.
    Generate(cli::generate::GenerateArgs),
    /// Evaluate the dynamics and Jacobians at one state.
    Eval(cli::eval::EvalArgs),
    /// Run the paper's scenario (FL and α-UDE on the testbed) and compare with Table I.
    Paper(cli::paper::PaperArgs),
    /// Simulate any spec with any scenario.
    Simulate(cli::simulate::SimulateArgs),
    /// Join the `--json` reports of the shards of a Monte Carlo simulation.
    Merge(cli::merge::MergeArgs),
    /// Linearize the closed loop and check its eigenvalues against the design.
    Stability(cli::stability::StabilityArgs),
    /// Solve QP thrust allocation, or report the attainable set.
    Allocate(cli::allocate::AllocateArgs),
    /// Print the JSON Schema of an input format (editor support).
    Schema(cli::schema::SchemaArgs),
}

fn main() -> ExitCode {
    let started = std::time::Instant::now();
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            // clap's own rendering; a usage error is bad input (2), --help/--version are not.
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    let verbosity = if cli.quiet {
        Verbosity::Quiet
    } else if cli.verbose {
        Verbosity::Verbose
    } else {
        Verbosity::Normal
    };
    let result = match cli.command {
        Command::Check(a) => cli::check::run(a),
        Command::Generate(a) => cli::generate::run(a),
        Command::Eval(a) => cli::eval::run(a),
        Command::Paper(a) => cli::paper::run(a),
        Command::Simulate(a) => cli::simulate::run(a),
        Command::Merge(a) => cli::merge::run(a),
        Command::Stability(a) => cli::stability::run(a),
        Command::Allocate(a) => cli::allocate::run(a),
        Command::Schema(a) => cli::schema::run(a),
    };
    cli::finish(result, verbosity, started).into()
}
