//! Hash-consed expression graph with always-on cheap simplification, exact symbolic
//! differentiation, evaluation, operation counting and common-subexpression scheduling.
//!
//! # Representation
//!
//! A [`Graph`] owns every node; an [`Id`] indexes into it. Nodes are *hash-consed*: building a
//! structurally identical node twice returns the same [`Id`], so common subexpressions are
//! shared by construction and a set of outputs is a DAG. Operands always have smaller ids than
//! the nodes that use them (a node is created after its operands), so ascending id order is a
//! topological order.
//!
//! # Numeric semantics (shared by [`Graph::eval`], [`crate::tape::Tape`] and the emitter)
//!
//! The exact `f64` semantics of every operation are the functions in [`ops`]; all three
//! evaluators use them (the emitter writes the same expressions), so results agree bit for
//! bit given the same `sin`/`cos`/`atan2` implementation.
//!
//! * `abs(x) = if x < 0 { -x } else { x }`
//! * `sign(x) = 1` for `x > 0`, `-1` for `x < 0`, `0` for `x = 0` (NaN passes through)
//! * `min(a, b) = if b < a { b } else { a }`, `max(a, b) = if b > a { b } else { a }`
//! * `select(c, a, b) = if c > 0 { a } else { b }`
//! * `piecewise_k(x)`: the segment of the last knot ≤ x by bisection, one cubic in Horner
//!   form, end values held ([`ops::piecewise`], [`piecewise`]).
//! * `powi(x, n)`: square-and-multiply ([`ops::powi`]), `1 / x^|n|` for `n < 0`.
//!
//! # Simplification (inside the constructors, always on)
//!
//! * Constant folding of every operation, but **never to a non-finite constant**: `1/0`,
//!   `sqrt(-1)` stay as operation nodes. Constants are stored canonically (`-0.0` → `0.0`).
//! * Identities: `x + 0 = x`, `x·1 = x`, `x·(−1) = −x`, `x/1 = x`, `−(−x) = x`,
//!   `powi(x, 0) = 1`, `powi(x, 1) = x`, `powi(powi(x, m), n) = powi(x, m·n)`,
//!   `x·x = powi(x, 2)`, `powi(x, m)·powi(x, n) = powi(x, m + n)` (same sign of m, n),
//!   `abs(abs x) = abs x`, `abs(−x) = abs x`, `abs(powi(x, 2k)) = powi(x, 2k)`,
//!   `sign(sign x) = sign x`, `sin(−x) = −sin x`, `cos(−x) = cos x`, `min(x, x) = x`,
//!   `select(c, a, a) = a`, `select(const, a, b)` picks a branch.
//! * Trigonometry of an angle given as `atan2(y, x)` is algebra (no transcendental call):
//!   `cos(atan2(y, x)) = select(r², x·(1/√r²), 1)` and `sin(atan2(y, x)) = select(r², y·(1/√r²),
//!   0)` with `r² = x² + y²`: one reciprocal shared by the pair. At the origin the select gives
//!   the values of `cos(atan2(0, 0)) = cos 0 = 1` and `sin(atan2(0, 0)) = sin 0 = 0` (the select
//!   is left out when `x` or `y` is a nonzero constant). Exact for finite `r²` (overflow beyond
//!   |x|, |y| ≈ 1.3e154 is not guarded); it differs from the libm composition by rounding only
//!   (a few ulps). [`Graph::scaled_cos_of_atan2`] builds `k·cos(atan2(y, x))` in the same form
//!   (one node, so products with it stay one multiplication). Multiples `cos kβ`, `sin kβ` need
//!   no rule of their own: the four-quadrant propeller sums its Fourier series by Clenshaw's
//!   recurrence in `cos β` (`sin kβ = sin β · U_{k−1}(cos β)`). The derivative of the new form
//!   follows from the rules below: at the origin `d select = select(r², ·, 0) = 0`, the same
//!   convention as `d atan2` there.
//! * **Assumes finite operands:** `x·0 = 0`, `0/x = 0`, `x − x = 0`, `c₁x + c₂x = (c₁+c₂)x`
//!   (with `x + x = 2x`), i.e. these are exact for every finite `x` (and `x ≠ 0` for `0/x`)
//!   but hide a NaN/∞ that `x` might carry. `x/x` is *not* simplified (unsafe at 0).
//! * Constant chains: `c₁·(c₂·x) = (c₁c₂)·x`, `c₁ + (c₂ + x) = (c₁ + c₂) + x`,
//!   `c·(−x) = (−c)·x`, `(−a)·b = −(a·b)`, `(−a)/b = a/(−b) = −(a/b)`, and division by a
//!   power-of-two constant becomes multiplication by its (exact) reciprocal.
//! * [`Graph::sum`] and [`Graph::dot`] add their terms as a balanced tree (pairwise), so a
//!   long sum is a dependency chain of depth ⌈log₂ n⌉ instead of n − 1.
//! * Canonical operand order for commutative operations (`+ · min max`): sorted by [`Id`], so
//!   `a + b` and `b + a` are the same node.
//!
//! Everything is deterministic: ids depend only on the order of constructor calls.
//!
//! # Differentiation conventions at non-smooth points
//!
//! [`Graph::diff`] is exact where the function is differentiable; elsewhere:
//!
//! * `d|x| = sign(x)·dx`, with `sign(0) = 0`, so the derivative of `|x|` at 0 is 0;
//! * `d sign(x) = 0` (everywhere, including the jump at 0);
//! * `d min(a, b) = select(a − b, db, da)` (`da` on ties), `d max(a, b) = select(b − a, db, da)`
//!   (`da` on ties): the derivative of the branch the evaluation picks;
//! * `d select(c, a, b) = select(c, da, db)` (the condition is not differentiated);
//! * `d piecewise_k(x) = piecewise_{k+1}(x)·dx`: the slope of the segment the evaluation
//!   picks (the right-hand one at a knot), 0 where the end values are held;
//! * `d sqrt(x) = dx / (2 sqrt x)` (infinite at `x = 0`, as it must be);
//! * `d atan2(y, x) = (x dy − y dx)/(x² + y²)`, taken as **0 at (0, 0)**: the expression is
//!   `select(x² + y², (x dy − y dx)/(x² + y²), 0)`, which evaluates to 0 there, not NaN (the
//!   select is omitted when `x` or `y` is a nonzero constant);
//! * `d powi(x, n) = n·powi(x, n−1)·dx`, `d(a/b) = (da − (a/b)·db)/b`.
//!
//! A node may carry a declared chain rule ([`Graph::set_chain_rule`]): its derivative with
//! respect to a symbol is then `Σ (∂f/∂u)·du` over the declared intermediates `u`, and its
//! operands are not differentiated. The four-quadrant propeller uses it so that every
//! derivative of C(β) = Σ A_k cos kβ + B_k sin kβ is C'(β)·dβ with one shared C'(β).

