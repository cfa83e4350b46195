//! The interpreter: the vehicle's expression graph evaluated numerically at run time, as a
//! [`fathom_plant::Plant`].
//!
//! It evaluates exactly the graph the emitter turns into Rust, so it is both the engine for
//! specs that were not compiled in and the oracle for the compiled code. Its tapes are the
//! runtime-parameter tapes of [`crate::param_tapes`] (one per entry of the table of generated
//! functions, [`FUNCTIONS`]; per-thruster entries: one per thruster), the ones the JIT
//! compiles: the parameters are inputs (their nominal values, or the values given to
//! [`Interpreter::with_params`] or [`Plant::set_param`]), and what depends on them alone is
//! computed once per parameter change (the *pre* array), as the compiled runtime-parameter
//! code computes it once in `Model::new`. So the interpreter agrees bit for bit with the
//! compiled code and the JIT (given the same `sin`/`cos`/`atan2`), and setting a parameter
//! rebuilds no tape. Each tape is evaluated in the form that reads only the pre values it
//! uses ([`Tape::reading_only_used_inputs`]), so a call copies only those.
//! State-independent outputs are evaluated once per parameter change. The equations and
//! tapes of a spec are built once per process and kept (by fingerprint, as the JIT keeps its
//! code): every interpreter of the spec shares them, and building one more, as a Monte Carlo
//! does per sample, computes only its pre array.
//!
//! [`Interpreter::baked`] is the oracle of the *baked* code instead (`ParamMode::Baked` of
//! [`crate::emit`]): its tapes are [`folded_tapes`], the parameters substituted and folded
//! as the baked emitter folds them, so it agrees bit for bit with the baked modules; setting
//! a parameter rebuilds them. The two agree with each other to rounding (folding
//! reassociates nothing, but it evaluates parameter-only subexpressions in another order
//! than the hoisting does).

use crate::param_tapes::{folded_tapes, ParamTapes};
use crate::tape::{Tape, TapeError};
use crate::vehicle::functions::FUNCTIONS;
use crate::vehicle::{self, VehicleError, VehicleSystem};
pub use fathom_plant::{Plant, PlantError};
use model_spec::Model;
use std::cell::RefCell;
use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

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

/// The tapes an interpreter evaluates.
enum Tapes {
    /// Parameters as inputs: the operations of the compiled runtime-parameter code and of
    /// the JIT.
    Runtime {
        /// The tapes and the hoisting tape of the pre array (shared with the JIT, which
        /// compiles them).
        tapes: Arc<ParamTapes>,
        /// `compact[i][k]`: `tapes.functions[i][k]` reading only the pre values it uses
        /// ([`Tape::reading_only_used_inputs`]), so that a call copies only those.
        compact: Vec<Vec<Tape>>,
        /// `reads[i][k]`: the indices into the pre array of `compact[i][k]`'s inputs after
        /// its direct ones.
        reads: Vec<Vec<Vec<usize>>>,
    },
    /// Parameters folded in: the operations of the baked code; rebuilt on a parameter change.
    Folded(Vec<Vec<Tape>>),
}

impl Tapes {
    /// Parameters as inputs ([`ParamTapes`]), each tape reading only the pre values it uses.
    fn runtime(sys: &VehicleSystem) -> Result<Tapes, TapeError> {
        let tapes = Arc::new(ParamTapes::new(sys)?);
        let (compact, reads) = tapes
            .functions
            .iter()
            .zip(&tapes.n_direct)
            .map(|(per, &n)| per.iter().map(|t| t.reading_only_used_inputs(n)).unzip())
            .unzip();
        Ok(Tapes::Runtime {
            tapes,
            compact,
            reads,
        })
    }

    /// `functions()[i][k]`: the tape evaluated for [`FUNCTIONS`]`[i]` (for thruster `k`).
    fn functions(&self) -> &[Vec<Tape>] {
        match self {
            Tapes::Runtime { compact, .. } => compact,
            Tapes::Folded(t) => t,
        }
    }

    /// Append the pre values that `functions()[i][k]` reads after its direct inputs.
    fn gather(&self, i: usize, k: usize, pre: &[f64], ins: &mut Vec<f64>) {
        if let Tapes::Runtime { reads, .. } = self {
            if let Some(r) = reads.get(i).and_then(|v| v.get(k)) {
                ins.extend(r.iter().map(|&j| pre[j]));
            }
        }
    }
}

/// `constants[i][k]`: the outputs of [`FUNCTIONS`]`[i]` (for thruster `k`) when it has no
/// direct input (state-independent: a function of the parameters alone), else `None`.
type Constants = Vec<Vec<Option<Vec<f64>>>>;

