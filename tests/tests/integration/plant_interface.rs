//! The `fathom_plant::Plant` interface across backends: metadata, parameters by name, the
//! registry of compiled models, and bad input (wrong slice lengths, unknown or non-finite
//! parameters, baked modules) giving NaN or an error, never a panic.

use crate::common::{compiled_specs, root};
use codegen::Interpreter;
use fathom_plant::{Plant, PlantError};
use verify::stability::perturbed_plant;
use verify::PlantExt;
use verify::{compiled_for, resolve_backend, Backend};

fn spec(name: &str) -> model_spec::Model {
    model_spec::load(&root("specs").join(name)).expect("spec loads")
}

/// For every spec of the registry (`generated::COMPILED`).
#[test]
fn compiled_and_interpreted_metadata_agree() {
    for s in compiled_specs().into_iter().filter(|s| s.runtime) {
        let model = s.model;
        let c = compiled_for(&model).expect("a spec of the registry is compiled in");
        let i = Interpreter::new(&model).unwrap();
        assert_eq!(c.name(), model.name);
        assert_eq!(i.name(), model.name);
        assert_eq!(c.fingerprint(), codegen::fingerprint(&model));
        assert_eq!(c.fingerprint(), i.fingerprint());
        assert_eq!(c.dofs(), model.dofs);
        assert_eq!(i.dofs(), model.dofs);
        let states: Vec<String> = model.state_names().iter().map(|s| s.to_string()).collect();
        assert_eq!(c.state_names(), states);
        assert_eq!(i.state_names(), states);
        let thr: Vec<String> = model.thrusters.iter().map(|t| t.name.clone()).collect();
        assert_eq!(c.thruster_names(), thr);
        assert_eq!(i.thruster_names(), thr);
        assert_eq!(c.param_names(), i.param_names());
        assert!(c.n_params() > 0);
        for k in 0..c.n_params() {
            assert_eq!(
                c.param(k).to_bits(),
                i.param(k).to_bits(),
                "{}",
                c.param_name(k)
            );
        }
        for k in 0..c.n_thrusters() {
            assert_eq!(c.max_speed(k), model.thrusters[k].max_speed);
            assert_eq!(i.max_speed(k), model.thrusters[k].max_speed);
        }
        // Out of range: empty names, NaN, None.
        assert_eq!(c.dof_name(99), "");
        assert_eq!(i.state_name(99), "");
        assert_eq!(c.thruster_name(99), "");
        assert!(c.param(999).is_nan() && i.param(999).is_nan());
        assert_eq!(c.max_speed(99), None);
        assert!(c.thrust(99, 10.0, 0.0).is_nan() && i.thrust(99, 10.0, 0.0).is_nan());
        let b = model.configuration_matrix();
        let (nd, nt) = (c.n_dof(), c.n_thrusters());
        let (mut cb, mut ib) = (vec![0.0; nd * nt], vec![0.0; nd * nt]);
        c.configuration_matrix(&mut cb);
        i.configuration_matrix(&mut ib);
        for r in 0..nd {
            for k in 0..nt {
                assert_eq!(cb[r * nt + k], b[(r, k)] + 0.0);
                assert_eq!(ib[r * nt + k], b[(r, k)]);
            }
        }
    }
}

