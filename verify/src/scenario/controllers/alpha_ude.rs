//! The α-UDE's `[[controller]]` table (`type = "alpha_ude"`): `gains.<dof> = { k_p, k_d }`
//! and `filter.<dof> = { tau_d, alpha }` per controlled DOF (τ_d > 0, α ≠ 0);
//! `acceleration = "exact" | "previous_step" | "filtered"` (default `"exact"`), `tau_f`
//! (> 0) with `"filtered"` only; `"previous_step"` needs `controller_evaluation = "zoh"`;
//! `anti_windup = false | true | "achieved_force" | "conditional"` (default false; the exact
//! accelerometer only). The law is [`fathom_control::AlphaUde`].

use super::gains::{parse_gains, RawGains, RawPerDof};
use super::ControllerConfig;
use crate::scenario::{ControllerTable, Evaluation, PerDof, Positive, ScenarioError};
use fathom_control::{AccelRealization, AlphaFilter, AntiWindup, Controller, Structure, UdeConfig};
use schemars::JsonSchema;
use serde::Deserialize;
use toml::Spanned;

/// The `[[controller]]` table of an α-UDE as written.
#[derive(Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(
    description = "α-filter uncertainty and disturbance estimator (Eq. 18–24): FL plus the estimate of the lumped uncertainty through the filter G_f(s) = 1/(τ_d s + 1), weighted by α."
)]
pub(crate) struct RawUde {
    /// How η̈ is realised in the estimator: "exact" (default, the model's acceleration),
    /// "previous_step" (a sampled difference; needs controller_evaluation = "zoh") or
    /// "filtered" (dirty derivative with time constant `tau_f`).
    #[schemars(with = "Option<AccelerationName>")]
    acceleration: Option<Spanned<String>>,
    /// Time constant of the dirty derivative, s, > 0 (acceleration = "filtered" only), more
    /// than step/2 under zero-order hold (at least step/2.785 per RK4 stage): a shorter one
    /// is unstable as simulated.
    #[schemars(with = "Option<Positive>")]
    tau_f: Option<Spanned<f64>>,
    /// PD gains per controlled DOF (Eq. 30), one entry for each DOF in `controlled`.
    #[schemars(with = "PerDof<RawGains>")]
    gains: RawPerDof<RawGains>,
    /// The α-filter per controlled DOF (Eq. 31), one entry for each DOF in `controlled`.
    #[schemars(with = "PerDof<RawFilter>")]
    filter: Option<RawPerDof<RawFilter>>,
    /// Anti-windup: false / "off" (default, the paper's estimator), true /
    /// "achieved_force" (the estimator is driven by the achieved force B·T), "conditional"
    /// (its integral is held while a thruster saturates). Exact accelerometer only.
    #[schemars(with = "Option<AntiWindupSetting>")]
    anti_windup: Option<Spanned<toml::Value>>,
}

/// The α-filter of one DOF (Eq. 31).
#[derive(Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(rename = "AlphaFilter")]
struct RawFilter {
    /// Filter time constant τ_d, s, > 0: more than step/2 under zero-order hold (the
    /// estimator's state advances by forward Euler, stable for step/τ_d < 2), at least
    /// step/2.785 per RK4 stage (RK4's stability limit on the real axis).
    #[schemars(with = "Positive")]
    tau_d: Spanned<f64>,
    /// Weight α of the estimate, dimensionless, ≠ 0.
    #[schemars(with = "f64")]
    alpha: Spanned<f64>,
}

/// `acceleration`: one of these names.
#[derive(JsonSchema)]
#[serde(rename_all = "snake_case")]
#[allow(dead_code)]
enum AccelerationName {
    /// The model's acceleration at the current state and thrust.
    Exact,
    /// (ν_k − ν_{k−1})/h, the previous step's difference.
    PreviousStep,
    /// A dirty derivative s/(τ_f s + 1) of ν.
    Filtered,
}

/// `anti_windup`: a switch or a named variant.
#[derive(JsonSchema)]
#[serde(untagged)]
#[allow(dead_code)]
enum AntiWindupSetting {
    /// false = off, true = "achieved_force".
    Switch(bool),
    /// The variant by name.
    Mode(AntiWindupName),
}