/// What every interpreter of one spec shares: the equations, names and sizes.
struct Spec {
    model: Model,
    /// The equations with the parameters as symbols (their names and nominal values).
    sys: VehicleSystem,
    fingerprint: String,
    dof_names: Vec<String>,
    state_names: Vec<String>,
    thruster_names: Vec<String>,
    configuration: Vec<f64>,
    nd: usize,
    ns: usize,
    nt: usize,
}

impl Spec {
    /// The spec of `model`, whose fingerprint is `fingerprint`.
    fn of(model: &Model, fingerprint: String) -> Result<Spec, InterpError> {
        let sys = vehicle::assemble(model)?;
        Ok(Spec {
            fingerprint,
            dof_names: model.dofs.iter().map(|d| d.name().to_string()).collect(),
            state_names: model.state_names().iter().map(|s| s.to_string()).collect(),
            thruster_names: model.thrusters.iter().map(|t| t.name.clone()).collect(),
            configuration: vehicle::configuration_values(model),
            nd: sys.n_dof(),
            ns: sys.n_states(),
            nt: sys.n_thrusters(),
            model: model.clone(),
            sys,
        })
    }
}

/// The spec and runtime-parameter tapes of every spec interpreted in this process, by
/// fingerprint: built once, shared by every interpreter of the spec (a Monte Carlo's
/// samples set their parameters on a clone of them, as the JIT's plants share their code).
#[allow(clippy::type_complexity)]
fn cache() -> &'static Mutex<HashMap<String, (Arc<Spec>, Arc<Tapes>)>> {
    static CACHE: OnceLock<Mutex<HashMap<String, (Arc<Spec>, Arc<Tapes>)>>> = OnceLock::new();
    CACHE.get_or_init(|| Mutex::new(HashMap::new()))
}

/// A vehicle model evaluated by the interpreter. Cloning it is cheap (the spec and the
/// tapes are shared); each clone has its own parameter values.
#[derive(Clone)]
pub struct Interpreter {
    spec: Arc<Spec>,
    /// The tapes, parameters as inputs (shared by every interpreter of the spec) or folded.
    tapes: Arc<Tapes>,
    /// Current parameter values, in `sys.params` order.
    values: Vec<f64>,
    /// The inputs of every tape after its direct ones: with parameters as inputs, the
    /// parameters, then the hoisted parameter-only values ([`ParamTapes::pre_values`]);
    /// empty with folded ones.
    pre: Vec<f64>,
    /// The state-independent outputs at the current parameters.
    constants: Constants,
}

impl Interpreter {
    /// Build the interpreter for `model` at its nominal parameters.
    pub fn new(model: &Model) -> Result<Self, InterpError> {
        Self::with_params(model, &[])
    }

    /// Build the interpreter with some parameters overridden by name (e.g. `("Z_wdot", -95.0)`),
    /// for parameter-uncertainty studies. The equations and tapes of a spec are built once
    /// per process (by fingerprint) and shared; this computes the pre array.
    pub fn with_params(model: &Model, overrides: &[(&str, f64)]) -> Result<Self, InterpError> {
        let fingerprint = crate::fingerprint::fingerprint(model);
        let found = cache()
            .lock()
            .ok()
            .and_then(|c| c.get(&fingerprint).cloned());
        let (spec, tapes) = match found {
            Some(shared) => shared,
            None => {
                // Built outside the lock: two threads may both build a new spec once, the
                // first insertion wins.
                let spec = Arc::new(Spec::of(model, fingerprint.clone())?);
                let tapes = Arc::new(Tapes::runtime(&spec.sys).map_err(tape_error)?);
                match cache().lock() {
                    Ok(mut c) => c.entry(fingerprint).or_insert((spec, tapes)).clone(),
                    Err(_) => (spec, tapes),
                }
            }
        };
        Self::at(spec, tapes, overrides)
    }

    /// The interpreter of the baked code of `model` at its nominal parameters: tapes with
    /// the parameters folded in ([`folded_tapes`]), bit for bit the baked modules' values.
    pub fn baked(model: &Model) -> Result<Self, InterpError> {
        let spec = Arc::new(Spec::of(model, crate::fingerprint::fingerprint(model))?);
        let nominal: Vec<f64> = spec.sys.params.iter().map(|p| p.nominal).collect();
        let tapes = Arc::new(Tapes::Folded(
            folded_tapes(&spec.sys, &nominal).map_err(tape_error)?,
        ));
        Self::at(spec, tapes, &[])
    }

