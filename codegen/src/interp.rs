//! The interpreter: the vehicle's expression graph evaluated numerically at run time, as a
//! [`fathom_plant::Plant`].
//!
//! It evaluates exactly the graph the emitter turns into Rust, so it is both the engine for
//! specs that were not compiled in and the oracle for the compiled code. One tape per entry of
//! the table of generated functions ([`FUNCTIONS`]; per-thruster entries: one per thruster),
//! state-independent outputs evaluated once. Parameters are baked in as constants (their
//! nominal values, or the values given to [`Interpreter::with_params`] or
//! [`Plant::set_param`]) and folded before the tapes are built, so the results agree bit for
//! bit with the baked compiled code; setting a parameter rebuilds the tapes.

use crate::expr::{Graph, Id};
use crate::tape::Tape;
use crate::vehicle::functions::{GeneratedFn, Kind, FUNCTIONS};
use crate::vehicle::{self, VehicleError, VehicleSystem};
pub use fathom_plant::{Plant, PlantError};
use model_spec::Model;
use std::cell::RefCell;
use std::collections::HashMap;

thread_local! {
    /// (inputs, tape registers, outputs) of the calling thread.
    static SCRATCH: RefCell<(Vec<f64>, Vec<f64>, Vec<f64>)> =
        const { RefCell::new((Vec::new(), Vec::new(), Vec::new())) };
}

/// Errors building the interpreter.
#[derive(Debug, thiserror::Error)]
pub enum InterpError {
    /// The equations could not be assembled.
    #[error(transparent)]
    Vehicle(#[from] VehicleError),
    /// A tape could not be built (an unbound symbol: a bug).
    #[error("interpreter tape: {0}")]
    Tape(String),
    /// `with_params` was given a name that is not a parameter of the model.
    #[error("unknown parameter `{0}`")]
    UnknownParam(String),
    /// `with_params` was given a NaN or infinite value.
    #[error("parameter `{0}` is not finite")]
    NotFinite(String),
}

/// How one generated function (for one thruster) is evaluated.
enum Eval {
    /// A tape over the inputs the function uses.
    Tape(Tape),
    /// A state-independent output, evaluated once.
    Constant(Vec<f64>),
}

/// A vehicle model evaluated by the interpreter.
pub struct Interpreter {
    model: Model,
    /// The equations with the parameters as symbols, kept to rebuild the tapes.
    sys: VehicleSystem,
    /// Current parameter values, in `sys.params` order.
    values: Vec<f64>,
    fingerprint: String,
    dof_names: Vec<String>,
    state_names: Vec<String>,
    thruster_names: Vec<String>,
    configuration: Vec<f64>,
    /// `evals[i][k]`: [`FUNCTIONS`]`[i]` (for thruster `k` when per thruster).
    evals: Vec<Vec<Eval>>,
    nd: usize,
    ns: usize,
    nt: usize,
}

impl Interpreter {
    /// Build the interpreter for `model` at its nominal parameters.
    pub fn new(model: &Model) -> Result<Self, InterpError> {
        Self::with_params(model, &[])
    }

    /// Build the interpreter with some parameters overridden by name (e.g. `("Z_wdot", -95.0)`),
    /// for parameter-uncertainty studies.
    pub fn with_params(model: &Model, overrides: &[(&str, f64)]) -> Result<Self, InterpError> {
        let sys = vehicle::assemble(model)?;
        let mut values: Vec<f64> = sys.params.iter().map(|p| p.nominal).collect();
        for &(name, v) in overrides {
            let i = sys
                .params
                .iter()
                .position(|p| p.name == name)
                .ok_or_else(|| InterpError::UnknownParam(name.to_string()))?;
            if !v.is_finite() {
                return Err(InterpError::NotFinite(name.to_string()));
            }
            values[i] = v;
        }
        let evals = build(&sys, &values)?;
        let b = model.configuration_matrix();
        let mut configuration = Vec::with_capacity(b.len());
        for i in 0..b.nrows() {
            for k in 0..b.ncols() {
                configuration.push(b[(i, k)]);
            }
        }
        Ok(Interpreter {
            fingerprint: crate::fingerprint::fingerprint(model),
            dof_names: model.dofs.iter().map(|d| d.name().to_string()).collect(),
            state_names: model.state_names().iter().map(|s| s.to_string()).collect(),
            thruster_names: model.thrusters.iter().map(|t| t.name.clone()).collect(),
            configuration,
            nd: sys.n_dof(),
            ns: sys.n_states(),
            nt: sys.n_thrusters(),
            model: model.clone(),
            sys,
            values,
            evals,
        })
    }

