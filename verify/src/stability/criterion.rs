//! The words of a stability verdict, one meaning each, the same in the nominal check, the
//! sweep and the Monte Carlo (docs/guide/verdicts.md):
//!
//! | criterion | word in a report | holds when |
//! |---|---|---|
//! | [`Criterion::Stable`] | stable | every judged mode has Re λ < 0 (sampled loop: \|z\| < 1) |
//! | [`Criterion::Margin`] | meets margin σ | every controlled mode has Re λ < −σ (`--margin`) and every other judged mode Re λ < −σ_u (`--margin-uncontrolled`); sampled: \|z\| < exp(−σ dt) |
//! | [`Criterion::Design`] | reproduces the design | on the design loop (the law, its allocation, ideal actuators, no disturbance) every controlled mode is within the tolerance of its designed pole |
//! | [`Criterion::Shift`] | within the shift bound | on the real loop every controlled mode is within `--max-shift` of its designed pole (judged only when asked for) |
//!
//! "Stable" never includes a margin: a loop whose slowest mode is at −0.2 1/s is stable and
//! misses a margin of 0.3. Every [`Failure`] names its criterion, the DOF and the mode.

use super::spectrum::ModeKind;
use serde::Serialize;

/// What a failure line says failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Criterion {
    /// Re λ < 0 (|z| < 1 for the sampled loop).
    Stable,
    /// Re λ < −σ (|z| < exp(−σ dt)).
    Margin,
    /// The design loop's controlled modes at their designed poles.
    Design,
    /// The real loop's controlled modes within `--max-shift` of their designed poles.
    Shift,
}

impl Criterion {
    /// The failure's words: `not stable`, `misses the margin`, `does not reproduce the
    /// design`, `shifted beyond the bound`.
    pub fn failed(self) -> &'static str {
        match self {
            Criterion::Stable => "not stable",
            Criterion::Margin => "misses the margin",
            Criterion::Design => "does not reproduce the design",
            Criterion::Shift => "shifted beyond the bound",
        }
    }
}

/// One failed criterion of one mode (or repeated root) of a closed loop.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Failure {
    /// The criterion that failed.
    pub criterion: Criterion,
    /// The DOF (or DOFs, `heave+pitch`, of a repeated root; a speed state `n_<thruster>` for
    /// an actuator mode).
    pub dof: String,
    /// The mode's kind (`designed`, `filter`, `actuator`, `uncontrolled`).
    #[serde(serialize_with = "super::spectrum::kind_name")]
    pub mode: ModeKind,
    /// Judged on the sampled loop's one-step map (`--discrete`), not on A.
    pub sampled: bool,
    /// How far beyond its limit the quantity is, in its own unit (Re λ + σ in 1/s, |z| − bound,
    /// or the match error less its tolerance): the worst failure of a case is the one with
    /// the largest excess.
    pub excess: f64,
    /// The whole line: the mode, the criterion's words and the numbers.
    pub message: String,
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}
