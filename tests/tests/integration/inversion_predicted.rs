//! The predicted-start thrust inversion (`verify::invert_predicted`) against the reference
//! bracketed search (`verify::invert_bracketed`) on randomized demands, inflows, warm starts
//! and predictor states (sign changes of the speed, unreachable demands and stale predictors
//! included), on the compiled testbed (four-quadrant propeller), the compiled BlueROV2 (speed
//! limit 58 rev/s) and its T200 table model; the generated-function evaluations it makes,
//! counted by a wrapper; and the evaluations per inversion of the paper scenario.

use crate::common::Rng;
use fathom_plant::{Plant, PlantError};
use std::path::Path;
use std::sync::Mutex;
use verify::{
    invert, invert_bracketed, invert_predicted, InversionError, Inverted, Previous, THRUST_TOL,
};

/// Counts the thrust-family calls of a model (per thruster) and forwards everything.
struct Counting<'a> {
    m: &'a dyn Plant,
    /// (thrust, dthrust, thrust_and_dthrust) calls per thruster since the last reset.
    calls: Mutex<Vec<(u32, u32, u32)>>,
    /// Per control step (`fl_terms` starts one: the step's first model term) and thruster:
    /// the calls of the step before.
    history: Mutex<Vec<Vec<(u32, u32, u32)>>>,
    started: Mutex<bool>,
}

impl<'a> Counting<'a> {
    fn new(m: &'a dyn Plant) -> Self {
        Counting {
            m,
            calls: Mutex::new(vec![(0, 0, 0); m.n_thrusters()]),
            history: Mutex::new(Vec::new()),
            started: Mutex::new(false),
        }
    }
    fn total(&self, k: usize) -> (u32, u32, u32) {
        self.calls.lock().unwrap()[k]
    }
    fn reset(&self) {
        for c in self.calls.lock().unwrap().iter_mut() {
            *c = (0, 0, 0);
        }
    }
    fn bump(&self, k: usize, i: usize) {
        if let Some(v) = self.calls.lock().unwrap().get_mut(k) {
            match i {
                0 => v.0 += 1,
                1 => v.1 += 1,
                _ => v.2 += 1,
            }
        }
    }
}

