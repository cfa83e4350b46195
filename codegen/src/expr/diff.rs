//! Exact symbolic differentiation (conventions at non-smooth points: see [`super`]).

use super::{Graph, Id, Node};
use std::collections::HashSet;

impl Graph {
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
                stack.extend(self.node(id).operands());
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
