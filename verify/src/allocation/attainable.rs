//! The attainable set of generalized forces A = {τ_fixed + B_free T : T_min ≤ T ≤ T_max}
//! (body frame; N, N·m), explored with small clarabel LPs.
//!
//! - [`dof_extents`]: for each DOF i, the largest and smallest τ_i in A with every other DOF
//!   held at its fixed-thruster value τ_j = τ_fixed,j (0 when no thruster is fixed): the force
//!   (moment) the vehicle can produce in that DOF alone. ±∞ when a thruster without a speed
//!   limit acts on the DOF.
//! - [`bounding_box`]: the smallest axis-aligned box containing A,
//!   τ_fixed,i + Σ_k min/max(B_ik T_min,k, B_ik T_max,k).
//! - [`attainable_fraction`]: the fraction of a grid of cell-centre points over that box that
//!   lies in A (each point decided by a feasibility LP).
//! - [`is_attainable`]: whether one demand τ lies in A (a feasibility LP, after the bounding
//!   box).
//! - [`condition_number`]: σ_max/σ_min of B_free restricted to the DOFs the free thrusters act
//!   on (rows of B_free that are not all zero), ∞ if that matrix does not have full row rank.

// Index loops over several parallel per-DOF / per-thruster arrays read clearer than zips.
#![allow(clippy::needless_range_loop)]

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use fathom_control::allocation::{AllocError, Layout, ThrusterRole};
use nalgebra::DMatrix;

/// Extent of one DOF in A.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Extent {
    /// Smallest attainable τ_i (−∞ if unbounded); `None` if no point of A has the other DOFs
    /// at their reference values.
    pub min: Option<f64>,
    /// Largest attainable τ_i (+∞ if unbounded).
    pub max: Option<f64>,
}

/// Result of [`attainable_fraction`].
#[derive(Clone, Debug, PartialEq)]
pub struct Fraction {
    /// Number of grid points per DOF (1 for a DOF whose box is a single value).
    pub points_per_dof: Vec<usize>,
    /// Points tested.
    pub points: usize,
    /// Points found attainable.
    pub attained: usize,
    /// Points where the LP ended neither solved nor infeasible (counted as not attained).
    pub undecided: usize,
}

impl Fraction {
    /// attained / points.
    pub fn fraction(&self) -> f64 {
        self.attained as f64 / self.points.max(1) as f64
    }
}

/// A feasibility / linear program over T_free with the equality rows of the non-zero rows of
/// B_free and the bound rows of the bounded free thrusters.
struct Lp {
    layout: Layout,
    /// DOF indices with a non-zero B_free row.
    rows: Vec<usize>,
    bounded: Vec<usize>,
}

impl Lp {
    fn new(b: &[f64], n_dof: usize, roles: &[ThrusterRole]) -> Result<Self, AllocError> {
        let layout = Layout::new(b, n_dof, roles)?;
        let rows = (0..n_dof)
            .filter(|&i| {
                layout
                    .free
                    .iter()
                    .any(|&k| layout.b[i * layout.nt + k] != 0.0)
            })
            .collect();
        let bounded = layout
            .free
            .iter()
            .copied()
            .filter(|&k| layout.bounded(k))
            .collect();
        Ok(Lp {
            layout,
            rows,
            bounded,
        })
    }

