//! The QP allocator against closed forms, KKT conditions and an exhaustive active-set solve.
//!
//! Problem (see `verify::allocation`): min ½TᵀWT + ½sᵀQs s.t. BT + s = τ, T_min ≤ T ≤ T_max.
//! Eliminating s = τ − BT gives f(T) = ½TᵀWT + ½(τ − BT)ᵀQ(τ − BT), whose unconstrained
//! minimiser solves (W + BᵀQB) T = BᵀQτ. With multipliers μ_u, μ_l ≥ 0 of the bound rows, the
//! KKT conditions are: g := BᵀQs − WT = μ_u − μ_l (stationarity), T_min ≤ T ≤ T_max (primal
//! feasibility), μ_u (T_max − T) = μ_l (T − T_min) = 0 (complementary slackness), μ ≥ 0 (dual
//! sign); i.e. g_k > 0 only at T_max, g_k < 0 only at T_min, g_k = 0 in between.

// Index loops over several parallel per-DOF / per-thruster arrays read clearer than zips.
#![allow(clippy::needless_range_loop, clippy::type_complexity)]

use nalgebra::{DMatrix, DVector};
use verify::allocation::{
    AllocError, AllocStatus, Allocator, QpSettings, Saturation, ThrusterRole,
    DEFAULT_SLACK_WEIGHT_RATIO,
};

/// SplitMix64: a small seeded generator, so the random problems are reproducible.
struct Rng(u64);
impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }
}

struct Problem {
    nd: usize,
    nt: usize,
    b: Vec<f64>,
    w: Vec<f64>,
    q: Vec<f64>,
    limits: Vec<(f64, f64)>,
    tau: Vec<f64>,
}

impl Problem {
    fn random(rng: &mut Rng, nd: usize, nt: usize, q_ratio: f64, bound: f64, demand: f64) -> Self {
        let b = (0..nd * nt).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let w = (0..nt).map(|_| rng.uniform(0.5, 2.0)).collect();
        let q = (0..nd).map(|_| q_ratio * rng.uniform(0.5, 2.0)).collect();
        let limits = (0..nt)
            .map(|_| {
                (
                    -rng.uniform(0.1, 1.0) * bound,
                    rng.uniform(0.1, 1.0) * bound,
                )
            })
            .collect();
        let tau = (0..nd).map(|_| rng.uniform(-demand, demand)).collect();
        Problem {
            nd,
            nt,
            b,
            w,
            q,
            limits,
            tau,
        }
    }
    fn bmat(&self) -> DMatrix<f64> {
        DMatrix::from_row_slice(self.nd, self.nt, &self.b)
    }
    fn roles(&self) -> Vec<ThrusterRole> {
        self.w
            .iter()
            .map(|&w| ThrusterRole::Free {
                weight: w,
                bounded: true,
            })
            .collect()
    }
    fn allocator(&self) -> Allocator {
        Allocator::new(
            &self.b,
            self.nd,
            &self.roles(),
            &self.q,
            QpSettings::default(),
        )
        .unwrap()
    }
    /// Unconstrained minimiser (W + BᵀQB)⁻¹BᵀQτ over the columns `cols`, for demand `tau`.
    /// With at least as many columns as rows it is evaluated in the equivalent range-space
    /// form W⁻¹Bᵀ(BW⁻¹Bᵀ + Q⁻¹)⁻¹τ (push-through identity), which stays well conditioned
    /// when Q ≫ W; otherwise directly.
    fn closed_form(&self, cols: &[usize], tau: &DVector<f64>) -> DVector<f64> {
        let b = self.bmat().select_columns(cols);
        let winv = DMatrix::from_diagonal(&DVector::from_iterator(
            cols.len(),
            cols.iter().map(|&k| 1.0 / self.w[k]),
        ));
        let q = DMatrix::from_diagonal(&DVector::from_row_slice(&self.q));
        if cols.len() >= self.nd {
            let qinv = DMatrix::from_diagonal(&DVector::from_iterator(
                self.nd,
                self.q.iter().map(|v| 1.0 / v),
            ));
            let m = &b * &winv * b.transpose() + qinv;
            let y = m.cholesky().unwrap().solve(tau);
            &winv * b.transpose() * y
        } else {
            let h = winv.try_inverse().unwrap() + b.transpose() * &q * &b;
            let rhs = b.transpose() * &q * tau;
            h.cholesky().unwrap().solve(&rhs)
        }
    }
    fn objective(&self, t: &[f64]) -> f64 {
        let tv = DVector::from_row_slice(t);
        let s = DVector::from_row_slice(&self.tau) - self.bmat() * &tv;
        0.5 * (0..self.nt).map(|k| self.w[k] * t[k] * t[k]).sum::<f64>()
            + 0.5 * (0..self.nd).map(|i| self.q[i] * s[i] * s[i]).sum::<f64>()
    }
}

