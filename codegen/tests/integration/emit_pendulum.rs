//! Emitter tests on a pendulum model: shape of the output, determinism, forbidden tokens,
//! comments, and the emitted code compiled with `rustc` and run against the tape and the
//! hand formula.

use crate::support::pendulum;

use codegen::Tape;
use codegen::{bake_params, emit_file, emit_module, function_counts, ParamMode};
use codegen::{Graph, Id};
use pendulum::{C, G, L, M};

use crate::support::rustc::{build_no_std_with_libm, compile_and_run};

fn hand_xdot(theta: f64, omega: f64, tau: f64) -> [f64; 2] {
    let ml2 = M * L * L;
    [omega, -(G / L) * theta.sin() - C * omega / ml2 + tau / ml2]
}

fn hand_jac(theta: f64) -> [[f64; 2]; 2] {
    [[0.0, 1.0], [-(G / L) * theta.cos(), -C / (M * L * L)]]
}

fn hand_energy(theta: f64, omega: f64) -> f64 {
    0.5 * M * L * L * omega * omega + M * G * L * (1.0 - theta.cos())
}

const POINTS: [[f64; 3]; 4] = [
    [0.3, -1.2, 0.5],
    [-2.9, 0.4, -3.0],
    [0.0, 0.0, 0.0],
    [1e-3, 7.5, 12.25],
];

/// The identifier-like words of the code, comments excluded.
fn words(src: &str) -> Vec<&str> {
    src.lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .flat_map(|l| l.split(|c: char| !(c.is_alphanumeric() || c == '_')))
        .filter(|w| !w.is_empty())
        .collect()
}

#[test]
fn both_modes_parse_are_deterministic_and_clean() {
    for mode in [ParamMode::Runtime, ParamMode::Baked] {
        let mut g = Graph::new();
        let p = pendulum::build(&mut g);
        let a = emit_module(&mut g, &p.module, mode).unwrap();
        let b = emit_module(&mut g, &p.module, mode).unwrap();
        assert_eq!(a, b, "emitting twice differs");
        let mut g2 = Graph::new();
        let p2 = pendulum::build(&mut g2);
        assert_eq!(
            a,
            emit_module(&mut g2, &p2.module, mode).unwrap(),
            "rebuilt graph differs"
        );
        syn::parse_file(&a).expect("emitted code parses");
        for bad in [
            "Vec", "Box", "unwrap", "expect", "panic", "alloc", "String", "std",
        ] {
            assert!(
                !words(&a).contains(&bad),
                "{mode:?}: forbidden `{bad}` in\n{a}"
            );
        }
        assert!(!a.contains("__fathom_comment"));
        assert!(a.contains("            // xdot[0] = θ̇\n"), "{a}");
        assert!(a.contains("// xdot[1] = ω̇"));
        assert!(a.contains("/// ω̇ = −(g/l) sin θ − c ω/(m l²) + τ/(m l²)"));
        assert!(a.contains("//! A damped pendulum."));
        assert!(a.contains("pub const N_STATES: usize = 2;"));
        assert!(a.contains("pub fn jacobian(&self, x: &[f64; 2]) -> [[f64; 2]; 2]"));
        assert!(
            a.contains("pub fn energy_and_xdot(&self, x: &[f64; 2], tau: f64) -> (f64, [f64; 2])")
        );
        match mode {
            ParamMode::Runtime => {
                assert!(a.contains("pub struct Params"));
                assert!(a.contains("/// Gravitational acceleration, m/s²."));
                assert!(a.contains("g: 9.81,"));
                // parameter-only work is hoisted: no parameter arithmetic per call
                assert!(a.contains("pre: [f64; 4]"), "{a}");
                assert!(a.contains("self.pre[0]"));
            }
            ParamMode::Baked => {
                assert!(!a.contains("Params"));
                assert!(!a.contains("self.pre"));
                // -(g/l) folded: 9.81/0.7 = 14.014285714285716
                assert!(a.contains("-14.014285714285716"), "{a}");
            }
        }
    }
}

