//! The closed loop with QP allocation: the QP's active set at the trim, and the pole
//! tolerance its slack bias predicts.
//!
//! At a trim the QP's active set is fixed (which free thrusters sit at which bound), and the
//! QP's solution follows the linear map of that active set
//! ([`crate::allocation::active_set`]); the linearization runs the control step with that map
//! on dual numbers. The active set depends on the trim and the trim on the map, so
//! [`fix_active_set`] iterates: trim with the candidate map (first: no bound active), solve
//! the QP once at the trim with the simulator's own clarabel allocator (the control step on
//! `f64`), identify its active set ([`crate::allocation::active_set::identify`]: clarabel's
//! flags checked by the KKT conditions of the exact map), and repeat until the active set
//! reproduces itself (at most [`MAX_ROUNDS`] rounds).
//!
//! # The slack bias and the pole tolerance
//! The map achieves (I − E) τ on the controlled rows instead of τ, E = (I + G Q)⁻¹,
//! G = B_F W⁻¹ B_Fᵀ, ε = ‖E‖₂ ≈ w/(q σ_min²). The law's PD part is then scaled by (1 − ε):
//! per controlled DOF the closed-loop error polynomial s² + k_d s + k_p becomes
//! s² + (1 − ε)(k_d s + k_p) (the term E·∂Λ/∂x enters at the same order). A simple root
//! moves by ε|λ|²/|λ₁ − λ₂|, a double root (k_d² = 4 k_p, critically damped) by |λ|√ε.
//! [`design_tolerance`] therefore computes, for every designed pair, the roots of
//! s² + (1 ± ε)(k_d s + k_p) exactly, takes the largest displacement δ relative to
//! 1 + |λ_d|, and widens the match tolerance by [`BIAS_SAFETY`]·δ. Other controlled poles
//! (the α-UDE's filter poles −1/τ_d) move by ε|λ| when simple, by up to |λ|√ε when the
//! design repeats them (equal filter poles of two DOFs couple through E's off-diagonal), and
//! by up to min(|λ|√ε, ε|λ|²/δ) when another designed pole lies δ < 1 % of |λ| away. A law
//! whose poles depend on the vehicle (the PID family) has its poles recomputed on the design
//! model that the biased force (1 ∓ ε) τ drives (its matrices divided by 1 ∓ ε).

use super::closed_loop::{ClosedLoop, QpTrim, Trim};
use super::spectrum::ModeKind;
use super::StabilityError;
use crate::allocation::active_set::{identify, ActiveSet, ActiveSetMap, Identified};
use crate::allocation::{qp_config, Allocation, Allocator, QpConfig, QpSettings};
use crate::sim::step::{step, Models, Qp, Sample, StepWork};

/// Most active-set rounds of [`fix_active_set`].
pub const MAX_ROUNDS: usize = 8;

/// Factor on the predicted pole displacement in [`design_tolerance`]: the cross-couplings of
/// E (through M⁻¹ E M and E ∂Λ/∂x) are of the same order as the scalar model's, so the
/// scalar prediction is widened by this much.
pub const BIAS_SAFETY: f64 = 4.0;

/// The QP solved by clarabel at X (the control step on `f64` with the simulator's allocator),
/// with its active set identified. clarabel alone (the allocator's exact shortcut off), so
/// that the identified map is checked against an independent solver (`|T − T_clarabel|`).
pub fn qp_at(
    cl: &ClosedLoop<'_>,
    config: &QpConfig,
    trim: &Trim,
) -> Result<Identified, StabilityError> {
    let s = &cl.setup;
    let (nd, nt, ns) = (s.nd, s.nt, s.ns);
    let fixed: Vec<bool> = s.fixed_speed.iter().map(Option::is_some).collect();
    let allocator = Allocator::for_model_with_priority(
        cl.law_model,
        &fixed,
        &s.priority,
        QpSettings {
            shortcut: false,
            ..QpSettings::default()
        },
    )
    .map_err(|e| StabilityError::Input(format!("QP allocation: {e}")))?;
    let qp = Qp {
        allocator,
        tau_d: vec![0.0; nd],
        limits: vec![(f64::NEG_INFINITY, f64::INFINITY); nt],
        fixed: vec![0.0; nt],
        out: Allocation::new(nd, nt),
        limit_table: None,
    };
    let mut w = StepWork::<f64>::new(s, Some(qp));
    let zeros = vec![0.0; nd];
    let sample = Sample {
        eta_d: &cl.op.eta_d,
        eta_d_dot: &zeros,
        eta_d_ddot: &zeros,
        d: &cl.op.d0,
    };
    let mut plant_b = vec![0.0; nd * nt];
    cl.plant.configuration_matrix(&mut plant_b);
    let models = Models {
        law: cl.law_model,
        plant: cl.plant,
        plant_b: &plant_b,
    };
    let mut warm = trim.speeds.clone();
    let y = &trim.state;
    step(
        models,
        s,
        cl.law.as_ref(),
        &sample,
        &y[..ns],
        &y[ns..],
        &[],
        true,
        &mut warm,
        &mut w,
    )
    .map_err(|e| StabilityError::Evaluation(format!("the QP at the trim: {e}")))?;
    let qp = w.qp.as_ref().expect("the QP was given");
    identify(config, &qp.tau_d, &qp.limits, &qp.fixed, &qp.out)
        .map_err(|e| StabilityError::Evaluation(format!("the QP's active set at the trim: {e}")))
}

