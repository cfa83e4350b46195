//! Plant-parameter uncertainty: which parameters are perturbed and by how much (groups with
//! their own ranges, W and B optionally correlated), a seeded generator, and the perturbed
//! plant model.
//!
//! **Groups** ([`Group`]) of the codegen's parameters (SNAME names): `added_mass` (`X_udot`,
//! `Z_wdot`, `M_qdot`, … every name ending in `dot`), `damping` (linear and quadratic
//! derivatives, `X_u`, `M_q`, `Z_ww`, …), `restoring` (W, B, r_g, r_b: `W`, `B`, `z_g`, …) and
//! `mass_inertia` (`m`, `I_yy`, …). A parameter of a group with range P % is multiplied by
//! 1 + (P/100)·u, u uniform on [−1, 1]. [`Uncertainty`]: one default range (`--uncertainty`)
//! for added mass, damping and restoring, 0 % for mass and inertia (the default study keeps
//! them), and per-group ranges (`--uncertainty-group damping=30`). A parameter whose range is
//! 0 % is not perturbed and draws nothing. With `correlate_weight_buoyancy` W and B share one
//! draw: B is multiplied by W's factor, so W − B scales by it instead of jumping by ±P % of W.
//!
//! The draws of one sample come in parameter order (codegen order: rigid body, restoring,
//! added mass, damping) from the sample's SplitMix64 stream (`sim`'s Monte Carlo).

use crate::model::{PlantError, VehicleModel};

/// A perturbed plant could not be built (a parameter the model does not have, a value it
/// refuses, no backend for the spec).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct UncertaintyError(pub String);

use codegen::Interpreter;
use model_spec::Model;
use serde::{Deserialize, Serialize};

/// A group of plant parameters that share one uncertainty range.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Group {
    /// SNAME added-mass derivatives (`X_udot`, …).
    AddedMass,
    /// Linear and quadratic damping derivatives (`X_u`, `Z_ww`, …).
    Damping,
    /// Weight, buoyancy and the centres of gravity and buoyancy (`W`, `B`, `z_g`, …).
    Restoring,
    /// Mass and rigid-body inertia about the body origin (`m`, `I_yy`, …).
    MassInertia,
}

impl Group {
    /// Every group, in the order the messages list them.
    pub const ALL: [Group; 4] = [
        Group::AddedMass,
        Group::Damping,
        Group::Restoring,
        Group::MassInertia,
    ];

    /// The group's name on the command line and in JSON.
    pub fn as_str(self) -> &'static str {
        match self {
            Group::AddedMass => "added_mass",
            Group::Damping => "damping",
            Group::Restoring => "restoring",
            Group::MassInertia => "mass_inertia",
        }
    }

    /// The group named `s`.
    pub fn from_name(s: &str) -> Option<Group> {
        Group::ALL.into_iter().find(|g| g.as_str() == s)
    }

    /// The group of codegen parameter `name` (see the module doc).
    pub fn of(name: &str) -> Group {
        if name == "m" || name.starts_with("I_") {
            Group::MassInertia
        } else if matches!(name, "W" | "B") || name.ends_with("_g") || name.ends_with("_b") {
            Group::Restoring
        } else if name.ends_with("dot") {
            Group::AddedMass
        } else {
            Group::Damping
        }
    }
}

/// What is uncertain, and by how much (± percent, uniform).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Uncertainty {
    /// The range of added mass, damping and restoring unless `groups` says otherwise, %.
    pub pct: f64,
    /// Per-group ranges that replace the default (mass and inertia: 0 % unless listed), %.
    pub groups: Vec<(Group, f64)>,
    /// W and B share one factor.
    pub correlate_weight_buoyancy: bool,
}

impl Uncertainty {
    /// ±`pct` % on added mass, damping and restoring; W and B independent (the default study).
    pub fn uniform(pct: f64) -> Self {
        Uncertainty {
            pct,
            groups: Vec::new(),
            correlate_weight_buoyancy: false,
        }
    }

