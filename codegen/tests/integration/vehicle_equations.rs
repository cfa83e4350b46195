//! The assembled vehicle equations, checked through the interpreter against independently
//! computed values: hand-derived Table II numbers, finite differences, and the defining
//! identities of M⁻¹ and of the feedback-linearization terms.

use codegen::{Interpreter, Plant};
use std::path::PathBuf;

fn spec(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../specs")
        .join(name)
}

fn testbed() -> model_spec::Model {
    model_spec::load(&spec("testbed_auv.toml")).expect("testbed spec loads")
}

/// A deterministic pseudo-random sequence (xorshift), to avoid a dev-dependency.
struct Rng(u64);
impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

fn random_state(rng: &mut Rng, nd: usize) -> Vec<f64> {
    let mut x = Vec::new();
    for _ in 0..nd {
        x.push(rng.uniform(-1.0, 1.0));
    }
    for _ in 0..nd {
        x.push(rng.uniform(-1.5, 1.5));
    }
    x
}

#[test]
fn mass_matrix_is_table_ii_and_inverse_inverts() {
    let it = Interpreter::new(&testbed()).unwrap();
    let mut m = [0.0; 9];
    let mut mi = [0.0; 9];
    it.mass_matrix(&mut m);
    it.mass_matrix_inv(&mut mi);
    // Hand values from Table II: M11 = m − X_udot, M13 = m z_g, M22 = m − Z_wdot,
    // M23 = −m x_g − Z_qdot, M33 = I_yy − M_qdot.
    let want = [
        84.118, 0.0, 2.0025, 0.0, 169.268, -0.24, 2.0025, -0.24, 31.57,
    ];
    for (a, b) in m.iter().zip(want) {
        assert!((a - b).abs() < 1e-12, "{a} vs {b}");
    }
    for i in 0..3 {
        for j in 0..3 {
            let p: f64 = (0..3).map(|k| m[i * 3 + k] * mi[k * 3 + j]).sum();
            assert!((p - if i == j { 1.0 } else { 0.0 }).abs() < 1e-14);
        }
    }
}

/// Central differences of `f` at `x` along coordinate `j`.
fn fd(f: &dyn Fn(&[f64]) -> Vec<f64>, x: &[f64], j: usize) -> Vec<f64> {
    let h = 1e-6 * (1.0 + x[j].abs());
    let mut xp = x.to_vec();
    let mut xm = x.to_vec();
    xp[j] += h;
    xm[j] -= h;
    let (a, b) = (f(&xp), f(&xm));
    a.iter().zip(b).map(|(a, b)| (a - b) / (2.0 * h)).collect()
}

