//! Rust emitter: turns expression-graph functions into formatted, allocation-free Rust.
//!
//! A [`Module`] (parameters, functions over fixed-size array arguments, extra items) becomes
//! `pub mod <name> { .. }` with
//!
//! * `Params` / `Params::NOMINAL` (runtime parameters, [`ParamMode::Runtime`] only);
//! * `Model`, holding (Runtime mode) the parameters and `pre`, every parameter-only
//!   subexpression that varying code or an output uses, computed once by `Model::new`
//!   (CSE'd across all functions, in a deterministic order); `Model::nominal()` in both modes;
//! * one `pub fn name(&self, ..)` per [`Function`], the CSE'd instruction list of
//!   [`crate::expr::schedule`] written as single-assignment `let`s over atomic operands, in
//!   the same operation order as [`crate::tape::Tape`], so compiled code and the tape agree
//!   bit for bit (the transcendental functions excepted when built with `libm`); with
//!   [`MulAdd::Fused`] (`emit_module_with`) a product read only by a sum is fused with it
//!   into one `mul_add`, one rounding instead of two, and the agreement is to rounding.
//!
//! In [`ParamMode::Baked`] every parameter symbol is first replaced by its nominal constant
//! ([`Graph::substitute`]), so everything parameter-only folds into literals.
//!
//! The generated code is `#![no_std]`-compatible: fixed-size arrays only, no allocation, no
//! `Vec`/`Box`/`unwrap`/`expect`/`panic!`, only constant indices. `sqrt`, `sin`, `cos`, `sin_cos`
//! (`sin a` and `cos a` of one operand from one call) and `atan2` go through a private shim module `fathom_math` that calls `libm` when the
//! including crate's `libm` feature is on and `std`'s methods otherwise (so a `no_std`
//! build needs that feature); `abs`, `sign`, `min`, `max`, `select` and `powi` are written
//! out without `std` (semantics of [`crate::expr::ops`]). Floats are printed with Rust's
//! shortest round-trip representation, so every constant is exact.
//!
//! Comments: prettyplease drops `//` comments, so the emitter writes marker statements
//! `__fathom_comment!(k);` (`k` indexes a side table of texts) and replaces each such line by
//! `// text` after formatting.

mod lower;
mod text;

use crate::expr::{dag_counts, tree_counts, Graph, Id, LibmCounts, OpCounts};
use proc_macro2::TokenStream;

/// How parameters enter the generated code.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ParamMode {
    /// Parameters replaced by their nominal values and folded at generation time.
    Baked,
    /// Parameters are fields of a runtime `Params` struct; parameter-only subexpressions are
    /// precomputed by `Model::new`.
    Runtime,
}

/// How the generated functions compute a product that feeds a sum, `x·y + c`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MulAdd {
    /// `x * y` then `+ c`: two roundings, the same operations as [`crate::tape::Tape`] (so
    /// baked code agrees with the tape, the interpreter and the JIT bit for bit), fast on
    /// every target.
    #[default]
    Separate,
    /// `fathom_math::mul_add(x, y, c)`: one rounding (IEEE fusedMultiplyAdd), for every
    /// addition with an operand that is a product nothing else reads (directly or under a
    /// negation, `c − x·y`), in the function bodies (`Model::new` keeps separate
    /// operations). Deterministic (the same bits on every target, since a fused
    /// multiply-add has one correct result), but not bit-equal to [`MulAdd::Separate`] or
    /// to the tape: the two agree to rounding. One instruction on aarch64 and on x86-64
    /// built with the `fma` target feature (`-C target-cpu=native`, `-C
    /// target-feature=+fma`, or a `#[target_feature(enable = "fma")]` caller into which the
    /// `#[inline]` function is inlined); without it every `mul_add` is a call into the
    /// math library, and the testbed's `xdot` takes 5.5× as long as with
    /// [`MulAdd::Separate`].
    Fused,
}

/// A model parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct Param {
    /// Rust identifier of the field, e.g. `X_udot`.
    pub name: String,
    /// The graph symbol standing for it.
    pub symbol: Id,
    /// Nominal value (finite).
    pub nominal: f64,
    /// Documentation of the field (meaning, units).
    pub doc: String,
}

/// A function argument: `name: &[f64; N]` (or `name: f64` when `scalar`).
#[derive(Clone, Debug, PartialEq)]
pub struct Arg {
    /// Rust identifier.
    pub name: String,
    /// The symbols given by the argument's elements, in order.
    pub symbols: Vec<Id>,
    /// `f64` instead of `&[f64; N]` (needs exactly one symbol).
    pub scalar: bool,
}

/// The return value of a function.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// `f64`.
    Scalar(Id),
    /// `[f64; N]`.
    Vector(Vec<Id>),
    /// `[[f64; C]; R]`, row-major (`[r][c]`), rows of equal length (no rows: `[[f64; 0]; 0]`).
    Matrix(Vec<Vec<Id>>),
    /// `(A, B, ..)`.
    Tuple(Vec<Shape>),
}

