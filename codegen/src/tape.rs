//! Tape interpreter: fast numeric evaluation of a set of graph outputs.
//!
//! A [`Tape`] is the CSE'd instruction list of [`crate::expr::schedule`] over a flat register
//! file: registers `0..n_inputs` hold the inputs (in the order given to [`Tape::new`]), then
//! the constants, then one register per instruction (single assignment). Every instruction
//! uses the semantics of [`crate::expr::ops`] and the same operand order as the emitted Rust,
//! so a tape and compiled code agree bit for bit (given the same `sin`/`cos`/`atan2`).
//! A `sin a` and a `cos a` of the same operand are one `SinCos` instruction (`f64::sin_cos`),
//! as the emitted code computes them with one `fathom_math::sin_cos` call.

use crate::expr::{absorbed_negations, ops, schedule, sincos_partners, Graph, Id, Node, Piecewise};
use std::collections::HashMap;
use std::sync::Arc;

/// Why a tape could not be built or run.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum TapeError {
    /// An output depends on a symbol that is not among the inputs.
    #[error("an output depends on symbol `{0}`, which is not among the tape inputs")]
    UnboundSymbol(String),
    /// An input id is not a symbol node.
    #[error("tape input #{index} is not a symbol")]
    InputNotSymbol {
        /// Position in the input list.
        index: usize,
    },
    /// The same symbol was listed twice as an input.
    #[error("symbol `{0}` is listed more than once among the tape inputs")]
    DuplicateInput(String),
    /// Wrong number of input values.
    #[error("the tape takes {expected} input values, {got} were given")]
    InputLength {
        /// Inputs the tape takes.
        expected: usize,
        /// Values given.
        got: usize,
    },
    /// Wrong size of the output buffer.
    #[error("the tape produces {expected} outputs, the output buffer holds {got}")]
    OutputLength {
        /// Outputs the tape produces.
        expected: usize,
        /// Buffer length.
        got: usize,
    },
}

/// One instruction; operands are register indices, the destination is implicit (the
/// register after the inputs and constants with this instruction's position, see
/// [`Tape::instructions`]). Semantics: IEEE `+ − × ÷ √` and [`crate::expr::ops`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Op {
    /// `a + b`.
    Add(u32, u32),
    /// `a − b` (for `a + (−b)`: the same IEEE operation).
    Sub(u32, u32),
    /// `−a − b` (for `(−a) + (−b)`).
    NegSub(u32, u32),
    /// `a · b`.
    Mul(u32, u32),
    /// `a / b`.
    Div(u32, u32),
    /// `−a`.
    Neg(u32),
    /// `a^n` by [`ops::powi`] (square-and-multiply; `1 / a^|n|` for `n < 0`).
    Powi(u32, i32),
    /// `√a` (IEEE, correctly rounded).
    Sqrt(u32),
    /// `f64::sin`.
    Sin(u32),
    /// `f64::cos`.
    Cos(u32),
    /// `(sin a, cos a)` by `f64::sin_cos` into this instruction's register and the next one;
    /// the next slot holds [`Op::Pair`] and is not executed.
    SinCos(u32),
    /// The second register of a [`Op::SinCos`] (skipped by the evaluation loop).
    Pair,
    /// `f64::atan2(y, x)` for `Atan2(y, x)`.
    Atan2(u32, u32),
    /// [`ops::abs`]: `if a < 0 { −a } else { a }`.
    Abs(u32),
    /// [`ops::sign`]: 1, −1, or `a` itself (±0, NaN).
    Sign(u32),
    /// [`ops::min`]: `if b < a { b } else { a }`.
    Min(u32, u32),
    /// [`ops::max`]: `if b > a { b } else { a }`.
    Max(u32, u32),
    /// [`ops::select`]: `if c > 0 { a } else { b }` for `Select(c, a, b)`.
    Select(u32, u32, u32),
    /// [`ops::piecewise`]: the derivative of order `.2` of curve `.1` of
    /// [`Tape::curves`] at register `.0`.
    Piecewise(u32, u32, u8),
}

