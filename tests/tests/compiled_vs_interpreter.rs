//! The compiled (generated) code against the interpreter over the same graph, for every
//! function of the model API, at random states, inputs and forces, for every shipped spec.

use codegen::Interpreter;
use fathom_tests::compose::control_terms_separately;
use std::path::PathBuf;
use verify::compiled_for;
use verify::{PlantExt, VehicleModel};

fn spec(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../specs")
        .join(name)
}

struct Rng(u64);
impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// How the compiled code must agree with the interpreter.
#[derive(Clone, Copy)]
enum Agree {
    /// To the bit: the runtime-parameter code and the interpreter evaluate the same tapes
    /// (parameters as inputs, the same hoisting) in the same operations.
    Bits,
    /// To rounding, relative to the output's scale (fused multiply-adds round once where the
    /// interpreter rounds twice; cancellation in Λ and ∂Λ/∂x costs a few digits).
    Rounding,
}

fn close(agree: Agree, what: &str, a: &[f64], b: &[f64]) {
    assert_eq!(a.len(), b.len());
    let scale = a.iter().chain(b).fold(1.0f64, |m, v| m.max(v.abs()));
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        let ok = match agree {
            Agree::Bits => x.to_bits() == y.to_bits(),
            Agree::Rounding => (x - y).abs() <= 1e-11 * scale,
        };
        assert!(
            ok,
            "{what}[{i}]: compiled {x:e} vs interpreter {y:e} (scale {scale})"
        );
    }
}

/// `o` cut into the outputs of `control_terms` (η̇, nd; M_θ, nd·nd; Λ, nd; V_a, the rest).
fn control_terms_parts(
    o: &mut [f64],
    nd: usize,
) -> (&mut [f64], &mut [f64], &mut [f64], &mut [f64]) {
    let (ed, rest) = o.split_at_mut(nd);
    let (mt, rest) = rest.split_at_mut(nd * nd);
    let (l, va) = rest.split_at_mut(nd);
    (ed, mt, l, va)
}

/// The compiled runtime-parameter code of the spec `name` against its interpreter: to the bit.
fn compare(name: &str, seed: u64) {
    let model = model_spec::load(&spec(name)).expect("spec loads");
    let c = compiled_for(&model).expect("shipped spec is compiled in");
    let i = Interpreter::new(&model).expect("interpreter builds");
    compare_with(c.as_ref(), &i, Agree::Bits, seed);
}