    /// The range of `group`, %.
    pub fn pct_of(&self, group: Group) -> f64 {
        match self.groups.iter().find(|(g, _)| *g == group) {
            Some((_, p)) => *p,
            None if group == Group::MassInertia => 0.0,
            None => self.pct,
        }
    }

    /// Every range must be in [0, 100) %: a factor stays positive.
    pub fn validate(&self) -> Result<(), String> {
        let bad = |p: f64| !p.is_finite() || !(0.0..100.0).contains(&p);
        if bad(self.pct) {
            return Err(format!(
                "--uncertainty: {} is outside [0, 100) percent",
                crate::fmt::num(self.pct)
            ));
        }
        if let Some((g, p)) = self.groups.iter().find(|(_, p)| bad(*p)) {
            return Err(format!(
                "--uncertainty-group: {}={} is outside [0, 100) percent",
                g.as_str(),
                crate::fmt::num(*p)
            ));
        }
        Ok(())
    }

    /// "±10 %" or "±10 % (damping ±30 %, W and B correlated)".
    pub fn describe(&self) -> String {
        let pct = crate::fmt::num;
        let mut extra: Vec<String> = self
            .groups
            .iter()
            .map(|(g, p)| format!("{} ±{}%", g.as_str(), pct(*p)))
            .collect();
        if self.correlate_weight_buoyancy {
            extra.push("W and B correlated".into());
        }
        if extra.is_empty() {
            format!("±{}%", pct(self.pct))
        } else {
            format!("±{}% ({})", pct(self.pct), extra.join(", "))
        }
    }
}

/// One perturbed parameter: its nominal value, group, range and which of the sample's draws
/// its factor uses.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct UncertainParameter {
    /// SNAME name (`Z_wdot`, `W`, …).
    pub name: String,
    /// Its nominal value in the spec, SI units of the parameter.
    pub nominal: f64,
    /// The group whose range applies.
    pub group: Group,
    /// ± percent.
    pub pct: f64,
    /// Index of the sample's draw u this parameter's factor 1 + (pct/100)·u uses.
    pub draw: usize,
}

/// The perturbed parameters of `model` under `u`, in the codegen's parameter order (the
/// parameters with a 0 % range left out).
pub fn uncertain_parameters(model: &Model, u: &Uncertainty) -> Vec<UncertainParameter> {
    let mut g = codegen::Graph::new();
    let (_, ps) = codegen::vehicle::symbolic_data(&mut g, model);
    let mut out: Vec<UncertainParameter> = Vec::new();
    let mut draws = 0;
    for p in ps.params {
        let group = Group::of(&p.name);
        let pct = u.pct_of(group);
        if pct == 0.0 {
            continue;
        }
        let shared = if u.correlate_weight_buoyancy && p.name == "B" {
            out.iter().find(|q| q.name == "W").map(|q| q.draw)
        } else {
            None
        };
        let draw = shared.unwrap_or_else(|| {
            draws += 1;
            draws - 1
        });
        out.push(UncertainParameter {
            name: p.name,
            nominal: p.nominal,
            group,
            pct,
            draw,
        });
    }
    out
}

/// The number of draws a sample of `params` takes.
pub fn draws(params: &[UncertainParameter]) -> usize {
    params.iter().map(|p| p.draw + 1).max().unwrap_or(0)
}

/// SplitMix64 (Steele, Lea & Flood 2014): a small, well-tested 64-bit generator.
#[derive(Clone, Debug)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator whose state is `seed`.
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }
    /// The next output: state += γ (0x9E3779B97F4A7C15), then the mix function of the state.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform on [−1, 1] (53-bit resolution).
    pub fn uniform_pm1(&mut self) -> f64 {
        let u = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        2.0 * u - 1.0
    }
}