#[test]
fn tape_matches_hand_formula() {
    let mut g = Graph::new();
    let p = pendulum::build(&mut g);
    let outs: Vec<Id> = p
        .xdot
        .iter()
        .chain(p.jac.iter().flatten())
        .copied()
        .chain([energy_of(&p)])
        .collect();
    let (pg, pl, pc, pm) = (g.symbol("g"), g.symbol("l"), g.symbol("c"), g.symbol("m"));
    let tape = Tape::new(&g, &[p.theta, p.omega, p.torque, pg, pl, pc, pm], &outs).unwrap();
    let baked = bake_params(&mut g, &p.module.params, &outs);
    let btape = Tape::new(&g, &[p.theta, p.omega, p.torque], &baked).unwrap();
    let mut out = [0.0; 7];
    let mut bout = [0.0; 7];
    let mut scratch = Vec::new();
    for [th, om, tau] in POINTS {
        tape.eval(&[th, om, tau, G, L, C, M], &mut out, &mut scratch);
        btape.eval(&[th, om, tau], &mut bout, &mut scratch);
        let xd = hand_xdot(th, om, tau);
        let j = hand_jac(th);
        let want = [
            xd[0],
            xd[1],
            j[0][0],
            j[0][1],
            j[1][0],
            j[1][1],
            hand_energy(th, om),
        ];
        for k in 0..7 {
            for got in [out[k], bout[k]] {
                assert!(
                    (got - want[k]).abs() <= 1e-14 * (1.0 + want[k].abs()),
                    "output {k} at {th},{om},{tau}: {got} vs {}",
                    want[k]
                );
            }
        }
    }
}

#[test]
fn counts_before_and_after_cse() {
    let mut g = Graph::new();
    let p = pendulum::build(&mut g);
    let f = &p.module.functions[2]; // energy_and_xdot
    let (tree, dag) = function_counts(&g, f);
    // Before CSE m·l² is written out in the energy and twice in ω̇; after CSE once.
    assert!(tree.total() > dag.total(), "{tree} vs {dag}");
    assert_eq!(dag.transcendental, 2); // sin θ, cos θ
    assert_eq!(tree.transcendental, 2);
    assert!(tree.mul > dag.mul);
}

fn energy_of(p: &pendulum::Pendulum) -> Id {
    p.module.functions[2].output.flatten()[0]
}

// ---- compile and run the emitted code ----

