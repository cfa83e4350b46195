//! `fathom`: check, generate, evaluate, simulate and verify thruster-driven underwater vehicles.

use clap::{Parser, Subcommand};
use std::process::ExitCode;
use verify::cli;

#[derive(Parser, Debug)]
#[command(
    name = "fathom",
    version,
    about = "Design and verify controllers for thruster-driven underwater vehicles"
)]
struct Cli {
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
    /// Linearize the closed loop and check its eigenvalues against the design.
    Stability(cli::stability::StabilityArgs),
    /// Solve QP thrust allocation, or report the attainable set.
    Allocate(cli::allocate::AllocateArgs),
    /// Print the JSON Schema of an input format (editor support).
    Schema(cli::schema::SchemaArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Check(a) => cli::check::run(a),
        Command::Generate(a) => cli::generate::run(a),
        Command::Eval(a) => cli::eval::run(a),
        Command::Paper(a) => cli::paper::run(a),
        Command::Simulate(a) => cli::simulate::run(a),
        Command::Stability(a) => cli::stability::run(a),
        Command::Allocate(a) => cli::allocate::run(a),
        Command::Schema(a) => cli::schema::run(a),
    }
}