/// `c` (compiled code of a spec) against `i` (an interpreter of that spec).
fn compare_with(c: &dyn VehicleModel, i: &Interpreter, agree: Agree, seed: u64) {
    let close = |what: &str, a: &[f64], b: &[f64]| close(agree, what, a, b);
    let (nd, ns, nt) = (c.n_dof(), c.n_states(), c.n_thrusters());
    assert_eq!((nd, ns, nt), (i.n_dof(), i.n_states(), i.n_thrusters()));
    assert_eq!(c.state_names(), i.state_names());
    assert_eq!(c.thruster_names(), i.thruster_names());
    let mut rng = Rng(seed);
    let z = |n: usize| vec![0.0; n];
    let pair = |f: &dyn Fn(&dyn VehicleModel, &mut [f64]), n: usize| {
        let (mut a, mut b) = (z(n), z(n));
        f(c, &mut a);
        f(i, &mut b);
        (a, b)
    };
    for _ in 0..200 {
        let x: Vec<f64> = (0..ns)
            .map(|k| rng.uniform(-1.2, 1.2) * if k < nd { 2.0 } else { 1.0 })
            .collect();
        let n: Vec<f64> = (0..nt).map(|_| rng.uniform(-60.0, 60.0)).collect();
        let tau: Vec<f64> = (0..nd).map(|_| rng.uniform(-80.0, 80.0)).collect();
        let (a, b) = pair(&|m, o| m.xdot(&x, &n, o), ns);
        close("xdot", &a, &b);
        let (a, b) = pair(&|m, o| m.xdot_tau(&x, &tau, o), ns);
        close("xdot_tau", &a, &b);
        let (a, b) = pair(&|m, o| m.dfdx(&x, &n, o), ns * ns);
        close("dfdx", &a, &b);
        let (a, b) = pair(&|m, o| m.dfdn(&x, &n, o), ns * nt);
        close("dfdn", &a, &b);
        let (a, b) = pair(&|m, o| m.dftau_dx(&x, &tau, o), ns * ns);
        close("dftau_dx", &a, &b);
        let (a, b) = pair(&|m, o| m.dftau_dtau(&x, &tau, o), ns * nd);
        close("dftau_dtau", &a, &b);
        let (a, b) = pair(&|m, o| m.inflow(&x, o), nt);
        close("inflow", &a, &b);
        let (a, b) = pair(&|m, o| m.dinflow_dx(&x, o), nt * ns);
        close("dinflow_dx", &a, &b);
        let (a, b) = pair(&|m, o| m.mass_matrix(o), nd * nd);
        close("mass_matrix", &a, &b);
        let (a, b) = pair(&|m, o| m.mass_matrix_inv(o), nd * nd);
        close("mass_matrix_inv", &a, &b);
        let (a, b) = pair(&|m, o| m.configuration_matrix(o), nd * nt);
        close("configuration_matrix", &a, &b);
        let (a, b) = pair(
            &|m, o| {
                let (mt, l) = o.split_at_mut(nd * nd);
                m.fl_terms(&x, mt, l)
            },
            nd * nd + nd,
        );
        close("fl_terms", &a, &b);
        let (a, b) = pair(
            &|m, o| {
                let (dm, dl) = o.split_at_mut(nd * nd * ns);
                m.fl_terms_jacobian(&x, dm, dl)
            },
            (nd * nd + nd) * ns,
        );
        close("fl_terms_jacobian", &a, &b);
        let (a, b) = pair(
            &|m, o| {
                let (p, p0) = o.split_at_mut(nd * nd);
                m.accel_map(&x, p, p0)
            },
            nd * nd + nd,
        );
        close("accel_map", &a, &b);
        let (a, b) = pair(
            &|m, o| {
                let (dp, dp0) = o.split_at_mut(nd * nd * ns);
                m.accel_map_jacobian(&x, dp, dp0)
            },
            (nd * nd + nd) * ns,
        );
        close("accel_map_jacobian", &a, &b);
        // The fused control-step terms: against the other backend, and on each backend bit
        // for bit against the separate functions (η̇ = the kinematic rows of xdot_tau at τ = 0).
        let terms = |m: &dyn VehicleModel, o: &mut [f64]| {
            let (ed, mt, l, va) = control_terms_parts(o, nd);
            m.control_terms(&x, ed, mt, l, va)
        };
        let (a, b) = pair(&terms, nd + nd * nd + nd + nt);
        close("control_terms", &a, &b);
        let separate = |m: &dyn VehicleModel, o: &mut [f64]| {
            let (ed, mt, l, va) = control_terms_parts(o, nd);
            control_terms_separately(m, &x, ed, mt, l, va)
        };
        let (sa, sb) = pair(&separate, nd + nd * nd + nd + nt);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&a), bits(&sa), "compiled control_terms vs separate");
        assert_eq!(bits(&b), bits(&sb), "interpreter control_terms vs separate");
        for k in 0..nt {
            let (nk, va) = (rng.uniform(-100.0, 100.0), rng.uniform(-3.0, 3.0));
            close("thrust", &[c.thrust(k, nk, va)], &[i.thrust(k, nk, va)]);
            close("torque", &[c.torque(k, nk, va)], &[i.torque(k, nk, va)]);
            let (d1, d2) = (c.dthrust(k, nk, va), i.dthrust(k, nk, va));
            close("dthrust", &[d1.0, d1.1], &[d2.0, d2.1]);
            assert_eq!(c.max_speed(k), i.max_speed(k));
            assert_eq!(c.motor_time_constant(k), i.motor_time_constant(k));
        }
    }
}

#[test]
fn testbed_compiled_matches_interpreter() {
    compare("testbed_auv.toml", 1);
}

/// A baked testbed module against the baked interpreter (parameters folded in), every
/// function.
fn compare_baked(module: &dyn VehicleModel, agree: Agree, seed: u64) {
    let model = model_spec::load(&spec("testbed_auv.toml")).unwrap();
    compare_with(module, &Interpreter::baked(&model).unwrap(), agree, seed);
}

