//! Exact symbolic differentiation (conventions at non-smooth points: see [`super`]).

use super::{Graph, Id, Node};
use std::collections::HashSet;

impl Graph {
    /// Declare the derivative of `f` through intermediate nodes: `∂f/∂x = Σ_i partial_i ·
    /// ∂inner_i/∂x` for every symbol `x`, where `via = [(inner_i, partial_i)]`.
    ///
    /// For a function of a few intermediates built by a long computation (a Fourier series
    /// C(β) = Σ A_k cos kβ + B_k sin kβ by Clenshaw's recurrence), [`Graph::diff`]
    /// would otherwise differentiate that computation once per variable; with the rule, the
    /// derivative is `C'(β)·∂β/∂x`, and `C'(β)` (built once, from the same cos β, sin β) is
    /// shared by every variable. The caller guarantees the rule is the exact derivative of
    /// `f` (the rule replaces the structural one; operands of `f` are not differentiated).
    /// `f`'s support must contain each `inner`'s (it depends on the same symbols), and each
    /// `inner` must be older than `f` (a smaller id: [`Graph::diff`] visits ids in ascending,
    /// topological, order).
    ///
    /// Used only for derivatives with respect to symbols (with respect to a non-symbol node,
    /// see [`Graph::diff`], the structural rule applies). Declaring the same rule again is a
    /// no-op; declaring one for a node already differentiated clears the derivative memo.
    pub fn set_chain_rule(&mut self, f: Id, via: &[(Id, Id)]) {
        debug_assert!(
            via.iter().all(|&(u, _)| u < f),
            "a chain rule's inner nodes are built before the node (ids are topological)"
        );
        if self
            .chain_rules
            .get(&f)
            .is_some_and(|v| v.as_slice() == via)
        {
            return;
        }
        if self.diff_memo.keys().any(|&(a, _)| a == f) {
            self.diff_memo.clear();
        }
        self.chain_rules.insert(f, via.to_vec());
    }

    /// The nodes `id`'s derivative is taken through with respect to `x`: the inner nodes of
    /// its chain rule when `x` is a symbol and `id` has one, else its operands.
    fn diff_inputs(&self, id: Id, x: Id) -> Vec<Id> {
        match self.chain_rules.get(&id) {
            Some(via) if self.is_symbol(x) => via.iter().map(|&(u, _)| u).collect(),
            _ => self.node(id).operands().as_slice().to_vec(),
        }
    }

    /// Exact `∂f/∂x`, memoized per `(f, x)`.
    ///
    /// `x` is normally a symbol. If it is another node, every occurrence of that node is
    /// treated as an independent variable (the derivative with respect to that subexpression
    /// as an opaque leaf).
    ///
    /// For a symbol `x`, nodes that do not depend on `x` ([`Graph::depends_on_symbol`]) are not
    /// visited: their derivative is the constant 0 (which is what differentiating them would
    /// fold to), so the cost is the number of nodes that depend on `x`.
    pub fn diff(&mut self, f: Id, x: Id) -> Id {
        if let Some(&d) = self.diff_memo.get(&(f, x)) {
            return d;
        }
        let zero = self.constant(0.0);
        let independent = |g: &Graph, id: Id| g.depends_on_symbol(id, x) == Some(false);
        if independent(self, f) {
            return zero;
        }
        // Nodes reachable from f that depend on x and whose derivative is not memoized yet
        // (stop at memoized and independent ones).
        let mut todo = Vec::new();
        let mut seen = HashSet::new();
        let mut stack = vec![f];
        while let Some(id) = stack.pop() {
            if !seen.insert(id) || self.diff_memo.contains_key(&(id, x)) || independent(self, id) {
                continue;
            }
            todo.push(id);
            if id != x {
                stack.extend(self.diff_inputs(id, x));
            }
        }
        // Operands have smaller ids than their users: ascending order is topological.
        todo.sort_unstable();
        for id in todo {
            let d = self.diff_node(id, x, zero);
            self.diff_memo.insert((id, x), d);
        }
        self.diff_memo[&(f, x)]
    }

