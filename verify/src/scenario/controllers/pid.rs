//! The PID family's `[[controller]]` tables: `type = "pid"`, `"pd_restoring"` and
//! `"nonlinear_pid"`. `gains.<dof> = { k_p, k_i, k_d }` per controlled DOF (force-level:
//! N/m, N/(m·s), N·s/m or N·m/rad, …; `k_i` optional, default 0, and refused by
//! `pd_restoring`), `derivative_filter` (T_f, s, > 0; optional) and `anti_windup` (conditional
//! integration, default true; not for `pd_restoring`, which does not integrate) and `frame`
//! (`"earth"`, default, or `"body"`: the error rotated into the body frame). The law is
//! [`fathom_control::Pid`].

use super::gains::RawPerDof;
use super::ControllerConfig;
use crate::scenario::{ControllerTable, PerDof, Positive, ScenarioError};
use fathom_control::{Controller, Feedforward, Frame, PidConfig, PidGains, Structure};
use schemars::JsonSchema;
use serde::Deserialize;
use toml::Spanned;

/// The `[[controller]]` table of a PID or a nonlinear PID as written.
#[derive(Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(
    description = "PID per DOF on the error η_d − η: τ_C = f + k_p η̃ + k_i ∫η̃ + k_d (η̇_d − η̇) (f = 0 for `pid`, the model's Λ_C for `nonlinear_pid`); designed poles: the roots of s (m s² + (d + k_d) s + k + k_p) + k_i on each DOF of the vehicle linearized at the trim."
)]
pub(crate) struct RawPid {
    /// Force-level gains per controlled DOF, one entry for each DOF in `controlled`.
    #[schemars(with = "PerDof<RawPidGains>")]
    gains: RawPerDof<RawPidGains>,
    /// Time constant of the first-order filter on the measured rate, s (> 0; default none).
    #[schemars(with = "Option<Positive>")]
    derivative_filter: Option<Spanned<f64>>,
    /// Conditional-integration anti-windup: the integral of an axis is held while its
    /// thrusters fall short of the demand in the direction it would wind (default true).
    anti_windup: Option<bool>,
    /// The frame of the error and rates: "earth" (default; η_d − η and η̇) or "body"
    /// (J(η)⁻¹ (η_d − η) and ν).
    #[schemars(with = "Option<FrameName>")]
    frame: Option<Spanned<String>>,
}

/// The `[[controller]]` table of a PD with restoring compensation as written.
#[derive(Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(
    description = "PD with restoring (gravity and buoyancy) compensation: τ_C = g_C(η) + k_p η̃ + k_d (η̇_d − η̇); designed poles: the roots of m s² + (d + k_d) s + (k − ∂g/∂η) + k_p on each DOF of the vehicle linearized at the trim."
)]
pub(crate) struct RawPdRestoring {
    /// Force-level gains per controlled DOF (`k_p`, `k_d`), one entry for each DOF in
    /// `controlled`.
    #[schemars(with = "PerDof<RawPdGains>")]
    gains: RawPerDof<RawPidGains>,
    /// Time constant of the first-order filter on the measured rate, s (> 0; default none).
    #[schemars(with = "Option<Positive>")]
    derivative_filter: Option<Spanned<f64>>,
    /// The frame of the error and rates: "earth" (default) or "body".
    #[schemars(with = "Option<FrameName>")]
    frame: Option<Spanned<String>>,
}

/// `frame`: one of these names.
#[derive(JsonSchema)]
#[serde(rename_all = "snake_case")]
#[allow(dead_code)]
enum FrameName {
    /// η_d − η and η̇: earth-fixed positions and Euler angles.
    Earth,
    /// J(η)⁻¹ (η_d − η) and ν: the error rotated into the body frame.
    Body,
}

/// The PID gains of one DOF as written.
#[derive(Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(rename = "PidGains")]
pub(crate) struct RawPidGains {
    /// Proportional gain, N/m or N·m/rad.
    #[schemars(with = "f64")]
    k_p: Spanned<f64>,
    /// Integral gain, N/(m·s) or N·m/(rad·s) (default 0: no integrator on this DOF).
    #[schemars(with = "Option<f64>")]
    k_i: Option<Spanned<f64>>,
    /// Derivative gain, N·s/m or N·m·s/rad.
    #[schemars(with = "f64")]
    k_d: Spanned<f64>,
}