    /// The model this interpreter evaluates (at its nominal parameters).
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// [T, Q, ∂T/∂n, ∂T/∂V_a] of thruster `k`; NaN for a bad index.
    pub fn thruster(&self, k: usize, n: f64, va: f64) -> [f64; 4] {
        let (dn, dva) = self.dthrust(k, n, va);
        [self.thrust(k, n, va), self.torque(k, n, va), dn, dva]
    }

    fn rebuild(&mut self, values: Vec<f64>) -> Result<(), PlantError> {
        // Tape construction fails only for an unbound symbol, i.e. a parameter without a value.
        let evals = build(&self.sys, &values).map_err(|_| PlantError::UnknownParameter)?;
        self.evals = evals;
        self.values = values;
        Ok(())
    }

    /// Evaluate model function `idx` of [`FUNCTIONS`]: `inputs` in the order of its
    /// `inputs`, `outputs` in the order of its `outputs`; NaN for any wrong length.
    fn eval_model(&self, idx: usize, inputs: &[&[f64]], outputs: &mut [&mut [f64]]) {
        let f = &FUNCTIONS[idx];
        let (nd, ns, nt) = (self.nd, self.ns, self.nt);
        let ok = inputs.len() == f.inputs.len()
            && outputs.len() == f.outputs.len()
            && f.inputs
                .iter()
                .zip(inputs)
                .all(|(i, s)| Some(s.len()) == i.dim().map(|d| d.size(nd, ns, nt)))
            && f.outputs
                .iter()
                .zip(outputs.iter())
                .all(|(o, s)| s.len() == o.shape.len(nd, ns, nt));
        let eval = self.evals.get(idx).and_then(|e| e.first());
        let (true, Some(eval)) = (ok, eval) else {
            outputs.iter_mut().for_each(|o| o.fill(f64::NAN));
            return;
        };
        match eval {
            Eval::Constant(v) => split(v, outputs),
            Eval::Tape(t) => SCRATCH.with(|s| {
                let mut s = s.borrow_mut();
                let (ins, regs, outs) = &mut *s;
                ins.clear();
                for u in f.uses {
                    if let Some(p) = f.inputs.iter().position(|i| i == u) {
                        ins.extend_from_slice(inputs[p]);
                    }
                }
                outs.clear();
                outs.resize(f.output_len(nd, ns, nt), 0.0);
                match t.try_eval(ins, outs, regs) {
                    Ok(()) => split(outs, outputs),
                    Err(_) => outputs.iter_mut().for_each(|o| o.fill(f64::NAN)),
                }
            }),
        }
    }