    /// Solve min qᵀT s.t. rows `eq` of B_free T = rhs_eq, bounds. Returns clarabel's status
    /// and T.
    fn solve(
        &self,
        q: &[f64],
        eq: &[usize],
        rhs_eq: &[f64],
        limits: &[(f64, f64)],
    ) -> Result<(SolverStatus, Vec<f64>), AllocError> {
        let l = &self.layout;
        let nf = l.free.len();
        let ne = eq.len();
        let nb = self.bounded.len();
        let m = ne + 2 * nb;
        let mut colptr = vec![0];
        let mut rowval = Vec::new();
        let mut nzval = Vec::new();
        for &k in &l.free {
            for (r, &i) in eq.iter().enumerate() {
                rowval.push(r);
                nzval.push(l.b[i * l.nt + k]);
            }
            if let Some(bi) = self.bounded.iter().position(|&x| x == k) {
                rowval.push(ne + 2 * bi);
                nzval.push(1.0);
                rowval.push(ne + 2 * bi + 1);
                nzval.push(-1.0);
            }
            colptr.push(rowval.len());
        }
        let a = CscMatrix::new(m, nf, colptr, rowval, nzval);
        let p = CscMatrix::new(nf, nf, vec![0; nf + 1], vec![], vec![]);
        let mut rhs = rhs_eq.to_vec();
        for &k in &self.bounded {
            rhs.push(limits[k].1);
            rhs.push(-limits[k].0);
        }
        let mut cones = Vec::new();
        if ne > 0 {
            cones.push(SupportedConeT::ZeroConeT(ne));
        }
        if nb > 0 {
            cones.push(SupportedConeT::NonnegativeConeT(2 * nb));
        }
        if m == 0 {
            // No constraint at all: the LP is unbounded unless q = 0.
            let status = if q.iter().all(|v| *v == 0.0) {
                SolverStatus::Solved
            } else {
                SolverStatus::DualInfeasible
            };
            return Ok((status, vec![0.0; nf]));
        }
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .max_iter(100)
            .build()
            .map_err(|e| AllocError::Setup(format!("clarabel settings: {e}")))?;
        let mut solver = DefaultSolver::new(&p, q, &a, &rhs, &cones, settings)
            .map_err(|e| AllocError::Setup(format!("clarabel: {e}")))?;
        solver.solve();
        Ok((solver.solution.status, solver.solution.x.clone()))
    }
}

/// Per-DOF extents of A (see the module docs). `b` nd×nt row-major, `limits`/`fixed` as for
/// [`super::Allocator::solve`].
pub fn dof_extents(
    b: &[f64],
    n_dof: usize,
    roles: &[ThrusterRole],
    limits: &[(f64, f64)],
    fixed: &[f64],
) -> Result<Vec<Extent>, AllocError> {
    let lp = Lp::new(b, n_dof, roles)?;
    let l = &lp.layout;
    l.check_inputs(&vec![0.0; n_dof], limits, fixed)?;
    let mut tau_fixed = vec![0.0; n_dof];
    l.tau_fixed(fixed, &mut tau_fixed);
    let mut out = Vec::with_capacity(n_dof);
    for i in 0..n_dof {
        if !lp.rows.contains(&i) {
            out.push(Extent {
                min: Some(tau_fixed[i]),
                max: Some(tau_fixed[i]),
            });
            continue;
        }
        let eq: Vec<usize> = lp.rows.iter().copied().filter(|&j| j != i).collect();
        let rhs = vec![0.0; eq.len()];
        let row: Vec<f64> = l.free.iter().map(|&k| l.b[i * l.nt + k]).collect();
        let mut ends = [None, None];
        for (e, sign) in [(0usize, 1.0), (1, -1.0)] {
            // e = 0: min τ_i (q = +row); e = 1: max τ_i (q = −row).
            let q: Vec<f64> = row.iter().map(|v| sign * v).collect();
            let (status, x) = lp.solve(&q, &eq, &rhs, limits)?;
            ends[e] = match status {
                SolverStatus::Solved | SolverStatus::AlmostSolved => {
                    Some(tau_fixed[i] + row.iter().zip(&x).map(|(r, t)| r * t).sum::<f64>())
                }
                SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => {
                    Some(if e == 0 {
                        f64::NEG_INFINITY
                    } else {
                        f64::INFINITY
                    })
                }
                SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => None,
                s => {
                    return Err(AllocError::Numerical(format!(
                        "extent LP for DOF {i} ended with clarabel status {s:?}"
                    )))
                }
            };
        }
        out.push(Extent {
            min: ends[0],
            max: ends[1],
        });
    }
    Ok(out)
}