fn rel_err(a: &[f64], b: &[f64]) -> f64 {
    let num: f64 = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt();
    let den: f64 = b.iter().map(|y| y * y).sum::<f64>().sqrt();
    num / den.max(1e-300)
}

#[test]
fn unconstrained_solution_equals_closed_form() {
    let mut rng = Rng(1);
    for (case, &(nd, nt)) in [(3, 5), (6, 8), (2, 2), (3, 3), (4, 7)]
        .iter()
        .cycle()
        .take(50)
        .enumerate()
    {
        // Moderate Q (the slack is then clearly nonzero, so the formula is tested in full) for
        // half the cases, the default ratio for the rest.
        let ratio = if case % 2 == 0 {
            10.0
        } else {
            DEFAULT_SLACK_WEIGHT_RATIO
        };
        let p = Problem::random(&mut rng, nd, nt, ratio, 1e6, 10.0);
        let cols: Vec<usize> = (0..nt).collect();
        let expect = p.closed_form(&cols, &DVector::from_row_slice(&p.tau));
        let a = p
            .allocator()
            .solve(&p.tau, &p.limits, &vec![0.0; nt])
            .unwrap();
        assert_eq!(a.status, AllocStatus::Solved);
        let e = rel_err(&a.thrusts, expect.as_slice());
        assert!(
            e < 1e-6,
            "case {case} ({nd}x{nt}, Q/W≈{ratio}): relative error {e:e}"
        );
        assert!(a.saturated.iter().all(|s| *s == Saturation::None));
        // τ_achieved + s = τ, and with the default ratio the demand is met to ~1e-8.
        for i in 0..nd {
            assert!((a.tau_achieved[i] + a.slack[i] - p.tau[i]).abs() < 1e-12);
        }
        if ratio == DEFAULT_SLACK_WEIGHT_RATIO {
            // s = τ − BT ~ (W/Q)/σ² relative: small against the demand.
            let tau_norm = p.tau.iter().map(|v| v.abs()).fold(0.0, f64::max);
            assert!(
                a.max_abs_slack() < 1e-3 * tau_norm,
                "case {case}: slack {:e}",
                a.max_abs_slack()
            );
        }
    }
}

#[test]
fn one_saturated_thruster_equals_reduced_closed_form() {
    let mut rng = Rng(2);
    let mut tested = 0;
    for case in 0..60 {
        let (nd, nt) = if case % 2 == 0 { (3, 5) } else { (6, 8) };
        let mut p = Problem::random(&mut rng, nd, nt, 100.0, 1e6, 10.0);
        let all: Vec<usize> = (0..nt).collect();
        let tau = DVector::from_row_slice(&p.tau);
        let t0 = p.closed_form(&all, &tau);
        // Clamp the largest thrust at half its unconstrained value.
        let k = t0.iamax();
        let bound = 0.5 * t0[k];
        if t0[k] > 0.0 {
            p.limits[k].1 = bound;
        } else {
            p.limits[k].0 = bound;
        }
        // Reduced problem: T_k = bound, the others from the closed form for τ − B_k bound.
        let others: Vec<usize> = (0..nt).filter(|&j| j != k).collect();
        let tau_r = &tau - p.bmat().column(k) * bound;
        let tr = p.closed_form(&others, &tau_r);
        let mut expect = vec![0.0; nt];
        expect[k] = bound;
        for (a, &j) in others.iter().enumerate() {
            expect[j] = tr[a];
        }
        let got = p
            .allocator()
            .solve(&p.tau, &p.limits, &vec![0.0; nt])
            .unwrap();
        let e = rel_err(&got.thrusts, &expect);
        assert!(e < 1e-6, "case {case}: relative error {e:e}");
        let want = if t0[k] > 0.0 {
            Saturation::Upper
        } else {
            Saturation::Lower
        };
        assert_eq!(got.saturated[k], want, "case {case}");
        tested += 1;
    }
    assert_eq!(tested, 60);
}