/// The baked testbed with fused multiply-adds (one rounding where the interpreter rounds
/// twice): every function agrees with the baked interpreter to rounding.
#[test]
fn testbed_fma_matches_interpreter() {
    let fused = generated::testbed_auv_baked_fma::Model::nominal();
    compare_baked(&fused, Agree::Rounding, 3);
}

/// The baked testbed against the baked interpreter, every function: to the bit.
#[test]
fn testbed_baked_matches_the_baked_interpreter() {
    let baked = generated::testbed_auv_baked::Model::nominal();
    compare_baked(&baked, Agree::Bits, 6);
}

/// With every parameter perturbed (by ±1–7 %, set on both backends after construction: the
/// compiled code recomputes its hoisted values, the interpreter its pre array), every
/// function still agrees to the bit, on both shipped vehicles.
#[test]
fn perturbed_parameters_keep_compiled_and_interpreter_bit_identical() {
    for (name, seed) in [("testbed_auv.toml", 7), ("bluerov2_heavy.toml", 8)] {
        let model = model_spec::load(&spec(name)).unwrap();
        let mut c = compiled_for(&model).unwrap();
        let mut i = Interpreter::new(&model).unwrap();
        assert_eq!(c.n_params(), i.n_params());
        for k in 0..c.n_params() {
            assert_eq!(c.param_name(k), i.param_name(k));
            let f = 1.0 + 0.01 * (1 + k % 7) as f64 * if k % 2 == 0 { 1.0 } else { -1.0 };
            let v = c.param(k) * f;
            c.set_param(k, v).unwrap();
            i.set_param(k, v).unwrap();
            assert_eq!(c.param(k).to_bits(), i.param(k).to_bits());
        }
        compare_with(c.as_ref(), &i, Agree::Bits, seed);
    }
}

#[test]
fn bluerov2_compiled_matches_interpreter() {
    compare("bluerov2_heavy.toml", 2);
}

/// The testbed with a 0.1 s motor lag on every thruster: nine states (the speeds n_p, n_vf,
/// n_va after the DOF states), compiled and interpreted alike.
#[test]
fn motor_lag_compiled_matches_interpreter() {
    compare("testbed_auv_lag.toml", 5);
    let model = model_spec::load(&spec("testbed_auv_lag.toml")).unwrap();
    let c = compiled_for(&model).expect("the lag spec is compiled in");
    assert_eq!(c.n_states(), 9);
    assert_eq!(&c.state_names()[6..], ["n_p", "n_vf", "n_va"]);
    assert_eq!(c.motor_time_constant(1), Some(0.1));
    assert_eq!(c.motor_time_constant(3), None);
}

/// Baked code and the baked interpreter evaluate the same folded graph in the same order:
/// equal to the last bit; the runtime-parameter interpreter agrees to rounding.
#[test]
fn baked_compiled_is_bit_identical_to_interpreter() {
    use generated::testbed_auv_baked::Model;
    let model = model_spec::load(&spec("testbed_auv.toml")).unwrap();
    let i = Interpreter::baked(&model).unwrap();
    let b = Model::nominal();
    let mut rng = Rng(4);
    for _ in 0..500 {
        let mut x = [0.0; 6];
        for v in &mut x {
            *v = rng.uniform(-1.5, 1.5);
        }
        let n = [
            rng.uniform(-80.0, 80.0),
            rng.uniform(-80.0, 80.0),
            rng.uniform(-80.0, 80.0),
        ];
        let mut o = [0.0; 6];
        i.xdot(&x, &n, &mut o);
        assert_eq!(o.map(f64::to_bits), b.xdot(&x, &n).map(f64::to_bits));
        let mut j = [0.0; 36];
        i.dfdx(&x, &n, &mut j);
        let bits: Vec<u64> = b
            .dfdx(&x, &n)
            .as_flattened()
            .iter()
            .map(|v| v.to_bits())
            .collect();
        assert_eq!(j.map(f64::to_bits).to_vec(), bits);
        let t = i.thruster(1, n[1], x[4]);
        assert_eq!(t[0].to_bits(), b.thrust_vf(n[1], x[4]).to_bits());
    }
}

