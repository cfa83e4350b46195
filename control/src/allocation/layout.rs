//! Types and checks every allocator shares: thruster roles, the result of one allocation, the
//! errors, and the validated configuration [`Layout`].

// Index loops over several parallel per-DOF / per-thruster arrays read clearer than zips.
#![allow(clippy::needless_range_loop)]

use alloc::format;
use alloc::string::String;
use alloc::vec;
use alloc::vec::Vec;
use core::fmt;

/// How the allocator treats one thruster.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ThrusterRole {
    /// A decision variable with thrust weight `weight` (W_kk > 0, 1/N²). `bounded`: the
    /// thruster has a speed limit, so T_min ≤ T ≤ T_max rows exist for it (decided once per
    /// configuration; an unbounded thruster has no bound rows at all).
    Free {
        /// W_kk > 0, 1/N².
        weight: f64,
        /// Whether T_min ≤ T ≤ T_max rows exist for it.
        bounded: bool,
    },
    /// Held at a known thrust (e.g. the testbed's main thruster at a constant speed): not a
    /// variable; contributes τ_fixed = B_fixed T_fixed.
    Fixed,
}

impl ThrusterRole {
    /// The roles of an inverse allocation: [`ThrusterRole::Fixed`] for a thruster held at a
    /// speed (`Some`, rev/s), else free with unit weight and no bound rows.
    pub fn of_fixed_speeds(fixed_speed: &[Option<f64>]) -> Vec<ThrusterRole> {
        fixed_speed
            .iter()
            .map(|f| match f {
                Some(_) => ThrusterRole::Fixed,
                None => ThrusterRole::Free {
                    weight: 1.0,
                    bounded: false,
                },
            })
            .collect()
    }
}

/// How an allocation was obtained.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AllocStatus {
    /// Solved to the requested accuracy (or exactly, for the inverse).
    Solved,
    /// clarabel's `AlmostSolved`: solved to its reduced tolerances. Usable, but flag it.
    AlmostSolved,
}

/// Whether a free thruster ended at one of its limits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Saturation {
    /// Strictly inside its limits (or unbounded, or fixed).
    None,
    /// At T_min (within 1e-4·max(1, T_max − T_min) N).
    Lower,
    /// At T_max (same tolerance).
    Upper,
}

/// The result of one allocation. All vectors are sized once ([`Allocation::new`]) and reused
/// by `solve_into`.
#[derive(Clone, Debug, PartialEq)]
pub struct Allocation {
    /// How the allocation was obtained.
    pub status: AllocStatus,
    /// Thrust of every thruster in spec order, N (fixed thrusters: the given thrust). Free
    /// bounded thrusts are clamped into [T_min, T_max] (the interior-point iterate can lie
    /// 1e-9 outside).
    pub thrusts: Vec<f64>,
    /// s = τ_d − τ_achieved per DOF (N or N·m): the part of the demand not realised.
    pub slack: Vec<f64>,
    /// τ_achieved = B T (all thrusters, including fixed ones), per DOF.
    pub tau_achieved: Vec<f64>,
    /// Per thruster (fixed thrusters and unbounded ones are always `None`).
    pub saturated: Vec<Saturation>,
}

impl Allocation {
    /// An empty allocation for `n_dof` DOFs and `n_thrusters` thrusters.
    pub fn new(n_dof: usize, n_thrusters: usize) -> Self {
        Allocation {
            status: AllocStatus::Solved,
            thrusts: vec![0.0; n_thrusters],
            slack: vec![0.0; n_dof],
            tau_achieved: vec![0.0; n_dof],
            saturated: vec![Saturation::None; n_thrusters],
        }
    }

    /// max_i |s_i|.
    pub fn max_abs_slack(&self) -> f64 {
        self.slack.iter().fold(0.0, |m, s| m.max(s.abs()))
    }
}