fn check_jacobians(model: &model_spec::Model, seed: u64) {
    let it = Interpreter::new(model).unwrap();
    let nd = model.n_dof();
    let ns = 2 * nd;
    let nt = model.thrusters.len();
    let mut rng = Rng(seed);
    for _ in 0..20 {
        let x = random_state(&mut rng, nd);
        let n: Vec<f64> = (0..nt).map(|_| rng.uniform(-40.0, 40.0)).collect();
        let tau: Vec<f64> = (0..nd).map(|_| rng.uniform(-50.0, 50.0)).collect();
        // ∂f/∂x and ∂f/∂n
        let mut jx = vec![0.0; ns * ns];
        let mut jn = vec![0.0; ns * nt];
        it.dfdx(&x, &n, &mut jx);
        it.dfdn(&x, &n, &mut jn);
        let f_x = |xx: &[f64]| {
            let mut o = vec![0.0; ns];
            it.xdot(xx, &n, &mut o);
            o
        };
        let f_n = |nn: &[f64]| {
            let mut o = vec![0.0; ns];
            it.xdot(&x, nn, &mut o);
            o
        };
        for j in 0..ns {
            let col = fd(&f_x, &x, j);
            for i in 0..ns {
                let (a, b) = (jx[i * ns + j], col[i]);
                assert!(
                    (a - b).abs() <= 1e-5 * (1.0 + b.abs()),
                    "dfdx[{i}][{j}] {a} vs fd {b}"
                );
            }
        }
        for k in 0..nt {
            let col = fd(&f_n, &n, k);
            for i in 0..ns {
                let (a, b) = (jn[i * nt + k], col[i]);
                assert!(
                    (a - b).abs() <= 1e-5 * (1.0 + b.abs()),
                    "dfdn[{i}][{k}] {a} vs fd {b}"
                );
            }
        }
        // ∂f_τ/∂x, ∂f_τ/∂τ
        let mut jtx = vec![0.0; ns * ns];
        let mut jtt = vec![0.0; ns * nd];
        it.dftau_dx(&x, &tau, &mut jtx);
        it.dftau_dtau(&x, &tau, &mut jtt);
        let ft_x = |xx: &[f64]| {
            let mut o = vec![0.0; ns];
            it.xdot_tau(xx, &tau, &mut o);
            o
        };
        let ft_t = |tt: &[f64]| {
            let mut o = vec![0.0; ns];
            it.xdot_tau(&x, tt, &mut o);
            o
        };
        for j in 0..ns {
            let col = fd(&ft_x, &x, j);
            for i in 0..ns {
                assert!((jtx[i * ns + j] - col[i]).abs() <= 1e-5 * (1.0 + col[i].abs()));
            }
        }
        for j in 0..nd {
            let col = fd(&ft_t, &tau, j);
            for i in 0..ns {
                assert!((jtt[i * nd + j] - col[i]).abs() <= 1e-7 * (1.0 + col[i].abs()));
            }
        }
        // ∂M_θ/∂x and ∂Λ/∂x
        let mut dm = vec![0.0; nd * nd * ns];
        let mut dl = vec![0.0; nd * ns];
        it.fl_terms_jacobian(&x, &mut dm, &mut dl);
        let fl = |xx: &[f64]| {
            let mut m = vec![0.0; nd * nd];
            let mut l = vec![0.0; nd];
            it.fl_terms(xx, &mut m, &mut l);
            m.extend(l);
            m
        };
        for j in 0..ns {
            let col = fd(&fl, &x, j);
            for r in 0..nd * nd {
                assert!((dm[r * ns + j] - col[r]).abs() <= 1e-5 * (1.0 + col[r].abs()));
            }
            for r in 0..nd {
                let b = col[nd * nd + r];
                assert!(
                    (dl[r * ns + j] - b).abs() <= 1e-5 * (1.0 + b.abs()),
                    "dLambda {r},{j}"
                );
            }
        }
    }
}

#[test]
fn testbed_jacobians_match_finite_differences() {
    check_jacobians(&testbed(), 7);
}

#[test]
fn bluerov2_jacobians_match_finite_differences() {
    let Ok(m) = model_spec::load(&spec("bluerov2_heavy.toml")) else {
        panic!("bluerov2_heavy.toml must load");
    };
    check_jacobians(&m, 11);
}

/// τ = Λ + M_θ a must give η̈ = a for the nominal model. η̈ = d/dt(J(η)ν) = (∂η̇/∂x) ẋ,
/// with ∂η̇/∂x the first nd rows of ∂f_τ/∂x.
fn check_feedback_linearization(model: &model_spec::Model, seed: u64) {
    let it = Interpreter::new(model).unwrap();
    let nd = model.n_dof();
    let ns = 2 * nd;
    let mut rng = Rng(seed);
    for _ in 0..50 {
        let x = random_state(&mut rng, nd);
        let a: Vec<f64> = (0..nd).map(|_| rng.uniform(-2.0, 2.0)).collect();
        let mut mt = vec![0.0; nd * nd];
        let mut l = vec![0.0; nd];
        it.fl_terms(&x, &mut mt, &mut l);
        let tau: Vec<f64> = (0..nd)
            .map(|i| l[i] + (0..nd).map(|j| mt[i * nd + j] * a[j]).sum::<f64>())
            .collect();
        let mut xd = vec![0.0; ns];
        let mut j = vec![0.0; ns * ns];
        it.xdot_tau(&x, &tau, &mut xd);
        it.dftau_dx(&x, &tau, &mut j);
        for i in 0..nd {
            let eta_ddot: f64 = (0..ns).map(|k| j[i * ns + k] * xd[k]).sum();
            assert!(
                (eta_ddot - a[i]).abs() < 1e-9,
                "eta_ddot[{i}] = {eta_ddot}, a = {}",
                a[i]
            );
        }
    }
}