impl Plant for Counting<'_> {
    fn name(&self) -> &str {
        self.m.name()
    }
    fn fingerprint(&self) -> &str {
        self.m.fingerprint()
    }
    fn n_dof(&self) -> usize {
        self.m.n_dof()
    }
    fn n_states(&self) -> usize {
        self.m.n_states()
    }
    fn n_thrusters(&self) -> usize {
        self.m.n_thrusters()
    }
    fn dof_name(&self, i: usize) -> &str {
        self.m.dof_name(i)
    }
    fn state_name(&self, i: usize) -> &str {
        self.m.state_name(i)
    }
    fn thruster_name(&self, k: usize) -> &str {
        self.m.thruster_name(k)
    }
    fn n_params(&self) -> usize {
        self.m.n_params()
    }
    fn param_name(&self, i: usize) -> &str {
        self.m.param_name(i)
    }
    fn param(&self, i: usize) -> f64 {
        self.m.param(i)
    }
    fn set_param(&mut self, _i: usize, _v: f64) -> Result<(), PlantError> {
        unreachable!("the tests do not set parameters")
    }
    fn configuration_matrix(&self, out: &mut [f64]) {
        self.m.configuration_matrix(out)
    }
    fn max_speed(&self, k: usize) -> Option<f64> {
        self.m.max_speed(k)
    }
    fn motor_time_constant(&self, k: usize) -> Option<f64> {
        self.m.motor_time_constant(k)
    }
    fn xdot(&self, x: &[f64], n: &[f64], out: &mut [f64]) {
        self.m.xdot(x, n, out)
    }
    fn xdot_tau(&self, x: &[f64], tau: &[f64], out: &mut [f64]) {
        self.m.xdot_tau(x, tau, out)
    }
    fn dfdx(&self, x: &[f64], n: &[f64], out: &mut [f64]) {
        self.m.dfdx(x, n, out)
    }
    fn dfdn(&self, x: &[f64], n: &[f64], out: &mut [f64]) {
        self.m.dfdn(x, n, out)
    }
    fn dftau_dx(&self, x: &[f64], tau: &[f64], out: &mut [f64]) {
        self.m.dftau_dx(x, tau, out)
    }
    fn dftau_dtau(&self, x: &[f64], tau: &[f64], out: &mut [f64]) {
        self.m.dftau_dtau(x, tau, out)
    }
    fn inflow(&self, x: &[f64], out: &mut [f64]) {
        self.m.inflow(x, out)
    }
    fn dinflow_dx(&self, x: &[f64], out: &mut [f64]) {
        self.m.dinflow_dx(x, out)
    }
    fn mass_matrix(&self, out: &mut [f64]) {
        self.m.mass_matrix(out)
    }
    fn mass_matrix_inv(&self, out: &mut [f64]) {
        self.m.mass_matrix_inv(out)
    }
    fn fl_terms(&self, x: &[f64], m_theta: &mut [f64], lambda: &mut [f64]) {
        self.m.fl_terms(x, m_theta, lambda)
    }
    fn control_terms(
        &self,
        x: &[f64],
        eta_dot: &mut [f64],
        m_theta: &mut [f64],
        lambda: &mut [f64],
        va: &mut [f64],
    ) {
        // A new control step (its first model call): file the last one's calls.
        let mut started = self.started.lock().unwrap();
        if *started {
            let row = self.calls.lock().unwrap().clone();
            self.history.lock().unwrap().push(row);
        }
        *started = true;
        self.reset();
        self.m.control_terms(x, eta_dot, m_theta, lambda, va)
    }
    fn fl_terms_jacobian(&self, x: &[f64], dm: &mut [f64], dl: &mut [f64]) {
        self.m.fl_terms_jacobian(x, dm, dl)
    }
    fn accel_map(&self, x: &[f64], p: &mut [f64], p0: &mut [f64]) {
        self.m.accel_map(x, p, p0)
    }
    fn accel_map_jacobian(&self, x: &[f64], dp: &mut [f64], dp0: &mut [f64]) {
        self.m.accel_map_jacobian(x, dp, dp0)
    }
    fn xdot_and_jacobians(
        &self,
        x: &[f64],
        n: &[f64],
        xdot: &mut [f64],
        dfdx: &mut [f64],
        dfdn: &mut [f64],
    ) {
        self.m.xdot_and_jacobians(x, n, xdot, dfdx, dfdn)
    }
    fn thrust(&self, k: usize, n: f64, va: f64) -> f64 {
        self.bump(k, 0);
        self.m.thrust(k, n, va)
    }
    fn torque(&self, k: usize, n: f64, va: f64) -> f64 {
        self.m.torque(k, n, va)
    }
    fn dthrust(&self, k: usize, n: f64, va: f64) -> (f64, f64) {
        self.bump(k, 1);
        self.m.dthrust(k, n, va)
    }
    fn thrust_and_dthrust(&self, k: usize, n: f64, va: f64) -> (f64, f64, f64) {
        self.bump(k, 2);
        self.m.thrust_and_dthrust(k, n, va)
    }
}

/// Both results solve T = `t` to the tolerance and are the same root: within the speed
/// tolerance that |ΔT| ≤ 2·THRUST_TOL allows at the smaller |∂T/∂n| of the two (or, where
/// T is flat, 1e-3 rev/s: the quadratic n|n| at V_a = 0 leaves |n| ≤ 7e-4 for |T| ≤ 1e-9 N).
fn same_root(m: &dyn Plant, k: usize, t: f64, va: f64, a: &Inverted, b: &Inverted, what: &str) {
    for r in [a, b] {
        assert_eq!(
            r.thrust.to_bits(),
            m.thrust(k, r.speed, va).to_bits(),
            "{what}"
        );
        assert!((r.thrust - t).abs() <= THRUST_TOL, "{what}: {r:?}");
    }
    let d = m
        .dthrust(k, a.speed, va)
        .0
        .abs()
        .min(m.dthrust(k, b.speed, va).0.abs());
    let tol = if d > 1e-3 {
        4.0 * THRUST_TOL / d + 1e-12 * (1.0 + a.speed.abs())
    } else {
        1e-3
    };
    assert!(
        (a.speed - b.speed).abs() <= tol,
        "{what}: predicted n = {} vs bracketed n = {} (tol {tol})",
        a.speed,
        b.speed
    );
}

