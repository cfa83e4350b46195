//! [`JitPlant`]: a vehicle model whose generated functions are the JIT-compiled tapes of
//! [`codegen::ParamTapes`], as a [`fathom_plant::Plant`].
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
//!
//! A plant is a [`codegen::Interpreter`] (the spec's metadata, its parameter values
//! and pre array, the tapes, all shared with the interpreter of the spec) plus the native
//! code of those tapes: parameters, names and sizes are the interpreter's, and the native
//! functions read its pre array.

use crate::compile::{Code, Compiler, JitError, Job, NativeFn, Slot};
use codegen::vehicle::functions::{Input, Kind, FUNCTIONS};
use codegen::Interpreter;
use codegen::ParamTapes;
use fathom_plant::{Plant, PlantError};
use model_spec::Model;
use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};
use std::time::{Duration, Instant};

/// Most slices a generated function takes or writes (`xdot_and_jacobians` writes 3).
const MAX_SLICES: usize = 4;

/// What every plant of one spec shares: the tapes and their machine code.
struct Shared {
    /// The interpreter's tapes of the spec (the same `Arc`).
    tapes: Arc<ParamTapes>,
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
/// [`codegen::Tape::try_eval`] on the same tapes (`jit/src/plant/tests.rs`).
#[derive(Clone)]
pub struct JitPlant {
    shared: Arc<Shared>,
    /// The spec's interpreter: metadata, parameter values, the pre array the native code
    /// reads, and the evaluation of a function Cranelift rejected.
    interp: Interpreter,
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
        let t0 = Instant::now();
        let interp = Interpreter::new(model).map_err(|e| JitError::Tapes(e.to_string()))?;
        let t_tapes = t0.elapsed();
        let fingerprint = interp.fingerprint().to_string();
        let found = cache()
            .lock()
            .ok()
            .and_then(|c| c.get(&fingerprint).cloned());
        let shared = match found {
            Some(s) => s,
            None => {
                // Compiled outside the lock: two threads may both compile a new spec once,
                // the first insertion wins.
                let s = Arc::new(build_shared(&interp, t_tapes)?);
                match cache().lock() {
                    Ok(mut c) => c.entry(fingerprint).or_insert(s).clone(),
                    Err(_) => s,
                }
            }
        };
        // The native code reads the pre array by index: it must be of these tapes.
        let t = &shared.tapes;
        if interp.pre().len() != t.n_params + t.hoist.n_outputs() {
            return Err(JitError::Tapes(
                "the interpreter's pre array does not fit the compiled tapes".into(),
            ));
        }
        Ok(JitPlant { shared, interp })
    }