/// The plant with `overrides` (SNAME names). When `compiled` (any backend but the
/// interpreter): the compiled model of the spec when the spec was compiled in with runtime
/// parameters (any spec listed in `generated/build.rs`), else the JIT plant (compiled once
/// per process, shared by every sample), parameters set by name
/// ([`crate::model::Plant::set_params_by_name`]); otherwise, or when the JIT is unavailable,
/// the interpreter built with them.
pub fn perturbed_plant(
    model: &Model,
    compiled: bool,
    overrides: &[(String, f64)],
) -> Result<Box<dyn VehicleModel>, UncertaintyError> {
    let o: Vec<(&str, f64)> = overrides.iter().map(|(n, v)| (n.as_str(), *v)).collect();
    if compiled {
        let native = match crate::backend::compiled_for(model) {
            Some(plant) => Some(plant),
            None => crate::backend::jitted(model).ok(),
        };
        if let Some(mut plant) = native {
            match plant.set_params_by_name(&o) {
                Ok(()) => return Ok(plant),
                // A baked module cannot change its parameters: interpret instead.
                Err(PlantError::ParametersBaked) => {}
                Err(e) => return Err(parameter_error(plant.as_ref(), &o, e)),
            }
        }
    }
    Interpreter::with_params(model, &o)
        .map(|m| Box::new(m) as Box<dyn VehicleModel>)
        .map_err(|e| UncertaintyError(e.to_string()))
}

/// The error of setting `values` on `plant`, naming the offending parameter.
fn parameter_error(
    plant: &dyn VehicleModel,
    values: &[(&str, f64)],
    e: PlantError,
) -> UncertaintyError {
    let culprit = values
        .iter()
        .find(|(n, v)| plant.param_index(n).is_none() || !v.is_finite());
    match culprit {
        Some((name, v)) if plant.param_index(name).is_some() => UncertaintyError(format!(
            "parameter `{name}` of `{}` is not finite ({v})",
            plant.name()
        )),
        Some((name, _)) => UncertaintyError(format!(
            "the model `{}` has no parameter `{name}`",
            plant.name()
        )),
        None => UncertaintyError(format!("setting parameters of `{}`: {e}", plant.name())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix64_reference_values() {
        // Vigna's reference splitmix64.c, seed 0.
        let mut r = SplitMix64::new(0);
        assert_eq!(r.next_u64(), 0xE220_A839_7B1D_CDAF);
        assert_eq!(r.next_u64(), 0x6E78_9E6A_A1B9_65F4);
        let mut r = SplitMix64::new(7);
        for _ in 0..1000 {
            let u = r.uniform_pm1();
            assert!((-1.0..1.0).contains(&u));
        }
    }

    #[test]
    fn groups_by_name() {
        assert_eq!(Group::of("m"), Group::MassInertia);
        assert_eq!(Group::of("I_yy"), Group::MassInertia);
        assert_eq!(Group::of("W"), Group::Restoring);
        assert_eq!(Group::of("z_g"), Group::Restoring);
        assert_eq!(Group::of("x_b"), Group::Restoring);
        assert_eq!(Group::of("Z_wdot"), Group::AddedMass);
        assert_eq!(Group::of("M_q"), Group::Damping);
        assert_eq!(Group::of("Z_ww"), Group::Damping);
        for g in Group::ALL {
            assert_eq!(Group::from_name(g.as_str()), Some(g));
        }
    }

    #[test]
    fn testbed_params_by_name() {
        let spec =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/testbed_auv.toml");
        let model = model_spec::load(&spec).unwrap();
        let p = perturbed_plant(
            &model,
            true,
            &[("Z_wdot".into(), -90.0), ("W".into(), 700.0)],
        )
        .unwrap();
        let get = |name: &str| p.param(p.param_index(name).unwrap());
        assert_eq!(get("Z_wdot"), -90.0);
        assert_eq!(get("W"), 700.0);
        assert_eq!(get("B"), generated::testbed_auv::Params::NOMINAL.B);
        assert!(perturbed_plant(&model, true, &[("Y_v".into(), 1.0)]).is_err());
    }
}