/// `op` with every register operand `r` replaced by `f(r)` (curve indices, exponents and
/// orders untouched).
fn map_registers(op: Op, f: &mut impl FnMut(u32) -> u32) -> Op {
    match op {
        Op::Add(a, b) => Op::Add(f(a), f(b)),
        Op::Sub(a, b) => Op::Sub(f(a), f(b)),
        Op::NegSub(a, b) => Op::NegSub(f(a), f(b)),
        Op::Mul(a, b) => Op::Mul(f(a), f(b)),
        Op::Div(a, b) => Op::Div(f(a), f(b)),
        Op::Neg(a) => Op::Neg(f(a)),
        Op::Powi(a, n) => Op::Powi(f(a), n),
        Op::Sqrt(a) => Op::Sqrt(f(a)),
        Op::Sin(a) => Op::Sin(f(a)),
        Op::Cos(a) => Op::Cos(f(a)),
        Op::SinCos(a) => Op::SinCos(f(a)),
        Op::Pair => Op::Pair,
        Op::Atan2(y, x) => Op::Atan2(f(y), f(x)),
        Op::Abs(a) => Op::Abs(f(a)),
        Op::Sign(a) => Op::Sign(f(a)),
        Op::Min(a, b) => Op::Min(f(a), f(b)),
        Op::Max(a, b) => Op::Max(f(a), f(b)),
        Op::Select(c, a, b) => Op::Select(f(c), f(a), f(b)),
        Op::Piecewise(a, curve, order) => Op::Piecewise(f(a), curve, order),
    }
}

/// A compiled instruction list for evaluating fixed outputs from fixed inputs.
#[derive(Clone, Debug)]
pub struct Tape {
    n_inputs: usize,
    consts: Vec<f64>,
    ops: Vec<Op>,
    outputs: Vec<u32>,
    curves: Vec<Arc<Piecewise>>,
}

impl Tape {
    /// Compile `outputs` of `g` as functions of the symbols `inputs` (in that order).
    ///
    /// # Errors
    /// An input is not a symbol or is repeated, or an output depends on a symbol not in
    /// `inputs` ([`TapeError::UnboundSymbol`] names it).
    pub fn new(g: &Graph, inputs: &[Id], outputs: &[Id]) -> Result<Tape, TapeError> {
        let mut reg: HashMap<Id, u32> = HashMap::new();
        for (index, &s) in inputs.iter().enumerate() {
            let name = g
                .symbol_name(s)
                .ok_or(TapeError::InputNotSymbol { index })?;
            if reg.insert(s, index as u32).is_some() {
                return Err(TapeError::DuplicateInput(name.to_string()));
            }
        }
        let order = schedule(g, outputs);
        // Leaves (ascending id): constants get registers, unbound symbols are errors.
        let mut consts = Vec::new();
        let mut const_ids = Vec::new();
        for id in g.reachable(outputs) {
            match g.node(id) {
                Node::Const(bits) => {
                    consts.push(f64::from_bits(*bits));
                    const_ids.push(id);
                }
                Node::Sym(_) if !reg.contains_key(&id) => {
                    let name = g.symbol_name(id).unwrap_or("?");
                    return Err(TapeError::UnboundSymbol(name.to_string()));
                }
                _ => {}
            }
        }
        let base = inputs.len() as u32;
        for (k, &c) in const_ids.iter().enumerate() {
            reg.insert(c, base + k as u32);
        }
        let first = base + consts.len() as u32;
        // Negations used only by additions are folded into them as subtractions, exactly as
        // the emitter writes them.
        let skip = absorbed_negations(g, &order, outputs);
        let negated = |a: Id| match *g.node(a) {
            Node::Neg(z) => Some(z),
            _ => None,
        };
        let partners = sincos_partners(g, &order);
        let mut ops_list = Vec::with_capacity(order.len());
        // The graph's tables this tape reads, renumbered in order of first use.
        let mut curves: Vec<Arc<Piecewise>> = Vec::new();
        let mut curve_of: HashMap<u32, u32> = HashMap::new();
        for &id in &order {
            if skip.contains(&id) || reg.contains_key(&id) {
                // absorbed negation, or the second of a sin/cos pair (already computed)
                continue;
            }
            if let Some(&partner) = partners.get(&id) {
                let (sin, cos, arg) = match *g.node(id) {
                    Node::Sin(a) => (id, partner, a),
                    Node::Cos(a) => (partner, id, a),
                    _ => unreachable!("sincos_partners pairs sin and cos nodes"),
                };
                let dst = first + ops_list.len() as u32;
                reg.insert(sin, dst);
                reg.insert(cos, dst + 1);
                ops_list.push(Op::SinCos(reg[&arg]));
                ops_list.push(Op::Pair);
                continue;
            }
            let r = |a: Id| reg[&a];
            let op = match *g.node(id) {
                Node::Add(a, b) => match (negated(a), negated(b)) {
                    (Some(za), Some(zb)) => Op::NegSub(r(za), r(zb)),
                    (None, Some(zb)) => Op::Sub(r(a), r(zb)),
                    (Some(za), None) => Op::Sub(r(b), r(za)),
                    (None, None) => Op::Add(r(a), r(b)),
                },
                Node::Mul(a, b) => Op::Mul(r(a), r(b)),
                Node::Div(a, b) => Op::Div(r(a), r(b)),
                Node::Neg(a) => Op::Neg(r(a)),
                Node::Powi(a, n) => Op::Powi(r(a), n),
                Node::Sqrt(a) => Op::Sqrt(r(a)),
                Node::Sin(a) => Op::Sin(r(a)),
                Node::Cos(a) => Op::Cos(r(a)),
                Node::Atan2(y, x) => Op::Atan2(r(y), r(x)),
                Node::Abs(a) => Op::Abs(r(a)),
                Node::Sign(a) => Op::Sign(r(a)),
                Node::Min(a, b) => Op::Min(r(a), r(b)),
                Node::Max(a, b) => Op::Max(r(a), r(b)),
                Node::Select(c, a, b) => Op::Select(r(c), r(a), r(b)),
                Node::Piecewise(a, k, order) => {
                    let next = curves.len() as u32;
                    let local = *curve_of.entry(k).or_insert(next);
                    if local == next {
                        curves.push(g.piecewise_curve(k).clone());
                    }
                    Op::Piecewise(r(a), local, order)
                }
                Node::Const(_) | Node::Sym(_) => unreachable!("schedule yields non-leaf nodes"),
            };
            reg.insert(id, first + ops_list.len() as u32);
            ops_list.push(op);
        }
        let outputs = outputs.iter().map(|o| reg[o]).collect();
        Ok(Tape {
            n_inputs: inputs.len(),
            consts,
            ops: ops_list,
            outputs,
            curves,
        })
    }