#[test]
fn testbed_feedback_linearization_gives_commanded_acceleration() {
    check_feedback_linearization(&testbed(), 3);
}

#[test]
fn bluerov2_feedback_linearization_gives_commanded_acceleration() {
    let m = model_spec::load(&spec("bluerov2_heavy.toml")).expect("bluerov2 loads");
    check_feedback_linearization(&m, 5);
}

/// The paper's Eq. 5 omits exactly −Z_q̇ q² (surge) and +Z_q̇ u q (pitch) of Fossen's C_A.
#[test]
fn paper_eq5_option_differs_by_the_z_qdot_terms() {
    let full = testbed();
    let mut eq5 = full.clone();
    eq5.options.coriolis = model_spec::CoriolisModel::PaperEq5;
    let (a, b) = (
        Interpreter::new(&full).unwrap(),
        Interpreter::new(&eq5).unwrap(),
    );
    let mut m = [0.0; 9];
    a.mass_matrix(&mut m);
    let z_qdot = 0.24;
    let mut rng = Rng(9);
    for _ in 0..20 {
        let x = random_state(&mut rng, 3);
        let tau = [3.0, -7.0, 1.5];
        let (mut fa, mut fb) = ([0.0; 6], [0.0; 6]);
        a.xdot_tau(&x, &tau, &mut fa);
        b.xdot_tau(&x, &tau, &mut fb);
        let (u, q) = (x[3], x[5]);
        // M (ν̇_full − ν̇_eq5) = −(C_full ν − C_eq5 ν) = −[−Z_q̇ q², 0, Z_q̇ u q]
        let want = [z_qdot * q * q, 0.0, -z_qdot * u * q];
        for i in 0..3 {
            let got: f64 = (0..3).map(|k| m[i * 3 + k] * (fa[3 + k] - fb[3 + k])).sum();
            assert!(
                (got - want[i]).abs() < 1e-12,
                "row {i}: {got} vs {}",
                want[i]
            );
        }
    }
}

/// Eq. 8 from the generalized force of each thruster, and the inflow of Eq. 13 as corrected.
#[test]
fn inflow_matches_eq13_corrected() {
    let it = Interpreter::new(&testbed()).unwrap();
    let x = [0.0, 0.0, 0.1, 0.7, -0.3, 0.2];
    let mut va = [0.0; 3];
    it.inflow(&x, &mut va);
    let (u, w, q) = (0.7, -0.3, 0.2);
    let want = [u, -w + 0.585 * q, -w - 0.585 * q];
    for k in 0..3 {
        assert!((va[k] - want[k]).abs() < 1e-15);
    }
}

/// Thrust at bollard pull equals K_T0 ρ n² D⁴ from the propeller file's C_T*(0).
#[test]
fn bollard_thrust_matches_kt0() {
    let m = testbed();
    let it = Interpreter::new(&m).unwrap();
    let kt0 = m.thrusters[1].four_quadrant().unwrap().propeller.kt0();
    for n in [5.0, 12.5, 40.0] {
        let [t, _, dtdn, _] = it.thruster(1, n, 0.0);
        let want = kt0 * 1025.0 * n * n * 0.073f64.powi(4);
        assert!((t - want).abs() < 1e-10 * want.abs());
        assert!((dtdn - 2.0 * want / n).abs() < 1e-9 * want.abs());
    }
    // At n = V_a = 0 the thrust and its derivatives are 0, not NaN.
    let z = it.thruster(1, 0.0, 0.0);
    assert!(z.iter().all(|v| v.is_finite()), "{z:?}");
    assert_eq!(z[0], 0.0);
}

#[test]
fn unclosed_dof_set_is_refused() {
    let mut m = testbed();
    m.dofs = vec![model_spec::Dof::Surge, model_spec::Dof::Yaw];
    m.rigid_body.inertia[2][2] = 5.0;
    let err = codegen::vehicle::assemble(&m)
        .err()
        .expect("surge+yaw without sway is refused");
    assert!(err.to_string().contains("not closed"), "{err}");
}

