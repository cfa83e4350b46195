//! The piecewise-cubic node ([`Node::Piecewise`]): the BlueROV2 T200 bollard table as one node
//! gives the bits of the chain of selects it replaced (value and ∂T/∂n), at every knot, between
//! the knots, outside them, at ±∞; its higher derivatives are the cubic's, derived by hand;
//! the tape, and the emitted code compiled with `rustc`, agree with the graph bit for bit;
//! the counts, the shim's `no_std` build, and bad curves.

use codegen::vehicle::{pchip, pchip_by_selects};
use codegen::Tape;
use codegen::{emit_module, emitted_counts, Arg, Function, Module, ParamMode, Shape};
use codegen::{Graph, Node, Piecewise, PiecewiseError};
use model_spec::{Pchip, ThrustModel};

use crate::support::rustc::{build_no_std_with_libm, compile_and_run};

fn t200_thrust() -> Pchip {
    let spec = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../specs/bluerov2_heavy_t200.toml"
    );
    let m = model_spec::load(std::path::Path::new(spec)).unwrap();
    match &m.thrusters[0].model {
        ThrustModel::Table(t) => t.thrust.clone(),
        other => panic!("the T200 spec's first thruster is a table, not {other:?}"),
    }
}

/// Every knot, the midpoint and the quarter points of every segment, a point just below each
/// knot, outside the table on both sides, and ±∞.
fn probes(p: &Pchip) -> Vec<f64> {
    let mut xs = vec![f64::NEG_INFINITY, f64::INFINITY, -1e6, 1e6];
    for w in p.x.windows(2) {
        let h = w[1] - w[0];
        xs.extend([w[0], w[0] + 0.25 * h, w[0] + 0.5 * h, w[0] + 0.75 * h]);
        xs.push(f64::from_bits(w[1].to_bits() - 1).max(w[0])); // just below the next knot
    }
    xs.push(p.x[p.x.len() - 1]);
    xs.push(p.x[0] - 1.0);
    xs.push(p.x[p.x.len() - 1] + 1.0);
    xs
}

/// The T200 thrust table at the symbol `n`, as one node and as the select chain, in one graph:
/// (table, graph, n, node, chain).
fn both_forms() -> (Pchip, Graph, codegen::Id, codegen::Id, codegen::Id) {
    let p = t200_thrust();
    let mut g = Graph::new();
    let n = g.symbol("n");
    let node = pchip(&mut g, &p, n);
    let chain = pchip_by_selects(&mut g, &p, n);
    (p, g, n, node, chain)
}

#[test]
fn t200_table_as_one_node_has_the_bits_of_the_select_chain() {
    let (p, mut g, n, node, chain) = both_forms();
    assert!(matches!(g.node(node), Node::Piecewise(_, _, 0)));
    let (d_node, d_chain) = (g.diff(node, n), g.diff(chain, n));
    for x in probes(&p) {
        let v = g.eval(&[node, chain, d_node, d_chain], &|_| x);
        for (a, b, what) in [(0, 1, "T"), (2, 3, "T'")] {
            let (na, nb) = (v[a], v[b]);
            assert_eq!(na.to_bits(), nb.to_bits(), "{what}({x}): {na} vs {nb}");
        }
        assert_eq!(v[0].to_bits(), p.eval(x).to_bits(), "T({x}) vs Pchip::eval");
        let slope = p.slope(x);
        assert!(
            (v[2] - slope).abs() <= 1e-12 * slope.abs().max(1.0),
            "T'({x}) = {} vs Pchip::slope {slope}",
            v[2]
        );
    }
    // NaN: the node passes it through (the chain held the last value).
    let v = g.eval(&[node, d_node], &|_| f64::NAN);
    assert!(v[0].is_nan() && v[1].is_nan());
}

