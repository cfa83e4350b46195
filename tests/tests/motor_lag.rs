//! Motor dynamics end to end (issue 10 item 2): the linearized actuator poles against −1/T_m,
//! the lagged closed loop tending to the instantaneous one as T_m → 0 (linearization and
//! simulation), the logged speeds being the state speeds, and malformed keys located.

use std::path::{Path, PathBuf};
use verify::model::VehicleModel;
use verify::scenario::Scenario;
use verify::sim::SimLog;
use verify::stability::analysis::{analyse, Analysis, Criteria};
use verify::stability::{ClosedLoop, ModeKind, OperatingPoint};

fn root(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(p)
}

/// The lag spec with every `motor_time_constant` set to `tm` (interpreter unless it is the
/// shipped 0.1 s, which is compiled in).
fn lagged(tm: f64) -> Box<dyn VehicleModel> {
    let text = std::fs::read_to_string(root("specs/testbed_auv_lag.toml")).unwrap();
    let text = text.replace(
        "motor_time_constant = 0.1",
        &format!("motor_time_constant = {tm}"),
    );
    let model = model_spec::parse_str(&text, &root("specs/testbed_auv_lag.toml")).unwrap();
    verify::backend::model_on(&model, None).unwrap()
}

fn plain() -> Box<dyn VehicleModel> {
    verify::backend::load_model(&root("specs/testbed_auv.toml"), None).unwrap()
}

fn scenario(name: &str, duration: f64) -> Scenario {
    let mut s = verify::scenario::load(&root(name)).unwrap();
    s.duration = duration;
    s
}

fn analysis(model: &dyn VehicleModel, sc: &Scenario, controller: &str) -> Analysis {
    let setup = verify::sim::Setup::new(model, sc).unwrap();
    let op = OperatingPoint::at_start(&setup);
    let c = sc
        .controllers
        .iter()
        .find(|c| c.name == controller)
        .unwrap();
    let cl = ClosedLoop::new(model, model, sc, c, op).unwrap();
    analyse(&cl, &Criteria::default()).unwrap()
}

fn actuator_modes(a: &Analysis) -> Vec<(String, f64, f64)> {
    a.modes
        .iter()
        .filter(|m| m.kind == ModeKind::Actuator)
        .map(|m| (m.dof.clone(), m.re, m.im))
        .collect()
}

/// The fixed-speed main thruster's command does not depend on the state, so its speed row of
/// A is −1/T_m e_n: its eigenvalue is −1/T_m to rounding. The vertical thrusters' commands
/// close the depth/pitch loop through the lag: their modes stay near −1/T_m, real and stable.
#[test]
fn linearized_actuator_poles_are_minus_one_over_tm() {
    let sc = scenario("scenarios/paper_lag.toml", 120.0);
    for tm in [0.1, 0.05] {
        let m = lagged(tm);
        for c in ["fl", "alpha_ude"] {
            let a = analysis(m.as_ref(), &sc, c);
            let act = actuator_modes(&a);
            assert_eq!(act.len(), 3, "{act:?}");
            assert_eq!(a.state_names[6..9], ["n_p", "n_vf", "n_va"]);
            let want = -1.0 / tm;
            let p = act.iter().filter(|m| m.0 == "n_p").count();
            assert_eq!(p, 1);
            // Three modes near −1/T_m; the best-matched one (the main thruster's, exact) to
            // rounding, all three within 25 %.
            let best = act
                .iter()
                .map(|m| (m.1 - want).hypot(m.2))
                .fold(f64::INFINITY, f64::min);
            assert!(best <= 1e-9 * want.abs(), "{c} T_m = {tm}: {act:?}");
            for m in &act {
                assert!(
                    (m.1 - want).abs() <= 0.25 * want.abs() && m.1 < 0.0,
                    "{m:?}"
                );
            }
            // The trim speeds are the state speeds at the trim.
            for k in 0..3 {
                assert!((a.trim.state[6 + k] - a.trim.speeds[k]).abs() < 1e-9);
            }
        }
    }
}

