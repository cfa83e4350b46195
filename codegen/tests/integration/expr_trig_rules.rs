//! The trigonometry-of-atan2 rules (`cos(atan2(y, x)) = x/√(x²+y²)`, `sin(atan2(y, x)) =
//! y/√(x²+y²)`, value 1 and 0 at the origin), their derivatives, and sin/cos pairs computed
//! by one `sin_cos` in the tape and the emitted code.

use codegen::Tape;
use codegen::{emitted_counts, ParamMode};
use codegen::{Graph, Id, Node};
use std::path::PathBuf;

struct Rng(u64);
impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let u = (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }
}

fn at(g: &Graph, outs: &[Id], x: Id, xv: f64, yv: f64) -> Vec<f64> {
    g.eval(outs, &|s| if s == x { xv } else { yv })
}

fn has_node(g: &Graph, roots: &[Id], pred: impl Fn(&Node) -> bool) -> bool {
    g.reachable(roots).into_iter().any(|id| pred(g.node(id)))
}

#[test]
fn trig_of_atan2_is_algebra_in_all_four_quadrants() {
    let mut g = Graph::new();
    let (x, y) = (g.symbol("x"), g.symbol("y"));
    let b = g.atan2(y, x);
    let (c, s) = (g.cos(b), g.sin(b));
    assert!(!has_node(&g, &[c, s], |n| matches!(
        n,
        Node::Sin(_) | Node::Cos(_) | Node::Atan2(..)
    )));
    let mut rng = Rng(11);
    for _ in 0..2000 {
        let (xv, yv) = (rng.uniform(-50.0, 50.0), rng.uniform(-50.0, 50.0));
        let v = at(&g, &[c, s], x, xv, yv);
        // independent value: the legs over the hypotenuse (hypot), and the libm composition;
        // they differ by rounding only (a few ulps of 1)
        let h = xv.hypot(yv);
        assert!((v[0] - xv / h).abs() <= 5e-16, "cos at ({xv}, {yv})");
        assert!((v[1] - yv / h).abs() <= 5e-16, "sin at ({xv}, {yv})");
        let beta = yv.atan2(xv);
        assert!((v[0] - beta.cos()).abs() <= 8e-16 && (v[1] - beta.sin()).abs() <= 8e-16);
    }
    // axes: exact
    assert_eq!(at(&g, &[c, s], x, -3.0, 0.0), vec![-1.0, 0.0]);
    assert_eq!(at(&g, &[c, s], x, 0.0, 2.0), vec![0.0, 1.0]);
}

#[test]
fn origin_convention_value_and_derivative() {
    let mut g = Graph::new();
    let (x, y) = (g.symbol("x"), g.symbol("y"));
    let b = g.atan2(y, x);
    let (c, s) = (g.cos(b), g.sin(b));
    // cos(atan2(0, 0)) = cos 0 = 1, sin(atan2(0, 0)) = sin 0 = 0
    assert_eq!(at(&g, &[c, s], x, 0.0, 0.0), vec![1.0, 0.0]);
    assert_eq!(1.0, 0f64.atan2(0.0).cos());
    // derivatives at the origin: 0 (the same convention as d atan2 there), not NaN
    let d = [g.diff(c, x), g.diff(c, y), g.diff(s, x), g.diff(s, y)];
    assert_eq!(at(&g, &d, x, 0.0, 0.0), vec![0.0; 4]);
    // a nonzero constant leg: no select (x² + y² > 0)
    let three = g.constant(3.0);
    let b3 = g.atan2(y, three);
    let c3 = g.cos(b3);
    assert!(!has_node(&g, &[c3], |n| matches!(n, Node::Select(..))));
    // x·(1/r): one reciprocal shared with sin; within an ulp of x/r = 0.6
    let v = at(&g, &[c3], x, 0.0, 4.0)[0];
    assert_eq!(v, 3.0 * (1.0 / 5.0));
    assert!((v - 0.6).abs() <= f64::EPSILON * 0.6, "{v}");
}