/// Allocation failures. Every clarabel outcome other than `Solved`/`AlmostSolved` maps to one
/// of these, with clarabel's status in the message.
#[derive(Debug, Clone, PartialEq)]
pub enum AllocError {
    /// Bad configuration or per-solve input (sizes, non-finite values, T_min > T_max, …).
    InvalidInput(String),
    /// The solver reports the problem infeasible. With the slack variables the QP is always
    /// feasible, so this means a numerical breakdown (or, for an attainability LP, a demand
    /// that cannot be met).
    Infeasible(String),
    /// Iteration or time limit reached.
    IterationLimit(String),
    /// Numerical error or insufficient progress in the solver.
    Numerical(String),
    /// The solver could not be set up or rejected a data update.
    Setup(String),
}

impl fmt::Display for AllocError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (what, m) = match self {
            AllocError::InvalidInput(m) => ("invalid input", m),
            AllocError::Infeasible(m) => ("infeasible", m),
            AllocError::IterationLimit(m) => ("iteration limit", m),
            AllocError::Numerical(m) => ("numerical failure", m),
            AllocError::Setup(m) => ("solver setup", m),
        };
        write!(f, "allocation: {what}: {m}")
    }
}

impl core::error::Error for AllocError {}

/// The validated shape of a configuration: B (nd×nt, row-major) and the thruster roles.
#[derive(Clone, Debug)]
pub struct Layout {
    /// Number of DOFs (rows of B).
    pub nd: usize,
    /// Number of thrusters (columns of B).
    pub nt: usize,
    /// B, row-major nd×nt.
    pub b: Vec<f64>,
    /// Every thruster's role.
    pub roles: Vec<ThrusterRole>,
    /// Indices of free thrusters, in spec order.
    pub free: Vec<usize>,
}

impl Layout {
    /// W_kk of each free thruster, in the order of [`Layout::free`] (1/N²).
    pub fn free_weights(&self) -> Vec<f64> {
        self.free
            .iter()
            .map(|&k| match self.roles[k] {
                ThrusterRole::Free { weight, .. } => weight,
                ThrusterRole::Fixed => 1.0,
            })
            .collect()
    }

    /// Check B and the roles: sizes, finiteness, positive finite weights.
    pub fn new(b: &[f64], n_dof: usize, roles: &[ThrusterRole]) -> Result<Self, AllocError> {
        let nt = roles.len();
        if n_dof == 0 {
            return Err(AllocError::InvalidInput("no DOFs".into()));
        }
        if nt == 0 {
            return Err(AllocError::InvalidInput("no thrusters".into()));
        }
        if b.len() != n_dof * nt {
            return Err(AllocError::InvalidInput(format!(
                "configuration matrix has {} entries, expected {n_dof}×{nt} = {}",
                b.len(),
                n_dof * nt
            )));
        }
        if let Some(i) = b.iter().position(|v| !v.is_finite()) {
            return Err(AllocError::InvalidInput(format!(
                "configuration matrix entry ({}, {}) is not finite",
                i / nt,
                i % nt
            )));
        }
        let mut free = Vec::new();
        for (k, r) in roles.iter().enumerate() {
            if let ThrusterRole::Free { weight, .. } = r {
                if !(weight.is_finite() && *weight > 0.0) {
                    return Err(AllocError::InvalidInput(format!(
                        "thrust weight of thruster {k} must be finite and > 0, got {weight}"
                    )));
                }
                free.push(k);
            }
        }
        if free.is_empty() {
            return Err(AllocError::InvalidInput(
                "every thruster is fixed: nothing to allocate".into(),
            ));
        }
        Ok(Layout {
            nd: n_dof,
            nt,
            b: b.to_vec(),
            roles: roles.to_vec(),
            free,
        })
    }

    /// Does thruster `k` have thrust-limit rows (free and speed-limited)?
    pub fn bounded(&self, k: usize) -> bool {
        matches!(self.roles[k], ThrusterRole::Free { bounded: true, .. })
    }

