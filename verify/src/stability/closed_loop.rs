//! The closed loop Ẋ = F(X) at an operating point, its exact Jacobian and its trim.
//!
//! State X = [x (ns, plant: η; ν); z (controller continuous states)]. One evaluation of F is
//! the simulator's control step ([`crate::sim::step`]: model terms, the law, inverse
//! allocation, thrust inversion) on dual numbers, followed by the plant
//! ẋ = f(x, n) + [0; M⁻¹ d₀] (plant model, with its generated `dfdx`, `dfdn`). With motor
//! lags x ends with the lagged speeds and n is their command ([`crate::sim::actuator`]).
//!
//! Every quantity is carried as a forward-mode dual number [`Dual<N>`] with one direction per
//! closed-loop state: model terms g(x) with generated Jacobian G(x) are lifted as
//! g + G·ẋ-seeds, and the implicit-function derivative of the inversion is
//! ∂n = (∂T − (∂T/∂V_a) ∂V_a)/(∂T/∂n). The result's derivative part is A = ∂F/∂X, exact up to
//! rounding (no finite differences). `Dual<0>` is the plain-value evaluation. With QP
//! allocation the step allocates by the QP's map for its active set at the trim
//! (`qp`: found when the loop is built, reported by [`ClosedLoop::qp_trim`]).
//!
//! The law's model and the plant may differ (Monte Carlo over parameter uncertainty: the
//! controller keeps the nominal model); propeller data and geometry are the same in both.

use super::operating::OperatingPoint;
use super::StabilityError;
use crate::allocation::ActiveSetMap;
use crate::allocation::{Bound, Identified, QpConfig};
use crate::model::VehicleModel;
use crate::scenario::{Allocation, ControllerSpec, Evaluation, Scenario};
use crate::sim::step::{step, Models, Sample, StepWork};
use crate::sim::work_pool;
use crate::sim::Setup;
use fathom_control::Dual;
use fathom_control::{Controller, LawScalar, Structure};
use nalgebra::{DMatrix, DVector};
use std::sync::Arc;

