//! Every module of the `generated` crate's registry against the interpreter over the same
//! graph and against the JIT, for every function of the table of generated functions
//! (`codegen::vehicle::functions::FUNCTIONS`), at random states, inputs and forces: the
//! runtime-parameter modules at nominal and perturbed parameters against
//! `Interpreter::new` and `fathom_jit::JitPlant`, the baked modules against
//! `Interpreter::baked`, all to the bit. The modules come from `generated::COMPILED`, so a
//! spec added to `generated/build.rs` is covered without a line here.

use crate::common::{compiled_specs, CompiledSpec, Rng};
use codegen::vehicle::functions::{GeneratedFn, Input, Kind, FUNCTIONS};
use codegen::Interpreter;
use fathom_jit::JitPlant;
use fathom_plant::Plant;
use fathom_tests::compose::control_terms_separately;
use verify::PlantExt;

/// How the compiled code must agree with the interpreter.
#[derive(Clone, Copy)]
enum Agree {
    /// To the bit: the compiled code and the interpreter evaluate the same tapes (runtime
    /// parameters as inputs with the same hoisting, or the same folded graph) in the same
    /// operations.
    Bits,
    /// To rounding, relative to the output's scale (fused multiply-adds round once where the
    /// interpreter rounds twice; cancellation in Λ and ∂Λ/∂x costs a few digits).
    Rounding,
}

fn close(agree: Agree, what: &str, a: &[f64], b: &[f64]) {
    assert_eq!(a.len(), b.len(), "{what}");
    let scale = a.iter().chain(b).fold(1.0f64, |m, v| m.max(v.abs()));
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        let ok = match agree {
            Agree::Bits => x.to_bits() == y.to_bits(),
            Agree::Rounding => (x - y).abs() <= 1e-11 * scale,
        };
        assert!(
            ok,
            "{what}[{i}]: {x:e} vs the interpreter's {y:e} (scale {scale})"
        );
    }
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Generated function `f` of `p` (for thruster `k` when per thruster) through its `Plant`
/// method: `inputs` in the order of `f.inputs` (the scalars of a per-thruster function as
/// one-element slices), one slice per output of `f.outputs`.
fn eval(p: &dyn Plant, f: &GeneratedFn, k: usize, inputs: &[&[f64]], outputs: &mut [&mut [f64]]) {
    match (f.name, inputs, outputs) {
        ("xdot", [x, n], [o]) => p.xdot(x, n, o),
        ("xdot_tau", [x, t], [o]) => p.xdot_tau(x, t, o),
        ("dfdx", [x, n], [o]) => p.dfdx(x, n, o),
        ("dfdn", [x, n], [o]) => p.dfdn(x, n, o),
        ("dftau_dx", [x, t], [o]) => p.dftau_dx(x, t, o),
        ("dftau_dtau", [x, t], [o]) => p.dftau_dtau(x, t, o),
        ("inflow", [x], [o]) => p.inflow(x, o),
        ("dinflow_dx", [x], [o]) => p.dinflow_dx(x, o),
        ("mass_matrix", [], [o]) => p.mass_matrix(o),
        ("mass_matrix_inv", [], [o]) => p.mass_matrix_inv(o),
        ("fl_terms", [x], [m, l]) => p.fl_terms(x, m, l),
        ("fl_terms_jacobian", [x], [m, l]) => p.fl_terms_jacobian(x, m, l),
        ("accel_map", [x], [a, b]) => p.accel_map(x, a, b),
        ("accel_map_jacobian", [x], [a, b]) => p.accel_map_jacobian(x, a, b),
        ("control_terms", [x], [e, m, l, v]) => p.control_terms(x, e, m, l, v),
        ("xdot_and_jacobians", [x, n], [a, b, c]) => p.xdot_and_jacobians(x, n, a, b, c),
        ("thrust", [n, va], [o]) => o[0] = p.thrust(k, n[0], va[0]),
        ("torque", [n, va], [o]) => o[0] = p.torque(k, n[0], va[0]),
        ("dthrust", [n, va], [a, b]) => (a[0], b[0]) = p.dthrust(k, n[0], va[0]),
        ("thrust_and_dthrust", [n, va], [t, a, b]) => {
            (t[0], a[0], b[0]) = p.thrust_and_dthrust(k, n[0], va[0])
        }
        (name, i, o) => panic!(
            "generated function {name} ({} inputs, {} outputs) has no case in `eval`",
            i.len(),
            o.len()
        ),
    }
}

/// Every output of generated function `f` of `p` (for thruster `k`) at `inputs`,
/// concatenated.
fn outputs_of(p: &dyn Plant, f: &GeneratedFn, k: usize, inputs: &[&[f64]]) -> Vec<f64> {
    let (nd, ns, nt) = (p.n_dof(), p.n_states(), p.n_thrusters());
    let mut outs: Vec<Vec<f64>> = f
        .outputs
        .iter()
        .map(|o| vec![f64::NAN; o.shape.len(nd, ns, nt)])
        .collect();
    let mut slices: Vec<&mut [f64]> = outs.iter_mut().map(|v| v.as_mut_slice()).collect();
    eval(p, f, k, inputs, &mut slices);
    outs.concat()
}

