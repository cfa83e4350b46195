//! The tape interpreter agrees bit for bit with the graph's reference evaluator.

use codegen::{Graph, Id, Piecewise};
use codegen::{Tape, TapeError};
use proptest::prelude::*;

/// Random expression over all operations (including the non-smooth ones and raw division).
#[derive(Clone, Debug)]
enum R {
    X(usize),
    C(f64),
    Un(u8, Box<R>),
    Bin(u8, Box<R>, Box<R>),
    Powi(Box<R>, i32),
    Select(Box<R>, Box<R>, Box<R>),
}

fn recipe() -> impl Strategy<Value = R> {
    let leaf = prop_oneof![(0usize..4).prop_map(R::X), (-3.0f64..3.0).prop_map(R::C)];
    leaf.prop_recursive(6, 60, 3, |inner| {
        prop_oneof![
            (0u8..10, inner.clone()).prop_map(|(k, a)| R::Un(k, Box::new(a))),
            (0u8..7, inner.clone(), inner.clone()).prop_map(|(k, a, b)| R::Bin(
                k,
                Box::new(a),
                Box::new(b)
            )),
            (inner.clone(), -4i32..6).prop_map(|(a, n)| R::Powi(Box::new(a), n)),
            (inner.clone(), inner.clone(), inner).prop_map(|(c, a, b)| R::Select(
                Box::new(c),
                Box::new(a),
                Box::new(b)
            )),
        ]
    })
}

fn build(g: &mut Graph, r: &R, xs: &[Id]) -> Id {
    match r {
        R::X(i) => xs[*i],
        R::C(c) => g.constant(*c),
        R::Un(k, a) => {
            let a = build(g, a, xs);
            match k {
                0 => g.neg(a),
                1 => g.sqrt(a),
                2 => g.sin(a),
                3 => g.cos(a),
                4 => g.abs(a),
                5 => g.sign(a),
                // a piecewise cubic of order k − 6 (its derivatives come from the gradient too)
                k => {
                    let curve = Piecewise::new(
                        vec![-2.0, -0.5, 0.75, 2.0],
                        vec![
                            [-1.0, 0.5, 0.25, -0.2],
                            [-0.3, 0.6, -0.4, 0.1],
                            [0.2, 0.1, 0.3, -0.05],
                        ],
                        -1.0,
                        0.4,
                    )
                    .expect("a valid test curve");
                    let table = g.piecewise_table(curve);
                    g.piecewise(a, table, k - 6)
                }
            }
        }
        R::Bin(k, a, b) => {
            let (a, b) = (build(g, a, xs), build(g, b, xs));
            match k {
                0 => g.add(a, b),
                1 => g.sub(a, b),
                2 => g.mul(a, b),
                3 => g.div(a, b),
                4 => g.atan2(a, b),
                5 => g.min(a, b),
                _ => g.max(a, b),
            }
        }
        R::Powi(a, n) => {
            let a = build(g, a, xs);
            g.powi(a, *n)
        }
        R::Select(c, a, b) => {
            let (c, a, b) = (build(g, c, xs), build(g, a, xs), build(g, b, xs));
            g.select(c, a, b)
        }
    }
}

fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]
    #[test]
    fn tape_equals_graph_eval(
        rs in proptest::collection::vec(recipe(), 1..4),
        p in proptest::array::uniform4(-2.0f64..2.0),
        with_derivs in any::<bool>(),
        fixed in 0usize..5,
    ) {
        let mut g = Graph::new();
        let xs = [g.symbol("a"), g.symbol("b"), g.symbol("c"), g.symbol("d")];
        let mut outs: Vec<Id> = rs.iter().map(|r| build(&mut g, r, &xs)).collect();
        if with_derivs {
            let f = outs[0];
            let grad = g.gradient(f, &xs);
            outs.extend(grad);
        }
        let tape = Tape::new(&g, &xs, &outs).unwrap();
        prop_assert_eq!(tape.n_inputs(), 4);
        prop_assert_eq!(tape.n_outputs(), outs.len());
        let reference = g.eval(&outs, &|s| p[xs.iter().position(|&q| q == s).unwrap()]);
        let mut out = vec![0.0; outs.len()];
        let mut scratch = Vec::new();
        tape.eval(&p, &mut out, &mut scratch);
        for (k, (a, b)) in out.iter().zip(&reference).enumerate() {
            prop_assert!(same(*a, *b), "output {}: tape {} vs graph {}", k, a, b);
        }
        // The tape reading only the inputs it uses after the first `fixed`: the same bits
        // on the kept inputs, and what it drops is unused (NaN there changes nothing).
        let (compact, kept) = tape.reading_only_used_inputs(fixed);
        let fixed = fixed.min(4);
        prop_assert_eq!(compact.n_inputs(), fixed + kept.len());
        prop_assert!(kept.windows(2).all(|w| w[0] < w[1]) && kept.iter().all(|&j| fixed + j < 4));
        let ins: Vec<f64> = p[..fixed].iter().copied().chain(kept.iter().map(|&j| p[fixed + j])).collect();
        let mut out3 = vec![0.0; outs.len()];
        compact.eval(&ins, &mut out3, &mut Vec::new());
        let mut poisoned = p;
        for (j, v) in poisoned.iter_mut().enumerate().skip(fixed) {
            if !kept.contains(&(j - fixed)) {
                *v = f64::NAN;
            }
        }
        let mut out4 = vec![0.0; outs.len()];
        tape.eval(&poisoned, &mut out4, &mut Vec::new());
        for (k, ((a, b), c)) in out.iter().zip(&out3).zip(&out4).enumerate() {
            prop_assert!(same(*a, *b), "output {}: compact tape {} vs tape {}", k, b, a);
            prop_assert!(same(*a, *c), "output {}: a dropped input is read", k);
        }
        // reuse: no reallocation, same result
        let cap = scratch.capacity();
        let mut out2 = vec![0.0; outs.len()];
        tape.eval(&p, &mut out2, &mut scratch);
        prop_assert_eq!(scratch.capacity(), cap);
        for (a, b) in out.iter().zip(&out2) {
            prop_assert!(same(*a, *b));
        }
    }
}

#[test]
fn leaf_outputs_and_input_order() {
    let mut g = Graph::new();
    let x = g.symbol("x");
    let y = g.symbol("y");
    let c = g.constant(2.5);
    let d = g.div(x, y);
    // inputs given in the order (y, x)
    let tape = Tape::new(&g, &[y, x], &[d, x, c, y]).unwrap();
    let mut out = [0.0; 4];
    let mut scratch = Vec::new();
    tape.eval(&[4.0, 1.0], &mut out, &mut scratch);
    assert_eq!(out, [0.25, 1.0, 2.5, 4.0]);
    assert_eq!(tape.n_instructions(), 1);
}

#[test]
fn errors_are_clear() {
    let mut g = Graph::new();
    let x = g.symbol("x");
    let y = g.symbol("theta");
    let f = g.mul(x, y);
    let err = Tape::new(&g, &[x], &[f]).unwrap_err();
    assert_eq!(err, TapeError::UnboundSymbol("theta".into()));
    assert!(err.to_string().contains("`theta`"));
    assert_eq!(
        Tape::new(&g, &[x, x], &[f]).unwrap_err(),
        TapeError::DuplicateInput("x".into())
    );
    assert_eq!(
        Tape::new(&g, &[x, f], &[f]).unwrap_err(),
        TapeError::InputNotSymbol { index: 1 }
    );
    let tape = Tape::new(&g, &[x, y], &[f]).unwrap();
    let mut out = [0.0; 1];
    let mut scratch = Vec::new();
    assert_eq!(
        tape.try_eval(&[1.0], &mut out, &mut scratch),
        Err(TapeError::InputLength {
            expected: 2,
            got: 1
        })
    );
    assert_eq!(
        tape.try_eval(&[1.0, 2.0], &mut [0.0; 2], &mut scratch),
        Err(TapeError::OutputLength {
            expected: 1,
            got: 2
        })
    );
}

#[test]
fn negations_fold_into_subtractions() {
    let mut g = Graph::new();
    let x = g.symbol("x");
    let y = g.symbol("y");
    let d = g.sub(x, y); // x + (−y)
    let nx = g.neg(x);
    let ny = g.neg(y);
    let s = g.add(nx, ny); // (−x) + (−y)
    let tape = Tape::new(&g, &[x, y], &[d, s]).unwrap();
    assert_eq!(tape.n_instructions(), 2);
    let mut out = [0.0; 2];
    tape.eval(&[5.0, 3.0], &mut out, &mut Vec::new());
    assert_eq!(out, [2.0, -8.0]);
    // a negation that is itself an output keeps its instruction
    let tape = Tape::new(&g, &[x, y], &[d, ny]).unwrap();
    assert_eq!(tape.n_instructions(), 2);
    let mut out = [0.0; 2];
    tape.eval(&[5.0, 3.0], &mut out, &mut Vec::new());
    assert_eq!(out, [2.0, -3.0]);
}