/// Run `$body` with the const `$n` set to a dual width ≥ `$dim` (8, 16, 24, 32 or 64; 24 for
/// the 18 states of a 6-DOF vehicle under the α-UDE, which 32 would carry with 14 zeros).
macro_rules! with_width {
    ($dim:expr, $n:ident => $body:expr) => {{
        let dim = $dim;
        if dim <= 8 {
            const $n: usize = 8;
            $body
        } else if dim <= 16 {
            const $n: usize = 16;
            $body
        } else if dim <= 24 {
            const $n: usize = 24;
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
/// verdict): an inverse allocation that did not resolve. The QP allocation is linearized by
/// its active-set map (`qp`).
pub fn refuse_unlinearized(setup: &Setup) -> Result<(), StabilityError> {
    match (setup.allocation, &setup.inverse) {
        (Allocation::Inverse | Allocation::PseudoInverse, Some(_)) | (Allocation::Qp, _) => Ok(()),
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
    /// The allocated thrusts of the free thrusters (before inversion), N.
    pub t_free: Vec<Dual<N>>,
    /// Per thruster: held at its speed limit (pseudo-inverse allocation: the thrust clipped).
    pub clipped: Vec<bool>,
}

/// The thrusters at one closed-loop state: speeds (rev/s), thrusts (N), the names of those
/// clipped at their limit.
struct Thrusters {
    speeds: Vec<f64>,
    thrusts: Vec<f64>,
    clipped: Vec<String>,
}

/// The registered controller `controller` names, on `structure`.
fn registered_law(
    controller: &ControllerSpec,
    structure: Structure,
) -> Result<Box<dyn Controller>, StabilityError> {
    crate::scenario::controllers::build(controller, structure).ok_or_else(|| {
        StabilityError::Input(format!(
            "controller `{}`: type `{}` is not registered",
            controller.name, controller.kind
        ))
    })
}

/// The trim's base tolerance on ‖F‖∞ (see [`ClosedLoop::trim_tolerance`]).
pub const TRIM_TOL: f64 = 1e-10;
/// A Newton step below this (relative to 1 + ‖X‖∞) at a failed line search means the trim
/// is at F's rounding floor.
pub const TRIM_STEP_TOL: f64 = 1e-9;
/// … provided the residual is at most this.
pub const TRIM_STAGNATION_RESIDUAL: f64 = 1e-6;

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
    /// The final residual ‖F‖∞ over the solved rows.
    pub residual: f64,
    /// The thrusters clipped at their limit at the trim (pseudo-inverse allocation; they run
    /// at their limit speed, which the linearization holds constant).
    pub clipped: Vec<String>,
}

/// The closed loop of one controller at one operating point.
pub struct ClosedLoop<'a> {
    /// The vehicle that moves.
    pub plant: &'a dyn VehicleModel,
    /// The model the controller believes in (terms, τ_fix, thrust inversion).
    pub law_model: &'a dyn VehicleModel,
    /// The scenario resolved on the law's model (structure, allocation).
    pub setup: Setup,
    /// The controller (any registered [`fathom_control::ControlLaw`]).
    pub law: Arc<dyn Controller>,
    /// The operating point (η_d, d₀, fixed-thruster speeds) it is linearized at.
    pub op: OperatingPoint,
    /// ZOH or per-stage (for the discrete-time view).
    pub evaluation: Evaluation,
    plant_m_inv: Vec<f64>,
    plant_b: Vec<f64>,
    /// With QP allocation: the map of the QP's active set the step allocates by.
    active: Option<ActiveSetMap>,
    /// With QP allocation: the active set at the trim (`qp::fix_active_set`).
    qp: Option<QpTrim>,
}

impl<'a> ClosedLoop<'a> {
    /// [`ClosedLoop::new`] before its QP active set is fixed (`construct.rs` fixes it).
    pub(crate) fn unfixed(
        plant: &'a dyn VehicleModel,
        law_model: &'a dyn VehicleModel,
        scenario: &Scenario,
        controller: &ControllerSpec,
        op: OperatingPoint,
    ) -> Result<Self, StabilityError> {
        ClosedLoop::unfixed_with(plant, law_model, scenario, op, |structure| {
            registered_law(controller, structure)
        })
    }

    /// [`ClosedLoop::unfixed`] with the law made by `make_law` from the scenario's PFL
    /// structure on `law_model`.
    pub(crate) fn unfixed_with(
        plant: &'a dyn VehicleModel,
        law_model: &'a dyn VehicleModel,
        scenario: &Scenario,
        op: OperatingPoint,
        make_law: impl FnOnce(Structure) -> Result<Box<dyn Controller>, StabilityError>,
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
        let law: Arc<dyn Controller> = make_law(setup.structure.clone())?.into();
        crate::sim::check_law(law.as_ref(), &setup)
            .map_err(|e| StabilityError::Input(e.to_string()))?;
        let mut plant_m_inv = vec![0.0; setup.nd * setup.nd];
        plant.mass_matrix_inv(&mut plant_m_inv);
        let mut plant_b = vec![0.0; setup.nd * setup.nt];
        plant.configuration_matrix(&mut plant_b);
        let cl = ClosedLoop {
            plant,
            law_model,
            setup,
            law,
            op,
            evaluation: scenario.evaluation,
            plant_m_inv,
            plant_b,
            active: None,
            qp: None,
        };
        Ok(cl)
    }

    /// Record the QP's active set at the trim.
    pub(crate) fn set_qp_trim(&mut self, qp: QpTrim) {
        self.qp = Some(qp);
    }

    /// The same loop at another operating point `op` (same fixed-speed thrusters), keeping
    /// the QP's active set of this loop (no new active-set search).
    pub fn at(&self, op: OperatingPoint) -> Result<Self, StabilityError> {
        let setup = self.setup.clone();
        let law = Arc::clone(&self.law);
        if op.eta_d.len() != setup.nd || op.d0.len() != setup.nd {
            return Err(StabilityError::Input(
                "operating point does not fit the model".into(),
            ));
        }
        Ok(ClosedLoop {
            plant: self.plant,
            law_model: self.law_model,
            setup,
            law,
            op,
            evaluation: self.evaluation,
            plant_m_inv: self.plant_m_inv.clone(),
            plant_b: self.plant_b.clone(),
            active: self.active.clone(),
            qp: self.qp.clone(),
        })
    }

    /// Allocate by the QP map `map` (a fixed active set) from now on.
    pub(crate) fn set_active_set(&mut self, map: Option<ActiveSetMap>) {
        self.active = map;
    }

    /// The QP's active set at the trim (`None` without QP allocation).
    pub fn qp_trim(&self) -> Option<&QpTrim> {
        self.qp.as_ref()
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

    /// The one control step of [`crate::sim::step`] at (x, z, mem) on dual numbers (law on
    /// the controller's model, accelerometer and produced thrust on the plant). `warm`:
    /// thrust-inversion warm starts (nt), updated.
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
        let eta_d: Vec<Dual<N>> = self.op.eta_d.iter().map(|&v| Dual::constant(v)).collect();
        self.command_at(&eta_d, x, z, mem, continuous, warm, None)
    }

    /// [`ClosedLoop::command`] with the reference η_d given as duals (for ∂/∂η_d), in the
    /// buffers `work` if given (sized for this loop's set-up and reset), else in buffers of
    /// this thread's pool (`crate::sim::work_pool`).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn command_at<const N: usize>(
        &self,
        eta_d: &[Dual<N>],
        x: &[Dual<N>],
        z: &[Dual<N>],
        mem: &[Dual<N>],
        continuous: bool,
        warm: &mut [f64],
        work: Option<&mut StepWork<Dual<N>>>,
    ) -> Result<Command<N>, StabilityError>
    where
        Dual<N>: LawScalar,
    {
        let Some(w) = work else {
            let mut w = work_pool::take::<Dual<N>>(&self.setup);
            let out = self.command_at(eta_d, x, z, mem, continuous, warm, Some(&mut w));
            work_pool::give(w);
            return out;
        };
        let s = &self.setup;
        let nd = s.nd;
        let zeros = vec![Dual::<N>::constant(0.0); nd];
        let sample = Sample {
            eta_d,
            eta_d_dot: &zeros,
            eta_d_ddot: &zeros,
            d: &self.op.d0,
        };
        let models = Models {
            law: self.law_model,
            plant: self.plant,
            plant_b: &self.plant_b,
        };
        w.active_set = self.active.clone();
        step(
            models,
            s,
            self.law.as_ref(),
            &sample,
            x,
            z,
            mem,
            continuous,
            warm,
            w,
        )
        .map_err(StabilityError::Step)?;
        let plant_acc = if self.law.n_memory() > 0 {
            self.law
                .structure()
                .controlled
                .iter()
                .map(|&c| w.plant_acc[c])
                .collect()
        } else {
            Vec::new()
        };
        Ok(Command {
            t_free: w.t_free.clone(),
            clipped: w.saturated.clone(),
            n: w.n.clone(),
            zdot: w.out.zdot[..self.law.n_states()].to_vec(),
            plant_acc,
        })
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
                if (nd..2 * nd).contains(&i) {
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
        self.speeds_clipped(y, warm).map(|p| (p.speeds, p.thrusts))
    }

    /// [`ClosedLoop::speeds`] and [`ClosedLoop::clipped`] from one evaluation.
    fn speeds_clipped(&self, y: &[f64], warm: &mut [f64]) -> Result<Thrusters, StabilityError> {
        let ns = self.setup.ns;
        let yd: Vec<Dual<0>> = y.iter().map(|&v| Dual::constant(v)).collect();
        let cmd = self.command(&yd[..ns], &yd[ns..], &[], true, warm)?;
        let n = values(&cmd.n);
        let mut va = vec![0.0; self.setup.nt];
        self.plant.inflow(&y[..ns], &mut va);
        let t = (0..self.setup.nt)
            .map(|k| self.plant.thrust(k, n[k], va[k]))
            .collect();
        let clipped = (self.setup.thruster_names.iter().zip(&cmd.clipped))
            .filter(|(_, &c)| c)
            .map(|(name, _)| name.clone())
            .collect();
        Ok(Thrusters {
            speeds: n,
            thrusts: t,
            clipped,
        })
    }

    /// The names of the thrusters clipped at their limit at X (continuous view).
    pub fn clipped(&self, y: &[f64], warm: &mut [f64]) -> Result<Vec<String>, StabilityError> {
        self.speeds_clipped(y, warm).map(|p| p.clipped)
    }

    /// The allocated thrusts of the free thrusters at X (continuous view), N.
    pub fn free_thrusts(&self, y: &[f64], warm: &mut [f64]) -> Result<Vec<f64>, StabilityError> {
        let ns = self.setup.ns;
        let yd: Vec<Dual<0>> = y.iter().map(|&v| Dual::constant(v)).collect();
        let cmd = self.command(&yd[..ns], &yd[ns..], &[], true, warm)?;
        Ok(values(&cmd.t_free))
    }

    /// The free thrusts at X (N) and their derivatives with respect to the reference
    /// ∂T_free/∂η_d at fixed X (n_free × nd, row-major): the initial demand of a reference
    /// step, by dual numbers through the one control step.
    pub fn demand_sensitivity(
        &self,
        y: &[f64],
        warm: &mut [f64],
    ) -> Result<(Vec<f64>, Vec<f64>), StabilityError> {
        let (ns, nd) = (self.setup.ns, self.setup.nd);
        with_width!(nd, W => {
            let xs: Vec<Dual<W>> = y.iter().map(|&v| Dual::constant(v)).collect();
            let eta_d = seed::<W>(&self.op.eta_d);
            let cmd = self.command_at(&eta_d, &xs[..ns], &xs[ns..], &[], true, warm, None)?;
            let v = values(&cmd.t_free);
            let d = cmd.t_free.iter().flat_map(|t| t.d[..nd].to_vec()).collect();
            Ok((v, d))
        })
    }

    /// Initial guess of the trim: controlled positions at η_d, everything else 0.
    fn initial_guess(&self) -> Vec<f64> {
        let (nd, ns) = (self.setup.nd, self.setup.ns);
        let mut y = vec![0.0; self.n_states()];
        for &c in &self.setup.structure.controlled {
            y[c] = self.op.eta_d[c];
        }
        // The law's states at rest there: g(η_d) = Λ(η_d, 0), held against d₀.
        let (mut mt, mut g) = (vec![0.0; nd * nd], vec![0.0; nd]);
        self.law_model.fl_terms(&y[..ns], &mut mt, &mut g);
        let hold: Vec<f64> = g.iter().zip(&self.op.d0).map(|(g, d)| g - d).collect();
        if g.iter().all(|v| v.is_finite()) {
            self.law.trim_guess(&g, &hold, &mut y[ns..]);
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

    /// The residual ‖F‖∞ at which the trim is converged: [`TRIM_TOL`] plus the floor the
    /// thrust inversion puts under F. The inversion stops once |T_k − T_k,d| ≤
    /// [`fathom_control::THRUST_TOL`] (N), so the plant's accelerations carry an error up to
    /// THRUST_TOL · max_i Σ_k |(M⁻¹B)_ik| that no Newton step can remove (on a 1.2 kg vehicle
    /// with I_yy − M_qdot = 6e-3 kg·m² it is ≈ 1.7e-7 rad/s², far above 1e-10).
    pub fn trim_tolerance(&self) -> f64 {
        let (nd, nt) = (self.setup.nd, self.setup.nt);
        let mut floor = 0.0_f64;
        for i in 0..nd {
            let mut row = 0.0;
            for k in 0..nt {
                let mut mb = 0.0;
                for j in 0..nd {
                    mb += self.plant_m_inv[i * nd + j] * self.plant_b[j * nt + k];
                }
                row += mb.abs();
            }
            floor = floor.max(row);
        }
        TRIM_TOL + 2.0 * fathom_control::THRUST_TOL * floor
    }

    /// The steady motion: damped Newton on F(X) = 0 over every component except the free
    /// positions whose column of A is identically zero (nothing depends on them — x of the
    /// testbed, whose row ẋ = u cos θ + w sin θ is non-zero in steady forward motion; those
    /// rows and unknowns are excluded, the trim is a steady motion). Converged when
    /// ‖F‖∞ ≤ [`Self::trim_tolerance`] on the solved rows (then polished by up to two more
    /// steps; a polishing step whose line search fails keeps the converged point). Also
    /// converged when the line search fails at a point where the Newton step itself is below
    /// [`TRIM_STEP_TOL`]·(1 + ‖X‖∞) and ‖F‖∞ ≤ [`TRIM_STAGNATION_RESIDUAL`] (F is at its
    /// rounding floor: Newton's step estimates the distance to the solution). Error otherwise
    /// (after 100 iterations or a failed line search), with the residual, the Newton step and
    /// the step lengths tried.
    ///
    /// With motor lags every trial point is projected onto ṅ = 0 (each speed state set to
    /// its command, [`seed_speed_states`]), so Newton runs on the reduced
    /// system F_x(x, n_cmd(x)) (its step is the full step's x part, by the Schur complement
    /// of the speed block −I/T_m). Without it the speed states take the linearized step of
    /// T(n), which is useless when a speed must change sign (∂T/∂n = 0 at n = 0): on the lag
    /// spec the vertical speeds go from −15 to +15/+22 rev/s and the line search stalled at
    /// ‖F‖∞ ≈ 0.08.
    pub fn trim(&self) -> Result<Trim, StabilityError> {
        self.trim_from(&self.initial_guess())
    }

    /// [`Self::trim`] with Newton started at `guess` (ns + nz values; the positions of the
    /// free integrators are kept as given) instead of the cold guess (the controlled
    /// positions at their references, everything else 0): a continuation from a nearby
    /// trim, as the saturation margins' search uses where the cold start fails.
    pub fn trim_from(&self, guess: &[f64]) -> Result<Trim, StabilityError> {
        let ny = self.n_states();
        let nd = self.setup.nd;
        if guess.len() != ny {
            return Err(StabilityError::Input(format!(
                "a trim's initial guess has {} values, the closed loop {ny} states",
                guess.len()
            )));
        }
        let mut y = guess.to_vec();
        let mut warm = self.initial_warm();
        seed_speed_states(self, &mut y, &mut warm)?;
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
        let tol = self.trim_tolerance();
        let mut iterations = 0;
        let (mut polish, mut polish_failed, mut stagnated) = (0, false, false);
        loop {
            let (f, a) = self.jacobian(&y, &mut warm)?;
            let r = norm(&f);
            if !r.is_finite() {
                return Err(StabilityError::Trim(format!(
                    "non-finite residual after {iterations} iterations"
                )));
            }
            // Converged at `tol`; up to two more Newton steps polish the result to rounding.
            if (r <= tol && (r <= 1e-14 || polish >= 2 || polish_failed)) || stagnated {
                let Thrusters {
                    speeds,
                    thrusts,
                    clipped,
                } = self.speeds_clipped(&y, &mut warm)?;
                let memory = self.trim_memory(&y, &mut warm)?;
                return Ok(Trim {
                    clipped,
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
                    "Newton did not converge in 100 iterations (residual ‖F‖∞ = {r:.3e}, \
                     tolerance {tol:.1e})"
                )));
            }
            if r <= tol {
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
                // Motor lags: back onto ṅ = 0 (speeds = commands), see the doc above.
                let projected = seed_speed_states(self, &mut yt, &mut wt);
                if let Ok(ft) = projected.and_then(|()| self.residual(&yt, &mut wt)) {
                    let rt = keep.iter().map(|&i| ft[i].abs()).fold(0.0, f64::max);
                    if rt.is_finite() && (rt < r || (rt <= tol && r > tol)) {
                        y = yt;
                        warm = wt;
                        accepted = true;
                        break;
                    }
                }
                lam *= 0.5;
            }
            let step_norm = step.amax();
            let y_norm = y.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            if !accepted && r <= tol {
                polish_failed = true;
            } else if !accepted
                && step_norm <= TRIM_STEP_TOL * (1.0 + y_norm)
                && r <= TRIM_STAGNATION_RESIDUAL
            {
                stagnated = true;
            } else if !accepted {
                return Err(StabilityError::Trim(format!(
                    "Newton line search failed at iteration {iterations}: residual ‖F‖∞ = \
                     {r:.3e} (tolerance {tol:.1e}), Newton step ‖ΔX‖∞ = {step_norm:.3e}; tried \
                     step lengths 1, 1/2, …, 1/1024 along it, none lowered the residual"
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

/// The QP at the trim.
#[derive(Clone, Debug, PartialEq)]
pub struct QpTrim {
    /// The QP's configuration (B, roles, slack weights Q) on the scenario's model.
    pub config: QpConfig,
    /// The active set and the map's solution at the trim's demand.
    pub identified: Identified,
    /// Trims solved until the active set reproduced itself.
    pub rounds: usize,
    /// ε = ‖E‖₂ on the controlled rows (module doc).
    pub bias: f64,
    /// Thruster index per entry of the active set.
    pub free: Vec<usize>,
    /// The closed-loop state of the trim at that active set (ns + nz).
    pub state: Vec<f64>,
}

impl QpTrim {
    /// Per thruster (spec order): `Some(bound)` for a free thruster, `None` for a fixed one.
    pub fn bounds(&self, nt: usize) -> Vec<Option<Bound>> {
        let mut v = vec![None; nt];
        for (j, &k) in self.free.iter().enumerate() {
            v[k] = Some(self.identified.map.set.bounds[j]);
        }
        v
    }
}

/// Start the trim's speed states at the commands the loop gives at `y` (a few fixed-point
/// passes, since the command depends on the thrust the speeds make): a speed state left at 0
/// would make ∂T/∂n = 0 and the Newton system singular. The trim also projects every trial
/// point of its line search with it (onto ṅ = 0, see [`ClosedLoop::trim`]). No-op without
/// motor lags.
pub(crate) fn seed_speed_states(
    cl: &ClosedLoop<'_>,
    y: &mut [f64],
    warm: &mut [f64],
) -> Result<(), StabilityError> {
    let states = &cl.setup.speed_state;
    if states.iter().all(Option::is_none) {
        return Ok(());
    }
    for _ in 0..3 {
        let (n, _) = cl.speeds(y, warm)?;
        for (k, s) in states.iter().enumerate() {
            if let Some(i) = *s {
                y[i] = n[k];
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod reuse_tests {
    //! The per-thread [`StepWork`] pool (`crate::sim::work_pool`) changes no result.
    use super::*;
    use std::path::Path;

    fn bits<const N: usize>(c: &Command<N>) -> Vec<u64> {
        [&c.t_free, &c.n, &c.zdot, &c.plant_acc]
            .iter()
            .flat_map(|v| v.iter())
            .flat_map(|d| std::iter::once(d.v).chain(d.d))
            .map(f64::to_bits)
            .collect()
    }

    /// The BlueROV2 with its T200 tables, its stability scenario, and their set-up.
    fn t200_hold() -> (Box<dyn VehicleModel>, Scenario, Setup) {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let model = crate::load_model(&root.join("specs/bluerov2_heavy_t200.toml"), None).unwrap();
        let scenario =
            crate::scenario::load(&root.join("scenarios/stability/bluerov2_t200_hold.toml"))
                .unwrap();
        let setup = Setup::new(model.as_ref(), &scenario).unwrap();
        (model, scenario, setup)
    }

    /// For both controllers of the BlueROV2 T200 stability scenario, a command in buffers
    /// that served another state first and were then filled with NaN and reset has the bits
    /// of one in fresh buffers, and so has the pool's (twice, so the second is a reuse).
    #[test]
    fn a_reused_step_work_gives_a_fresh_ones_bits() {
        let (model, scenario, setup) = t200_hold();
        for c in &scenario.controllers {
            let op = OperatingPoint::at_start(&setup);
            let cl = ClosedLoop::new(model.as_ref(), model.as_ref(), &scenario, c, op).unwrap();
            let ns = cl.setup.ns;
            let y = cl.initial_guess();
            let mut other = y.clone();
            for (i, v) in other.iter_mut().enumerate() {
                *v += 0.05 * (i as f64 + 1.0);
            }
            let eta_d: Vec<Dual<32>> = cl.op.eta_d.iter().map(|&v| Dual::constant(v)).collect();
            let run = |w: &mut StepWork<Dual<32>>, y: &[f64]| {
                let yd = seed::<32>(y);
                let mut warm = cl.initial_warm();
                cl.command_at(&eta_d, &yd[..ns], &yd[ns..], &[], true, &mut warm, Some(w))
                    .unwrap()
            };
            let fresh = bits(&run(&mut StepWork::new(&cl.setup, None), &y));
            let mut w = StepWork::new(&cl.setup, None);
            run(&mut w, &other);
            w.poison();
            w.reset();
            assert_eq!(
                bits(&run(&mut w, &y)),
                fresh,
                "{}: poisoned and reset",
                c.name
            );
            for round in 0..2 {
                let yd = seed::<32>(&y);
                let mut warm = cl.initial_warm();
                let pooled = cl.command::<32>(&yd[..ns], &yd[ns..], &[], true, &mut warm);
                assert_eq!(
                    bits(&pooled.unwrap()),
                    fresh,
                    "{}: pool, round {round}",
                    c.name
                );
            }
        }
    }

    /// The dual width changes no bit of the Jacobian: for both controllers of the BlueROV2
    /// T200 stability scenario (12 and 18 closed-loop states), F and ∂F/∂X in the width
    /// `jacobian` picks (16, 24) equal those of every wider one.
    #[test]
    fn the_dual_width_changes_no_bit_of_the_jacobian() {
        let (model, scenario, setup) = t200_hold();
        let mut dims = Vec::new();
        for c in &scenario.controllers {
            let op = OperatingPoint::at_start(&setup);
            let cl = ClosedLoop::new(model.as_ref(), model.as_ref(), &scenario, c, op).unwrap();
            let ny = cl.n_states();
            dims.push(ny);
            let mut y = cl.initial_guess();
            for (i, v) in y.iter_mut().enumerate() {
                *v += 0.01 * (i as f64 + 1.0);
            }
            fn at<const W: usize>(cl: &ClosedLoop<'_>, y: &[f64], ny: usize) -> Vec<u64>
            where
                Dual<W>: LawScalar,
            {
                let mut warm = cl.initial_warm();
                let out = cl.rhs::<W>(&seed::<W>(y), &mut warm).unwrap();
                let (f, a) = split(&out, ny);
                f.iter().chain(a.iter()).map(|v| v.to_bits()).collect()
            }
            let (f, a) = cl.jacobian(&y, &mut cl.initial_warm()).unwrap();
            let picked: Vec<u64> = f.iter().chain(a.iter()).map(|v| v.to_bits()).collect();
            assert_eq!(picked, at::<64>(&cl, &y, ny), "{}", c.name);
            assert_eq!(picked, at::<32>(&cl, &y, ny), "{}", c.name);
            if ny <= 24 {
                assert_eq!(picked, at::<24>(&cl, &y, ny), "{}", c.name);
            }
            assert!(a.iter().any(|v| *v != 0.0));
        }
        dims.sort_unstable();
        assert_eq!(dims, [12, 18]);
    }
}
