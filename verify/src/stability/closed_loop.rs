//! The closed loop Ẋ = F(X) at an operating point, its exact Jacobian and its trim.
//!
//! State X = [x (ns, plant: η; ν); z (controller continuous states)]. One evaluation of F:
//!
//! 1. Measurements and model terms of the law's model at x: η̇ = J(η)ν (kinematic rows of
//!    f_τ), M_θ, Λ (`fl_terms`), inflow V_a (`inflow`), the fixed-speed thrusters' force
//!    τ_fix = Σ_k B_{:,k} T_k(n_k, V_a,k), and — for the α-UDE's exact accelerometer — the
//!    PLANT's acceleration map P, p₀ + P d₀ (an accelerometer measures the plant).
//! 2. The law (generic over [`crate::scalar::Scalar`]) gives τ_C and ż.
//! 3. Inverse allocation T_free = B[C,free]⁻¹ (τ_C − τ_fix,C) and thrust inversion
//!    n_k = n(T_k, V_a,k) (law model; [`crate::inversion::invert_thrust`]).
//! 4. Plant ẋ = f(x, n) + [0; M⁻¹ d₀] (plant model).
//!
//! Every quantity is carried as a forward-mode dual number [`Dual<N>`] with one direction per
//! closed-loop state: model terms g(x) with generated Jacobian G(x) are lifted as
//! g + G·ẋ-seeds, and the implicit-function derivative of the inversion is
//! ∂n = (∂T − (∂T/∂V_a) ∂V_a)/(∂T/∂n). The result's derivative part is A = ∂F/∂X, exact up to
//! rounding (no finite differences). `Dual<0>` is the plain-value evaluation.
//!
//! The law's model and the plant may differ (Monte Carlo over parameter uncertainty: the
//! controller keeps the nominal model); propeller data and geometry are the same in both.

use super::operating::OperatingPoint;
use super::StabilityError;
use crate::control::{Controller, LawInput, LawScalar, ModelTerms};
use crate::inversion::invert_thrust;
use crate::model::VehicleModel;
use crate::scalar::Dual;
use crate::scenario::{Allocation, ControllerSpec, Evaluation, Scenario};
use crate::sim::Setup;
use nalgebra::{DMatrix, DVector};

/// Run `$body` with the const `$n` set to a dual width ≥ `$dim` (8, 16, 32 or 64).
macro_rules! with_width {
    ($dim:expr, $n:ident => $body:expr) => {{
        let dim = $dim;
        if dim <= 8 {
            const $n: usize = 8;
            $body
        } else if dim <= 16 {
            const $n: usize = 16;
            $body
        } else if dim <= 32 {
            const $n: usize = 32;
            $body
        } else if dim <= 64 {
            const $n: usize = 64;
            $body
        } else {
            Err(StabilityError::Input(format!(
                "{dim} closed-loop states: at most 64 supported"
            )))
        }
    }};
}
pub(crate) use with_width;

/// Values of a dual vector.
pub(crate) fn values<const N: usize>(x: &[Dual<N>]) -> Vec<f64> {
    x.iter().map(|d| d.v).collect()
}

/// The dual of g(x) from its value `v` and gradient `grad` = ∂g/∂x (chain rule onto the seeds
/// carried by `x`).
pub(crate) fn lift<const N: usize>(v: f64, grad: &[f64], x: &[Dual<N>]) -> Dual<N> {
    let mut d = [0.0; N];
    for (g, xi) in grad.iter().zip(x) {
        if *g != 0.0 {
            for (o, s) in d.iter_mut().zip(xi.d.iter()) {
                *o += g * s;
            }
        }
    }
    Dual { v, d }
}

/// Dual seeds: entry i is the i-th independent variable.
pub(crate) fn seed<const N: usize>(y: &[f64]) -> Vec<Dual<N>> {
    y.iter()
        .enumerate()
        .map(|(i, &v)| Dual::variable(v, i))
        .collect()
}

