//! Differentiation skips the nodes that do not depend on the variable (per-node symbol
//! support): the derivatives are unchanged, hand-derived here, including symbols past the
//! first 64-bit word of the support sets and a Jacobian over many independent terms.

use codegen::{Graph, Id};

#[test]
fn derivatives_with_independent_subgraphs_are_the_hand_derivatives() {
    let mut g = Graph::new();
    // 130 filler symbols first, so x, a, b, c have indices past two support words.
    let filler: Vec<Id> = (0..130).map(|i| g.symbol(&format!("s{i}"))).collect();
    let (x, a, b, c) = (g.symbol("x"), g.symbol("a"), g.symbol("b"), g.symbol("c"));
    // f = sin(a·x) + cos(b)·c³ + atan2(b, c)·x + |c|·s0
    let ax = g.mul(a, x);
    let t1 = g.sin(ax);
    let cb = g.cos(b);
    let c3 = g.powi(c, 3);
    let t2 = g.mul(cb, c3);
    let at = g.atan2(b, c);
    let t3 = g.mul(at, x);
    let ac = g.abs(c);
    let t4 = g.mul(ac, filler[0]);
    let f = g.sum(&[t1, t2, t3, t4]);
    let (xv, av, bv, cv, s0) = (0.7, 1.3, -0.4, 2.1, 0.25);
    let val = |id: Id| match id {
        _ if id == x => xv,
        _ if id == a => av,
        _ if id == b => bv,
        _ if id == c => cv,
        _ if id == filler[0] => s0,
        _ => 0.0,
    };
    let dx = g.diff(f, x);
    let da = g.diff(f, a);
    let ds0 = g.diff(f, filler[0]);
    let ds1 = g.diff(f, filler[1]);
    let got = g.eval(&[dx, da, ds0], &val);
    let f64_atan2 = f64::atan2(bv, cv);
    // ∂f/∂x = a cos(a x) + atan2(b, c); ∂f/∂a = x cos(a x); ∂f/∂s0 = |c|.
    let want = [
        av * (av * xv).cos() + f64_atan2,
        xv * (av * xv).cos(),
        cv.abs(),
    ];
    for (k, (g_, w)) in got.iter().zip(&want).enumerate() {
        assert!(
            (g_ - w).abs() <= 1e-14 * w.abs().max(1.0),
            "{k}: {g_} vs {w}"
        );
    }
    // f does not contain s1: its derivative is the constant 0.
    assert_eq!(g.as_const(ds1), Some(0.0));
}

#[test]
fn jacobian_over_many_independent_terms() {
    // y_i = Σ_k w_ik · n_k², n_k a separate symbol per term: ∂y_i/∂n_k = 2 w_ik n_k.
    let n_terms = 300;
    let mut g = Graph::new();
    let ns: Vec<Id> = (0..n_terms).map(|k| g.symbol(&format!("n{k}"))).collect();
    let ys: Vec<Id> = (0..3)
        .map(|i| {
            let terms: Vec<Id> = ns
                .iter()
                .enumerate()
                .map(|(k, &n)| {
                    let w = g.constant(1.0 + (i * n_terms + k) as f64 / 7.0);
                    let n2 = g.powi(n, 2);
                    g.mul(w, n2)
                })
                .collect();
            g.sum(&terms)
        })
        .collect();
    let jac = g.jacobian(&ys, &ns);
    let flat: Vec<Id> = jac.iter().flatten().copied().collect();
    let val = |id: Id| {
        ns.iter()
            .position(|&n| n == id)
            .map_or(0.0, |k| 0.5 + k as f64)
    };
    let got = g.eval(&flat, &val);
    for i in 0..3 {
        for k in 0..n_terms {
            let w = 1.0 + (i * n_terms + k) as f64 / 7.0;
            let want = 2.0 * w * (0.5 + k as f64);
            let v = got[i * n_terms + k];
            assert!(
                (v - want).abs() <= 1e-12 * want,
                "({i}, {k}): {v} vs {want}"
            );
        }
    }
}