mod count;
mod diff;
mod display;
mod eval;
pub mod ops;
pub mod piecewise;
mod simplify;

pub(crate) use count::{
    absorbed_negations, fused_multiply_adds, instruction_counts, libm_counts, sincos_partners,
    Fused,
};
pub use count::{dag_counts, schedule, tree_counts, LibmCounts, OpCounts};
pub use piecewise::{Piecewise, PiecewiseError};

use std::collections::HashMap;

/// Index of a node in a [`Graph`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Id(u32);

impl Id {
    /// The raw index (position of the node in its graph).
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// One node of the expression graph.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Node {
    /// A finite-or-not constant, as `f64` bits; canonical (`-0.0` is stored as `0.0`).
    Const(u64),
    /// A symbol, by symbol index (see [`Graph::symbol_name`]).
    Sym(u32),
    /// `a + b` (operands sorted by id).
    Add(Id, Id),
    /// `a · b` (operands sorted by id).
    Mul(Id, Id),
    /// `a / b`.
    Div(Id, Id),
    /// `−a`.
    Neg(Id),
    /// `a^n`, see [`ops::powi`].
    Powi(Id, i32),
    /// `√a`.
    Sqrt(Id),
    /// `sin a` (radians).
    Sin(Id),
    /// `cos a` (radians).
    Cos(Id),
    /// `atan2(y, x)`, four-quadrant, in (−π, π].
    Atan2(Id, Id),
    /// `|a|`, see [`ops::abs`].
    Abs(Id),
    /// `sign a` with `sign 0 = 0`, see [`ops::sign`].
    Sign(Id),
    /// `min(a, b)` (operands sorted by id), see [`ops::min`].
    Min(Id, Id),
    /// `max(a, b)` (operands sorted by id), see [`ops::max`].
    Max(Id, Id),
    /// `if c > 0 { a } else { b }`.
    Select(Id, Id, Id),
    /// The derivative of order `.2` (0: the value) of the piecewise cubic of table `.1` at
    /// `.0`; see [`piecewise`] and [`ops::piecewise`].
    Piecewise(Id, u32, u8),
}