/// The anti-windup variants by name.
#[derive(JsonSchema)]
#[serde(rename_all = "snake_case")]
#[allow(dead_code)]
enum AntiWindupName {
    /// The paper's estimator.
    Off,
    /// Driven by the achieved force B·T_achieved.
    AchievedForce,
    /// Integral held while saturated.
    Conditional,
}

/// The registry's parser: gains, α-filter and acceleration realisation.
pub fn parse(t: &ControllerTable<'_>) -> Result<Box<dyn ControllerConfig>, ScenarioError> {
    let raw: RawUde = t.deserialize()?;
    let gains = parse_gains(t, &raw.gains)?;
    let Some(fl) = &raw.filter else {
        return Err(t.err_here(
            "filter",
            "missing field `filter` (tau_d, alpha per controlled DOF)",
        ));
    };
    let filter = t.per_dof(fl, "filter", |p, f| {
        let tau_d = t.time_constant(&p.tau_d, &format!("{f}.tau_d"))?;
        let alpha = t.finite(&p.alpha, &format!("{f}.alpha"))?;
        if alpha == 0.0 {
            return Err(t.err(
                &p.alpha,
                &format!("{f}.alpha"),
                "alpha must be non-zero (the estimator divides by it)",
            ));
        }
        Ok(AlphaFilter { tau_d, alpha })
    })?;
    let acceleration = match (&raw.acceleration, &raw.tau_f) {
        (None, None) => AccelRealization::Exact,
        (Some(a), tf) => match (a.get_ref().as_str(), tf) {
            ("exact", None) => AccelRealization::Exact,
            ("previous_step", None) => AccelRealization::PreviousStep,
            ("filtered", Some(tf)) => AccelRealization::Filtered {
                tau_f: t.time_constant(tf, "tau_f")?,
            },
            ("filtered", None) => {
                return Err(t.err(a, "tau_f", "missing field `tau_f` for \"filtered\""))
            }
            ("exact" | "previous_step", Some(tf)) => {
                return Err(t.err(
                    tf,
                    "tau_f",
                    "`tau_f` applies to acceleration = \"filtered\" only",
                ))
            }
            (o, _) => {
                return Err(t.err(
                    a,
                    "acceleration",
                    format!("unknown acceleration realisation `{o}` (expected \"exact\", \"previous_step\" or \"filtered\")"),
                ))
            }
        },
        (None, Some(tf)) => {
            return Err(t.err(
                tf,
                "tau_f",
                "`tau_f` applies to acceleration = \"filtered\" only",
            ))
        }
    };
    if t.evaluation == Evaluation::PerStage && acceleration == AccelRealization::PreviousStep {
        let msg = "\"previous_step\" is a sampled realisation: use controller_evaluation = \"zoh\"";
        return Err(match &raw.acceleration {
            Some(a) => t.err(a, "acceleration", msg),
            None => t.err_here("acceleration", msg),
        });
    }
    let anti_windup = match &raw.anti_windup {
        None => AntiWindup::Off,
        Some(v) => {
            let aw = match v.get_ref() {
                toml::Value::Boolean(false) => AntiWindup::Off,
                toml::Value::Boolean(true) => AntiWindup::AchievedForce,
                toml::Value::String(s) if s == "off" => AntiWindup::Off,
                toml::Value::String(s) if s == "achieved_force" => AntiWindup::AchievedForce,
                toml::Value::String(s) if s == "conditional" => AntiWindup::Conditional,
                o => {
                    return Err(t.err(
                        v,
                        "anti_windup",
                        format!("unknown anti-windup `{o}` (expected true, false, \"achieved_force\", \"conditional\" or \"off\")"),
                    ))
                }
            };
            if aw != AntiWindup::Off && acceleration != AccelRealization::Exact {
                return Err(t.err(
                    v,
                    "anti_windup",
                    "anti-windup is implemented for acceleration = \"exact\" only",
                ));
            }
            aw
        }
    };
    Ok(Box::new(UdeConfig {
        gains,
        filter,
        acceleration,
        anti_windup,
    }))
}

impl ControllerConfig for UdeConfig {
    fn build(&self, name: &str, structure: Structure) -> Box<dyn Controller> {
        Box::new(UdeConfig::build(self, name, structure))
    }
}
