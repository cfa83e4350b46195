//! Example: a controller of your own, verified by Fathom without forking it.
//!
//! [`PolePlacement`] is pole placement with integral action on Fathom's exact partial feedback
//! linearization. Per controlled DOF i, with the error e = η_d − η and its integral ξ
//! (ξ̇ = e), it commands the acceleration
//!
//! ```text
//! a_i = η̈_d + k_d ė + k_p e + k_i ξ
//! ```
//!
//! which the PFL realizes exactly, so the error obeys ë + k_d ė + k_p e + k_i ξ = 0 (without
//! disturbance): the characteristic polynomial s³ + k_d s² + k_p s + k_i. Given three real
//! poles p₁, p₂, p₃ < 0 (1/s) the gains are the coefficients of (s − p₁)(s − p₂)(s − p₃):
//! k_d = −(p₁ + p₂ + p₃) (1/s), k_p = p₁p₂ + p₁p₃ + p₂p₃ (1/s²), k_i = −p₁p₂p₃ (1/s³). The law
//! declares those poles ([`ControllerInfo::designed_poles`]), and Fathom's stability check
//! compares the closed loop's eigenvalues with them.
//!
//! All a law has to write: its metadata ([`ControllerInfo`]) and its evaluation over any
//! scalar ([`ControlLaw::evaluate`]), which Fathom runs on `f64` to simulate and on dual numbers
//! to linearize, so the Jacobian it judges is the derivative of what it simulates.

#![deny(missing_docs)]

use verify::control::{
    ControlError, ControlLaw, ControllerInfo, DesignModel, DesignedPole, Eigenvalues, LawInput,
    LawOutput, ModeKind, Scalar, Structure, MAX_DOF,
};

/// Pole placement with integral action (module doc), one triple of real poles per
/// controlled DOF.
#[derive(Clone, Debug)]
pub struct PolePlacement {
    name: String,
    structure: Structure,
    /// The designed poles per controlled DOF (structure order), 1/s.
    poles: Vec<[f64; 3]>,
    /// (k_d, k_p, k_i) per controlled DOF.
    gains: Vec<(f64, f64, f64)>,
}

impl PolePlacement {
    /// The law on `structure` (the one Fathom hands to the builder) with `poles[i]` for the
    /// i-th controlled DOF. Errors unless there is one triple per controlled DOF, each pole
    /// finite and negative.
    pub fn new(name: &str, structure: Structure, poles: &[[f64; 3]]) -> Result<Self, String> {
        if poles.len() != structure.n_controlled() {
            return Err(format!(
                "{} pole triples for {} controlled DOFs",
                poles.len(),
                structure.n_controlled()
            ));
        }
        if poles.iter().flatten().any(|p| !(p.is_finite() && *p < 0.0)) {
            return Err("every pole must be finite and negative (1/s)".into());
        }
        let gains = poles
            .iter()
            .map(|&[p1, p2, p3]| {
                (
                    -(p1 + p2 + p3),
                    p1 * p2 + p1 * p3 + p2 * p3,
                    -(p1 * p2 * p3),
                )
            })
            .collect();
        Ok(PolePlacement {
            name: name.into(),
            structure,
            poles: poles.to_vec(),
            gains,
        })
    }

    /// (k_d, k_p, k_i) of the i-th controlled DOF (1/s, 1/s², 1/s³).
    pub fn gains(&self, i: usize) -> (f64, f64, f64) {
        self.gains[i]
    }
}

impl ControllerInfo for PolePlacement {
    fn name(&self) -> &str {
        &self.name
    }
    fn structure(&self) -> &Structure {
        &self.structure
    }
    /// ξ per controlled DOF.
    fn n_states(&self) -> usize {
        self.structure.n_controlled()
    }
    fn state_names(&self, dof_names: &[String]) -> Vec<String> {
        verify::control::controlled_state_names("xi", &self.structure, dof_names)
    }
    /// ξ(0) = 0.
    fn init(&self, _eta_dot0: &[f64], z: &mut [f64], _mem: &mut [f64]) {
        z.iter_mut().for_each(|v| *v = 0.0);
    }
    /// p₁, p₂, p₃ of each controlled DOF.
    fn designed_poles(
        &self,
        dof_names: &[String],
        _: &DesignModel,
        _: Eigenvalues<'_>,
    ) -> Vec<DesignedPole> {
        let mut out = Vec::new();
        for (i, &c) in self.structure.controlled.iter().enumerate() {
            for &p in &self.poles[i] {
                out.push(DesignedPole {
                    re: p,
                    im: 0.0,
                    kind: ModeKind::Designed,
                    dof: dof_names[c].clone(),
                });
            }
        }
        out
    }
}

