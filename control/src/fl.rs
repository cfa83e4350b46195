//! Feedback linearization (Eq. 15–16): τ = Λ + M_θ a with a_C = U (and a_F from the
//! uncontrolled rows, see [`super::pfl`]). For the nominal model without disturbance the error
//! dynamics are η̃̈ + k_d η̃̇ + k_p η̃ = 0 (Eq. 17); with a disturbance,
//! η̃̈ + k_d η̃̇ + k_p η̃ = −d_acc, d_acc = (J M⁻¹ d)_C, hence the steady offset
//! η̃_ss = −d_acc/k_p under a constant d.

use crate::design::DesignModel;
use crate::gains::Gains;
use crate::law::{ControlError, ControlLaw, ControllerInfo, Eigenvalues, LawInput, LawOutput};
use crate::pfl::{commanded_acceleration, Pfl, Structure, MAX_DOF};
use crate::poles::{pd_roots, DesignedPole};
use crate::scalar::{Lu, Scalar};
use alloc::string::String;
use alloc::vec::Vec;

/// The FL controller's scenario configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct FlConfig {
    /// Gains per controlled DOF, in the scenario's `controlled` order.
    pub gains: Vec<Gains>,
}

impl FlConfig {
    /// The FL controller this configuration describes, labelled `name`, on a model's PFL
    /// structure.
    pub fn build(&self, name: &str, structure: Structure) -> FeedbackLinearization {
        FeedbackLinearization::new(
            name.into(),
            structure,
            self.gains.iter().map(|g| g.k_p).collect(),
            self.gains.iter().map(|g| g.k_d).collect(),
        )
    }
}

/// The FL controller.
#[derive(Clone, Debug)]
pub struct FeedbackLinearization {
    /// The scenario name of this controller.
    pub name: String,
    /// The PFL structure it is designed on (controlled and free DOFs, coupling K).
    pub structure: Structure,
    /// k_p, k_d per controlled DOF (scenario order).
    pub k_p: Vec<f64>,
    /// (k_p in 1/s², k_d in 1/s; closed loop s² + k_d s + k_p, Eq. 17.)
    pub k_d: Vec<f64>,
}

impl FeedbackLinearization {
    /// FL with gains `k_p`, `k_d` per controlled DOF of `structure` (scenario order); the law
    /// U = η̈_d + k_d (η̇_d − η̇) + k_p (η_d − η) per controlled DOF (Eq. 15–16).
    pub fn new(name: String, structure: Structure, k_p: Vec<f64>, k_d: Vec<f64>) -> Self {
        FeedbackLinearization {
            name,
            structure,
            k_p,
            k_d,
        }
    }

    /// The law over any scalar type (no controller state), into a new output.
    pub fn evaluate_generic<S: Scalar>(
        &self,
        inp: &LawInput<'_, S>,
    ) -> Result<LawOutput<S>, ControlError> {
        let mut out = LawOutput::zero();
        self.evaluate_into(inp, &mut out)?;
        Ok(out)
    }

    /// The law into `out` ([`ControlLaw::evaluate`]): U of Eq. 16, realized exactly (a_C = U).
    fn evaluate_into<S: Scalar>(
        &self,
        inp: &LawInput<'_, S>,
        out: &mut LawOutput<S>,
    ) -> Result<(), ControlError> {
        out.u = commanded_acceleration(
            &self.structure,
            inp.eta,
            inp.eta_dot,
            inp.eta_d,
            inp.eta_d_dot,
            inp.eta_d_ddot,
            &self.k_p,
            &self.k_d,
        );
        let mut lhs = Lu::new();
        let pfl = Pfl::new(&self.structure, &inp.terms, &mut lhs)
            .ok_or(ControlError::SingularUncontrolled)?;
        let nc = self.structure.n_controlled();
        let u = out.u;
        out.realize(&pfl, &u[..nc]);
        out.d_hat = [S::zero(); MAX_DOF];
        out.zdot = [S::zero(); 2 * MAX_DOF];
        Ok(())
    }
}

impl ControllerInfo for FeedbackLinearization {
    fn name(&self) -> &str {
        &self.name
    }
    fn structure(&self) -> &Structure {
        &self.structure
    }
    /// The roots of s² + k_d s + k_p per controlled DOF (Eq. 17).
    fn designed_poles(
        &self,
        dof_names: &[String],
        _design: &DesignModel,
        _eigenvalues: Eigenvalues<'_>,
    ) -> Vec<DesignedPole> {
        let mut out = Vec::new();
        for (i, &c) in self.structure.controlled.iter().enumerate() {
            let roots = pd_roots(self.k_p[i], self.k_d[i]);
            out.extend(DesignedPole::designed(&dof_names[c], roots));
        }
        out
    }
}

impl ControlLaw for FeedbackLinearization {
    fn evaluate<S: Scalar>(
        &self,
        inp: &LawInput<'_, S>,
        _z: &[S],
        _mem: &[S],
        _continuous: bool,
        out: &mut LawOutput<S>,
    ) -> Result<(), ControlError> {
        self.evaluate_into(inp, out)
    }
}
