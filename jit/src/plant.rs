//! [`JitPlant`]: a vehicle model whose generated functions are the JIT-compiled tapes of
//! [`codegen::param_tapes::ParamTapes`], as a [`fathom_plant::Plant`].
//!
//! The machine code of a spec is compiled once per process and shared (`Arc`) by every
//! [`JitPlant`] of that spec (cache keyed by the spec's fingerprint): setting a parameter only
//! recomputes the *pre* array (parameters and hoisted parameter-only values) of that plant,
//! so the Monte Carlos, which build one perturbed plant per sample on parallel threads,
//! compile nothing after the first sample.
//!
//! Each function (per thruster for the per-thruster ones) is compiled on its first call: a
//! simulation never pays for the Jacobians it does not evaluate (Cranelift takes about as long
//! per tape instruction for all of them, and the Jacobians are most of the instructions). The
//! host is checked when the plant is made; should Cranelift reject one function later, that
//! function is evaluated by the tape interpreter on the same tape (same results) instead.

use crate::compile::{Code, Compiler, JitError, Job, NativeFn, Slot};
use codegen::param_tapes::ParamTapes;
use codegen::vehicle::functions::{Input, Kind, FUNCTIONS};
use codegen::vehicle::{self, VehicleSystem};
use fathom_plant::{Plant, PlantError};
use model_spec::Model;
use std::cell::RefCell;
use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};
use std::time::{Duration, Instant};

/// Most slices a generated function takes or writes (`xdot_and_jacobians` writes 3).
const MAX_SLICES: usize = 4;

/// What every plant of one spec shares: metadata, the tapes and their machine code.
struct Shared {
    model: Model,
    fingerprint: String,
    dof_names: Vec<String>,
    state_names: Vec<String>,
    thruster_names: Vec<String>,
    param_names: Vec<String>,
    nominal: Vec<f64>,
    configuration: Vec<f64>,
    nd: usize,
    ns: usize,
    nt: usize,
    tapes: ParamTapes,
    /// `uses_at[i][j]`: position in `FUNCTIONS[i].inputs` of its `j`-th used input.
    uses_at: Vec<Vec<usize>>,
    /// `layout[i][k]`: where `tapes.functions[i][k]` reads its direct inputs and writes its
    /// outputs.
    layout: Vec<Vec<(Vec<Slot>, Vec<Slot>)>>,
    compiler: Compiler,
    /// `fns[i][k]`: the compiled `tapes.functions[i][k]`, made on first use (`None`: Cranelift
    /// failed on it, the tape is interpreted).
    fns: Vec<Vec<OnceLock<Option<NativeFn>>>>,
    /// Owns the memory `fns` point into (one module per compiled function).
    code: Mutex<Vec<Code>>,
    /// Time spent making the tapes.
    tapes_time: Duration,
    /// Total time spent in Cranelift so far.
    compile_time: Mutex<Duration>,
}

thread_local! {
    /// Tape registers and inputs for the interpreted fallback.
    static SCRATCH: RefCell<(Vec<f64>, Vec<f64>, Vec<f64>)> =
        const { RefCell::new((Vec::new(), Vec::new(), Vec::new())) };
}

impl Shared {
    /// The native code of `tapes.functions[i][k]`, compiled now if this is its first use.
    fn native(&self, i: usize, k: usize) -> Option<NativeFn> {
        *self.fns[i][k].get_or_init(|| {
            let (direct, outputs) = &self.layout[i][k];
            let f = &FUNCTIONS[i];
            let job = Job {
                name: match f.kind {
                    Kind::Model => f.name.to_string(),
                    Kind::PerThruster => format!("{}_{k}", f.name),
                },
                tape: &self.tapes.functions[i][k],
                direct: direct.clone(),
                outputs: outputs.clone(),
            };
            let t0 = Instant::now();
            let made = self.compiler.compile(std::slice::from_ref(&job));
            if let Ok(mut t) = self.compile_time.lock() {
                *t += t0.elapsed();
            }
            match made {
                Ok((code, fns)) => {
                    if let Ok(mut c) = self.code.lock() {
                        c.push(code);
                        fns.first().copied()
                    } else {
                        // Nowhere to keep the code alive: interpret (the code is freed).
                        None
                    }
                }
                Err(_) => None,
            }
        })
    }
}

/// Time spent making a spec's native code (wall clock).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BuildTime {
    /// Assembling the equations and building the tapes ([`ParamTapes::new`]).
    pub tapes: Duration,
    /// Cranelift so far: translating, optimizing and emitting the functions called so far
    /// (or all of them after [`JitPlant::compile_all`]).
    pub compile: Duration,
    /// Functions compiled so far.
    pub compiled: usize,
}

