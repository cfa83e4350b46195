//! The native code against the tape interpreter on the same tapes, bit for bit, for every
//! generated function of every shipped spec (`specs/*.toml`): random inputs and the edge
//! cases (all zeros: n = 0, V_a = 0, the (0, 0) of the inflow selects; negative zeros;
//! large values), at nominal and at perturbed parameters, and from several threads; and the
//! JIT plant against the interpreter (`codegen::Interpreter`), which evaluates the same tapes:
//! to the bit as well, every spec, nominal and perturbed.

use super::*;
use codegen::Interpreter;
use std::path::PathBuf;

fn specs() -> Vec<(String, Model)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../specs");
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("specs/ is readable")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    paths.sort();
    assert!(paths.len() >= 6, "the shipped specs are found");
    paths
        .into_iter()
        .map(|p| {
            let m = model_spec::load(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            (p.file_name().unwrap().to_string_lossy().into_owned(), m)
        })
        .collect()
}

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// One input vector per case: random, all zero, negative zero, large.
fn cases(rng: &mut Rng, len: usize, scale: f64) -> Vec<Vec<f64>> {
    let mut out: Vec<Vec<f64>> = (0..40)
        .map(|_| (0..len).map(|_| rng.uniform(-scale, scale)).collect())
        .collect();
    out.push(vec![0.0; len]);
    out.push(vec![-0.0; len]);
    out.push((0..len).map(|_| rng.uniform(-1e3, 1e3) * scale).collect());
    // Every other entry zero: the selects at (0, 0) next to non-zero values.
    out.push(
        (0..len)
            .map(|i| {
                if i % 2 == 0 {
                    0.0
                } else {
                    rng.uniform(-scale, scale)
                }
            })
            .collect(),
    );
    out
}

fn same_bits(what: &str, jit: &[f64], tape: &[f64]) {
    assert_eq!(jit.len(), tape.len(), "{what}: lengths");
    for (i, (a, b)) in jit.iter().zip(tape).enumerate() {
        assert!(
            a.to_bits() == b.to_bits(),
            "{what}[{i}]: jit {a:e} ({:#x}) vs tape {b:e} ({:#x})",
            a.to_bits(),
            b.to_bits()
        );
    }
}

/// Every function of `p`, by index, on native code and on its tape, compared bit for bit.
fn check_all_functions(name: &str, p: &JitPlant, rng: &mut Rng) -> usize {
    let s = &*p.shared;
    let (nd, ns, nt) = (p.n_dof(), p.n_states(), p.n_thrusters());
    let mut checked = 0;
    for (i, f) in FUNCTIONS.iter().enumerate() {
        for (k, tape) in s.tapes.functions[i].iter().enumerate() {
            let what = format!("{name}: {}[{k}]", f.name);
            match f.kind {
                Kind::Model => {
                    let lens: Vec<usize> = f
                        .inputs
                        .iter()
                        .map(|inp| inp.dim().map_or(1, |d| d.size(nd, ns, nt)))
                        .collect();
                    let total: usize = lens.iter().sum();
                    for case in cases(rng, total, 2.0) {
                        // Speeds in rev/s are larger than states.
                        let mut pos = 0;
                        let mut inputs: Vec<Vec<f64>> = Vec::new();
                        for (inp, &len) in f.inputs.iter().zip(&lens) {
                            let m = if matches!(inp, Input::N) { 30.0 } else { 1.0 };
                            inputs.push(case[pos..pos + len].iter().map(|v| v * m).collect());
                            pos += len;
                        }
                        let mut direct = Vec::new();
                        for u in f.uses {
                            let at = f.inputs.iter().position(|i| i == u).unwrap();
                            direct.extend_from_slice(&inputs[at]);
                        }
                        direct.extend_from_slice(p.pre());
                        let mut want = vec![0.0; tape.n_outputs()];
                        tape.try_eval(&direct, &mut want, &mut Vec::new()).unwrap();
                        let mut outs: Vec<Vec<f64>> = f
                            .outputs
                            .iter()
                            .map(|o| vec![f64::NAN; o.shape.len(nd, ns, nt)])
                            .collect();
                        {
                            let ins: Vec<&[f64]> = inputs.iter().map(Vec::as_slice).collect();
                            let mut os: Vec<&mut [f64]> =
                                outs.iter_mut().map(Vec::as_mut_slice).collect();
                            p.eval_model(i, &ins, &mut os);
                        }
                        let got: Vec<f64> = outs.concat();
                        same_bits(&what, &got, &want);
                        checked += 1;
                    }
                }
                Kind::PerThruster => {
                    let mut pairs: Vec<(f64, f64)> = (0..60)
                        .map(|_| (rng.uniform(-80.0, 80.0), rng.uniform(-4.0, 4.0)))
                        .collect();
                    pairs.extend([
                        (0.0, 0.0),
                        (-0.0, 0.0),
                        (0.0, -0.0),
                        (0.0, 1.5),
                        (0.0, -1.5),
                        (25.0, 0.0),
                        (-25.0, 0.0),
                        (1e-300, 1e-300),
                        (1e6, -1e3),
                    ]);
                    for (n, va) in pairs {
                        let mut direct = vec![n, va];
                        direct.extend_from_slice(p.pre());
                        let mut want = vec![0.0; tape.n_outputs()];
                        tape.try_eval(&direct, &mut want, &mut Vec::new()).unwrap();
                        let mut got = vec![f64::NAN; tape.n_outputs()];
                        p.eval_thruster(i, k, n, va, &mut got);
                        same_bits(&format!("{what} at n = {n}, va = {va}"), &got, &want);
                        checked += 1;
                    }
                }
            }
        }
    }
    checked
}

