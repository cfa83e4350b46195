//! Plant-parameter uncertainty: which parameters are perturbed, a seeded sampler, and the
//! perturbed plant model.
//!
//! Perturbed: the non-zero added-mass, linear and quadratic damping derivatives (SNAME names,
//! `Z_wdot`, `M_q`, `Z_ww`, …) and the restoring terms W, B, r_g, r_b (`W`, `B`, `z_g`, …);
//! mass and rigid-body inertia are kept. Each is multiplied by 1 + (PCT/100)·u, u uniform on
//! [−1, 1] (SplitMix64 stream seeded by the user's seed; deterministic across platforms).

use super::StabilityError;
use crate::model::{PlantError, VehicleModel};
use codegen::interp::Interpreter;
use model_spec::Model;

/// (name, nominal) of the perturbed parameters of `model`, in the codegen's parameter order.
pub fn uncertain_parameters(model: &Model) -> Vec<(String, f64)> {
    let mut g = codegen::expr::Graph::new();
    let (_, ps) = codegen::vehicle::params::symbolic_data(&mut g, model);
    ps.params
        .into_iter()
        .filter(|p| p.name != "m" && !p.name.starts_with("I_"))
        .map(|p| (p.name, p.nominal))
        .collect()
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

/// `n` samples of perturbed parameter values (±`pct` %), sample k drawn from the stream
/// seeded with `seed` after the k−1 earlier ones.
pub fn sample_parameters(
    params: &[(String, f64)],
    pct: f64,
    n: usize,
    seed: u64,
) -> Vec<Vec<(String, f64)>> {
    let mut rng = SplitMix64::new(seed);
    (0..n)
        .map(|_| {
            params
                .iter()
                .map(|(name, v)| (name.clone(), v * (1.0 + pct / 100.0 * rng.uniform_pm1())))
                .collect()
        })
        .collect()
}

/// The plant with `overrides` (SNAME names): the compiled model of the spec when `compiled`
/// and the spec was compiled in with runtime parameters (any spec listed in
/// `generated/build.rs`), parameters set by name ([`crate::model::Plant::set_params_by_name`]);
/// otherwise the interpreter built with them.
pub fn perturbed_plant(
    model: &Model,
    compiled: bool,
    overrides: &[(String, f64)],
) -> Result<Box<dyn VehicleModel>, StabilityError> {
    let o: Vec<(&str, f64)> = overrides.iter().map(|(n, v)| (n.as_str(), *v)).collect();
    if compiled {
        if let Some(mut plant) = crate::backend::compiled_for(model) {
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
        .map_err(|e| StabilityError::Input(e.to_string()))
}

/// The error of setting `values` on `plant`, naming the offending parameter.
fn parameter_error(
    plant: &dyn VehicleModel,
    values: &[(&str, f64)],
    e: PlantError,
) -> StabilityError {
    let culprit = values
        .iter()
        .find(|(n, v)| plant.param_index(n).is_none() || !v.is_finite());
    match culprit {
        Some((name, v)) if plant.param_index(name).is_some() => StabilityError::Input(format!(
            "parameter `{name}` of `{}` is not finite ({v})",
            plant.name()
        )),
        Some((name, _)) => StabilityError::Input(format!(
            "the model `{}` has no parameter `{name}`",
            plant.name()
        )),
        None => StabilityError::Input(format!("setting parameters of `{}`: {e}", plant.name())),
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
