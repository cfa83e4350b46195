//! The sampled loop's one-step map Φ: X_k ↦ X_{k+1} (step dt of the scenario) and its exact
//! Jacobian by the chain rule through the RK4 stages (duals through `dfdx`/`dfdn` at every
//! stage point).
//!
//! - `controller_evaluation = "zoh"` (as [`crate::sim::run`]): the controller is evaluated at
//!   the start of the step, the propeller speeds n_k are held; the plant takes one RK4 step
//!   with n_k held; ξ_{k+1} = ξ_k + dt·ξ̇(X_k) (forward Euler of the sampled ξ̇).
//! - `"per_stage"`: RK4 of the whole closed loop F (controller re-evaluated at each stage).
//!
//! A previous-step accelerometer adds its memory (the plant's η̈_C at the last evaluation) to
//! the discrete state: X = [x; z; m], m_{k+1} = η̈_C(X_k).
//!
//! With Φ = I + dt A + O(dt²), the eigenvalues of ∂Φ/∂X are exp(λ dt) + O(dt²) for simple
//! eigenvalues λ of A (O(dt^{3/2}) for a defective double one).

use super::closed_loop::{seed, split, values, with_width, ClosedLoop};
use super::StabilityError;
use crate::scenario::Evaluation;
use crate::sim::rk4::Rk4;
use fathom_control::Dual;
use fathom_control::LawScalar;
use nalgebra::{DMatrix, DVector};

impl ClosedLoop<'_> {
    /// Number of discrete-time states ns + nz + n_memory.
    pub fn n_discrete_states(&self) -> usize {
        self.n_states() + self.law.n_memory()
    }

    /// The sampling step, s.
    pub fn dt(&self) -> f64 {
        self.setup.dt
    }

    /// Φ(X) as duals.
    pub fn step_map<const N: usize>(
        &self,
        y: &[Dual<N>],
        warm: &mut [f64],
    ) -> Result<Vec<Dual<N>>, StabilityError>
    where
        Dual<N>: LawScalar,
    {
        let ns = self.setup.ns;
        let nz = self.law.n_states();
        let nm = self.law.n_memory();
        if y.len() != ns + nz + nm {
            return Err(StabilityError::Input(format!(
                "state has {} entries, expected {}",
                y.len(),
                ns + nz + nm
            )));
        }
        let dt = self.setup.dt;
        let (x, rest) = y.split_at(ns);
        let (z, mem) = rest.split_at(nz);
        match self.evaluation {
            Evaluation::Zoh => {
                let cmd = self.command(x, z, mem, false, warm)?;
                let mut out = x.to_vec();
                Rk4::<Dual<N>>::new(ns).step(0.0, dt, &mut out, |_, _, xs, k| {
                    k.copy_from_slice(&self.plant_rhs(xs, &cmd.n));
                    Ok::<(), StabilityError>(())
                })?;
                out.extend(z.iter().zip(&cmd.zdot).map(|(zi, ki)| *zi + *ki * dt));
                out.extend(cmd.plant_acc);
                Ok(out)
            }
            Evaluation::PerStage => {
                let mut out = y[..ns + nz].to_vec();
                let mut acc = Vec::new();
                Rk4::<Dual<N>>::new(ns + nz).step(0.0, dt, &mut out, |i, _, yy, k| {
                    let cmd = self.command(&yy[..ns], &yy[ns..], mem, false, warm)?;
                    k[..ns].copy_from_slice(&self.plant_rhs(&yy[..ns], &cmd.n));
                    k[ns..].copy_from_slice(&cmd.zdot);
                    if i == 3 {
                        acc = cmd.plant_acc;
                    }
                    Ok(())
                })?;
                out.extend(acc);
                Ok(out)
            }
        }
    }

    /// Φ(X) as values.
    pub fn step(&self, y: &[f64], warm: &mut [f64]) -> Result<Vec<f64>, StabilityError> {
        let yd: Vec<Dual<0>> = y.iter().map(|&v| Dual::constant(v)).collect();
        Ok(values(&self.step_map(&yd, warm)?))
    }

    /// (Φ(X), ∂Φ/∂X), exact.
    pub fn step_jacobian(
        &self,
        y: &[f64],
        warm: &mut [f64],
    ) -> Result<(DVector<f64>, DMatrix<f64>), StabilityError> {
        let n = self.n_discrete_states();
        with_width!(n, W => {
            let out = self.step_map::<W>(&seed::<W>(y), warm)?;
            Ok(split(&out, n))
        })
    }

    /// The discrete state at a continuous trim: [X*; memory*].
    pub fn discrete_state(&self, trim: &super::Trim) -> Vec<f64> {
        let mut y = trim.state.clone();
        y.extend(&trim.memory);
        y
    }
}
