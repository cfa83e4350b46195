//! Derivatives against central finite differences and hand derivations.

use codegen::{Graph, Id};
use proptest::prelude::*;

/// Central difference of the scalar `f` (as a graph expression) in symbol `x` at `point`.
fn central_diff(g: &Graph, f: Id, syms: &[Id], point: &[f64], j: usize) -> f64 {
    let h = 1e-6 * point[j].abs().max(1.0);
    let at = |dx: f64| {
        let mut p = point.to_vec();
        p[j] += dx;
        let v = |s: Id| p[syms.iter().position(|&q| q == s).unwrap()];
        g.eval(&[f], &v)[0]
    };
    (at(h) - at(-h)) / (2.0 * h)
}

fn eval_at(g: &Graph, f: Id, syms: &[Id], point: &[f64]) -> f64 {
    let v = |s: Id| point[syms.iter().position(|&q| q == s).unwrap()];
    g.eval(&[f], &v)[0]
}

fn check_all(g: &mut Graph, f: Id, syms: &[Id], point: &[f64]) -> Result<(), TestCaseError> {
    for j in 0..syms.len() {
        let d = g.diff(f, syms[j]);
        let exact = eval_at(g, d, syms, point);
        let fd = central_diff(g, f, syms, point, j);
        let tol = 1e-6 * (1.0 + exact.abs().max(fd.abs()));
        prop_assert!(
            (exact - fd).abs() <= tol,
            "d/dx{j}: exact {exact} vs fd {fd} at {point:?}"
        );
    }
    Ok(())
}

/// A random smooth expression, built so every operation stays in its smooth domain.
#[derive(Clone, Debug)]
enum R {
    X(usize),
    C(f64),
    Add(Box<R>, Box<R>),
    Sub(Box<R>, Box<R>),
    Mul(Box<R>, Box<R>),
    /// a / (1 + b²)
    Div(Box<R>, Box<R>),
    Neg(Box<R>),
    Sin(Box<R>),
    Cos(Box<R>),
    /// sqrt(1 + a²)
    Sqrt(Box<R>),
    Powi(Box<R>, i32),
    /// atan2(a, 2 + sin b)
    Atan2(Box<R>, Box<R>),
}

fn recipe() -> impl Strategy<Value = R> {
    let leaf = prop_oneof![(0usize..3).prop_map(R::X), (-2.0f64..2.0).prop_map(R::C)];
    leaf.prop_recursive(5, 40, 2, |inner| {
        let b = |r: R| Box::new(r);
        prop_oneof![
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| R::Add(b(x), b(y))),
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| R::Sub(b(x), b(y))),
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| R::Mul(b(x), b(y))),
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| R::Div(b(x), b(y))),
            inner.clone().prop_map(move |x| R::Neg(b(x))),
            inner.clone().prop_map(move |x| R::Sin(b(x))),
            inner.clone().prop_map(move |x| R::Cos(b(x))),
            inner.clone().prop_map(move |x| R::Sqrt(b(x))),
            (inner.clone(), 1i32..4).prop_map(move |(x, n)| R::Powi(b(x), n)),
            (inner.clone(), inner).prop_map(move |(x, y)| R::Atan2(b(x), b(y))),
        ]
    })
}

fn build(g: &mut Graph, r: &R, xs: &[Id]) -> Id {
    match r {
        R::X(i) => xs[*i],
        R::C(c) => g.constant(*c),
        R::Add(a, b) => {
            let (a, b) = (build(g, a, xs), build(g, b, xs));
            g.add(a, b)
        }
        R::Sub(a, b) => {
            let (a, b) = (build(g, a, xs), build(g, b, xs));
            g.sub(a, b)
        }
        R::Mul(a, b) => {
            let (a, b) = (build(g, a, xs), build(g, b, xs));
            g.mul(a, b)
        }
        R::Div(a, b) => {
            let (a, b) = (build(g, a, xs), build(g, b, xs));
            let one = g.constant(1.0);
            let b2 = g.powi(b, 2);
            let den = g.add(one, b2);
            g.div(a, den)
        }
        R::Neg(a) => {
            let a = build(g, a, xs);
            g.neg(a)
        }
        R::Sin(a) => {
            let a = build(g, a, xs);
            g.sin(a)
        }
        R::Cos(a) => {
            let a = build(g, a, xs);
            g.cos(a)
        }
        R::Sqrt(a) => {
            let a = build(g, a, xs);
            let one = g.constant(1.0);
            let a2 = g.mul(a, a);
            let s = g.add(one, a2);
            g.sqrt(s)
        }
        R::Powi(a, n) => {
            let a = build(g, a, xs);
            g.powi(a, *n)
        }
        R::Atan2(a, b) => {
            let (a, b) = (build(g, a, xs), build(g, b, xs));
            let two = g.constant(2.0);
            let s = g.sin(b);
            let x = g.add(two, s);
            g.atan2(a, x)
        }
    }
}