    /// The interpreter of `spec` on `tapes` at the nominal parameters with `overrides`
    /// (folded tapes are folded at the nominal parameters: [`Interpreter::baked`] gives none).
    fn at(
        spec: Arc<Spec>,
        tapes: Arc<Tapes>,
        overrides: &[(&str, f64)],
    ) -> Result<Self, InterpError> {
        let params = &spec.sys.params;
        let mut values: Vec<f64> = params.iter().map(|p| p.nominal).collect();
        for &(name, v) in overrides {
            let i = params
                .iter()
                .position(|p| p.name == name)
                .ok_or_else(|| InterpError::UnknownParam(name.to_string()))?;
            if !v.is_finite() {
                return Err(InterpError::NotFinite(name.to_string()));
            }
            values[i] = v;
        }
        let (pre, constants) = at_values(&tapes, &values).map_err(tape_error)?;
        Ok(Interpreter {
            spec,
            tapes,
            values,
            pre,
            constants,
        })
    }

    /// The model this interpreter evaluates (at its nominal parameters).
    pub fn model(&self) -> &Model {
        &self.spec.model
    }

    /// The runtime-parameter tapes it evaluates (`None` for [`Interpreter::baked`]): what
    /// the JIT compiles.
    pub fn param_tapes(&self) -> Option<&Arc<ParamTapes>> {
        match &*self.tapes {
            Tapes::Runtime { tapes, .. } => Some(tapes),
            Tapes::Folded(_) => None,
        }
    }

    /// The pre array at the current parameters: the parameters, then the hoisted
    /// parameter-only values ([`ParamTapes::pre_values`]); empty for [`Interpreter::baked`].
    pub fn pre(&self) -> &[f64] {
        &self.pre
    }

    /// [T, Q, ∂T/∂n, ∂T/∂V_a] of thruster `k`; NaN for a bad index.
    pub fn thruster(&self, k: usize, n: f64, va: f64) -> [f64; 4] {
        let (dn, dva) = self.dthrust(k, n, va);
        [self.thrust(k, n, va), self.torque(k, n, va), dn, dva]
    }

    fn set_values(&mut self, values: Vec<f64>) -> Result<(), PlantError> {
        // Fails only for an unbound symbol or a wrong number of values, which the tapes'
        // construction and `set_checked` rule out.
        if let Tapes::Folded(_) = *self.tapes {
            let t =
                folded_tapes(&self.spec.sys, &values).map_err(|_| PlantError::UnknownParameter)?;
            self.tapes = Arc::new(Tapes::Folded(t));
        }
        let (pre, constants) =
            at_values(&self.tapes, &values).map_err(|_| PlantError::UnknownParameter)?;
        self.values = values;
        self.pre = pre;
        self.constants = constants;
        Ok(())
    }

    /// Evaluate model function `idx` of [`FUNCTIONS`]: `inputs` in the order of its
    /// `inputs`, `outputs` in the order of its `outputs`; NaN for any wrong length (what every
    /// model function of the [`Plant`] impl calls).
    pub fn eval_model(&self, idx: usize, inputs: &[&[f64]], outputs: &mut [&mut [f64]]) {
        let (Some(f), Some(tape), Some(constant)) = (
            FUNCTIONS.get(idx),
            self.tapes.functions().get(idx).and_then(|v| v.first()),
            self.constants.get(idx).and_then(|v| v.first()),
        ) else {
            outputs.iter_mut().for_each(|o| o.fill(f64::NAN));
            return;
        };
        if !f.fits(inputs, outputs, (self.spec.nd, self.spec.ns, self.spec.nt)) {
            outputs.iter_mut().for_each(|o| o.fill(f64::NAN));
            return;
        }
        if let Some(v) = constant {
            split(v, outputs);
            return;
        }
        SCRATCH.with(|s| {
            let mut s = s.borrow_mut();
            let (ins, regs, outs) = &mut *s;
            ins.clear();
            for u in f.uses {
                if let Some(p) = f.inputs.iter().position(|i| i == u) {
                    ins.extend_from_slice(inputs[p]);
                }
            }
            self.tapes.gather(idx, 0, &self.pre, ins);
            outs.clear();
            outs.resize(tape.n_outputs(), 0.0);
            match tape.try_eval(ins, outs, regs) {
                Ok(()) => split(outs, outputs),
                Err(_) => outputs.iter_mut().for_each(|o| o.fill(f64::NAN)),
            }
        })
    }

