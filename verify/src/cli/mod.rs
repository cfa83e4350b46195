//! The `fathom` subcommands, one module each. Every `run` returns the process exit code:
//! 0 success, 1 a verification verdict failed, 2 bad input (message on stderr).

pub mod allocate;
pub mod check;
pub mod eval;
pub mod generate;
pub mod paper;
pub mod schema;
pub mod simulate;
pub mod stability;

/// Exit code for a failed verification verdict.
pub const EXIT_FAIL: u8 = 1;
/// Exit code for bad input.
pub const EXIT_BAD_INPUT: u8 = 2;