#[test]
fn wrong_slice_lengths_give_nan_not_a_panic() {
    let model = spec("testbed_auv.toml");
    let c = compiled_for(&model).unwrap();
    let i: Box<dyn Plant> = Box::new(Interpreter::new(&model).unwrap());
    for p in [c.as_ref(), i.as_ref()] {
        let mut out = vec![0.0; 6];
        p.xdot(&[0.0; 5], &[0.0; 3], &mut out);
        assert!(out.iter().all(|v| v.is_nan()));
        let mut out = [0.0; 6];
        p.xdot(&[0.0; 6], &[0.0; 3], &mut out[..5]);
        assert!(out[..5].iter().all(|v| v.is_nan()));
        let (mut m, mut l) = (vec![0.0; 9], vec![0.0; 3]);
        p.fl_terms(&[0.0; 7], &mut m, &mut l);
        assert!(m.iter().chain(&l).all(|v| v.is_nan()));
        let mut mm = vec![0.0; 8];
        p.mass_matrix(&mut mm);
        assert!(mm.iter().all(|v| v.is_nan()));
        // The fused control-step terms: a short state or a short output gives NaN there
        // (the compiled adapter NaNs only the short output, the interpreter every output).
        let (mut ed, mut m, mut l, mut va) =
            (vec![0.0; 3], vec![0.0; 9], vec![0.0; 3], vec![0.0; 3]);
        p.control_terms(&[0.0; 5], &mut ed, &mut m, &mut l, &mut va);
        assert!(ed.iter().chain(&m).chain(&l).chain(&va).all(|v| v.is_nan()));
        let mut va2 = vec![0.0; 2];
        p.control_terms(&[0.0; 6], &mut ed, &mut m, &mut l, &mut va2);
        assert!(va2.iter().all(|v| v.is_nan()));
        p.control_terms(&[0.0; 6], &mut ed, &mut m, &mut l, &mut va);
        assert!(ed
            .iter()
            .chain(&m)
            .chain(&l)
            .chain(&va)
            .all(|v| v.is_finite()));
        let mut ok = vec![0.0; 6];
        p.xdot(&[0.0; 6], &[0.0; 3], &mut ok);
        assert!(ok.iter().all(|v| v.is_finite()));
    }
}

#[test]
fn parameters_by_name_agree_across_backends() {
    // A runtime-parameter compiled module with parameters set by name against the
    // interpreter with the same values set: to the bit (the same tapes, the same pre array).
    let model = spec("bluerov2_heavy.toml");
    let sets = [("Z_wdot", -30.5), ("N_rr", -2.25), ("W", 112.0)];
    let mut c = compiled_for(&model).unwrap();
    for (n, v) in sets {
        c.set_param_by_name(n, v).unwrap();
        assert_eq!(c.param(c.param_index(n).unwrap()), v);
    }
    let mut i = Interpreter::new(&model).unwrap();
    i.set_params_by_name(&sets).unwrap();
    let ns = c.n_states();
    let nt = c.n_thrusters();
    let x: Vec<f64> = (0..ns).map(|k| 0.1 * k as f64 - 0.3).collect();
    let n: Vec<f64> = (0..nt).map(|k| 5.0 * k as f64 - 12.0).collect();
    let (mut a, mut b) = (vec![0.0; ns * ns], vec![0.0; ns * ns]);
    c.dfdx(&x, &n, &mut a);
    i.dfdx(&x, &n, &mut b);
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
    assert_eq!(bits(&a), bits(&b));
    // And they moved: the nominal model differs.
    let nominal = compiled_for(&model).unwrap();
    let mut z = vec![0.0; ns * ns];
    nominal.dfdx(&x, &n, &mut z);
    assert!(z.iter().zip(&a).any(|(p, q)| p != q));
    // The interpreter built with the overrides equals the one set afterwards, bit for bit.
    let built = Interpreter::with_params(&model, &sets).unwrap();
    let mut w = vec![0.0; ns * ns];
    built.dfdx(&x, &n, &mut w);
    assert_eq!(w, b);
}

#[test]
fn parameter_errors() {
    let model = spec("testbed_auv.toml");
    let mut c = compiled_for(&model).unwrap();
    assert_eq!(
        c.set_param_by_name("Y_v", 1.0),
        Err(PlantError::UnknownParameter)
    );
    assert_eq!(
        c.set_param_by_name("W", f64::NAN),
        Err(PlantError::NotFinite)
    );
    assert_eq!(c.set_param(999, 1.0), Err(PlantError::UnknownParameter));
    // Checked before any is set: the model is unchanged.
    let w = c.param(c.param_index("W").unwrap());
    assert!(c.set_params_by_name(&[("W", 1.0), ("nope", 2.0)]).is_err());
    assert_eq!(c.param(c.param_index("W").unwrap()), w);
    let mut i = Interpreter::new(&model).unwrap();
    assert_eq!(
        i.set_param_by_name("Y_v", 1.0),
        Err(PlantError::UnknownParameter)
    );
    assert_eq!(
        i.set_param_by_name("W", f64::INFINITY),
        Err(PlantError::NotFinite)
    );
    let mut baked = generated::testbed_auv_baked::Model::nominal();
    assert_eq!(
        baked.set_param_by_name("W", 700.0),
        Err(PlantError::ParametersBaked)
    );
    assert_eq!(
        baked.set_param_by_name("Y_v", 700.0),
        Err(PlantError::UnknownParameter)
    );
    assert_eq!(
        baked.param(baked.param_index("W").unwrap()),
        generated::testbed_auv::Params::NOMINAL.W
    );
    assert!(perturbed_plant(&model, true, &[("Y_v".into(), 1.0)]).is_err());
}