/// KKT check of one solution. Stationarity fixes g = BᵀQs − WT = μ_u − μ_l; with the dual
/// sign μ ≥ 0 and complementary slackness, g_k must be 0 for a thruster strictly inside its
/// limits, ≥ 0 at T_max and ≤ 0 at T_min. "At a limit" means within 1e-4·ΔT_k (the
/// saturation tolerance: with Q/W = 1e6 and an unattainable demand clarabel, at tolerance
/// 1e-8, leaves a thruster up to ~1e-5 N off a bound it should sit on). Returns the
/// worst violation v_k (|g_k| inside, the wrong-signed part of g_k at a limit) relative to
/// its tolerance 1e-5·G + A_k: G = the largest gradient term magnitude, and
/// A_k = Σ_i |B_ik| Q_i · 1e-8 N, the error that a 1e-8 N thrust error induces in the
/// multipliers derived through Qs (with Q ~ 1e6 it dominates: the thrusts themselves are
/// accurate to ~1e-9 N, see the brute-force comparison).
fn check_kkt(p: &Problem, t: &[f64], sat: &[Saturation], label: &str) -> f64 {
    let b = p.bmat();
    let tv = DVector::from_row_slice(t);
    let s = DVector::from_row_slice(&p.tau) - &b * &tv;
    let qs = DVector::from_iterator(p.nd, (0..p.nd).map(|i| p.q[i] * s[i]));
    let g = b.transpose() * &qs - DVector::from_iterator(p.nt, (0..p.nt).map(|k| p.w[k] * t[k]));
    let scale = (0..p.nt)
        .map(|k| (0..p.nd).map(|i| (b[(i, k)] * qs[i]).abs()).sum::<f64>() + (p.w[k] * t[k]).abs())
        .fold(1e-12, f64::max);
    let mut worst = 0.0f64;
    for k in 0..p.nt {
        let (lo, hi) = p.limits[k];
        let width = hi - lo;
        // Primal feasibility (exact: thrusts are clamped).
        assert!(
            t[k] >= lo && t[k] <= hi,
            "{label}: T[{k}] = {} outside [{lo}, {hi}]",
            t[k]
        );
        let at_hi = hi - t[k] <= 1e-4 * width;
        let at_lo = t[k] - lo <= 1e-4 * width;
        let v = match (at_lo, at_hi) {
            (false, false) => g[k].abs(),
            (false, true) => (-g[k]).max(0.0),
            (true, false) => g[k].max(0.0),
            (true, true) => 0.0,
        };
        let amp: f64 = (0..p.nd).map(|i| b[(i, k)].abs() * p.q[i]).sum::<f64>() * 1e-8;
        worst = worst.max(v / (1e-5 * scale + amp));
        // A clearly active bound is reported as saturation.
        if g[k] > 1e-2 * scale {
            assert_eq!(
                sat[k],
                Saturation::Upper,
                "{label}: thruster {k}, g = {:e}",
                g[k] / scale
            );
        } else if g[k] < -1e-2 * scale {
            assert_eq!(
                sat[k],
                Saturation::Lower,
                "{label}: thruster {k}, g = {:e}",
                g[k] / scale
            );
        }
    }
    worst
}

#[test]
fn kkt_conditions_hold_on_1000_random_problems() {
    let mut rng = Rng(3);
    let mut saturated_cases = 0;
    let mut worst = 0.0f64;
    for case in 0..1000 {
        let (nd, nt) = if case % 2 == 0 { (3, 5) } else { (6, 8) };
        let ratio = match case % 4 {
            0 | 1 => DEFAULT_SLACK_WEIGHT_RATIO,
            2 => 1e4,
            _ => 1.0,
        };
        // Demands up to 4 (mostly saturating) for 3/4 of the cases, up to 1 for the rest.
        let demand = if case % 8 < 6 { 4.0 } else { 1.0 };
        let p = Problem::random(&mut rng, nd, nt, ratio, 2.0, demand);
        let a = p
            .allocator()
            .solve(&p.tau, &p.limits, &vec![0.0; nt])
            .unwrap();
        let label = format!("case {case} ({nd}x{nt}, Q/W≈{ratio:e})");
        let r = check_kkt(&p, &a.thrusts, &a.saturated, &label);
        assert!(r <= 1.0, "{label}: KKT violation {r:e} of its tolerance");
        worst = worst.max(r);
        if a.saturated.iter().any(|s| *s != Saturation::None) {
            saturated_cases += 1;
        }
    }
    // The demands were sized so that bounds are active in a good share of the problems.
    assert!(
        saturated_cases > 300 && saturated_cases < 1000,
        "only {saturated_cases} problems had an active bound"
    );
    eprintln!(
        "KKT: worst violation/tolerance {worst:e}, {saturated_cases}/1000 with an active bound"
    );
}