    /// Evaluate per-thruster function `idx` of [`FUNCTIONS`] for thruster `k`.
    fn eval_thruster(&self, idx: usize, k: usize, n: f64, va: f64, out: &mut [f64]) {
        match self.evals.get(idx).and_then(|e| e.get(k)) {
            Some(Eval::Tape(t)) => SCRATCH.with(|s| {
                let mut s = s.borrow_mut();
                let (_, regs, _) = &mut *s;
                if t.try_eval(&[n, va], out, regs).is_err() {
                    out.fill(f64::NAN);
                }
            }),
            Some(Eval::Constant(v)) if v.len() == out.len() => out.copy_from_slice(v),
            _ => out.fill(f64::NAN),
        }
    }
}

/// Copy the concatenated `values` into `outputs` (lengths checked by the caller).
fn split(values: &[f64], outputs: &mut [&mut [f64]]) {
    let mut pos = 0;
    for o in outputs.iter_mut() {
        let n = o.len();
        o.copy_from_slice(&values[pos..pos + n]);
        pos += n;
    }
}

/// The outputs of `f` (for thruster `k`) in `sys`, flattened.
fn outputs_of(sys: &VehicleSystem, f: &GeneratedFn, k: usize) -> Vec<Id> {
    f.shape(sys, k).flatten()
}

/// Substitute `values` for the parameters in every output at once, then build one tape (or
/// constant) per function and thruster.
fn build(sys: &VehicleSystem, values: &[f64]) -> Result<Vec<Vec<Eval>>, InterpError> {
    let mut g: Graph = sys.graph.clone();
    let mut map = HashMap::new();
    for (p, &v) in sys.params.iter().zip(values) {
        let c = g.constant(v);
        map.insert(p.symbol, c);
    }
    let groups: Vec<Vec<Vec<Id>>> = FUNCTIONS
        .iter()
        .map(|f| match f.kind {
            Kind::Model => vec![outputs_of(sys, f, 0)],
            Kind::PerThruster => (0..sys.n_thrusters())
                .map(|k| outputs_of(sys, f, k))
                .collect(),
        })
        .collect();
    let all: Vec<Id> = groups.iter().flatten().flatten().copied().collect();
    let baked = g.substitute(&all, &map);
    let mut it = baked.into_iter();
    let tape = |g: &Graph, inputs: &[Id], outputs: &[Id]| {
        Tape::new(g, inputs, outputs).map_err(|e| InterpError::Tape(e.to_string()))
    };
    let mut evals = Vec::with_capacity(FUNCTIONS.len());
    for (f, group) in FUNCTIONS.iter().zip(&groups) {
        let inputs: Vec<Id> = f.uses.iter().flat_map(|u| u.symbols(sys)).collect();
        let mut per = Vec::with_capacity(group.len());
        for outs in group {
            let outs: Vec<Id> = it.by_ref().take(outs.len()).collect();
            let t = tape(&g, &inputs, &outs)?;
            per.push(if inputs.is_empty() {
                let mut v = vec![0.0; outs.len()];
                t.try_eval(&[], &mut v, &mut Vec::new())
                    .map_err(|e| InterpError::Tape(e.to_string()))?;
                Eval::Constant(v)
            } else {
                Eval::Tape(t)
            });
        }
        evals.push(per);
    }
    Ok(evals)
}

fn name_at(names: &[String], i: usize) -> &str {
    names.get(i).map_or("", String::as_str)
}

impl Plant for Interpreter {
    fn name(&self) -> &str {
        &self.model.name
    }
    fn fingerprint(&self) -> &str {
        &self.fingerprint
    }
    fn n_dof(&self) -> usize {
        self.nd
    }
    /// 2·nd plus one speed state per thruster with a motor lag.
    fn n_states(&self) -> usize {
        self.ns
    }
    fn n_thrusters(&self) -> usize {
        self.nt
    }
    fn dof_name(&self, i: usize) -> &str {
        name_at(&self.dof_names, i)
    }
    fn state_name(&self, i: usize) -> &str {
        name_at(&self.state_names, i)
    }
    fn thruster_name(&self, k: usize) -> &str {
        name_at(&self.thruster_names, k)
    }
    fn n_params(&self) -> usize {
        self.sys.params.len()
    }
    fn param_name(&self, i: usize) -> &str {
        self.sys.params.get(i).map_or("", |p| p.name.as_str())
    }
    fn param(&self, i: usize) -> f64 {
        self.values.get(i).copied().unwrap_or(f64::NAN)
    }
    /// Rebuilds the tapes.
    fn set_param(&mut self, i: usize, v: f64) -> Result<(), PlantError> {
        let mut values = self.values.clone();
        fathom_plant::adapt::set_checked(&mut values, i, v)?;
        self.rebuild(values)
    }
    /// Checks every entry, then rebuilds the tapes once.
    fn set_params_by_name(&mut self, given: &[(&str, f64)]) -> Result<(), PlantError> {
        let mut values = self.values.clone();
        fathom_plant::adapt::set_checked_by_name(&mut values, given, |n| self.param_index(n))?;
        self.rebuild(values)
    }
    fn configuration_matrix(&self, out: &mut [f64]) {
        fathom_plant::adapt::put(&self.configuration, out)
    }
    fn max_speed(&self, k: usize) -> Option<f64> {
        self.model.thrusters.get(k).and_then(|t| t.max_speed)
    }
    fn motor_time_constant(&self, k: usize) -> Option<f64> {
        self.model
            .thrusters
            .get(k)
            .and_then(|t| t.motor_time_constant)
    }

    fathom_plant::plant_functions_by_index!(eval_model, eval_thruster);
}
