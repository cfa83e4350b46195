//! Closed-loop linearization of the testbed: the exact Jacobian against central
//! finite differences, the eigenvalues against the designed spectrum (Eq. 17/25/26) at several
//! operating points, faer against nalgebra, the trim against a hand-derived surge balance, the
//! surge mode against its hand-derived eigenvalue, and the trim against the independent
//! reference model.

use crate::common::root;
use fathom_tests::reference::ReferenceTestbed;
use verify::scenario::Scenario;
use verify::stability::{analyse, Analysis, Criteria};
use verify::stability::{eigenvalues, eigenvalues_faer};
use verify::stability::{ClosedLoop, ModeKind, OperatingPoint};
use verify::VehicleModel;

fn testbed() -> Box<dyn VehicleModel> {
    verify::load_model(&root("specs/testbed_auv.toml"), None).expect("testbed loads")
}

fn paper() -> Scenario {
    verify::scenario::load(&root("scenarios/paper.toml")).expect("paper.toml parses")
}

/// The test's literal operating points, `"z=2,theta=0.05"` (the CLI's `--at` syntax; the
/// CLI's own parser is tested in `verify/src/cli/args.rs`).
fn overrides(at: &str) -> Vec<(String, f64)> {
    at.split(',')
        .filter(|i| !i.is_empty())
        .map(|i| {
            let (k, v) = i.split_once('=').expect("name=value");
            (k.to_string(), v.parse().expect("a number"))
        })
        .collect()
}

fn op(model: &dyn VehicleModel, sc: &Scenario, at: &str) -> OperatingPoint {
    let setup = verify::sim::Setup::new(model, sc).expect("setup");
    let mut op = OperatingPoint::at_start(&setup);
    op.apply(&setup, &overrides(at)).expect("apply");
    op
}

fn analyse_at(model: &dyn VehicleModel, sc: &Scenario, controller: &str, at: &str) -> Analysis {
    let c = sc
        .controllers
        .iter()
        .find(|c| c.name == controller)
        .expect("controller");
    let cl = ClosedLoop::new(model, model, sc, c, op(model, sc, at)).expect("closed loop");
    analyse(&cl, &Criteria::default()).expect("analysis")
}

/// The designed poles hold to 1e-8 (simple poles); a double pole (pitch, s² + 2s + 1) is
/// defective, so rounding ε moves each root by O(√ε): there the cluster's mean holds to 1e-8 and
/// each root to 1e-6.
fn assert_designed(a: &Analysis) {
    let ctrl: Vec<_> = a.modes.iter().filter(|m| m.kind.is_controlled()).collect();
    assert!(!ctrl.is_empty());
    for m in &ctrl {
        // A repeated designed root is one cluster whatever DOFs share it (the BlueROV2's roll
        // and pitch both have the double root −1, coupled: a ×4 cluster whose computed roots
        // are assigned to the DOFs arbitrarily), so the mean is taken over the whole cluster.
        let twins: Vec<_> = ctrl
            .iter()
            .filter(|o| {
                o.kind == m.kind && o.designed_re == m.designed_re && o.designed_im == m.designed_im
            })
            .collect();
        if twins.len() >= 2 {
            assert!(m.error < 1e-6, "{}: {:?}", a.controller, m);
            let mean_re: f64 = twins.iter().map(|o| o.re).sum::<f64>() / twins.len() as f64;
            assert!(
                (mean_re - m.designed_re).abs() < 1e-8,
                "{}: mean {mean_re} of {} vs {:?}",
                a.controller,
                twins.len(),
                m
            );
        } else {
            assert!(m.error < 1e-8, "{}: {:?}", a.controller, m);
        }
    }
    assert!(a.pass, "{:?}", a.failures);
}

const POINTS: [&str; 5] = [
    "",
    "z=2,theta=0.05,d_heave=5",
    "z=1,theta=-0.1,d_pitch=-3,d_heave=0",
    "z=8,theta=0.15,d_heave=-10,d_surge=3,n_p=20",
    "theta=0,d_heave=0,d_pitch=0,n_p=6",
];