impl Node {
    /// The operand ids, in order.
    pub fn operands(&self) -> Operands {
        use Node::*;
        match *self {
            Const(_) | Sym(_) => Operands::new(&[]),
            Neg(a)
            | Powi(a, _)
            | Sqrt(a)
            | Sin(a)
            | Cos(a)
            | Abs(a)
            | Sign(a)
            | Piecewise(a, ..) => Operands::new(&[a]),
            Add(a, b) | Mul(a, b) | Div(a, b) | Atan2(a, b) | Min(a, b) | Max(a, b) => {
                Operands::new(&[a, b])
            }
            Select(c, a, b) => Operands::new(&[c, a, b]),
        }
    }

    /// A leaf (constant or symbol)?
    pub fn is_leaf(&self) -> bool {
        matches!(self, Node::Const(_) | Node::Sym(_))
    }

    /// The same operation with operands replaced by `f(operand)`.
    pub(crate) fn map_operands(&self, mut f: impl FnMut(Id) -> Id) -> Node {
        use Node::*;
        match *self {
            Const(c) => Const(c),
            Sym(s) => Sym(s),
            Add(a, b) => Add(f(a), f(b)),
            Mul(a, b) => Mul(f(a), f(b)),
            Div(a, b) => Div(f(a), f(b)),
            Neg(a) => Neg(f(a)),
            Powi(a, n) => Powi(f(a), n),
            Sqrt(a) => Sqrt(f(a)),
            Sin(a) => Sin(f(a)),
            Cos(a) => Cos(f(a)),
            Atan2(y, x) => Atan2(f(y), f(x)),
            Abs(a) => Abs(f(a)),
            Sign(a) => Sign(f(a)),
            Min(a, b) => Min(f(a), f(b)),
            Max(a, b) => Max(f(a), f(b)),
            Select(c, a, b) => Select(f(c), f(a), f(b)),
            Piecewise(a, k, order) => Piecewise(f(a), k, order),
        }
    }
}

/// Up to three operand ids, without allocation.
#[derive(Clone, Copy, Debug)]
pub struct Operands {
    ids: [Id; 3],
    len: usize,
}

impl Operands {
    fn new(ids: &[Id]) -> Self {
        let mut out = Operands {
            ids: [Id(0); 3],
            len: ids.len(),
        };
        out.ids[..ids.len()].copy_from_slice(ids);
        out
    }
    /// The operands as a slice.
    pub fn as_slice(&self) -> &[Id] {
        &self.ids[..self.len]
    }
}

impl IntoIterator for Operands {
    type Item = Id;
    type IntoIter = std::iter::Take<std::array::IntoIter<Id, 3>>;
    fn into_iter(self) -> Self::IntoIter {
        self.ids.into_iter().take(self.len)
    }
}

/// Hash-consed expression graph (see the module documentation).
#[derive(Clone, Debug, Default)]
pub struct Graph {
    nodes: Vec<Node>,
    intern: HashMap<Node, Id>,
    symbol_names: Vec<String>,
    symbol_ids: HashMap<String, Id>,
    diff_memo: HashMap<(Id, Id), Id>,
    /// Declared chain rules ([`Graph::set_chain_rule`]): `f → [(u, ∂f/∂u)]`, so that
    /// `∂f/∂x = Σ (∂f/∂u)·(∂u/∂x)` instead of differentiating `f`'s own operands.
    chain_rules: HashMap<Id, Vec<(Id, Id)>>,
    /// The symbols each node depends on, as bit sets in one arena: node i's words are
    /// `support_bits[support_start[i]..support_start[i + 1]]` (bit s of word s/64 for symbol
    /// index s; a node's set has as many words as its widest operand's). Lets [`Graph::diff`]
    /// skip every node that does not depend on the variable, so a Jacobian costs the nodes
    /// that depend on each variable, not every node per variable.
    support_start: Vec<u32>,
    support_bits: Vec<u64>,
    /// The curves of [`Node::Piecewise`] nodes, by table index, and the index of each
    /// curve's bits ([`Graph::piecewise_table`]).
    piecewise_tables: Vec<std::sync::Arc<Piecewise>>,
    piecewise_index: HashMap<Vec<u64>, u32>,
}