impl Shape {
    /// The output scalars, depth first, matrices row-major.
    pub fn flatten(&self) -> Vec<Id> {
        let mut out = Vec::new();
        self.flatten_into(&mut out);
        out
    }

    fn flatten_into(&self, out: &mut Vec<Id>) {
        match self {
            Shape::Scalar(id) => out.push(*id),
            Shape::Vector(v) => out.extend(v),
            Shape::Matrix(rows) => rows.iter().for_each(|r| out.extend(r)),
            Shape::Tuple(parts) => parts.iter().for_each(|p| p.flatten_into(out)),
        }
    }

    /// The same shape with the scalars replaced by `ids[*pos..]`, in [`Shape::flatten`]
    /// order (`ids` has at least as many entries as the shape flattens to).
    pub(crate) fn rebuild(&self, ids: &[Id], pos: &mut usize) -> Shape {
        let mut take = || {
            let id = ids[*pos];
            *pos += 1;
            id
        };
        match self {
            Shape::Scalar(_) => Shape::Scalar(take()),
            Shape::Vector(v) => Shape::Vector(v.iter().map(|_| take()).collect()),
            Shape::Matrix(rows) => Shape::Matrix(
                rows.iter()
                    .map(|r| r.iter().map(|_| take()).collect())
                    .collect(),
            ),
            Shape::Tuple(parts) => {
                Shape::Tuple(parts.iter().map(|p| p.rebuild(ids, pos)).collect())
            }
        }
    }
}

/// One generated function (a method of `Model`).
#[derive(Clone, Debug, PartialEq)]
pub struct Function {
    /// Rust identifier.
    pub name: String,
    /// Markdown documentation (may be multi-line).
    pub doc: String,
    /// Arguments, in order.
    pub args: Vec<Arg>,
    /// Return value.
    pub output: Shape,
    /// Optional: one label per flattened output scalar, emitted as `// label` comments.
    pub output_labels: Vec<String>,
}

/// One generated module.
#[derive(Clone, Debug)]
pub struct Module {
    /// Rust identifier of the module.
    pub name: String,
    /// Markdown module documentation (`//!`).
    pub doc: String,
    /// Parameters.
    pub params: Vec<Param>,
    /// Functions (methods of `Model`).
    pub functions: Vec<Function>,
    /// Extra items inserted verbatim at the end of the module.
    pub items: Vec<TokenStream>,
}

/// Why a module could not be emitted.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum EmitError {
    /// A name is not a valid Rust identifier (or is a keyword).
    #[error("{what} `{name}` is not a valid Rust identifier")]
    InvalidIdent {
        /// What the name is for.
        what: String,
        /// The name.
        name: String,
    },
    /// Two items of one kind have the same name.
    #[error("duplicate {what} `{name}`")]
    DuplicateName {
        /// What kind of item.
        what: String,
        /// The name.
        name: String,
    },
    /// A function's output depends on a symbol that is neither an argument element nor
    /// (Runtime mode) a parameter.
    #[error("function `{function}` depends on symbol `{symbol}`, which is neither an argument element nor a parameter")]
    UnboundSymbol {
        /// The function.
        function: String,
        /// The symbol's name.
        symbol: String,
    },
    /// A symbol is bound twice (two argument elements, or an argument and a parameter).
    #[error("function `{function}`: symbol `{symbol}` is bound more than once (argument elements / parameters)")]
    DoublyBound {
        /// The function.
        function: String,
        /// The symbol's name.
        symbol: String,
    },
    /// An argument or parameter id is not a symbol.
    #[error("{what} is not a symbol node")]
    NotASymbol {
        /// Which argument element or parameter.
        what: String,
    },
    /// A scalar argument does not have exactly one symbol.
    #[error("function `{function}`: scalar argument `{arg}` has {len} symbols, needs exactly 1")]
    ScalarArgLen {
        /// The function.
        function: String,
        /// The argument.
        arg: String,
        /// Its number of symbols.
        len: usize,
    },
    /// A matrix output with rows of different lengths.
    #[error("function `{function}`: matrix output has rows of different lengths")]
    RaggedMatrix {
        /// The function.
        function: String,
    },
    /// `output_labels` is neither empty nor one per output scalar.
    #[error("function `{function}`: {got} output labels for {expected} output scalars")]
    LabelCount {
        /// The function.
        function: String,
        /// Output scalars.
        expected: usize,
        /// Labels given.
        got: usize,
    },
    /// A non-finite constant or nominal value would have to be printed.
    #[error("{what} is not finite ({value})")]
    NonFinite {
        /// Where it occurs.
        what: String,
        /// The value.
        value: f64,
    },
    /// The generated tokens (or an extra item) did not parse as Rust.
    #[error("generated code does not parse: {0}")]
    Parse(String),
}

/// Format one module, `pub mod <name> { .. }`, with its own private `fathom_math` shim.
///
/// # Errors
/// See [`EmitError`]: invalid or duplicate names, unbound or doubly-bound symbols, bad
/// shapes, non-finite constants, extra items that do not parse.
pub fn emit_module(g: &mut Graph, m: &Module, mode: ParamMode) -> Result<String, EmitError> {
    emit_module_with(g, m, mode, MulAdd::Separate)
}