#[test]
fn fl_and_alpha_ude_linearize_to_the_designed_poles() {
    let model = testbed();
    let sc = paper();
    for at in POINTS {
        for name in ["fl", "alpha_ude"] {
            let a = analyse_at(model.as_ref(), &sc, name, at);
            assert_designed(&a);
            // The designed spectrum by hand: heave s² + 2.5 s + 1 → −0.5, −2; pitch
            // s² + 2 s + 1 → −1 (double); α-UDE −1/2.5 per axis.
            let mut d: Vec<f64> = a
                .modes
                .iter()
                .filter(|m| m.kind.is_controlled())
                .map(|m| m.designed_re)
                .collect();
            d.sort_by(f64::total_cmp);
            let want: Vec<f64> = if name == "fl" {
                vec![-2.0, -1.0, -1.0, -0.5]
            } else {
                vec![-2.0, -1.0, -1.0, -0.5, -0.4, -0.4]
            };
            assert_eq!(d.len(), want.len());
            for (x, y) in d.iter().zip(&want) {
                assert!((x - y).abs() < 1e-15, "{d:?}");
            }
            assert!((a.controlled_abscissa - if name == "fl" { -0.5 } else { -0.4 }).abs() < 1e-8);
            // Every judged mode: the slowest is the uncontrolled surge mode.
            let surge = a
                .modes
                .iter()
                .find(|m| m.kind == ModeKind::Uncontrolled)
                .unwrap()
                .re;
            assert_eq!(a.spectral_abscissa, surge);
            // One free integrator (x), one uncontrolled surge mode.
            let fi: Vec<_> = a
                .modes
                .iter()
                .filter(|m| m.kind == ModeKind::FreeIntegrator)
                .collect();
            assert_eq!(fi.len(), 1);
            assert_eq!(fi[0].dof, "x");
            assert!(fi[0].re.abs() < 1e-12 && fi[0].im.abs() < 1e-12);
            let su: Vec<_> = a
                .modes
                .iter()
                .filter(|m| m.kind == ModeKind::Uncontrolled)
                .collect();
            assert_eq!(su.len(), 1);
            assert!(su[0].re < 0.0 && su[0].error < 1e-8, "{:?}", su[0]);
        }
    }
}

#[test]
fn exact_jacobian_equals_central_differences() {
    let model = testbed();
    let sc = paper();
    for name in ["fl", "alpha_ude"] {
        let c = sc.controllers.iter().find(|c| c.name == name).unwrap();
        let cl = ClosedLoop::new(
            model.as_ref(),
            model.as_ref(),
            &sc,
            c,
            op(model.as_ref(), &sc, "z=2,theta=0.05"),
        )
        .unwrap();
        let trim = cl.trim().unwrap();
        // At the trim and at a state off it (moving, pitched, controller states non-zero).
        let mut off = trim.state.clone();
        let bumps = [0.3, 0.2, 0.07, 0.1, -0.05, 0.03, 0.02, -0.01];
        for (o, b) in off.iter_mut().zip(bumps) {
            *o += b;
        }
        for y in [trim.state.clone(), off] {
            let mut warm = trim.speeds.clone();
            let (_, a) = cl.jacobian(&y, &mut warm).unwrap();
            let ny = y.len();
            for j in 0..ny {
                let h = 1e-6 * (1.0 + y[j].abs());
                let (mut yp, mut ym) = (y.clone(), y.clone());
                yp[j] += h;
                ym[j] -= h;
                let fp = cl.residual(&yp, &mut warm.clone()).unwrap();
                let fm = cl.residual(&ym, &mut warm.clone()).unwrap();
                for i in 0..ny {
                    let fd = (fp[i] - fm[i]) / (2.0 * h);
                    let scale = a.column(j).amax().max(a.row(i).amax()).max(1e-3);
                    assert!(
                        (a[(i, j)] - fd).abs() <= 1e-5 * scale,
                        "{name}: A[{i},{j}] = {} vs FD {fd}",
                        a[(i, j)]
                    );
                }
            }
        }
    }
}

