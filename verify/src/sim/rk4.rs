//! The one classical fourth-order Runge–Kutta step of the workspace, generic over
//! [`Scalar`] so the simulator (`f64`) and the sampled loop's one-step map of
//! [`crate::stability`] (dual numbers, exact ∂Φ/∂X) run the same arithmetic:
//!
//! ```text
//! k1 = f(t, y)
//! k2 = f(t + dt/2, y + (dt/2) k1)
//! k3 = f(t + dt/2, y + (dt/2) k2)
//! k4 = f(t + dt,   y + dt k3)
//! y(t + dt) = y + (k1 + 2 k2 + 2 k3 + k4) · dt/6
//! ```
//!
//! Time t in s, dt in s; y and f(t, y) in the units of the state. The stage buffers are
//! preallocated in [`Rk4`] (no allocation per step).

use fathom_control::{by_size, Scalar};

/// Stage buffers of one RK4 integrator for states of a fixed length.
#[derive(Clone, Debug)]
pub struct Rk4<S> {
    k: [Vec<S>; 4],
    stage: Vec<S>,
}

impl<S: Scalar> Rk4<S> {
    /// Buffers for states of `len` entries.
    pub fn new(len: usize) -> Self {
        let z = vec![S::zero(); len];
        Rk4 {
            k: [z.clone(), z.clone(), z.clone(), z.clone()],
            stage: z,
        }
    }

    /// Number of state entries this integrator was built for.
    pub fn len(&self) -> usize {
        self.stage.len()
    }

    /// Whether the state is empty.
    pub fn is_empty(&self) -> bool {
        self.stage.is_empty()
    }

    /// Advance `y` (length [`Rk4::len`]) from t to t + dt in place. `f(i, t_i, y_i, k_i)`
    /// writes the derivative at stage i ∈ {0, 1, 2, 3} (times t, t + dt/2, t + dt/2, t + dt)
    /// into `k_i`; its first error aborts the step and leaves `y` unchanged.
    ///
    /// On `f64` the stage loops are unrolled for n ≤ 12 (the same operations in the same
    /// order; `by_size!`).
    pub fn step<E>(
        &mut self,
        t: f64,
        dt: f64,
        y: &mut [S],
        f: impl FnMut(usize, f64, &[S], &mut [S]) -> Result<(), E>,
    ) -> Result<(), E> {
        by_size!(S, self.stage.len(), |n| self.step_n(n, t, dt, y, f); 1 2 3 4 5 6 7 8 9 10 11 12)
    }

