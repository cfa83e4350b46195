//! The predicted-start thrust inversion (`verify::invert_predicted`) against the reference
//! bracketed search (`verify::invert_bracketed`) on randomized demands, inflows, warm starts
//! and predictor states (sign changes of the speed, unreachable demands and stale predictors
//! included), on the compiled testbed (four-quadrant propeller), the compiled BlueROV2 (speed
//! limit 58 rev/s) and its T200 table model; the generated-function evaluations it makes,
//! counted by a wrapper; and the evaluations per inversion of the paper scenario.

use fathom_plant::{Plant, PlantError};
use std::cell::Cell;
use std::path::Path;
use verify::{
    invert, invert_bracketed, invert_predicted, InversionError, Inverted, Previous, THRUST_TOL,
};

/// Counts the thrust-family calls of a model (per thruster) and forwards everything.
struct Counting<'a> {
    m: &'a dyn Plant,
    /// (thrust, dthrust, thrust_and_dthrust) calls per thruster.
    calls: Vec<Cell<(u32, u32, u32)>>,
    /// `fl_terms` calls: one per control step (its first model term).
    steps: Cell<u32>,
    /// Per control step and thruster: the calls of that step (reset by `fl_terms`).
    history: std::cell::RefCell<Vec<Vec<(u32, u32, u32)>>>,
}

impl<'a> Counting<'a> {
    fn new(m: &'a dyn Plant) -> Self {
        Counting {
            m,
            calls: (0..m.n_thrusters()).map(|_| Cell::new((0, 0, 0))).collect(),
            steps: Cell::new(0),
            history: Default::default(),
        }
    }
    fn total(&self, k: usize) -> (u32, u32, u32) {
        self.calls[k].get()
    }
    fn reset(&self) {
        for c in &self.calls {
            c.set((0, 0, 0));
        }
    }
    fn bump(&self, k: usize, i: usize) {
        if let Some(c) = self.calls.get(k) {
            let mut v = c.get();
            match i {
                0 => v.0 += 1,
                1 => v.1 += 1,
                _ => v.2 += 1,
            }
            c.set(v);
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
        // A new control step: file the last one's calls.
        if self.steps.get() > 0 {
            let row = self.calls.iter().map(Cell::get).collect();
            self.history.borrow_mut().push(row);
        }
        self.reset();
        self.steps.set(self.steps.get() + 1);
        self.m.fl_terms(x, m_theta, lambda)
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

/// xorshift64*: a fixed, reproducible stream in [0, 1).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn uniform(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next()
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
    let mut stats = [0usize; 4]; // both Ok, both NoBracket, predictor used (1 fused + ≤ 1), total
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
            let (nt_, nd_, nf_) = c.total(k);
            let reference = invert_bracketed(m.as_ref(), k, t, va, n_w);
            let plain = invert(m.as_ref(), k, t, va, n_w);
            match (&got, &reference, &plain) {
                (Ok(a), Ok(b), Ok(p)) => {
                    same_root(m.as_ref(), k, t, va, a, b, &what);
                    same_root(m.as_ref(), k, t, va, p, b, &what);
                    stats[0] += 1;
                }
                (
                    Err(InversionError::NoBracket { .. }),
                    Err(InversionError::NoBracket { .. }),
                    Err(InversionError::NoBracket { .. }),
                ) => stats[1] += 1,
                _ => panic!("{what}: predicted {got:?}, bracketed {reference:?}, plain {plain:?}"),
            }
            if nf_ == 1 && nt_ <= 1 && nd_ == 0 && got.is_ok() {
                stats[2] += 1;
            }
            stats[3] += 1;
        }
    }
    eprintln!(
        "ok {} / no bracket {} / predicted in ≤ 2 evaluations {} / of {}",
        stats[0], stats[1], stats[2], stats[3]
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
    // A step of the demand and the inflow: the fused T, ∂T/∂n at n₁, one Newton step.
    c.reset();
    let (t, va) = (t_w + 0.1, v_w + 1e-3);
    let got = invert_predicted(&c, k, t, va, n_w, Some(&prev)).unwrap();
    assert!((got.thrust - t).abs() <= THRUST_TOL);
    assert_eq!(c.total(k), (1, 0, 1));
    // The slopes it returns are those at n₁ (the next predictor's).
    let n1 = n_w + (t - t_w - dva * (va - v_w)) / dn;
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
    let logs = verify::sim::simulate_all(&c, &sc).unwrap();
    assert_eq!(logs.len(), 2);
    let history = c.history.borrow();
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
    let two =
        hist.get(&(1, 0, 1)).copied().unwrap_or(0) + hist.get(&(0, 0, 1)).copied().unwrap_or(0);
    assert!(total >= 2 * 24_000, "{total}");
    assert!(two as f64 >= 0.99 * total as f64, "{hist:?}");
}