/// Exact box-constrained minimiser by enumerating active sets (each thruster free, at T_min
/// or at T_max; 3^nt candidates), independent of clarabel.
fn brute_force(p: &Problem) -> Vec<f64> {
    let nt = p.nt;
    let mut best = (f64::INFINITY, vec![]);
    let tau = DVector::from_row_slice(&p.tau);
    for code in 0..3usize.pow(nt as u32) {
        let mut c = code;
        let mut t = vec![0.0; nt];
        let mut free = vec![];
        for k in 0..nt {
            match c % 3 {
                0 => free.push(k),
                1 => t[k] = p.limits[k].0,
                _ => t[k] = p.limits[k].1,
            }
            c /= 3;
        }
        let mut tau_r = tau.clone();
        for k in 0..nt {
            if !free.contains(&k) {
                tau_r -= p.bmat().column(k) * t[k];
            }
        }
        if !free.is_empty() {
            let tf = p.closed_form(&free, &tau_r);
            for (a, &k) in free.iter().enumerate() {
                t[k] = tf[a];
            }
        }
        if (0..nt).any(|k| t[k] < p.limits[k].0 - 1e-12 || t[k] > p.limits[k].1 + 1e-12) {
            continue;
        }
        let f = p.objective(&t);
        if f < best.0 {
            best = (f, t);
        }
    }
    best.1
}

#[test]
fn unattainable_demand_gives_closest_attainable_force() {
    let mut rng = Rng(4);
    for case in 0..40 {
        let (nd, nt) = if case % 2 == 0 { (3, 4) } else { (2, 3) };
        // Demands far outside the attainable set (thrusts ≤ 1 N, demands up to 20).
        let p = Problem::random(&mut rng, nd, nt, 1e6, 1.0, 20.0);
        let a = p
            .allocator()
            .solve(&p.tau, &p.limits, &vec![0.0; nt])
            .unwrap();
        let t_ref = brute_force(&p);
        let tau_ref: Vec<f64> = (p.bmat() * DVector::from_row_slice(&t_ref))
            .iter()
            .copied()
            .collect();
        let e = rel_err(&a.tau_achieved, &tau_ref);
        eprintln!("case {case}: τ_achieved relative error {e:e}");
        assert!(e < 1e-5, "case {case}: τ_achieved relative error {e:e}");
        let (f_qp, f_ref) = (p.objective(&a.thrusts), p.objective(&t_ref));
        assert!(
            f_qp <= f_ref * (1.0 + 1e-7),
            "case {case}: objective {f_qp} > {f_ref}"
        );
        assert!(
            a.max_abs_slack() > 0.1,
            "case {case}: demand should be unattainable"
        );
    }
}