/// Value vector and Jacobian (rows: outputs, columns: the first `cols` seeds).
pub(crate) fn split<const N: usize>(out: &[Dual<N>], cols: usize) -> (DVector<f64>, DMatrix<f64>) {
    let v = DVector::from_iterator(out.len(), out.iter().map(|d| d.v));
    let a = DMatrix::from_fn(out.len(), cols, |i, j| out[i].d[j]);
    (v, a)
}

/// The error for a scenario whose allocation the linearization does not model yet.
fn qp_not_linearized() -> StabilityError {
    StabilityError::Input(
        "QP allocation is not linearized yet: the closed-loop linearization models the inverse \
         allocation only (use allocation = \"inverse\" in the scenario's [thrusters] table)"
            .into(),
    )
}

/// Refuse a resolved scenario the linearization cannot represent (bad input, not a failed
/// verdict): today the QP allocation (`allocation = "qp"`), whose active set makes the map
/// τ_C ↦ T piecewise and which the linearization does not differentiate yet.
pub fn refuse_unlinearized(setup: &Setup) -> Result<(), StabilityError> {
    match (setup.allocation, &setup.inverse) {
        (Allocation::Inverse, Some(_)) => Ok(()),
        _ => Err(qp_not_linearized()),
    }
}

/// One evaluation of the controller chain (step 1–3 of the module doc).
pub(crate) struct Command<const N: usize> {
    /// Propeller speeds, rev/s (nt).
    pub n: Vec<Dual<N>>,
    /// Controller state derivative (nz).
    pub zdot: Vec<Dual<N>>,
    /// The plant's η̈ on the controlled DOFs under this command (nC; empty unless the law has
    /// memory).
    pub plant_acc: Vec<Dual<N>>,
}

/// The steady motion the loop is linearized about.
#[derive(Clone, Debug, PartialEq)]
pub struct Trim {
    /// Closed-loop state X* (ns + nz), with the free-integrator positions at 0.
    pub state: Vec<f64>,
    /// Propeller speeds at the trim, rev/s.
    pub speeds: Vec<f64>,
    /// Thrusts at the trim, N.
    pub thrusts: Vec<f64>,
    /// Memory of a sampled realisation at the trim (the plant's η̈_C, 0 at a steady motion).
    pub memory: Vec<f64>,
    /// ẋ* (the full closed-loop derivative; non-zero only on the free-integrator rows).
    pub derivative: Vec<f64>,
    /// Indices of the free-integrator positions excluded from the Newton system.
    pub free_integrators: Vec<usize>,
    /// Newton iterations used and the final residual ‖F‖∞ over the solved rows.
    pub iterations: usize,
    pub residual: f64,
}

/// The closed loop of one controller at one operating point.
pub struct ClosedLoop<'a> {
    /// The vehicle that moves.
    pub plant: &'a dyn VehicleModel,
    /// The model the controller believes in (terms, τ_fix, thrust inversion).
    pub law_model: &'a dyn VehicleModel,
    /// The scenario resolved on the law's model (structure, allocation).
    pub setup: Setup,
    /// The controller (any registered [`crate::control::ControlLaw`]).
    pub law: Box<dyn Controller>,
    pub op: OperatingPoint,
    /// ZOH or per-stage (for the discrete-time view).
    pub evaluation: Evaluation,
    plant_m_inv: Vec<f64>,
    plant_b: Vec<f64>,
}

