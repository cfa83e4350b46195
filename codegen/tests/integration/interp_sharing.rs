//! Interpreters of one spec share its equations and tapes (built once per process) and keep
//! their own parameters: a parameter set on one changes no bit of another, and an interpreter
//! built with parameters equals one that set them afterwards.

use codegen::{Interpreter, Plant};
use std::path::PathBuf;
use std::sync::Arc;

fn load(name: &str) -> model_spec::Model {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../specs")
        .join(name);
    model_spec::load(&path).expect("shipped spec loads")
}

/// ẋ and ∂f/∂x at a fixed state and speeds, as bits.
fn outputs_bits(p: &Interpreter) -> Vec<u64> {
    let (ns, nt) = (p.n_states(), p.n_thrusters());
    let x: Vec<f64> = (0..ns).map(|k| 0.05 * k as f64 - 0.1).collect();
    let n: Vec<f64> = (0..nt).map(|k| 7.0 * k as f64 - 9.0).collect();
    let (mut f, mut j) = (vec![0.0; ns], vec![0.0; ns * ns]);
    p.xdot(&x, &n, &mut f);
    p.dfdx(&x, &n, &mut j);
    f.iter().chain(&j).map(|v| v.to_bits()).collect()
}

#[test]
fn interpreters_of_a_spec_share_tapes_and_keep_their_own_parameters() {
    let model = load("testbed_auv.toml");
    let a = Interpreter::new(&model).unwrap();
    let mut b = Interpreter::new(&model).unwrap();
    let (ta, tb) = (a.param_tapes().unwrap(), b.param_tapes().unwrap());
    assert!(
        Arc::ptr_eq(ta, tb),
        "the second interpreter reuses the tapes"
    );
    let nominal = outputs_bits(&a);
    assert_eq!(outputs_bits(&b), nominal);
    let k = b.param_index("Z_wdot").unwrap();
    let v = b.param(k) * 1.2;
    b.set_param(k, v).unwrap();
    assert_ne!(outputs_bits(&b), nominal, "the parameter moved b");
    assert_eq!(outputs_bits(&a), nominal, "and left a as it was");
    assert_ne!(a.pre(), b.pre());
    // Built with the parameter, or set afterwards: the same bits; and a clone is independent.
    let c = Interpreter::with_params(&model, &[("Z_wdot", v)]).unwrap();
    assert_eq!(outputs_bits(&c), outputs_bits(&b));
    let mut d = c.clone();
    d.set_param(k, a.param(k)).unwrap();
    assert_eq!(outputs_bits(&d), nominal);
    assert_eq!(outputs_bits(&c), outputs_bits(&b));
    // The baked interpreter has no runtime tapes and no pre array.
    let baked = Interpreter::baked(&model).unwrap();
    assert!(baked.param_tapes().is_none() && baked.pre().is_empty());
}