#[test]
fn per_dof_priority_via_q_keeps_the_high_priority_dof() {
    // Testbed vertical pair (Eq. 8): rows heave, pitch; columns vf, va; |T| ≤ 30 N.
    let b = [-1.0, -1.0, 0.585, -0.585];
    let roles = [ThrusterRole::Free {
        weight: 1.0,
        bounded: true,
    }; 2];
    let limits = [(-30.0, 30.0); 2];
    // Heave −80 N needs 40 N per thruster: unattainable. Pitch 5 N·m is easy on its own.
    let tau = [-80.0, 5.0];
    let (qh, qp) = (1e2, 1e6); // pitch has priority
    let a = Allocator::new(&b, 2, &roles, &[qh, qp], QpSettings::default())
        .unwrap()
        .solve(&tau, &limits, &[0.0; 2])
        .unwrap();
    // vf saturates at 30 N; with T = T_va the rest is min ½T² + ½q_h(T − 50)² +
    // ½q_p(0.585 T − 12.55)² (heave slack T − 50, pitch slack 5 − 0.585(30 − T)), so
    // T = (50 q_h + 0.585·12.55 q_p)/(1 + q_h + 0.585² q_p).
    let t_va = (50.0 * qh + 0.585 * 12.55 * qp) / (1.0 + qh + 0.585 * 0.585 * qp);
    assert!((a.thrusts[0] - 30.0).abs() < 1e-6);
    assert!(
        (a.thrusts[1] - t_va).abs() < 1e-6 * t_va,
        "{} vs {t_va}",
        a.thrusts[1]
    );
    assert_eq!(a.saturated, vec![Saturation::Upper, Saturation::None]);
    // Pitch is met almost exactly (T_va ≈ 21.45 N), heave takes the ~28.5 N shortfall.
    assert!(
        a.slack[1].abs() < 0.01 && (a.slack[0] + 28.5).abs() < 0.1,
        "slack {:?}",
        a.slack
    );
    // Swapping the priorities serves heave instead: both thrusters at 30 N, heave −60 N.
    let a = Allocator::new(&b, 2, &roles, &[qp, qh], QpSettings::default())
        .unwrap()
        .solve(&tau, &limits, &[0.0; 2])
        .unwrap();
    assert!((a.thrusts[0] - 30.0).abs() < 1e-6 && (a.thrusts[1] - 30.0).abs() < 1e-6);
    assert_eq!(a.saturated, vec![Saturation::Upper, Saturation::Upper]);
}

/// The testbed pair's exact finite-Q solution with W = I, Q = q I and no active bound:
/// T = Bᵀ(BBᵀ + Q⁻¹)⁻¹τ with BBᵀ = diag(2, 2·0.585²), so y = (τ_h/(2 + 1/q), τ_p/(0.68445 + 1/q))
/// and T_vf = −y_h + 0.585 y_p, T_va = −y_h − 0.585 y_p.
fn testbed_exact(tau_h: f64, tau_p: f64, q: f64) -> [f64; 2] {
    let yh = tau_h / (2.0 + 1.0 / q);
    let yp = tau_p / (2.0 * 0.585 * 0.585 + 1.0 / q);
    [-yh + 0.585 * yp, -yh - 0.585 * yp]
}

#[test]
fn fixed_thruster_enters_as_known_force() {
    // Testbed 3 DOF (surge, heave, pitch), thrusters main, vf, va; main fixed at 20 N.
    let b = [1.0, 0.0, 0.0, 0.0, -1.0, -1.0, 0.0, 0.585, -0.585];
    let roles = [
        ThrusterRole::Fixed,
        ThrusterRole::Free {
            weight: 1.0,
            bounded: true,
        },
        ThrusterRole::Free {
            weight: 1.0,
            bounded: true,
        },
    ];
    let q = [DEFAULT_SLACK_WEIGHT_RATIO; 3];
    let mut al = Allocator::new(&b, 3, &roles, &q, QpSettings::default()).unwrap();
    let limits = [(0.0, 0.0), (-30.0, 30.0), (-30.0, 30.0)];
    let a = al
        .solve(&[5.0, -10.0, 2.0], &limits, &[20.0, 0.0, 0.0])
        .unwrap();
    assert_eq!(a.thrusts[0], 20.0);
    // Surge cannot be changed by vf/va: achieved 20 N, slack −15 N.
    assert!((a.tau_achieved[0] - 20.0).abs() < 1e-12);
    assert!((a.slack[0] + 15.0).abs() < 1e-12);
    // Heave/pitch from Eq. 8 inverted: T_vf = 5 + 2/1.17, T_va = 5 − 2/1.17 (to within the
    // slack bias), and exactly the finite-Q solution of the heave/pitch pair.
    let exact = testbed_exact(-10.0, 2.0, DEFAULT_SLACK_WEIGHT_RATIO);
    assert!((a.thrusts[1] - (5.0 + 2.0 / 1.17)).abs() < 1e-5);
    assert!((a.thrusts[2] - (5.0 - 2.0 / 1.17)).abs() < 1e-5);
    assert!((a.thrusts[1] - exact[0]).abs() < 1e-7 && (a.thrusts[2] - exact[1]).abs() < 1e-7);
}

