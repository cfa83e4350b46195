//! Operation counting (before and after common-subexpression elimination) and scheduling.

use super::{ops, Graph, Id, Node};
use std::collections::{HashMap, HashSet};

/// Floating-point operation counts.
///
/// `powi(x, n)` counts as the multiplications of its square-and-multiply chain
/// ([`ops::powi_pos_mul_count`]) plus one division when `n < 0`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OpCounts {
    /// Additions (a subtraction is an addition of a negation).
    pub add: usize,
    /// Multiplications.
    pub mul: usize,
    /// Divisions.
    pub div: usize,
    /// `sqrt`, `sin`, `cos`, `atan2`.
    pub transcendental: usize,
    /// `neg`, `abs`, `sign`, `min`, `max`, `select`, and the segment search of a piecewise
    /// cubic (whose Horner arithmetic counts as additions and multiplications).
    pub other: usize,
}

impl OpCounts {
    /// Sum of all fields (saturating).
    pub fn total(&self) -> usize {
        self.add
            .saturating_add(self.mul)
            .saturating_add(self.div)
            .saturating_add(self.transcendental)
            .saturating_add(self.other)
    }
}

impl std::fmt::Display for OpCounts {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} add, {} mul, {} div, {} transcendental, {} other ({} total)",
            self.add,
            self.mul,
            self.div,
            self.transcendental,
            self.other,
            self.total()
        )
    }
}

/// `[add, mul, div, transcendental, other]` of one node's own operation.
fn own_cost(node: &Node) -> [u64; 5] {
    match *node {
        Node::Const(_) | Node::Sym(_) => [0; 5],
        Node::Add(..) => [1, 0, 0, 0, 0],
        Node::Mul(..) => [0, 1, 0, 0, 0],
        Node::Div(..) => [0, 0, 1, 0, 0],
        Node::Powi(_, n) => [
            0,
            ops::powi_pos_mul_count(n.unsigned_abs()) as u64,
            u64::from(n < 0),
            0,
            0,
        ],
        Node::Sqrt(_) | Node::Sin(_) | Node::Cos(_) | Node::Atan2(..) => [0, 0, 0, 1, 0],
        Node::Neg(_)
        | Node::Abs(_)
        | Node::Sign(_)
        | Node::Min(..)
        | Node::Max(..)
        | Node::Select(..) => [0, 0, 0, 0, 1],
        // the segment search as one `other`, then the arithmetic of `ops::piecewise`
        Node::Piecewise(_, _, order) => match order {
            0 => [4, 3, 0, 0, 1],
            1 => [5, 4, 0, 0, 1],
            2 => [4, 4, 0, 0, 1],
            _ => [0, 1, 0, 0, 1],
        },
    }
}

fn to_counts(c: [u64; 5]) -> OpCounts {
    let u = |v: u64| usize::try_from(v).unwrap_or(usize::MAX);
    OpCounts {
        add: u(c[0]),
        mul: u(c[1]),
        div: u(c[2]),
        transcendental: u(c[3]),
        other: u(c[4]),
    }
}

/// Counts with every output written out as an expression tree: a shared node is counted at
/// every use ("before CSE"). Memoized, saturating at `usize::MAX`.
pub fn tree_counts(g: &Graph, outputs: &[Id]) -> OpCounts {
    let mut memo: HashMap<Id, [u64; 5]> = HashMap::new();
    for id in g.reachable(outputs) {
        let node = g.node(id);
        let mut c = own_cost(node);
        for a in node.operands() {
            let ca = memo[&a];
            for k in 0..5 {
                c[k] = c[k].saturating_add(ca[k]);
            }
        }
        memo.insert(id, c);
    }
    let mut total = [0u64; 5];
    for o in outputs {
        for k in 0..5 {
            total[k] = total[k].saturating_add(memo[o][k]);
        }
    }
    to_counts(total)
}

/// Counts with every distinct node reachable from `outputs` counted once ("after CSE"
/// across all outputs).
pub fn dag_counts(g: &Graph, outputs: &[Id]) -> OpCounts {
    let mut total = [0u64; 5];
    for id in g.reachable(outputs) {
        let c = own_cost(g.node(id));
        for k in 0..5 {
            total[k] = total[k].saturating_add(c[k]);
        }
    }
    to_counts(total)
}

