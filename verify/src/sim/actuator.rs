//! Motor dynamics in the closed loop: which thrusters lag their command, where their speed
//! sits in the plant state, and the speeds the shafts actually turn at.
//!
//! A thruster with a motor time constant T_m ([`crate::model::VehicleModel::motor_time_constant`])
//! has its speed n (rev/s) as the state `n_<thruster>` after x = [η; ν], with
//! ṅ = (n_cmd − n)/T_m in the generated model. The control step is unchanged: the thrust
//! inversion yields the speed that gives the demanded thrust in steady state, which is the
//! command n_cmd the plant's `xdot` takes. What the thruster produces at a given instant
//! (the logged speed, thrust, torque and energy) follows from the state speed instead.

use super::SimError;
use crate::model::VehicleModel;

/// RK4's stability limit on the real axis: the step of ṅ = −n/T_m is stable for
/// dt/T_m ≤ 2.785 (the real root of 1 + z + z²/2 + z³/6 + z⁴/24 = ±1, z = −dt/T_m).
pub const RK4_REAL_LIMIT: f64 = 2.785;

/// Refuse a step `dt` (s) that RK4 cannot integrate for the fastest motor lag of `model`
/// (the speed would oscillate and grow instead of converging).
pub fn check_step(model: &dyn VehicleModel, dt: f64) -> Result<(), SimError> {
    for k in 0..model.n_thrusters() {
        if let Some(tm) = model.motor_time_constant(k) {
            if dt > RK4_REAL_LIMIT * tm {
                return Err(SimError::Setup(format!(
                    "thruster `{}`: the step {dt} s is longer than {RK4_REAL_LIMIT} × its \
                     motor_time_constant {tm} s, beyond RK4's stability limit for the motor \
                     lag; shorten `step` in the scenario or lengthen motor_time_constant",
                    model.thruster_name(k)
                )));
            }
        }
    }
    Ok(())
}

/// The plant-state index of each thruster's speed (`None`: no lag, n = n_cmd) for `model`:
/// the lagged thrusters' speeds follow the 2·nd DOF states in thruster order.
pub fn speed_states(model: &dyn VehicleModel) -> Vec<Option<usize>> {
    let mut next = 2 * model.n_dof();
    (0..model.n_thrusters())
        .map(|k| {
            model.motor_time_constant(k).map(|_| {
                next += 1;
                next - 1
            })
        })
        .collect()
}

/// The shaft speeds at plant state `x` under the commands `commanded` (nt, rev/s): the state
/// speed of a lagged thruster, the command otherwise.
pub fn shaft_speeds(speed_state: &[Option<usize>], x: &[f64], commanded: &[f64], out: &mut [f64]) {
    for (k, o) in out.iter_mut().enumerate() {
        *o = match speed_state[k] {
            Some(i) => x[i],
            None => commanded[k],
        };
    }
}