#[test]
fn unbounded_thrusters_have_no_bound_rows() {
    let b = [-1.0, -1.0, 0.585, -0.585];
    let roles = [ThrusterRole::Free {
        weight: 1.0,
        bounded: false,
    }; 2];
    let mut al = Allocator::new(
        &b,
        2,
        &roles,
        &[DEFAULT_SLACK_WEIGHT_RATIO; 2],
        QpSettings::default(),
    )
    .unwrap();
    let inf = (f64::NEG_INFINITY, f64::INFINITY);
    // 1000 N heave: any amount is attainable.
    let a = al.solve(&[-1000.0, 50.0], &[inf; 2], &[0.0; 2]).unwrap();
    let exact = testbed_exact(-1000.0, 50.0, DEFAULT_SLACK_WEIGHT_RATIO);
    assert!(
        (a.thrusts[0] - exact[0]).abs() < 1e-7 * 500.0,
        "{:?} vs {exact:?}",
        a.thrusts
    );
    assert!((a.thrusts[1] - exact[1]).abs() < 1e-7 * 500.0);
    // Slack bias of the finite penalty: s_h = τ_h/(1 + 2q) = −5e-4 N at q = 1e6.
    assert!(
        (a.slack[0] + 1000.0 / (1.0 + 2e6)).abs() < 1e-6,
        "slack {:?}",
        a.slack
    );
    // Finite limits for a thruster configured unbounded are a configuration mismatch.
    let e = al
        .solve(&[0.0, 0.0], &[(-1.0, 1.0); 2], &[0.0; 2])
        .unwrap_err();
    assert!(matches!(e, AllocError::InvalidInput(_)), "{e}");
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let b = [-1.0, -1.0, 0.585, -0.585];
    let roles = [ThrusterRole::Free {
        weight: 1.0,
        bounded: true,
    }; 2];
    let q = [1e6; 2];
    let mut al = Allocator::new(&b, 2, &roles, &q, QpSettings::default()).unwrap();
    let ok = [(-10.0, 10.0); 2];
    let cases: Vec<(&str, Vec<f64>, Vec<(f64, f64)>)> = vec![
        ("NaN demand", vec![f64::NAN, 0.0], ok.to_vec()),
        ("infinite demand", vec![f64::INFINITY, 0.0], ok.to_vec()),
        (
            "NaN bound",
            vec![0.0, 0.0],
            vec![(f64::NAN, 1.0), (-1.0, 1.0)],
        ),
        (
            "infinite bound",
            vec![0.0, 0.0],
            vec![(-1.0, f64::INFINITY), (-1.0, 1.0)],
        ),
        (
            "T_min > T_max",
            vec![0.0, 0.0],
            vec![(2.0, 1.0), (-1.0, 1.0)],
        ),
        ("short demand", vec![0.0], ok.to_vec()),
        ("short limits", vec![0.0, 0.0], vec![(-1.0, 1.0)]),
    ];
    for (label, tau, lim) in cases {
        let e = al.solve(&tau, &lim, &[0.0; 2]).unwrap_err();
        assert!(matches!(e, AllocError::InvalidInput(_)), "{label}: {e}");
    }
    // The allocator still works after rejected inputs.
    assert!(al.solve(&[1.0, 0.5], &ok, &[0.0; 2]).is_ok());
    // Bad configurations.
    let bad_w = [ThrusterRole::Free {
        weight: f64::NAN,
        bounded: true,
    }; 2];
    assert!(Allocator::new(&b, 2, &bad_w, &q, QpSettings::default()).is_err());
    let zero_w = [ThrusterRole::Free {
        weight: 0.0,
        bounded: true,
    }; 2];
    assert!(Allocator::new(&b, 2, &zero_w, &q, QpSettings::default()).is_err());
    assert!(Allocator::new(&b, 2, &roles, &[1.0, f64::INFINITY], QpSettings::default()).is_err());
    assert!(Allocator::new(&b, 2, &roles, &[1.0, -1.0], QpSettings::default()).is_err());
    assert!(Allocator::new(
        &[f64::NAN, 0.0, 0.0, 1.0],
        2,
        &roles,
        &q,
        QpSettings::default()
    )
    .is_err());
    assert!(Allocator::new(&b[..3], 2, &roles, &q, QpSettings::default()).is_err());
    assert!(Allocator::new(&b, 2, &[ThrusterRole::Fixed; 2], &q, QpSettings::default()).is_err());
    let bad_settings = QpSettings {
        max_iter: 0,
        ..QpSettings::default()
    };
    assert!(Allocator::new(&b, 2, &roles, &q, bad_settings).is_err());
    // Fixed thrust must be finite.
    let roles_f = [
        ThrusterRole::Fixed,
        ThrusterRole::Free {
            weight: 1.0,
            bounded: true,
        },
    ];
    let mut al = Allocator::new(&b, 2, &roles_f, &q, QpSettings::default()).unwrap();
    assert!(al.solve(&[0.0, 0.0], &ok, &[f64::NAN, 0.0]).is_err());
}