#[test]
fn registry_finds_every_compiled_spec_and_prefers_runtime_parameters() {
    let specs = compiled_specs();
    assert_eq!(specs.len(), generated::COMPILED.len());
    // The shipped vehicles, the limited and lagged testbeds and the T200 table vehicle at
    // least, and a baked module.
    assert!(specs.iter().filter(|s| s.runtime).count() >= 5);
    assert!(specs.iter().any(|s| !s.runtime));
    for s in &specs {
        let model = &s.model;
        let what = s.path.display();
        let fp = codegen::fingerprint(model);
        assert_eq!(fp, s.fingerprint, "{what}");
        let mut p = generated::compiled(&fp).unwrap();
        assert_eq!(p.fingerprint(), fp, "{what}");
        // The runtime-parameter module when the spec has one (the testbed is also compiled
        // baked).
        let has_runtime = specs.iter().any(|t| t.fingerprint == fp && t.runtime);
        assert_eq!(p.set_param(0, p.param(0)).is_ok(), has_runtime, "{what}");
        // Every module by its name, baked ones refusing parameters.
        let mut m = generated::compiled_module(s.module).unwrap();
        assert_eq!(m.fingerprint(), fp, "{what}");
        assert_eq!(m.set_param(0, m.param(0)).is_ok(), s.runtime, "{what}");
        let (_, backend) = resolve_backend(model, None).unwrap();
        assert_eq!(backend, Backend::Compiled);
        let (_, backend) = resolve_backend(model, Some(Backend::Interpreter)).unwrap();
        assert_eq!(backend, Backend::Interpreter);
        let (_, backend) = resolve_backend(model, Some(Backend::Jit)).unwrap();
        assert_eq!(backend, Backend::Jit);
    }
    // A spec that is not compiled in runs on the JIT by default.
    let lag = spec("bluerov2_heavy_t200_quadratic.toml");
    assert!(!verify::is_compiled(&lag));
    let (_, backend) = resolve_backend(&lag, None).unwrap();
    assert_eq!(backend, Backend::Jit);
    assert!(resolve_backend(&lag, Some(Backend::Compiled)).is_err());
    assert!(generated::compiled("0000000000000000").is_none());
    assert!(generated::compiled_module("no_such_module").is_none());
}

#[test]
fn bluerov2_monte_carlo_plant_is_compiled_with_parameters_set() {
    let model = spec("bluerov2_heavy.toml");
    let o = vec![("Z_wdot".to_string(), -80.0), ("X_u".to_string(), -3.5)];
    let c = perturbed_plant(&model, true, &o).unwrap();
    let i = perturbed_plant(&model, false, &o).unwrap();
    for (n, v) in &o {
        assert_eq!(c.param(c.param_index(n).unwrap()), *v);
        assert_eq!(i.param(i.param_index(n).unwrap()), *v);
    }
    let ns = c.n_states();
    let x: Vec<f64> = (0..ns).map(|k| 0.05 * k as f64).collect();
    let tau: Vec<f64> = (0..c.n_dof()).map(|k| 3.0 - k as f64).collect();
    let (mut a, mut b) = (vec![0.0; ns], vec![0.0; ns]);
    c.xdot_tau(&x, &tau, &mut a);
    i.xdot_tau(&x, &tau, &mut b);
    for (p, q) in a.iter().zip(&b) {
        assert!((p - q).abs() <= 1e-11 * p.abs().max(1.0), "{p} vs {q}");
    }
}