impl<'a> ClosedLoop<'a> {
    /// The loop of `controller` of `scenario` with the plant `plant` and the controller's model
    /// `law_model` at `op` (see [`OperatingPoint::at_start`]).
    pub fn new(
        plant: &'a dyn VehicleModel,
        law_model: &'a dyn VehicleModel,
        scenario: &Scenario,
        controller: &ControllerSpec,
        op: OperatingPoint,
    ) -> Result<Self, StabilityError> {
        let setup =
            Setup::new(law_model, scenario).map_err(|e| StabilityError::Input(e.to_string()))?;
        refuse_unlinearized(&setup)?;
        if plant.n_states() != law_model.n_states()
            || plant.n_thrusters() != law_model.n_thrusters()
        {
            return Err(StabilityError::Input(
                "plant and controller models differ in size".into(),
            ));
        }
        if op.eta_d.len() != setup.nd || op.d0.len() != setup.nd || op.fixed_speed.len() != setup.nt
        {
            return Err(StabilityError::Input(
                "operating point does not fit the model".into(),
            ));
        }
        if op
            .fixed_speed
            .iter()
            .map(Option::is_some)
            .ne(setup.fixed_speed.iter().map(Option::is_some))
        {
            return Err(StabilityError::Input(
                "operating point changes which thrusters are fixed-speed".into(),
            ));
        }
        let law = crate::control::build(controller, setup.structure.clone()).ok_or_else(|| {
            StabilityError::Input(format!(
                "controller `{}`: type `{}` is not registered",
                controller.name, controller.kind
            ))
        })?;
        let mut plant_m_inv = vec![0.0; setup.nd * setup.nd];
        plant.mass_matrix_inv(&mut plant_m_inv);
        let mut plant_b = vec![0.0; setup.nd * setup.nt];
        plant.configuration_matrix(&mut plant_b);
        Ok(ClosedLoop {
            plant,
            law_model,
            setup,
            law,
            op,
            evaluation: scenario.evaluation,
            plant_m_inv,
            plant_b,
        })
    }

    /// Number of continuous closed-loop states ns + nz.
    pub fn n_states(&self) -> usize {
        self.setup.ns + self.law.n_states()
    }

    /// Names of the continuous closed-loop states.
    pub fn state_names(&self) -> Vec<String> {
        let mut v = self.setup.state_names.clone();
        v.extend(self.law.state_names(&self.setup.dof_names));
        v
    }

