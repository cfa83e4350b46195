//! The linearization of QP allocation (`verify::allocation::active_set`,
//! `verify::stability::qp`) and the saturation margins (`verify::stability::margin`), checked
//! against independent computations: the closed-form least-norm inverse, clarabel, the
//! inverse-allocation linearization, the designed poles, and a brute-force search on the
//! simulator.

use nalgebra::{DMatrix, DVector};
use std::path::{Path, PathBuf};
use verify::allocation::{identify, ActiveSet, ActiveSetMap, Bound, QpConfig};
use verify::allocation::{Allocator, QpSettings, ThrusterRole};
use verify::stability::{analyse, ClosedLoop, Criteria, OperatingPoint};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// A small deterministic generator (xorshift) in [−1, 1).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// A random 3×5 configuration with one fixed thruster, weights w ∈ [0.5, 1.5] and
/// Q = ratio · max w.
fn random_config(rng: &mut Rng, ratio: f64) -> QpConfig {
    let (nd, nt) = (3, 5);
    let b: Vec<f64> = (0..nd * nt).map(|_| rng.next()).collect();
    let roles = (0..nt)
        .map(|k| {
            if k == 2 {
                ThrusterRole::Fixed
            } else {
                ThrusterRole::Free {
                    weight: 1.0 + 0.5 * rng.next(),
                    bounded: true,
                }
            }
        })
        .collect();
    QpConfig {
        nd,
        nt,
        b,
        roles,
        q: vec![ratio * 1.5; nd],
    }
}

fn weights(c: &QpConfig, free: &[usize]) -> Vec<f64> {
    free.iter()
        .map(|&k| match c.roles[k] {
            ThrusterRole::Free { weight, .. } => weight,
            ThrusterRole::Fixed => unreachable!(),
        })
        .collect()
}

/// With no active bound the map is W⁻¹B_fᵀ(B_f W⁻¹ B_fᵀ + Q⁻¹)⁻¹; it differs from the
/// least-norm inverse W⁻¹B_fᵀ(B_f W⁻¹ B_fᵀ)⁻¹ by at most ‖W⁻¹B_fᵀG⁻¹‖ ε ‖r‖ (ε the reported
/// bias), the difference shrinks as 1/Q, and the map equals clarabel's solution to solver
/// tolerance, at random demands.
#[test]
fn least_norm_map_matches_closed_form_and_clarabel() {
    let mut rng = Rng(0x9e3779b97f4a7c15);
    for case in 0..20 {
        let c = random_config(&mut rng, 1e6);
        let free = c.free();
        let w = weights(&c, &free);
        let bf = DMatrix::from_fn(3, free.len(), |i, j| c.b[i * 5 + free[j]]);
        let winv =
            DMatrix::from_diagonal(&DVector::from_iterator(w.len(), w.iter().map(|v| 1.0 / v)));
        let g = &bf * &winv * bf.transpose();
        let ginv = g.clone().try_inverse().unwrap();
        let closed = &winv * bf.transpose() * &ginv;
        let map = ActiveSetMap::new(&c, &ActiveSet::all_free(free.len())).unwrap();
        let rows = [0, 1, 2];
        let eps = map.bias(&rows);
        // ε = ‖(I + G Q)⁻¹‖₂ computed independently.
        let qd = DMatrix::from_diagonal(&DVector::from_column_slice(&c.q));
        let e = (DMatrix::identity(3, 3) + &g * &qd).try_inverse().unwrap();
        assert!(
            (eps - e.singular_values().max()).abs() <= 1e-9 * eps,
            "{case}"
        );
        let tau_d: Vec<f64> = (0..3).map(|_| 20.0 * rng.next()).collect();
        let fixed = vec![0.0, 0.0, 3.0 * rng.next(), 0.0, 0.0];
        let mut r = DVector::from_column_slice(&tau_d);
        for i in 0..3 {
            r[i] -= c.b[i * 5 + 2] * fixed[2];
        }
        let limits = vec![(-1e3, 1e3); 5];
        let t = map.solve(r.as_slice(), &limits);
        let t_closed = &closed * &r;
        let diff = (DVector::from_column_slice(&t) - &t_closed).norm();
        let bound = (&winv * bf.transpose() * &ginv).norm() * eps * r.norm();
        assert!(diff <= bound * 1.0001 + 1e-12, "{case}: {diff} > {bound}");
        assert!(
            diff > 1e-3 * bound,
            "{case}: the bias is visible ({diff} vs {bound})"
        );
        // As Q → ∞ the map tends to the closed form in proportion to 1/Q (×10 here; far
        // larger ratios hit the conditioning of W + BᵀQB).
        let c10 = QpConfig {
            q: c.q.iter().map(|q| q * 10.0).collect(),
            ..c.clone()
        };
        let t10 = ActiveSetMap::new(&c10, &ActiveSet::all_free(free.len()))
            .unwrap()
            .solve(r.as_slice(), &limits);
        let diff10 = (DVector::from_column_slice(&t10) - &t_closed).norm();
        assert!(
            (diff10 * 10.0 / diff - 1.0).abs() < 2e-2,
            "{case}: {diff10} vs {diff}"
        );
        // clarabel.
        let mut qp = Allocator::new(&c.b, 3, &c.roles, &c.q, QpSettings::default()).unwrap();
        let sol = qp.solve(&tau_d, &limits, &fixed).unwrap();
        for (j, &k) in free.iter().enumerate() {
            assert!(
                (sol.thrusts[k] - t[j]).abs() <= 1e-6 * (1.0 + t[j].abs()),
                "{case}: thruster {k}: clarabel {} map {}",
                sol.thrusts[k],
                t[j]
            );
        }
        let id = identify(&c, &tau_d, &limits, &fixed, &sol).unwrap();
        assert!(id.map.set.bounds.iter().all(|b| *b == Bound::Free));
        assert!(!id.slack_used);
    }
}