/// Find the QP's active set at the trim and install its map in `cl` (module doc).
pub fn fix_active_set(cl: &mut ClosedLoop<'_>) -> Result<QpTrim, StabilityError> {
    let s = &cl.setup;
    let fixed: Vec<bool> = s.fixed_speed.iter().map(Option::is_some).collect();
    let config = qp_config(cl.law_model, &fixed, &s.priority)
        .map_err(|e| StabilityError::Input(format!("QP allocation: {e}")))?;
    let free = config.free();
    let mut set = ActiveSet::all_free(free.len());
    let controlled = s.structure.controlled.clone();
    for round in 1..=MAX_ROUNDS {
        let map = ActiveSetMap::new(&config, &set)
            .map_err(|e| StabilityError::Evaluation(e.to_string()))?;
        cl.set_active_set(Some(map));
        let trim = cl.trim()?;
        let id = qp_at(cl, &config, &trim)?;
        if id.map.set == set {
            let bias = id.map.bias(&controlled);
            return Ok(QpTrim {
                config,
                identified: id,
                rounds: round,
                bias,
                free,
                state: trim.state,
            });
        }
        set = id.map.set.clone();
    }
    Err(StabilityError::Trim(format!(
        "the QP's active set did not settle in {MAX_ROUNDS} trims (it changes with the trim it produces)"
    )))
}

/// The designed-pole match tolerance of a QP loop: `tol` plus [`BIAS_SAFETY`] times the
/// largest predicted displacement of a designed pole under the slack bias ε, relative to
/// 1 + |λ_d| (module doc). `tol` itself for a loop without QP or ε = 0.
pub fn design_tolerance(cl: &ClosedLoop<'_>, tol: f64) -> f64 {
    let Some(q) = cl.qp_trim() else {
        return tol;
    };
    let eps = q.bias;
    if !(eps > 0.0) {
        return tol;
    }
    // The design model at the QP's trim, for a law whose poles depend on the vehicle
    // (unknown if it cannot be evaluated there: the analysis reports that failure itself).
    let design = super::design::design_model(cl, &q.state)
        .unwrap_or_else(|_| fathom_control::DesignModel::unknown(cl.setup.nd));
    let poles = cl.law.designed_poles(
        &cl.setup.dof_names,
        &design,
        &super::spectrum::eigenvalues_of,
    );
    let mut worst: f64 = 0.0;
    for dof in &cl.setup.dof_names {
        let pair: Vec<(f64, f64)> = poles
            .iter()
            .filter(|p| p.kind == ModeKind::Designed && &p.dof == dof)
            .map(|p| (p.re, p.im))
            .collect();
        if pair.len() == 2 {
            // s² + k_d s + k_p with roots λ₁, λ₂ (a conjugate pair or two real roots).
            let kd = -(pair[0].0 + pair[1].0);
            let kp = pair[0].0 * pair[1].0 - pair[0].1 * pair[1].1;
            for sign in [-1.0, 1.0] {
                let g = 1.0 + sign * eps;
                let moved = quadratic_roots(g * kd, g * kp);
                for &(re, im) in &pair {
                    let d = moved
                        .iter()
                        .map(|&(r2, i2)| (re - r2).hypot(im - i2))
                        .fold(f64::INFINITY, f64::min);
                    worst = worst.max(d / (1.0 + re.hypot(im)));
                }
            }
        }
    }
    // A law whose poles depend on the vehicle (the PID family): the achieved force (1 ∓ ε) τ
    // is the design model's vehicle with its inertia, damping and stiffness divided by 1 ∓ ε.
    for sign in [-1.0, 1.0] {
        let moved = cl.law.designed_poles(
            &cl.setup.dof_names,
            &design.scaled(1.0 / (1.0 + sign * eps)),
            &super::spectrum::eigenvalues_of,
        );
        for p in poles.iter().filter(|p| p.kind.is_controlled()) {
            let d = moved
                .iter()
                .filter(|q| q.dof == p.dof && q.kind == p.kind)
                .map(|q| (p.re - q.re).hypot(p.im - q.im))
                .fold(f64::INFINITY, f64::min);
            if d.is_finite() {
                worst = worst.max(d / (1.0 + p.re.hypot(p.im)));
            }
        }
    }
    let controlled: Vec<_> = poles.iter().filter(|p| p.kind.is_controlled()).collect();
    for (i, p) in controlled.iter().enumerate() {
        let m = p.re.hypot(p.im);
        // A simple pole moves by O(ε|λ|); a pole that the design repeats (equal poles of
        // two DOFs, coupled through E's off-diagonal terms) by up to |λ|√ε, and one that
        // nearly repeats another (within 1 % of |λ|, δ apart) by up to min(|λ|√ε, ε|λ|²/δ).
        let delta = controlled
            .iter()
            .enumerate()
            .filter(|&(j, _)| j != i)
            .map(|(_, o)| (o.re - p.re).hypot(o.im - p.im))
            .fold(f64::INFINITY, f64::min);
        let d = if delta <= 1e-9 * (1.0 + m) {
            m * eps.sqrt()
        } else if delta < 1e-2 * m {
            (m * eps.sqrt()).min(eps * m * m / delta).max(eps * m)
        } else {
            eps * m
        };
        worst = worst.max(d / (1.0 + m));
    }
    tol + BIAS_SAFETY * worst
}

/// Roots of s² + b s + c.
fn quadratic_roots(b: f64, c: f64) -> [(f64, f64); 2] {
    let disc = b * b - 4.0 * c;
    if disc >= 0.0 {
        let r = disc.sqrt();
        [(-(b + r) / 2.0, 0.0), ((-b + r) / 2.0, 0.0)]
    } else {
        let i = (-disc).sqrt() / 2.0;
        [(-b / 2.0, i), (-b / 2.0, -i)]
    }
}