    /// Number of input values [`Tape::eval`] takes.
    pub fn n_inputs(&self) -> usize {
        self.n_inputs
    }

    /// Number of outputs [`Tape::eval`] writes.
    pub fn n_outputs(&self) -> usize {
        self.outputs.len()
    }

    /// Number of instructions (the operation count after CSE, `powi` as one, a `sin_cos`
    /// pair as two slots).
    pub fn n_instructions(&self) -> usize {
        self.ops.len()
    }

    /// The constants, in register order: constant `k` is register `n_inputs() + k`.
    pub fn constants(&self) -> &[f64] {
        &self.consts
    }

    /// The instructions in execution order: instruction `k` writes register
    /// `n_inputs() + constants().len() + k` (for [`Op::SinCos`], also the next one), and reads
    /// only registers below its own. What a compiler of the tape (`fathom-jit`) translates.
    pub fn instructions(&self) -> &[Op] {
        &self.ops
    }

    /// The register of each output, in output order (any register: an input, a constant or
    /// an instruction's).
    pub fn output_registers(&self) -> &[u32] {
        &self.outputs
    }

    /// The piecewise cubics [`Op::Piecewise`] reads, by its curve index.
    pub fn curves(&self) -> &[Arc<Piecewise>] {
        &self.curves
    }

    /// The same tape reading only the inputs it uses after the first `fixed`: inputs
    /// `0..fixed` are kept as they are, the later ones that no instruction or output reads
    /// are dropped. Returns the tape and, for each of its inputs after `fixed`, which input of
    /// `self` after `fixed` it is (its index among those: an index into the interpreter's
    /// pre array). Evaluating it on those inputs gives `self`'s bits (the same
    /// instructions in the same order, registers renumbered); the interpreter uses it so that
    /// a tape copies only the parameters and hoisted values it reads.
    pub fn reading_only_used_inputs(&self, fixed: usize) -> (Tape, Vec<usize>) {
        let fixed = fixed.min(self.n_inputs);
        let mut used = vec![false; self.n_inputs];
        let mut mark = |r: u32| {
            if let Some(u) = used.get_mut(r as usize) {
                *u = true;
            }
            r
        };
        for &op in &self.ops {
            map_registers(op, &mut mark);
        }
        self.outputs.iter().for_each(|&r| {
            mark(r);
        });
        let kept: Vec<usize> = (fixed..self.n_inputs).filter(|&i| used[i]).collect();
        let n_inputs = fixed + kept.len();
        let mut new_input = vec![u32::MAX; self.n_inputs];
        for (i, slot) in new_input.iter_mut().enumerate().take(fixed) {
            *slot = i as u32;
        }
        for (j, &i) in kept.iter().enumerate() {
            new_input[i] = (fixed + j) as u32;
        }
        let (old_n, new_n) = (self.n_inputs as u32, n_inputs as u32);
        let mut renumber = |r: u32| {
            if r < old_n {
                new_input[r as usize]
            } else {
                r - old_n + new_n
            }
        };
        let tape = Tape {
            n_inputs,
            consts: self.consts.clone(),
            ops: self
                .ops
                .iter()
                .map(|&op| map_registers(op, &mut renumber))
                .collect(),
            outputs: self.outputs.iter().map(|&r| renumber(r)).collect(),
            curves: self.curves.clone(),
        };
        let selected = kept.iter().map(|&i| i - fixed).collect();
        (tape, selected)
    }