/// [`emit_module`] with the products that feed sums written as `mul_add` by `mul_add`.
///
/// # Errors
/// As [`emit_module`].
pub fn emit_module_with(
    g: &mut Graph,
    m: &Module,
    mode: ParamMode,
    mul_add: MulAdd,
) -> Result<String, EmitError> {
    let mut comments = Vec::new();
    let (tokens, _) =
        lower::module_tokens(g, m, mode, mul_add, lower::MathAt::Inside, &mut comments)?;
    text::format(tokens, "", &comments)
}

/// Format several modules in one file sharing one `fathom_math` shim, after `header` as a
/// `//` comment block.
///
/// # Errors
/// As [`emit_module`], plus duplicate module names.
pub fn emit_file(
    g: &mut Graph,
    modules: &[(Module, ParamMode)],
    header: &str,
) -> Result<String, EmitError> {
    emit_file_with(g, modules, header, MulAdd::Separate)
}

/// [`emit_file`] with every module's products that feed sums written by `mul_add`.
///
/// # Errors
/// As [`emit_file`].
pub fn emit_file_with(
    g: &mut Graph,
    modules: &[(Module, ParamMode)],
    header: &str,
    mul_add: MulAdd,
) -> Result<String, EmitError> {
    let mut names = std::collections::HashSet::new();
    let mut body = TokenStream::new();
    let mut comments = Vec::new();
    let mut piecewise = false;
    for (m, mode) in modules {
        if !names.insert(m.name.as_str()) {
            return Err(EmitError::DuplicateName {
                what: "module".into(),
                name: m.name.clone(),
            });
        }
        let (tokens, reads_table) =
            lower::module_tokens(g, m, *mode, mul_add, lower::MathAt::Parent, &mut comments)?;
        body.extend(tokens);
        piecewise |= reads_table;
    }
    let mut tokens = lower::math_shim(mul_add, piecewise);
    tokens.extend(body);
    text::format(tokens, header, &comments)
}

/// The graph [`ParamMode::Baked`] code computes: `roots` with every parameter symbol
/// replaced by its nominal constant, folded ([`Graph::substitute`]). Build a
/// [`crate::tape::Tape`] over these ids to get the interpreter that matches baked compiled
/// code bit for bit (the Runtime-mode code matches a tape over the original ids with the
/// parameters as inputs).
pub fn bake_params(g: &mut Graph, params: &[Param], roots: &[Id]) -> Vec<Id> {
    let mut map = std::collections::HashMap::new();
    for p in params {
        map.insert(p.symbol, g.constant(p.nominal));
    }
    g.substitute(roots, &map)
}

/// Per-call operation counts of the code [`emit_module`] writes for `m` in `mode`: one entry
/// per function (parameter-only work hoisted into `Model::new`, negations folded into
/// subtractions, `powi` as its multiplications), and the one-off cost of `Model::new`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct EmittedCounts {
    /// `(function name, operations per call)`, in module order (a `sin`/`cos` pair computed
    /// by one `sin_cos` call counts as two transcendental operations here).
    pub functions: Vec<(String, OpCounts)>,
    /// `(function name, math-library calls per call)`, in module order.
    pub libm: Vec<(String, LibmCounts)>,
    /// `(function name, fused multiply-adds per call)`, in module order: zero with
    /// [`MulAdd::Separate`]; with [`MulAdd::Fused`] each is one operation, its addition not
    /// in the `add` and its product not in the `mul` of [`EmittedCounts::functions`].
    pub fma: Vec<(String, usize)>,
    /// Operations of `Model::new` (zero in Baked mode).
    pub model_new: OpCounts,
}

/// The operation counts of the emitted code (see [`EmittedCounts`]).
///
/// # Errors
/// As [`emit_module`].
pub fn emitted_counts(
    g: &mut Graph,
    m: &Module,
    mode: ParamMode,
) -> Result<EmittedCounts, EmitError> {
    emitted_counts_with(g, m, mode, MulAdd::Separate)
}

/// [`emitted_counts`] of the code [`emit_module_with`] writes.
///
/// # Errors
/// As [`emit_module`].
pub fn emitted_counts_with(
    g: &mut Graph,
    m: &Module,
    mode: ParamMode,
    mul_add: MulAdd,
) -> Result<EmittedCounts, EmitError> {
    let (functions, libm, fma, model_new) = lower::emitted_counts(g, m, mode, mul_add)?;
    Ok(EmittedCounts {
        functions,
        libm,
        fma,
        model_new,
    })
}

/// Operation counts of one function: `(before CSE, after CSE)`, i.e. [`tree_counts`] and
/// [`dag_counts`] of its flattened outputs (parameters as symbols, nothing hoisted).
pub fn function_counts(g: &Graph, f: &Function) -> (OpCounts, OpCounts) {
    let outs = f.output.flatten();
    (tree_counts(g, &outs), dag_counts(g, &outs))
}