    /// Controller step 1–3 at (x, z, mem). `warm`: thrust-inversion warm starts (nt), updated.
    pub(crate) fn command<const N: usize>(
        &self,
        x: &[Dual<N>],
        z: &[Dual<N>],
        mem: &[Dual<N>],
        continuous: bool,
        warm: &mut [f64],
    ) -> Result<Command<N>, StabilityError>
    where
        Dual<N>: LawScalar,
    {
        let s = &self.setup;
        let (nd, ns, nt) = (s.nd, s.ns, s.nt);
        let lm = self.law_model;
        let xv = values(x);
        let zero_tau = vec![0.0; nd];
        // η̇ = J(η)ν: the kinematic rows of f_τ (independent of τ).
        let mut f0 = vec![0.0; ns];
        lm.xdot_tau(&xv, &zero_tau, &mut f0);
        let mut j0 = vec![0.0; ns * ns];
        lm.dftau_dx(&xv, &zero_tau, &mut j0);
        let eta_dot: Vec<Dual<N>> = (0..nd)
            .map(|i| lift(f0[i], &j0[i * ns..(i + 1) * ns], x))
            .collect();
        // M_θ, Λ.
        let (mut mt, mut la) = (vec![0.0; nd * nd], vec![0.0; nd]);
        lm.fl_terms(&xv, &mut mt, &mut la);
        let (mut dmt, mut dla) = (vec![0.0; nd * nd * ns], vec![0.0; nd * ns]);
        lm.fl_terms_jacobian(&xv, &mut dmt, &mut dla);
        let m_theta: Vec<Dual<N>> = (0..nd * nd)
            .map(|r| lift(mt[r], &dmt[r * ns..(r + 1) * ns], x))
            .collect();
        let lambda: Vec<Dual<N>> = (0..nd)
            .map(|r| lift(la[r], &dla[r * ns..(r + 1) * ns], x))
            .collect();
        // Inflow.
        let mut va_v = vec![0.0; nt];
        lm.inflow(&xv, &mut va_v);
        let mut dva = vec![0.0; nt * ns];
        lm.dinflow_dx(&xv, &mut dva);
        let va: Vec<Dual<N>> = (0..nt)
            .map(|k| lift(va_v[k], &dva[k * ns..(k + 1) * ns], x))
            .collect();
        // Fixed-speed thrusters.
        let mut tau_fixed = vec![Dual::<N>::constant(0.0); nd];
        let mut n: Vec<Dual<N>> = vec![Dual::constant(0.0); nt];
        for k in 0..nt {
            if let Some(nk) = self.op.fixed_speed[k] {
                let t = lm.thrust(k, nk, va[k].v);
                let (_, dtdva) = lm.dthrust(k, nk, va[k].v);
                let mut d = [0.0; N];
                for (o, b) in d.iter_mut().zip(va[k].d.iter()) {
                    *o = dtdva * b;
                }
                let tk = Dual { v: t, d };
                for (i, tf) in tau_fixed.iter_mut().enumerate() {
                    *tf += tk * s.b[i * nt + k];
                }
                n[k] = Dual::constant(nk);
                warm[k] = nk;
            }
        }
        // The plant's acceleration map with the disturbance (accelerometer).
        let need_map = self.law.needs_accel_map() || self.law.n_memory() > 0;
        let (mut accel_p, mut accel_p0) = (Vec::new(), Vec::new());
        if need_map {
            let (mut p, mut p0) = (vec![0.0; nd * nd], vec![0.0; nd]);
            self.plant.accel_map(&xv, &mut p, &mut p0);
            let (mut dp, mut dp0) = (vec![0.0; nd * nd * ns], vec![0.0; nd * ns]);
            self.plant.accel_map_jacobian(&xv, &mut dp, &mut dp0);
            if p.iter()
                .chain(&p0)
                .chain(&dp)
                .chain(&dp0)
                .any(|v| !v.is_finite())
            {
                return Err(StabilityError::Evaluation(
                    "the plant model provides no (finite) acceleration map P, p0 for the exact accelerometer".into(),
                ));
            }
            accel_p = (0..nd * nd)
                .map(|r| lift(p[r], &dp[r * ns..(r + 1) * ns], x))
                .collect();
            for i in 0..nd {
                let mut v = p0[i];
                let mut g: Vec<f64> = dp0[i * ns..(i + 1) * ns].to_vec();
                for j in 0..nd {
                    v += p[i * nd + j] * self.op.d0[j];
                    for (gc, dpc) in g
                        .iter_mut()
                        .zip(&dp[(i * nd + j) * ns..(i * nd + j + 1) * ns])
                    {
                        *gc += dpc * self.op.d0[j];
                    }
                }
                accel_p0.push(lift(v, &g, x));
            }
        }
        let eta_d: Vec<Dual<N>> = self.op.eta_d.iter().map(|&v| Dual::constant(v)).collect();
        let zeros = vec![Dual::<N>::constant(0.0); nd];
        let inp = LawInput {
            eta: &x[..nd],
            eta_dot: &eta_dot,
            eta_d: &eta_d,
            eta_d_dot: &zeros,
            eta_d_ddot: &zeros,
            terms: ModelTerms {
                m_theta: &m_theta,
                lambda: &lambda,
                tau_fixed: &tau_fixed,
            },
            accel_p: if self.law.needs_accel_map() {
                &accel_p
            } else {
                &[]
            },
            accel_p0: if self.law.needs_accel_map() {
                &accel_p0
            } else {
                &[]
            },
        };
        let out = <Dual<N> as LawScalar>::evaluate(self.law.as_ref(), &inp, z, mem, continuous)
            .map_err(|e| StabilityError::Evaluation(e.to_string()))?;
        // Inverse allocation and thrust inversion.
        let st = self.law.structure();
        let nc = st.n_controlled();
        let inverse = s.inverse.as_ref().ok_or_else(qp_not_linearized)?;
        let demand: Vec<Dual<N>> = (0..nc)
            .map(|i| out.tau_c[i] - tau_fixed[st.controlled[i]])
            .collect();
        let mut t_free = vec![Dual::<N>::constant(0.0); s.free_thrusters.len()];
        inverse.free_thrusts(&demand, &mut t_free);
        for (j, &k) in s.free_thrusters.iter().enumerate() {
            let tk = t_free[j];
            let nk = invert_thrust(lm, k, tk.v, va[k].v, warm[k])
                .map_err(|e| StabilityError::Evaluation(e.to_string()))?;
            let (dtdn, dtdva) = lm.dthrust(k, nk, va[k].v);
            if dtdn.abs() <= 1e-12 || !dtdn.is_finite() || !dtdva.is_finite() {
                return Err(StabilityError::Evaluation(format!(
                    "thruster `{}` runs at n = {nk} rev/s with inflow {} m/s where ∂T/∂n = {dtdn}: \
                     the thrust inversion is not differentiable there (the linearization is undefined)",
                    s.thruster_names[k], va[k].v
                )));
            }
            // ∂n = (∂T − (∂T/∂V_a) ∂V_a) / (∂T/∂n).
            let mut d = [0.0; N];
            for (o, (a, b)) in d.iter_mut().zip(tk.d.iter().zip(va[k].d.iter())) {
                *o = (a - dtdva * b) / dtdn;
            }
            n[k] = Dual { v: nk, d };
            warm[k] = nk;
        }
        let zdot = out.zdot[..self.law.n_states()].to_vec();
        let mut plant_acc = Vec::new();
        if self.law.n_memory() > 0 {
            // τ actually produced by the plant's thrusters, then η̈ = P τ + p₀ + P d₀.
            let mut pva = vec![0.0; nt];
            self.plant.inflow(&xv, &mut pva);
            let mut pdva = vec![0.0; nt * ns];
            self.plant.dinflow_dx(&xv, &mut pdva);
            let mut tau = vec![Dual::<N>::constant(0.0); nd];
            for k in 0..nt {
                let vak = lift(pva[k], &pdva[k * ns..(k + 1) * ns], x);
                let t = self.plant.thrust(k, n[k].v, vak.v);
                let (dn, dv) = self.plant.dthrust(k, n[k].v, vak.v);
                let mut d = [0.0; N];
                for (o, (a, b)) in d.iter_mut().zip(n[k].d.iter().zip(vak.d.iter())) {
                    *o = dn * a + dv * b;
                }
                let tk = Dual { v: t, d };
                for (i, ti) in tau.iter_mut().enumerate() {
                    *ti += tk * self.plant_b[i * nt + k];
                }
            }
            for &c in &st.controlled {
                let mut a = accel_p0[c];
                for j in 0..nd {
                    a += accel_p[c * nd + j] * tau[j];
                }
                plant_acc.push(a);
            }
        }
        Ok(Command { n, zdot, plant_acc })
    }

