//! A tape reading piecewise cubics (`Op::Piecewise`), compiled: bit for bit the tape's values
//! for every derivative order, at knots, between them, outside, at ±∞ and NaN, and still after
//! the tape (and the graph that owned the curves) is dropped.

use codegen::Tape;
use codegen::{Graph, Piecewise};
use fathom_jit::compile::{Compiler, Job, Slot};

#[test]
fn compiled_piecewise_has_the_tapes_bits_and_outlives_its_tape() {
    // Two curves; the second reads the first's value, so a curve feeds another.
    let mut g = Graph::new();
    let x = g.symbol("x");
    let a = Piecewise::new(
        vec![-2.0, -0.5, 0.0, 1.25, 3.0],
        vec![
            [-1.0, 0.3, -0.2, 0.05],
            [-0.4, 0.9, 0.1, -0.3],
            [0.0, 1.1, -0.7, 0.2],
            [0.35, 0.2, 0.4, -0.1],
        ],
        -1.0,
        0.9,
    )
    .unwrap();
    let b = Piecewise::new(vec![-1.0, 1.0], vec![[2.0, -1.0, 0.5, 0.25]], 2.0, 1.75).unwrap();
    let (ka, kb) = (g.piecewise_table(a), g.piecewise_table(b));
    let p0 = g.piecewise(x, ka, 0);
    let p1 = g.diff(p0, x);
    let p2 = g.diff(p1, x);
    let p3 = g.diff(p2, x);
    let nested = g.piecewise(p0, kb, 0);
    let d_nested = g.diff(nested, x);
    let outs = [p0, p1, p2, p3, nested, d_nested];
    let tape = Tape::new(&g, &[x], &outs).unwrap();
    assert_eq!(tape.curves().len(), 2);

    let xs = [
        f64::NEG_INFINITY,
        -5.0,
        -2.0,
        -1.999,
        -0.5,
        -0.25,
        0.0,
        0.6,
        1.25,
        2.9999,
        3.0,
        7.0,
        f64::INFINITY,
        f64::NAN,
    ];
    let mut want = Vec::new();
    let mut scratch = Vec::new();
    for &v in &xs {
        let mut o = [0.0; 6];
        tape.eval(&[v], &mut o, &mut scratch);
        want.push(o);
    }

    let job = Job {
        name: "piecewise".into(),
        tape: &tape,
        direct: vec![Slot {
            slice: 0,
            offset: 0,
        }],
        outputs: (0..6)
            .map(|k| Slot {
                slice: 0,
                offset: k,
            })
            .collect(),
    };
    let (code, fns) = Compiler::host().unwrap().compile(&[job]).unwrap();
    drop(tape);
    drop(g);
    for (&v, want) in xs.iter().zip(&want) {
        let input = [v];
        let mut out = [0.0f64; 6];
        let ins = [input.as_ptr()];
        let outs = [out.as_mut_ptr()];
        // SAFETY: one input slice of one element, one output slice of six, no parameters.
        unsafe { fns[0](ins.as_ptr(), std::ptr::null(), outs.as_ptr()) };
        for k in 0..6 {
            assert_eq!(out[k].to_bits(), want[k].to_bits(), "output {k} at x = {v}");
        }
    }
    drop(code);
}