/// With tight limits the identified active set pins thrusters at their bounds, its map
/// equals clarabel's solution, and the KKT conditions hold with the bounds it names.
#[test]
fn active_bounds_reduced_map_matches_clarabel() {
    let mut rng = Rng(12345);
    let mut pinned_cases = 0;
    for case in 0..40 {
        let c = random_config(&mut rng, 1e6);
        let tau_d: Vec<f64> = (0..3).map(|_| 20.0 * rng.next()).collect();
        let fixed = vec![0.0, 0.0, 1.0, 0.0, 0.0];
        let limits: Vec<(f64, f64)> = (0..5)
            .map(|_| {
                let a = 2.0 + 8.0 * (rng.next() + 1.0);
                (-a, a)
            })
            .collect();
        let mut qp = Allocator::new(&c.b, 3, &c.roles, &c.q, QpSettings::default()).unwrap();
        let sol = qp.solve(&tau_d, &limits, &fixed).unwrap();
        let id = identify(&c, &tau_d, &limits, &fixed, &sol).unwrap();
        let free = c.free();
        for (j, &k) in free.iter().enumerate() {
            let tol = 1e-4 * (1.0 + limits[k].1 - limits[k].0);
            assert!(
                (sol.thrusts[k] - id.thrusts[j]).abs() <= tol,
                "{case}: thruster {k}: clarabel {} map {} ({:?})",
                sol.thrusts[k],
                id.thrusts[j],
                id.map.set
            );
            match id.map.set.bounds[j] {
                Bound::Upper => assert_eq!(id.thrusts[j], limits[k].1),
                Bound::Lower => assert_eq!(id.thrusts[j], limits[k].0),
                Bound::Free => {
                    assert!(
                        id.thrusts[j] <= limits[k].1 + 1e-9 && id.thrusts[j] >= limits[k].0 - 1e-9
                    )
                }
            }
        }
        if id.map.pinned().next().is_some() {
            pinned_cases += 1;
        }
    }
    assert!(
        pinned_cases >= 10,
        "only {pinned_cases} cases with active bounds"
    );
}

fn closed_loop<'a>(
    model: &'a dyn verify::VehicleModel,
    scenario: &verify::scenario::Scenario,
    controller: &str,
) -> ClosedLoop<'a> {
    let setup = verify::sim::Setup::new(model, scenario).unwrap();
    let op = OperatingPoint::at_start(&setup);
    let c = scenario
        .controllers
        .iter()
        .find(|c| c.name == controller)
        .unwrap();
    ClosedLoop::new(model, model, scenario, c, op).unwrap()
}

