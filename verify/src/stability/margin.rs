//! Saturation margins at an operating point: how much more constant disturbance and how large
//! a reference step each controlled DOF can take, in both directions, before the first free
//! thruster reaches its thrust limit.
//!
//! # Definitions
//! Thrust limits are the generated ones, [T_min(V_a), T_max(V_a)] of every speed-limited free
//! thruster at its inflow ([`crate::allocation::limits_for_model`]); thrusts are the allocated
//! ones (the inverse allocation, or the QP's map of its active set at the trim,
//! [`super::qp`]). The headroom of a thrust vector is h = min_k min(T_max,k − T_k,
//! T_k − T_min,k) over those thrusters (N).
//!
//! - **Disturbance margin** of DOF c, sign σ: the largest δ ≥ 0 (N or N·m) such that the
//!   steady state of the closed loop with the constant body-frame disturbance d₀ + σ δ e_c
//!   (the trim of [`super::ClosedLoop::trim`] at that operating point: the thrust that holds
//!   it, including the state offset a law without integral action settles at) has h ≥ 0.
//!   Found by bracketing and bisection on δ (relative accuracy [`REL_TOL`]).
//! - **Reference-step margin** of DOF c, sign σ: the largest Δ ≥ 0 (m or rad) of an ideal
//!   step η_d ← η_d* + σ Δ e_c (η̇_d = η̈_d = 0) taken at the trim such that both
//!   (i) the initial demand — the control step at the trim state X* with the stepped
//!   reference, T(Δ) = T* + σΔ ∂T/∂η_d,c (exact for laws affine in η_d at a fixed state, as
//!   FL and the α-UDE are; ∂T/∂η_d by dual numbers through the one control step) — and
//!   (ii) the new steady state (the trim at η_d* + σΔe_c) have h ≥ 0. For a PD-type law the
//!   error is largest and the velocity zero right after the step, so the demand peaks there;
//!   an overshooting transient can exceed both, which this definition does not cover.
//!
//! # Checked against brute force
//! `verify/tests/integration/saturation_margin.rs` bisects every case (FL, α-UDE × heave, pitch × ± ×
//! disturbance, step) of `specs/testbed_auv_limited.toml` on full simulations with the QP
//! allocator; all 16 agree within 1 % (table in `docs/guide/verdicts.md`, "Saturation
//! margins"). Where the two differed by more (FL pitch −disturbance 1.4 %, α-UDE heave −
//! and pitch + disturbance, α-UDE steps) the brute force was wrong, not this computation: its
//! 60 s runs had not settled the slow surge mode (far from the trim it reverses the surge
//! speed, ≈ 150 s to settle), and the simulator starts the α-UDE's estimator at zero rather
//! than at the trim's value, so an extra disturbance applied at t = 0 saturated in the
//! estimator's catch-up transient (then wound up) although its steady state was inside the
//! limits. The margin is about the steady state and the step's initial demand at the trim,
//! and stays so; the test now settles its runs, takes steps after a warm-up and raises the
//! α-UDE's disturbance smoothly. Steps whose transient overshoots (a limit touched between
//! the step and the steady state, e.g. FL and α-UDE pitch −step at ≈ 0.62 rad against
//! margins of 0.95 and 0.90 rad) are not covered by this definition; the test reports them.
//!
//! A margin is `None` (unbounded) when no thruster approaches a limit up to [`MAX_SEARCH`].
//!
//! # Where the trim fails
//! Every probe's trim starts its Newton cold (the controlled positions at their references,
//! the rest 0: [`ClosedLoop::trim`]), so a probe is a function of its magnitude alone. Where
//! the search ends with headroom left (the cold Newton failed beyond the margin, though a
//! steady state may exist there), it goes on by continuation: from the bracket it had, each
//! probe's Newton starts at the trim of the largest magnitude held so far
//! ([`ClosedLoop::trim_from`]; a step's controlled position moved by the change of its
//! reference). Only those searches pay for it. Where that fails too, the margin is reported
//! with `at = "no trim"`: a lower bound, not a thruster limit. On the QP study this turned
//! FL's heave − disturbance margin from 55.7163 N (`no trim`, 0.70 % below the brute force)
//! into a margin limited by `vf` (see `docs/guide/verdicts.md`).
//! A thruster already at a bound at the trim (a QP active set that is not empty) makes every
//! margin 0.

