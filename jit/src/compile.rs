//! A [`Tape`] translated instruction by instruction into one Cranelift function.
//!
//! Every tape register is one SSA value of a single straight-line block (the tape is single
//! assignment already), so no Cranelift `Variable`s are needed. Each instruction becomes the
//! IEEE operation the tape interpreter performs, in the same operand order:
//! `+ − × ÷` and `√` are native (`fadd`, `fsub`, `fmul`, `fdiv`, `sqrt`; Cranelift neither
//! contracts to FMA nor reassociates), `powi` is the same square-and-multiply chain as
//! [`codegen::ops::powi`], `abs`/`sign`/`min`/`max`/`select` are ordered `fcmp`s and
//! `select`s written like their definitions in [`codegen::ops`], and `sin`, `cos`,
//! `sin_cos`, `atan2` call the `extern "C"` shims below, which call the very `f64` methods the
//! tape interpreter calls, and a piecewise cubic calls a shim with the address of the tape's
//! curve (which [`Code`] keeps alive), which calls [`Piecewise::eval`] as the tape does. So a
//! compiled tape and [`Tape::try_eval`] agree bit for bit.
//!
//! The compiled function is `extern "C" fn(ins: *const *const f64, pre: *const f64,
//! outs: *const *mut f64)`: input register `i` of the tape is read from
//! `ins[p][o]` for its [`Slot`] `(p, o)`, or, past the direct inputs, from `pre[i − n_direct]`
//! (the runtime parameters and the parameter-only values hoisted out of the tapes), and output
//! `j` is written to `outs[p][o]` for its output slot.

use codegen::Piecewise;
use codegen::{Op, Tape};
use cranelift_codegen::ir::condcodes::FloatCC;
use cranelift_codegen::ir::{
    types, AbiParam, InstBuilder, MemFlagsData, StackSlotData, StackSlotKind, UserFuncName, Value,
};
use cranelift_codegen::settings::{self, Configurable};
use cranelift_frontend::{FunctionBuilder, FunctionBuilderContext};
use cranelift_jit::{JITBuilder, JITModule};
use cranelift_module::{default_libcall_names, FuncId, Linkage, Module};
use std::sync::Arc;

/// Why native code could not be produced.
#[derive(Debug, Clone, thiserror::Error)]
pub enum JitError {
    /// Cranelift does not support the host machine.
    #[error("the host machine is not supported by Cranelift: {0}")]
    UnsupportedHost(String),
    /// Cranelift rejected a setting or a function (a bug of this crate).
    #[error("Cranelift: {0}")]
    Cranelift(String),
    /// The tapes could not be built (the equations could not be assembled).
    #[error("{0}")]
    Tapes(String),
}

/// Where one value lives: element `offset` of the slice at position `slice` of the pointer
/// array (`ins` or `outs`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Slot {
    /// Index into the pointer array.
    pub slice: u32,
    /// Element index into that slice.
    pub offset: u32,
}

/// The compiled function's type.
pub type NativeFn = unsafe extern "C" fn(*const *const f64, *const f64, *const *mut f64);

/// What to compile: a tape and where its inputs and outputs live.
pub struct Job<'a> {
    /// Function name (for Cranelift's symbol table and profilers).
    pub name: String,
    /// The tape.
    pub tape: &'a Tape,
    /// Where each of the first `direct.len()` input registers is read from `ins`; the
    /// remaining inputs come from `pre` in order.
    pub direct: Vec<Slot>,
    /// Where each output is written in `outs`.
    pub outputs: Vec<Slot>,
}

/// `f64::sin`, as the tape interpreter calls it.
extern "C" fn fathom_jit_sin(x: f64) -> f64 {
    x.sin()
}

/// `f64::cos`, as the tape interpreter calls it.
extern "C" fn fathom_jit_cos(x: f64) -> f64 {
    x.cos()
}

/// `f64::atan2(y, x)`, as the tape interpreter calls it.
extern "C" fn fathom_jit_atan2(y: f64, x: f64) -> f64 {
    y.atan2(x)
}

/// `f64::sin_cos`, as the tape interpreter calls it: `out[0] = sin x`, `out[1] = cos x`.
///
/// # Safety
/// `out` points to two writable `f64`s (a stack slot of the compiled function).
unsafe extern "C" fn fathom_jit_sin_cos(x: f64, out: *mut f64) {
    let (s, c) = x.sin_cos();
    // SAFETY: the compiled caller passes the address of its 16-byte stack slot.
    unsafe {
        *out = s;
        *out.add(1) = c;
    }
}

