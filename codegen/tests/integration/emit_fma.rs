//! Fused multiply-adds ([`MulAdd::Fused`]): which additions fuse, the counts, the emitted
//! code compiled with `rustc` and run on inputs where one rounding and two differ, against
//! values derived by hand, and the same code built as `#![no_std]` with the `libm` feature.

use codegen::Graph;
use codegen::{emit_module, emit_module_with, emitted_counts_with, Arg, Function};
use codegen::{Module, MulAdd, Param, ParamMode, Shape};

use crate::support::rustc::{build_no_std_with_libm, compile_and_run};

/// f(v = [x, y, z]) for five functions:
/// - `sum`: x·y + z (the product read once: fuses);
/// - `diff`: z − x·y (the same, negated: fuses);
/// - `kept`: [x·y + z, x·y] (the product is an output: not fused);
/// - `shared`: (x·y + z)·(x·y) (the product is read twice: not fused);
/// - `scaled`: 3·x + z (a constant factor: fuses);
/// - `none`: x·y (no addition).
fn module(g: &mut Graph) -> Module {
    let (x, y, z) = (g.symbol("x"), g.symbol("y"), g.symbol("z"));
    let xy = g.mul(x, y);
    let sum = g.add(xy, z);
    let diff = g.sub(z, xy);
    let shared = g.mul(sum, xy);
    let three = g.constant(3.0);
    let x3 = g.mul(three, x);
    let scaled = g.add(x3, z);
    let arg = || Arg {
        name: "v".into(),
        symbols: vec![x, y, z],
        scalar: false,
    };
    let f = |name: &str, output: Shape| Function {
        name: name.into(),
        doc: format!("`{name}`."),
        args: vec![arg()],
        output,
        output_labels: vec![],
    };
    Module {
        name: "m".into(),
        doc: "Fused multiply-adds.".into(),
        params: vec![],
        functions: vec![
            f("sum", Shape::Scalar(sum)),
            f("diff", Shape::Scalar(diff)),
            f("kept", Shape::Vector(vec![sum, xy])),
            f("shared", Shape::Scalar(shared)),
            f("scaled", Shape::Scalar(scaled)),
            f("none", Shape::Scalar(xy)),
        ],
        items: vec![],
    }
}

#[test]
fn counts_name_the_fused_additions() {
    let mut g = Graph::new();
    let m = module(&mut g);
    let c = emitted_counts_with(&mut g, &m, ParamMode::Baked, MulAdd::Fused).unwrap();
    let fma: Vec<usize> = c.fma.iter().map(|(_, n)| *n).collect();
    assert_eq!(fma, [1, 1, 0, 0, 1, 0]);
    // `sum`, `diff`: one mul_add each and nothing else (the product is inside it).
    for k in [0, 1] {
        assert_eq!((c.functions[k].1.add, c.functions[k].1.mul), (0, 0));
    }
    // `kept`: x·y once, one addition.
    assert_eq!((c.functions[2].1.add, c.functions[2].1.mul), (1, 1));
    // `shared`: x·y, + z, ·
    assert_eq!((c.functions[3].1.add, c.functions[3].1.mul), (1, 2));
    let src = emit_module_with(&mut g, &m, ParamMode::Baked, MulAdd::Fused).unwrap();
    let code: String = src
        .lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .collect();
    assert_eq!(
        code.matches("fathom_math::mul_add(").count(),
        3,
        "one call per fused addition:\n{src}"
    );
    // Separate rounding (the default): no mul_add anywhere, not even in the shim.
    let plain = emit_module(&mut g, &m, ParamMode::Baked).unwrap();
    assert!(!plain.contains("mul_add"));
    let c = emitted_counts_with(&mut g, &m, ParamMode::Baked, MulAdd::Separate).unwrap();
    assert!(c.fma.iter().all(|(_, n)| *n == 0));
}

/// With the `libm` feature the fused module uses nothing from `std`: it builds as
/// `#![no_std]` against a `no_std` stand-in for libm that has `fma` (an embedded target's
/// build).
#[test]
fn fused_code_is_no_std_with_libm() {
    let mut g = Graph::new();
    let m = module(&mut g);
    let src = emit_module_with(&mut g, &m, ParamMode::Baked, MulAdd::Fused).unwrap();
    build_no_std_with_libm("emit_fma_nostd", &src);
}