/// The bounding box of A per DOF, (lo, hi); ±∞ where an unbounded thruster acts.
pub fn bounding_box(
    b: &[f64],
    n_dof: usize,
    roles: &[ThrusterRole],
    limits: &[(f64, f64)],
    fixed: &[f64],
) -> Result<Vec<(f64, f64)>, AllocError> {
    let l = Layout::new(b, n_dof, roles)?;
    l.check_inputs(&vec![0.0; n_dof], limits, fixed)?;
    let mut tau_fixed = vec![0.0; n_dof];
    l.tau_fixed(fixed, &mut tau_fixed);
    Ok((0..n_dof)
        .map(|i| {
            let (mut lo, mut hi) = (tau_fixed[i], tau_fixed[i]);
            for &k in &l.free {
                let bik = l.b[i * l.nt + k];
                if bik == 0.0 {
                    continue;
                }
                let (a, c) = (bik * limits[k].0, bik * limits[k].1);
                lo += a.min(c);
                hi += a.max(c);
            }
            (lo, hi)
        })
        .collect())
}

/// Is the demand `tau` (nd) in A? `Some(false)` when some DOF of `tau` lies outside the
/// [`bounding_box`] (certain: the box contains A) or the feasibility LP
/// {T : B_free T = τ − τ_fixed, T_min ≤ T ≤ T_max} is infeasible; `Some(true)` when the LP
/// finds such a T; `None` when the LP ends otherwise (undecided).
pub fn is_attainable(
    b: &[f64],
    n_dof: usize,
    roles: &[ThrusterRole],
    limits: &[(f64, f64)],
    fixed: &[f64],
    tau: &[f64],
) -> Result<Option<bool>, AllocError> {
    let bbox = bounding_box(b, n_dof, roles, limits, fixed)?;
    if tau.len() != n_dof || tau.iter().any(|v| !v.is_finite()) {
        return Err(AllocError::InvalidInput(format!(
            "the demand must be {n_dof} finite numbers, got {tau:?}"
        )));
    }
    if tau.iter().zip(&bbox).any(|(t, (lo, hi))| t < lo || t > hi) {
        return Ok(Some(false));
    }
    let lp = Lp::new(b, n_dof, roles)?;
    let l = &lp.layout;
    let mut tau_fixed = vec![0.0; n_dof];
    l.tau_fixed(fixed, &mut tau_fixed);
    // DOFs no free thruster acts on hold exactly their fixed value (the box is that point).
    let rhs: Vec<f64> = lp.rows.iter().map(|&i| tau[i] - tau_fixed[i]).collect();
    let q = vec![0.0; l.free.len()];
    let (status, _) = lp.solve(&q, &lp.rows, &rhs, limits)?;
    Ok(match status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => Some(true),
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => Some(false),
        _ => None,
    })
}

/// Fraction of a cell-centre grid over [`bounding_box`] that is attainable: at most
/// `max_points` points, 9 per DOF when 9^d ≤ `max_points` (d = DOFs whose box is not a single
/// value), else ⌊max_points^(1/d)⌋. `None` when the box is unbounded (an unbounded thruster:
/// every demand in the span is attainable).
pub fn attainable_fraction(
    b: &[f64],
    n_dof: usize,
    roles: &[ThrusterRole],
    limits: &[(f64, f64)],
    fixed: &[f64],
    max_points: usize,
) -> Result<Option<Fraction>, AllocError> {
    let bbox = bounding_box(b, n_dof, roles, limits, fixed)?;
    if bbox
        .iter()
        .any(|(lo, hi)| !(lo.is_finite() && hi.is_finite()))
    {
        return Ok(None);
    }
    let lp = Lp::new(b, n_dof, roles)?;
    let l = &lp.layout;
    let mut tau_fixed = vec![0.0; n_dof];
    l.tau_fixed(fixed, &mut tau_fixed);
    let spread: Vec<bool> = bbox
        .iter()
        .map(|(lo, hi)| hi - lo > 1e-12 * (1.0 + lo.abs().max(hi.abs())))
        .collect();
    let d = spread.iter().filter(|s| **s).count() as u32;
    let per = if d == 0 {
        1
    } else if 9usize.checked_pow(d).is_some_and(|v| v <= max_points) {
        9
    } else {
        let mut p = (max_points.max(1) as f64).powf(1.0 / d as f64).floor() as usize;
        while p > 1 && p.checked_pow(d).filter(|v| *v <= max_points).is_none() {
            p -= 1;
        }
        p.max(1)
    };
    let points_per_dof: Vec<usize> = spread.iter().map(|s| if *s { per } else { 1 }).collect();
    let total: usize = points_per_dof.iter().product();
    let mut idx = vec![0usize; n_dof];
    let (mut attained, mut undecided) = (0, 0);
    let q = vec![0.0; l.free.len()];
    let mut rhs = vec![0.0; lp.rows.len()];
    for _ in 0..total {
        let tau: Vec<f64> = (0..n_dof)
            .map(|i| {
                let (lo, hi) = bbox[i];
                if points_per_dof[i] == 1 {
                    0.5 * (lo + hi)
                } else {
                    lo + (idx[i] as f64 + 0.5) / points_per_dof[i] as f64 * (hi - lo)
                }
            })
            .collect();
        // DOFs no free thruster acts on must sit at their fixed value.
        let off_span = (0..n_dof)
            .filter(|i| !lp.rows.contains(i))
            .any(|i| (tau[i] - tau_fixed[i]).abs() > 1e-9 * (1.0 + tau_fixed[i].abs()));
        if !off_span {
            for (r, &i) in lp.rows.iter().enumerate() {
                rhs[r] = tau[i] - tau_fixed[i];
            }
            let (status, _) = lp.solve(&q, &lp.rows, &rhs, limits)?;
            match status {
                SolverStatus::Solved | SolverStatus::AlmostSolved => attained += 1,
                SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {}
                _ => undecided += 1,
            }
        }
        for i in 0..n_dof {
            idx[i] += 1;
            if idx[i] < points_per_dof[i] {
                break;
            }
            idx[i] = 0;
        }
    }
    Ok(Some(Fraction {
        points_per_dof,
        points: total,
        attained,
        undecided,
    }))
}