/// [`codegen::ops::piecewise`] on a curve of a tape, as the tape interpreter calls it.
///
/// # Safety
/// `curve` points to a live [`Piecewise`] (one of the tapes' curves, which [`Code`] keeps
/// alive for as long as the compiled functions exist).
unsafe extern "C" fn fathom_jit_piecewise(x: f64, curve: *const Piecewise, order: u32) -> f64 {
    // SAFETY: the compiled caller passes the address of an `Arc`'d curve that `Code` holds.
    let curve = unsafe { &*curve };
    curve.eval(x, order)
}

/// The JIT module owning the machine code; the code is freed when this is dropped.
pub struct Code {
    module: Option<JITModule>,
    /// The curves the compiled functions read by address (kept alive with the code).
    _curves: Vec<Arc<Piecewise>>,
}

// SAFETY: after `finalize_definitions` the module is never used again except to free its
// memory in `drop` (which needs `&mut self`, so no other reference exists then); the
// compiled functions are pure (they read their arguments, write their outputs, and call
// only the pure shims above), so calling them from several threads at once is sound.
unsafe impl Send for Code {}
// SAFETY: see `Send`: no method of `Code` touches the module through `&self`.
unsafe impl Sync for Code {}

impl Drop for Code {
    fn drop(&mut self) {
        if let Some(m) = self.module.take() {
            // SAFETY: the function pointers into this memory are owned by the same `Arc`'d
            // structure as this `Code` and die with it.
            unsafe { m.free_memory() };
        }
    }
}

fn cl(e: impl std::fmt::Display) -> JitError {
    JitError::Cranelift(e.to_string())
}

/// The host's instruction set with this crate's Cranelift settings (`opt_level = speed`),
/// made once and shared by every compilation.
#[derive(Clone)]
pub struct Compiler {
    isa: cranelift_codegen::isa::OwnedTargetIsa,
}

impl Compiler {
    /// The compiler for the host machine.
    ///
    /// # Errors
    /// [`JitError::UnsupportedHost`] when Cranelift has no backend for this machine.
    pub fn host() -> Result<Compiler, JitError> {
        let mut flags = settings::builder();
        flags.set("opt_level", "speed").map_err(cl)?;
        flags.set("use_colocated_libcalls", "false").map_err(cl)?;
        flags.set("is_pic", "false").map_err(cl)?;
        let isa = cranelift_native::builder()
            .map_err(|e| JitError::UnsupportedHost(e.to_string()))?
            .finish(settings::Flags::new(flags))
            .map_err(cl)?;
        Ok(Compiler { isa })
    }

