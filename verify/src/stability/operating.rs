//! The operating point of a linearization: constant references, constant disturbance, fixed
//! thruster speeds; `--at name=value,...` overrides.

use super::StabilityError;
use crate::sim::Setup;

/// Where the closed loop is linearized (all per model DOF / thruster, SI).
#[derive(Clone, Debug, PartialEq)]
pub struct OperatingPoint {
    /// η_d per DOF (m, rad); η̇_d = η̈_d = 0. Entries of uncontrolled DOFs are unused.
    pub eta_d: Vec<f64>,
    /// Constant body-frame disturbance d₀ per DOF (N, N·m), entering Eq. 3 on the right.
    pub d0: Vec<f64>,
    /// Speed of each fixed-speed thruster (rev/s); `None` for the thrusters the law drives.
    pub fixed_speed: Vec<Option<f64>>,
}

impl OperatingPoint {
    /// The scenario's values at t = 0: references η_d(0), disturbance d(0), fixed speeds.
    pub fn at_start(setup: &Setup) -> Self {
        let mut eta_d = vec![0.0; setup.nd];
        let mut v = vec![0.0; setup.nd];
        let mut a = vec![0.0; setup.nd];
        setup.reference_at(0.0, &mut eta_d, &mut v, &mut a);
        let mut d0 = vec![0.0; setup.nd];
        setup.disturbance_at(0.0, &mut d0);
        OperatingPoint {
            eta_d,
            d0,
            fixed_speed: setup.fixed_speed.clone(),
        }
    }

    /// Apply overrides: a position state name (`z=2`, `theta=0.05`, rad) sets η_d; `d_<dof>`
    /// (`d_heave=5`, N or N·m) sets d₀; `n_<thruster>` (`n_p=15`, rev/s) sets a fixed speed.
    pub fn apply(
        &mut self,
        setup: &Setup,
        overrides: &[(String, f64)],
    ) -> Result<(), StabilityError> {
        for (key, value) in overrides {
            if let Some(i) = setup.state_names[..setup.nd].iter().position(|s| s == key) {
                self.eta_d[i] = *value;
            } else if let Some(i) = key
                .strip_prefix("d_")
                .and_then(|d| setup.dof_names.iter().position(|s| s == d))
            {
                self.d0[i] = *value;
            } else if let Some(k) = key
                .strip_prefix("n_")
                .and_then(|t| setup.thruster_names.iter().position(|s| s == t))
            {
                match self.fixed_speed[k] {
                    Some(_) => self.fixed_speed[k] = Some(*value),
                    None => {
                        return Err(StabilityError::Input(format!(
                            "`{key}`: thruster `{}` is driven by the controller, not fixed-speed",
                            setup.thruster_names[k]
                        )))
                    }
                }
            } else {
                return Err(StabilityError::Input(format!(
                    "`--at {key}=…`: unknown name (positions: {}; disturbances: {}; fixed speeds: {})",
                    setup.state_names[..setup.nd].join(", "),
                    setup.dof_names.iter().map(|d| format!("d_{d}")).collect::<Vec<_>>().join(", "),
                    setup
                        .thruster_names
                        .iter()
                        .zip(&setup.fixed_speed)
                        .filter(|(_, f)| f.is_some())
                        .map(|(t, _)| format!("n_{t}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                )));
            }
        }
        Ok(())
    }
}