    /// Derivative of one node, all operand derivatives already memoized.
    /// An operand without a memoized derivative does not depend on `x`: its derivative is
    /// `zero`.
    fn diff_node(&mut self, id: Id, x: Id, zero: Id) -> Id {
        if id == x {
            return self.constant(1.0);
        }
        let d = |g: &Graph, a: Id| g.diff_memo.get(&(a, x)).copied().unwrap_or(zero);
        if let Some(via) = self.chain_rules.get(&id).filter(|_| self.is_symbol(x)) {
            // Σ (∂f/∂u)·(∂u/∂x), the rule's terms in order.
            let terms: Vec<(Id, Id)> = via.iter().map(|&(u, p)| (p, d(self, u))).collect();
            let mut acc = zero;
            for (p, du) in terms {
                let t = self.mul(p, du);
                acc = self.add(acc, t);
            }
            return acc;
        }
        match *self.node(id) {
            Node::Const(_) | Node::Sym(_) => self.constant(0.0),
            Node::Add(a, b) => {
                let (da, db) = (d(self, a), d(self, b));
                self.add(da, db)
            }
            Node::Mul(a, b) => {
                let (da, db) = (d(self, a), d(self, b));
                let t1 = self.mul(da, b);
                let t2 = self.mul(a, db);
                self.add(t1, t2)
            }
            Node::Div(a, b) => {
                // d(a/b) = (da − (a/b)·db)/b
                let (da, db) = (d(self, a), d(self, b));
                let q = self.mul(id, db);
                let num = self.sub(da, q);
                self.div(num, b)
            }
            Node::Neg(a) => {
                let da = d(self, a);
                self.neg(da)
            }
            Node::Powi(a, n) => {
                let da = d(self, a);
                let p = self.powi(a, n - 1);
                let k = self.constant(f64::from(n));
                let kp = self.mul(k, p);
                self.mul(kp, da)
            }
            Node::Sqrt(a) => {
                let da = d(self, a);
                let two = self.constant(2.0);
                let den = self.mul(two, id);
                self.div(da, den)
            }
            Node::Sin(a) => {
                let da = d(self, a);
                let c = self.cos(a);
                self.mul(c, da)
            }
            Node::Cos(a) => {
                let da = d(self, a);
                let s = self.sin(a);
                let ns = self.neg(s);
                self.mul(ns, da)
            }
            Node::Atan2(y, xx) => {
                // (x dy − y dx)/(x² + y²), 0 at (0, 0)
                let (dy, dx) = (d(self, y), d(self, xx));
                let t1 = self.mul(xx, dy);
                let t2 = self.mul(y, dx);
                let num = self.sub(t1, t2);
                let x2 = self.powi(xx, 2);
                let y2 = self.powi(y, 2);
                let r2 = self.add(x2, y2);
                let q = self.div(num, r2);
                let nonzero_const = |g: &Graph, v: Id| g.as_const(v).is_some_and(|c| c != 0.0);
                if nonzero_const(self, xx) || nonzero_const(self, y) || self.as_const(q).is_some() {
                    q
                } else {
                    let zero = self.constant(0.0);
                    self.select(r2, q, zero)
                }
            }
            Node::Abs(a) => {
                let da = d(self, a);
                let s = self.sign(a);
                self.mul(s, da)
            }
            Node::Sign(_) => self.constant(0.0),
            Node::Min(a, b) => {
                // min = if b < a { b } else { a }
                let (da, db) = (d(self, a), d(self, b));
                let c = self.sub(a, b);
                self.select(c, db, da)
            }
            Node::Max(a, b) => {
                // max = if b > a { b } else { a }
                let (da, db) = (d(self, a), d(self, b));
                let c = self.sub(b, a);
                self.select(c, db, da)
            }
            Node::Select(c, a, b) => {
                let (da, db) = (d(self, a), d(self, b));
                self.select(c, da, db)
            }
            Node::Piecewise(a, k, order) => {
                // d p⁽ᵏ⁾(a) = p⁽ᵏ⁺¹⁾(a)·da
                let da = d(self, a);
                let slope = self.piecewise(a, k, order.saturating_add(1));
                self.mul(slope, da)
            }
        }
    }

    /// `[∂f/∂xs[j]]`.
    pub fn gradient(&mut self, f: Id, xs: &[Id]) -> Vec<Id> {
        xs.iter().map(|&x| self.diff(f, x)).collect()
    }

    /// `[i][j] = ∂fs[i]/∂xs[j]`.
    pub fn jacobian(&mut self, fs: &[Id], xs: &[Id]) -> Vec<Vec<Id>> {
        fs.iter().map(|&f| self.gradient(f, xs)).collect()
    }
}