/// The emitted code, compiled warning-free with `-D warnings` and run, prints exactly the
/// bits the tape computes, in both parameter modes (one file, shared shim).
#[test]
fn emitted_code_compiles_and_matches_tape_bitwise() {
    let mut g = Graph::new();
    let p = pendulum::build(&mut g);
    let mut rt = p.module.clone();
    rt.name = "runtime".into();
    let mut bk = p.module.clone();
    bk.name = "baked".into();
    let src = emit_file(
        &mut g,
        &[(rt, ParamMode::Runtime), (bk, ParamMode::Baked)],
        "Generated.\nDo not edit.",
    )
    .unwrap();
    assert!(src.starts_with("// Generated.\n// Do not edit.\n"));
    let mut main = src.clone();
    main.push_str(
        r#"
fn main() {
    let points: [[f64; 3]; 4] = [[0.3, -1.2, 0.5], [-2.9, 0.4, -3.0], [0.0, 0.0, 0.0], [1e-3, 7.5, 12.25]];
    let r = runtime::Model::nominal();
    let b = baked::Model::nominal();
    let mut p = runtime::Params::NOMINAL;
    p.l = 1.5;
    let r2 = runtime::Model::new(&p);
    for q in points {
        let x = [q[0], q[1]];
        for m in [&r, &r2] {
            let xd = m.xdot(&x, q[2]);
            let j = m.jacobian(&x);
            let (e, _) = m.energy_and_xdot(&x, q[2]);
            let v = [xd[0], xd[1], j[0][0], j[0][1], j[1][0], j[1][1], e];
            for y in v { print!("{} ", y.to_bits()); }
            println!();
        }
        let xd = b.xdot(&x, q[2]);
        let j = b.jacobian(&x);
        let (e, _) = b.energy_and_xdot(&x, q[2]);
        let v = [xd[0], xd[1], j[0][0], j[0][1], j[1][0], j[1][1], e];
        for y in v { print!("{} ", y.to_bits()); }
        println!();
    }
}
"#,
    );
    let printed = compile_and_run("emit_pendulum_run", &main, "pendulum_bin");

    // The same numbers from tapes.
    let f_energy = energy_of(&p);
    let outs: Vec<Id> = p
        .xdot
        .iter()
        .chain(p.jac.iter().flatten())
        .copied()
        .chain([f_energy])
        .collect();
    let params: Vec<Id> = ["g", "l", "c", "m"].iter().map(|n| g.symbol(n)).collect();
    let mut inputs = vec![p.theta, p.omega, p.torque];
    inputs.extend(&params);
    let tape = Tape::new(&g, &inputs, &outs).unwrap();
    let baked = bake_params(&mut g, &p.module.params, &outs);
    let btape = Tape::new(&g, &[p.theta, p.omega, p.torque], &baked).unwrap();
    let mut expected = String::new();
    let mut out = [0.0; 7];
    let mut scratch = Vec::new();
    for [th, om, tau] in POINTS {
        for l in [L, 1.5] {
            tape.eval(&[th, om, tau, G, l, C, M], &mut out, &mut scratch);
            for y in out {
                expected.push_str(&format!("{} ", y.to_bits()));
            }
            expected.push('\n');
        }
        btape.eval(&[th, om, tau], &mut out, &mut scratch);
        for y in out {
            expected.push_str(&format!("{} ", y.to_bits()));
        }
        expected.push('\n');
    }
    assert_eq!(printed, expected);
}

/// The emitted module builds as `#![no_std]` with the `libm` feature (libm stubbed by a
/// tiny `no_std` crate of the same name), i.e. it uses nothing from `std` or `alloc`.
#[test]
fn emitted_code_is_no_std_with_libm() {
    let mut g = Graph::new();
    let p = pendulum::build(&mut g);
    let src = emit_module(&mut g, &p.module, ParamMode::Runtime).unwrap();
    build_no_std_with_libm("emit_pendulum_nostd", &src);
}

/// Per-call counts of the emitted code, read off the emitted pendulum by hand.
#[test]
fn emitted_counts_match_the_emitted_code() {
    use codegen::emitted_counts;
    use codegen::OpCounts;
    let oc = |add, mul, div, transcendental, other| OpCounts {
        add,
        mul,
        div,
        transcendental,
        other,
    };
    let mut g = Graph::new();
    let p = pendulum::build(&mut g);
    let rt = emitted_counts(&mut g, &p.module, ParamMode::Runtime).unwrap();
    // xdot: τ/pre0, sin θ, ·pre1, −, ω·c, /pre0, − : the m l² and g/l work is in Model::new
    assert_eq!(rt.functions[0], ("xdot".to_string(), oc(2, 2, 2, 1, 0)));
    // jacobian: cos θ, ·pre1, negation (an output, so not folded)
    assert_eq!(rt.functions[1], ("jacobian".to_string(), oc(0, 1, 0, 1, 1)));
    // Model::new: l·l, m·l², g/l, c/(m l²), −(..), g·m, ·l
    assert_eq!(rt.model_new, oc(0, 4, 2, 0, 1));
    let bk = emitted_counts(&mut g, &p.module, ParamMode::Baked).unwrap();
    assert_eq!(bk.functions[0].1, oc(2, 2, 2, 1, 0));
    // baked: −(g/l) is a literal, so the jacobian's negation folds away
    assert_eq!(bk.functions[1].1, oc(0, 1, 0, 1, 0));
    assert_eq!(bk.model_new, OpCounts::default());
}
