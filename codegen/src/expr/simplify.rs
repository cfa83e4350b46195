//! The simplifying constructors (see the module documentation of [`super`] for the rules).

use super::{ops, Graph, Id, Node};

/// `c` is ±2^k with an exactly representable reciprocal, so `x / c == x * (1 / c)` bit for bit.
fn is_power_of_two(c: f64) -> bool {
    let bits = c.to_bits();
    let exp = (bits >> 52) & 0x7ff;
    let mantissa = bits & ((1u64 << 52) - 1);
    mantissa == 0 && exp != 0 && exp != 0x7ff && (1.0 / c).is_finite()
}

fn sorted(a: Id, b: Id) -> (Id, Id) {
    if a <= b {
        (a, b)
    } else {
        (b, a)
    }
}

impl Graph {
    /// A constant node for `v` if it is finite (never fold to a non-finite constant).
    fn fold(&mut self, v: f64) -> Option<Id> {
        if v.is_finite() {
            Some(self.constant(v))
        } else {
            None
        }
    }

    /// `c·x` → `(c, x)`, `−x` → `(−1, x)`, otherwise `(1, id)`.
    fn split_coef(&self, id: Id) -> (f64, Id) {
        match *self.node(id) {
            Node::Mul(a, b) => {
                if let Some(c) = self.as_const(a) {
                    (c, b)
                } else if let Some(c) = self.as_const(b) {
                    (c, a)
                } else {
                    (1.0, id)
                }
            }
            Node::Neg(x) => (-1.0, x),
            _ => (1.0, id),
        }
    }

    /// If `id` is `c·y` with `c` constant: `(c, y)`.
    fn const_factor(&self, id: Id) -> Option<(f64, Id)> {
        if let Node::Mul(a, b) = *self.node(id) {
            if let Some(c) = self.as_const(a) {
                return Some((c, b));
            }
            if let Some(c) = self.as_const(b) {
                return Some((c, a));
            }
        }
        None
    }

    /// If `id` is `c + y` with `c` constant: `(c, y)`.
    fn const_term(&self, id: Id) -> Option<(f64, Id)> {
        if let Node::Add(a, b) = *self.node(id) {
            if let Some(c) = self.as_const(a) {
                return Some((c, b));
            }
            if let Some(c) = self.as_const(b) {
                return Some((c, a));
            }
        }
        None
    }

    fn pow_base(&self, id: Id) -> (Id, i32) {
        match *self.node(id) {
            Node::Powi(x, n) => (x, n),
            _ => (id, 1),
        }
    }

    /// `a + b`.
    pub fn add(&mut self, a: Id, b: Id) -> Id {
        let (ca, cb) = (self.as_const(a), self.as_const(b));
        if let (Some(x), Some(y)) = (ca, cb) {
            if let Some(k) = self.fold(x + y) {
                return k;
            }
        }
        if ca == Some(0.0) {
            return b;
        }
        if cb == Some(0.0) {
            return a;
        }
        // c1 + (c2 + y) → (c1 + c2) + y
        for (c, other) in [(ca, b), (cb, a)] {
            if let (Some(c1), Some((c2, y))) = (c, self.const_term(other)) {
                if let Some(k) = self.fold(c1 + c2) {
                    return self.add(k, y);
                }
            }
        }
        // like terms: c1·x + c2·x → (c1 + c2)·x (assumes finite x)
        if ca.is_none() && cb.is_none() {
            let (c1, x1) = self.split_coef(a);
            let (c2, x2) = self.split_coef(b);
            if x1 == x2 {
                if let Some(k) = self.fold(c1 + c2) {
                    return self.mul(k, x1);
                }
            }
        }
        let (p, q) = sorted(a, b);
        self.intern(Node::Add(p, q))
    }

    /// `a − b`, built as `a + (−b)`; `x − x = 0` (assumes finite x).
    pub fn sub(&mut self, a: Id, b: Id) -> Id {
        if a == b {
            return self.constant(0.0);
        }
        let nb = self.neg(b);
        self.add(a, nb)
    }