    /// Evaluate per-thruster function `idx` of [`FUNCTIONS`] for thruster `k` at speed `n`
    /// (rev/s) and inflow `va` (m/s) into `out`; NaN for a bad index or length.
    pub fn eval_thruster(&self, idx: usize, k: usize, n: f64, va: f64, out: &mut [f64]) {
        let tape = self.tapes.functions().get(idx).and_then(|v| v.get(k));
        let Some(tape) = tape.filter(|t| t.n_outputs() == out.len()) else {
            out.fill(f64::NAN);
            return;
        };
        if let Some(Some(v)) = self.constants.get(idx).and_then(|v| v.get(k)) {
            out.copy_from_slice(v);
            return;
        }
        SCRATCH.with(|s| {
            let mut s = s.borrow_mut();
            let (ins, regs, _) = &mut *s;
            ins.clear();
            ins.extend_from_slice(&[n, va]);
            self.tapes.gather(idx, k, &self.pre, ins);
            if tape.try_eval(ins, out, regs).is_err() {
                out.fill(f64::NAN);
            }
        })
    }
}

/// A tape that could not be built or evaluated (an unbound symbol: a bug in the equations).
fn tape_error(e: TapeError) -> InterpError {
    InterpError::Tape(e.to_string())
}

/// The *pre* array of `tapes` at parameter `values` (empty for folded tapes), and the
/// outputs of the tapes without a direct input, evaluated on it.
fn at_values(tapes: &Tapes, values: &[f64]) -> Result<(Vec<f64>, Constants), TapeError> {
    let (pre, n_direct): (Vec<f64>, Vec<usize>) = match tapes {
        Tapes::Runtime { tapes, .. } => (tapes.pre_values(values)?, tapes.n_direct.clone()),
        Tapes::Folded(t) => (
            Vec::new(),
            t.iter()
                .map(|per| per.first().map_or(0, Tape::n_inputs))
                .collect(),
        ),
    };
    let mut constants = Vec::with_capacity(n_direct.len());
    let mut ins = Vec::new();
    for (i, (per, &n)) in tapes.functions().iter().zip(&n_direct).enumerate() {
        let mut row = Vec::with_capacity(per.len());
        for (k, t) in per.iter().enumerate() {
            row.push(if n == 0 {
                ins.clear();
                tapes.gather(i, k, &pre, &mut ins);
                let mut v = vec![0.0; t.n_outputs()];
                t.try_eval(&ins, &mut v, &mut Vec::new())?;
                Some(v)
            } else {
                None
            });
        }
        constants.push(row);
    }
    Ok((pre, constants))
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

fn name_at(names: &[String], i: usize) -> &str {
    names.get(i).map_or("", String::as_str)
}

impl Plant for Interpreter {
    fn name(&self) -> &str {
        &self.spec.model.name
    }
    fn fingerprint(&self) -> &str {
        &self.spec.fingerprint
    }
    fn n_dof(&self) -> usize {
        self.spec.nd
    }
    /// 2·nd plus one speed state per thruster with a motor lag.
    fn n_states(&self) -> usize {
        self.spec.ns
    }
    fn n_thrusters(&self) -> usize {
        self.spec.nt
    }
    fn dof_name(&self, i: usize) -> &str {
        name_at(&self.spec.dof_names, i)
    }
    fn state_name(&self, i: usize) -> &str {
        name_at(&self.spec.state_names, i)
    }
    fn thruster_name(&self, k: usize) -> &str {
        name_at(&self.spec.thruster_names, k)
    }
    fn n_params(&self) -> usize {
        self.spec.sys.params.len()
    }
    fn param_name(&self, i: usize) -> &str {
        self.spec.sys.params.get(i).map_or("", |p| p.name.as_str())
    }
    fn param(&self, i: usize) -> f64 {
        self.values.get(i).copied().unwrap_or(f64::NAN)
    }
    /// Recomputes the pre array (no tape is rebuilt).
    fn set_param(&mut self, i: usize, v: f64) -> Result<(), PlantError> {
        let mut values = self.values.clone();
        fathom_plant::adapt::set_checked(&mut values, i, v)?;
        self.set_values(values)
    }
    /// Checks every entry, then recomputes the pre array once.
    fn set_params_by_name(&mut self, given: &[(&str, f64)]) -> Result<(), PlantError> {
        let mut values = self.values.clone();
        fathom_plant::adapt::set_checked_by_name(&mut values, given, |n| self.param_index(n))?;
        self.set_values(values)
    }
    fn configuration_matrix(&self, out: &mut [f64]) {
        fathom_plant::adapt::put(&self.spec.configuration, out)
    }
    fn max_speed(&self, k: usize) -> Option<f64> {
        self.spec.model.thrusters.get(k).and_then(|t| t.max_speed)
    }
    fn motor_time_constant(&self, k: usize) -> Option<f64> {
        self.spec
            .model
            .thrusters
            .get(k)
            .and_then(|t| t.motor_time_constant)
    }

    fathom_plant::plant_functions_by_index!(eval_model, eval_thruster);
}
