//! The inputs of one allocation on a vehicle model, as data: each thruster's axial inflow
//! V_a (m/s), which thrusters are held at a fixed propeller speed (rev/s) and the thrust that
//! gives, and each thruster's thrust limits (N) at its inflow. Built once from a
//! [`VehicleModel`], then handed to [`super::Allocator`], [`super::InverseAllocator`] or the
//! [`super::attainable`] functions through [`Problem::roles`], `limits` and `fixed_thrust`.

use super::limits::model_limits;
use crate::model::PlantExt;
use crate::model::VehicleModel;
use fathom_control::allocation::{AllocError, ThrusterRole};
use fathom_control::{invert_thrust, InversionError};

/// One allocation's per-thruster inputs (all vectors in the spec's thruster order).
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    /// Thruster names.
    pub thrusters: Vec<String>,
    /// Modelled DOF names, in the row order of B and τ.
    pub dofs: Vec<String>,
    /// Axial inflow V_a per thruster, m/s.
    pub va: Vec<f64>,
    /// The fixed propeller speed of a held thruster (rev/s), `None` for a free one.
    pub fixed_speed: Vec<Option<f64>>,
    /// T(n_fixed, V_a) of a held thruster, N (0 for a free one).
    pub fixed_thrust: Vec<f64>,
    /// Whether a thruster has no `max_speed` in the spec, so that its speed bound is the
    /// thrust inversion's cap [`fathom_control::DEFAULT_MAX_SPEED`].
    pub capped: Vec<bool>,
    /// (T_min, T_max) at V_a over the thruster's speed bound ([`super::speed_limits`]), N,
    /// and the single fixed thrust for a held one.
    pub limits: Vec<(f64, f64)>,
}

impl Problem {
    /// Every thruster free, at inflows `va` (one per thruster, finite).
    pub fn new(model: &dyn VehicleModel, va: &[f64]) -> Result<Self, AllocError> {
        let thrusters = model.thruster_names();
        let nt = thrusters.len();
        if va.len() != nt {
            return Err(AllocError::InvalidInput(format!(
                "{} inflows for {nt} thrusters",
                va.len()
            )));
        }
        if let Some(k) = va.iter().position(|v| !v.is_finite()) {
            return Err(AllocError::InvalidInput(format!(
                "inflow of thruster `{}` is not finite",
                thrusters[k]
            )));
        }
        let mut limits = vec![(0.0, 0.0); nt];
        model_limits(model, va, &mut limits);
        for k in 0..nt {
            if limits[k].0.is_nan() || limits[k].1.is_nan() {
                return Err(AllocError::InvalidInput(format!(
                    "thruster `{}`: thrust limits at V_a = {} m/s are not finite",
                    thrusters[k],
                    crate::fmt::num(va[k])
                )));
            }
        }
        Ok(Problem {
            dofs: model.dofs().iter().map(|d| d.name().to_string()).collect(),
            va: va.to_vec(),
            fixed_speed: vec![None; nt],
            fixed_thrust: vec![0.0; nt],
            capped: (0..nt).map(|k| model.max_speed(k).is_none()).collect(),
            limits,
            thrusters,
        })
    }

    /// Hold thruster `k` at `n` rev/s (finite, within its speed limit); its thrust
    /// T(n, V_a) becomes a known force. Holding a thruster twice is refused.
    pub fn fix(&mut self, model: &dyn VehicleModel, k: usize, n: f64) -> Result<(), AllocError> {
        let name = self
            .thrusters
            .get(k)
            .ok_or_else(|| AllocError::InvalidInput(format!("no thruster {k}")))?
            .clone();
        let num = crate::fmt::num;
        if !n.is_finite() {
            return Err(AllocError::InvalidInput(format!(
                "thruster `{name}`: speed {} is not finite",
                num(n)
            )));
        }
        if self.fixed_speed[k].is_some() {
            return Err(AllocError::InvalidInput(format!(
                "thruster `{name}` is fixed twice"
            )));
        }
        if let Some(max) = model.max_speed(k) {
            if n.abs() > max {
                return Err(AllocError::InvalidInput(format!(
                    "thruster `{name}`: {} rev/s exceeds its speed limit {} rev/s",
                    num(n),
                    num(max)
                )));
            }
        }
        let t = model.thrust(k, n, self.va[k]);
        if !t.is_finite() {
            return Err(AllocError::InvalidInput(format!(
                "thruster `{name}`: thrust at {} rev/s is not finite",
                num(n)
            )));
        }
        self.fixed_speed[k] = Some(n);
        self.fixed_thrust[k] = t;
        // Reported as the single thrust the fixed speed gives (the allocators ignore it).
        self.limits[k] = (t, t);
        if self.fixed_speed.iter().all(Option::is_some) {
            return Err(AllocError::InvalidInput(
                "every thruster is fixed, nothing to allocate".into(),
            ));
        }
        Ok(())
    }

    /// Whether thruster `k` is held at a fixed speed.
    pub fn is_fixed(&self, k: usize) -> bool {
        self.fixed_speed[k].is_some()
    }

    /// The fixed-thruster mask the allocators' constructors take.
    pub fn fixed_mask(&self) -> Vec<bool> {
        self.fixed_speed.iter().map(Option::is_some).collect()
    }

    /// A free thruster without a `max_speed`, bounded by the inversion's speed cap.
    pub fn is_capped(&self, k: usize) -> bool {
        !self.is_fixed(k) && self.capped[k]
    }

    /// The roles of the thrusters (weight 1 for every free thruster).
    pub fn roles(&self) -> Vec<ThrusterRole> {
        (0..self.thrusters.len())
            .map(|k| {
                if self.is_fixed(k) {
                    ThrusterRole::Fixed
                } else {
                    ThrusterRole::Free {
                        weight: 1.0,
                        bounded: true,
                    }
                }
            })
            .collect()
    }

    /// The propeller speed of every thruster for `thrusts` (N): the fixed speed of a held
    /// thruster, else the speed found by thrust inversion at V_a (rev/s).
    pub fn speeds(
        &self,
        model: &dyn VehicleModel,
        thrusts: &[f64],
    ) -> Vec<Result<f64, InversionError>> {
        (0..self.thrusters.len())
            .map(|k| match self.fixed_speed[k] {
                Some(n) => Ok(n),
                None => invert_thrust(model, k, thrusts[k], self.va[k], 0.0),
            })
            .collect()
    }
}