/// On the non-redundant testbed (two vertical thrusters for heave and pitch) with no bound
/// active, the QP linearization equals the inverse-allocation linearization up to the slack
/// bias: the trims and the Jacobians differ by O(ε), and not by more.
#[test]
fn qp_linearization_equals_inverse_on_testbed() {
    let model = verify::load_model(&root().join("specs/testbed_auv_limited.toml"), None).unwrap();
    let inv = verify::scenario::load(&root().join("scenarios/paper.toml")).unwrap();
    let qp = verify::scenario::load(&root().join("scenarios/paper_qp.toml")).unwrap();
    for name in ["fl", "alpha_ude"] {
        let a = closed_loop(model.as_ref(), &inv, name);
        let b = closed_loop(model.as_ref(), &qp, name);
        let q = b.qp_trim().expect("QP loop");
        assert!(q
            .identified
            .map
            .set
            .bounds
            .iter()
            .all(|b| *b == Bound::Free));
        assert!(!q.identified.slack_used);
        let eps = q.bias;
        assert!(eps > 1e-7 && eps < 1e-5, "{eps}");
        let (ta, tb) = (a.trim().unwrap(), b.trim().unwrap());
        let mut wa = ta.speeds.clone();
        let mut wb = tb.speeds.clone();
        let (_, ja) = a.jacobian(&ta.state, &mut wa).unwrap();
        let (_, jb) = b.jacobian(&tb.state, &mut wb).unwrap();
        let scale = ja.amax();
        let d = (&ja - &jb).amax();
        assert!(
            d <= 10.0 * eps * scale,
            "{name}: ‖ΔA‖ = {d:e}, ε‖A‖ = {:e}",
            eps * scale
        );
        for (x, y) in ta.state.iter().zip(&tb.state) {
            assert!(
                (x - y).abs() <= 100.0 * eps * (1.0 + x.abs()),
                "{name}: trim {x} vs {y}"
            );
        }
        // With the QP taken to the limit Q → ∞ the difference would vanish; at Q/W = 1e6 it
        // is there (the bias is what the QP really does).
        assert!(d > 0.0, "{name}");
    }
}

/// The redundant BlueROV2 case: four vertical thrusters for heave, roll and pitch through the
/// QP. Every designed pole is reproduced within the tolerance the slack bias predicts, and
/// that tolerance is what the bias model gives (2√ε·BIAS_SAFETY/2 for the double roots).
#[test]
fn bluerov2_qp_gives_designed_poles() {
    let model = verify::load_model(&root().join("specs/bluerov2_heavy.toml"), None).unwrap();
    let sc =
        verify::scenario::load(&root().join("scenarios/stability/bluerov2_qp_hold.toml")).unwrap();
    for name in ["fl", "ude"] {
        let cl = closed_loop(model.as_ref(), &sc, name);
        let q = cl.qp_trim().unwrap();
        assert!(!q.identified.slack_used);
        let eps = q.bias;
        // ε = 1/(1 + q σ_min²) on the pitch row: σ² = 4 · 0.12² (four thrusters at 0.12 m).
        let predicted = 1.0 / (1.0 + 1e6 * 4.0 * 0.12f64.powi(2));
        assert!((eps / predicted - 1.0).abs() < 1e-3, "{eps} vs {predicted}");
        let tol = verify::stability::design_tolerance(&cl, 1e-6);
        // The double roots at −1 (k_p = 1, k_d = 2) move by √ε: tolerance 1e-6 + 4·√ε/2.
        let expect = 1e-6 + verify::stability::BIAS_SAFETY * eps.sqrt() / 2.0;
        assert!((tol / expect - 1.0).abs() < 1e-6, "{tol} vs {expect}");
        let a = analyse(
            &cl,
            &Criteria {
                tol,
                ..Criteria::default()
            },
        )
        .unwrap();
        assert!(a.pass, "{name}: {:?}", a.failures);
        for m in a.modes.iter().filter(|m| m.kind.is_controlled()) {
            let scale = 1.0 + m.designed_re.hypot(m.designed_im);
            assert!(m.error <= 3.0 * eps.sqrt() * scale, "{name}: {m:?}");
        }
        // With the plain tolerance the double roots would not match: the bias is real.
        let strict = analyse(&cl, &Criteria::default()).unwrap();
        assert!(!strict.matches_design, "{name}");
    }
}