#[test]
fn exact_discrete_jacobian_equals_central_differences() {
    let model = testbed();
    let sc = verify::scenario::load(&root("scenarios/stability/alpha_ude_variants.toml")).unwrap();
    for c in &sc.controllers {
        let cl = ClosedLoop::new(
            model.as_ref(),
            model.as_ref(),
            &sc,
            c,
            op(model.as_ref(), &sc, ""),
        )
        .unwrap();
        let trim = cl.trim().unwrap();
        let mut y = cl.discrete_state(&trim);
        for (k, v) in y.iter_mut().enumerate() {
            *v += 0.01 * ((k as f64) * 0.7).sin();
        }
        let mut warm = trim.speeds.clone();
        let (_, phi) = cl.step_jacobian(&y, &mut warm).unwrap();
        for j in 0..y.len() {
            let h = 1e-6 * (1.0 + y[j].abs());
            let (mut yp, mut ym) = (y.clone(), y.clone());
            yp[j] += h;
            ym[j] -= h;
            let fp = cl.step(&yp, &mut warm.clone()).unwrap();
            let fm = cl.step(&ym, &mut warm.clone()).unwrap();
            for i in 0..y.len() {
                let fd = (fp[i] - fm[i]) / (2.0 * h);
                assert!(
                    (phi[(i, j)] - fd).abs() <= 1e-5 * (1.0 + phi[(i, j)].abs()),
                    "{}: Φ[{i},{j}] = {} vs {fd}",
                    c.name,
                    phi[(i, j)]
                );
            }
        }
    }
}

/// Is `p` one of a cluster of eigenvalues of `e` closer than 1e-6 to each other?
fn repeated(e: &[(f64, f64)], p: &(f64, f64)) -> bool {
    e.iter()
        .filter(|q| (q.0 - p.0).hypot(q.1 - p.1) < 1e-6)
        .count()
        > 1
}

#[test]
fn nalgebra_and_faer_eigenvalues_agree() {
    let model = testbed();
    let sc = paper();
    for at in POINTS {
        for name in ["fl", "alpha_ude"] {
            let a = analyse_at(model.as_ref(), &sc, name, at);
            let e1 = eigenvalues(&a.a).unwrap();
            let e2 = eigenvalues_faer(&a.a).unwrap();
            assert_eq!(e1.len(), e2.len());
            // Pair each nalgebra eigenvalue with the nearest unused faer one.
            let mut used = vec![false; e2.len()];
            for p in &e1 {
                let (k, d) = e2
                    .iter()
                    .enumerate()
                    .filter(|(k, _)| !used[*k])
                    .map(|(k, q)| (k, (p.0 - q.0).hypot(p.1 - q.1)))
                    .min_by(|a, b| a.1.total_cmp(&b.1))
                    .unwrap();
                used[k] = true;
                // Simple eigenvalues agree to 1e-9. A repeated eigenvalue (the defective double
                // pitch pole at −1; the α-UDE's two filter poles at −1/τ_d = −0.4, coupled
                // through the vehicle) is only determined to O(√ε) by either library: there
                // the cluster's sum, which is well conditioned, is compared instead.
                if !repeated(&e1, p) {
                    assert!(d < 1e-9, "{name} at `{at}`: {p:?} vs {:?}", e2[k]);
                }
            }
            for p in e1.iter().filter(|p| repeated(&e1, p)) {
                let near = |e: &[(f64, f64)]| -> f64 {
                    e.iter()
                        .filter(|q| (q.0 - p.0).hypot(q.1 - p.1) < 1e-6)
                        .map(|q| q.0)
                        .sum()
                };
                let (s1, s2) = (near(&e1), near(&e2));
                assert!(
                    (s1 - s2).abs() < 1e-9,
                    "{name} at `{at}`: repeated-eigenvalue cluster sums {s1} vs {s2}"
                );
            }
        }
    }
}