/// A vehicle model evaluated by JIT-compiled tapes; bit-identical to
/// [`codegen::tape::Tape::try_eval`] on the same tapes (`tests/bit_identical.rs`).
#[derive(Clone)]
pub struct JitPlant {
    shared: Arc<Shared>,
    /// Current parameter values, in `Plant::param` order.
    values: Vec<f64>,
    /// The parameters, then the hoisted parameter-only values ([`ParamTapes::pre_values`]).
    pre: Vec<f64>,
}

fn cache() -> &'static Mutex<HashMap<String, Arc<Shared>>> {
    static CACHE: OnceLock<Mutex<HashMap<String, Arc<Shared>>>> = OnceLock::new();
    CACHE.get_or_init(|| Mutex::new(HashMap::new()))
}

impl JitPlant {
    /// The JIT plant of `model` at its nominal parameters: compiled on first use in this
    /// process, shared afterwards.
    ///
    /// # Errors
    /// The equations could not be assembled, the host is not supported by Cranelift, or
    /// Cranelift failed ([`JitError`]); callers fall back to the tape interpreter.
    pub fn new(model: &Model) -> Result<JitPlant, JitError> {
        let fingerprint = codegen::fingerprint::fingerprint(model);
        let found = cache()
            .lock()
            .ok()
            .and_then(|c| c.get(&fingerprint).cloned());
        let shared = match found {
            Some(s) => s,
            None => {
                // Compiled outside the lock: two threads may both compile a new spec once,
                // the first insertion wins.
                let s = Arc::new(build_shared(model, fingerprint.clone())?);
                match cache().lock() {
                    Ok(mut c) => c.entry(fingerprint).or_insert(s).clone(),
                    Err(_) => s,
                }
            }
        };
        let values = shared.nominal.clone();
        let pre = shared
            .tapes
            .pre_values(&values)
            .map_err(|e| JitError::Tapes(e.to_string()))?;
        Ok(JitPlant {
            shared,
            values,
            pre,
        })
    }

    /// The model this plant evaluates (at its nominal parameters).
    pub fn model(&self) -> &Model {
        &self.shared.model
    }

    /// How long the tapes and the native code of this spec took to build so far (once per
    /// process: every plant of the spec shares them).
    pub fn build_time(&self) -> BuildTime {
        let s = &*self.shared;
        BuildTime {
            tapes: s.tapes_time,
            compile: s.compile_time.lock().map_or(Duration::ZERO, |t| *t),
            compiled: s.code.lock().map_or(0, |c| c.len()),
        }
    }

    /// Compile every function now (they are otherwise compiled on first use). Returns the
    /// number of functions Cranelift rejected (then interpreted: 0 on supported hosts).
    pub fn compile_all(&self) -> usize {
        let s = &*self.shared;
        let mut failed = 0;
        for (i, per) in s.fns.iter().enumerate() {
            for k in 0..per.len() {
                failed += usize::from(s.native(i, k).is_none());
            }
        }
        failed
    }

    /// The tapes that were compiled (for checking the native code against
    /// [`codegen::tape::Tape::try_eval`]).
    pub fn tapes(&self) -> &ParamTapes {
        &self.shared.tapes
    }

    /// The *pre* array at the current parameters: the input registers of every tape after
    /// its direct inputs.
    pub fn pre(&self) -> &[f64] {
        &self.pre
    }

    fn set_values(&mut self, values: Vec<f64>) -> Result<(), PlantError> {
        let pre = self
            .shared
            .tapes
            .pre_values(&values)
            .map_err(|_| PlantError::UnknownParameter)?;
        self.values = values;
        self.pre = pre;
        Ok(())
    }