/// The selects of the generated code (a bit mask in its `fathom_math` shim; the interpreter's
/// is an `if`) at their edges: the origin of the advance angle, n = V_a = 0 with either sign of
/// zero, and speeds and inflows whose squares underflow, so that r² = 0 with (n, V_a) ≠ 0
/// (2 cos 2β then takes the origin's value, `codegen::vehicle::R2_MIN`).
/// Baked code and interpreter agree to the bit, for the thrust, torque, their derivatives and
/// `xdot`, and every value is finite.
#[test]
fn baked_selects_at_their_edges_equal_the_interpreter() {
    use generated::testbed_auv_baked::Model;
    let model = model_spec::load(&spec("testbed_auv.toml")).unwrap();
    let i = Interpreter::baked(&model).unwrap();
    let b = Model::nominal();
    let edges = [0.0, -0.0, 1e-200, -1e-200, 1e-160, -3e-155, 0.4, -25.0];
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
    for &n in &edges {
        for &va in &edges {
            let t = i.thruster(1, n, va);
            let (dn, dva) = b.dthrust_vf(n, va);
            let got = [b.thrust_vf(n, va), b.torque_vf(n, va), dn, dva];
            assert_eq!(
                bits(&t),
                bits(&got),
                "thruster vf at n = {n:e}, V_a = {va:e}"
            );
            // finite everywhere: a subnormal r² once gave 2/r² = ∞ and T = NaN (R2_MIN)
            assert!(
                got.iter().all(|v| v.is_finite()),
                "{got:?} at n = {n:e}, V_a = {va:e}"
            );
            let (tf, dnf, dvaf) = b.thrust_and_dthrust_vf(n, va);
            assert_eq!(bits(&[tf, dnf, dvaf]), bits(&[t[0], t[2], t[3]]));
            // the vertical thrusters' inflow is w ∓ q l: V_a = va with q = 0
            let x = [0.0, 0.0, 0.05, 0.0, va, 0.0];
            let speeds = [n, n, -n];
            let mut o = [0.0; 6];
            i.xdot(&x, &speeds, &mut o);
            assert_eq!(
                bits(&o),
                bits(&b.xdot(&x, &speeds)),
                "xdot at n = {n:e}, w = {va:e}"
            );
            assert!(
                o.iter().all(|v| v.is_finite()),
                "xdot {o:?} at n = {n:e}, w = {va:e}"
            );
        }
    }
}

/// The baked module (parameters folded as constants) equals the runtime-parameter module.
#[test]
fn baked_equals_runtime_parameters() {
    use generated::{testbed_auv, testbed_auv_baked};
    let (r, b) = (
        testbed_auv::Model::nominal(),
        testbed_auv_baked::Model::nominal(),
    );
    let mut rng = Rng(3);
    for _ in 0..200 {
        let mut x = [0.0; 6];
        for v in &mut x {
            *v = rng.uniform(-1.0, 1.0);
        }
        let n = [
            rng.uniform(-50.0, 50.0),
            rng.uniform(-50.0, 50.0),
            rng.uniform(-50.0, 50.0),
        ];
        close(Agree::Rounding, "xdot", &r.xdot(&x, &n), &b.xdot(&x, &n));
        let (ja, jb) = (r.dfdx(&x, &n), b.dfdx(&x, &n));
        close(
            Agree::Rounding,
            "dfdx",
            ja.as_flattened(),
            jb.as_flattened(),
        );
    }
}

/// Runtime parameters really are parameters: a perturbed Z_wdot changes M₂₂ by exactly the
/// perturbation (M₂₂ = m − Z_wdot).
#[test]
fn runtime_parameters_change_the_model() {
    use generated::testbed_auv::{Model, Params};
    let mut p = Params::NOMINAL;
    p.Z_wdot -= 10.0;
    let (nominal, perturbed) = (Model::nominal(), Model::new(&p));
    let d = perturbed.mass_matrix()[1][1] - nominal.mass_matrix()[1][1];
    assert!((d - 10.0).abs() < 1e-12, "{d}");
    // and M⁻¹ is recomputed with it
    let (m, mi) = (perturbed.mass_matrix(), perturbed.mass_matrix_inv());
    for r in 0..3 {
        for c in 0..3 {
            let v: f64 = (0..3).map(|k| m[r][k] * mi[k][c]).sum();
            assert!((v - if r == c { 1.0 } else { 0.0 }).abs() < 1e-14);
        }
    }
}
