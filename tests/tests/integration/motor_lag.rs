//! Motor dynamics end to end: the linearized actuator poles against −1/T_m,
//! the lagged closed loop tending to the instantaneous one as T_m → 0 (linearization and
//! simulation), the logged speeds being the state speeds, and malformed keys located.

use crate::common::root;
use verify::scenario::Scenario;
use verify::sim::SimLog;
use verify::stability::{analyse, Analysis, Criteria};
use verify::stability::{ClosedLoop, ModeKind, OperatingPoint};
use verify::VehicleModel;

/// The lag spec with every `motor_time_constant` set to `tm` (interpreter unless it is the
/// shipped 0.1 s, which is compiled in).
fn lagged(tm: f64) -> Box<dyn VehicleModel> {
    let text = std::fs::read_to_string(root("specs/testbed_auv_lag.toml")).unwrap();
    let text = text.replace(
        "motor_time_constant = 0.1",
        &format!("motor_time_constant = {tm}"),
    );
    let model = model_spec::parse_str(&text, &root("specs/testbed_auv_lag.toml")).unwrap();
    verify::model_on(&model, None).unwrap()
}

fn plain() -> Box<dyn VehicleModel> {
    verify::load_model(&root("specs/testbed_auv.toml"), None).unwrap()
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
/// close the depth/pitch loop through the lag, which moves their modes by O(T_m·k_d): the
/// cubic T_m s³ + s² + k_d s + k_p of a PD loop behind a lag puts them at −6.26 (heave) and
/// −7.52 (pitch) for T_m = 0.1 s; the heave/pitch coupling of the testbed merges them into
/// −7.25 ± 0.82i (FL). Bound: stable, within 5 T_m·|1/T_m| = 5 T_m relative (2 T_m·k_d).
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
            let p: Vec<_> = act.iter().filter(|m| m.0 == "n_p").collect();
            assert_eq!(p.len(), 1);
            assert!(
                (p[0].1 - want).hypot(p[0].2) <= 1e-9 * want.abs(),
                "{c} T_m = {tm}: {act:?}"
            );
            for m in &act {
                let rel = (m.1 - want).hypot(m.2) / want.abs();
                assert!(m.1 < 0.0 && rel <= 5.0 * tm, "{c} T_m = {tm}: {m:?}");
            }
            // The trim speeds are the state speeds at the trim.
            for k in 0..3 {
                assert!((a.trim.state[6 + k] - a.trim.speeds[k]).abs() < 1e-9);
            }
        }
    }
}

/// Largest distance of a root of T s³ + s² + k_d s + k_p (a PD loop behind a first-order lag)
/// from the nearest root of s² + k_d s + k_p, over the two slow roots: Newton from each
/// design root (they are well separated from the fast root −1/T).
fn cubic_shift(t: f64, k_p: f64, k_d: f64) -> f64 {
    let [(a, _), (b, _)] = verify::stability::pd_roots(k_p, k_d);
    let mut worst = 0.0_f64;
    // A double design root splits into ±√(…): start off it on each side.
    for (start, side) in [(a, 1.0), (b, -1.0)] {
        let mut s = start + side * (t * start.abs().powi(3) / k_d).sqrt().max(1e-3);
        for _ in 0..100 {
            let f = ((t * s + 1.0) * s + k_d) * s + k_p;
            let df = (3.0 * t * s + 2.0) * s + k_d;
            s -= f / df;
        }
        worst = worst.max((s - a).abs().min((s - b).abs()));
    }
    worst
}

/// The designed poles of the lagged loop move by the lag: the largest mismatch follows the
/// cubic T_m s³ + s² + k_d s + k_p (pitch's double root at −1 splits by ≈ √T_m, so the
/// mismatch shrinks like √T_m, not T_m): 0.110 at 10 ms and 0.031 at 1 ms, within 10 % of
/// the cubic's 0.118 and 0.033 (the FL loop is not exactly that cubic: drag, restoring and
/// the heave/pitch coupling go through the lag too).
#[test]
fn lagged_linearization_tends_to_the_design_as_tm_shrinks() {
    // A step RK4 can take for T_m = 1 ms (the linearization itself does not depend on it).
    let mut sc = scenario("scenarios/paper_lag.toml", 120.0);
    sc.step = 1e-3;
    let worst = |tm: f64| {
        let a = analysis(lagged(tm).as_ref(), &sc, "fl");
        a.modes
            .iter()
            .filter(|m| m.kind == ModeKind::Designed)
            .map(|m| m.error)
            .fold(0.0, f64::max)
    };
    for tm in [0.01, 0.001] {
        let e = worst(tm);
        let c = cubic_shift(tm, 1.0, 2.5).max(cubic_shift(tm, 1.0, 2.0));
        assert!((e - c).abs() <= 0.1 * c, "T_m = {tm}: {e} vs cubic {c}");
    }
    let (e10, e1) = (worst(0.01), worst(0.001));
    assert!(e1 < 0.05 && e10 / e1 > 2.5 && e10 / e1 < 5.0, "{e10} {e1}");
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
            assert_eq!(&x[6..9], n);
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