    /// Evaluate model function `idx` of [`FUNCTIONS`]: `inputs` in the order of its
    /// `inputs`, `outputs` in the order of its `outputs`; NaN for any wrong length.
    fn eval_model(&self, idx: usize, inputs: &[&[f64]], outputs: &mut [&mut [f64]]) {
        let s = &*self.shared;
        let (nd, ns, nt) = (s.nd, s.ns, s.nt);
        let (Some(f), Some(uses_at), Some(tape)) = (
            FUNCTIONS.get(idx),
            s.uses_at.get(idx),
            s.tapes.functions.get(idx).and_then(|v| v.first()),
        ) else {
            outputs.iter_mut().for_each(|o| o.fill(f64::NAN));
            return;
        };
        let ok = inputs.len() == f.inputs.len()
            && outputs.len() == f.outputs.len()
            && outputs.len() <= MAX_SLICES
            && uses_at.len() <= MAX_SLICES
            && f.inputs
                .iter()
                .zip(inputs)
                .all(|(i, s)| Some(s.len()) == i.dim().map(|d| d.size(nd, ns, nt)))
            && f.outputs
                .iter()
                .zip(outputs.iter())
                .all(|(o, s)| s.len() == o.shape.len(nd, ns, nt));
        if !ok {
            outputs.iter_mut().for_each(|o| o.fill(f64::NAN));
            return;
        }
        let Some(native) = s.native(idx, 0) else {
            // Interpret the same tape.
            SCRATCH.with(|sc| {
                let mut sc = sc.borrow_mut();
                let (ins, regs, outs) = &mut *sc;
                ins.clear();
                for &at in uses_at {
                    ins.extend_from_slice(inputs[at]);
                }
                ins.extend_from_slice(&self.pre);
                outs.clear();
                outs.resize(tape.n_outputs(), 0.0);
                match tape.try_eval(ins, outs, regs) {
                    Ok(()) => {
                        let mut pos = 0;
                        for o in outputs.iter_mut() {
                            let n = o.len();
                            o.copy_from_slice(&outs[pos..pos + n]);
                            pos += n;
                        }
                    }
                    Err(_) => outputs.iter_mut().for_each(|o| o.fill(f64::NAN)),
                }
            });
            return;
        };
        let mut ins = [std::ptr::null::<f64>(); MAX_SLICES];
        for (p, &at) in ins.iter_mut().zip(uses_at) {
            *p = inputs[at].as_ptr();
        }
        let mut outs = [std::ptr::null_mut::<f64>(); MAX_SLICES];
        for (p, o) in outs.iter_mut().zip(outputs.iter_mut()) {
            *p = o.as_mut_ptr();
        }
        // SAFETY: the lengths were checked against the table: every slot the function reads
        // (`ins[j][o]`, `pre[i]`) or writes (`outs[j][o]`) is inside its slice, and `pre`
        // holds every parameter and hoisted value.
        unsafe { native(ins.as_ptr(), self.pre.as_ptr(), outs.as_ptr()) }
    }

    /// Evaluate per-thruster function `idx` of [`FUNCTIONS`] for thruster `k`.
    fn eval_thruster(&self, idx: usize, k: usize, n: f64, va: f64, out: &mut [f64]) {
        let s = &*self.shared;
        let tape = s.tapes.functions.get(idx).and_then(|v| v.get(k));
        let Some(tape) = tape.filter(|t| t.n_outputs() == out.len()) else {
            out.fill(f64::NAN);
            return;
        };
        if let Some(native) = s.native(idx, k) {
            let args = [n, va];
            let ins = [args.as_ptr()];
            let outs = [out.as_mut_ptr()];
            // SAFETY: a per-thruster tape reads `ins[0][0..2]` (n, V_a) and `pre`, and
            // writes `outs[0][0..len]`.
            unsafe { native(ins.as_ptr(), self.pre.as_ptr(), outs.as_ptr()) }
        } else {
            SCRATCH.with(|sc| {
                let mut sc = sc.borrow_mut();
                let (ins, regs, _) = &mut *sc;
                ins.clear();
                ins.extend_from_slice(&[n, va]);
                ins.extend_from_slice(&self.pre);
                if tape.try_eval(ins, out, regs).is_err() {
                    out.fill(f64::NAN);
                }
            });
        }
    }
}

