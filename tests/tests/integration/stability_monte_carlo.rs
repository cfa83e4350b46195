//! Monte Carlo over plant-parameter uncertainty (controller on the nominal model): 0 % equals
//! the nominal loop exactly; the compiled testbed with runtime parameters and the interpreter
//! give the same perturbed loop; the parameter list and the sampler are as documented.

use crate::common::root;
use verify::stability::{analyse, Criteria};
use verify::stability::{monte_carlo, run_cases, worst};
use verify::stability::{perturbed_plant, uncertain_parameters, Uncertainty};
use verify::stability::{ClosedLoop, OperatingPoint};
use verify::VehicleModel;

#[test]
fn perturbed_parameters_are_the_hydrodynamic_and_restoring_ones() {
    let spec = model_spec::load(&root("specs/testbed_auv.toml")).unwrap();
    let names: Vec<String> = uncertain_parameters(&spec, &Uncertainty::uniform(10.0))
        .into_iter()
        .map(|p| p.name)
        .collect();
    for n in [
        "W", "B", "z_g", "X_udot", "Z_wdot", "Z_qdot", "M_wdot", "M_qdot", "X_u", "Z_w", "Z_q",
        "M_w", "M_q", "Z_ww", "M_qq",
    ] {
        assert!(names.iter().any(|m| m == n), "{n} missing from {names:?}");
    }
    assert!(!names.iter().any(|m| m == "m" || m == "I_yy"), "{names:?}");
    // x_g = x_b = z_b = 0 in Table II: not parameters.
    assert!(!names.iter().any(|m| m == "x_g" || m == "z_b"));
    let u = Uncertainty::uniform(10.0);
    let params = uncertain_parameters(&spec, &u);
    let draw = |seed: u64| -> Vec<Vec<(String, f64)>> {
        monte_carlo(&spec, &u, 500, seed)
            .into_iter()
            .map(|c| c.params)
            .collect()
    };
    let s = draw(42);
    for sample in &s {
        for ((n, v), p) in sample.iter().zip(&params) {
            let r = v / p.nominal;
            assert!((0.9..=1.1).contains(&r), "{n}: {r}");
        }
    }
    // Seeded: the same seed gives the same samples, another seed others.
    assert_eq!(s, draw(42));
    assert_ne!(s, draw(43));
    // Roughly uniform: the mean factor is near 1 (±0.01 at 500×20 draws).
    let mean: f64 = s
        .iter()
        .flat_map(|x| x.iter().zip(&params).map(|((_, v), p)| v / p.nominal))
        .sum::<f64>()
        / (500.0 * params.len() as f64);
    assert!((mean - 1.0).abs() < 0.01, "{mean}");
}

#[test]
fn zero_uncertainty_equals_nominal() {
    let spec = model_spec::load(&root("specs/testbed_auv.toml")).unwrap();
    let model = verify::model_on(&spec, None).unwrap();
    let sc = verify::scenario::load(&root("scenarios/paper.toml")).unwrap();
    let cases = monte_carlo(&spec, &Uncertainty::uniform(0.0), 4, 9);
    // At 0 % nothing is perturbed.
    assert!(cases.iter().all(|c| c.params.is_empty()));
    // Every parameter at an exact factor 1: the nominal values, as overrides.
    let nominal: Vec<(String, f64)> =
        verify::sim::Sampler::new(&spec, &Uncertainty::uniform(10.0), 9)
            .parameters
            .iter()
            .map(|p| (p.name.clone(), p.nominal))
            .collect();
    let cases: Vec<_> = cases
        .into_iter()
        .map(|mut c| {
            c.params = nominal.clone();
            c
        })
        .collect();
    assert!(cases.iter().all(|c| !c.params.is_empty()));
    let res = run_cases(
        &spec,
        model.as_ref(),
        true,
        &sc,
        &sc.controllers,
        &OperatingPoint::at_start(&verify::sim::Setup::new(model.as_ref(), &sc).unwrap()),
        &cases,
        &Criteria::default(),
    )
    .unwrap();
    assert_eq!(res.len(), 8);
    for c in &sc.controllers {
        let setup = verify::sim::Setup::new(model.as_ref(), &sc).unwrap();
        let cl = ClosedLoop::new(
            model.as_ref(),
            model.as_ref(),
            &sc,
            c,
            OperatingPoint::at_start(&setup),
        )
        .unwrap();
        let nominal = analyse(&cl, &Criteria::default()).unwrap();
        for r in res.iter().filter(|r| r.controller == c.name) {
            let s = r.outcome.as_ref().unwrap();
            assert_eq!(s.poles, nominal.eigenvalues, "{}", c.name);
            assert_eq!(s.spectral_abscissa, nominal.spectral_abscissa);
            assert!(s.pass);
        }
    }
}