/// The PD gains of one DOF (the schema of `pd_restoring`; no `k_i`).
#[derive(JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(rename = "PdGains")]
#[allow(dead_code)]
struct RawPdGains {
    /// Proportional gain, N/m or N·m/rad.
    k_p: f64,
    /// Derivative gain, N·s/m or N·m·s/rad.
    k_d: f64,
}

/// Gains per controlled DOF; `integral`: whether `k_i` may be given.
fn gains(
    t: &ControllerTable<'_>,
    raw: &RawPerDof<RawPidGains>,
    integral: bool,
) -> Result<Vec<PidGains>, ScenarioError> {
    t.per_dof(raw, "gains", |g, f| {
        let k_i = match &g.k_i {
            Some(k) if !integral => {
                return Err(t.err(
                    k,
                    &format!("{f}.k_i"),
                    "a PD with restoring compensation has no integral gain (use type = \"pid\" or \"nonlinear_pid\")",
                ))
            }
            Some(k) => t.finite(k, &format!("{f}.k_i"))?,
            None => 0.0,
        };
        Ok(PidGains {
            k_p: t.finite(&g.k_p, &format!("{f}.k_p"))?,
            k_i,
            k_d: t.finite(&g.k_d, &format!("{f}.k_d"))?,
        })
    })
}

fn filter(t: &ControllerTable<'_>, v: &Option<Spanned<f64>>) -> Result<Option<f64>, ScenarioError> {
    v.as_ref()
        .map(|v| t.time_constant(v, "derivative_filter"))
        .transpose()
}

fn frame(t: &ControllerTable<'_>, v: &Option<Spanned<String>>) -> Result<Frame, ScenarioError> {
    match v {
        None => Ok(Frame::Earth),
        Some(s) => match s.get_ref().as_str() {
            "earth" => Ok(Frame::Earth),
            "body" => Ok(Frame::Body),
            other => Err(t.err(
                s,
                "frame",
                format!("unknown frame `{other}` (expected \"earth\" or \"body\")"),
            )),
        },
    }
}

fn pid_with(
    t: &ControllerTable<'_>,
    feedforward: Feedforward,
) -> Result<Box<dyn ControllerConfig>, ScenarioError> {
    let raw: RawPid = t.deserialize()?;
    Ok(Box::new(PidConfig {
        gains: gains(t, &raw.gains, true)?,
        derivative_filter: filter(t, &raw.derivative_filter)?,
        anti_windup: raw.anti_windup.unwrap_or(true),
        feedforward,
        frame: frame(t, &raw.frame)?,
    }))
}

/// The registry's parser of `type = "pid"`.
pub fn parse_pid(t: &ControllerTable<'_>) -> Result<Box<dyn ControllerConfig>, ScenarioError> {
    pid_with(t, Feedforward::None)
}

/// The registry's parser of `type = "nonlinear_pid"`.
pub fn parse_nonlinear_pid(
    t: &ControllerTable<'_>,
) -> Result<Box<dyn ControllerConfig>, ScenarioError> {
    pid_with(t, Feedforward::Model)
}

/// The registry's parser of `type = "pd_restoring"`.
pub fn parse_pd_restoring(
    t: &ControllerTable<'_>,
) -> Result<Box<dyn ControllerConfig>, ScenarioError> {
    let raw: RawPdRestoring = t.deserialize()?;
    Ok(Box::new(PidConfig {
        gains: gains(t, &raw.gains, false)?,
        derivative_filter: filter(t, &raw.derivative_filter)?,
        anti_windup: false,
        feedforward: Feedforward::Restoring,
        frame: frame(t, &raw.frame)?,
    }))
}

impl ControllerConfig for PidConfig {
    fn build(&self, name: &str, structure: Structure) -> Box<dyn Controller> {
        Box::new(PidConfig::build(self, name, structure))
    }
}