#[test]
fn native_code_is_bit_identical_to_the_tapes_for_every_function_of_every_shipped_spec() {
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    for (name, model) in specs() {
        let mut p = JitPlant::new(&model).unwrap_or_else(|e| panic!("{name}: {e}"));
        let checked = check_all_functions(&name, &p, &mut rng);
        assert!(checked > 100, "{name}: {checked} evaluations");
        // Perturbed parameters: the same native code, new pre values.
        let perturbed: Vec<(String, f64)> = (0..p.n_params())
            .map(|i| {
                (
                    p.param_name(i).to_string(),
                    p.param(i) * rng.uniform(0.8, 1.2),
                )
            })
            .collect();
        let o: Vec<(&str, f64)> = perturbed.iter().map(|(n, v)| (n.as_str(), *v)).collect();
        p.set_params_by_name(&o).unwrap();
        check_all_functions(&format!("{name} (perturbed)"), &p, &mut rng);
    }
}

/// Agreement to the bit (NaN with NaN): the interpreter evaluates the same tapes, with the
/// same pre array.
fn same(what: &str, a: &[f64], b: &[f64]) {
    assert_eq!(a.len(), b.len());
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()),
            "{what}[{i}]: jit {x:e} vs interpreter {y:e}"
        );
    }
}

fn compare_with_interpreter(name: &str, j: &dyn Plant, i: &dyn Plant, rng: &mut Rng) {
    let (nd, ns, nt) = (i.n_dof(), i.n_states(), i.n_thrusters());
    assert_eq!((j.n_dof(), j.n_states(), j.n_thrusters()), (nd, ns, nt));
    for _ in 0..30 {
        let x: Vec<f64> = (0..ns).map(|_| rng.uniform(-1.5, 1.5)).collect();
        let n: Vec<f64> = (0..nt).map(|_| rng.uniform(-60.0, 60.0)).collect();
        let tau: Vec<f64> = (0..nd).map(|_| rng.uniform(-80.0, 80.0)).collect();
        let run = |p: &dyn Plant| {
            let mut v = Vec::new();
            let mut o = vec![0.0; ns];
            p.xdot(&x, &n, &mut o);
            v.push(o.clone());
            p.xdot_tau(&x, &tau, &mut o);
            v.push(o);
            let mut o = vec![0.0; ns * ns];
            p.dfdx(&x, &n, &mut o);
            v.push(o);
            let mut o = vec![0.0; ns * nt];
            p.dfdn(&x, &n, &mut o);
            v.push(o);
            let mut o = vec![0.0; nd * nd];
            p.mass_matrix_inv(&mut o);
            v.push(o);
            let (mut m, mut l) = (vec![0.0; nd * nd], vec![0.0; nd]);
            p.fl_terms(&x, &mut m, &mut l);
            v.push(m);
            v.push(l);
            for (k, &nk) in n.iter().enumerate().take(nt) {
                let (t, dn, dva) = p.thrust_and_dthrust(k, nk, x[0]);
                v.push(vec![t, dn, dva, p.torque(k, nk, x[0])]);
            }
            v
        };
        for (a, b) in run(j).iter().zip(&run(i)) {
            same(name, a, b);
        }
    }
}