    /// `a · b`.
    pub fn mul(&mut self, a: Id, b: Id) -> Id {
        let (ca, cb) = (self.as_const(a), self.as_const(b));
        if let (Some(x), Some(y)) = (ca, cb) {
            if let Some(k) = self.fold(x * y) {
                return k;
            }
        }
        let konst = match (ca, cb) {
            (Some(c), None) => Some((c, b)),
            (None, Some(c)) => Some((c, a)),
            _ => None,
        };
        if let Some((c, y)) = konst {
            if c == 0.0 {
                return self.constant(0.0); // assumes finite y
            }
            if c == 1.0 {
                return y;
            }
            if c == -1.0 {
                return self.neg(y);
            }
            if let Some((d, z)) = self.const_factor(y) {
                if let Some(k) = self.fold(c * d) {
                    return self.mul(k, z);
                }
            }
            if let Node::Neg(z) = *self.node(y) {
                let k = self.constant(-c);
                return self.mul(k, z);
            }
        } else if ca.is_none() && cb.is_none() {
            if let Node::Neg(p) = *self.node(a) {
                let m = self.mul(p, b);
                return self.neg(m);
            }
            if let Node::Neg(q) = *self.node(b) {
                let m = self.mul(a, q);
                return self.neg(m);
            }
            // (c·x)·y → c·(x·y)
            if let Some((c, x)) = self.const_factor(a) {
                let m = self.mul(x, b);
                let k = self.constant(c);
                return self.mul(k, m);
            }
            if let Some((c, y)) = self.const_factor(b) {
                let m = self.mul(a, y);
                let k = self.constant(c);
                return self.mul(k, m);
            }
            let (x1, n1) = self.pow_base(a);
            let (x2, n2) = self.pow_base(b);
            if x1 == x2 && (n1 > 0) == (n2 > 0) {
                if let Some(n) = n1.checked_add(n2) {
                    return self.powi(x1, n);
                }
            }
        }
        let (p, q) = sorted(a, b);
        self.intern(Node::Mul(p, q))
    }

    /// `a / b`; `0/x = 0` (assumes x ≠ 0), `x/x` is kept.
    pub fn div(&mut self, a: Id, b: Id) -> Id {
        let (ca, cb) = (self.as_const(a), self.as_const(b));
        if let (Some(x), Some(y)) = (ca, cb) {
            if let Some(k) = self.fold(x / y) {
                return k;
            }
        }
        if cb == Some(1.0) {
            return a;
        }
        if cb == Some(-1.0) {
            return self.neg(a);
        }
        if ca == Some(0.0) {
            return self.constant(0.0);
        }
        if let Some(c) = cb {
            if is_power_of_two(c) {
                let k = self.constant(1.0 / c);
                return self.mul(k, a);
            }
        }
        if let Node::Neg(p) = *self.node(a) {
            let d = self.div(p, b);
            return self.neg(d);
        }
        if let Node::Neg(q) = *self.node(b) {
            let d = self.div(a, q);
            return self.neg(d);
        }
        self.intern(Node::Div(a, b))
    }

    /// `−a`.
    pub fn neg(&mut self, a: Id) -> Id {
        if let Some(c) = self.as_const(a) {
            return self.constant(-c);
        }
        if let Node::Neg(x) = *self.node(a) {
            return x;
        }
        if let Some((c, y)) = self.const_factor(a) {
            let k = self.constant(-c);
            return self.mul(k, y);
        }
        self.intern(Node::Neg(a))
    }

    /// `a^n` (integer power).
    pub fn powi(&mut self, a: Id, n: i32) -> Id {
        if n == 0 {
            return self.constant(1.0);
        }
        if n == 1 {
            return a;
        }
        if let Some(c) = self.as_const(a) {
            if let Some(k) = self.fold(ops::powi(c, n)) {
                return k;
            }
        }
        match *self.node(a) {
            Node::Powi(x, m) => {
                if let Some(mn) = m.checked_mul(n) {
                    return self.powi(x, mn);
                }
            }
            Node::Neg(x) if n % 2 == 0 => return self.powi(x, n),
            _ => {}
        }
        self.intern(Node::Powi(a, n))
    }

