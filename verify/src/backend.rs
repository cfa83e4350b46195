//! Loading a vehicle model by spec path: the compiled (generated) code when the spec was
//! compiled in, otherwise the JIT (`fathom-jit`: the interpreter's tapes compiled to native
//! code with Cranelift at load time), or, on request or when the JIT is unavailable on this
//! host, the tape interpreter over the same expression graph.
//!
//! A spec counts as compiled in when its validated model has the same fingerprint
//! (`codegen::fingerprint`) as a module of the `generated` crate, found through that crate's
//! registry (`generated::compiled`, written by `codegen::Builder::registry`): adding a
//! spec to `generated/build.rs` is all it takes. Editing the spec file without rebuilding
//! therefore falls back to the JIT instead of running stale code.

use crate::model::VehicleModel;
use codegen::Interpreter;
use fathom_jit::JitPlant;
use model_spec::Model;
use std::path::Path;

/// Which engine evaluates the model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Backend {
    /// Code generated at build time by the `generated` crate.
    Compiled,
    /// The interpreter's tapes compiled to native code at load time (`fathom-jit`, any spec;
    /// bit-identical to the tape interpreter on the same tapes).
    Jit,
    /// The codegen interpreter over the expression graph (any spec).
    Interpreter,
}

impl Backend {
    /// `"compiled"`, `"jit"` or `"interpreter"` (the CLI's spelling, and the JSON
    /// `"backend"` value).
    pub fn as_str(self) -> &'static str {
        match self {
            Backend::Compiled => "compiled",
            Backend::Jit => "jit",
            Backend::Interpreter => "interpreter",
        }
    }
}

impl std::fmt::Display for Backend {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl std::str::FromStr for Backend {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "compiled" => Ok(Backend::Compiled),
            "jit" => Ok(Backend::Jit),
            "interpreter" => Ok(Backend::Interpreter),
            _ => Err(format!(
                "unknown backend `{s}` (expected `compiled`, `jit` or `interpreter`)"
            )),
        }
    }
}

/// Errors loading a model.
#[derive(Debug, thiserror::Error)]
pub enum BackendError {
    /// The spec could not be read or is invalid (located).
    #[error("{0}")]
    Spec(#[from] model_spec::SpecError),
    /// The interpreter could not be built for the spec.
    #[error("{0}")]
    Interp(#[from] codegen::InterpError),
    /// Anything else (e.g. `--backend compiled` for a spec that is not compiled in).
    #[error("{0}")]
    Other(String),
}

/// Load the spec at `spec` and return a model on `backend` (default: compiled when the spec
/// was compiled in, else the JIT).
pub fn load_model(
    spec: &Path,
    backend: Option<Backend>,
) -> Result<Box<dyn VehicleModel>, BackendError> {
    load_model_on(spec, backend).map(|(m, _)| m)
}

/// [`load_model`], also saying which backend was chosen.
pub fn load_model_on(
    spec: &Path,
    backend: Option<Backend>,
) -> Result<(Box<dyn VehicleModel>, Backend), BackendError> {
    let model = model_spec::load(spec)?;
    resolve(&model, backend)
}

/// A model on `backend` for an already-loaded spec.
pub fn model_on(
    model: &Model,
    backend: Option<Backend>,
) -> Result<Box<dyn VehicleModel>, BackendError> {
    resolve(model, backend).map(|(m, _)| m)
}

/// A model on `backend` (default: compiled when compiled in, else the JIT) and the backend
/// chosen. When the JIT cannot compile on this host, the interpreter is used instead, with a
/// note on standard error, and the backend returned says so.
pub fn resolve(
    model: &Model,
    backend: Option<Backend>,
) -> Result<(Box<dyn VehicleModel>, Backend), BackendError> {
    match backend {
        Some(Backend::Interpreter) => return Ok((interpreted(model)?, Backend::Interpreter)),
        Some(Backend::Jit) => return jit_or_interpreter(model),
        Some(Backend::Compiled) | None => {}
    }
    match (backend, compiled_for(model)) {
        (_, Some(m)) => Ok((m, Backend::Compiled)),
        (None, None) => jit_or_interpreter(model),
        (Some(_), None) => Err(BackendError::Other(format!(
            "vehicle `{}` is not compiled into this build of fathom (or its spec changed since); \
             use `--backend jit` or `--backend interpreter`, or add the spec to generated/build.rs",
            model.name
        ))),
    }
}

/// The JIT plant of `model`, or the interpreter (with a note, once per process) when the JIT
/// fails on this host.
fn jit_or_interpreter(model: &Model) -> Result<(Box<dyn VehicleModel>, Backend), BackendError> {
    match jitted(model) {
        Ok(m) => Ok((m, Backend::Jit)),
        Err(e) => {
            static NOTE: std::sync::Once = std::sync::Once::new();
            NOTE.call_once(|| {
                eprintln!("note: the JIT is unavailable ({e}); using the tape interpreter")
            });
            Ok((interpreted(model)?, Backend::Interpreter))
        }
    }
}

/// The backend [`resolve`] picks for `backend` without building the model.
pub fn backend_for(model: &Model, backend: Option<Backend>) -> Backend {
    match backend {
        Some(b) => b,
        None if is_compiled(model) => Backend::Compiled,
        None => Backend::Jit,
    }
}

/// Whether a module of the `generated` crate was generated from `model`.
pub fn is_compiled(model: &Model) -> bool {
    let fp = codegen::fingerprint(model);
    generated::COMPILED.iter().any(|(_, f, _)| *f == fp)
}

/// The compiled-in model whose fingerprint matches `model`, at its nominal parameters (the
/// runtime-parameter module when the spec was also generated baked), if any.
pub fn compiled_for(model: &Model) -> Option<Box<dyn VehicleModel>> {
    generated::compiled(&codegen::fingerprint(model))
}

/// The JIT plant of `model` at its nominal parameters (compiled once per process and spec,
/// shared by every plant of the spec: setting parameters compiles nothing).
///
/// # Errors
/// The host is not supported by Cranelift, or compilation failed.
pub fn jitted(model: &Model) -> Result<Box<dyn VehicleModel>, fathom_jit::JitError> {
    Ok(Box::new(JitPlant::new(model)?))
}

/// The interpreter for `model` at its nominal parameters.
pub fn interpreted(model: &Model) -> Result<Box<dyn VehicleModel>, BackendError> {
    Ok(Box::new(Interpreter::new(model)?))
}