fn compiled() -> Vec<(&'static str, Box<dyn Plant>)> {
    vec![
        (
            "testbed_auv",
            Box::new(generated::testbed_auv_baked::Model::nominal()),
        ),
        (
            "bluerov2_heavy",
            Box::new(generated::bluerov2_heavy::Model::nominal()),
        ),
        (
            "bluerov2_heavy_t200",
            Box::new(generated::bluerov2_heavy_t200::Model::nominal()),
        ),
    ]
}

/// Randomized predictor states: n_w anywhere in the range (both signs), the previous inflow
/// and slopes taken near n_w (or stale: from another speed, or a wrong-signed slope), a new
/// demand near the old one (small and large steps, across T = 0) or anywhere (unreachable
/// ones included), a new inflow. The predicted search must give what the bracketed search
/// from n_w gives: the same root, or the same error.
#[test]
fn predicted_start_finds_the_bracketed_root() {
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let mut stats = [0usize; 6]; // ok, no bracket, predictor used, total, warm start off, I not monotone
    for (name, m) in compiled() {
        let nt = m.n_thrusters();
        for case in 0..4000 {
            let k = case % nt;
            let n_max = m.max_speed(k).unwrap_or(60.0);
            let n_w = rng.uniform(-n_max, n_max);
            let v_w = rng.uniform(-1.5, 1.5);
            let t_w = m.thrust(k, n_w, v_w);
            let (dn, dva) = match case % 5 {
                // Stale: the slopes of another speed.
                3 => m.dthrust(k, rng.uniform(-n_max, n_max), v_w),
                // Wrong sign (the predictor must not be used).
                4 => {
                    let (a, b) = m.dthrust(k, n_w, v_w);
                    (-a, b)
                }
                _ => m.dthrust(k, n_w + rng.uniform(-0.05, 0.05), v_w),
            };
            let prev = Previous {
                speed: n_w,
                thrust: t_w,
                va: v_w,
                dtdn: dn,
                dtdva: dva,
            };
            let va = v_w + rng.uniform(-0.05, 0.05) * (1.0 + 10.0 * (case % 7 == 0) as u8 as f64);
            let scale = 1.0 + t_w.abs();
            let t = match case % 6 {
                0 => t_w + rng.uniform(-1e-3, 1e-3) * scale,
                1 => t_w + rng.uniform(-0.05, 0.05) * scale,
                2 => -t_w + rng.uniform(-0.1, 0.1), // a sign change
                3 => rng.uniform(-3.0, 3.0) * m.thrust(k, n_max, 0.0).abs(), // may be unreachable
                4 => t_w,                           // unchanged demand (a hold)
                _ => rng.uniform(-1.0, 1.0),        // near zero thrust
            };
            let what = format!("{name} #{case} k {k}: T {t} V_a {va} prev {prev:?}");
            let c = Counting::new(m.as_ref());
            let got = invert_predicted(&c, k, t, va, n_w, Some(&prev));
            let (_, nd_, nf_) = c.total(k);
            let reference = invert_bracketed(m.as_ref(), k, t, va, n_w);
            let plain = invert(m.as_ref(), k, t, va, n_w);
            // The predictor was used when the result differs from the warm-start search's
            // (a fallback runs exactly that search) or it stopped after one fused evaluation.
            let used = got != plain || (nf_ == 1 && nd_ == 0);
            match (&got, &reference, &plain) {
                (Ok(a), Ok(b), Ok(p)) => {
                    if used {
                        // The claim (module doc of verify::inversion): if T(·, V_a) is
                        // increasing on the first probe interval I, the predicted root is the
                        // bracketed search's. Where T is not monotone on I (sampled densely
                        // here) the claim says nothing: the result must then be the warm-start
                        // search's root or the bracketed one (counted).
                        let h = 0.5_f64.max(0.1 * n_w.abs());
                        let (lo, hi) = ((n_w - h).max(-n_max), (n_w + h).min(n_max));
                        if increasing_on(m.as_ref(), k, va, lo, hi) {
                            same_root(m.as_ref(), k, t, va, a, b, &what);
                        } else {
                            let near = |x: &Inverted| (a.speed - x.speed).abs() <= 1e-6;
                            assert!(near(b) || near(p), "{what}: {a:?} {b:?} {p:?}");
                            stats[5] += 1;
                        }
                        stats[2] += 1;
                    } else {
                        assert_eq!(a, p, "{what}");
                    }
                    // The warm-start search alone (as before this change) can leave the
                    // bracketed search's root where T is not monotone between n_w and the
                    // bracket (reverse inflow): counted, not asserted.
                    if (p.speed - b.speed).abs() > 1e-3 {
                        stats[4] += 1;
                    }
                    stats[0] += 1;
                }
                (
                    Err(InversionError::NoBracket { .. }),
                    Err(InversionError::NoBracket { .. }),
                    Err(InversionError::NoBracket { .. }),
                ) => stats[1] += 1,
                _ => panic!("{what}: predicted {got:?}, bracketed {reference:?}, plain {plain:?}"),
            }
            stats[3] += 1;
        }
    }
    eprintln!(
        "ok {} / no bracket {} / predictor used {} / of {}; warm-start search off the bracketed root: {}; predictor used where T is not monotone on I: {}",
        stats[0], stats[1], stats[2], stats[3], stats[4], stats[5]
    );
    // The sampled cases exercise all outcomes.
    assert!(stats[1] > 100, "{stats:?}");
    assert!(stats[2] > 3000, "{stats:?}");
    assert_eq!(stats[0] + stats[1], stats[3]);
}