    /// Plant ẋ = f(x, n) + [0; M⁻¹ d₀] with the derivative dfdx·dx + dfdn·dn.
    pub(crate) fn plant_rhs<const N: usize>(&self, x: &[Dual<N>], n: &[Dual<N>]) -> Vec<Dual<N>> {
        let s = &self.setup;
        let (nd, ns, nt) = (s.nd, s.ns, s.nt);
        let (xv, nv) = (values(x), values(n));
        let mut f = vec![0.0; ns];
        self.plant.xdot(&xv, &nv, &mut f);
        let mut fx = vec![0.0; ns * ns];
        self.plant.dfdx(&xv, &nv, &mut fx);
        let mut fn_ = vec![0.0; ns * nt];
        self.plant.dfdn(&xv, &nv, &mut fn_);
        (0..ns)
            .map(|i| {
                let mut v = f[i];
                if i >= nd {
                    for j in 0..nd {
                        v += self.plant_m_inv[(i - nd) * nd + j] * self.op.d0[j];
                    }
                }
                let a = lift(v, &fx[i * ns..(i + 1) * ns], x);
                let b = lift(0.0, &fn_[i * nt..(i + 1) * nt], n);
                a + b
            })
            .collect()
    }

    /// F(X) (ns + nz) as duals. `warm`: inversion warm starts, updated.
    pub fn rhs<const N: usize>(
        &self,
        y: &[Dual<N>],
        warm: &mut [f64],
    ) -> Result<Vec<Dual<N>>, StabilityError>
    where
        Dual<N>: LawScalar,
    {
        let ns = self.setup.ns;
        if y.len() != self.n_states() {
            return Err(StabilityError::Input(format!(
                "state has {} entries, expected {}",
                y.len(),
                self.n_states()
            )));
        }
        let cmd = self.command(&y[..ns], &y[ns..], &[], true, warm)?;
        let mut out = self.plant_rhs(&y[..ns], &cmd.n);
        out.extend(cmd.zdot);
        Ok(out)
    }

