//! The outcome of a verification check, shared by every checking command (`fathom check`,
//! `stability`, `allocate --attainable --require`, `simulate` where a scenario judges), and the
//! process exit codes, written once:
//!
//! | exit | meaning |
//! |---|---|
//! | 0 | success: the input was valid and every check passed |
//! | 1 | a verification verdict failed (the reasons go to standard error) |
//! | 2 | bad input, or a result that cannot be computed from it (message on standard error) |
//!
//! A [`Verdict`] is the subject checked, the reasons it fails (empty: it passes) and the
//! non-fatal notes. It renders to one text line ([`Verdict::line`]), to JSON
//! ([`Verdict::to_json`]: `{"pass": bool, "subject": "...", "failures": [...], "notes":
//! [...]}`) and to its exit code ([`Verdict::exit`]).

use serde::Serialize;

/// The process exit status of a `fathom` command.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Exit {
    /// 0: success.
    Ok,
    /// 1: a verification verdict failed.
    Fail,
    /// 2: bad input (or a non-finite result of finite input).
    BadInput,
}

impl Exit {
    /// The numeric exit code (0, 1, 2).
    pub fn code(self) -> u8 {
        match self {
            Exit::Ok => 0,
            Exit::Fail => 1,
            Exit::BadInput => 2,
        }
    }

    /// The worse of two exits (bad input > fail > ok).
    pub fn worst(self, other: Exit) -> Exit {
        if other.code() > self.code() {
            other
        } else {
            self
        }
    }
}

impl From<Exit> for std::process::ExitCode {
    fn from(e: Exit) -> Self {
        std::process::ExitCode::from(e.code())
    }
}

/// Pass/fail of one check, with reasons.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Verdict {
    /// What was checked, e.g. ``"closed-loop stability of `fl`"``.
    pub subject: String,
    /// Why it fails; empty when it passes. Each reason names the failing quantity.
    pub failures: Vec<String>,
    /// Non-fatal remarks (warnings) that do not change the outcome.
    pub notes: Vec<String>,
}

impl Verdict {
    /// A verdict on `subject` with no failure yet.
    pub fn new(subject: impl Into<String>) -> Self {
        Verdict {
            subject: subject.into(),
            failures: Vec::new(),
            notes: Vec::new(),
        }
    }

    /// Record a failure reason.
    pub fn fail(&mut self, reason: impl Into<String>) -> &mut Self {
        self.failures.push(reason.into());
        self
    }

    /// Record a failure reason when `ok` is false.
    pub fn require(&mut self, ok: bool, reason: impl FnOnce() -> String) -> &mut Self {
        if !ok {
            self.failures.push(reason());
        }
        self
    }

    /// Record a non-fatal note.
    pub fn note(&mut self, note: impl Into<String>) -> &mut Self {
        self.notes.push(note.into());
        self
    }

    /// Merge another verdict's failures and notes into this one, each prefixed by `prefix`
    /// (e.g. a controller's name) when it is not empty.
    pub fn absorb(&mut self, prefix: &str, other: &Verdict) -> &mut Self {
        let p = |s: &String| {
            if prefix.is_empty() {
                s.clone()
            } else {
                format!("{prefix}: {s}")
            }
        };
        self.failures.extend(other.failures.iter().map(p));
        self.notes.extend(other.notes.iter().map(p));
        self
    }

    /// True when no failure was recorded.
    pub fn pass(&self) -> bool {
        self.failures.is_empty()
    }

    /// [`Exit::Ok`] when it passes, [`Exit::Fail`] otherwise.
    pub fn exit(&self) -> Exit {
        if self.pass() {
            Exit::Ok
        } else {
            Exit::Fail
        }
    }

    /// The one-line summary: `verdict: PASS (subject)` or `verdict: FAIL (subject: n
    /// failures)`.
    pub fn line(&self) -> String {
        if self.pass() {
            format!("verdict: PASS ({})", self.subject)
        } else {
            let n = self.failures.len();
            format!(
                "verdict: FAIL ({}: {n} failure{})",
                self.subject,
                if n == 1 { "" } else { "s" }
            )
        }
    }

    /// `{"pass", "subject", "failures", "notes"}`.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({
            "pass": self.pass(),
            "subject": self.subject,
            "failures": self.failures,
            "notes": self.notes,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pass_fail_and_exit_codes() {
        let mut v = Verdict::new("thing");
        assert!(v.pass());
        assert_eq!(v.exit(), Exit::Ok);
        assert_eq!(v.line(), "verdict: PASS (thing)");
        v.require(true, || unreachable!());
        v.require(false, || "x too large".into());
        assert!(!v.pass());
        assert_eq!(v.exit().code(), 1);
        assert_eq!(v.line(), "verdict: FAIL (thing: 1 failure)");
        let j = v.to_json();
        assert_eq!(j["pass"], false);
        assert_eq!(j["failures"][0], "x too large");
        let mut all = Verdict::new("all");
        all.absorb("fl", &v).absorb("", &v);
        assert_eq!(all.failures, ["fl: x too large", "x too large"]);
        assert_eq!(Exit::Ok.worst(Exit::BadInput), Exit::BadInput);
        assert_eq!(Exit::Fail.worst(Exit::Ok), Exit::Fail);
        assert_eq!(Exit::BadInput.code(), 2);
    }
}