/// η̈ = P τ + p₀ equals the time derivative of η̇ = J(η)ν along the motion (central
/// differences in time), and the Jacobians of (P, p₀) equal finite differences.
fn check_accel_map(model: &model_spec::Model, seed: u64) {
    let it = Interpreter::new(model).unwrap();
    let nd = model.n_dof();
    let ns = 2 * nd;
    let mut rng = Rng(seed);
    for _ in 0..20 {
        let x = random_state(&mut rng, nd);
        let tau: Vec<f64> = (0..nd).map(|_| rng.uniform(-30.0, 30.0)).collect();
        let mut p = vec![0.0; nd * nd];
        let mut p0 = vec![0.0; nd];
        it.accel_map(&x, &mut p, &mut p0);
        let mut xd = vec![0.0; ns];
        it.xdot_tau(&x, &tau, &mut xd);
        let h = 1e-6;
        let eta_dot = |s: f64| {
            let xs: Vec<f64> = x.iter().zip(&xd).map(|(a, b)| a + s * b).collect();
            let mut o = vec![0.0; ns];
            it.xdot_tau(&xs, &tau, &mut o);
            o.truncate(nd);
            o
        };
        let (a, b) = (eta_dot(h), eta_dot(-h));
        for i in 0..nd {
            let fd = (a[i] - b[i]) / (2.0 * h);
            let map = p0[i] + (0..nd).map(|j| p[i * nd + j] * tau[j]).sum::<f64>();
            assert!(
                (map - fd).abs() < 1e-6 * (1.0 + fd.abs()),
                "eta_ddot[{i}] {map} vs {fd}"
            );
        }
        let mut dp = vec![0.0; nd * nd * ns];
        let mut dp0 = vec![0.0; nd * ns];
        it.accel_map_jacobian(&x, &mut dp, &mut dp0);
        let f = |xx: &[f64]| {
            let mut p = vec![0.0; nd * nd];
            let mut p0 = vec![0.0; nd];
            it.accel_map(xx, &mut p, &mut p0);
            p.extend(p0);
            p
        };
        for j in 0..ns {
            let col = fd(&f, &x, j);
            for r in 0..nd * nd {
                assert!((dp[r * ns + j] - col[r]).abs() <= 1e-5 * (1.0 + col[r].abs()));
            }
            for r in 0..nd {
                let c = col[nd * nd + r];
                assert!(
                    (dp0[r * ns + j] - c).abs() <= 1e-5 * (1.0 + c.abs()),
                    "dp0 {r},{j}"
                );
            }
        }
    }
}

#[test]
fn testbed_accel_map_is_the_time_derivative_of_eta_dot() {
    check_accel_map(&testbed(), 21);
}

#[test]
fn bluerov2_accel_map_is_the_time_derivative_of_eta_dot() {
    check_accel_map(&model_spec::load(&spec("bluerov2_heavy.toml")).unwrap(), 22);
}

/// The derivatives of the four-quadrant thrust share one dC*/dβ (the declared chain rule
/// through β): T, ∂T/∂n and ∂T/∂V_a together cost less than twice T alone after sharing
/// (differentiating the series' recurrences per variable cost more than four times),
/// and xdot's Jacobian ∂f/∂x less than three times xdot.
#[test]
fn thrust_derivatives_share_the_harmonics() {
    let sys = codegen::vehicle::assemble(&testbed()).unwrap();
    let total = |ids: &[codegen::Id]| {
        let c = codegen::dag_counts(&sys.graph, ids);
        c.add + c.mul + c.div + c.transcendental + c.other
    };
    for t in &sys.thrusters {
        let alone = total(&[t.thrust]);
        let fused = total(&[t.thrust, t.dthrust_dn, t.dthrust_dva]);
        assert!(fused < 2 * alone, "T {alone} ops, T with ∂T {fused} ops");
    }
    let xdot = total(&sys.xdot);
    let dfdx: Vec<_> = sys.dfdx.iter().flatten().copied().collect();
    let jac = total(&dfdx);
    assert!(jac < 3 * xdot, "xdot {xdot} ops, dfdx {jac} ops");
}