/// The designed poles of the lagged loop move by O(T_m): their largest mismatch shrinks about
/// tenfold from T_m = 10 ms to 1 ms and is small at 1 ms.
#[test]
fn lagged_linearization_tends_to_the_design_as_tm_shrinks() {
    let sc = scenario("scenarios/paper_lag.toml", 120.0);
    let worst = |tm: f64| {
        let a = analysis(lagged(tm).as_ref(), &sc, "fl");
        a.modes
            .iter()
            .filter(|m| m.kind == ModeKind::Designed)
            .map(|m| m.error)
            .fold(0.0, f64::max)
    };
    let (e10, e1) = (worst(0.01), worst(0.001));
    assert!(e1 < 0.02 && e10 > 4.0 * e1 && e10 < 20.0 * e1, "{e10} {e1}");
}

fn run(model: &dyn VehicleModel, sc: &Scenario) -> SimLog {
    verify::sim::simulate(model, sc, &sc.controllers[0]).unwrap()
}

/// Simulation: a lagged plant with a small T_m follows the instantaneous one (depth and pitch
/// within a bound that shrinks with T_m), and the logged speeds are the state speeds.
#[test]
fn small_tm_simulation_approaches_the_unlagged_one() {
    let reference = run(plain().as_ref(), &scenario("scenarios/paper.toml", 30.0));
    let sc = scenario("scenarios/paper_lag.toml", 30.0);
    let dev = |tm: f64| {
        let log = run(lagged(tm).as_ref(), &sc);
        for (x, n) in log.x.iter().zip(&log.speed) {
            assert_eq!(&x[6..9], &n[..]);
        }
        log.x
            .iter()
            .zip(&reference.x)
            .map(|(a, b)| (a[1] - b[1]).abs().max((a[2] - b[2]).abs()))
            .fold(0.0, f64::max)
    };
    let (d20, d5) = (dev(0.02), dev(0.005));
    assert!(d5 < 0.02 && d20 > 2.0 * d5, "{d20} {d5}");
}

/// A step too long for the fastest motor lag is refused (RK4 would blow up), not a NaN.
#[test]
fn step_too_long_for_the_lag_is_an_error() {
    let sc = scenario("scenarios/paper_lag.toml", 1.0);
    let err = verify::sim::Setup::new(lagged(0.002).as_ref(), &sc).unwrap_err();
    assert!(err.to_string().contains("motor_time_constant"), "{err}");
}

/// The closed-loop Jacobian with the speed states against central finite differences of F.
#[test]
fn closed_loop_jacobian_with_speed_states_matches_finite_differences() {
    let m = lagged(0.1);
    let sc = scenario("scenarios/paper_lag.toml", 120.0);
    let setup = verify::sim::Setup::new(m.as_ref(), &sc).unwrap();
    let op = OperatingPoint::at_start(&setup);
    let cl = ClosedLoop::new(m.as_ref(), m.as_ref(), &sc, &sc.controllers[0], op).unwrap();
    let y = vec![0.0, 4.9, 0.05, 0.4, 0.02, 0.01, 12.5, 15.0, 22.0];
    let mut warm = vec![12.5, 15.0, 22.0];
    let (_, a) = cl.jacobian(&y, &mut warm).unwrap();
    for j in 0..9 {
        let h = 1e-6 * (1.0 + y[j].abs());
        let (mut yp, mut ym) = (y.clone(), y.clone());
        yp[j] += h;
        ym[j] -= h;
        let fp = cl.residual(&yp, &mut warm.clone()).unwrap();
        let fm = cl.residual(&ym, &mut warm.clone()).unwrap();
        for i in 0..9 {
            let fd = (fp[i] - fm[i]) / (2.0 * h);
            assert!(
                (fd - a[(i, j)]).abs() <= 1e-5 * (1.0 + fd.abs()),
                "A[{i},{j}] = {} vs {fd}",
                a[(i, j)]
            );
        }
    }
}