impl Graph {
    /// An empty graph.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// No nodes yet?
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The node with this id.
    ///
    /// # Panics
    /// If `id` does not belong to this graph (ids are only produced by this graph's methods).
    pub fn node(&self, id: Id) -> &Node {
        &self.nodes[id.index()]
    }

    /// Intern `node` (no simplification): the existing id if present, else a new one.
    pub(crate) fn intern(&mut self, node: Node) -> Id {
        if let Some(&id) = self.intern.get(&node) {
            return id;
        }
        let idx = u32::try_from(self.nodes.len()).expect("expression graph exceeds 2^32 nodes");
        let id = Id(idx);
        self.push_support(&node);
        self.nodes.push(node.clone());
        self.intern.insert(node, id);
        id
    }

    /// Append the support bit set of `node` (about to get the next id).
    fn push_support(&mut self, node: &Node) {
        if self.support_start.is_empty() {
            self.support_start.push(0);
        }
        match *node {
            Node::Sym(s) => {
                let word = s as usize / 64;
                let at = self.support_bits.len();
                self.support_bits.resize(at + word + 1, 0);
                self.support_bits[at + word] = 1u64 << (s % 64);
            }
            _ => {
                let ops = node.operands();
                let width = ops
                    .as_slice()
                    .iter()
                    .map(|a| self.support_of(*a).len())
                    .max()
                    .unwrap_or(0);
                let at = self.support_bits.len();
                self.support_bits.resize(at + width, 0);
                for a in ops {
                    let (lo, hi) = self.support_range(a);
                    for (k, w) in (lo..hi).enumerate() {
                        self.support_bits[at + k] |= self.support_bits[w];
                    }
                }
            }
        }
        let end = u32::try_from(self.support_bits.len()).expect("support arena exceeds 2^32");
        self.support_start.push(end);
    }

    fn support_range(&self, id: Id) -> (usize, usize) {
        let i = id.index();
        (
            self.support_start[i] as usize,
            self.support_start[i + 1] as usize,
        )
    }

    fn support_of(&self, id: Id) -> &[u64] {
        let (lo, hi) = self.support_range(id);
        &self.support_bits[lo..hi]
    }

    /// Does node `id` depend on the symbol `x` (is `x` reachable from it)? `None` when `x`
    /// is not a symbol.
    pub(crate) fn depends_on_symbol(&self, id: Id, x: Id) -> Option<bool> {
        let Node::Sym(s) = *self.node(x) else {
            return None;
        };
        let w = self.support_of(id);
        Some(
            w.get(s as usize / 64)
                .is_some_and(|word| word & (1u64 << (s % 64)) != 0),
        )
    }

    /// The constant `v` (`-0.0` is stored as `0.0`). Non-finite values are stored as given
    /// (but no simplification ever produces one; the emitter rejects them).
    pub fn constant(&mut self, v: f64) -> Id {
        let v = if v == 0.0 { 0.0 } else { v };
        self.intern(Node::Const(v.to_bits()))
    }

    /// The symbol called `name`; the same name always gives the same id.
    pub fn symbol(&mut self, name: &str) -> Id {
        if let Some(&id) = self.symbol_ids.get(name) {
            return id;
        }
        let idx = u32::try_from(self.symbol_names.len()).expect("more than 2^32 symbols");
        self.symbol_names.push(name.to_string());
        let id = self.intern(Node::Sym(idx));
        self.symbol_ids.insert(name.to_string(), id);
        id
    }

    /// The name of symbol `id`, or `None` if `id` is not a symbol.
    pub fn symbol_name(&self, id: Id) -> Option<&str> {
        match self.nodes.get(id.index()) {
            Some(Node::Sym(s)) => self.symbol_names.get(*s as usize).map(String::as_str),
            _ => None,
        }
    }

    /// The id of an existing symbol called `name`, without creating it.
    pub fn find_symbol(&self, name: &str) -> Option<Id> {
        self.symbol_ids.get(name).copied()
    }

    /// The value of `id` if it is a constant node.
    pub fn as_const(&self, id: Id) -> Option<f64> {
        match self.nodes.get(id.index()) {
            Some(Node::Const(bits)) => Some(f64::from_bits(*bits)),
            _ => None,
        }
    }

    /// Is `id` a symbol?
    pub fn is_symbol(&self, id: Id) -> bool {
        matches!(self.nodes.get(id.index()), Some(Node::Sym(_)))
    }
}
