//! Traversals: reachability, slow-path evaluation, substitution, dependency queries.

use super::{ops, Graph, Id, Node};
use std::collections::HashMap;

impl Graph {
    /// Every node reachable from `roots` (the roots included), in ascending id order, which is
    /// a topological order (operands first).
    pub fn reachable(&self, roots: &[Id]) -> Vec<Id> {
        let mut mark = vec![false; self.len()];
        let mut stack: Vec<Id> = roots.to_vec();
        while let Some(id) = stack.pop() {
            if std::mem::replace(&mut mark[id.index()], true) {
                continue;
            }
            stack.extend(self.node(id).operands());
        }
        mark.iter()
            .enumerate()
            .filter(|(_, &m)| m)
            .map(|(i, _)| Id(i as u32))
            .collect()
    }

    /// The value of `outputs` with each symbol `s` given by `value_of_symbol(s)`.
    ///
    /// The slow reference path (memoized over the reachable nodes, no recursion); semantics
    /// are [`ops`] and IEEE `+ − × ÷`, `sqrt`, and `std`'s `sin`/`cos`/`atan2`.
    pub fn eval(&self, outputs: &[Id], value_of_symbol: &dyn Fn(Id) -> f64) -> Vec<f64> {
        let mut val: HashMap<Id, f64> = HashMap::new();
        for id in self.reachable(outputs) {
            let v = |a: Id| val[&a];
            let r = match *self.node(id) {
                Node::Const(bits) => f64::from_bits(bits),
                Node::Sym(_) => value_of_symbol(id),
                Node::Add(a, b) => v(a) + v(b),
                Node::Mul(a, b) => v(a) * v(b),
                Node::Div(a, b) => v(a) / v(b),
                Node::Neg(a) => -v(a),
                Node::Powi(a, n) => ops::powi(v(a), n),
                Node::Sqrt(a) => v(a).sqrt(),
                Node::Sin(a) => v(a).sin(),
                Node::Cos(a) => v(a).cos(),
                Node::Atan2(y, x) => v(y).atan2(v(x)),
                Node::Abs(a) => ops::abs(v(a)),
                Node::Sign(a) => ops::sign(v(a)),
                Node::Min(a, b) => ops::min(v(a), v(b)),
                Node::Max(a, b) => ops::max(v(a), v(b)),
                Node::Select(c, a, b) => ops::select(v(c), v(a), v(b)),
                Node::Piecewise(a, k, order) => {
                    self.piecewise_curve(k).eval(v(a), u32::from(order))
                }
            };
            val.insert(id, r);
        }
        outputs.iter().map(|o| val[o]).collect()
    }

    /// Rebuild `roots` with every node `k` in `map` replaced by `map[k]`, through the
    /// simplifying constructors (so substituting constants for parameters folds everything
    /// that becomes constant). Returns the new ids of `roots`, in order.
    pub fn substitute(&mut self, roots: &[Id], map: &HashMap<Id, Id>) -> Vec<Id> {
        let mut new: HashMap<Id, Id> = HashMap::new();
        for id in self.reachable(roots) {
            let r = if let Some(&m) = map.get(&id) {
                m
            } else {
                let node = self.node(id).clone();
                if node.is_leaf() {
                    id
                } else {
                    let n = node.map_operands(|a| new[&a]);
                    self.rebuild(n)
                }
            };
            new.insert(id, r);
        }
        roots.iter().map(|r| new[r]).collect()
    }

    /// Build `node` through the simplifying constructor of its operation.
    pub fn rebuild(&mut self, node: Node) -> Id {
        match node {
            Node::Const(bits) => self.constant(f64::from_bits(bits)),
            Node::Sym(_) => self.intern(node),
            Node::Add(a, b) => self.add(a, b),
            Node::Mul(a, b) => self.mul(a, b),
            Node::Div(a, b) => self.div(a, b),
            Node::Neg(a) => self.neg(a),
            Node::Powi(a, n) => self.powi(a, n),
            Node::Sqrt(a) => self.sqrt(a),
            Node::Sin(a) => self.sin(a),
            Node::Cos(a) => self.cos(a),
            Node::Atan2(y, x) => self.atan2(y, x),
            Node::Abs(a) => self.abs(a),
            Node::Sign(a) => self.sign(a),
            Node::Min(a, b) => self.min(a, b),
            Node::Max(a, b) => self.max(a, b),
            Node::Select(c, a, b) => self.select(c, a, b),
            Node::Piecewise(a, k, order) => self.piecewise(a, k, order),
        }
    }

    /// Does `f` depend on any of `syms` (is any of them reachable from `f`)?
    pub fn depends_on(&self, f: Id, syms: &[Id]) -> bool {
        self.reachable(&[f]).iter().any(|id| syms.contains(id))
    }

    /// The symbols reachable from `roots`, in ascending id order.
    pub fn symbols_in(&self, roots: &[Id]) -> Vec<Id> {
        self.reachable(roots)
            .into_iter()
            .filter(|&id| self.is_symbol(id))
            .collect()
    }
}