#[test]
fn iteration_limit_is_reported() {
    let b = [-1.0, -1.0, 0.585, -0.585];
    let roles = [ThrusterRole::Free {
        weight: 1.0,
        bounded: true,
    }; 2];
    let settings = QpSettings {
        max_iter: 1,
        ..QpSettings::default()
    };
    let mut al = Allocator::new(&b, 2, &roles, &[1e6; 2], settings).unwrap();
    let e = al
        .solve(&[-80.0, 5.0], &[(-30.0, 30.0); 2], &[0.0; 2])
        .unwrap_err();
    assert!(matches!(e, AllocError::IterationLimit(_)), "{e}");
}

#[test]
fn repeated_solves_with_updates_match_fresh_solves() {
    let mut rng = Rng(5);
    let p = Problem::random(&mut rng, 3, 5, DEFAULT_SLACK_WEIGHT_RATIO, 2.0, 4.0);
    let mut reused = p.allocator();
    for _ in 0..50 {
        let tau: Vec<f64> = (0..3).map(|_| rng.uniform(-4.0, 4.0)).collect();
        let limits: Vec<(f64, f64)> = (0..5)
            .map(|_| (-rng.uniform(0.1, 2.0), rng.uniform(0.1, 2.0)))
            .collect();
        let a = reused.solve(&tau, &limits, &[0.0; 5]).unwrap();
        let b = p.allocator().solve(&tau, &limits, &[0.0; 5]).unwrap();
        assert!(rel_err(&a.thrusts, &b.thrusts) < 1e-9 || rel_err(&a.thrusts, &b.thrusts).is_nan());
    }
}

/// The exact shortcut (`verify::allocation` module doc of the QP, "The exact shortcut") on
/// random problems: wherever it accepts, its thrusts equal clarabel's (shortcut off) to
/// clarabel's tolerance, and it never accepts a demand whose unconstrained optimum (the
/// closed form above, computed independently) violates a bound; where it declines, clarabel
/// answers as before. Both branches must be exercised.
#[test]
fn shortcut_equals_clarabel_where_it_accepts() {
    let mut rng = Rng(11);
    let (mut accepted, mut declined) = (0, 0);
    let (mut worst, mut worst_closed): (f64, f64) = (0.0, 0.0);
    for trial in 0..600 {
        let (nd, nt) = [(2, 2), (3, 5), (6, 8)][trial % 3];
        // Small demands (mostly inside the bounds) and large ones (mostly not).
        let demand = if trial % 2 == 0 { 0.3 } else { 2.5 };
        let p = Problem::random(&mut rng, nd, nt, DEFAULT_SLACK_WEIGHT_RATIO, 2.0, demand);
        let mut fast = p.allocator();
        let off = QpSettings {
            shortcut: false,
            ..QpSettings::default()
        };
        let mut slow = Allocator::new(&p.b, nd, &p.roles(), &p.q, off).unwrap();
        let a = fast.solve(&p.tau, &p.limits, &vec![0.0; nt]).unwrap();
        let used = fast.last_used_shortcut();
        let cols: Vec<usize> = (0..nt).collect();
        let t0 = p.closed_form(&cols, &DVector::from_row_slice(&p.tau));
        let violates =
            (0..nt).any(|k| t0[k] < p.limits[k].0 - 1e-9 || t0[k] > p.limits[k].1 + 1e-9);
        assert!(
            !(used && violates),
            "trial {trial}: the shortcut accepted {:?}, outside {:?}",
            t0.as_slice(),
            p.limits
        );
        let Ok(b) = slow.solve(&p.tau, &p.limits, &vec![0.0; nt]) else {
            continue;
        };
        assert!(!slow.last_used_shortcut());
        if used {
            accepted += 1;
            assert_eq!(fast.last_iterations(), 0);
            let scale = 1.0 + b.thrusts.iter().fold(0.0f64, |m, t| m.max(t.abs()));
            let d = a
                .thrusts
                .iter()
                .zip(&b.thrusts)
                .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
                / scale;
            worst = worst.max(d);
            // clarabel's interior point approaches a weakly active bound only to ≈ 1e-5 of
            // the range at tolerance 1e-8 (`SATURATION_TOL`'s doc), so near a bound the two
            // agree to that; and the shortcut's objective is never above clarabel's (it is
            // the exact optimum).
            assert!(d < 1e-4, "trial {trial}: shortcut vs clarabel {d:e}");
            let (fa, fb) = (p.objective(&a.thrusts), p.objective(&b.thrusts));
            assert!(
                fa <= fb + 1e-9 * (1.0 + fb.abs()),
                "trial {trial}: shortcut objective {fa} above clarabel's {fb}"
            );
            // It is the closed form (the two evaluations of it round differently: K is
            // formed from W + BᵀQB, of condition ≈ q/w = 1e6, the test's from BW⁻¹Bᵀ + Q⁻¹).
            let e = rel_err(&a.thrusts, t0.as_slice());
            worst_closed = worst_closed.max(e);
            assert!(e < 1e-8, "trial {trial}: shortcut vs closed form {e:e}");
        } else {
            declined += 1;
            assert!(
                violates
                    || (0..nt)
                        .any(|k| t0[k] <= p.limits[k].0 + 1e-9 || t0[k] >= p.limits[k].1 - 1e-9),
                "trial {trial}: declined a point strictly inside the bounds"
            );
            assert_eq!(a, b, "trial {trial}: declined, so clarabel's own answer");
        }
    }
    eprintln!(
        "shortcut: {accepted} accepted, {declined} declined; max |T_shortcut − T_clarabel| / (1 + max |T|) = {worst:.2e}, vs the closed form {worst_closed:.2e}"
    );
    assert!(
        accepted >= 100 && declined >= 100,
        "{accepted} / {declined}"
    );
}