#[test]
fn derivatives_of_the_new_forms_match_finite_differences() {
    let mut g = Graph::new();
    let (x, y) = (g.symbol("x"), g.symbol("y"));
    let b = g.atan2(y, x);
    let (c1, s1) = (g.cos(b), g.sin(b));
    // cos 3β and sin 3β by the angle-addition recurrence, as the propeller series builds them
    let (mut c, mut s) = (c1, s1);
    for _ in 0..2 {
        let cc = g.mul(c, c1);
        let ss = g.mul(s, s1);
        let sc = g.mul(s, c1);
        let cs = g.mul(c, s1);
        c = g.sub(cc, ss);
        s = g.add(sc, cs);
    }
    let outs = [c1, s1, c, s];
    let mut rng = Rng(5);
    for _ in 0..300 {
        let (xv, yv) = (rng.uniform(-4.0, 4.0), rng.uniform(-4.0, 4.0));
        if xv.hypot(yv) < 0.05 {
            continue;
        }
        for (k, &f) in outs.iter().enumerate() {
            for (var, name) in [(x, "x"), (y, "y")] {
                let d = g.diff(f, var);
                let exact = at(&g, &[d], x, xv, yv)[0];
                let h = 1e-6;
                let (xp, yp, xm, ym) = if var == x {
                    (xv + h, yv, xv - h, yv)
                } else {
                    (xv, yv + h, xv, yv - h)
                };
                let fd = (at(&g, &[f], x, xp, yp)[0] - at(&g, &[f], x, xm, ym)[0]) / (2.0 * h);
                // and against the derivative of the original composition, by hand:
                // d cos kβ = −k sin kβ dβ, d sin kβ = k cos kβ dβ, dβ = (x dy − y dx)/r²
                let r2 = xv * xv + yv * yv;
                let dbeta = if var == x { -yv / r2 } else { xv / r2 };
                let beta = yv.atan2(xv);
                let kk = if k < 2 { 1.0 } else { 3.0 };
                let hand = if k % 2 == 0 {
                    -kk * (kk * beta).sin() * dbeta
                } else {
                    kk * (kk * beta).cos() * dbeta
                };
                let tol = 1e-6 * (1.0 + exact.abs());
                assert!(
                    (exact - fd).abs() <= tol,
                    "output {k} d/d{name}: {exact} vs fd {fd}"
                );
                assert!(
                    (exact - hand).abs() <= 1e-11 * (1.0 + hand.abs()),
                    "{exact} vs {hand}"
                );
            }
        }
    }
}

#[test]
fn tape_computes_a_sin_cos_pair_with_one_instruction_bit_identical_to_eval() {
    let mut g = Graph::new();
    let (x, y) = (g.symbol("x"), g.symbol("y"));
    let xy = g.mul(x, y);
    let c = g.cos(xy); // scheduled before the sin: the pair goes at the cos's position
    let s = g.sin(xy);
    let sy = g.sin(y); // unpaired
    let f = g.add(c, sy);
    let h = g.mul(f, s);
    let tape = Tape::new(&g, &[x, y], &[h, c, s]).unwrap();
    // mul, (sin_cos: 2 slots), sin y, add, mul
    assert_eq!(tape.n_instructions(), 6);
    let mut rng = Rng(3);
    let mut scratch = Vec::new();
    for _ in 0..500 {
        let (xv, yv) = (rng.uniform(-9.0, 9.0), rng.uniform(-9.0, 9.0));
        let mut out = [0.0; 3];
        tape.eval(&[xv, yv], &mut out, &mut scratch);
        let want = at(&g, &[h, c, s], x, xv, yv);
        assert_eq!(
            out.map(f64::to_bits).to_vec(),
            want.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
        );
        let (ss, cc) = (xv * yv).sin_cos();
        assert_eq!((out[1], out[2]), (cc, ss));
    }
}

fn spec(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../specs")
        .join(name)
}

#[test]
fn testbed_xdot_calls_only_the_sincos_of_theta() {
    let model = model_spec::load(&spec("testbed_auv.toml")).unwrap();
    let mut sys = codegen::vehicle::assemble(&model).unwrap();
    let module = codegen::vehicle::module(&sys);
    for mode in [ParamMode::Baked, ParamMode::Runtime] {
        let counts = emitted_counts(&mut sys.graph, &module, mode).unwrap();
        let libm = |name: &str| {
            counts
                .libm
                .iter()
                .find(|(n, _)| n == name)
                .map(|(_, c)| *c)
                .unwrap()
        };
        let xdot = libm("xdot");
        // θ's sin and cos (kinematics, restoring force) in one call; the three advance angles
        // as legs over the hypotenuse: one sqrt each, no atan2
        assert_eq!(
            (xdot.sincos, xdot.sin, xdot.cos, xdot.atan2, xdot.sqrt),
            (1, 0, 0, 0, 3)
        );
        assert_eq!(xdot.calls(), 1);
        let t = libm("thrust_and_dthrust_vf");
        assert_eq!((t.calls(), t.sqrt), (0, 1));
        let fused = libm("xdot_and_jacobians");
        assert_eq!((fused.calls(), fused.sqrt), (1, 3));
    }
    let src = codegen::Builder::new()
        .emit_rerun_if_changed(false)
        .spec_baked(spec("testbed_auv.toml"), "testbed_auv_baked")
        .generate()
        .unwrap()
        .0;
    let body = src
        .split("pub fn xdot(")
        .nth(1)
        .unwrap()
        .split("pub fn ")
        .next()
        .unwrap();
    assert_eq!(body.matches("sin_cos(").count(), 1);
    assert!(!body.contains("atan2(") && !body.contains("::sin(") && !body.contains("::cos("));
}
