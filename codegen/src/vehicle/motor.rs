//! Motor dynamics: the optional first-order lag of a thruster's propeller speed.
//!
//! A thruster with `motor_time_constant = T_m` (s) has its speed n (rev/s) as a state of the
//! model, driven by the commanded speed n_cmd (the model's speed input for that thruster):
//!
//! - ṅ = (n_cmd − n)/T_m, so ∂ṅ/∂n = −1/T_m and ∂ṅ/∂n_cmd = 1/T_m;
//! - thrust and torque are T(n, V_a), Q(n, V_a) of the state speed n.
//!
//! A thruster without a lag runs at n = n_cmd instantly (its input symbol is `n_<name>`, as
//! before motor dynamics existed, so the generated code of specs without a lag is unchanged).
//! The speed state is named `n_<name>` ([`model_spec::speed_state_name`]); the command of a
//! lagged thruster is the symbol `ncmd_<name>`, which no other symbol can spell (thruster
//! names are identifiers, every other speed symbol starts with `n_`).

use crate::expr::{Graph, Id};
use model_spec::{speed_state_name, Model};

/// The propeller speeds of a model, as graph symbols and expressions.
#[derive(Clone, Debug)]
pub struct MotorSpeeds {
    /// The speed input of every thruster (nt, spec order): n for a thruster without a lag,
    /// n_cmd for one with a lag.
    pub inputs: Vec<Id>,
    /// The speed the thrust model sees (nt): the input without a lag, the state with one.
    pub shaft: Vec<Id>,
    /// The speed states of the lagged thrusters (spec order), appended to x = [η; ν].
    pub states: Vec<Id>,
    /// ṅ = (n_cmd − n)/T_m of each speed state (same order as `states`).
    pub rates: Vec<Id>,
}

/// The speeds of `model`'s thrusters: inputs, shaft speeds, speed states and their rates.
pub fn speeds(g: &mut Graph, model: &Model) -> MotorSpeeds {
    let mut out = MotorSpeeds {
        inputs: Vec::with_capacity(model.thrusters.len()),
        shaft: Vec::with_capacity(model.thrusters.len()),
        states: Vec::new(),
        rates: Vec::new(),
    };
    for t in &model.thrusters {
        match t.motor_time_constant {
            None => {
                let n = g.symbol(&format!("n_{}", t.name));
                out.inputs.push(n);
                out.shaft.push(n);
            }
            Some(tm) => {
                let cmd = g.symbol(&format!("ncmd_{}", t.name));
                let n = g.symbol(&speed_state_name(&t.name));
                // ṅ = (n_cmd − n) · (1/T_m)
                let err = g.sub(cmd, n);
                let inv = g.constant(1.0 / tm);
                let rate = g.mul(err, inv);
                out.inputs.push(cmd);
                out.shaft.push(n);
                out.states.push(n);
                out.rates.push(rate);
            }
        }
    }
    out
}

/// A sentence for the generated docs of a model with lagged thrusters (empty without).
pub fn describe(model: &Model) -> String {
    let lagged: Vec<String> = model
        .lagged_thrusters()
        .map(|k| {
            let t = &model.thrusters[k];
            format!(
                "`{}` (T_m = {} s)",
                t.name,
                t.motor_time_constant.unwrap_or(f64::NAN)
            )
        })
        .collect();
    if lagged.is_empty() {
        return String::new();
    }
    format!(
        "Motor lag ṅ = (n_cmd − n)/T_m on thrusters {}: their speeds are the states `n_<thruster>` \
         and `n` holds their commands n_cmd; the other thrusters run at n = n_cmd",
        lagged.join(", ")
    )
}
