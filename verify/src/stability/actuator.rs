//! The actuator modes of thrusters with a motor lag.
//!
//! A lagged thruster's speed n (rev/s) is a plant state with ṅ = (n_cmd − n)/T_m
//! ([`crate::sim::actuator`]), so the closed loop has one more eigenvalue per such thruster.
//! Its designed value is −1/T_m (1/s, kind [`ModeKind::Actuator`]): the pole of the speed
//! loop alone. It is exact for a thruster whose command does not depend on the state (a
//! fixed-speed thruster: its row of A is −1/T_m on the diagonal and 0 elsewhere); for a
//! driven thruster the controller's command n_cmd(x) closes a loop through the lag, which
//! moves both the actuator mode and the controller's designed poles by an amount that grows
//! with T_m times the controller's bandwidth (docs/guide/thrust-models.md, "Motor
//! dynamics", gives the numbers). Actuator modes are judged like the controller's own
//! (designed) poles: they must be stable and match within the tolerance.

use super::spectrum::{DesignedPole, ModeKind};
use crate::model::VehicleModel;

/// One [`ModeKind::Actuator`] pole −1/T_m per thruster of `model` with a motor lag, in
/// thruster order (the order of their speed states); `dof` is the speed state's name.
pub fn actuator_poles(model: &dyn VehicleModel) -> Vec<DesignedPole> {
    (0..model.n_thrusters())
        .filter_map(|k| {
            model.motor_time_constant(k).map(|tm| DesignedPole {
                re: -1.0 / tm,
                im: 0.0,
                kind: ModeKind::Actuator,
                dof: model_spec::speed_state_name(model.thruster_name(k)),
            })
        })
        .collect()
}