    /// F(X) and the propeller speeds.
    pub fn residual(&self, y: &[f64], warm: &mut [f64]) -> Result<Vec<f64>, StabilityError> {
        let yd: Vec<Dual<0>> = y.iter().map(|&v| Dual::constant(v)).collect();
        Ok(values(&self.rhs(&yd, warm)?))
    }

    /// (F(X), A = ∂F/∂X), exact.
    pub fn jacobian(
        &self,
        y: &[f64],
        warm: &mut [f64],
    ) -> Result<(DVector<f64>, DMatrix<f64>), StabilityError> {
        let ny = self.n_states();
        with_width!(ny, W => {
            let out = self.rhs::<W>(&seed::<W>(y), warm)?;
            Ok(split(&out, ny))
        })
    }

    /// Propeller speeds and thrusts at X (continuous view).
    pub fn speeds(
        &self,
        y: &[f64],
        warm: &mut [f64],
    ) -> Result<(Vec<f64>, Vec<f64>), StabilityError> {
        let ns = self.setup.ns;
        let yd: Vec<Dual<0>> = y.iter().map(|&v| Dual::constant(v)).collect();
        let cmd = self.command(&yd[..ns], &yd[ns..], &[], true, warm)?;
        let n = values(&cmd.n);
        let mut va = vec![0.0; self.setup.nt];
        self.plant.inflow(&y[..ns], &mut va);
        let t = (0..self.setup.nt)
            .map(|k| self.plant.thrust(k, n[k], va[k]))
            .collect();
        Ok((n, t))
    }

    /// Initial guess of the trim: controlled positions at η_d, everything else 0.
    fn initial_guess(&self) -> Vec<f64> {
        let mut y = vec![0.0; self.n_states()];
        for &c in &self.setup.structure.controlled {
            y[c] = self.op.eta_d[c];
        }
        y
    }

    /// Warm starts for the inversion: fixed speeds, else 0.
    pub fn initial_warm(&self) -> Vec<f64> {
        self.op
            .fixed_speed
            .iter()
            .map(|f| f.unwrap_or(0.0))
            .collect()
    }