/// Counts of exactly the instructions `ids` (each node's own operation once, operands not
/// followed): what a straight-line program computing those nodes performs.
pub(crate) fn instruction_counts(g: &Graph, ids: &[Id]) -> OpCounts {
    let mut total = [0u64; 5];
    for &id in ids {
        let c = own_cost(g.node(id));
        for k in 0..5 {
            total[k] = total[k].saturating_add(c[k]);
        }
    }
    to_counts(total)
}

/// The CSE'd instruction list: every non-leaf node reachable from `outputs`, once, in a
/// deterministic topological order (depth-first post-order, outputs and operands visited in
/// order), so the work for each output is grouped.
pub fn schedule(g: &Graph, outputs: &[Id]) -> Vec<Id> {
    let mut done = vec![false; g.len()];
    let mut order = Vec::new();
    // (node, operands already pushed?)
    let mut stack: Vec<(Id, bool)> = Vec::new();
    for &o in outputs.iter().rev() {
        stack.push((o, false));
    }
    while let Some((id, expanded)) = stack.pop() {
        if done[id.index()] {
            continue;
        }
        let node = g.node(id);
        if expanded {
            done[id.index()] = true;
            if !node.is_leaf() {
                order.push(id);
            }
        } else {
            stack.push((id, true));
            for a in node.operands().as_slice().iter().rev() {
                if !done[a.index()] {
                    stack.push((*a, false));
                }
            }
        }
    }
    order
}

/// The `Neg` nodes of `order` that need no `let` of their own: not in `keep` (outputs), and
/// used only as operands of additions in `order`, which the emitter and the tape compute as
/// subtractions (`a + (−b)` and `a − b` are the same IEEE operation).
pub(crate) fn absorbed_negations(g: &Graph, order: &[Id], keep: &[Id]) -> HashSet<Id> {
    let in_order: HashSet<Id> = order.iter().copied().collect();
    let keep: HashSet<Id> = keep.iter().copied().collect();
    let mut candidates: HashSet<Id> = order
        .iter()
        .copied()
        .filter(|&id| matches!(g.node(id), Node::Neg(_)) && !keep.contains(&id))
        .collect();
    for &id in order {
        let node = g.node(id);
        if matches!(node, Node::Add(..)) {
            continue;
        }
        for a in node.operands() {
            candidates.remove(&a);
        }
    }
    candidates.retain(|id| in_order.contains(id));
    candidates
}

/// One addition of `order` written as a fused multiply-add `mul_add(x, y, c)` = x·y + c with
/// one rounding: the product is operand `mul` (a `Mul(x, y)` node, or `Neg(Mul(x, y))` when
/// `negated`, i.e. `mul_add(−x, y, c)`), `addend` the other operand.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Fused {
    /// The `Mul` node whose product is fused.
    pub mul: Id,
    /// The product enters the sum negated (`c − x·y`).
    pub negated: bool,
    /// The other operand of the addition.
    pub addend: Id,
}

/// The additions of `order` that the emitter writes as fused multiply-adds, and the nodes
/// that then need no `let` of their own (the fused `Mul`s, and the `Neg`s between such a
/// `Mul` and its addition).
///
/// An addition `a + b` fuses a product operand that nothing else reads: a `Mul` in `order`,
/// not in `keep` (outputs), used once in `order`; or the same under a `Neg` that is itself
/// used once (and absorbed into the addition, [`absorbed_negations`]). `b` is tried before
/// `a`, a direct product before a negated one, so the choice is deterministic. Rounding: one
/// instead of two (x·y + c is not rounded in between), so fused code is not bit-equal to the
/// separate operations; both are deterministic.
pub(crate) fn fused_multiply_adds(
    g: &Graph,
    order: &[Id],
    keep: &[Id],
) -> (HashMap<Id, Fused>, HashSet<Id>) {
    let in_order: HashSet<Id> = order.iter().copied().collect();
    let keep: HashSet<Id> = keep.iter().copied().collect();
    let mut uses: HashMap<Id, usize> = HashMap::new();
    for &id in order {
        for a in g.node(id).operands() {
            *uses.entry(a).or_insert(0) += 1;
        }
    }
    let once = |id: Id| uses.get(&id) == Some(&1) && !keep.contains(&id) && in_order.contains(&id);
    let mut fused = HashMap::new();
    let mut absorbed = HashSet::new();
    for &id in order {
        let Node::Add(a, b) = *g.node(id) else {
            continue;
        };
        // (product operand, the Mul node, negated?)
        let product = |op: Id| -> Option<(Id, bool)> {
            if !once(op) || absorbed.contains(&op) {
                return None;
            }
            match *g.node(op) {
                Node::Mul(..) => Some((op, false)),
                Node::Neg(m) if matches!(g.node(m), Node::Mul(..)) && once(m) => Some((m, true)),
                _ => None,
            }
        };
        let pick = [(b, a), (a, b)]
            .into_iter()
            .filter_map(|(op, other)| product(op).map(|(m, neg)| (op, other, m, neg)))
            .min_by_key(|&(_, _, _, neg)| neg);
        if let Some((op, other, mul, negated)) = pick {
            if op != other {
                absorbed.insert(op);
                absorbed.insert(mul);
                fused.insert(
                    id,
                    Fused {
                        mul,
                        negated,
                        addend: other,
                    },
                );
            }
        }
    }
    (fused, absorbed)
}