    /// The model this plant evaluates (at its nominal parameters).
    pub fn model(&self) -> &Model {
        self.interp.model()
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
    /// [`codegen::Tape::try_eval`]).
    pub fn tapes(&self) -> &ParamTapes {
        &self.shared.tapes
    }

    /// The *pre* array at the current parameters: the input registers of every tape after
    /// its direct inputs.
    pub fn pre(&self) -> &[f64] {
        self.interp.pre()
    }

    /// Evaluate model function `idx` of [`FUNCTIONS`]: `inputs` in the order of its
    /// `inputs`, `outputs` in the order of its `outputs`; NaN for any wrong length.
    fn eval_model(&self, idx: usize, inputs: &[&[f64]], outputs: &mut [&mut [f64]]) {
        let s = &*self.shared;
        let (Some(f), Some(uses_at), Some(_)) = (
            FUNCTIONS.get(idx),
            s.uses_at.get(idx),
            s.tapes.functions.get(idx).and_then(|v| v.first()),
        ) else {
            outputs.iter_mut().for_each(|o| o.fill(f64::NAN));
            return;
        };
        let sizes = (self.n_dof(), self.n_states(), self.n_thrusters());
        let ok = outputs.len() <= MAX_SLICES
            && uses_at.len() <= MAX_SLICES
            && f.fits(inputs, outputs, sizes);
        if !ok {
            outputs.iter_mut().for_each(|o| o.fill(f64::NAN));
            return;
        }
        let Some(native) = s.native(idx, 0) else {
            // Interpret the same tape.
            self.interp.eval_model(idx, inputs, outputs);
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
        unsafe { native(ins.as_ptr(), self.interp.pre().as_ptr(), outs.as_ptr()) }
    }

    /// Evaluate per-thruster function `idx` of [`FUNCTIONS`] for thruster `k`.
    fn eval_thruster(&self, idx: usize, k: usize, n: f64, va: f64, out: &mut [f64]) {
        let s = &*self.shared;
        let tape = s.tapes.functions.get(idx).and_then(|v| v.get(k));
        if tape.is_none_or(|t| t.n_outputs() != out.len()) {
            out.fill(f64::NAN);
            return;
        }
        if let Some(native) = s.native(idx, k) {
            let args = [n, va];
            let ins = [args.as_ptr()];
            let outs = [out.as_mut_ptr()];
            // SAFETY: a per-thruster tape reads `ins[0][0..2]` (n, V_a) and `pre`, and
            // writes `outs[0][0..len]`.
            unsafe { native(ins.as_ptr(), self.interp.pre().as_ptr(), outs.as_ptr()) }
        } else {
            self.interp.eval_thruster(idx, k, n, va, out);
        }
    }
}

/// The layout and (lazily) the native code of `interp`'s tapes.
fn build_shared(interp: &Interpreter, tapes_time: Duration) -> Result<Shared, JitError> {
    let tapes = interp
        .param_tapes()
        .cloned()
        .ok_or_else(|| JitError::Tapes("the interpreter has no runtime-parameter tapes".into()))?;
    let (nd, ns, nt) = (interp.n_dof(), interp.n_states(), interp.n_thrusters());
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
                        let len = u.dim().map_or(0, |d| d.size(nd, ns, nt));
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
    let shared = Shared {
        tapes,
        uses_at,
        layout,
        compiler,
        fns,
        code: Mutex::new(Vec::new()),
        tapes_time,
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

impl Plant for JitPlant {
    fn name(&self) -> &str {
        self.interp.name()
    }
    fn fingerprint(&self) -> &str {
        self.interp.fingerprint()
    }
    fn n_dof(&self) -> usize {
        self.interp.n_dof()
    }
    /// 2·nd plus one speed state per thruster with a motor lag.
    fn n_states(&self) -> usize {
        self.interp.n_states()
    }
    fn n_thrusters(&self) -> usize {
        self.interp.n_thrusters()
    }
    fn dof_name(&self, i: usize) -> &str {
        self.interp.dof_name(i)
    }
    fn state_name(&self, i: usize) -> &str {
        self.interp.state_name(i)
    }
    fn thruster_name(&self, k: usize) -> &str {
        self.interp.thruster_name(k)
    }
    fn n_params(&self) -> usize {
        self.interp.n_params()
    }
    fn param_name(&self, i: usize) -> &str {
        self.interp.param_name(i)
    }
    fn param(&self, i: usize) -> f64 {
        self.interp.param(i)
    }
    /// Recomputes the hoisted parameter-only values (no compilation).
    fn set_param(&mut self, i: usize, v: f64) -> Result<(), PlantError> {
        self.interp.set_param(i, v)
    }
    /// Checks every entry, then recomputes the hoisted values once.
    fn set_params_by_name(&mut self, given: &[(&str, f64)]) -> Result<(), PlantError> {
        self.interp.set_params_by_name(given)
    }
    fn configuration_matrix(&self, out: &mut [f64]) {
        self.interp.configuration_matrix(out)
    }
    fn max_speed(&self, k: usize) -> Option<f64> {
        self.interp.max_speed(k)
    }
    fn motor_time_constant(&self, k: usize) -> Option<f64> {
        self.interp.motor_time_constant(k)
    }

    fathom_plant::plant_functions_by_index!(eval_model, eval_thruster);
}

#[cfg(test)]
mod tests;