#[test]
fn trim_satisfies_the_hand_derived_surge_balance_and_surge_eigenvalue() {
    // α-UDE trims at η_C = η_d exactly; at θ = 0, w = q = 0 the surge row of Eq. 3 reads
    // T_p(n_p, V_a = u) + X_u u + X_|u|u |u| u + d_x = 0 (C(ν)ν and g vanish), and the surge
    // mode is λ = (∂T_p/∂V_a + X_u + 2 X_|u|u |u|)/(m − X_u̇) (Table II).
    let model = testbed();
    let sc = paper();
    for (at, dx) in [("", 0.0), ("n_p=20", 0.0), ("n_p=8,d_surge=1.5", 1.5)] {
        let a = analyse_at(model.as_ref(), &sc, "alpha_ude", at);
        let s = &a.trim.state;
        assert!(
            (s[1] - 5.0).abs() < 1e-9 && s[2].abs() < 1e-9,
            "η_C = η_d: {s:?}"
        );
        assert!(s[4].abs() < 1e-9 && s[5].abs() < 1e-9);
        let u = s[3];
        let n_p = a.trim.speeds[0];
        let (x_u, x_uu, m, x_udot) = (-0.230, -8.070, 80.100, -4.018);
        let bal = model.thrust(0, n_p, u) + x_u * u + x_uu * u.abs() * u + dx;
        assert!(bal.abs() < 1e-9, "surge balance {bal} at u = {u}");
        let (_, dtdva) = model.dthrust(0, n_p, u);
        let lam = (dtdva + x_u + 2.0 * x_uu * u.abs()) / (m - x_udot);
        let su = a
            .modes
            .iter()
            .find(|m| m.kind == ModeKind::Uncontrolled)
            .unwrap();
        assert!(
            (su.re - lam).abs() < 1e-9 && su.im.abs() < 1e-12,
            "surge mode {} vs hand {lam}",
            su.re
        );
        // ẋ at the trim is the surge speed (θ = 0).
        assert!((a.trim.derivative[0] - u).abs() < 1e-12);
    }
}

#[test]
fn trim_agrees_with_the_independent_reference_model() {
    // The same FL loop on the hand-written reference testbed (finite-difference Jacobians):
    // same steady motion.
    let model = testbed();
    let reference = ReferenceTestbed::paper();
    let sc = paper();
    let c = sc.controllers.iter().find(|c| c.name == "fl").unwrap();
    let o = op(model.as_ref(), &sc, "");
    let t1 = ClosedLoop::new(model.as_ref(), model.as_ref(), &sc, c, o.clone())
        .unwrap()
        .trim()
        .unwrap();
    let t2 = ClosedLoop::new(&reference, &reference, &sc, c, o)
        .unwrap()
        .trim()
        .unwrap();
    for (a, b) in t1.state.iter().zip(&t2.state) {
        assert!((a - b).abs() < 1e-6, "{:?} vs {:?}", t1.state, t2.state);
    }
    // FL's steady offsets: η̃ = −d_acc/k_p (Eq. 17 with a constant disturbance); pitch:
    // θ moves until the restoring and damping moments balance d_θ, so only check the sign of
    // the depth offset: the heave disturbance (+z, down) pushes the vehicle deeper than z_d.
    assert!(t1.state[1] > 5.0);
}

#[test]
fn discrete_controlled_eigenvalues_are_within_dt_squared_of_exp_lambda_dt() {
    let model = testbed();
    let mut errs = Vec::new();
    for dt in [0.02, 0.01] {
        let mut sc = paper();
        sc.step = dt;
        let mut per_ctrl = Vec::new();
        for name in ["fl", "alpha_ude"] {
            let a = analyse_at(model.as_ref(), &sc, name, "z=2,theta=0.05");
            let d = a.discrete.as_ref().expect("discrete view");
            assert!(d.stable);
            let mut simple = 0.0_f64;
            let mut pair = Vec::new();
            for m in d.modes.iter().filter(|m| m.kind.is_controlled()) {
                if m.dof == "pitch" && m.kind == ModeKind::Designed {
                    pair.push(m.re);
                } else {
                    simple = simple.max(m.error);
                }
            }
            // max |λ|² dt²: |z − e^{λdt}| ≤ λ² dt² for the simple modes (ZOH + Euler ξ: the
            // one-step map is I + dt A + O(dt²)).
            assert!(simple <= 4.0 * dt * dt, "{name}, dt = {dt}: {simple}");
            let mean = (pair[0] + pair[1]) / 2.0;
            let e = (mean - (-dt).exp()).abs();
            assert!(
                e <= 4.0 * dt * dt,
                "{name}, dt = {dt}: double-pole mean error {e}"
            );
            per_ctrl.push(simple);
        }
        errs.push(per_ctrl);
    }
    // Second order: halving dt divides the error by about 4.
    for k in 0..2 {
        let ratio = errs[0][k] / errs[1][k];
        assert!((3.0..5.0).contains(&ratio), "error ratio {ratio}");
    }
}