/// Condition number of B_free (see the module docs) and the DOF indices it was computed on.
pub fn condition_number(
    b: &[f64],
    n_dof: usize,
    roles: &[ThrusterRole],
) -> Result<(f64, Vec<usize>), AllocError> {
    let lp = Lp::new(b, n_dof, roles)?;
    let l = &lp.layout;
    let r = lp.rows.len();
    let nf = l.free.len();
    if r == 0 {
        return Ok((f64::INFINITY, lp.rows));
    }
    let m = DMatrix::from_fn(r, nf, |a, j| l.b[lp.rows[a] * l.nt + l.free[j]]);
    let sv = m.singular_values();
    let smax = sv.max();
    let smin = sv.min();
    let rank_tol = f64::EPSILON * smax * (r.max(nf) as f64);
    let kappa = if r > nf || smin <= rank_tol || smin.is_nan() {
        f64::INFINITY
    } else {
        smax / smin
    };
    Ok((kappa, lp.rows))
}

/// Everything `fathom allocate --attainable` reports about A, computed together.
#[derive(Clone, Debug, PartialEq)]
pub struct AttainableSet {
    /// [`dof_extents`], one per DOF.
    pub extents: Vec<Extent>,
    /// [`bounding_box`], (lo, hi) per DOF.
    pub bounding_box: Vec<(f64, f64)>,
    /// [`attainable_fraction`] over at most `max_points` grid points.
    pub fraction: Option<Fraction>,
    /// [`condition_number`] and the DOF indices it was computed on.
    pub condition_number: f64,
    /// The DOF indices (rows of B) the condition number was computed on.
    pub condition_dofs: Vec<usize>,
}

impl AttainableSet {
    /// Compute every part for B (`n_dof`×nt, row-major) and the thrusters' roles, limits
    /// and fixed thrusts (as for [`dof_extents`]).
    pub fn new(
        b: &[f64],
        n_dof: usize,
        roles: &[ThrusterRole],
        limits: &[(f64, f64)],
        fixed: &[f64],
        max_points: usize,
    ) -> Result<Self, AllocError> {
        let (condition_number, condition_dofs) = condition_number(b, n_dof, roles)?;
        Ok(AttainableSet {
            extents: dof_extents(b, n_dof, roles, limits, fixed)?,
            bounding_box: bounding_box(b, n_dof, roles, limits, fixed)?,
            fraction: attainable_fraction(b, n_dof, roles, limits, fixed, max_points)?,
            condition_number,
            condition_dofs,
        })
    }
}