use super::closed_loop::ClosedLoop;
use super::StabilityError;
use crate::allocation::limits_for_model;

use serde::Serialize;
use std::cell::RefCell;
use std::collections::HashMap;

/// Relative accuracy of the bisection on δ and Δ.
pub const REL_TOL: f64 = 1e-6;
/// Largest disturbance (N, N·m) and reference step (m, rad) searched.
pub const MAX_SEARCH: f64 = 1e6;

/// One direction's margin and the thruster that limits it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Directed {
    /// The margin (N or N·m for disturbances, m or rad for steps), `None` if unbounded.
    pub margin: Option<f64>,
    /// The thruster that reaches its limit first.
    pub thruster: Option<String>,
    /// What reaches the limit: `initial` (the step's initial demand) or `steady`; `no trim`
    /// when the search stopped where no steady state was found; `trim` when a thruster is
    /// already at a bound.
    pub at: Option<String>,
}

/// The margins of one controlled DOF.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DofMargin {
    /// The controlled DOF (`heave`, `pitch`, …).
    pub dof: String,
    /// Unit of the disturbance margin (`N` or `N·m`).
    pub disturbance_unit: String,
    /// Largest extra constant body-frame disturbance in + direction before a thruster saturates.
    pub disturbance_plus: Directed,
    /// The same in − direction.
    pub disturbance_minus: Directed,
    /// Unit of the step margin (`m` or `rad`).
    pub step_unit: String,
    /// Largest reference step in + direction before a thruster saturates.
    pub step_plus: Directed,
    /// The same in − direction.
    pub step_minus: Directed,
}

impl DofMargin {
    /// min over the two signs of the disturbance margin (∞ if both unbounded).
    pub fn disturbance(&self) -> f64 {
        let f = |d: &Directed| d.margin.unwrap_or(f64::INFINITY);
        f(&self.disturbance_plus).min(f(&self.disturbance_minus))
    }
}

/// The saturation margins of one loop at its trim.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SaturationMargin {
    /// Headroom at the trim, N, and the thruster that has the least.
    pub headroom: f64,
    /// The thruster with the least headroom at the trim.
    pub tightest: Option<String>,
    /// Per controlled DOF, in scenario order.
    pub dofs: Vec<DofMargin>,
}

/// The thrust limits of the law model's thrusters, remembered by (thruster, inflow bits):
/// one margin search asks for them at the same inflows again and again (the initial
/// demand's headroom at the trim's state for every step size it tries; the steady states
/// of a vehicle holding station, which share their inflow), and each is an exact search of
/// about 530 thrust evaluations ([`limits_for_model`], a pure function of the model,
/// thruster and inflow, so a remembered value is the value).
#[derive(Default)]
struct LimitMemo(RefCell<HashMap<(usize, u64), Limits>>);

/// (T_min, T_max) in N, `None` without a speed limit ([`limits_for_model`]).
type Limits = Option<(f64, f64)>;

impl LimitMemo {
    /// [`limits_for_model`] of `model`'s thruster `k` at inflow `va` (m/s). One memo serves
    /// one law model.
    fn get(&self, model: &dyn crate::model::VehicleModel, k: usize, va: f64) -> Limits {
        *self
            .0
            .borrow_mut()
            .entry((k, va.to_bits()))
            .or_insert_with(|| limits_for_model(model, k, va))
    }
}

/// Headroom h of `thrusts` (per free thruster, in `cl.setup.free_thrusters` order) at the
/// state `x` (inflow), and the thruster index that attains it (`memo`: of `cl`'s law model).
fn headroom(
    cl: &ClosedLoop<'_>,
    x: &[f64],
    thrusts: &[f64],
    memo: &LimitMemo,
) -> (f64, Option<usize>) {
    let mut va = vec![0.0; cl.setup.nt];
    cl.law_model.inflow(&x[..cl.setup.ns], &mut va);
    let mut best = (f64::INFINITY, None);
    for (j, &k) in cl.setup.free_thrusters.iter().enumerate() {
        if let Some((lo, hi)) = memo.get(cl.law_model, k, va[k]) {
            let h = (hi - thrusts[j]).min(thrusts[j] - lo);
            if h < best.0 || h.is_nan() {
                best = (h, Some(k));
            }
        }
    }
    best
}

