//! Model-based sliding-mode control with a boundary layer, on the exact partial feedback
//! linearization (as [`crate::FeedbackLinearization`]).
//!
//! Per controlled DOF c (scenario order i), with η̃ = η_d − η, the sliding variable
//! s_i = η̃̇_c + λ_i η̃_c and the commanded acceleration
//!
//!   a_C,i = η̈_d,c + λ_i η̃̇_c + k_i sat(s_i/φ_i),   sat(x) = max(−1, min(1, x)),
//!
//! realized as τ = Λ + M_θ a. For the nominal model η̈_C = a_C, so ṡ_i = −k_i sat(s_i/φ_i):
//! outside the boundary layer |s_i| ≥ φ_i the state reaches it at the rate k_i (a matched
//! disturbance of acceleration below k_i cannot stop it); inside, the law is linear and
//! differentiable, ṡ_i = −(k_i/φ_i) s_i, and on s_i = 0 the error decays as η̃̇ = −λ η̃.
//!
//! # Designed error dynamics
//!
//! Inside the layer (where the trim lies, s = 0, so the exact linearization sees this law):
//! η̃̈ + (λ + k/φ) η̃̇ + (λ k/φ) η̃ = 0, with the roots −λ_i and −k_i/φ_i
//! ([`crate::ModeKind::Designed`]). Units: λ in 1/s, k in m/s² or rad/s², φ in m/s or rad/s.

use crate::design::DesignModel;
use crate::law::{ControlError, ControlLaw, ControllerInfo, Eigenvalues, LawInput, LawOutput};
use crate::pfl::{Pfl, Structure, MAX_DOF};
use crate::poles::DesignedPole;
use crate::scalar::{Lu, Scalar};
use alloc::string::String;
use alloc::vec::Vec;

/// The sliding surface and switching gain of one controlled DOF.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlidingGains {
    /// λ, 1/s (> 0): the slope of the surface s = η̃̇ + λ η̃.
    pub lambda: f64,
    /// k, m/s² or rad/s² (> 0): the switching gain.
    pub k: f64,
    /// φ, m/s or rad/s (> 0): the boundary layer's half width.
    pub phi: f64,
}

/// The sliding-mode controller's scenario configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct SmcConfig {
    /// Per controlled DOF, in the scenario's `controlled` order.
    pub gains: Vec<SlidingGains>,
}

impl SmcConfig {
    /// The law this configuration describes, labelled `name`, on a model's structure.
    pub fn build(&self, name: &str, structure: Structure) -> SlidingMode {
        SlidingMode {
            name: name.into(),
            structure,
            gains: self.gains.clone(),
        }
    }
}

/// The sliding-mode law (module doc).
#[derive(Clone, Debug)]
pub struct SlidingMode {
    /// The scenario name.
    pub name: String,
    /// The structure it is designed on.
    pub structure: Structure,
    /// Per controlled DOF.
    pub gains: Vec<SlidingGains>,
}

impl ControllerInfo for SlidingMode {
    fn name(&self) -> &str {
        &self.name
    }
    fn structure(&self) -> &Structure {
        &self.structure
    }
    /// −λ and −k/φ per controlled DOF (module doc).
    fn designed_poles(
        &self,
        dof_names: &[String],
        _design: &DesignModel,
        _eigenvalues: Eigenvalues<'_>,
    ) -> Vec<DesignedPole> {
        let mut out = Vec::new();
        for (g, &c) in self.gains.iter().zip(&self.structure.controlled) {
            let roots = [(-g.lambda, 0.0), (-g.k / g.phi, 0.0)];
            out.extend(DesignedPole::designed(&dof_names[c], roots));
        }
        out
    }
}

impl ControlLaw for SlidingMode {
    fn evaluate<S: Scalar>(
        &self,
        inp: &LawInput<'_, S>,
        _z: &[S],
        _mem: &[S],
        _continuous: bool,
        out: &mut LawOutput<S>,
    ) -> Result<(), ControlError> {
        let mut a_c = [S::zero(); MAX_DOF];
        for (i, (g, &c)) in self
            .gains
            .iter()
            .zip(&self.structure.controlled)
            .enumerate()
        {
            let e = inp.eta_d[c] - inp.eta[c];
            let e_dot = inp.eta_d_dot[c] - inp.eta_dot[c];
            let s = (e_dot + e * g.lambda) / g.phi;
            let sat = if s.value() > 1.0 {
                S::one()
            } else if s.value() < -1.0 {
                -S::one()
            } else {
                s
            };
            a_c[i] = inp.eta_d_ddot[c] + e_dot * g.lambda + sat * g.k;
        }
        let mut lhs = Lu::new();
        let pfl = Pfl::new(&self.structure, &inp.terms, &mut lhs)
            .ok_or(ControlError::SingularUncontrolled)?;
        let nc = self.structure.n_controlled();
        out.realize(&pfl, &a_c[..nc]);
        out.u = a_c;
        out.d_hat = [S::zero(); MAX_DOF];
        out.zdot = [S::zero(); 2 * MAX_DOF];
        Ok(())
    }
}