/// The `sin a` / `cos a` nodes of `order` whose partner (`cos a` / `sin a`, same operand) is
/// in `order` as well, each mapped to that partner. The emitter and the tape compute such a
/// pair with one `sin_cos` call, at the position of whichever of the two comes first.
pub(crate) fn sincos_partners(g: &Graph, order: &[Id]) -> HashMap<Id, Id> {
    let mut sin_of: HashMap<Id, Id> = HashMap::new();
    let mut cos_of: HashMap<Id, Id> = HashMap::new();
    for &id in order {
        match *g.node(id) {
            Node::Sin(a) => {
                sin_of.insert(a, id);
            }
            Node::Cos(a) => {
                cos_of.insert(a, id);
            }
            _ => {}
        }
    }
    let mut out = HashMap::new();
    for (a, &s) in &sin_of {
        if let Some(&c) = cos_of.get(a) {
            out.insert(s, c);
            out.insert(c, s);
        }
    }
    out
}

/// Calls of the math library (the `fathom_math` shim: `libm`, or `std`'s methods) in a
/// straight-line program, per function: a `sin`/`cos` pair of one argument is one `sincos`.
/// `sqrt` is listed apart: on x86-64 and AArch64 it is one hardware instruction
/// (`sqrtsd`/`fsqrt`), not a library call.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LibmCounts {
    /// `sqrt` (a hardware instruction on the usual targets).
    pub sqrt: usize,
    /// `sin` without a `cos` of the same argument.
    pub sin: usize,
    /// `cos` without a `sin` of the same argument.
    pub cos: usize,
    /// `sin_cos` (one call for `sin a` and `cos a`).
    pub sincos: usize,
    /// `atan2`.
    pub atan2: usize,
    /// Table lookups: piecewise cubics ([`Node::Piecewise`]), each a bisection over its knots
    /// and one segment's Horner form (no math-library call).
    pub tables: usize,
}

impl LibmCounts {
    /// Calls of transcendental functions proper: `sin + cos + sincos + atan2` (no `sqrt`).
    pub fn calls(&self) -> usize {
        self.sin + self.cos + self.sincos + self.atan2
    }
}

impl std::fmt::Display for LibmCounts {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} libm calls ({} sincos, {} sin, {} cos, {} atan2) + {} sqrt",
            self.calls(),
            self.sincos,
            self.sin,
            self.cos,
            self.atan2,
            self.sqrt
        )?;
        if self.tables > 0 {
            write!(f, " + {} table lookups", self.tables)?;
        }
        Ok(())
    }
}

/// The [`LibmCounts`] of exactly the instructions `ids` (as [`instruction_counts`]), pairing
/// `sin a` with `cos a` as the emitter and the tape do.
pub(crate) fn libm_counts(g: &Graph, ids: &[Id]) -> LibmCounts {
    let partners = sincos_partners(g, ids);
    let mut c = LibmCounts::default();
    for &id in ids {
        match g.node(id) {
            Node::Sqrt(_) => c.sqrt += 1,
            Node::Atan2(..) => c.atan2 += 1,
            Node::Sin(_) if partners.contains_key(&id) => c.sincos += 1,
            Node::Sin(_) => c.sin += 1,
            Node::Cos(_) if !partners.contains_key(&id) => c.cos += 1,
            Node::Piecewise(..) => c.tables += 1,
            _ => {}
        }
    }
    c
}