/// One probe of the search at magnitude m: the least headroom (N) over what m must keep
/// within the limits, the thruster that attains it and where (`initial` or `steady`), and
/// the steady state's trimmed closed-loop state X (`None` where there is no trim).
struct Probe {
    headroom: f64,
    thruster: Option<usize>,
    at: &'static str,
    trim: Option<Vec<f64>>,
}

/// The steady state at `op` with this loop's active set, its Newton started cold
/// ([`ClosedLoop::trim`]) or at `guess` ([`ClosedLoop::trim_from`]): its headroom (−∞ if
/// there is no trim), limiting thruster and trimmed state.
fn steady_headroom(
    cl: &ClosedLoop<'_>,
    op: super::OperatingPoint,
    guess: Option<&[f64]>,
    memo: &LimitMemo,
) -> (f64, Option<usize>, Option<Vec<f64>>) {
    let Ok(l2) = cl.at(op) else {
        return (f64::NEG_INFINITY, None, None);
    };
    let trim = match guess {
        None => l2.trim(),
        Some(g) => l2.trim_from(g),
    };
    let Ok(t) = trim else {
        return (f64::NEG_INFINITY, None, None);
    };
    let mut warm = t.speeds.clone();
    match l2.free_thrusts(&t.state, &mut warm) {
        Ok(tf) => {
            let (h, k) = headroom(&l2, &t.state, &tf, memo);
            (h, k, Some(t.state))
        }
        Err(_) => (f64::NEG_INFINITY, None, None),
    }
}

/// The bracket [lo, hi] of the largest s ∈ [0, MAX_SEARCH] with h(s) ≥ 0, given h(0) > 0
/// (bracket by doubling from `s0`, then [`bisect`]): h(lo) ≥ 0 (or lo = 0), h(hi) < 0;
/// `None` if h stays ≥ 0 up to MAX_SEARCH.
fn search(s0: f64, h: &mut dyn FnMut(f64) -> f64) -> Option<(f64, f64)> {
    bracket(0.0, s0.max(1e-9), |_, hi| hi * 2.0, h)
}

/// [`search`] continued from a bracket [lo, hi] found with another h: if h(hi) ≥ 0 now,
/// the bracket moves on, doubling its width from lo, until h fails; then [`bisect`].
fn search_on(lo: f64, hi: f64, h: &mut dyn FnMut(f64) -> f64) -> Option<(f64, f64)> {
    bracket(lo, hi, |lo, hi| hi + 2.0 * (hi - lo), h)
}

/// Move the bracket [lo, hi] on while h(hi) ≥ 0 (lo ← hi, hi ← `grow`(lo, hi), capped at
/// MAX_SEARCH; `None` once h holds at MAX_SEARCH), then [`bisect`] it.
fn bracket(
    mut lo: f64,
    mut hi: f64,
    grow: impl Fn(f64, f64) -> f64,
    h: &mut dyn FnMut(f64) -> f64,
) -> Option<(f64, f64)> {
    // A NaN headroom moves the bracket on, as it always has (`bisect` counts it as a fail).
    while !(h(hi) < 0.0) {
        if hi >= MAX_SEARCH {
            return None;
        }
        (lo, hi) = (hi, grow(lo, hi).min(MAX_SEARCH));
    }
    Some(bisect(lo, hi, h))
}