/// p(x) = 1 + 2s + 3s² + 4s³ on [1, 2), s = x − 1, and 5 + s on [2, 3): the derivatives by hand
/// (p' = 2 + 6s + 12s², p'' = 6 + 24s, p''' = 24 on the first segment; 1, 0, 0 on the second),
/// and the held values 1 (x < 1) and 9 (x ≥ 3) with derivatives 0.
#[test]
fn derivatives_are_the_cubics() {
    let curve = Piecewise::new(
        vec![1.0, 2.0, 3.0],
        vec![[1.0, 2.0, 3.0, 4.0], [5.0, 1.0, 0.0, 0.0]],
        1.0,
        9.0,
    )
    .unwrap();
    let mut g = Graph::new();
    let x = g.symbol("x");
    let k = g.piecewise_table(curve);
    let f = g.piecewise(x, k, 0);
    let d1 = g.diff(f, x);
    let d2 = g.diff(d1, x);
    let d3 = g.diff(d2, x);
    let d4 = g.diff(d3, x);
    assert_eq!(
        g.as_const(d4),
        Some(0.0),
        "a cubic's fourth derivative is 0"
    );
    let cases: [(f64, [f64; 4]); 6] = [
        (0.5, [1.0, 0.0, 0.0, 0.0]),
        (1.0, [1.0, 2.0, 6.0, 24.0]),
        (
            1.5,
            [1.0 + 1.0 + 0.75 + 0.5, 2.0 + 3.0 + 3.0, 6.0 + 12.0, 24.0],
        ),
        (2.0, [5.0, 1.0, 0.0, 0.0]),
        (2.5, [5.5, 1.0, 0.0, 0.0]),
        (3.0, [9.0, 0.0, 0.0, 0.0]),
    ];
    for (xv, want) in cases {
        let got = g.eval(&[f, d1, d2, d3], &|_| xv);
        assert_eq!(got, want, "x = {xv}");
    }
    // A derivative of a function of x: the chain rule through the table, d p(x²) = p'(x²)·2x.
    let x2 = g.powi(x, 2);
    let h = g.piecewise(x2, k, 0);
    let dh = g.diff(h, x);
    let v = g.eval(&[dh], &|_| 1.2f64.sqrt());
    let s = 1.2f64.sqrt().powi(2) - 1.0;
    let want = (2.0 + 6.0 * s + 12.0 * s * s) * 2.0 * 1.2f64.sqrt();
    assert!((v[0] - want).abs() < 1e-12, "{} vs {want}", v[0]);
    // Constant operands fold; the folded value is the evaluated one.
    let c = g.constant(1.5);
    let folded = g.piecewise(c, k, 1);
    assert_eq!(g.as_const(folded), Some(8.0));
}

#[test]
fn equal_curves_share_one_table() {
    let p = t200_thrust();
    let mut g = Graph::new();
    let (n, m) = (g.symbol("n"), g.symbol("m"));
    let a = pchip(&mut g, &p, n);
    let b = pchip(&mut g, &p, m);
    assert_eq!(g.piecewise_count(), 1);
    let (Node::Piecewise(_, ka, _), Node::Piecewise(_, kb, _)) = (g.node(a), g.node(b)) else {
        panic!("piecewise nodes");
    };
    assert_eq!(ka, kb);
}

#[test]
fn bad_curves_are_refused() {
    let shape = Piecewise::new(vec![0.0], vec![], 0.0, 0.0);
    assert_eq!(shape, Err(PiecewiseError::Shape { knots: 1, rows: 0 }));
    let rows = Piecewise::new(vec![0.0, 1.0, 2.0], vec![[0.0; 4]], 0.0, 0.0);
    assert_eq!(rows, Err(PiecewiseError::Shape { knots: 3, rows: 1 }));
    let order = Piecewise::new(vec![0.0, 1.0, 1.0], vec![[0.0; 4]; 2], 0.0, 0.0);
    assert_eq!(order, Err(PiecewiseError::Knots { index: 2 }));
    let nan = Piecewise::new(vec![0.0, f64::NAN], vec![[0.0; 4]], 0.0, 0.0);
    assert_eq!(nan, Err(PiecewiseError::Knots { index: 1 }));
    let inf = Piecewise::new(
        vec![0.0, 1.0],
        vec![[0.0, f64::INFINITY, 0.0, 0.0]],
        0.0,
        0.0,
    );
    assert_eq!(inf, Err(PiecewiseError::NonFinite));
    // A table whose coefficients overflow is built as the select chain, not refused: the
    // emitter then names the non-finite constant.
    let tight = Pchip::new(&[0.0, 1e-200, 1.0], &[0.0, 1.0, 2.0]);
    let mut g = Graph::new();
    let n = g.symbol("n");
    let t = pchip(&mut g, &tight, n);
    assert!(matches!(g.node(t), Node::Select(..)));
}