    /// Check the per-solve inputs. Allocation-free on success.
    pub fn check_inputs(
        &self,
        tau_d: &[f64],
        limits: &[(f64, f64)],
        fixed: &[f64],
    ) -> Result<(), AllocError> {
        if tau_d.len() != self.nd {
            return Err(AllocError::InvalidInput(format!(
                "demand has {} entries, expected {} (one per DOF)",
                tau_d.len(),
                self.nd
            )));
        }
        if limits.len() != self.nt || fixed.len() != self.nt {
            return Err(AllocError::InvalidInput(format!(
                "limits ({}) and fixed thrusts ({}) need one entry per thruster ({})",
                limits.len(),
                fixed.len(),
                self.nt
            )));
        }
        if let Some(i) = tau_d.iter().position(|v| !v.is_finite()) {
            return Err(AllocError::InvalidInput(format!(
                "demand entry {i} is not finite ({})",
                tau_d[i]
            )));
        }
        for k in 0..self.nt {
            let (lo, hi) = limits[k];
            match self.roles[k] {
                ThrusterRole::Fixed => {
                    if !fixed[k].is_finite() {
                        return Err(AllocError::InvalidInput(format!(
                            "fixed thrust of thruster {k} is not finite ({})",
                            fixed[k]
                        )));
                    }
                }
                ThrusterRole::Free { bounded: true, .. } => {
                    if !(lo.is_finite() && hi.is_finite()) {
                        return Err(AllocError::InvalidInput(format!(
                            "thrust limits of thruster {k} must be finite, got [{lo}, {hi}]"
                        )));
                    }
                    if lo > hi {
                        return Err(AllocError::InvalidInput(format!(
                            "thruster {k}: T_min = {lo} N > T_max = {hi} N"
                        )));
                    }
                }
                ThrusterRole::Free { bounded: false, .. } => {
                    if !(lo == f64::NEG_INFINITY && hi == f64::INFINITY) {
                        return Err(AllocError::InvalidInput(format!(
                            "thruster {k} was configured unbounded but given limits [{lo}, {hi}] \
                             (pass (-inf, inf), or configure it bounded)"
                        )));
                    }
                }
            }
        }
        Ok(())
    }

    /// τ_fixed = B_fixed T_fixed, into `out` (nd).
    pub fn tau_fixed(&self, fixed: &[f64], out: &mut [f64]) {
        for (i, o) in out.iter_mut().enumerate() {
            *o = 0.0;
            for k in 0..self.nt {
                if self.roles[k] == ThrusterRole::Fixed {
                    *o += self.b[i * self.nt + k] * fixed[k];
                }
            }
        }
    }

    /// Fill `out` from the free thrusts `x` (one per free thruster): copy fixed thrusts,
    /// clamp bounded ones into their limits and flag saturation, then τ_achieved = B T and
    /// s = τ_d − τ_achieved.
    pub fn finish(
        &self,
        x: &[f64],
        tau_d: &[f64],
        limits: &[(f64, f64)],
        fixed: &[f64],
        status: AllocStatus,
        out: &mut Allocation,
    ) {
        if out.thrusts.len() != self.nt {
            out.thrusts.resize(self.nt, 0.0);
            out.saturated.resize(self.nt, Saturation::None);
        }
        if out.slack.len() != self.nd {
            out.slack.resize(self.nd, 0.0);
            out.tau_achieved.resize(self.nd, 0.0);
        }
        out.status = status;
        for k in 0..self.nt {
            out.thrusts[k] = fixed[k];
            out.saturated[k] = Saturation::None;
        }
        for (j, &k) in self.free.iter().enumerate() {
            let mut t = x[j];
            if self.bounded(k) {
                let (lo, hi) = limits[k];
                let tol = SATURATION_TOL * (hi - lo).max(1.0);
                t = t.clamp(lo, hi);
                if t >= hi - tol {
                    out.saturated[k] = Saturation::Upper;
                } else if t <= lo + tol {
                    out.saturated[k] = Saturation::Lower;
                }
            }
            out.thrusts[k] = t;
        }
        for i in 0..self.nd {
            let mut tau = 0.0;
            for k in 0..self.nt {
                tau += self.b[i * self.nt + k] * out.thrusts[k];
            }
            out.tau_achieved[i] = tau;
            out.slack[i] = tau_d[i] - tau;
        }
    }
}

/// Relative tolerance for reporting a thruster as saturated: |T − bound| ≤ 1e-4·max(1, ΔT) N.
/// (An interior-point solution approaches a weakly active bound only to ~1e-5·ΔT at
/// tolerance 1e-8 when Q ≫ W; the flag is a report, the thrust itself is not snapped.)
pub const SATURATION_TOL: f64 = 1e-4;
