//! The `fathom` command line over Fathom's verification library (`verify`): argument parsing,
//! the text, CSV and JSON renderings of the library's reports, SVG figures ([`plots`]) and
//! progress bars. [`fathom`] runs it on an argument list (the binary is
//! `fathom(args_os())`).
//!
//! The subcommands, one module each. Every subcommand's `run` parses its arguments
//! ([`args`]), calls the library and returns a [`Report`] (or a [`CliError`] for bad input);
//! [`finish`] renders it the same way for every subcommand:
//!
//! - standard output: the data (the JSON with `--json`, the source of `generate`), else the
//!   text followed by the verdict line when the command judges something
//!   ([`verify::Verdict::line`]). With `--quiet` only the verdict line; data is still
//!   printed, since it was asked for.
//! - standard error: `error: …` for bad input; one `fail: …` line per failure reason;
//!   with `--verbose` also `info: …` lines (backend, timings, notes).
//! - exit code ([`verify::Exit`]): 0 ok, 1 verdict failed, 2 bad input.
//! - A closed standard output (`fathom generate … | head -c 10`) ends the program quietly
//!   with the exit code it would have had.

#![deny(missing_docs)]
#![allow(rustdoc::private_intra_doc_links)]

mod allocate;
mod args;
mod check;
mod command;
mod eval;
mod generate;
mod merge;
mod monte_carlo;
pub mod output;
mod paper;
pub mod plots;
mod schema;
mod simulate;
mod stability;
mod stability_extra;
mod stability_report;

pub use command::fathom;

use std::io::Write;
use verify::{Exit, Verdict};

/// How much a command prints (the global `--quiet` / `--verbose` flags).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Verbosity {
    /// Only the verdict line and errors (and JSON when asked for).
    Quiet,
    /// The command's report.
    #[default]
    Normal,
    /// The report plus `info:` lines on standard error (backend, timings, notes).
    Verbose,
}

/// Bad input, or a result that cannot be computed from it: exit code 2.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CliError(pub String);

impl std::fmt::Display for CliError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl From<String> for CliError {
    fn from(s: String) -> Self {
        CliError(s)
    }
}

impl From<&str> for CliError {
    fn from(s: &str) -> Self {
        CliError(s.to_string())
    }
}

/// Convert any displayable error into a [`CliError`].
pub fn bad(e: impl std::fmt::Display) -> CliError {
    CliError(e.to_string())
}

/// What a subcommand produced, before rendering.
#[derive(Clone, Debug, Default)]
pub struct Report {
    /// The human-readable report (ends with a newline, or is empty).
    pub text: String,
    /// Machine-readable output printed verbatim, even with `--quiet`, instead of `text` and
    /// the verdict line: the JSON document with `--json`, the generated source of `generate`.
    pub data: Option<String>,
    /// The verdict, for commands that judge.
    pub verdict: Option<Verdict>,
    /// Details for `--verbose` (backend, timings).
    pub info: Vec<String>,
}

impl Report {
    /// A text report.
    pub fn text(text: String) -> Self {
        Report {
            text,
            ..Report::default()
        }
    }

    /// A JSON report (compact).
    pub fn json(v: &serde_json::Value) -> Self {
        Report {
            data: Some(v.to_string() + "\n"),
            ..Report::default()
        }
    }

    /// `text` or the JSON `v`, as `--json` asks.
    pub fn either(
        json: bool,
        text: impl FnOnce() -> String,
        v: impl FnOnce() -> serde_json::Value,
    ) -> Self {
        if json {
            Report::json(&v())
        } else {
            Report::text(text())
        }
    }

    /// [`Report::either`] for a command that wrote files (`--out DIR`): the text starts with
    /// one `wrote PATH` line per file of `written`, and the `--verbose` details are `info`
    /// followed by the same lines.
    pub fn written(
        json: bool,
        written: &[std::path::PathBuf],
        mut info: Vec<String>,
        text: impl FnOnce() -> String,
        v: impl FnOnce() -> serde_json::Value,
    ) -> Self {
        let wrote: Vec<String> = written
            .iter()
            .map(|p| format!("wrote {}", p.display()))
            .collect();
        let mut report = Report::either(
            json,
            || wrote.iter().map(|w| format!("{w}\n")).collect::<String>() + &text(),
            v,
        );
        info.extend(wrote.iter().cloned());
        report.info = info;
        report
    }

