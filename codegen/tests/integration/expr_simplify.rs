//! Simplification identities and hash-consing of the expression graph.

use codegen::{Graph, Node};

#[test]
fn hash_consing_commutative_ops() {
    let mut g = Graph::new();
    let a = g.symbol("a");
    let b = g.symbol("b");
    assert_eq!(g.symbol("a"), a);
    assert_eq!(g.symbol_name(a), Some("a"));
    assert_eq!(g.add(a, b), g.add(b, a));
    assert_eq!(g.mul(a, b), g.mul(b, a));
    assert_eq!(g.min(a, b), g.min(b, a));
    assert_eq!(g.max(a, b), g.max(b, a));
    let s1 = g.sin(a);
    let s2 = g.sin(a);
    assert_eq!(s1, s2);
    assert_ne!(g.div(a, b), g.div(b, a));
}

#[test]
fn identities() {
    let mut g = Graph::new();
    let x = g.symbol("x");
    let zero = g.constant(0.0);
    let one = g.constant(1.0);
    assert_eq!(g.add(x, zero), x);
    assert_eq!(g.add(zero, x), x);
    assert_eq!(g.mul(x, one), x);
    assert_eq!(g.mul(x, zero), zero);
    assert_eq!(g.div(x, one), x);
    assert_eq!(g.div(zero, x), zero);
    let nx = g.neg(x);
    assert_eq!(g.neg(nx), x);
    assert_eq!(g.sub(x, x), zero);
    assert_eq!(g.add(x, nx), zero);
    assert_eq!(g.powi(x, 0), one);
    assert_eq!(g.powi(x, 1), x);
    let xx = g.mul(x, x);
    assert_eq!(*g.node(xx), Node::Powi(x, 2));
    let ax = g.abs(x);
    assert_eq!(g.abs(ax), ax);
    // x/x is not simplified (unsafe at 0)
    let q = g.div(x, x);
    assert_eq!(*g.node(q), Node::Div(x, x));
}

#[test]
fn constant_folding_and_chains() {
    let mut g = Graph::new();
    let x = g.symbol("x");
    let c2 = g.constant(2.0);
    let c3 = g.constant(3.0);
    let s5 = g.add(c2, c3);
    assert_eq!(g.as_const(s5), Some(5.0));
    let m = g.mul(c2, c3);
    assert_eq!(g.as_const(m), Some(6.0));
    let t = g.mul(c3, x);
    let tt = g.mul(c2, t);
    let c6 = g.constant(6.0);
    assert_eq!(tt, g.mul(c6, x));
    // x + x = 2x, 2x + 3x = 5x
    assert_eq!(g.add(x, x), g.mul(c2, x));
    let t2 = g.mul(c2, x);
    let s = g.add(t2, t);
    let c5 = g.constant(5.0);
    assert_eq!(s, g.mul(c5, x));
    // 1 + (2 + x) = 3 + x
    let one = g.constant(1.0);
    let a = g.add(c2, x);
    let b = g.add(one, a);
    assert_eq!(b, g.add(c3, x));
    // transcendental of constants
    let s = g.sin(c2);
    assert_eq!(g.as_const(s), Some(2f64.sin()));
    let r = g.sqrt(c2);
    assert_eq!(g.as_const(r), Some(2f64.sqrt()));
    let n = g.neg(c2);
    assert_eq!(g.as_const(n), Some(-2.0));
    let sg = g.sign(n);
    assert_eq!(g.as_const(sg), Some(-1.0));
    let z = g.constant(-0.0);
    assert_eq!(z, g.constant(0.0));
    let sz = g.sign(z);
    assert_eq!(g.as_const(sz), Some(0.0));
}

#[test]
fn never_fold_to_non_finite() {
    let mut g = Graph::new();
    let one = g.constant(1.0);
    let zero = g.constant(0.0);
    let q = g.div(one, zero);
    assert_eq!(g.as_const(q), None);
    assert_eq!(*g.node(q), Node::Div(one, zero));
    let m1 = g.constant(-1.0);
    let r = g.sqrt(m1);
    assert_eq!(g.as_const(r), None);
    let big = g.constant(1e300);
    let p = g.mul(big, big);
    assert_eq!(g.as_const(p), None);
    let v = g.eval(&[q, r, p], &|_| 0.0);
    assert!(v[0].is_infinite() && v[1].is_nan() && v[2].is_infinite());
}

#[test]
fn sum_dot_substitute_depends() {
    let mut g = Graph::new();
    let x = g.symbol("x");
    let y = g.symbol("y");
    let p = g.symbol("p");
    let e = g.sum(&[]);
    assert_eq!(g.as_const(e), Some(0.0));
    let d = g.dot(&[x, y], &[p, p]);
    assert!(g.depends_on(d, &[p]));
    assert!(!g.depends_on(x, &[p, y]));
    let c = g.constant(2.0);
    let map = [(p, c)].into_iter().collect();
    let out = g.substitute(&[d], &map);
    let v = g.eval(&out, &|s| if s == x { 3.0 } else { 5.0 });
    assert_eq!(v[0], 16.0);
    assert!(!g.depends_on(out[0], &[p]));
    // fully constant after substitution folds
    let e = g.mul(p, p);
    let out = g.substitute(&[e], &map);
    assert_eq!(g.as_const(out[0]), Some(4.0));
}

#[test]
fn deterministic_ids() {
    let build = || {
        let mut g = Graph::new();
        let x = g.symbol("x");
        let y = g.symbol("y");
        let s = g.sin(x);
        let t = g.mul(s, y);
        let a = g.atan2(t, x);
        let d = g.diff(a, x);
        let nodes: Vec<Node> = g
            .reachable(&[d])
            .iter()
            .map(|&i| g.node(i).clone())
            .collect();
        (g.len(), d, nodes)
    };
    assert_eq!(build(), build());
}

#[test]
fn infix_rendering() {
    let mut g = Graph::new();
    let x = g.symbol("x");
    let y = g.symbol("theta");
    let s = g.sin(y);
    let two = g.constant(2.0);
    let t = g.mul(two, s);
    let f = g.sub(x, t);
    assert_eq!(g.to_infix(f, 100), "x + (sin(theta) * -2.0)");
    let p = g.powi(x, 3);
    let q = g.div(p, y);
    let a = g.atan2(q, x);
    assert_eq!(g.to_infix(a, 100), "atan2((x^3) / theta, x)");
    let mut e = x;
    for _ in 0..100 {
        e = g.mul(e, e);
        e = g.add(e, y);
    }
    let txt = g.to_infix(e, 60);
    assert!(txt.ends_with('…') && txt.chars().count() <= 61, "{txt}");
}