/// Bisection of [lo, hi] (h(lo) ≥ 0, h(hi) < 0) to relative width [`REL_TOL`].
fn bisect(mut lo: f64, mut hi: f64, h: &mut dyn FnMut(f64) -> f64) -> (f64, f64) {
    while hi - lo > REL_TOL * hi {
        let mid = 0.5 * (lo + hi);
        if h(mid) >= 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (lo, hi)
}

/// The saturation margins of `cl` at its trim (any law: the probes share it).
pub fn saturation_margins(cl: &ClosedLoop<'_>) -> Result<SaturationMargin, StabilityError> {
    let trim = cl.trim()?;
    let s = &cl.setup;
    let mut warm = trim.speeds.clone();
    let (t0, dt_deta) = cl.demand_sensitivity(&trim.state, &mut warm)?;
    let memo = LimitMemo::default();
    let (h0, tight) = headroom(cl, &trim.state, &t0, &memo);
    let pinned = cl
        .qp_trim()
        .is_some_and(|q| q.identified.map.pinned().next().is_some());
    let name = |k: Option<usize>| k.map(|k| s.thruster_names[k].clone());
    let mut dofs = Vec::new();
    for &c in &s.structure.controlled {
        let rot = s.dof_is_rotation(c);
        let dir = |sigma: f64, step: bool| -> Directed {
            if h0 == f64::INFINITY {
                // No speed-limited free thruster: nothing can reach a limit.
                return Directed {
                    margin: None,
                    thruster: None,
                    at: None,
                };
            }
            if pinned || !(h0 > 0.0) {
                return Directed {
                    margin: Some(0.0),
                    thruster: name(tight),
                    at: Some("trim".into()),
                };
            }
            // The probe at magnitude m, its steady state's Newton started at `from` (the
            // trimmed state at magnitude `from.0`; a step's controlled position moved with
            // its reference) or cold.
            let probe = |m: f64, from: Option<(f64, &[f64])>| -> Probe {
                let mut op = cl.op.clone();
                let (mut hi, mut ki, mut at) = (f64::INFINITY, None, "steady");
                let mut guess = from.map(|(_, x)| x.to_vec());
                if step {
                    op.eta_d[c] += sigma * m;
                    if let (Some(g), Some((m0, _))) = (guess.as_mut(), from) {
                        g[c] += sigma * (m - m0);
                    }
                    let tf: Vec<f64> = (0..t0.len())
                        .map(|j| t0[j] + sigma * m * dt_deta[j * s.nd + c])
                        .collect();
                    let (h1, k1) = headroom(cl, &trim.state, &tf, &memo);
                    if h1 < hi {
                        (hi, ki, at) = (h1, k1, "initial");
                    }
                } else {
                    op.d0[c] += sigma * m;
                }
                let (h2, k2, x) = steady_headroom(cl, op, guess.as_deref(), &memo);
                if h2 < hi {
                    (hi, ki, at) = (h2, k2, "steady");
                }
                Probe {
                    headroom: hi,
                    thruster: ki,
                    at,
                    trim: x,
                }
            };
            // What limits the margin m: the thruster with the least headroom there, if that
            // headroom has (nearly) run out; else the search stopped where the trim fails
            // (beyond a thruster's reach the thrust inversion has no solution, so the trim
            // fails exactly at the limit too, and is then attributed to that thruster).
            let limited_by = |p: &Probe| {
                if p.thruster.is_some() && p.headroom <= 1e-3 * (1.0 + h0) {
                    (p.thruster, "limit")
                } else {
                    (None, "no trim")
                }
            };
            let s0 = if step { 0.1 } else { 1.0 };
            let Some((mut lo, hi)) = search(s0, &mut |m| probe(m, None).headroom) else {
                return Directed {
                    margin: None,
                    thruster: None,
                    at: None,
                };
            };
            let mut at_lo = probe(lo, None);
            if limited_by(&at_lo).1 == "no trim" {
                // The cold Newton failed beyond lo, though a steady state may exist there:
                // continue from lo's trim, each probe's Newton started at the trim of the
                // largest magnitude held so far: the bracket's lo, which moves only to a probe
                // that holds (save a NaN headroom), so `held` ends as the margin and its probe.
                let mut held = (lo, at_lo);
                let found = search_on(lo, hi, &mut |m| {
                    let from = held.1.trim.as_deref().map(|x| (held.0, x));
                    let p = probe(m, from);
                    let h = p.headroom;
                    if h >= 0.0 {
                        held = (m, p);
                    }
                    h
                });
                let Some((l, _)) = found else {
                    return Directed {
                        margin: None,
                        thruster: None,
                        at: None,
                    };
                };
                if held.0 == l {
                    (lo, at_lo) = held;
                } else {
                    // A NaN headroom moved the bracket past the last probe that held: keep
                    // the first search's margin and its probe (a function of lo alone).
                    at_lo = probe(lo, None);
                }
            }
            let (k, what) = limited_by(&at_lo);
            Directed {
                margin: Some(lo),
                thruster: name(k),
                at: Some(if what == "limit" { at_lo.at } else { what }.to_string()),
            }
        };
        let dp = dir(1.0, false);
        let dm = dir(-1.0, false);
        let sp = dir(1.0, true);
        let sm = dir(-1.0, true);
        dofs.push(DofMargin {
            dof: s.dof_names[c].clone(),
            disturbance_unit: if rot { "N·m" } else { "N" }.into(),
            disturbance_plus: dp,
            disturbance_minus: dm,
            step_unit: if rot { "rad" } else { "m" }.into(),
            step_plus: sp,
            step_minus: sm,
        });
    }
    Ok(SaturationMargin {
        headroom: h0,
        tightest: name(tight),
        dofs,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    /// The continued search moves its bracket on where the new h holds at the old bracket's
    /// end (doubling its width from there), bisects inside it where h fails there, and is
    /// unbounded where h never fails; the root here is known (h(s) = r − s).
    #[test]
    fn the_continued_search_finds_the_root_past_or_inside_its_bracket() {
        for r in [3.0, 10.0, 1000.0] {
            let mut probes = Vec::new();
            let (lo, hi) = search_on(2.0, 4.0, &mut |s| {
                probes.push(s);
                r - s
            })
            .unwrap();
            assert!(
                lo <= r && r < hi && hi - lo <= REL_TOL * hi,
                "{r}: [{lo}, {hi}]"
            );
            assert!(
                probes.iter().all(|&s| s > 2.0),
                "{r}: probed below lo: {probes:?}"
            );
        }
        // From [2, 4], each new bracket twice as wide as the one before: [4, 8], [8, 16], ….
        let mut ends = Vec::new();
        search_on(2.0, 4.0, &mut |s| {
            ends.push(s);
            if s > 50.0 {
                -1.0
            } else {
                1.0
            }
        });
        assert_eq!(ends[..4], [4.0, 8.0, 16.0, 32.0]);
        assert!(search_on(2.0, 4.0, &mut |_| 1.0).is_none());
        // The first search brackets from 0 by doubling, as before the continuation.
        let (lo, hi) = search(1.0, &mut |s| 5.5 - s).unwrap();
        assert!(lo <= 5.5 && 5.5 < hi && (4.0..=8.0).contains(&lo));
    }

    /// The memo gives [`limits_for_model`]'s bits, per thruster and per inflow (±0 apart),
    /// and keeps one entry per (thruster, inflow) asked.
    #[test]
    fn remembered_limits_are_the_searched_ones() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let model = crate::load_model(&root.join("specs/testbed_auv_limited.toml"), None).unwrap();
        let model = model.as_ref();
        let memo = LimitMemo::default();
        let inflows = [0.0, -0.0, 0.3, -1.25, 2.0];
        let bits = |l: Option<(f64, f64)>| l.map(|(a, b)| (a.to_bits(), b.to_bits()));
        let nt = model.n_thrusters();
        let mut seen = Vec::new();
        for round in 0..2 {
            for &va in &inflows {
                for k in 0..nt {
                    let searched = limits_for_model(model, k, va);
                    assert_eq!(bits(memo.get(model, k, va)), bits(searched), "{k} at {va}");
                    if round == 0 {
                        seen.push(bits(searched));
                    }
                }
            }
        }
        assert_eq!(memo.0.borrow().len(), inflows.len() * nt);
        // Thruster 0 (the main one) has no speed limit, the vertical ones have; so an entry
        // keyed on the inflow alone would be caught.
        assert!(seen[0].is_none() && seen[1].is_some());
    }
}