    /// Attach a verdict.
    pub fn with_verdict(mut self, v: Verdict) -> Self {
        self.verdict = Some(v);
        self
    }

    /// Add a `--verbose` detail.
    pub fn info(mut self, line: impl Into<String>) -> Self {
        self.info.push(line.into());
        self
    }
}

/// Refuse a non-finite result of finite input: `quantity` names what was computed and
/// `names[i]` the entry i (may be shorter than `values`; missing names print as indices).
pub fn ensure_finite(quantity: &str, names: &[String], values: &[f64]) -> Result<(), CliError> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => {
            let entry = names.get(i).cloned().unwrap_or_else(|| i.to_string());
            Err(CliError(format!(
                "{quantity} [{entry}] is {} (not finite): the input is outside the range where \
                 the model can be evaluated in double precision",
                verify::fmt::num(values[i])
            )))
        }
    }
}

/// Write a line to standard error, ignoring a closed stream (never panics).
pub fn eprint_line(s: &str) {
    let mut e = std::io::stderr().lock();
    let _ = writeln!(e, "{s}");
}

/// Write to standard output. `Ok(false)` when the reader closed the pipe (stop quietly).
pub fn write_stdout(s: &str) -> Result<bool, std::io::Error> {
    let mut out = std::io::stdout().lock();
    match out.write_all(s.as_bytes()).and_then(|_| out.flush()) {
        Ok(()) => Ok(true),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(false),
        Err(e) => Err(e),
    }
}

/// Render a subcommand's outcome (module docs) and return its exit status.
pub fn finish(
    result: Result<Report, CliError>,
    verbosity: Verbosity,
    started: std::time::Instant,
) -> Exit {
    let r = match result {
        Ok(r) => r,
        Err(e) => {
            eprint_line(&format!("error: {e}"));
            return Exit::BadInput;
        }
    };
    let mut out = String::new();
    if let Some(d) = &r.data {
        out.push_str(d);
    } else {
        if verbosity != Verbosity::Quiet {
            out.push_str(&r.text);
        }
        if let Some(v) = &r.verdict {
            out.push_str(&v.line());
            out.push('\n');
        }
    }
    let exit = r.verdict.as_ref().map_or(Exit::Ok, Verdict::exit);
    match write_stdout(&out) {
        Ok(_) => {}
        Err(e) => {
            eprint_line(&format!("error: writing to standard output: {e}"));
            return Exit::BadInput;
        }
    }
    if let Some(v) = &r.verdict {
        for f in &v.failures {
            eprint_line(&format!("fail: {f}"));
        }
    }
    if verbosity == Verbosity::Verbose {
        for i in &r.info {
            eprint_line(&format!("info: {i}"));
        }
        if let Some(v) = &r.verdict {
            for n in &v.notes {
                eprint_line(&format!("info: note: {n}"));
            }
        }
        eprint_line(&format!(
            "info: elapsed {:.3} s",
            started.elapsed().as_secs_f64()
        ));
    }
    exit
}

/// The name of the engine a loaded model runs on, for `--verbose`.
pub fn backend_name(model: &model_spec::Model, requested: Option<verify::Backend>) -> &'static str {
    verify::backend_for(model, requested).as_str()
}

/// Check that a name built from input (a controller name) is safe as a file-name stem
/// before it is joined with an output directory: only `[A-Za-z0-9_-]`, 1 to 64 characters.
pub fn safe_file_stem(what: &str, name: &str) -> Result<(), CliError> {
    let ok = !name.is_empty()
        && name.len() <= 64
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    if ok {
        Ok(())
    } else {
        Err(CliError(format!(
            "{what} `{}` cannot name an output file: only letters, digits, `_` and `-` \
             (1 to 64 characters) are allowed",
            args::echo(name)
        )))
    }
}