#[test]
fn alpha_ude_realisations() {
    // Exact and previous-step (its dt → 0 limit in continuous time) reproduce Eq. 25–26; the
    // filtered accelerometer matches the design-level poles of its dirty-derivative loop.
    let model = testbed();
    let sc = verify::scenario::load(&root("scenarios/stability/alpha_ude_variants.toml")).unwrap();
    for name in ["exact", "previous_step", "filtered"] {
        let a = analyse_at(model.as_ref(), &sc, name, "");
        assert_designed(&a);
        assert!(a.discrete.as_ref().unwrap().stable);
    }
    let f = analyse_at(model.as_ref(), &sc, "filtered", "");
    assert_eq!(f.modes.len(), 6 + 4);
    // With τ_f → 0 the filtered poles approach the ideal ones; at τ_f = 0.05 s they are off by
    // a few percent, so they are not the ideal design.
    let heave_fast = f
        .modes
        .iter()
        .filter(|m| m.dof == "heave" && m.kind == ModeKind::Designed)
        .map(|m| m.re)
        .fold(0.0, f64::min);
    assert!(
        (heave_fast + 2.0).abs() > 1e-3 && (heave_fast + 2.0).abs() < 0.1,
        "{heave_fast}"
    );
    // The previous-step memory adds one discrete mode per axis at z ≈ 0 (a one-step delay).
    let p = analyse_at(model.as_ref(), &sc, "previous_step", "");
    let d = p.discrete.unwrap();
    assert_eq!(d.modes.len(), 8 + 2);
    for m in d.modes.iter().filter(|m| m.dof.starts_with("memory_")) {
        assert!(m.abs < 0.5, "{m:?}");
    }
}

#[test]
fn per_stage_one_step_map_is_the_rk4_polynomial_of_a() {
    // With the controller evaluated at every stage, the sampled loop is RK4 of F. F does not
    // depend on the free x, so every stage Jacobian is A and ∂Φ/∂X = I + hA + (hA)²/2 +
    // (hA)³/6 + (hA)⁴/24 exactly (chain rule through the stages).
    let model = testbed();
    let mut sc = paper();
    sc.evaluation = verify::scenario::Evaluation::PerStage;
    for name in ["fl", "alpha_ude"] {
        let a = analyse_at(model.as_ref(), &sc, name, "z=3,theta=-0.05");
        let d = a.discrete.as_ref().unwrap();
        let n = a.a.nrows();
        let ha = &a.a * d.dt;
        let mut p = nalgebra::DMatrix::<f64>::identity(n, n);
        let mut term = nalgebra::DMatrix::<f64>::identity(n, n);
        for k in 1..=4 {
            term = &term * &ha / k as f64;
            p += &term;
        }
        let diff = (&d.jacobian - &p).amax();
        assert!(diff < 1e-12, "{name}: |Φ' − RK4(A)| = {diff}");
        // Hence z = 1 + hλ + … + (hλ)⁴/24 per mode: stable and within O(dt⁵) of exp(λ dt).
        for m in d
            .modes
            .iter()
            .filter(|m| m.kind == ModeKind::Designed && m.dof == "heave")
        {
            assert!(m.error < 1e-9, "{m:?}");
        }
    }
}

#[test]
fn bluerov2_six_dof_loop_has_the_designed_poles_and_three_free_integrators() {
    let model = verify::load_model(&root("specs/bluerov2_heavy.toml"), None).unwrap();
    let sc = verify::scenario::load(&root("scenarios/stability/bluerov2_hold.toml")).unwrap();
    for name in ["fl", "ude"] {
        let a = analyse_at(model.as_ref(), &sc, name, "");
        assert_designed(&a);
        let fi: Vec<&str> = a
            .modes
            .iter()
            .filter(|m| m.kind == ModeKind::FreeIntegrator)
            .map(|m| m.dof.as_str())
            .collect();
        assert_eq!(fi, ["x", "y", "psi"]);
        let unc = a
            .modes
            .iter()
            .filter(|m| m.kind == ModeKind::Uncontrolled)
            .count();
        assert_eq!(unc, 3);
        assert!(a
            .modes
            .iter()
            .filter(|m| m.kind == ModeKind::Uncontrolled)
            .all(|m| m.re < 0.0 && m.error < 1e-8));
    }
}
