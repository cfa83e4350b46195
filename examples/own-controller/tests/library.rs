//! The law of this crate, verified through Fathom's library as a user would: on the testbed
//! AUV without disturbance, the closed loop's controlled eigenvalues are the hand-placed roots
//! of s³ + k_d s² + k_p s + k_i (exact feedback linearization makes the error dynamics exactly
//! that polynomial), and a simulation with the paper's step references settles.

use own_controller::PolePlacement;
use std::path::PathBuf;
use verify::control::Controller;
use verify::stability::{analyse, saturation_margins, ClosedLoop, Criteria, OperatingPoint};

const POLES: [[f64; 3]; 2] = [[-0.5, -1.0, -2.0], [-0.6, -1.0, -1.5]];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn law(st: verify::control::Structure) -> Box<dyn Controller> {
    Box::new(PolePlacement::new("pp", st, &POLES).unwrap())
}

/// The gains are the coefficients of (s − p₁)(s − p₂)(s − p₃), by hand for the heave triple
/// (−0.5, −1, −2): s³ + 3.5 s² + 3.5 s + 1.
#[test]
fn gains_are_the_polynomial_coefficients() {
    let model = verify::load_model(&root().join("specs/testbed_auv.toml"), None).unwrap();
    let sc = verify::scenario::load(&root().join("scenarios/paper.toml")).unwrap();
    let setup = verify::sim::Setup::new(model.as_ref(), &sc).unwrap();
    let pp = PolePlacement::new("pp", setup.structure.clone(), &POLES).unwrap();
    assert_eq!(pp.gains(0), (3.5, 3.5, 1.0));
    assert!(PolePlacement::new("pp", setup.structure.clone(), &POLES[..1]).is_err());
    assert!(PolePlacement::new("pp", setup.structure, &[[-1.0, 0.0, -1.0]; 2]).is_err());
}

#[test]
fn the_closed_loop_has_the_placed_poles_and_passes() {
    let model = verify::load_model(&root().join("specs/testbed_auv.toml"), None).unwrap();
    let mut sc = verify::scenario::load(&root().join("scenarios/paper.toml")).unwrap();
    sc.disturbances.clear();
    let setup = verify::sim::Setup::new(model.as_ref(), &sc).unwrap();
    let at = OperatingPoint::at_start(&setup);
    let cl = ClosedLoop::for_law(model.as_ref(), model.as_ref(), &sc, at, law).unwrap();
    let a = analyse(&cl, &Criteria::default()).unwrap();
    for (i, dof) in ["heave", "pitch"].iter().enumerate() {
        for &p in &POLES[i] {
            let nearest = a
                .eigenvalues
                .iter()
                .map(|&(re, im)| (re - p).hypot(im))
                .fold(f64::INFINITY, f64::min);
            // −1 is a root of both DOFs: a repeated eigenvalue, computed to ~√ε.
            assert!(
                nearest < 1e-7,
                "{dof}: pole {p}, nearest eigenvalue at {nearest}"
            );
        }
    }
    assert!(a.matches_design && a.stable && a.pass, "{:?}", a.failures);
}

#[test]
fn it_simulates_and_settles_with_the_paper_disturbance() {
    let model = verify::load_model(&root().join("specs/testbed_auv.toml"), None).unwrap();
    let sc = verify::scenario::load(&root().join("scenarios/paper.toml")).unwrap();
    let log = verify::sim::simulate_law(model.as_ref(), &sc, law).unwrap();
    let last = log.x.last().unwrap();
    // z(120 s) against the last reference, 1 m; the integral action rejects the constant
    // part of the disturbance and the 10 N cosine leaves centimetres.
    assert!((last[1] - 1.0).abs() < 0.05, "z = {}", last[1]);
    assert!(last[2].abs() < 0.01, "θ = {}", last[2]);
}

/// A law built on another structure than the scenario's is refused with an error.
#[test]
fn a_law_on_another_structure_is_refused() {
    let model = verify::load_model(&root().join("specs/testbed_auv.toml"), None).unwrap();
    let sc = verify::scenario::load(&root().join("scenarios/paper.toml")).unwrap();
    let err = verify::sim::simulate_law(model.as_ref(), &sc, |mut st| {
        st.controlled.reverse();
        Box::new(PolePlacement::new("pp", st, &POLES).unwrap())
    })
    .unwrap_err();
    assert!(err.to_string().contains("another structure"), "{err}");
}