    /// Registers [`Tape::eval`] needs in `scratch`.
    pub fn n_registers(&self) -> usize {
        self.n_inputs + self.consts.len() + self.ops.len()
    }

    /// Evaluate: `outputs[i]` = output `i` at `inputs`. `scratch` is grown on first use and
    /// reused without allocation afterwards.
    ///
    /// # Panics
    /// If `inputs.len() != n_inputs()` or `outputs.len() != n_outputs()`; use
    /// [`Tape::try_eval`] to get an error instead.
    pub fn eval(&self, inputs: &[f64], outputs: &mut [f64], scratch: &mut Vec<f64>) {
        if let Err(e) = self.try_eval(inputs, outputs, scratch) {
            panic!("Tape::eval: {e}");
        }
    }

    /// [`Tape::eval`] with a length check instead of a panic.
    ///
    /// # Errors
    /// Wrong input or output length.
    pub fn try_eval(
        &self,
        inputs: &[f64],
        outputs: &mut [f64],
        scratch: &mut Vec<f64>,
    ) -> Result<(), TapeError> {
        if inputs.len() != self.n_inputs {
            return Err(TapeError::InputLength {
                expected: self.n_inputs,
                got: inputs.len(),
            });
        }
        if outputs.len() != self.outputs.len() {
            return Err(TapeError::OutputLength {
                expected: self.outputs.len(),
                got: outputs.len(),
            });
        }
        let n = self.n_registers();
        if scratch.len() < n {
            scratch.resize(n, 0.0);
        }
        let regs = &mut scratch[..n];
        let nc = self.consts.len();
        regs[..self.n_inputs].copy_from_slice(inputs);
        regs[self.n_inputs..self.n_inputs + nc].copy_from_slice(&self.consts);
        let first = self.n_inputs + nc;
        for (k, op) in self.ops.iter().enumerate() {
            let v = |r: u32| regs[r as usize];
            let value = match *op {
                Op::SinCos(a) => {
                    let (s, c) = v(a).sin_cos();
                    regs[first + k + 1] = c;
                    s
                }
                // written by the SinCos before it
                Op::Pair => continue,
                Op::Add(a, b) => v(a) + v(b),
                Op::Sub(a, b) => v(a) - v(b),
                Op::NegSub(a, b) => -v(a) - v(b),
                Op::Mul(a, b) => v(a) * v(b),
                Op::Div(a, b) => v(a) / v(b),
                Op::Neg(a) => -v(a),
                Op::Powi(a, n) => ops::powi(v(a), n),
                Op::Sqrt(a) => v(a).sqrt(),
                Op::Sin(a) => v(a).sin(),
                Op::Cos(a) => v(a).cos(),
                Op::Atan2(y, x) => v(y).atan2(v(x)),
                Op::Abs(a) => ops::abs(v(a)),
                Op::Sign(a) => ops::sign(v(a)),
                Op::Min(a, b) => ops::min(v(a), v(b)),
                Op::Max(a, b) => ops::max(v(a), v(b)),
                Op::Select(c, a, b) => ops::select(v(c), v(a), v(b)),
                Op::Piecewise(a, curve, order) => {
                    self.curves[curve as usize].eval(v(a), u32::from(order))
                }
            };
            regs[first + k] = value;
        }
        for (o, &r) in outputs.iter_mut().zip(&self.outputs) {
            *o = regs[r as usize];
        }
        Ok(())
    }
}