#[test]
fn compiled_and_interpreted_perturbed_plants_agree() {
    let spec = model_spec::load(&root("specs/testbed_auv.toml")).unwrap();
    let nominal = verify::model_on(&spec, None).unwrap();
    let sc = verify::scenario::load(&root("scenarios/paper.toml")).unwrap();
    let sample = &monte_carlo(&spec, &Uncertainty::uniform(15.0), 1, 5)[0].params;
    let compiled = perturbed_plant(&spec, true, sample).unwrap();
    let interp = perturbed_plant(&spec, false, sample).unwrap();
    let setup = verify::sim::Setup::new(nominal.as_ref(), &sc).unwrap();
    for c in &sc.controllers {
        let run = |plant: &dyn VehicleModel| {
            let cl = ClosedLoop::new(
                plant,
                nominal.as_ref(),
                &sc,
                c,
                OperatingPoint::at_start(&setup),
            )
            .unwrap();
            analyse(&cl, &Criteria::default()).unwrap()
        };
        let (a, b) = (run(compiled.as_ref()), run(interp.as_ref()));
        for (p, q) in a.eigenvalues.iter().zip(&b.eigenvalues) {
            assert!(
                (p.0 - q.0).abs() < 1e-9 && (p.1 - q.1).abs() < 1e-9,
                "{}: {p:?} vs {q:?}",
                c.name
            );
        }
        // Two models: the perturbed plant moves the designed poles (FL has no estimator to
        // absorb the mismatch), but the loop stays stable.
        assert!(a.stable);
        let err = a
            .modes
            .iter()
            .filter(|m| m.kind.is_controlled())
            .map(|m| m.error)
            .fold(0.0, f64::max);
        assert!(
            err > 1e-4,
            "{}: perturbed plant reproduced the nominal poles ({err})",
            c.name
        );
    }
}

#[test]
fn monte_carlo_ten_percent_is_stable_and_reports_the_worst_case() {
    let spec = model_spec::load(&root("specs/testbed_auv.toml")).unwrap();
    let model = verify::model_on(&spec, None).unwrap();
    let sc = verify::scenario::load(&root("scenarios/paper.toml")).unwrap();
    let cases = monte_carlo(&spec, &Uncertainty::uniform(10.0), 40, 1);
    let res = run_cases(
        &spec,
        model.as_ref(),
        true,
        &sc,
        &sc.controllers,
        &OperatingPoint::at_start(&verify::sim::Setup::new(model.as_ref(), &sc).unwrap()),
        &cases,
        &Criteria::default(),
    )
    .unwrap();
    let w = worst(&res, &cases, &sc.controllers);
    for x in &w {
        eprintln!("{x:?}");
        assert_eq!(x.n_errors, 0);
        assert_eq!(x.n_stable, 40);
        // The worst case is one of the samples, and it is the maximum.
        let max = res
            .iter()
            .filter(|r| r.controller == x.controller)
            .map(|r| r.outcome.as_ref().unwrap().spectral_abscissa)
            .fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(max, x.spectral_abscissa);
        assert_eq!(x.label, format!("sample {}", x.case));
    }
    let worst_case = &cases[w[0].case];
    let plant = perturbed_plant(&spec, true, &worst_case.params).unwrap();
    let setup = verify::sim::Setup::new(model.as_ref(), &sc).unwrap();
    let cl = ClosedLoop::new(
        plant.as_ref(),
        model.as_ref(),
        &sc,
        &sc.controllers[0],
        OperatingPoint::at_start(&setup),
    )
    .unwrap();
    let a = analyse(&cl, &Criteria::default()).unwrap();
    eprintln!("{a:?}");
}