#[test]
fn jit_plant_agrees_with_the_interpreter_at_nominal_and_perturbed_parameters() {
    let mut rng = Rng(7);
    for (name, model) in specs() {
        let mut j = JitPlant::new(&model).unwrap();
        let i = Interpreter::new(&model).unwrap();
        assert_eq!(j.fingerprint(), i.fingerprint());
        assert_eq!(j.n_params(), i.n_params());
        for p in 0..j.n_params() {
            assert_eq!(j.param_name(p), i.param_name(p));
            assert_eq!(j.param(p).to_bits(), i.param(p).to_bits());
        }
        compare_with_interpreter(&name, &j, &i, &mut rng);
        // Perturb a third of the parameters: set on the JIT plant (its pre array recomputed),
        // given to a new interpreter at construction.
        let over: Vec<(String, f64)> = (0..j.n_params())
            .step_by(3)
            .map(|p| (j.param_name(p).to_string(), j.param(p) * 1.15))
            .collect();
        let o: Vec<(&str, f64)> = over.iter().map(|(n, v)| (n.as_str(), *v)).collect();
        j.set_params_by_name(&o).unwrap();
        let i = Interpreter::with_params(&model, &o).unwrap();
        compare_with_interpreter(&format!("{name} (perturbed)"), &j, &i, &mut rng);
        // Errors leave the plant unchanged.
        let before = j.param(0);
        assert_eq!(
            j.set_params_by_name(&[(j.param_name(0).to_string().as_str(), 1.0), ("nope", 1.0)]),
            Err(PlantError::UnknownParameter)
        );
        assert_eq!(j.set_param(0, f64::NAN), Err(PlantError::NotFinite));
        assert_eq!(j.param(0), before);
    }
}

#[test]
fn one_compilation_serves_every_plant_and_thread() {
    let model = &specs()[0].1;
    let a = JitPlant::new(model).unwrap();
    let mut b = JitPlant::new(model).unwrap();
    assert!(
        Arc::ptr_eq(&a.shared, &b.shared),
        "the second plant reuses the code"
    );
    b.set_param(0, b.param(0) * 1.1).unwrap();
    let ns = a.n_states();
    let nt = a.n_thrusters();
    let x: Vec<f64> = (0..ns).map(|k| 0.1 * k as f64 - 0.2).collect();
    let n: Vec<f64> = (0..nt).map(|k| 10.0 + k as f64).collect();
    let want = |p: &JitPlant| {
        let mut o = vec![0.0; ns];
        p.xdot(&x, &n, &mut o);
        o
    };
    let (wa, wb) = (want(&a), want(&b));
    assert_ne!(wa, wb, "the perturbed plant differs");
    std::thread::scope(|s| {
        for t in 0..4 {
            let (a, b, x, n, wa, wb) = (&a, &b, &x, &n, &wa, &wb);
            s.spawn(move || {
                for _ in 0..200 {
                    let p = if t % 2 == 0 { a } else { b };
                    let mut o = vec![0.0; ns];
                    p.xdot(x, n, &mut o);
                    same_bits("xdot", &o, if t % 2 == 0 { wa } else { wb });
                }
            });
        }
    });
}

#[test]
fn wrong_lengths_give_nan_not_a_crash() {
    let model = &specs()[0].1;
    let p = JitPlant::new(model).unwrap();
    let ns = p.n_states();
    let mut o = vec![0.0; ns];
    p.xdot(&[0.0; 1], &[0.0; 2], &mut o);
    assert!(o.iter().all(|v| v.is_nan()));
    let mut short = vec![0.0; ns - 1];
    p.xdot(&vec![0.0; ns], &vec![0.0; p.n_thrusters()], &mut short);
    assert!(short.iter().all(|v| v.is_nan()));
    assert!(p.thrust(p.n_thrusters(), 1.0, 0.0).is_nan());
}
