//! Lowering of a [`Module`] to Rust tokens: validation, parameter baking or hoisting,
//! instruction selection.

use super::{EmitError, Function, Module, MulAdd, ParamMode, Shape};
use crate::expr::{
    absorbed_negations, fused_multiply_adds, instruction_counts, libm_counts, schedule,
    sincos_partners, Fused, Graph, Id, LibmCounts, Node, OpCounts,
};
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};
use std::collections::{HashMap, HashSet};

/// Where the `fathom_math` shim lives relative to a generated module.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum MathAt {
    /// A private child module of the generated module (`emit_module`).
    Inside,
    /// A sibling in the parent (`emit_file`, emitted once).
    Parent,
}

/// `fathom_math::Piecewise`, `fathom_math::curve` and `fathom_math::piecewise`: the text of
/// [`crate::expr::ops::piecewise`] itself (`expr/piecewise_eval.rs`, `core` only: bisection
/// by `partition_point`, every index through `get`, no panic, no allocation), so the emitted
/// code evaluates a table as the graph, the tape and the JIT do.
fn piecewise_shim() -> TokenStream {
    let eval: TokenStream = include_str!("../expr/piecewise_eval.rs")
        .parse()
        .expect("expr/piecewise_eval.rs is Rust: it compiles as part of expr::ops");
    quote! {
        /// A piecewise cubic held constant outside its knots (`codegen::expr::Piecewise`).
        pub struct Piecewise {
            /// Knots x₀ < … < x_{m−1}.
            pub knots: &'static [f64],
            /// `[a, b, c, d]` of segment i: p_i(s) = ((d s + c) s + b) s + a, s = x − x_i.
            pub coeffs: &'static [[f64; 4]],
            /// The value for x < x₀.
            pub below: f64,
            /// The value for x ≥ x_{m−1}.
            pub above: f64,
        }
        /// The `order`-th derivative of `t` at `x`: [`piecewise`] on its table.
        #[inline]
        pub fn curve(x: f64, t: &Piecewise, order: u32) -> f64 {
            piecewise(x, t.knots, t.coeffs, t.below, t.above, order)
        }
        #eval
    }
}

/// The graph tables the nodes reachable from `roots` read, in ascending order of the first
/// node that reads each (deterministic: node ids are).
fn curves_read(g: &Graph, roots: &[Id]) -> Vec<u32> {
    let mut out: Vec<u32> = Vec::new();
    for id in g.reachable(roots) {
        if let Node::Piecewise(_, k, _) = *g.node(id) {
            if !out.contains(&k) {
                out.push(k);
            }
        }
    }
    out
}

