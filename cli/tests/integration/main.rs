//! Integration tests of the `fathom` command line (the binary and `fathom_cli::fathom`): every
//! subcommand end to end on the shipped specs and scenarios, its reports, figures and exit codes.

mod allocation_cli;
mod cli_check;
mod cli_output;
mod cli_robustness;
mod cli_stability;
mod doc_outputs;
mod motor_lag_cli;
mod plots_figures;
mod plots_paper_run;
mod plots_print;
mod scenario_limits;
mod sim_failures;
mod sim_monte_carlo;
mod sim_saturation;
mod stability_verdicts;
mod sweep_uncertainty_log;