/// The same on the testbed's QP (main thruster fixed at its 12.5 rev/s thrust, the vertical
/// pair limited to 50 rev/s) with the generated limits at random inflows.
#[test]
fn shortcut_on_the_testbed_at_random_inflows() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let model = verify::load_model(&root.join("specs/testbed_auv_limited.toml"), None).unwrap();
    let m = model.as_ref();
    let nt = m.n_thrusters();
    let fixed_mask: Vec<bool> = (0..nt).map(|k| k == 0).collect();
    let mut fast = Allocator::for_model(m, &fixed_mask, QpSettings::default()).unwrap();
    let off = QpSettings {
        shortcut: false,
        ..QpSettings::default()
    };
    let mut slow = Allocator::for_model(m, &fixed_mask, off).unwrap();
    let mut rng = Rng(12);
    let (mut accepted, mut declined) = (0, 0);
    for trial in 0..300 {
        let mut limits = vec![(f64::NEG_INFINITY, f64::INFINITY); nt];
        let mut fixed = vec![0.0; nt];
        for k in 0..nt {
            let va = rng.uniform(-1.0, 1.0);
            if k == 0 {
                fixed[k] = m.thrust(0, 12.5, va);
            } else {
                limits[k] = verify::allocation::limits_for_model(m, k, va).unwrap();
            }
        }
        // Surge (uncontrolled) asks for what the main thruster gives, as the simulator does.
        let mut b = vec![0.0; m.n_dof() * nt];
        m.configuration_matrix(&mut b);
        let tau: Vec<f64> = (0..m.n_dof())
            .map(|i| match i {
                0 => b[0] * fixed[0],
                _ => rng.uniform(-1.0, 1.0) * [80.0, 25.0][(i - 1).min(1)],
            })
            .collect();
        let a = fast.solve(&tau, &limits, &fixed).unwrap();
        let used = fast.last_used_shortcut();
        let b = slow.solve(&tau, &limits, &fixed).unwrap();
        if used {
            accepted += 1;
            for k in 1..nt {
                assert!(limits[k].0 <= a.thrusts[k] && a.thrusts[k] <= limits[k].1);
                assert!(
                    (a.thrusts[k] - b.thrusts[k]).abs() < 1e-6 * (1.0 + b.thrusts[k].abs()),
                    "trial {trial}: {:?} vs {:?}",
                    a.thrusts,
                    b.thrusts
                );
            }
        } else {
            declined += 1;
            assert_eq!(a, b);
        }
    }
    assert!(accepted >= 50 && declined >= 50, "{accepted} / {declined}");
}