/// `const CURVE_j: fathom_math::Piecewise = ..;` for each table of `curves` (module-local
/// index j in that order).
fn curve_items(
    g: &Graph,
    curves: &[u32],
    math: &TokenStream,
) -> Result<Vec<TokenStream>, EmitError> {
    curves
        .iter()
        .enumerate()
        .map(|(j, &k)| {
            let c = g.piecewise_curve(k);
            let what = || format!("piecewise table {j}");
            let lit = |v: f64| float_lit(v, &what);
            let knots: Vec<TokenStream> = c
                .knots()
                .iter()
                .map(|&v| lit(v))
                .collect::<Result<_, _>>()?;
            let rows: Vec<TokenStream> = c
                .coeffs()
                .iter()
                .map(|r| {
                    let r: Vec<TokenStream> =
                        r.iter().map(|&v| lit(v)).collect::<Result<_, _>>()?;
                    Ok(quote!([#(#r),*]))
                })
                .collect::<Result<_, EmitError>>()?;
            let (below, above) = (lit(c.below())?, lit(c.above())?);
            let name = curve_ident(j);
            let doc = doc_attrs(
                &format!(
                    "Piecewise cubic {j}: {} knots x_i; on [x_i, x_(i+1)) with s = x − x_i, \
                     p_i(s) = ((d s + c) s + b) s + a, one `[a, b, c, d]` per segment; `below` \
                     held for x < x_0, `above` from the last knot on.",
                    c.knots().len()
                ),
                false,
            );
            Ok(quote! {
                #(#doc)*
                const #name: #math::Piecewise = #math::Piecewise {
                    knots: &[#(#knots),*],
                    coeffs: &[#(#rows),*],
                    below: #below,
                    above: #above,
                };
            })
        })
        .collect()
}

fn curve_ident(j: usize) -> Ident {
    format_ident!("CURVE_{}", j)
}

/// Calls with `|n|` above this go through `fathom_math::powi` instead of inline products.
const INLINE_POWI_MAX: u32 = 16;

/// The private math shim (`sqrt sin cos atan2` through `libm` or `std`; the rest `core`-only:
/// `abs sign min max select powi` are the text of [`crate::expr::ops`]'s own definitions,
/// `expr/scalar_eval.rs`); with [`MulAdd::Fused`] also `mul_add`, and
/// with `piecewise` the piecewise-cubic type and its evaluation (only where a module reads a
/// table, so every other generated file keeps its bytes).
pub(crate) fn math_shim(mul_add: MulAdd, piecewise: bool) -> TokenStream {
    let doc = doc_attrs(
        "Math functions of the generated code: `libm` with the `libm` feature, `std` \
         otherwise;\nthe rest is written without `std` (Fathom's `codegen::expr::ops` semantics).",
        false,
    );
    let transcendental = |name: &str, args: &[&str]| {
        let f = Ident::new(name, Span::call_site());
        let params: Vec<Ident> = args
            .iter()
            .map(|a| Ident::new(a, Span::call_site()))
            .collect();
        let first = &params[0];
        let rest = &params[1..];
        quote! {
            #[inline]
            pub fn #f(#(#params: f64),*) -> f64 {
                #[cfg(feature = "libm")]
                {
                    libm::#f(#(#params),*)
                }
                #[cfg(not(feature = "libm"))]
                {
                    #first.#f(#(#rest),*)
                }
            }
        }
    };
    let sqrt = transcendental("sqrt", &["x"]);
    let sin_cos = quote! {
        /// `(sin x, cos x)` from one call (one argument reduction).
        #[inline]
        pub fn sin_cos(x: f64) -> (f64, f64) {
            #[cfg(feature = "libm")]
            {
                libm::sincos(x)
            }
            #[cfg(not(feature = "libm"))]
            {
                x.sin_cos()
            }
        }
    };
    let sin = transcendental("sin", &["x"]);
    let cos = transcendental("cos", &["x"]);
    let atan2 = transcendental("atan2", &["y", "x"]);
    let fma = match mul_add {
        MulAdd::Separate => TokenStream::new(),
        MulAdd::Fused => quote! {
            /// `x·y + c` with one rounding (IEEE fusedMultiplyAdd). With `std`: one
            /// instruction where the target has FMA (aarch64; x86-64 with the `fma` target
            /// feature), a call into the C library otherwise. With `libm`: `libm::fma`
            /// (inline on aarch64, a call chosen at run time on x86-64).
            #[inline]
            pub fn mul_add(x: f64, y: f64, c: f64) -> f64 {
                #[cfg(feature = "libm")]
                {
                    libm::fma(x, y, c)
                }
                #[cfg(not(feature = "libm"))]
                {
                    x.mul_add(y, c)
                }
            }
        },
    };
    let scalar: TokenStream = include_str!("../expr/scalar_eval.rs")
        .parse()
        .expect("expr/scalar_eval.rs is Rust: it compiles as part of expr::ops");
    let piecewise = if piecewise {
        piecewise_shim()
    } else {
        TokenStream::new()
    };
    quote! {
        #(#doc)*
        #[allow(dead_code, unexpected_cfgs, clippy::all)]
        mod fathom_math {
            #sqrt
            #sin
            #cos
            #sin_cos
            #atan2
            #fma
            #piecewise
            #scalar
        }
    }
}

/// `#[doc = " line"]` (or `#![doc = ..]`) per line of `doc`, with every bare `[word]`
/// escaped ([`escape_bare_links`]).
pub(crate) fn doc_attrs(doc: &str, inner: bool) -> Vec<TokenStream> {
    if doc.trim().is_empty() {
        return Vec::new();
    }
    doc.trim_end()
        .lines()
        .map(|line| {
            let text = if line.is_empty() {
                String::new()
            } else {
                format!(" {}", escape_bare_links(line.trim_end()))
            };
            let lit = Literal::string(&text);
            if inner {
                quote!(#![doc = #lit])
            } else {
                quote!(#[doc = #lit])
            }
        })
        .collect()
}

/// `line` with every `[word]` outside code spans written `\[word\]`, where `word` is one
/// identifier and no `(` or `[` follows: rustdoc reads such text as a link to an item named
/// `word` and warns that it does not resolve. Generated docs list names in brackets (the
/// DOFs `[surge, heave, pitch]`), and a vehicle with one DOF or one thruster makes the list
/// one name (`[heave]`). Intended links are written ``[`path`]`` and left alone, as is
/// every list of two or more names; rustdoc renders `\[heave\]` as `[heave]`.
pub(crate) fn escape_bare_links(line: &str) -> String {
    let mut out = String::with_capacity(line.len());
    let mut code = false;
    let mut rest = line;
    while let Some(c) = rest.chars().next() {
        if c == '`' {
            code = !code;
        } else if c == '[' && !code {
            let inner = &rest[1..];
            let word_len = inner
                .find(|ch: char| !(ch.is_alphanumeric() || ch == '_'))
                .unwrap_or(inner.len());
            let word = &inner[..word_len];
            let after = &inner[word_len..];
            let starts_ident = word
                .chars()
                .next()
                .is_some_and(|f| f.is_alphabetic() || f == '_');
            if starts_ident && after.starts_with(']') && !after[1..].starts_with(['(', '[']) {
                out.push_str("\\[");
                out.push_str(word);
                out.push_str("\\]");
                rest = &after[1..];
                continue;
            }
        }
        out.push(c);
        rest = &rest[c.len_utf8()..];
    }
    out
}

/// A marker statement replaced by `// text` after formatting.
///
/// The marker carries only the index of `text` in `comments` (so a long text can never make
/// prettyplease wrap the marker over several lines).
fn comment(text: &str, comments: &mut Vec<String>) -> TokenStream {
    let k = Literal::usize_unsuffixed(comments.len());
    comments.push(text.to_string());
    quote!(__fathom_comment!(#k);)
}

fn ident(what: &str, name: &str) -> Result<Ident, EmitError> {
    syn::parse_str::<Ident>(name).map_err(|_| EmitError::InvalidIdent {
        what: what.to_string(),
        name: name.to_string(),
    })
}

/// A finite float literal (shortest round-trip form), negative as `-lit`.
fn float_lit(v: f64, what: &dyn Fn() -> String) -> Result<TokenStream, EmitError> {
    if !v.is_finite() {
        return Err(EmitError::NonFinite {
            what: what(),
            value: v,
        });
    }
    let text = format!("{:?}", v.abs());
    let lit: Literal = text
        .parse()
        .map_err(|_| EmitError::Parse(format!("float literal `{text}`")))?;
    Ok(if v.is_sign_negative() && v != 0.0 {
        quote!(-#lit)
    } else {
        quote!(#lit)
    })
}

/// An atomic operand.
#[derive(Clone, Debug)]
enum Atom {
    Local(Ident),
    /// `self.pre[k]`
    Pre(usize),
    /// `self.params.name` (functions) or `p.name` (`new`).
    Param(Ident),
}

/// Operand tokens in one body.
struct Scope<'a> {
    g: &'a Graph,
    atoms: HashMap<Id, Atom>,
    /// In `Model::new` (params via `p.`) rather than a method (`self.params.`).
    in_new: bool,
    what: String,
    /// Additions written as `mul_add` ([`MulAdd::Fused`]; empty otherwise).
    fused: HashMap<Id, Fused>,
    /// The module constant of each graph table (`CURVE_j`).
    curves: &'a HashMap<u32, Ident>,
}

impl Scope<'_> {
    fn operand(&self, id: Id) -> Result<TokenStream, EmitError> {
        if let Some(c) = self.g.as_const(id) {
            return float_lit(c, &|| format!("a constant in {}", self.what));
        }
        match self.atoms.get(&id) {
            Some(Atom::Local(name)) => Ok(quote!(#name)),
            Some(Atom::Pre(k)) => {
                let k = Literal::usize_unsuffixed(*k);
                Ok(quote!(self.pre[#k]))
            }
            Some(Atom::Param(name)) if self.in_new => Ok(quote!(p.#name)),
            Some(Atom::Param(name)) => Ok(quote!(self.params.#name)),
            None => Err(EmitError::Parse(format!(
                "internal: node {id:?} used before definition in {}",
                self.what
            ))),
        }
    }

    /// If `id` is `−z` (a negative literal, or a `Neg` node whose operand has an atom here):
    /// the tokens of `z`.
    fn negated(&self, id: Id) -> Option<TokenStream> {
        if let Some(c) = self.g.as_const(id) {
            return if c < 0.0 {
                float_lit(-c, &String::new).ok()
            } else {
                None
            };
        }
        match *self.g.node(id) {
            Node::Neg(z) if self.g.as_const(z).is_some() || self.atoms.contains_key(&z) => {
                self.operand(z).ok()
            }
            _ => None,
        }
    }

    /// The right-hand side computing node `id` from atomic operands.
    fn instruction(&self, id: Id, math: &TokenStream) -> Result<TokenStream, EmitError> {
        let o = |a: Id| self.operand(a);
        if let Some(f) = self.fused.get(&id) {
            return self.mul_add(f, math);
        }
        Ok(match *self.g.node(id) {
            Node::Add(a, b) => {
                // `x + (−z)` is written `x − z` (IEEE: identical result).
                match (self.negated(a), self.negated(b)) {
                    (_, Some(zb)) => {
                        let lhs = match self.negated(a) {
                            Some(za) => quote!(-#za),
                            None => o(a)?,
                        };
                        quote!(#lhs - #zb)
                    }
                    (Some(za), None) => {
                        let b = o(b)?;
                        quote!(#b - #za)
                    }
                    (None, None) => {
                        let (a, b) = (o(a)?, o(b)?);
                        quote!(#a + #b)
                    }
                }
            }
            Node::Mul(a, b) => {
                let (a, b) = (o(a)?, o(b)?);
                quote!(#a * #b)
            }
            Node::Div(a, b) => {
                let (a, b) = (o(a)?, o(b)?);
                quote!(#a / #b)
            }
            Node::Neg(a) => {
                let a = o(a)?;
                quote!(-#a)
            }
            Node::Powi(a, n) => powi_tokens(&o(a)?, n, math),
            Node::Sqrt(a) => call(math, "sqrt", &[o(a)?]),
            Node::Sin(a) => call(math, "sin", &[o(a)?]),
            Node::Cos(a) => call(math, "cos", &[o(a)?]),
            Node::Atan2(y, x) => call(math, "atan2", &[o(y)?, o(x)?]),
            Node::Abs(a) => call(math, "abs", &[o(a)?]),
            Node::Sign(a) => call(math, "sign", &[o(a)?]),
            Node::Min(a, b) => call(math, "min", &[o(a)?, o(b)?]),
            Node::Max(a, b) => call(math, "max", &[o(a)?, o(b)?]),
            Node::Select(c, a, b) => call(math, "select", &[o(c)?, o(a)?, o(b)?]),
            Node::Piecewise(a, k, order) => {
                let table = self.curves.get(&k).ok_or_else(|| {
                    EmitError::Parse(format!("internal: table {k} not emitted in {}", self.what))
                })?;
                let order = Literal::u32_unsuffixed(u32::from(order));
                call(math, "curve", &[o(a)?, quote!(&#table), quote!(#order)])
            }
            Node::Const(_) | Node::Sym(_) => o(id)?,
        })
    }
}

impl Scope<'_> {
    /// `mul_add(x, y, c)` for the addition `(±x·y) + c` of `f` (a negated product as
    /// `mul_add(−x, y, c)`; `−x` exact), `c` written `−z` when it is an absorbed negation.
    fn mul_add(&self, f: &Fused, math: &TokenStream) -> Result<TokenStream, EmitError> {
        let Node::Mul(x, y) = *self.g.node(f.mul) else {
            return Err(EmitError::Parse(format!(
                "internal: fused product {:?} is not a multiplication in {}",
                f.mul, self.what
            )));
        };
        let x = if !f.negated {
            self.operand(x)?
        } else if let Some(c) = self.g.as_const(x) {
            float_lit(-c, &|| format!("a constant in {}", self.what))?
        } else {
            let x = self.operand(x)?;
            quote!(-#x)
        };
        let y = self.operand(y)?;
        let c = match self.negated(f.addend) {
            Some(z) => quote!(-#z),
            None => self.operand(f.addend)?,
        };
        Ok(call(math, "mul_add", &[x, y, c]))
    }
}

fn call(math: &TokenStream, f: &str, args: &[TokenStream]) -> TokenStream {
    let f = Ident::new(f, Span::call_site());
    quote!(#math::#f(#(#args),*))
}

/// `x^n` written as the products of [`crate::expr::ops::powi_pos`] (same order).
fn powi_tokens(x: &TokenStream, n: i32, math: &TokenStream) -> TokenStream {
    fn pos(x: &TokenStream, n: u32) -> TokenStream {
        if n <= 1 {
            x.clone()
        } else if n & 1 == 0 {
            let h = pos(x, n / 2);
            if n == 2 {
                quote!(#h * #h)
            } else {
                quote!((#h) * (#h))
            }
        } else {
            let h = pos(x, n - 1);
            quote!((#h) * #x)
        }
    }
    let m = n.unsigned_abs();
    if n == 0 {
        quote!(1.0)
    } else if m > INLINE_POWI_MAX {
        let n = Literal::i32_unsuffixed(n);
        quote!(#math::powi(#x, #n))
    } else if n > 0 {
        pos(x, m)
    } else {
        let p = pos(x, m);
        quote!(1.0 / (#p))
    }
}

/// A name prefix `P` such that no name in `taken` is `P` followed by digits.
fn free_prefix(candidates: &[&'static str], taken: &HashSet<String>) -> &'static str {
    let clashes = |p: &str| {
        taken.iter().any(|n| {
            n.strip_prefix(p)
                .is_some_and(|r| !r.is_empty() && r.bytes().all(|b| b.is_ascii_digit()))
        })
    };
    candidates
        .iter()
        .copied()
        .find(|p| !clashes(p))
        .unwrap_or("__fathom_t")
}

/// Reserved method names of `Model`.
const RESERVED_FNS: [&str; 3] = ["new", "nominal", "params"];

struct Checked {
    functions: Vec<Function>,
    /// Runtime mode: parameter symbol → field ident.
    param_fields: HashMap<Id, Ident>,
}

/// Validate names and shapes; in Baked mode substitute the nominal values.
fn check(g: &mut Graph, m: &Module, mode: ParamMode) -> Result<Checked, EmitError> {
    ident("module name", &m.name)?;
    let mut param_fields = HashMap::new();
    let mut names = HashSet::new();
    for p in &m.params {
        let id = ident("parameter name", &p.name)?;
        if !names.insert(p.name.as_str()) {
            return Err(EmitError::DuplicateName {
                what: "parameter".into(),
                name: p.name.clone(),
            });
        }
        let sym = g
            .symbol_name(p.symbol)
            .ok_or_else(|| EmitError::NotASymbol {
                what: format!("parameter `{}`", p.name),
            })?;
        if !p.nominal.is_finite() {
            return Err(EmitError::NonFinite {
                what: format!("nominal value of parameter `{}`", p.name),
                value: p.nominal,
            });
        }
        if param_fields.insert(p.symbol, id).is_some() {
            return Err(EmitError::DoublyBound {
                function: "Params".into(),
                symbol: sym.into(),
            });
        }
    }
    let mut fn_names = HashSet::new();
    for f in &m.functions {
        ident("function name", &f.name)?;
        if RESERVED_FNS.contains(&f.name.as_str()) || !fn_names.insert(f.name.as_str()) {
            return Err(EmitError::DuplicateName {
                what: "function".into(),
                name: f.name.clone(),
            });
        }
        check_shape(&f.output, &f.name)?;
        let n_out = f.output.flatten().len();
        if !f.output_labels.is_empty() && f.output_labels.len() != n_out {
            return Err(EmitError::LabelCount {
                function: f.name.clone(),
                expected: n_out,
                got: f.output_labels.len(),
            });
        }
        let mut arg_names = HashSet::new();
        for a in &f.args {
            ident(&format!("argument of `{}`", f.name), &a.name)?;
            if !arg_names.insert(a.name.as_str()) {
                return Err(EmitError::DuplicateName {
                    what: format!("argument of `{}`", f.name),
                    name: a.name.clone(),
                });
            }
            if a.scalar && a.symbols.len() != 1 {
                return Err(EmitError::ScalarArgLen {
                    function: f.name.clone(),
                    arg: a.name.clone(),
                    len: a.symbols.len(),
                });
            }
            for (i, &s) in a.symbols.iter().enumerate() {
                if !g.is_symbol(s) {
                    return Err(EmitError::NotASymbol {
                        what: format!("element {i} of argument `{}` of `{}`", a.name, f.name),
                    });
                }
            }
        }
    }
    let mut functions = m.functions.clone();
    if mode == ParamMode::Baked {
        let roots: Vec<Id> = functions.iter().flat_map(|f| f.output.flatten()).collect();
        let new = super::bake_params(g, &m.params, &roots);
        let mut pos = 0;
        for f in &mut functions {
            f.output = f.output.rebuild(&new, &mut pos);
        }
        param_fields.clear();
    }
    Ok(Checked {
        functions,
        param_fields,
    })
}

fn check_shape(s: &Shape, function: &str) -> Result<(), EmitError> {
    match s {
        Shape::Matrix(rows) => {
            let c = rows.first().map_or(0, Vec::len);
            if rows.iter().any(|r| r.len() != c) {
                return Err(EmitError::RaggedMatrix {
                    function: function.into(),
                });
            }
        }
        Shape::Tuple(parts) => parts.iter().try_for_each(|p| check_shape(p, function))?,
        Shape::Scalar(_) | Shape::Vector(_) => {}
    }
    Ok(())
}

fn type_tokens(s: &Shape) -> TokenStream {
    match s {
        Shape::Scalar(_) => quote!(f64),
        Shape::Vector(v) => {
            let n = Literal::usize_unsuffixed(v.len());
            quote!([f64; #n])
        }
        Shape::Matrix(rows) => {
            let r = Literal::usize_unsuffixed(rows.len());
            let c = Literal::usize_unsuffixed(rows.first().map_or(0, Vec::len));
            quote!([[f64; #c]; #r])
        }
        Shape::Tuple(parts) => {
            let ts: Vec<TokenStream> = parts.iter().map(type_tokens).collect();
            if ts.len() == 1 {
                quote!((#(#ts),*,))
            } else {
                quote!((#(#ts),*))
            }
        }
    }
}

/// The return expression, scalars taken from `atoms` in flatten order.
fn value_tokens(s: &Shape, atoms: &[TokenStream], pos: &mut usize) -> TokenStream {
    let mut take = || {
        let t = atoms[*pos].clone();
        *pos += 1;
        t
    };
    match s {
        Shape::Scalar(_) => take(),
        Shape::Vector(v) => {
            let xs: Vec<TokenStream> = v.iter().map(|_| take()).collect();
            quote!([#(#xs),*])
        }
        Shape::Matrix(rows) => {
            let rs: Vec<TokenStream> = rows
                .iter()
                .map(|r| {
                    let xs: Vec<TokenStream> = r.iter().map(|_| take()).collect();
                    quote!([#(#xs),*])
                })
                .collect();
            quote!([#(#rs),*])
        }
        Shape::Tuple(parts) => {
            let ps: Vec<TokenStream> = parts.iter().map(|p| value_tokens(p, atoms, pos)).collect();
            if ps.len() == 1 {
                quote!((#(#ps),*,))
            } else {
                quote!((#(#ps),*))
            }
        }
    }
}

/// Node classes for Runtime mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Literal,
    /// Depends on parameters and constants only (not a literal).
    Pre,
    Varying,
}

fn classify(
    g: &Graph,
    roots: &[Id],
    params: &HashMap<Id, Ident>,
    mode: ParamMode,
) -> HashMap<Id, Kind> {
    let mut kind = HashMap::new();
    for id in g.reachable(roots) {
        let node = g.node(id);
        let k = match node {
            Node::Const(_) => Kind::Literal,
            Node::Sym(_) if params.contains_key(&id) => Kind::Pre,
            Node::Sym(_) => Kind::Varying,
            _ if mode == ParamMode::Baked => Kind::Varying,
            _ => {
                if node
                    .operands()
                    .into_iter()
                    .any(|a| kind[&a] == Kind::Varying)
                {
                    Kind::Varying
                } else {
                    Kind::Pre
                }
            }
        };
        kind.insert(id, k);
    }
    kind
}

/// What a module computes where: the checked (Baked: substituted) functions, the class of
/// every node, and the hoisted parameter-only nodes.
struct Plan {
    functions: Vec<Function>,
    param_fields: HashMap<Id, Ident>,
    kind: HashMap<Id, Kind>,
    /// Hoisted parameter-only nodes (non-leaf), in order of first use over all functions.
    hoisted: Vec<Id>,
    pre_index: HashMap<Id, usize>,
}

fn plan(g: &mut Graph, m: &Module, mode: ParamMode) -> Result<Plan, EmitError> {
    let Checked {
        functions,
        param_fields,
    } = check(g, m, mode)?;
    let g: &Graph = g;
    let roots: Vec<Id> = functions.iter().flat_map(|f| f.output.flatten()).collect();
    let kind = classify(g, &roots, &param_fields, mode);
    let mut hoisted: Vec<Id> = Vec::new();
    let mut pre_index: HashMap<Id, usize> = HashMap::new();
    let mut hoist = |id: Id| {
        if kind[&id] == Kind::Pre && !g.node(id).is_leaf() && !pre_index.contains_key(&id) {
            pre_index.insert(id, hoisted.len());
            hoisted.push(id);
        }
    };
    for f in &functions {
        let outs = f.output.flatten();
        for id in schedule(g, &outs) {
            if kind[&id] == Kind::Varying {
                g.node(id).operands().into_iter().for_each(&mut hoist);
            }
        }
        outs.into_iter().for_each(&mut hoist);
    }
    Ok(Plan {
        functions,
        param_fields,
        kind,
        hoisted,
        pre_index,
    })
}

/// The instructions of one function body (varying nodes, absorbed negations left out), and
/// with [`MulAdd::Fused`] the additions written as `mul_add` (their products left out too).
fn body_instructions(
    g: &Graph,
    f: &Function,
    kind: &HashMap<Id, Kind>,
    mul_add: MulAdd,
) -> (Vec<Id>, HashMap<Id, Fused>) {
    let outs = f.output.flatten();
    let order: Vec<Id> = schedule(g, &outs)
        .into_iter()
        .filter(|id| kind[id] == Kind::Varying)
        .collect();
    let mut skip = absorbed_negations(g, &order, &outs);
    let fused = match mul_add {
        MulAdd::Separate => HashMap::new(),
        MulAdd::Fused => {
            let (fused, absorbed) = fused_multiply_adds(g, &order, &outs);
            skip.extend(absorbed);
            fused
        }
    };
    let body = order.into_iter().filter(|id| !skip.contains(id)).collect();
    (body, fused)
}

/// The instructions of `Model::new`.
fn new_instructions(g: &Graph, hoisted: &[Id]) -> Vec<Id> {
    let order = schedule(g, hoisted);
    let skip = absorbed_negations(g, &order, hoisted);
    order.into_iter().filter(|id| !skip.contains(id)).collect()
}

/// Per-call operation counts of the emitted functions (a fused multiply-add in none of
/// them), their math-library calls, their fused multiply-adds, and the operation counts of
/// `Model::new`.
pub(crate) type Counts = (
    Vec<(String, OpCounts)>,
    Vec<(String, LibmCounts)>,
    Vec<(String, usize)>,
    OpCounts,
);

/// Per-call operation counts and math-library calls of the emitted functions, and the
/// operation counts of `Model::new`.
pub(crate) fn emitted_counts(
    g: &mut Graph,
    m: &Module,
    mode: ParamMode,
    mul_add: MulAdd,
) -> Result<Counts, EmitError> {
    let plan = plan(g, m, mode)?;
    let g: &Graph = g;
    let mut per_fn = Vec::with_capacity(plan.functions.len());
    let mut libm = Vec::with_capacity(plan.functions.len());
    let mut fma = Vec::with_capacity(plan.functions.len());
    for f in &plan.functions {
        let (body, fused) = body_instructions(g, f, &plan.kind, mul_add);
        let mut counts = instruction_counts(g, &body);
        counts.add -= fused.len(); // each fused addition is in `body`, counted as an add
        per_fn.push((f.name.clone(), counts));
        libm.push((f.name.clone(), libm_counts(g, &body)));
        fma.push((f.name.clone(), fused.len()));
    }
    Ok((
        per_fn,
        libm,
        fma,
        instruction_counts(g, &new_instructions(g, &plan.hoisted)),
    ))
}

/// The tokens of `pub mod <name> { .. }`, and whether it reads a piecewise table (so its
/// `fathom_math` needs [`piecewise_shim`]).
pub(crate) fn module_tokens(
    g: &mut Graph,
    m: &Module,
    mode: ParamMode,
    mul_add: MulAdd,
    math_at: MathAt,
    comments: &mut Vec<String>,
) -> Result<(TokenStream, bool), EmitError> {
    let Plan {
        functions,
        param_fields,
        kind,
        hoisted,
        pre_index,
    } = plan(g, m, mode)?;
    let g: &Graph = g;
    let math = match math_at {
        MathAt::Inside => quote!(fathom_math),
        MathAt::Parent => quote!(super::fathom_math),
    };
    let mut roots: Vec<Id> = functions.iter().flat_map(|f| f.output.flatten()).collect();
    roots.extend_from_slice(&hoisted);
    let read = curves_read(g, &roots);
    let curve_consts = curve_items(g, &read, &math)?;
    let curves: HashMap<u32, Ident> = read
        .iter()
        .enumerate()
        .map(|(j, &k)| (k, curve_ident(j)))
        .collect();

    let mut fn_tokens = Vec::new();
    for f in &functions {
        fn_tokens.push(function_tokens(
            g,
            f,
            &kind,
            &pre_index,
            &param_fields,
            &curves,
            &math,
            mul_add,
            comments,
        )?);
    }

    let name = ident("module name", &m.name)?;
    let module_doc = module_doc(m, mul_add);
    let shim = if math_at == MathAt::Inside {
        math_shim(mul_add, !read.is_empty())
    } else {
        TokenStream::new()
    };
    let items = &m.items;
    let model = match mode {
        ParamMode::Runtime => {
            runtime_model(g, m, &hoisted, &param_fields, &curves, &math, &fn_tokens)?
        }
        ParamMode::Baked => quote! {
            /// The model, parameters baked in as their nominal values.
            #[derive(Clone, Copy, Debug, Default, PartialEq)]
            pub struct Model;
            impl Model {
                /// The (only) model: parameters are baked in.
                pub fn nominal() -> Self {
                    Model
                }
                #(#fn_tokens)*
            }
        },
    };
    let tokens = quote! {
        #[allow(clippy::all, clippy::pedantic, non_snake_case, unused_parens, unused_variables, dead_code)]
        pub mod #name {
            #(#module_doc)*
            #shim
            #(#curve_consts)*
            #model
            #(#items)*
        }
    };
    Ok((tokens, !read.is_empty()))
}

/// The generated module's inner doc: the module's own, and with [`MulAdd::Fused`] what that
/// means for its bits.
fn module_doc(m: &Module, mul_add: MulAdd) -> Vec<TokenStream> {
    match mul_add {
        MulAdd::Separate => doc_attrs(&m.doc, true),
        MulAdd::Fused => doc_attrs(
            &format!(
                "{}\n\nFused multiply-adds: every product that feeds a sum and is read nowhere \
                 else is computed with it as `fathom_math::mul_add(x, y, c)` = x·y + c, rounded \
                 once (`codegen::emit::MulAdd::Fused`). Build for a target with FMA (aarch64; \
                 x86-64 with the `fma` target feature), where each is one instruction.",
                m.doc
            ),
            true,
        ),
    }
}

/// `Params`, `Model` with `pre` and `Model::new`, and the methods `fn_tokens` (runtime
/// parameters).
fn runtime_model(
    g: &Graph,
    m: &Module,
    hoisted: &[Id],
    param_fields: &HashMap<Id, Ident>,
    curves: &HashMap<u32, Ident>,
    math: &TokenStream,
    fn_tokens: &[TokenStream],
) -> Result<TokenStream, EmitError> {
    let (new_fn, k) = new_tokens(g, hoisted, param_fields, curves, math)?;
    let k = Literal::usize_unsuffixed(k);
    let fields: Vec<TokenStream> = m
        .params
        .iter()
        .map(|p| {
            let doc = doc_attrs(&p.doc, false);
            let n = ident("parameter name", &p.name)?;
            Ok(quote!(#(#doc)* pub #n: f64,))
        })
        .collect::<Result<_, EmitError>>()?;
    let nominal: Vec<TokenStream> = m
        .params
        .iter()
        .map(|p| {
            let n = ident("parameter name", &p.name)?;
            let v = float_lit(p.nominal, &|| format!("parameter `{}`", p.name))?;
            Ok(quote!(#n: #v,))
        })
        .collect::<Result<_, EmitError>>()?;
    Ok(quote! {
        /// Runtime parameters (SNAME names; SI units), one field per model parameter.
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct Params {
            #(#fields)*
        }
        impl Params {
            /// The nominal values from the spec.
            pub const NOMINAL: Params = Params { #(#nominal)* };
        }
        /// The model; parameter-only subexpressions precomputed by [`Model::new`].
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct Model {
            params: Params,
            pre: [f64; #k],
        }
        impl Model {
            #new_fn
            /// The model at [`Params::NOMINAL`].
            pub fn nominal() -> Self {
                Self::new(&Params::NOMINAL)
            }
            /// The parameters this model was built from.
            pub fn params(&self) -> &Params {
                &self.params
            }
            #(#fn_tokens)*
        }
    })
}

/// `Model::new` and the length of `pre`.
fn new_tokens(
    g: &Graph,
    hoisted: &[Id],
    param_fields: &HashMap<Id, Ident>,
    curves: &HashMap<u32, Ident>,
    math: &TokenStream,
) -> Result<(TokenStream, usize), EmitError> {
    let mut scope = Scope {
        g,
        atoms: HashMap::new(),
        in_new: true,
        what: "Model::new".into(),
        fused: HashMap::new(),
        curves,
    };
    for (&s, n) in param_fields {
        scope.atoms.insert(s, Atom::Param(n.clone()));
    }
    let mut stmts = Vec::new();
    let_statements(
        &mut scope,
        &new_instructions(g, hoisted),
        "t",
        math,
        &mut stmts,
    )?;
    let pre: Vec<TokenStream> = hoisted
        .iter()
        .map(|&h| scope.operand(h))
        .collect::<Result<_, _>>()?;
    let tokens = quote! {
        /// Precompute every parameter-only subexpression the functions use.
        pub fn new(p: &Params) -> Self {
            #(#stmts)*
            Model { params: *p, pre: [#(#pre),*] }
        }
    };
    Ok((tokens, hoisted.len()))
}

/// One single-assignment `let {prefix}k = ..;` per instruction `order[k]`; a `sin a` / `cos a`
/// pair of one operand becomes one `let ({prefix}i, {prefix}j) = sin_cos(a);` at the first of
/// the two (`i` the sin's index, `j` the cos's), as [`crate::tape::Tape`] computes it.
fn let_statements(
    scope: &mut Scope<'_>,
    order: &[Id],
    prefix: &str,
    math: &TokenStream,
    stmts: &mut Vec<TokenStream>,
) -> Result<(), EmitError> {
    let g = scope.g;
    let partners = sincos_partners(g, order);
    let position: HashMap<Id, usize> = order.iter().enumerate().map(|(k, &id)| (id, k)).collect();
    for (k, &id) in order.iter().enumerate() {
        if scope.atoms.contains_key(&id) {
            continue; // the second of a sin/cos pair
        }
        if let Some(&partner) = partners.get(&id) {
            let (sin, cos, arg) = match *g.node(id) {
                Node::Sin(a) => (id, partner, a),
                Node::Cos(a) => (partner, id, a),
                _ => unreachable!("sincos_partners pairs sin and cos nodes"),
            };
            let ts = format_ident!("{}{}", prefix, position[&sin]);
            let tc = format_ident!("{}{}", prefix, position[&cos]);
            let a = scope.operand(arg)?;
            let rhs = call(math, "sin_cos", &[a]);
            stmts.push(quote!(let (#ts, #tc) = #rhs;));
            scope.atoms.insert(sin, Atom::Local(ts));
            scope.atoms.insert(cos, Atom::Local(tc));
            continue;
        }
        let rhs = scope.instruction(id, math)?;
        let t = format_ident!("{}{}", prefix, k);
        stmts.push(quote!(let #t = #rhs;));
        scope.atoms.insert(id, Atom::Local(t));
    }
    Ok(())
}

#[allow(clippy::too_many_arguments)] // the plan's parts, passed apart to borrow them apart
fn function_tokens(
    g: &Graph,
    f: &Function,
    kind: &HashMap<Id, Kind>,
    pre_index: &HashMap<Id, usize>,
    param_fields: &HashMap<Id, Ident>,
    curves: &HashMap<u32, Ident>,
    math: &TokenStream,
    mul_add: MulAdd,
    comments: &mut Vec<String>,
) -> Result<TokenStream, EmitError> {
    let outs = f.output.flatten();
    let (order, fused) = body_instructions(g, f, kind, mul_add);
    let mut scope = Scope {
        g,
        atoms: HashMap::new(),
        in_new: false,
        what: format!("function `{}`", f.name),
        fused,
        curves,
    };
    // Bind argument elements (checking for double binding and name clashes).
    let mut locals: HashSet<String> = HashSet::new();
    let mut bound: HashMap<Id, String> = HashMap::new();
    let mut elem_local: Vec<(Id, Ident, Ident, usize)> = Vec::new(); // (sym, local, arg, index)
    let mut params_sig = Vec::new();
    for a in &f.args {
        let arg = ident("argument", &a.name)?;
        if !locals.insert(a.name.clone()) {
            return Err(EmitError::DuplicateName {
                what: format!("local variable of `{}`", f.name),
                name: a.name.clone(),
            });
        }
        if a.scalar {
            params_sig.push(quote!(#arg: f64));
        } else {
            let n = Literal::usize_unsuffixed(a.symbols.len());
            params_sig.push(quote!(#arg: &[f64; #n]));
        }
        for (i, &s) in a.symbols.iter().enumerate() {
            let sym_name = g.symbol_name(s).unwrap_or("?").to_string();
            if param_fields.contains_key(&s) || bound.insert(s, sym_name.clone()).is_some() {
                return Err(EmitError::DoublyBound {
                    function: f.name.clone(),
                    symbol: sym_name,
                });
            }
            if a.scalar {
                scope.atoms.insert(s, Atom::Local(arg.clone()));
            } else {
                // Name the local after its symbol (`theta`, `n_vf`) where that is a plain,
                // unused identifier; otherwise `<arg><index>`.
                let local_name = if readable_local(&sym_name)
                    && !locals.contains(&sym_name)
                    && !f.args.iter().any(|b| b.name == sym_name)
                {
                    sym_name.clone()
                } else {
                    format!("{}{}", a.name, i)
                };
                if !locals.insert(local_name.clone()) {
                    return Err(EmitError::DuplicateName {
                        what: format!("local variable of `{}`", f.name),
                        name: local_name,
                    });
                }
                let local = ident("local variable", &local_name)?;
                scope.atoms.insert(s, Atom::Local(local.clone()));
                elem_local.push((s, local, arg.clone(), i));
            }
        }
    }
    for s in g.symbols_in(&outs) {
        if !bound.contains_key(&s) && !param_fields.contains_key(&s) {
            return Err(EmitError::UnboundSymbol {
                function: f.name.clone(),
                symbol: g.symbol_name(s).unwrap_or("?").to_string(),
            });
        }
    }
    for (&s, n) in param_fields {
        scope.atoms.insert(s, Atom::Param(n.clone()));
    }
    for (&id, &k) in pre_index {
        scope.atoms.insert(id, Atom::Pre(k));
    }
    let tp = free_prefix(&["t", "tmp", "tt"], &locals);
    let op = free_prefix(&["out", "o", "oo"], &locals);

    // Argument elements actually used (also through negations folded into subtractions and
    // products fused into multiply-adds).
    let mut used: HashSet<Id> = outs.iter().copied().collect();
    for &id in &order {
        for a in g.node(id).operands() {
            used.insert(a);
            if let Node::Neg(z) = *g.node(a) {
                used.insert(z);
            }
        }
        if let Some(f) = scope.fused.get(&id) {
            used.extend(g.node(f.mul).operands());
        }
    }
    let mut stmts = Vec::new();
    for (s, local, arg, i) in &elem_local {
        if used.contains(s) {
            let i = Literal::usize_unsuffixed(*i);
            stmts.push(quote!(let #local = #arg[#i];));
        }
    }
    let_statements(&mut scope, &order, tp, math, &mut stmts)?;
    let mut atoms = Vec::with_capacity(outs.len());
    if f.output_labels.is_empty() {
        for &o in &outs {
            atoms.push(scope.operand(o)?);
        }
    } else {
        for (k, (&o, label)) in outs.iter().zip(&f.output_labels).enumerate() {
            let v = scope.operand(o)?;
            let name = format_ident!("{}{}", op, k);
            stmts.push(comment(label, comments));
            stmts.push(quote!(let #name = #v;));
            atoms.push(quote!(#name));
        }
    }
    let value = value_tokens(&f.output, &atoms, &mut 0);
    let ret = type_tokens(&f.output);
    let name = ident("function name", &f.name)?;
    let doc = doc_attrs(&f.doc, false);
    Ok(quote! {
        #(#doc)*
        #[inline]
        pub fn #name(&self, #(#params_sig),*) -> #ret {
            #(#stmts)*
            #value
        }
    })
}

/// A symbol name usable as a local variable as it is: lower-case snake case, not a keyword,
/// and not of the shape of the emitter's temporaries (`t12`, `out3`).
fn readable_local(name: &str) -> bool {
    const KEYWORDS: [&str; 12] = [
        "as", "fn", "if", "in", "let", "mod", "ref", "self", "type", "use", "loop", "match",
    ];
    let mut chars = name.chars();
    let first_ok = chars
        .next()
        .is_some_and(|c| c.is_ascii_lowercase() || c == '_');
    let digits_tail = name.trim_start_matches(|c: char| c.is_ascii_alphabetic());
    let temp_like = !digits_tail.is_empty() && digits_tail.chars().all(|c| c.is_ascii_digit());
    first_ok
        && name
            .chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
        && !KEYWORDS.contains(&name)
        && !temp_like
        && name != "fathom_math"
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn float_literals_round_trip_exactly() {
        for v in [
            0.1,
            -2.5,
            1e-300,
            6.02214076e23,
            1.0 / 3.0,
            -0.0,
            0.0,
            f64::MAX,
            5e-324,
        ] {
            let t = float_lit(v, &String::new)
                .unwrap()
                .to_string()
                .replace(' ', "");
            let back: f64 = t.parse().unwrap();
            assert_eq!(
                back.to_bits(),
                if v == 0.0 { 0 } else { v.to_bits() },
                "{v} -> {t}"
            );
        }
        assert!(float_lit(f64::NAN, &String::new).is_err());
        assert!(float_lit(f64::NEG_INFINITY, &String::new).is_err());
    }

    #[test]
    fn free_prefix_avoids_user_locals() {
        let taken: HashSet<String> = ["t0", "tau", "x1"].iter().map(|s| s.to_string()).collect();
        assert_eq!(free_prefix(&["t", "tmp"], &taken), "tmp");
        let taken: HashSet<String> = ["tau", "t"].iter().map(|s| s.to_string()).collect();
        assert_eq!(free_prefix(&["t", "tmp"], &taken), "t");
    }

    #[test]
    fn powi_is_written_as_the_square_and_multiply_chain() {
        let x = quote!(x);
        let m = quote!(fathom_math);
        let s = |n| powi_tokens(&x, n, &m).to_string();
        assert_eq!(s(2), "x * x");
        assert_eq!(s(3), "(x * x) * x");
        assert_eq!(s(4), "(x * x) * (x * x)");
        assert_eq!(s(-2), "1.0 / (x * x)");
        assert_eq!(s(17), "fathom_math :: powi (x , 17)");
    }

    /// A bare `[word]` is escaped, an intended link, a code span, a list, an inline link and
    /// a number are not (the label of a reference link `[n][m]` is a bare word).
    #[test]
    fn bare_bracketed_words_are_escaped() {
        assert_eq!(
            escape_bare_links(
                "the DOFs [heave]: [`Model::xdot`], `x[i]`, [u, w], [x](y), [n][m], [2]"
            ),
            "the DOFs \\[heave\\]: [`Model::xdot`], `x[i]`, [u, w], [x](y), [n]\\[m\\], [2]"
        );
        assert_eq!(
            escape_bare_links("[vf] then [t_1]"),
            "\\[vf\\] then \\[t_1\\]"
        );
        assert_eq!(
            escape_bare_links("unclosed [heave and ] é[ä]"),
            "unclosed [heave and ] é\\[ä\\]"
        );
    }
}