    /// The steady motion: damped Newton on F(X) = 0 over every component except the free
    /// positions whose column of A is identically zero (nothing depends on them — x of the
    /// testbed, whose row ẋ = u cos θ + w sin θ is non-zero in steady forward motion; those
    /// rows and unknowns are excluded, the trim is a steady motion). Converged when
    /// ‖F‖∞ ≤ 1e-10 on the solved rows (then polished by up to two more steps); error otherwise
    /// (after 100 iterations or a failed line search).
    pub fn trim(&self) -> Result<Trim, StabilityError> {
        let ny = self.n_states();
        let nd = self.setup.nd;
        let mut y = self.initial_guess();
        let mut warm = self.initial_warm();
        let (_, a0) = self.jacobian(&y, &mut warm)?;
        // Free positions that nothing depends on, except rows already excluded (x and y of a
        // vehicle with free surge/sway; then a free yaw, on which only ẋ, ẏ depend).
        let mut free_integrators: Vec<usize> = Vec::new();
        loop {
            let next = self.setup.structure.free.iter().copied().find(|&p| {
                p < nd
                    && !free_integrators.contains(&p)
                    && (0..ny)
                        .filter(|i| !free_integrators.contains(i))
                        .all(|i| a0[(i, p)] == 0.0)
            });
            match next {
                Some(p) => free_integrators.push(p),
                None => break,
            }
        }
        free_integrators.sort_unstable();
        let keep: Vec<usize> = (0..ny).filter(|i| !free_integrators.contains(i)).collect();
        let norm = |f: &DVector<f64>| keep.iter().map(|&i| f[i].abs()).fold(0.0, f64::max);
        let mut iterations = 0;
        let (mut polish, mut polish_failed) = (0, false);
        loop {
            let (f, a) = self.jacobian(&y, &mut warm)?;
            let r = norm(&f);
            if !r.is_finite() {
                return Err(StabilityError::Trim(format!(
                    "non-finite residual after {iterations} iterations"
                )));
            }
            // Converged at 1e-10; up to two more Newton steps polish the result to rounding.
            if r <= 1e-10 && (r <= 1e-14 || polish >= 2 || polish_failed) {
                let (speeds, thrusts) = self.speeds(&y, &mut warm)?;
                let memory = self.trim_memory(&y, &mut warm)?;
                return Ok(Trim {
                    state: y,
                    speeds,
                    thrusts,
                    memory,
                    derivative: f.iter().copied().collect(),
                    free_integrators,
                    iterations,
                    residual: r,
                });
            }
            if iterations >= 100 {
                return Err(StabilityError::Trim(format!(
                    "Newton did not converge in 100 iterations (residual {r:e})"
                )));
            }
            if r <= 1e-10 {
                polish += 1;
            }
            iterations += 1;
            let ar = DMatrix::from_fn(keep.len(), keep.len(), |i, j| a[(keep[i], keep[j])]);
            let fr = DVector::from_iterator(keep.len(), keep.iter().map(|&i| -f[i]));
            let step = ar.lu().solve(&fr).ok_or_else(|| {
                StabilityError::Trim(format!(
                    "the closed-loop Jacobian is singular at iteration {iterations}"
                ))
            })?;
            let mut lam = 1.0;
            let mut accepted = false;
            while lam >= 1.0 / 1024.0 {
                let mut yt = y.clone();
                for (s, &i) in step.iter().zip(&keep) {
                    yt[i] += lam * s;
                }
                let mut wt = warm.clone();
                if let Ok(ft) = self.residual(&yt, &mut wt) {
                    let rt = keep.iter().map(|&i| ft[i].abs()).fold(0.0, f64::max);
                    if rt.is_finite() && (rt < r || (rt <= 1e-10 && r > 1e-10)) {
                        y = yt;
                        warm = wt;
                        accepted = true;
                        break;
                    }
                }
                lam *= 0.5;
            }
            if !accepted && r <= 1e-10 {
                polish_failed = true;
            } else if !accepted {
                return Err(StabilityError::Trim(format!(
                    "Newton line search failed at iteration {iterations} (residual {r:e})"
                )));
            }
        }
    }

    /// The memory of a sampled realisation at X: the plant's η̈_C under the command.
    fn trim_memory(&self, y: &[f64], warm: &mut [f64]) -> Result<Vec<f64>, StabilityError> {
        if self.law.n_memory() == 0 {
            return Ok(Vec::new());
        }
        let ns = self.setup.ns;
        let yd: Vec<Dual<0>> = y.iter().map(|&v| Dual::constant(v)).collect();
        let mem = vec![Dual::<0>::constant(0.0); self.law.n_memory()];
        let cmd = self.command(&yd[..ns], &yd[ns..], &mem, false, warm)?;
        Ok(values(&cmd.plant_acc))
    }
}