/// A Monte Carlo study of the law through the library: with no spread every perturbed plant
/// is the nominal one, so every sample's indices equal the nominal run's (`simulate_law`)
/// bit for bit; with ±20 % on added mass, damping and restoring the study runs every sample
/// and the summary names the law.
#[test]
fn a_monte_carlo_study_of_the_law() {
    use verify::sim::{Outcome, Shard};
    use verify::uncertainty::Uncertainty;
    let spec = root().join("specs/testbed_auv.toml");
    let spec_model = model_spec::load(&spec).unwrap();
    let model = verify::load_model(&spec, None).unwrap();
    let mut sc = verify::scenario::load(&root().join("scenarios/paper.toml")).unwrap();
    sc.duration = 20.0;
    let nominal = verify::sim::simulate_law(model.as_ref(), &sc, law).unwrap();
    let j_e = verify::metrics::compute(&nominal).j_e;
    let none = &|| {};
    for (pct, n) in [(0.0, 3), (20.0, 6)] {
        let key = verify::sim::study_key(&spec_model, &sc, n, &Uncertainty::uniform(pct), 7);
        let shard = Shard::new(1, 1).unwrap();
        let study = verify::sim::run_study_law(
            &spec_model,
            model.as_ref(),
            &sc,
            key,
            shard,
            true,
            none,
            law,
        )
        .unwrap();
        assert_eq!(study.summary.len(), 1);
        assert_eq!(study.summary[0].controller, "pp");
        assert_eq!(study.summary[0].n_ok, n);
        for s in &study.samples {
            let Outcome::Ok { values, .. } = &s.outcomes[0] else {
                panic!("sample {} failed", s.index);
            };
            // values: J_z, J_theta, J_E, E_total.
            if pct == 0.0 {
                assert_eq!(values[2].to_bits(), j_e.to_bits(), "sample {}", s.index);
            }
        }
    }
}

/// The saturation margins of a law of your own, through the same library call as a
/// registered law's. Independent check: at a steady state both the pole placement (integral
/// action) and the α-UDE (its estimate converges to a constant disturbance) hold the
/// reference exactly, so the thrusts there, and the disturbance at which one of them
/// reaches its limit, do not depend on the law: the two laws' steady disturbance margins on
/// the speed-limited testbed agree.
#[test]
fn its_saturation_margins_are_computed_like_a_registered_laws() {
    let model = verify::load_model(&root().join("specs/testbed_auv_limited.toml"), None).unwrap();
    let sc = verify::scenario::load(&root().join("scenarios/paper.toml")).unwrap();
    let setup = verify::sim::Setup::new(model.as_ref(), &sc).unwrap();
    let at = OperatingPoint::at_start(&setup);
    let own = ClosedLoop::for_law(model.as_ref(), model.as_ref(), &sc, at.clone(), law).unwrap();
    let mine = saturation_margins(&own).unwrap();
    let ude = sc
        .controllers
        .iter()
        .find(|c| c.name == "alpha_ude")
        .unwrap();
    let registered = ClosedLoop::new(model.as_ref(), model.as_ref(), &sc, ude, at).unwrap();
    let theirs = saturation_margins(&registered).unwrap();
    assert!(mine.headroom.is_finite() && mine.headroom > 0.0);
    assert_eq!(mine.dofs.len(), 2);
    for (a, b) in mine.dofs.iter().zip(&theirs.dofs) {
        for (x, y) in [
            (&a.disturbance_plus, &b.disturbance_plus),
            (&a.disturbance_minus, &b.disturbance_minus),
        ] {
            let (x, y) = (x.margin.unwrap(), y.margin.unwrap());
            assert!(
                (x - y).abs() <= 1e-6 * (1.0 + y.abs()),
                "{}: pole placement {x}, α-UDE {y}",
                a.dof
            );
        }
    }
}