/// The recipe evaluated directly in `f64`, without the graph (no simplification, no
/// sharing); also returns the largest intermediate magnitude (the rounding scale).
fn direct(r: &R, x: &[f64]) -> (f64, f64) {
    let un = |a: &R, f: &dyn Fn(f64) -> f64| {
        let (v, m) = direct(a, x);
        let y = f(v);
        (y, m.max(y.abs()))
    };
    let bin = |a: &R, b: &R, f: &dyn Fn(f64, f64) -> f64| {
        let ((u, mu), (v, mv)) = (direct(a, x), direct(b, x));
        let y = f(u, v);
        (y, mu.max(mv).max(y.abs()))
    };
    match r {
        R::X(i) => (x[*i], x[*i].abs()),
        R::C(c) => (*c, c.abs()),
        R::Add(a, b) => bin(a, b, &|u, v| u + v),
        R::Sub(a, b) => bin(a, b, &|u, v| u - v),
        R::Mul(a, b) => bin(a, b, &|u, v| u * v),
        R::Div(a, b) => bin(a, b, &|u, v| u / (1.0 + v * v)),
        R::Neg(a) => un(a, &|v| -v),
        R::Sin(a) => un(a, &f64::sin),
        R::Cos(a) => un(a, &f64::cos),
        R::Sqrt(a) => un(a, &|v| (1.0 + v * v).sqrt()),
        R::Powi(a, n) => un(a, &|v| v.powi(*n)),
        R::Atan2(a, b) => bin(a, b, &|u, v| u.atan2(2.0 + v.sin())),
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// The simplifying constructors preserve values: the graph evaluates to the directly
    /// computed recipe up to rounding (re-association of constant chains, like terms).
    #[test]
    fn simplification_preserves_values(
        r in recipe(),
        p in proptest::array::uniform3(-1.5f64..1.5),
    ) {
        let mut g = Graph::new();
        let xs = [g.symbol("x0"), g.symbol("x1"), g.symbol("x2")];
        let f = build(&mut g, &r, &xs);
        let (want, scale) = direct(&r, &p);
        prop_assume!(scale < 1e8);
        let got = eval_at(&g, f, &xs, &p);
        // rounding differences of re-associated chains are a few ulps of the largest
        // intermediate, amplified at most by the derivative of the smooth ops (bounded here)
        let tol = 1e-12 * (1.0 + scale) + 1e-12 * want.abs();
        prop_assert!((got - want).abs() <= tol, "{got} vs {want} (scale {scale})");
    }

    #[test]
    fn composed_expressions_match_finite_differences(
        r in recipe(),
        p in proptest::array::uniform3(-1.5f64..1.5),
    ) {
        let mut g = Graph::new();
        let xs = [g.symbol("x0"), g.symbol("x1"), g.symbol("x2")];
        let f = build(&mut g, &r, &xs);
        let v = eval_at(&g, f, &xs, &p);
        prop_assume!(v.is_finite() && v.abs() < 1e6);
        check_all(&mut g, f, &xs, &p)?;
    }

    #[test]
    fn every_op_matches_finite_differences(
        a in -3.0f64..3.0, b in -3.0f64..3.0, c in -3.0f64..3.0, n in -3i32..5,
    ) {
        // keep away from the kinks and singular points of the non-smooth ops
        prop_assume!(a.abs() > 1e-2 && b.abs() > 1e-2 && c.abs() > 1e-2 && (a - b).abs() > 1e-2);
        let mut g = Graph::new();
        let (x, y, z) = (g.symbol("x"), g.symbol("y"), g.symbol("z"));
        let syms = [x, y, z];
        let p = [a, b, c];
        let ops: Vec<Id> = vec![
            g.add(x, y), g.sub(x, y), g.mul(x, y), g.div(x, y), g.neg(x), g.powi(x, n),
            { let ax = g.abs(x); g.sqrt(ax) }, g.sin(x), g.cos(x), g.atan2(x, y), g.abs(x),
            g.sign(x), g.min(x, y), g.max(x, y), g.select(z, x, y),
            { let m = g.mul(x, y); let s = g.sin(m); g.div(s, z) },
        ];
        for f in ops {
            check_all(&mut g, f, &syms, &p)?;
        }
    }
}

#[test]
fn atan2_hand_derived() {
    // d/dx atan2(x², 1 + x) = (2x(1 + x) − x²)/((1 + x)² + x⁴) = (x² + 2x)/((1 + x)² + x⁴)
    let mut g = Graph::new();
    let x = g.symbol("x");
    let x2 = g.powi(x, 2);
    let one = g.constant(1.0);
    let den = g.add(one, x);
    let f = g.atan2(x2, den);
    let d = g.diff(f, x);
    for xv in [1.0f64, -0.3, 2.5, 0.0] {
        let want = (xv * xv + 2.0 * xv) / ((1.0 + xv).powi(2) + xv.powi(4));
        let got = g.eval(&[d], &|_| xv)[0];
        assert!(
            (got - want).abs() <= 1e-15 * (1.0 + want.abs()),
            "{xv}: {got} vs {want}"
        );
    }
    // at x = 1: exactly 3/5
    assert!((g.eval(&[d], &|_| 1.0)[0] - 0.6).abs() < 1e-15);
}

#[test]
fn nonsmooth_conventions() {
    let mut g = Graph::new();
    let x = g.symbol("x");
    let y = g.symbol("y");
    let ax = g.abs(x);
    let dax = g.diff(ax, x);
    assert_eq!(g.eval(&[dax], &|_| 0.0)[0], 0.0);
    assert_eq!(g.eval(&[dax], &|_| -2.0)[0], -1.0);
    assert_eq!(g.eval(&[dax], &|_| 3.0)[0], 1.0);
    let sx = g.sign(x);
    let ds = g.diff(sx, x);
    assert_eq!(g.as_const(ds), Some(0.0));
    // atan2 at (0, 0): derivative 0, not NaN
    let a = g.atan2(y, x);
    let grad = g.gradient(a, &[x, y]);
    let v = g.eval(&grad, &|_| 0.0);
    assert_eq!(v, vec![0.0, 0.0]);
    // and away from the origin: d/dx atan2(y, x) = −y/(x² + y²), d/dy = x/(x² + y²)
    let v = g.eval(&grad, &|s| if s == x { 3.0 } else { 4.0 });
    assert!((v[0] + 4.0 / 25.0).abs() < 1e-16 && (v[1] - 3.0 / 25.0).abs() < 1e-16);
    // min/max on ties take the first operand's derivative branch consistently with eval
    let m = g.min(x, y);
    let dm = g.gradient(m, &[x, y]);
    let v = g.eval(&dm, &|s| if s == x { 1.0 } else { 2.0 });
    assert_eq!(v, vec![1.0, 0.0]);
    let v = g.eval(&dm, &|s| if s == x { 3.0 } else { 2.0 });
    assert_eq!(v, vec![0.0, 1.0]);
    // sqrt'(x) = 1/(2 sqrt x)
    let r = g.sqrt(x);
    let dr = g.diff(r, x);
    assert_eq!(g.eval(&[dr], &|_| 4.0)[0], 0.25);
}

#[test]
fn jacobian_shape_and_memo() {
    let mut g = Graph::new();
    let x = g.symbol("x");
    let y = g.symbol("y");
    let f1 = g.mul(x, y);
    let s = g.sin(x);
    let f2 = g.add(s, y);
    let len = g.len();
    let j = g.jacobian(&[f1, f2], &[x, y]);
    assert_eq!(j.len(), 2);
    assert_eq!(j[0], vec![y, x]);
    let one = g.constant(1.0);
    assert_eq!(j[1][1], one);
    assert_eq!(j[1][0], g.cos(x));
    // memoized: differentiating again creates nothing new
    let grown = g.len();
    assert!(grown >= len);
    let _ = g.jacobian(&[f1, f2], &[x, y]);
    assert_eq!(g.len(), grown);
}

/// A declared chain rule replaces the structural derivative: f = sin(u)·sin(u) + cos(u)²
/// with u = x·y is 1 for every (x, y); declared as ∂f = (2 cos u)·du (deliberately not the
/// true derivative 0), the derivative is exactly that rule, not the structural one, for both
/// symbols; with respect to a non-symbol node the structural rule still applies.
#[test]
fn declared_chain_rule_is_used_for_every_symbol() {
    let mut g = Graph::new();
    let (x, y) = (g.symbol("x"), g.symbol("y"));
    let u = g.mul(x, y);
    let su = g.sin(u);
    let cu = g.cos(u);
    let s2 = g.mul(su, su);
    let c2 = g.powi(cu, 2);
    let f = g.add(s2, c2);
    let two = g.constant(2.0);
    let partial = g.mul(two, cu);
    g.set_chain_rule(f, &[(u, partial)]);
    let syms = [x, y];
    let p = [0.7, -1.3];
    let dfx = g.diff(f, x);
    let dfy = g.diff(f, y);
    // 2 cos(xy)·y and 2 cos(xy)·x
    assert_eq!(
        eval_at(&g, dfx, &syms, &p),
        2.0 * (0.7f64 * -1.3).cos() * -1.3
    );
    assert_eq!(
        eval_at(&g, dfy, &syms, &p),
        2.0 * (0.7f64 * -1.3).cos() * 0.7
    );
    // With respect to the node u itself (not a symbol): the structural derivative, 0.
    let dfu = g.diff(f, u);
    assert!(eval_at(&g, dfu, &syms, &p).abs() < 1e-15);
    // A user of f differentiates through the rule.
    let h = g.mul(f, x);
    let dhx = g.diff(h, x);
    let want = 1.0 + 2.0 * (0.7f64 * -1.3).cos() * -1.3 * 0.7;
    assert!((eval_at(&g, dhx, &syms, &p) - want).abs() < 1e-14);
}

/// Declaring a rule for a node already differentiated drops the stale memo.
#[test]
fn chain_rule_declared_late_replaces_memoized_derivatives() {
    let mut g = Graph::new();
    let x = g.symbol("x");
    let s = g.sin(x);
    let f = g.mul(s, s);
    let before = g.diff(f, x);
    let three = g.constant(3.0);
    g.set_chain_rule(f, &[(x, three)]);
    let after = g.diff(f, x);
    assert_ne!(before, after);
    assert_eq!(g.as_const(after), Some(3.0));
}
