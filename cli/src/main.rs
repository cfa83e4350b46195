//! `fathom`: check, generate, evaluate, simulate and verify thruster-driven underwater vehicles.
//!
//! A thin layer over the library: [`fathom_cli::fathom`] parses the command line, runs the
//! subcommand, renders its report and returns the exit code (0 ok, 1 verdict failed, 2 bad
//! input) the same way for every subcommand.

use std::process::ExitCode;

fn main() -> ExitCode {
    fathom_cli::fathom(std::env::args_os()).into()
}