    /// [`Rk4::step`] for the integrator's n entries.
    #[inline(always)]
    fn step_n<E>(
        &mut self,
        n: usize,
        t: f64,
        dt: f64,
        y: &mut [S],
        mut f: impl FnMut(usize, f64, &[S], &mut [S]) -> Result<(), E>,
    ) -> Result<(), E> {
        debug_assert_eq!(y.len(), n);
        let h = 0.5 * dt;
        // Every buffer resliced to n entries: the loops below index without checks.
        let y = &mut y[..n];
        let stage = &mut self.stage[..n];
        let [k1, k2, k3, k4] = &mut self.k;
        let (k1, k2, k3, k4) = (&mut k1[..n], &mut k2[..n], &mut k3[..n], &mut k4[..n]);
        f(0, t, y, k1)?;
        for i in 0..n {
            stage[i] = y[i] + k1[i] * h;
        }
        f(1, t + h, stage, k2)?;
        for i in 0..n {
            stage[i] = y[i] + k2[i] * h;
        }
        f(2, t + h, stage, k3)?;
        for i in 0..n {
            stage[i] = y[i] + k3[i] * dt;
        }
        f(3, t + dt, stage, k4)?;
        let w = dt / 6.0;
        for i in 0..n {
            y[i] += (k1[i] + k2[i] * 2.0 + k3[i] * 2.0 + k4[i]) * w;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fathom_control::Dual;

    /// y' = λ y: one step multiplies by the degree-4 Taylor polynomial of exp(λ dt).
    #[test]
    fn linear_decay_is_the_taylor_polynomial() {
        let (lam, dt) = (-1.3_f64, 0.1_f64);
        let mut rk = Rk4::<f64>::new(1);
        let mut y = [2.0];
        rk.step(0.0, dt, &mut y, |_, _, y, k| {
            k[0] = lam * y[0];
            Ok::<(), ()>(())
        })
        .unwrap();
        let z = lam * dt;
        let p = 1.0 + z + z * z / 2.0 + z * z * z / 6.0 + z * z * z * z / 24.0;
        assert!((y[0] - 2.0 * p).abs() < 1e-15, "{} vs {}", y[0], 2.0 * p);
    }

    /// y' = t²: RK4 integrates cubics exactly (Simpson's rule); stage times are t, t+h, t+h,
    /// t+dt.
    #[test]
    fn quadrature_of_t_squared_is_exact_and_stage_times_are_right() {
        let mut rk = Rk4::<f64>::new(1);
        let mut y = [0.0];
        let mut times = Vec::new();
        rk.step(1.0, 0.5, &mut y, |i, t, _, k| {
            times.push((i, t));
            k[0] = t * t;
            Ok::<(), ()>(())
        })
        .unwrap();
        assert_eq!(times, vec![(0, 1.0), (1, 1.25), (2, 1.25), (3, 1.5)]);
        let exact = (1.5f64.powi(3) - 1.0) / 3.0;
        assert!((y[0] - exact).abs() < 1e-15);
    }

    /// On duals the derivative part is ∂y(t+dt)/∂y(t) = the same Taylor polynomial.
    #[test]
    fn dual_step_carries_the_exact_sensitivity() {
        let (lam, dt) = (0.7_f64, 0.2_f64);
        let mut rk = Rk4::<Dual<1>>::new(1);
        let mut y = [Dual::variable(1.5, 0)];
        rk.step(0.0, dt, &mut y, |_, _, y, k| {
            k[0] = y[0] * lam;
            Ok::<(), ()>(())
        })
        .unwrap();
        let z = lam * dt;
        let p = 1.0 + z + z * z / 2.0 + z * z * z / 6.0 + z * z * z * z / 24.0;
        assert!((y[0].v - 1.5 * p).abs() < 1e-15);
        assert!((y[0].d[0] - p).abs() < 1e-15);
    }

    #[test]
    fn an_error_leaves_the_state_unchanged() {
        let mut rk = Rk4::<f64>::new(2);
        let mut y = [1.0, 2.0];
        let r = rk.step(0.0, 0.1, &mut y, |i, _, _, k| {
            k.fill(1.0);
            if i == 2 {
                Err("stage 3")
            } else {
                Ok(())
            }
        });
        assert_eq!(r, Err("stage 3"));
        assert_eq!(y, [1.0, 2.0]);
    }

    /// The step unrolled on `f64` (n ≤ 12) and the run-time loop beyond are the same
    /// arithmetic as the dual-number step, whose loop is never unrolled: equal values bit
    /// for bit for every length 1..=14 on a coupled nonlinear right-hand side.
    #[test]
    fn unrolled_steps_are_the_run_time_loop() {
        fn rhs<S: Scalar>(y: &[S], t: f64, k: &mut [S]) {
            let n = y.len();
            for i in 0..n {
                k[i] = y[(i + 1) % n] * (0.3 + 0.1 * i as f64) - y[i] * y[i] * 0.05 + t;
            }
        }
        for n in 1..=14 {
            let y0: Vec<f64> = (0..n).map(|i| 0.7 - 0.13 * i as f64).collect();
            let mut y = y0.clone();
            let mut rk = Rk4::<f64>::new(n);
            let mut yd: Vec<Dual<1>> = y0.iter().map(|&v| Dual::variable(v, 0)).collect();
            let mut rkd = Rk4::<Dual<1>>::new(n);
            for step in 0..3 {
                let t = step as f64 * 0.1;
                rk.step(t, 0.1, &mut y, |_, ts, ys, k| {
                    rhs(ys, ts, k);
                    Ok::<(), ()>(())
                })
                .unwrap();
                rkd.step(t, 0.1, &mut yd, |_, ts, ys, k| {
                    rhs(ys, ts, k);
                    Ok::<(), ()>(())
                })
                .unwrap();
            }
            for i in 0..n {
                assert_eq!(y[i].to_bits(), yd[i].v.to_bits(), "n = {n}, entry {i}");
            }
        }
    }
}