    /// `√a`; `√(x²) = |x|`.
    pub fn sqrt(&mut self, a: Id) -> Id {
        if let Some(c) = self.as_const(a) {
            if let Some(k) = self.fold(c.sqrt()) {
                return k;
            }
        }
        if let Node::Powi(x, 2) = *self.node(a) {
            return self.abs(x);
        }
        self.intern(Node::Sqrt(a))
    }

    /// `sin a`; `sin(−x) = −sin x`.
    pub fn sin(&mut self, a: Id) -> Id {
        if let Some(c) = self.as_const(a) {
            if let Some(k) = self.fold(c.sin()) {
                return k;
            }
        }
        if let Node::Neg(x) = *self.node(a) {
            let s = self.sin(x);
            return self.neg(s);
        }
        if let Node::Atan2(y, x) = *self.node(a) {
            return self.atan2_leg(y, x, y, 0.0);
        }
        self.intern(Node::Sin(a))
    }

    /// `cos a`; `cos(−x) = cos x`.
    pub fn cos(&mut self, a: Id) -> Id {
        if let Some(c) = self.as_const(a) {
            if let Some(k) = self.fold(c.cos()) {
                return k;
            }
        }
        if let Node::Neg(x) = *self.node(a) {
            return self.cos(x);
        }
        if let Node::Atan2(y, x) = *self.node(a) {
            return self.atan2_leg(y, x, x, 1.0);
        }
        self.intern(Node::Cos(a))
    }

    /// `leg · (1/√(x² + y²))` for `cos(atan2(y, x))` (`leg = x`, `at_origin = 1`) or
    /// `sin(atan2(y, x))` (`leg = y`, `at_origin = 0`), as
    /// `select(x² + y², leg · (1/√(x² + y²)), at_origin)`: the value of cos(atan2(0, 0)) =
    /// cos 0 = 1 and sin(atan2(0, 0)) = sin 0 = 0 at the origin. One reciprocal `1/r` is
    /// shared by both legs (hash-consing), so a (cos, sin) pair costs one division, not two.
    /// At the origin `1/r = ∞` and `leg · ∞` is NaN, but the select never returns it. The
    /// select is omitted when `x` or `y` is a nonzero constant (then `x² + y² > 0`). Assumes
    /// `x² + y²` finite.
    fn atan2_leg(&mut self, y: Id, x: Id, leg: Id, at_origin: f64) -> Id {
        let x2 = self.powi(x, 2);
        let y2 = self.powi(y, 2);
        let r2 = self.add(x2, y2);
        let r = self.sqrt(r2);
        let one = self.constant(1.0);
        let inv_r = self.div(one, r);
        let q = self.mul(leg, inv_r);
        let nonzero_const = |g: &Graph, v: Id| g.as_const(v).is_some_and(|c| c != 0.0);
        if nonzero_const(self, x) || nonzero_const(self, y) {
            return q;
        }
        let k = self.constant(at_origin);
        self.select(r2, q, k)
    }

    /// `scale · cos(atan2(y, x))` built as `select(x² + y², (scale·x) · (1/√(x² + y²)),
    /// scale)` (the form of [`Graph::cos`] of an atan2 with the leg scaled), so that it is one
    /// node, not `scale · cos(…)`: the product of `scale · cos` with another node is then one
    /// multiplication (the `(c·x)·y → c·(x·y)` rule would otherwise pull `scale` out of
    /// every product). The Clenshaw recurrence of the four-quadrant propeller multiplies by
    /// `2 cos β` at every degree. `scale = 1` is [`Graph::cos`] of `atan2(y, x)`.
    pub fn scaled_cos_of_atan2(&mut self, y: Id, x: Id, scale: f64) -> Id {
        let k = self.constant(scale);
        let leg = self.mul(k, x);
        self.atan2_leg(y, x, leg, scale)
    }

    /// `atan2(y, x)`.
    pub fn atan2(&mut self, y: Id, x: Id) -> Id {
        if let (Some(cy), Some(cx)) = (self.as_const(y), self.as_const(x)) {
            if let Some(k) = self.fold(cy.atan2(cx)) {
                return k;
            }
        }
        self.intern(Node::Atan2(y, x))
    }