/// Counts on a hand-made predictor state of the testbed's vertical thruster `vf` (four-quadrant
/// propeller, no speed limit): an exact predictor costs one fused evaluation; a first-order
/// one (a demand step of 0.1 N) the fused evaluation and one Newton step; a predictor that is
/// not the last inversion's (`prev.speed ≠ warm start`) or has a non-positive slope is not
/// used: the warm-start search runs as `invert` does, with the same evaluations.
#[test]
fn evaluation_counts_of_the_predicted_start() {
    let m = generated::testbed_auv_baked::Model::nominal();
    let c = Counting::new(&m);
    let k = 1;
    let (n_w, v_w) = (20.0, 0.1);
    let t_w = m.thrust(k, n_w, v_w);
    let (dn, dva) = m.dthrust(k, n_w, v_w);
    let prev = Previous {
        speed: n_w,
        thrust: t_w,
        va: v_w,
        dtdn: dn,
        dtdva: dva,
    };
    // Unchanged demand and inflow: n₁ = n_w exactly, one fused evaluation.
    let got = invert_predicted(&c, k, t_w, v_w, n_w, Some(&prev)).unwrap();
    assert_eq!(got.speed, n_w);
    assert_eq!(c.total(k), (0, 0, 1));
    // A step of the demand and the inflow: the fused T, ∂T/∂n at n₁, then Newton (residuals
    // printed: r₁ of the predictor, r₂ after one Newton step with the exact ∂T/∂n at n₁).
    c.reset();
    let (t, va) = (t_w + 0.1, v_w + 1e-3);
    let got = invert_predicted(&c, k, t, va, n_w, Some(&prev)).unwrap();
    assert!((got.thrust - t).abs() <= THRUST_TOL);
    let n1 = n_w + (t - t_w - dva * (va - v_w)) / dn;
    let (t1, d1, _) = m.thrust_and_dthrust(k, n1, va);
    let n2 = n1 - (t1 - t) / d1;
    let r2 = m.thrust(k, n2, va) - t;
    eprintln!("r1 = {:e} N, r2 = {r2:e} N", t1 - t);
    let newton_steps = if r2.abs() <= THRUST_TOL { 1 } else { 2 };
    assert_eq!(c.total(k).1, 0);
    assert_eq!(c.total(k).2, 1);
    assert!(c.total(k).0 >= newton_steps && (newton_steps == 2 || c.total(k).0 == 1));
    assert!(c.total(k).0 <= 2, "{:?}", c.total(k));
    // The slopes it returns are those at n₁ (the next predictor's).
    let (_, d1, dva1) = m.thrust_and_dthrust(k, n1, va);
    assert_eq!(got.slopes, (d1, dva1));
    // The same demand from the warm start alone: more evaluations.
    c.reset();
    let plain = invert(&c, k, t, va, n_w).unwrap();
    let (a, b, f) = c.total(k);
    assert!(a + b + f > 2, "{:?}", c.total(k));
    same_root(&m, k, t, va, &got, &plain, "step");
    // A stale predictor (another warm start) or a wrong-signed slope: exactly `invert`'s calls.
    for p in [
        Previous {
            speed: n_w + 1.0,
            ..prev
        },
        Previous { dtdn: -dn, ..prev },
    ] {
        c.reset();
        let again = invert_predicted(&c, k, t, va, n_w, Some(&p)).unwrap();
        assert_eq!(again, plain);
        assert_eq!(c.total(k), (a, b, f), "{p:?}");
    }
}

