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
        OperatingPoint::at_time(setup, 0.0)
    }

    /// The scenario's values at time `t` (s): references η_d(t), the disturbance d(t), the
    /// fixed speeds. The trim holds these references against this disturbance.
    pub fn at_time(setup: &Setup, t: f64) -> Self {
        let mut eta_d = vec![0.0; setup.nd];
        let mut v = vec![0.0; setup.nd];
        let mut a = vec![0.0; setup.nd];
        setup.reference_at(t, &mut eta_d, &mut v, &mut a);
        let mut d0 = vec![0.0; setup.nd];
        setup.disturbance_at(t, &mut d0);
        OperatingPoint {
            eta_d,
            d0,
            fixed_speed: setup.fixed_speed.clone(),
        }
    }

    /// What the trim holds, in words: the controlled positions' references (m, rad), the
    /// non-zero disturbances (N, N·m) and the fixed speeds (rev/s), e.g. `z = 5 m, theta = 0
    /// rad; d_heave = 15 N, d_pitch = 2 N·m; n_p = 12.5 rev/s`.
    pub fn describe(&self, setup: &Setup) -> String {
        let num = crate::fmt::num;
        let refs: Vec<String> = setup
            .structure
            .controlled
            .iter()
            .map(|&c| {
                let unit = if setup.dof_is_rotation(c) { "rad" } else { "m" };
                format!("{} = {} {unit}", setup.state_names[c], num(self.eta_d[c]))
            })
            .collect();
        let dist: Vec<String> = (0..setup.nd)
            .filter(|&i| self.d0[i] != 0.0)
            .map(|i| {
                let unit = if setup.dof_is_rotation(i) {
                    "N·m"
                } else {
                    "N"
                };
                format!("d_{} = {} {unit}", setup.dof_names[i], num(self.d0[i]))
            })
            .collect();
        let fixed: Vec<String> = setup
            .thruster_names
            .iter()
            .zip(&self.fixed_speed)
            .filter_map(|(t, f)| f.map(|n| format!("n_{t} = {} rev/s", num(n))))
            .collect();
        let part = |v: Vec<String>, none: &str| {
            if v.is_empty() {
                none.to_string()
            } else {
                v.join(", ")
            }
        };
        format!(
            "{}; {}; {}",
            part(refs, "no references"),
            part(dist, "no disturbance"),
            part(fixed, "no fixed-speed thruster")
        )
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
