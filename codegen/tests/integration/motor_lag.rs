//! Motor dynamics in the generated equations (interpreter): with `motor_time_constant` the
//! speeds are states, ṅ = (n_cmd − n)/T_m, the rigid-body rows equal the unlagged model's at
//! the state speeds, and the exact Jacobians (now over the speed states too) agree with
//! central finite differences.

use codegen::{Interpreter, Plant};
use std::path::PathBuf;

fn spec(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../specs")
        .join(name)
}

struct Rng(u64);
impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

fn lagged() -> Interpreter {
    Interpreter::new(&model_spec::load(&spec("testbed_auv_lag.toml")).unwrap()).unwrap()
}

#[test]
fn speeds_are_states_with_the_lag_rate() {
    let lag = lagged();
    let plain = Interpreter::new(&model_spec::load(&spec("testbed_auv.toml")).unwrap()).unwrap();
    assert_eq!(lag.n_states(), 9);
    let names: Vec<&str> = (0..9).map(|i| lag.state_name(i)).collect();
    assert_eq!(
        names,
        ["x", "z", "theta", "u", "w", "q", "n_p", "n_vf", "n_va"]
    );
    assert_eq!(lag.motor_time_constant(2), Some(0.1));
    assert_eq!(plain.motor_time_constant(2), None);
    let mut rng = Rng(11);
    for _ in 0..100 {
        let x: Vec<f64> = (0..9)
            .map(|i| rng.uniform(-1.0, 1.0) * if i >= 6 { 40.0 } else { 1.0 })
            .collect();
        let cmd: Vec<f64> = (0..3).map(|_| rng.uniform(-40.0, 40.0)).collect();
        let mut f = vec![0.0; 9];
        lag.xdot(&x, &cmd, &mut f);
        // Speed rows: (n_cmd − n)/T_m by hand.
        for k in 0..3 {
            let want = (cmd[k] - x[6 + k]) / 0.1;
            assert!((f[6 + k] - want).abs() <= 1e-12 * (1.0 + want.abs()), "{k}");
        }
        // Rigid-body rows: the unlagged model driven at the state speeds.
        let mut g = vec![0.0; 6];
        plain.xdot(&x[..6], &x[6..], &mut g);
        for i in 0..6 {
            assert!((f[i] - g[i]).abs() <= 1e-12 * (1.0 + g[i].abs()), "row {i}");
        }
        // With τ given directly the speeds are held.
        let mut ft = vec![1.0; 9];
        lag.xdot_tau(&x, &[1.0, 2.0, 3.0], &mut ft);
        assert_eq!(&ft[6..], [0.0, 0.0, 0.0]);
        // Inflow and the FL terms do not depend on the speeds.
        let mut dva = vec![1.0; 27];
        lag.dinflow_dx(&x, &mut dva);
        assert!((0..3).all(|k| dva[k * 9 + 6..k * 9 + 9] == [0.0; 3]));
    }
}

#[test]
fn jacobians_over_the_speed_states_match_finite_differences() {
    let m = lagged();
    let (ns, nt) = (9, 3);
    let mut rng = Rng(12);
    for _ in 0..50 {
        let x: Vec<f64> = (0..ns)
            .map(|i| rng.uniform(-1.0, 1.0) * if i >= 6 { 30.0 } else { 1.0 })
            .collect();
        let n: Vec<f64> = (0..nt).map(|_| rng.uniform(-30.0, 30.0)).collect();
        let mut jx = vec![0.0; ns * ns];
        let mut jn = vec![0.0; ns * nt];
        m.dfdx(&x, &n, &mut jx);
        m.dfdn(&x, &n, &mut jn);
        for j in 0..ns {
            let h = 1e-6 * (1.0 + x[j].abs());
            let (mut xp, mut xm) = (x.clone(), x.clone());
            xp[j] += h;
            xm[j] -= h;
            let (mut fp, mut fm) = (vec![0.0; ns], vec![0.0; ns]);
            m.xdot(&xp, &n, &mut fp);
            m.xdot(&xm, &n, &mut fm);
            for i in 0..ns {
                let fd = (fp[i] - fm[i]) / (2.0 * h);
                let e = jx[i * ns + j];
                assert!(
                    (fd - e).abs() <= 1e-5 * (1.0 + e.abs()),
                    "∂f{i}/∂x{j}: {e} vs {fd}"
                );
            }
        }
        for k in 0..nt {
            let h = 1e-6 * (1.0 + n[k].abs());
            let (mut np, mut nm) = (n.clone(), n.clone());
            np[k] += h;
            nm[k] -= h;
            let (mut fp, mut fm) = (vec![0.0; ns], vec![0.0; ns]);
            m.xdot(&x, &np, &mut fp);
            m.xdot(&x, &nm, &mut fm);
            for i in 0..ns {
                let fd = (fp[i] - fm[i]) / (2.0 * h);
                let e = jn[i * nt + k];
                assert!(
                    (fd - e).abs() <= 1e-5 * (1.0 + e.abs()),
                    "∂f{i}/∂n{k}: {e} vs {fd}"
                );
            }
        }
        // The speed block by hand: ∂ṅ/∂n = −1/T_m I, ∂ṅ/∂n_cmd = 1/T_m I, and the
        // commands do not reach the rigid-body rows (the thrust sees the state speed).
        for k in 0..nt {
            for l in 0..nt {
                let d = if k == l { 10.0 } else { 0.0 };
                assert!((jx[(6 + k) * ns + 6 + l] + d).abs() < 1e-12);
                assert!((jn[(6 + k) * nt + l] - d).abs() < 1e-12);
            }
            for i in 0..6 {
                assert_eq!(jn[i * nt + k], 0.0);
            }
        }
    }
}