/// Module `name` with one function `f` of the scalar argument `arg` (symbol `x`).
fn one_function_module(name: &str, arg: &str, x: codegen::Id, output: Shape) -> Module {
    Module {
        name: name.into(),
        doc: format!("`{name}`."),
        params: vec![],
        functions: vec![Function {
            name: "f".into(),
            doc: "The outputs at the argument.".into(),
            args: vec![Arg {
                name: arg.into(),
                symbols: vec![x],
                scalar: true,
            }],
            output,
            output_labels: vec![],
        }],
        items: vec![],
    }
}

/// The thrust, its slope and second derivative of the T200 table, as one module.
fn t200_module(g: &mut Graph) -> Module {
    let p = t200_thrust();
    let n = g.symbol("n");
    let t = pchip(g, &p, n);
    let dt = g.diff(t, n);
    let ddt = g.diff(dt, n);
    one_function_module("t200", "n", n, Shape::Vector(vec![t, dt, ddt]))
}

#[test]
fn tape_and_emitted_code_agree_with_the_graph() {
    let p = t200_thrust();
    let mut g = Graph::new();
    let m = t200_module(&mut g);
    let Shape::Vector(outs) = &m.functions[0].output else {
        unreachable!()
    };
    let outs = outs.clone();
    let n = g.find_symbol("n").unwrap();
    let tape = Tape::new(&g, &[n], &outs).unwrap();
    assert_eq!(
        tape.curves().len(),
        1,
        "one table for T and its derivatives"
    );
    let xs = probes(&p);
    let mut want = Vec::new();
    let mut scratch = Vec::new();
    for &x in &xs {
        let v = g.eval(&outs, &|_| x);
        let mut t = [0.0; 3];
        tape.eval(&[x], &mut t, &mut scratch);
        for k in 0..3 {
            assert_eq!(t[k].to_bits(), v[k].to_bits(), "tape output {k} at {x}");
        }
        want.extend(v.iter().map(|v| v.to_bits()));
    }
    let src = emit_module(&mut g, &m, ParamMode::Baked).unwrap();
    assert!(
        src.contains("fn piecewise("),
        "the shim is emitted where a table is read"
    );
    assert_eq!(src.matches("const CURVE_").count(), 1);
    let list: Vec<String> = xs
        .iter()
        .map(|x| format!("f64::from_bits({})", x.to_bits()))
        .collect();
    let main = format!(
        "{src}\nfn main() {{\n    let m = t200::Model::nominal();\n    \
         for x in [{}] {{ for v in m.f(x) {{ print!(\"{{}} \", v.to_bits()); }} }}\n}}\n",
        list.join(", ")
    );
    let printed = compile_and_run("expr_piecewise_run", &main, "piecewise_bin");
    let got: Vec<u64> = printed
        .split_whitespace()
        .map(|b| b.parse().unwrap())
        .collect();
    assert_eq!(got, want);
    build_no_std_with_libm("expr_piecewise_no_std", &src);
}

#[test]
fn a_module_without_tables_has_no_piecewise_shim() {
    let mut g = Graph::new();
    let x = g.symbol("x");
    let y = g.mul(x, x);
    let m = one_function_module("sq", "x", x, Shape::Scalar(y));
    let src = emit_module(&mut g, &m, ParamMode::Baked).unwrap();
    assert!(!src.contains("piecewise"));
}

#[test]
fn counts_name_one_segment_not_every_segment() {
    let (_, g, _, node, chain) = both_forms();
    let one = codegen::dag_counts(&g, &[node]);
    let all = codegen::dag_counts(&g, &[chain]);
    assert_eq!((one.add, one.mul, one.other), (4, 3, 1));
    assert!(all.total() > 10 * one.total(), "{all} vs {one}");
}

/// `--stats` names the lookups: T, ∂T/∂n and ∂²T/∂n² of one table are three lookups and no
/// math-library call, and the line says so.
#[test]
fn stats_count_table_lookups() {
    let mut g = Graph::new();
    let m = t200_module(&mut g);
    let counts = emitted_counts(&mut g, &m, ParamMode::Baked).unwrap();
    let (_, libm) = &counts.libm[0];
    assert_eq!((libm.tables, libm.calls(), libm.sqrt), (3, 0, 0));
    assert!(libm.to_string().ends_with("+ 3 table lookups"), "{libm}");
}