/// Fused: one rounding. With x = 1 + 2⁻³⁰, y = 1 − 2⁻³⁰, x·y = 1 − 2⁻⁶⁰ exactly, which rounds
/// to 1; so x·y − 1 is −2⁻⁶⁰ fused and 0 as two operations, and 1 − x·y is 2⁻⁶⁰ fused and 0
/// as two. With x = round(1/3) = (2⁵⁴ − 1)/(3·2⁵²), 3x = 1 − 2⁻⁵⁴ exactly, which rounds (to
/// even) to 1; so 3x − 1 is −2⁻⁵⁴ fused and 0 as two.
#[test]
fn fused_code_rounds_once() {
    let mut g = Graph::new();
    let m = module(&mut g);
    let src = emit_module_with(&mut g, &m, ParamMode::Baked, MulAdd::Fused).unwrap();
    let main = format!(
        "{src}\nfn main() {{\n    let m = m::Model::nominal();\n    \
         let a = [1.0 + 2f64.powi(-30), 1.0 - 2f64.powi(-30), -1.0];\n    \
         let b = [1.0 + 2f64.powi(-30), 1.0 - 2f64.powi(-30), 1.0];\n    \
         let s = m.sum(&a);\n    let d = m.diff(&b);\n    let k = m.kept(&a)[0];\n    \
         let h = m.shared(&a);\n    let t = m.scaled(&[1.0 / 3.0, 0.0, -1.0]);\n    \
         for v in [s, d, k, h, t] {{ print!(\"{{}} \", v.to_bits()); }}\n}}\n"
    );
    let printed = compile_and_run("emit_fma_run", &main, "fma_bin");
    let got: Vec<f64> = printed
        .split_whitespace()
        .map(|b| f64::from_bits(b.parse().unwrap()))
        .collect();
    let want = [
        -(2f64.powi(-60)), // sum: fused
        2f64.powi(-60),    // diff = 1 − x·y: fused
        0.0,               // kept[0]: the product is an output, two roundings
        0.0,               // shared: (0)·(x·y), the product read twice, two roundings
        -(2f64.powi(-54)), // scaled: fused with the constant factor
    ];
    assert_eq!(got, want);
}

/// Runtime parameters: a product with a parameter factor, k·x + z, and one with a
/// parameter-only factor that `Model::new` precomputes, (k·k)·x + z, fuse with the parameter
/// (`self.params.k`) and the precomputed value (`self.pre[..]`) as operands (the graph puts
/// x first: its canonical operand order). With k = 3 and
/// x = round(1/3) = 1/3 − 2⁻⁵⁴/3: 3x = 1 − 2⁻⁵⁴ (rounds to 1), so 3x − 1 = −2⁻⁵⁴ fused; 9x =
/// 3 − 3·2⁻⁵⁴, 0.375 of an ulp of 3 below it (rounds to 3), so 9x − 3 = −3·2⁻⁵⁴ fused.
#[test]
fn fused_runtime_parameters_round_once() {
    let mut g = Graph::new();
    let (x, z, k) = (g.symbol("x"), g.symbol("z"), g.symbol("k"));
    let kx = g.mul(k, x);
    let direct = g.add(kx, z);
    let kk = g.mul(k, k);
    let kkx = g.mul(kk, x);
    let hoisted = g.add(kkx, z);
    let f = |name: &str, out| Function {
        name: name.into(),
        doc: format!("`{name}`."),
        args: vec![Arg {
            name: "v".into(),
            symbols: vec![x, z],
            scalar: false,
        }],
        output: Shape::Scalar(out),
        output_labels: vec![],
    };
    let m = Module {
        name: "m".into(),
        doc: "Fused multiply-adds with runtime parameters.".into(),
        params: vec![Param {
            name: "k".into(),
            symbol: k,
            nominal: 3.0,
            doc: "A gain.".into(),
        }],
        functions: vec![f("direct", direct), f("hoisted", hoisted)],
        items: vec![],
    };
    let src = emit_module_with(&mut g, &m, ParamMode::Runtime, MulAdd::Fused).unwrap();
    assert!(
        src.contains("fathom_math::mul_add(x, self.params.k, z)"),
        "{src}"
    );
    assert!(
        src.contains("fathom_math::mul_add(x, self.pre[0], z)"),
        "{src}"
    );
    let main = format!(
        "{src}\nfn main() {{\n    let m = m::Model::nominal();\n    \
         let a = m.direct(&[1.0 / 3.0, -1.0]);\n    let b = m.hoisted(&[1.0 / 3.0, -3.0]);\n    \
         print!(\"{{}} {{}}\", a.to_bits(), b.to_bits());\n}}\n"
    );
    let got: Vec<f64> = compile_and_run("emit_fma_runtime", &main, "fma_runtime_bin")
        .split_whitespace()
        .map(|b| f64::from_bits(b.parse().unwrap()))
        .collect();
    assert_eq!(got, [-(2f64.powi(-54)), -3.0 * 2f64.powi(-54)]);
}