    /// `|a|`.
    pub fn abs(&mut self, a: Id) -> Id {
        if let Some(c) = self.as_const(a) {
            return self.constant(ops::abs(c));
        }
        match *self.node(a) {
            Node::Abs(_) => return a,
            Node::Neg(x) => return self.abs(x),
            Node::Powi(_, n) if n % 2 == 0 => return a,
            _ => {}
        }
        self.intern(Node::Abs(a))
    }

    /// `sign a` (`sign 0 = 0`).
    pub fn sign(&mut self, a: Id) -> Id {
        if let Some(c) = self.as_const(a) {
            return self.constant(ops::sign(c));
        }
        match *self.node(a) {
            Node::Sign(_) => return a,
            Node::Neg(x) => {
                let s = self.sign(x);
                return self.neg(s);
            }
            _ => {}
        }
        self.intern(Node::Sign(a))
    }

    /// `min(a, b)`.
    pub fn min(&mut self, a: Id, b: Id) -> Id {
        if let (Some(x), Some(y)) = (self.as_const(a), self.as_const(b)) {
            return self.constant(ops::min(x, y));
        }
        if a == b {
            return a;
        }
        let (p, q) = sorted(a, b);
        self.intern(Node::Min(p, q))
    }

    /// `max(a, b)`.
    pub fn max(&mut self, a: Id, b: Id) -> Id {
        if let (Some(x), Some(y)) = (self.as_const(a), self.as_const(b)) {
            return self.constant(ops::max(x, y));
        }
        if a == b {
            return a;
        }
        let (p, q) = sorted(a, b);
        self.intern(Node::Max(p, q))
    }

    /// `if cond > 0 { a } else { b }`.
    pub fn select(&mut self, cond: Id, a: Id, b: Id) -> Id {
        if let Some(c) = self.as_const(cond) {
            return if c > 0.0 { a } else { b };
        }
        if a == b {
            return a;
        }
        self.intern(Node::Select(cond, a, b))
    }

    /// `Σ terms` as a balanced tree: the first ⌈n/2⌉ terms and the rest summed the same way,
    /// then added (so `a + b + c` is `(a + b) + c`, four terms `(a + b) + (c + d)`); `0` for
    /// no terms. The dependency chain is ⌈log₂ n⌉ additions deep, not n − 1.
    pub fn sum(&mut self, terms: &[Id]) -> Id {
        match terms.len() {
            0 => self.constant(0.0),
            1 => terms[0],
            n => {
                let (left, right) = terms.split_at(n.div_ceil(2));
                let l = self.sum(left);
                let r = self.sum(right);
                self.add(l, r)
            }
        }
    }

    /// `Σ a[i]·b[i]`, the products summed by [`Graph::sum`].
    ///
    /// # Panics
    /// If the lengths differ (a programming error).
    pub fn dot(&mut self, a: &[Id], b: &[Id]) -> Id {
        assert_eq!(a.len(), b.len(), "Graph::dot: operand lengths differ");
        let products: Vec<Id> = a.iter().zip(b).map(|(&x, &y)| self.mul(x, y)).collect();
        self.sum(&products)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn powers_of_two_have_exact_reciprocals() {
        for c in [
            1.0,
            2.0,
            0.5,
            -4.0,
            1024.0,
            2f64.powi(-1000),
            2f64.powi(1023),
        ] {
            assert!(is_power_of_two(c), "{c}");
            let x = 0.1f64;
            assert_eq!(x / c, x * (1.0 / c));
        }
        for c in [
            3.0,
            0.1,
            0.0,
            f64::INFINITY,
            f64::NAN,
            f64::MIN_POSITIVE / 4.0,
        ] {
            assert!(!is_power_of_two(c), "{c}");
        }
    }

    #[test]
    fn division_by_power_of_two_becomes_multiplication() {
        let mut g = Graph::new();
        let x = g.symbol("x");
        let four = g.constant(4.0);
        let q = g.div(x, four);
        let quarter = g.constant(0.25);
        assert_eq!(q, g.mul(quarter, x));
        let three = g.constant(3.0);
        let q3 = g.div(x, three);
        assert_eq!(*g.node(q3), Node::Div(x, three));
    }
}