/// The paper scenario on the compiled testbed: per control step and free thruster, how many
/// generated thrust evaluations the inversion made (τ_fix evaluates only the fixed `p`). The
/// predictor path takes one fused evaluation and at most one thrust in nearly every step;
/// the warm-start search runs only at the first step and at the reference steps.
#[test]
fn paper_scenario_inverts_in_two_evaluations() {
    let m = generated::testbed_auv_baked::Model::nominal();
    let c = Counting::new(&m);
    let sc = verify::scenario::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper.toml"),
    )
    .unwrap();
    // One controller after the other: the counters are shared, and `simulate_all` would run
    // the two runs at once.
    for ctrl in &sc.controllers {
        verify::sim::simulate(&c, &sc, ctrl).unwrap();
    }
    assert_eq!(sc.controllers.len(), 2);
    let history = c.history.lock().unwrap();
    let mut hist = std::collections::BTreeMap::<(u32, u32, u32), usize>::new();
    for row in history.iter() {
        for k in [1, 2] {
            *hist.entry(row[k]).or_default() += 1;
        }
        // The fixed-speed main thruster: τ_fix's one thrust evaluation.
        assert_eq!(row[0], (1, 0, 0));
    }
    eprintln!("(thrust, dthrust, fused) per inversion: {hist:?}");
    let total: usize = hist.values().sum();
    let at = |key| hist.get(&key).copied().unwrap_or(0) as f64;
    let two = at((0, 0, 1)) + at((1, 0, 1));
    let three = two + at((2, 0, 1));
    assert!(total >= 2 * 24_000, "{total}");
    assert!(two >= 0.8 * total as f64, "{hist:?}");
    assert!(three >= 0.97 * total as f64, "{hist:?}");
}

/// T(·, V_a) strictly increasing on [lo, hi], sampled at 2001 points.
fn increasing_on(m: &dyn Plant, k: usize, va: f64, lo: f64, hi: f64) -> bool {
    let mut last = m.thrust(k, lo, va);
    (1..=2000).all(|i| {
        let t = m.thrust(k, lo + (hi - lo) * i as f64 / 2000.0, va);
        let up = t > last;
        last = t;
        up
    })
}