impl ControlLaw for PolePlacement {
    fn evaluate<S: Scalar>(
        &self,
        inp: &LawInput<'_, S>,
        z: &[S],
        _mem: &[S],
        _continuous: bool,
        out: &mut LawOutput<S>,
    ) -> Result<(), ControlError> {
        let nc = self.structure.n_controlled();
        let mut a_c = [S::zero(); MAX_DOF];
        out.zdot = [S::zero(); 2 * MAX_DOF];
        out.u = [S::zero(); MAX_DOF];
        out.d_hat = [S::zero(); MAX_DOF];
        for (i, &c) in self.structure.controlled.iter().enumerate() {
            let (k_d, k_p, k_i) = self.gains[i];
            let e = inp.eta_d[c] - inp.eta[c];
            let e_dot = inp.eta_d_dot[c] - inp.eta_dot[c];
            a_c[i] = inp.eta_d_ddot[c] + e_dot * k_d + e * k_p + z[i] * k_i;
            out.u[i] = a_c[i];
            out.zdot[i] = e;
        }
        out.realize_acceleration(&self.structure, &inp.terms, &a_c[..nc])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::{Path, PathBuf};
    use verify::stability::{
        analyse_law_loops, ideal_actuator_model, Criteria, Criterion, OperatingPoint,
    };

    fn root() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
    }

    /// On the lagged testbed (T_m = 0.1 s on every thruster) the law passes on its design
    /// loop, and a broken implementation (pitch k_p 20 % off the declared poles) fails there,
    /// as "does not reproduce the design" on pitch, although both real loops are stable.
    #[test]
    fn on_a_lagged_vehicle_a_broken_implementation_still_fails_the_design() {
        let spec = model_spec::load(&root().join("specs/testbed_auv_lag.toml")).unwrap();
        let model = verify::model_on(&spec, None).unwrap();
        let ideal = ideal_actuator_model(&spec, true).unwrap();
        let sc = verify::scenario::load(&root().join("scenarios/paper_lag.toml")).unwrap();
        let setup = verify::sim::Setup::new(model.as_ref(), &sc).unwrap();
        let at = OperatingPoint::at_start(&setup);
        let poles = [[-0.5, -1.0, -2.0], [-0.6, -1.0, -1.5]];
        let check = |broken: bool| {
            let make = |st: Structure| -> Box<dyn verify::control::Controller> {
                let mut law = PolePlacement::new("pp", st, &poles).unwrap();
                if broken {
                    law.gains[1].1 *= 1.2;
                }
                Box::new(law)
            };
            analyse_law_loops(
                model.as_ref(),
                model.as_ref(),
                ideal.as_deref(),
                &sc,
                &at,
                &Criteria::default(),
                &make,
            )
            .unwrap()
        };
        let good = check(false);
        let d = good
            .design
            .as_ref()
            .expect("a lagged plant has a design loop");
        assert!(
            d.analysis.pass && good.analysis.pass,
            "{:?}",
            d.analysis.failures
        );
        assert!(
            !good.analysis.matches_design,
            "the lag moves the real loop's poles"
        );
        let bad = check(true);
        let d = bad.design.as_ref().unwrap();
        assert!(bad.analysis.stable && !d.analysis.matches_design);
        assert!(
            d.analysis
                .failures
                .iter()
                .all(|f| f.criterion == Criterion::Design && f.dof.contains("pitch")),
            "{:?}",
            d.analysis.failures
        );
        assert!(!d.analysis.failures.is_empty());
    }
}