    /// Compile `jobs` into one module: the machine code and one function pointer per job.
    ///
    /// # Errors
    /// Cranelift rejecting a function.
    pub fn compile(&self, jobs: &[Job<'_>]) -> Result<(Code, Vec<NativeFn>), JitError> {
        let mut builder = JITBuilder::with_isa(self.isa.clone(), default_libcall_names());
        builder.symbol("fathom_jit_sin", fathom_jit_sin as *const u8);
        builder.symbol("fathom_jit_cos", fathom_jit_cos as *const u8);
        builder.symbol("fathom_jit_atan2", fathom_jit_atan2 as *const u8);
        builder.symbol("fathom_jit_sin_cos", fathom_jit_sin_cos as *const u8);
        builder.symbol("fathom_jit_piecewise", fathom_jit_piecewise as *const u8);
        let mut module = JITModule::new(builder);
        match define_all(&mut module, jobs) {
            Ok(ids) => {
                let fns = ids
                    .into_iter()
                    .map(|id| {
                        let p = module.get_finalized_function(id);
                        // SAFETY: `p` is the finalized code of a function declared with the
                        // signature `NativeFn` describes (three pointer arguments, no return).
                        unsafe { std::mem::transmute::<*const u8, NativeFn>(p) }
                    })
                    .collect();
                let curves = jobs
                    .iter()
                    .flat_map(|j| j.tape.curves().iter().cloned())
                    .collect();
                Ok((
                    Code {
                        module: Some(module),
                        _curves: curves,
                    },
                    fns,
                ))
            }
            Err(e) => {
                // SAFETY: no pointer into this module's memory was handed out.
                unsafe { module.free_memory() };
                Err(e)
            }
        }
    }
}

/// The math-library shims, declared in the module.
struct Shims {
    sin: FuncId,
    cos: FuncId,
    atan2: FuncId,
    sin_cos: FuncId,
    piecewise: FuncId,
}

fn define_all(module: &mut JITModule, jobs: &[Job<'_>]) -> Result<Vec<FuncId>, JitError> {
    let ptr = module.target_config().pointer_type();
    let f64_sig = |module: &JITModule, n: usize| {
        let mut s = module.make_signature();
        s.params.extend((0..n).map(|_| AbiParam::new(types::F64)));
        s.returns.push(AbiParam::new(types::F64));
        s
    };
    let unary = f64_sig(module, 1);
    let binary = f64_sig(module, 2);
    let mut sc = module.make_signature();
    sc.params.push(AbiParam::new(types::F64));
    sc.params.push(AbiParam::new(ptr));
    let mut pw = module.make_signature();
    pw.params.push(AbiParam::new(types::F64));
    pw.params.push(AbiParam::new(ptr));
    pw.params.push(AbiParam::new(types::I32));
    pw.returns.push(AbiParam::new(types::F64));
    let shims = Shims {
        sin: module
            .declare_function("fathom_jit_sin", Linkage::Import, &unary)
            .map_err(cl)?,
        cos: module
            .declare_function("fathom_jit_cos", Linkage::Import, &unary)
            .map_err(cl)?,
        atan2: module
            .declare_function("fathom_jit_atan2", Linkage::Import, &binary)
            .map_err(cl)?,
        sin_cos: module
            .declare_function("fathom_jit_sin_cos", Linkage::Import, &sc)
            .map_err(cl)?,
        piecewise: module
            .declare_function("fathom_jit_piecewise", Linkage::Import, &pw)
            .map_err(cl)?,
    };
    let mut sig = module.make_signature();
    for _ in 0..3 {
        sig.params.push(AbiParam::new(ptr));
    }
    let mut ctx = module.make_context();
    let mut fctx = FunctionBuilderContext::new();
    let mut ids = Vec::with_capacity(jobs.len());
    for job in jobs {
        let id = module
            .declare_function(&job.name, Linkage::Local, &sig)
            .map_err(cl)?;
        ctx.func.signature = sig.clone();
        ctx.func.name = UserFuncName::user(0, id.as_u32());
        build_body(module, &mut ctx.func, &mut fctx, &shims, job)?;
        module
            .define_function(id, &mut ctx)
            .map_err(|e| JitError::Cranelift(format!("{}: {e:?}", job.name)))?;
        module.clear_context(&mut ctx);
        ids.push(id);
    }
    module.finalize_definitions().map_err(cl)?;
    Ok(ids)
}

/// The registers any instruction or output reads.
fn read_registers(tape: &Tape) -> Vec<bool> {
    let mut used = vec![false; tape.n_registers()];
    let mut mark = |r: u32| used[r as usize] = true;
    for op in tape.instructions() {
        match *op {
            Op::Add(a, b)
            | Op::Sub(a, b)
            | Op::NegSub(a, b)
            | Op::Mul(a, b)
            | Op::Div(a, b)
            | Op::Atan2(a, b)
            | Op::Min(a, b)
            | Op::Max(a, b) => {
                mark(a);
                mark(b);
            }
            Op::Neg(a)
            | Op::Powi(a, _)
            | Op::Sqrt(a)
            | Op::Sin(a)
            | Op::Cos(a)
            | Op::SinCos(a)
            | Op::Abs(a)
            | Op::Sign(a)
            | Op::Piecewise(a, ..) => mark(a),
            Op::Select(c, a, b) => {
                mark(c);
                mark(a);
                mark(b);
            }
            Op::Pair => {}
        }
    }
    for &r in tape.output_registers() {
        mark(r);
    }
    used
}

fn build_body(
    module: &mut JITModule,
    func: &mut cranelift_codegen::ir::Function,
    fctx: &mut FunctionBuilderContext,
    shims: &Shims,
    job: &Job<'_>,
) -> Result<(), JitError> {
    let tape = job.tape;
    let config = module.target_config();
    let ptr = config.pointer_type();
    let mut b = FunctionBuilder::new(func, fctx);
    let block = b.create_block();
    b.append_block_params_for_function_params(block);
    b.switch_to_block(block);
    let params = b.block_params(block).to_vec();
    let (ins, pre, outs) = (params[0], params[1], params[2]);
    // The arguments are valid, aligned and never alias the code's own memory.
    let mem = MemFlagsData::trusted();
    let sin = module.declare_func_in_func(shims.sin, b.func);
    let cos = module.declare_func_in_func(shims.cos, b.func);
    let atan2 = module.declare_func_in_func(shims.atan2, b.func);
    let sin_cos = module.declare_func_in_func(shims.sin_cos, b.func);
    let piecewise = module.declare_func_in_func(shims.piecewise, b.func);

    let used = read_registers(tape);
    let n_in = tape.n_inputs();
    let consts = tape.constants();
    let mut reg: Vec<Option<Value>> = vec![None; tape.n_registers()];
    // Inputs: read once each, only when some instruction or output reads them.
    let mut slice_ptr: Vec<Option<Value>> = Vec::new();
    for (i, r) in reg.iter_mut().enumerate().take(n_in) {
        if !used[i] {
            continue;
        }
        let v = if let Some(s) = job.direct.get(i) {
            let k = s.slice as usize;
            if slice_ptr.len() <= k {
                slice_ptr.resize(k + 1, None);
            }
            let base = match slice_ptr[k] {
                Some(p) => p,
                None => {
                    let p = b
                        .ins()
                        .load(ptr, mem, ins, (k * ptr.bytes() as usize) as i32);
                    slice_ptr[k] = Some(p);
                    p
                }
            };
            b.ins().load(types::F64, mem, base, (s.offset * 8) as i32)
        } else {
            let j = i - job.direct.len();
            b.ins().load(types::F64, mem, pre, (j * 8) as i32)
        };
        *r = Some(v);
    }
    for (k, &c) in consts.iter().enumerate() {
        if used[n_in + k] {
            reg[n_in + k] = Some(b.ins().f64const(c));
        }
    }
    let first = n_in + consts.len();
    let zero = b.ins().f64const(0.0);
    let one = b.ins().f64const(1.0);
    let minus_one = b.ins().f64const(-1.0);
    let slot = tape
        .instructions()
        .iter()
        .any(|op| matches!(op, Op::SinCos(_)))
        .then(|| b.create_sized_stack_slot(StackSlotData::new(StackSlotKind::ExplicitSlot, 16, 3)));
    let value = |reg: &[Option<Value>], r: u32| {
        reg[r as usize].ok_or_else(|| {
            JitError::Cranelift(format!(
                "{}: register {r} read before it is written",
                job.name
            ))
        })
    };
    for (k, op) in tape.instructions().iter().enumerate() {
        let v = |r: u32| value(&reg, r);
        let out = match *op {
            Op::Pair => continue,
            Op::SinCos(a) => {
                let Some(ss) = slot else {
                    unreachable!("a stack slot is made when the tape has a SinCos")
                };
                let a = v(a)?;
                let addr = b.ins().stack_addr(ptr, ss, 0);
                b.ins().call(sin_cos, &[a, addr]);
                let s = b.ins().load(types::F64, mem, addr, 0);
                let c = b.ins().load(types::F64, mem, addr, 8);
                reg[first + k + 1] = Some(c);
                s
            }
            Op::Add(x, y) => {
                let (x, y) = (v(x)?, v(y)?);
                b.ins().fadd(x, y)
            }
            Op::Sub(x, y) => {
                let (x, y) = (v(x)?, v(y)?);
                b.ins().fsub(x, y)
            }
            Op::NegSub(x, y) => {
                let (x, y) = (v(x)?, v(y)?);
                let nx = b.ins().fneg(x);
                b.ins().fsub(nx, y)
            }
            Op::Mul(x, y) => {
                let (x, y) = (v(x)?, v(y)?);
                b.ins().fmul(x, y)
            }
            Op::Div(x, y) => {
                let (x, y) = (v(x)?, v(y)?);
                b.ins().fdiv(x, y)
            }
            Op::Neg(x) => {
                let x = v(x)?;
                b.ins().fneg(x)
            }
            Op::Powi(x, n) => {
                let x = v(x)?;
                if n == 0 {
                    one
                } else if n > 0 {
                    powi_pos(&mut b, x, n.unsigned_abs())
                } else {
                    let p = powi_pos(&mut b, x, n.unsigned_abs());
                    b.ins().fdiv(one, p)
                }
            }
            Op::Sqrt(x) => {
                let x = v(x)?;
                b.ins().sqrt(x)
            }
            Op::Sin(x) => {
                let x = v(x)?;
                let call = b.ins().call(sin, &[x]);
                b.inst_results(call)[0]
            }
            Op::Cos(x) => {
                let x = v(x)?;
                let call = b.ins().call(cos, &[x]);
                b.inst_results(call)[0]
            }
            Op::Atan2(y, x) => {
                let (y, x) = (v(y)?, v(x)?);
                let call = b.ins().call(atan2, &[y, x]);
                b.inst_results(call)[0]
            }
            Op::Abs(x) => {
                // if x < 0 { −x } else { x }  (abs(−0) = −0, abs(NaN) = NaN as given)
                let x = v(x)?;
                let neg = b.ins().fneg(x);
                let lt = b.ins().fcmp(FloatCC::LessThan, x, zero);
                b.ins().select(lt, neg, x)
            }
            Op::Sign(x) => {
                // if x > 0 { 1 } else if x < 0 { −1 } else { x }
                let x = v(x)?;
                let lt = b.ins().fcmp(FloatCC::LessThan, x, zero);
                let inner = b.ins().select(lt, minus_one, x);
                let gt = b.ins().fcmp(FloatCC::GreaterThan, x, zero);
                b.ins().select(gt, one, inner)
            }
            Op::Min(x, y) => {
                // if y < x { y } else { x }
                let (x, y) = (v(x)?, v(y)?);
                let lt = b.ins().fcmp(FloatCC::LessThan, y, x);
                b.ins().select(lt, y, x)
            }
            Op::Max(x, y) => {
                // if y > x { y } else { x }
                let (x, y) = (v(x)?, v(y)?);
                let gt = b.ins().fcmp(FloatCC::GreaterThan, y, x);
                b.ins().select(gt, y, x)
            }
            Op::Select(c, x, y) => {
                // if c > 0 { x } else { y }
                let (c, x, y) = (v(c)?, v(x)?, v(y)?);
                let gt = b.ins().fcmp(FloatCC::GreaterThan, c, zero);
                b.ins().select(gt, x, y)
            }
            Op::Piecewise(x, curve, order) => {
                // the shim on the tape's curve, by address (`Code` keeps it alive)
                let x = v(x)?;
                let Some(c) = tape.curves().get(curve as usize) else {
                    return Err(JitError::Cranelift(format!(
                        "{}: curve {curve} is not one of the tape's",
                        job.name
                    )));
                };
                let addr = b.ins().iconst(ptr, Arc::as_ptr(c) as i64);
                let order = b.ins().iconst(types::I32, i64::from(order));
                let call = b.ins().call(piecewise, &[x, addr, order]);
                b.inst_results(call)[0]
            }
        };
        reg[first + k] = Some(out);
    }
    if job.outputs.len() != tape.n_outputs() {
        return Err(JitError::Cranelift(format!(
            "{}: {} output slots for {} outputs",
            job.name,
            job.outputs.len(),
            tape.n_outputs()
        )));
    }
    let mut out_ptr: Vec<Option<Value>> = Vec::new();
    for (s, &r) in job.outputs.iter().zip(tape.output_registers()) {
        let val = value(&reg, r)?;
        let k = s.slice as usize;
        if out_ptr.len() <= k {
            out_ptr.resize(k + 1, None);
        }
        let base = match out_ptr[k] {
            Some(p) => p,
            None => {
                let p = b
                    .ins()
                    .load(ptr, mem, outs, (k * ptr.bytes() as usize) as i32);
                out_ptr[k] = Some(p);
                p
            }
        };
        b.ins().store(mem, val, base, (s.offset * 8) as i32);
    }
    b.ins().return_(&[]);
    b.seal_all_blocks();
    b.finalize(config);
    Ok(())
}

/// [`codegen::ops::powi_pos`] as instructions: `x^1 = x`, `x^(2k) = (x^k)²`,
/// `x^(2k+1) = x^(2k)·x`.
fn powi_pos(b: &mut FunctionBuilder<'_>, x: Value, n: u32) -> Value {
    if n <= 1 {
        x
    } else if n & 1 == 0 {
        let h = powi_pos(b, x, n / 2);
        b.ins().fmul(h, h)
    } else {
        let p = powi_pos(b, x, n - 1);
        b.ins().fmul(p, x)
    }
}