/// Assemble, build the tapes, compile them.
fn build_shared(model: &Model, fingerprint: String) -> Result<Shared, JitError> {
    let t0 = Instant::now();
    let sys: VehicleSystem =
        vehicle::assemble(model).map_err(|e| JitError::Tapes(e.to_string()))?;
    let tapes = ParamTapes::new(&sys).map_err(|e| JitError::Tapes(e.to_string()))?;
    let t_tapes = t0.elapsed();
    let (nd, ns, nt) = (sys.n_dof(), sys.n_states(), sys.n_thrusters());
    let compiler = Compiler::host()?;
    let mut layout = Vec::with_capacity(FUNCTIONS.len());
    let mut uses_at = Vec::with_capacity(FUNCTIONS.len());
    for (i, f) in FUNCTIONS.iter().enumerate() {
        uses_at.push(
            f.uses
                .iter()
                .map(|u| f.inputs.iter().position(|i| i == u).unwrap_or(0))
                .collect(),
        );
        let mut per = Vec::with_capacity(tapes.functions[i].len());
        for tape in &tapes.functions[i] {
            let (direct, outputs): (Vec<Slot>, Vec<Slot>) = match f.kind {
                Kind::Model => {
                    let mut direct = Vec::new();
                    for (j, u) in f.uses.iter().enumerate() {
                        let len = u.symbols(&sys).len();
                        direct.extend((0..len).map(|o| slot(j, o)));
                    }
                    let mut outputs = Vec::new();
                    for (j, o) in f.outputs.iter().enumerate() {
                        outputs.extend((0..o.shape.len(nd, ns, nt)).map(|e| slot(j, e)));
                    }
                    (direct, outputs)
                }
                // `eval_thruster` passes [n, V_a].
                Kind::PerThruster => (
                    f.uses
                        .iter()
                        .map(|u| slot(0, usize::from(*u == Input::Inflow)))
                        .collect(),
                    (0..tape.n_outputs()).map(|e| slot(0, e)).collect(),
                ),
            };
            if direct.len() != tapes.n_direct[i] || outputs.len() != tape.n_outputs() {
                return Err(JitError::Tapes(format!(
                    "{}: the table's shapes do not match the tape",
                    f.name
                )));
            }
            per.push((direct, outputs));
        }
        layout.push(per);
    }
    let fns = tapes
        .functions
        .iter()
        .map(|per| per.iter().map(|_| OnceLock::new()).collect())
        .collect();
    let configuration = codegen::vehicle::configuration_values(model);
    let shared = Shared {
        fingerprint,
        dof_names: model.dofs.iter().map(|d| d.name().to_string()).collect(),
        state_names: model.state_names().iter().map(|s| s.to_string()).collect(),
        thruster_names: model.thrusters.iter().map(|t| t.name.clone()).collect(),
        param_names: sys.params.iter().map(|p| p.name.clone()).collect(),
        nominal: sys.params.iter().map(|p| p.nominal).collect(),
        configuration,
        nd,
        ns,
        nt,
        model: model.clone(),
        tapes,
        uses_at,
        layout,
        compiler,
        fns,
        code: Mutex::new(Vec::new()),
        tapes_time: t_tapes,
        compile_time: Mutex::new(Duration::ZERO),
    };
    // Check the whole path (code generation, executable memory) once, on the smallest
    // function, so that a host where it fails falls back to the interpreter at load time.
    let probe = FUNCTIONS
        .iter()
        .position(|f| f.name == "mass_matrix")
        .unwrap_or(0);
    if shared.native(probe, 0).is_none() {
        return Err(JitError::Cranelift(format!(
            "could not compile `{}`",
            FUNCTIONS[probe].name
        )));
    }
    Ok(shared)
}

fn slot(slice: usize, offset: usize) -> Slot {
    Slot {
        slice: slice as u32,
        offset: offset as u32,
    }
}

fn name_at(names: &[String], i: usize) -> &str {
    names.get(i).map_or("", String::as_str)
}

impl Plant for JitPlant {
    fn name(&self) -> &str {
        &self.shared.model.name
    }
    fn fingerprint(&self) -> &str {
        &self.shared.fingerprint
    }
    fn n_dof(&self) -> usize {
        self.shared.nd
    }
    /// 2·nd plus one speed state per thruster with a motor lag.
    fn n_states(&self) -> usize {
        self.shared.ns
    }
    fn n_thrusters(&self) -> usize {
        self.shared.nt
    }
    fn dof_name(&self, i: usize) -> &str {
        name_at(&self.shared.dof_names, i)
    }
    fn state_name(&self, i: usize) -> &str {
        name_at(&self.shared.state_names, i)
    }
    fn thruster_name(&self, k: usize) -> &str {
        name_at(&self.shared.thruster_names, k)
    }
    fn n_params(&self) -> usize {
        self.values.len()
    }
    fn param_name(&self, i: usize) -> &str {
        name_at(&self.shared.param_names, i)
    }
    fn param(&self, i: usize) -> f64 {
        self.values.get(i).copied().unwrap_or(f64::NAN)
    }
    /// Recomputes the hoisted parameter-only values (no compilation).
    fn set_param(&mut self, i: usize, v: f64) -> Result<(), PlantError> {
        let mut values = self.values.clone();
        fathom_plant::adapt::set_checked(&mut values, i, v)?;
        self.set_values(values)
    }
    /// Checks every entry, then recomputes the hoisted values once.
    fn set_params_by_name(&mut self, given: &[(&str, f64)]) -> Result<(), PlantError> {
        let mut values = self.values.clone();
        fathom_plant::adapt::set_checked_by_name(&mut values, given, |n| self.param_index(n))?;
        self.set_values(values)
    }
    fn configuration_matrix(&self, out: &mut [f64]) {
        fathom_plant::adapt::put(&self.shared.configuration, out)
    }
    fn max_speed(&self, k: usize) -> Option<f64> {
        self.shared.model.thrusters.get(k).and_then(|t| t.max_speed)
    }
    fn motor_time_constant(&self, k: usize) -> Option<f64> {
        self.shared
            .model
            .thrusters
            .get(k)
            .and_then(|t| t.motor_time_constant)
    }

    fathom_plant::plant_functions_by_index!(eval_model, eval_thruster);
}

#[cfg(test)]
mod tests;