/// A random value of input `input` of a model with `nd` DOFs, `ns` states, `nt` thrusters.
fn random_input(rng: &mut Rng, input: Input, (nd, ns, nt): (usize, usize, usize)) -> Vec<f64> {
    match input {
        // positions and angles over ±2.4, velocities (and lagged speeds) over ±1.2
        Input::X => (0..ns)
            .map(|k| rng.uniform(-1.2, 1.2) * if k < nd { 2.0 } else { 1.0 })
            .collect(),
        Input::N => (0..nt).map(|_| rng.uniform(-60.0, 60.0)).collect(),
        Input::Tau => (0..nd).map(|_| rng.uniform(-80.0, 80.0)).collect(),
        Input::Speed => vec![rng.uniform(-100.0, 100.0)],
        Input::Inflow => vec![rng.uniform(-3.0, 3.0)],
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

/// `c` (compiled code of a spec) and every plant of `others` against `i` (an interpreter of
/// that spec): metadata, and every generated function at `points` random inputs (per
/// thruster: for every thruster), `c` to `agree`, `others` to the bit.
fn compare_with(
    what: &str,
    c: &dyn Plant,
    others: &[(&str, &dyn Plant)],
    i: &Interpreter,
    agree: Agree,
    seed: u64,
    points: usize,
) {
    let dims = (i.n_dof(), i.n_states(), i.n_thrusters());
    let mut backends: Vec<(&str, &dyn Plant, Agree)> = vec![("compiled", c, agree)];
    backends.extend(others.iter().map(|&(n, p)| (n, p, Agree::Bits)));
    for &(name, p, _) in &backends {
        assert_eq!(
            (p.n_dof(), p.n_states(), p.n_thrusters()),
            dims,
            "{what} {name}"
        );
        assert_eq!(p.name(), i.name(), "{what} {name}");
        assert_eq!(p.fingerprint(), i.fingerprint(), "{what} {name}");
        assert_eq!(p.state_names(), i.state_names(), "{what} {name}");
        assert_eq!(p.thruster_names(), i.thruster_names(), "{what} {name}");
        assert_eq!(p.param_names(), i.param_names(), "{what} {name}");
        for k in 0..p.n_params() {
            assert_eq!(p.param(k).to_bits(), i.param(k).to_bits(), "{what} {name}");
        }
        for k in 0..dims.2 {
            assert_eq!(p.max_speed(k), i.max_speed(k), "{what} {name}");
            assert_eq!(p.motor_time_constant(k), i.motor_time_constant(k));
        }
    }
    let mut rng = Rng(seed);
    for _ in 0..points {
        for f in FUNCTIONS {
            let thrusters = match f.kind {
                Kind::Model => 1,
                Kind::PerThruster => dims.2,
            };
            for k in 0..thrusters {
                let ins: Vec<Vec<f64>> = f
                    .inputs
                    .iter()
                    .map(|&n| random_input(&mut rng, n, dims))
                    .collect();
                let ins: Vec<&[f64]> = ins.iter().map(|v| v.as_slice()).collect();
                let want = outputs_of(i, f, k, &ins);
                for &(name, p, agree) in &backends {
                    let got = outputs_of(p, f, k, &ins);
                    let label = format!("{what}: {name} {}[thruster {k}] at {ins:?}", f.name);
                    close(agree, &label, &got, &want);
                }
            }
        }
        // The fused control-step terms, on each backend bit for bit against the separate
        // functions (η̇ = the kinematic rows of xdot_tau at τ = 0).
        let (nd, _, nt) = dims;
        let x = random_input(&mut rng, Input::X, dims);
        let n = nd + nd * nd + nd + nt;
        for (name, p) in backends
            .iter()
            .map(|&(n, p, _)| (n, p))
            .chain([("interpreter", i as &dyn Plant)])
        {
            let (mut fused, mut separate) = (vec![0.0; n], vec![0.0; n]);
            let (ed, mt, l, va) = control_terms_parts(&mut fused, nd);
            p.control_terms(&x, ed, mt, l, va);
            let (ed, mt, l, va) = control_terms_parts(&mut separate, nd);
            control_terms_separately(p, &x, ed, mt, l, va);
            assert_eq!(
                bits(&fused),
                bits(&separate),
                "{what}: {name} control_terms"
            );
        }
    }
}

/// Every parameter of every plant of `plants` set to the same value: the nominal one
/// perturbed by ±1–7 % (by its index).
fn perturb(plants: &mut [&mut dyn Plant]) {
    let n = plants[0].n_params();
    for k in 0..n {
        let f = 1.0 + 0.01 * (1 + k % 7) as f64 * if k % 2 == 0 { 1.0 } else { -1.0 };
        let v = plants[0].param(k) * f;
        for p in plants.iter_mut() {
            assert_eq!(p.n_params(), n);
            p.set_param(k, v).unwrap();
            assert_eq!(p.param(k).to_bits(), v.to_bits(), "{}", p.param_name(k));
        }
    }
}

/// The runtime-parameter module of `spec`, its interpreter and its JIT, bit for bit, at the
/// nominal parameters or (`perturbed`) with every parameter perturbed, set on all three after
/// construction: the compiled code recomputes its hoisted values, the interpreter and the JIT
/// their pre array.
fn runtime_module_matches(spec: &CompiledSpec, perturbed: bool, seed: u64) {
    let mut c = generated::compiled_module(spec.module).expect("a module of the registry");
    let mut i = Interpreter::new(&spec.model).expect("interpreter builds");
    let mut j = JitPlant::new(&spec.model).expect("JIT builds");
    assert_eq!(
        j.compile_all(),
        0,
        "{}: Cranelift rejected a function",
        spec.module
    );
    if perturbed {
        perturb(&mut [c.as_mut(), &mut i, &mut j]);
    }
    let what = format!(
        "{} ({}{})",
        spec.module,
        spec.path.display(),
        if perturbed { ", perturbed" } else { "" }
    );
    compare_with(
        &what,
        c.as_ref(),
        &[("jit", &j)],
        &i,
        Agree::Bits,
        seed,
        100,
    );
}

/// [`runtime_module_matches`] for every runtime-parameter module of the registry, one
/// thread per module (the JIT compilations and evaluations run side by side).
fn every_runtime_module_matches(perturbed: bool) {
    let specs: Vec<CompiledSpec> = compiled_specs().into_iter().filter(|s| s.runtime).collect();
    assert!(
        specs.len() >= 5,
        "{} runtime-parameter modules",
        specs.len()
    );
    std::thread::scope(|s| {
        for (k, spec) in specs.iter().enumerate() {
            let seed = 10 * k as u64 + 1 + u64::from(perturbed);
            s.spawn(move || runtime_module_matches(spec, perturbed, seed));
        }
    });
}

#[test]
fn every_runtime_module_equals_the_interpreter_and_the_jit() {
    every_runtime_module_matches(false);
}

#[test]
fn every_runtime_module_with_perturbed_parameters_equals_the_interpreter_and_the_jit() {
    every_runtime_module_matches(true);
}

#[test]
fn every_baked_module_equals_the_baked_interpreter() {
    let specs: Vec<CompiledSpec> = compiled_specs()
        .into_iter()
        .filter(|s| !s.runtime)
        .collect();
    assert!(!specs.is_empty());
    for (k, spec) in specs.iter().enumerate() {
        let c = generated::compiled_module(spec.module).expect("a module of the registry");
        let i = Interpreter::baked(&spec.model).unwrap();
        compare_with(
            spec.module,
            c.as_ref(),
            &[],
            &i,
            Agree::Bits,
            100 + k as u64,
            200,
        );
        // Baked: parameters are constants.
        assert!(generated::compiled_module(spec.module)
            .unwrap()
            .set_param(0, 1.0)
            .is_err());
    }
}

/// The baked testbed with fused multiply-adds (one rounding where the interpreter rounds
/// twice; not in the registry): every function agrees with the baked interpreter to
/// rounding.
#[test]
fn testbed_fma_matches_interpreter() {
    let fused = generated::testbed_auv_baked_fma::Model::nominal();
    let model = model_spec::load(&crate::common::root("specs/testbed_auv.toml")).unwrap();
    let i = Interpreter::baked(&model).unwrap();
    compare_with(
        "testbed_auv_baked_fma",
        &fused,
        &[],
        &i,
        Agree::Rounding,
        3,
        200,
    );
}

/// The testbed with a 0.1 s motor lag on every thruster: nine states (the speeds n_p, n_vf,
/// n_va after the DOF states), compiled in.
#[test]
fn motor_lag_module_has_the_speed_states() {
    let model = model_spec::load(&crate::common::root("specs/testbed_auv_lag.toml")).unwrap();
    let c = verify::compiled_for(&model).expect("the lag spec is compiled in");
    assert_eq!(c.n_states(), 9);
    assert_eq!(&c.state_names()[6..], ["n_p", "n_vf", "n_va"]);
    assert_eq!(c.motor_time_constant(1), Some(0.1));
    assert_eq!(c.motor_time_constant(3), None);
}

/// The typed API of a baked module (arrays in and out) and the baked interpreter evaluate
/// the same folded graph in the same order: equal to the last bit.
#[test]
fn baked_compiled_is_bit_identical_to_interpreter() {
    use generated::testbed_auv_baked::Model;
    let model = model_spec::load(&crate::common::root("specs/testbed_auv.toml")).unwrap();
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
        assert_eq!(bits(&j), bits(b.dfdx(&x, &n).as_flattened()));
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
    let model = model_spec::load(&crate::common::root("specs/testbed_auv.toml")).unwrap();
    let i = Interpreter::baked(&model).unwrap();
    let b = Model::nominal();
    let edges = [0.0, -0.0, 1e-200, -1e-200, 1e-160, -3e-155, 0.4, -25.0];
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
