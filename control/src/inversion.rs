//! Thrust inversion: the propeller speed n (rev/s) at which thruster `k` produces a demanded
//! thrust T_d at axial inflow V_a, i.e. the root of T_k(n, V_a) − T_d = 0 with T_k from the
//! four-quadrant model (Eq. 9–12).
//!
//! Method: first a Newton step from the warm start with the fused T, ∂T/∂n
//! ([`fathom_plant::Plant::thrust_and_dthrust`]), then secant steps (one thrust evaluation
//! each), accepted only
//! while every step moves the way the bracket search below would look first, stays within the
//! speed limit, keeps the sign of ∂T/∂n and at least halves |r|: then T is monotone between the
//! warm start and the root and the root is the one the bracketed search finds (the nearest
//! sign change in that direction). In the simulator, where the warm start is the previous
//! step's speed, this converges in one to three steps. Otherwise (or after
//! [`FAST_NEWTON_STEPS`] steps) the safeguarded search runs from the warm start as if the fast
//! path had not been tried. A bracket [a, b] with a sign change of
//! r(n) = T(n, V_a) − T_d is found by expanding from the warm start (normally the previous
//! step's speed) in the direction in which r should cross zero (T grows with n near the
//! bollard and ahead quadrants), then in the other direction, up to the thruster's speed limit
//! (or [`DEFAULT_MAX_SPEED`] when the spec gives none). Inside the bracket, Newton steps with
//! ∂T/∂n are taken when they stay inside the bracket and shrink |r|; otherwise the step is a
//! bisection. The result satisfies |T(n, V_a) − T_d| ≤ [`THRUST_TOL`] N, or an
//! [`InversionError`] is returned: never a silently wrong speed.
//!
//! **Predicted start** ([`invert_predicted`], the simulator's path). The last inversion of the
//! thruster leaves a [`Previous`]: its speed n_w (the warm start of this one), thrust T_w,
//! inflow V_w and the slopes ∂T/∂n, ∂T/∂V_a near it. The first iterate is the first-order
//! predictor n₁ = n_w + (T_d − T_w − ∂T/∂V_a (V_a − V_w)) / (∂T/∂n), its error second order
//! in the step's change of demand and inflow; the fused T, ∂T/∂n there and one Newton step
//! meet [`THRUST_TOL`] in 85 % of the paper scenario's inversions, a second step in 13 %
//! (2.2 generated evaluations on average, where the warm start took about 4).
//! Safeguards (otherwise the search above runs from n_w as if the predictor had not been
//! tried): every iterate lies in the bracket search's first probe interval
//! I = [n_w − h, n_w + h] ∩ [−max_speed, max_speed], h = max(0.5, 0.1 |n_w|) rev/s; ∂T/∂n
//! at n_w (previous inflow), at n₁ and every secant slope between iterates are positive; each
//! step at least halves |r|. Why this is the bracket search's root: if T is increasing on I
//! (what the slopes sample), I holds exactly one root n*, r(n_w) < 0 exactly when n* > n_w, so
//! the search's preferred direction points at n*, its first probe (an end of I) has the other
//! sign and its bracket is [n_w, n_w + h] or [n_w − h, n_w], where the root is n* again.
//! The slopes only sample that hypothesis: where T is not monotone on I (reverse inflow at
//! small |n|) the root found can be another one of I's roots, as with the warm-start fast path
//! above (`tests/tests/integration/inversion_predicted.rs` counts both cases on randomized inputs).

use core::fmt;
use fathom_plant::Plant as VehicleModel;

/// Convergence tolerance on the thrust residual, N.
pub const THRUST_TOL: f64 = 1e-9;
/// Speed bound searched when the spec gives no `max_speed`, rev/s.
pub const DEFAULT_MAX_SPEED: f64 = 1000.0;

/// The speed bound of thruster `k`, rev/s: its `max_speed`, or [`DEFAULT_MAX_SPEED`] when the
/// spec gives none. The one definition the thrust inversion searches within and the
/// allocators bound the thrust by (a thruster without a speed limit still cannot turn faster
/// than the inversion searches).
pub fn speed_cap(model: &dyn VehicleModel, k: usize) -> f64 {
    model.max_speed(k).unwrap_or(DEFAULT_MAX_SPEED)
}
const MAX_ITER: usize = 200;
/// Newton steps tried from the warm start before the bracketed search.
pub const FAST_NEWTON_STEPS: usize = 6;

/// Why a thrust could not be inverted.
#[derive(Clone, Debug, PartialEq)]
pub enum InversionError {
    /// Demanded thrust, inflow or warm start is NaN or infinite.
    NonFinite {
        /// Thruster index in spec order.
        thruster: usize,
        /// Demanded thrust T, N.
        thrust: f64,
        /// Axial inflow V_a, m/s.
        va: f64,
        /// Warm-start speed, rev/s.
        warm_start: f64,
    },
    /// No speed |n| ≤ max_speed gives the demanded thrust.
    NoBracket {
        /// Thruster index in spec order.
        thruster: usize,
        /// Demanded thrust T, N.
        thrust: f64,
        /// Axial inflow V_a, m/s.
        va: f64,
        /// Speed limit, rev/s.
        max_speed: f64,
    },
    /// The iteration did not reach the tolerance.
    NoConvergence {
        /// Thruster index in spec order.
        thruster: usize,
        /// Demanded thrust T, N.
        thrust: f64,
        /// Axial inflow V_a, m/s.
        va: f64,
        /// Best speed found, rev/s.
        speed: f64,
        /// |T(n, V_a) − T_demanded| there, N.
        residual: f64,
    },
}

impl fmt::Display for InversionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            InversionError::NonFinite { thruster, thrust, va, warm_start } => write!(
                f,
                "thruster {thruster}: non-finite input (thrust {thrust}, inflow {va}, warm start {warm_start})"
            ),
            InversionError::NoBracket { thruster, thrust, va, max_speed } => write!(
                f,
                "thruster {thruster}: thrust {thrust} N at inflow {va} m/s is not reachable with |n| <= {max_speed} rev/s"
            ),
            InversionError::NoConvergence { thruster, thrust, va, speed, residual } => write!(
                f,
                "thruster {thruster}: thrust inversion did not converge (thrust {thrust} N, inflow {va} m/s, best residual {residual} N at n = {speed} rev/s)"
            ),
        }
    }
}

impl core::error::Error for InversionError {}

/// The index of the thruster an [`InversionError`] is about.
pub fn thruster_of(e: &InversionError) -> Option<usize> {
    match e {
        InversionError::NonFinite { thruster, .. }
        | InversionError::NoBracket { thruster, .. }
        | InversionError::NoConvergence { thruster, .. } => Some(*thruster),
    }
}

/// Propeller speed n (rev/s) with |T_k(n, V_a) − `thrust`| ≤ [`THRUST_TOL`], searched from
/// `warm_start` (rev/s). See the module doc for the method.
pub fn invert_thrust(
    model: &dyn VehicleModel,
    k: usize,
    thrust: f64,
    va: f64,
    warm_start: f64,
) -> Result<f64, InversionError> {
    invert(model, k, thrust, va, warm_start).map(|i| i.speed)
}

/// A thrust inversion's result: the speed and the thrust T_k(n, V_a) produced there (the
/// generated function's value at the returned speed, so callers need not evaluate it again).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inverted {
    /// n, rev/s.
    pub speed: f64,
    /// T_k(n, V_a), N (within [`THRUST_TOL`] of the demand).
    pub thrust: f64,
    /// (∂T/∂n in N·s, ∂T/∂V_a in N·s/m) at the last derivative evaluation of the search:
    /// the predicted start (within one Newton step of `speed`), the warm start or the last
    /// Newton iterate in the bracket (the predictor of the next [`invert_predicted`]).
    pub slopes: (f64, f64),
}

/// What one inversion of a thruster leaves for the next one's predictor (module doc): the
/// speed found n_w (rev/s), the thrust there T_w (N) at the inflow V_w (m/s), and the
/// slopes ∂T/∂n (N·s), ∂T/∂V_a (N·s/m) of [`Inverted::slopes`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Previous {
    /// n_w, rev/s.
    pub speed: f64,
    /// T_w = T(n_w, V_w), N.
    pub thrust: f64,
    /// V_w, m/s.
    pub va: f64,
    /// ∂T/∂n near (n_w, V_w), N·s.
    pub dtdn: f64,
    /// ∂T/∂V_a near (n_w, V_w), N·s/m.
    pub dtdva: f64,
}

impl Previous {
    /// The predictor state of an inversion `found` at inflow `va`.
    pub fn of(found: &Inverted, va: f64) -> Self {
        Previous {
            speed: found.speed,
            thrust: found.thrust,
            va,
            dtdn: found.slopes.0,
            dtdva: found.slopes.1,
        }
    }
}

/// [`invert`] from the warm start `warm_start` (rev/s), trying first the predicted start of
/// `prev` (module doc) when `prev` is the last inversion that ended at this warm start
/// (`prev.speed == warm_start`; any other `prev` is ignored, so a caller that resets its warm
/// starts needs not reset `prev`). The root is the one [`invert`] from `warm_start` finds.
pub fn invert_predicted(
    model: &dyn VehicleModel,
    k: usize,
    thrust: f64,
    va: f64,
    warm_start: f64,
    prev: Option<&Previous>,
) -> Result<Inverted, InversionError> {
    if let Some(p) = prev {
        if p.speed == warm_start && thrust.is_finite() && va.is_finite() {
            let max_speed = speed_cap(model, k);
            if let Some(found) = predicted(model, k, thrust, va, p, max_speed) {
                return Ok(found);
            }
        }
    }
    invert(model, k, thrust, va, warm_start)
}

/// The predicted-start search of the module doc from `p` (`None`: a safeguard failed).
fn predicted(
    model: &dyn VehicleModel,
    k: usize,
    thrust: f64,
    va: f64,
    p: &Previous,
    max_speed: f64,
) -> Option<Inverted> {
    let n_w = p.speed;
    if !(n_w.is_finite()
        && n_w.abs() <= max_speed
        && p.thrust.is_finite()
        && p.va.is_finite()
        && p.dtdn.is_finite()
        && p.dtdn > 0.0
        && p.dtdva.is_finite())
    {
        return None;
    }
    // The bracket search's first probe interval I from n_w.
    let h = 0.5_f64.max(0.1 * n_w.abs());
    let (lo, hi) = ((n_w - h).max(-max_speed), (n_w + h).min(max_speed));
    let inside = |n: f64| n.is_finite() && n >= lo && n <= hi;
    // n₁ = n_w + (T_d − T_w − ∂T/∂V_a (V_a − V_w)) / (∂T/∂n).
    let n1 = n_w + (thrust - p.thrust - p.dtdva * (va - p.va)) / p.dtdn;
    if !inside(n1) {
        return None;
    }
    let (t1, d1, dva1) = model.thrust_and_dthrust(k, n1, va);
    let r1 = t1 - thrust;
    if !(r1.is_finite() && d1.is_finite() && d1 > 0.0) {
        return None;
    }
    let slopes = (d1, dva1);
    if r1.abs() <= THRUST_TOL {
        return Some(Inverted {
            speed: n1,
            thrust: t1,
            slopes,
        });
    }
    // Newton with ∂T/∂n at n₁, then secants through the last two iterates (one thrust each).
    let (mut n, mut r, mut slope) = (n1, r1, d1);
    for _ in 0..FAST_NEWTON_STEPS {
        let next = n - r / slope;
        if !inside(next) || next == n {
            return None;
        }
        let rnext = match probe(model, k, va, thrust, next, r, slopes) {
            Probe::Failed => return None,
            Probe::Found(found) => return Some(found),
            Probe::Next(rnext) => rnext,
        };
        slope = (rnext - r) / (next - n);
        if !(slope.is_finite() && slope > 0.0) {
            return None;
        }
        n = next;
        r = rnext;
    }
    None
}

/// What one step of the fast paths finds at its next iterate.
enum Probe {
    /// r there is not finite or did not at least halve |r|: the fast path gives up.
    Failed,
    /// |r| ≤ [`THRUST_TOL`] there.
    Found(Inverted),
    /// r there (finite, at most half the previous |r|, above the tolerance).
    Next(f64),
}

/// Evaluate T at `next` (one `thrust` call) against the demand `thrust` and the previous
/// residual `r` (the acceptance test both fast paths apply to every step).
fn probe(
    model: &dyn VehicleModel,
    k: usize,
    va: f64,
    thrust: f64,
    next: f64,
    r: f64,
    slopes: (f64, f64),
) -> Probe {
    let t = model.thrust(k, next, va);
    let rnext = t - thrust;
    if !(rnext.is_finite() && rnext.abs() <= 0.5 * r.abs()) {
        Probe::Failed
    } else if rnext.abs() <= THRUST_TOL {
        Probe::Found(Inverted {
            speed: next,
            thrust: t,
            slopes,
        })
    } else {
        Probe::Next(rnext)
    }
}

/// [`InversionError::NonFinite`] unless the demand, the inflow and the warm start are finite.
fn finite_inputs(k: usize, thrust: f64, va: f64, warm_start: f64) -> Result<(), InversionError> {
    if thrust.is_finite() && va.is_finite() && warm_start.is_finite() {
        Ok(())
    } else {
        Err(InversionError::NonFinite {
            thruster: k,
            thrust,
            va,
            warm_start,
        })
    }
}

/// [`invert_thrust`] with the thrust at the speed found.
pub fn invert(
    model: &dyn VehicleModel,
    k: usize,
    thrust: f64,
    va: f64,
    warm_start: f64,
) -> Result<Inverted, InversionError> {
    finite_inputs(k, thrust, va, warm_start)?;
    let max_speed = speed_cap(model, k);
    let r = |n: f64| model.thrust(k, n, va) - thrust;
    let n0 = warm_start.clamp(-max_speed, max_speed);
    let (t0, d0, dva0) = model.thrust_and_dthrust(k, n0, va);
    let slopes = (d0, dva0);
    let r0 = t0 - thrust;
    if !r0.is_finite() {
        return Err(InversionError::NoConvergence {
            thruster: k,
            thrust,
            va,
            speed: n0,
            residual: r0,
        });
    }
    if r0.abs() <= THRUST_TOL {
        return Ok(Inverted {
            speed: n0,
            thrust: t0,
            slopes,
        });
    }
    if let Some(found) = fast_newton(model, k, thrust, va, n0, r0, slopes, max_speed) {
        return Ok(found);
    }
    let (a, ra, b, rb) = bracket(&r, n0, r0, max_speed).ok_or(InversionError::NoBracket {
        thruster: k,
        thrust,
        va,
        max_speed,
    })?;
    newton_in_bracket(model, k, va, thrust, a, ra, b, rb, n0, r0, slopes)
}

/// The reference search alone: the bracket from `warm_start` (rev/s) and the safeguarded
/// Newton in it, no fast path. [`invert`] and [`invert_predicted`] find its root (module doc);
/// the tests compare them with it.
pub fn invert_bracketed(
    model: &dyn VehicleModel,
    k: usize,
    thrust: f64,
    va: f64,
    warm_start: f64,
) -> Result<Inverted, InversionError> {
    finite_inputs(k, thrust, va, warm_start)?;
    let max_speed = speed_cap(model, k);
    let r = |n: f64| model.thrust(k, n, va) - thrust;
    let n0 = warm_start.clamp(-max_speed, max_speed);
    let r0 = r(n0);
    if !r0.is_finite() {
        return Err(InversionError::NoConvergence {
            thruster: k,
            thrust,
            va,
            speed: n0,
            residual: r0,
        });
    }
    let (a, ra, b, rb) = bracket(&r, n0, r0, max_speed).ok_or(InversionError::NoBracket {
        thruster: k,
        thrust,
        va,
        max_speed,
    })?;
    let slopes = (f64::NAN, f64::NAN);
    newton_in_bracket(model, k, va, thrust, a, ra, b, rb, n0, r0, slopes)
}

/// Newton from (n0, r0 = T(n0) − T_d, `slopes` = (∂T/∂n, ∂T/∂V_a) at n0), |r0| > tolerance,
/// then secant steps.
/// Every step must stay in
/// |n| ≤ `max_speed`, keep the sign of ∂T/∂n and at least halve |r|; while r keeps its sign
/// the steps must go the bracket search's preferred way (up when r0 < 0). A step across the
/// root (r changes sign) gives a bracket, finished by the safeguarded Newton. `None` as soon as
/// a condition fails or that finish does not converge (the caller then searches from scratch).
#[allow(clippy::too_many_arguments)]
fn fast_newton(
    model: &dyn VehicleModel,
    k: usize,
    thrust: f64,
    va: f64,
    n0: f64,
    r0: f64,
    slopes: (f64, f64),
    max_speed: f64,
) -> Option<Inverted> {
    let d0 = slopes.0;
    let dir = if r0 < 0.0 { 1.0 } else { -1.0 };
    let (mut n, mut r) = (n0, r0);
    // The slope: ∂T/∂n at n0, then the secant through the last two iterates (one thrust
    // evaluation per step; the fused derivative costs about two).
    let mut slope = d0;
    for _ in 0..FAST_NEWTON_STEPS {
        if !(slope.is_finite() && slope * d0 > 0.0) {
            return None;
        }
        let next = n - r / slope;
        if !(next.is_finite() && next.abs() <= max_speed && (next - n) * dir > 0.0) {
            return None;
        }
        let rnext = match probe(model, k, va, thrust, next, r, slopes) {
            Probe::Failed => return None,
            Probe::Found(found) => return Some(found),
            Probe::Next(rnext) => rnext,
        };
        if rnext.signum() != r.signum() {
            // Overshoot: the root lies between n and next.
            let (a, ra, b, rb) = if n < next {
                (n, r, next, rnext)
            } else {
                (next, rnext, n, r)
            };
            return newton_in_bracket(model, k, va, thrust, a, ra, b, rb, next, rnext, slopes).ok();
        }
        slope = (rnext - r) / (next - n);
        n = next;
        r = rnext;
    }
    None
}

/// A thruster's command for one control step ([`command_speed`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Commanded {
    /// n, rev/s.
    pub speed: f64,
    /// T_k(n, V_a), N.
    pub thrust: f64,
    /// The demand was beyond the speed limit and n is clamped to it.
    pub saturated: bool,
}

/// The propeller speed of thruster `k` for the demanded `thrust` (N) at inflow `va` (m/s),
/// as one control step commands it: [`invert_predicted`] warm-started at `warm_start` and
/// predicted from `prev` (the last step's inversion, replaced by this one's, or `None` when
/// it failed); with `clamp`, a demand no speed within the limit reaches runs at the limit
/// ([`saturated_speed`], flagged `saturated`), else it is the error. The simulator, the
/// linearization (no clamp) and [`crate::Autopilot`] command through this one function.
pub fn command_speed(
    model: &dyn VehicleModel,
    k: usize,
    thrust: f64,
    va: f64,
    warm_start: f64,
    prev: &mut Option<Previous>,
    clamp: bool,
) -> Result<Commanded, InversionError> {
    let inverted = invert_predicted(model, k, thrust, va, warm_start, prev.as_ref());
    *prev = inverted.as_ref().ok().map(|f| Previous::of(f, va));
    match inverted {
        Ok(found) => Ok(Commanded {
            speed: found.speed,
            thrust: found.thrust,
            saturated: false,
        }),
        Err(InversionError::NoBracket { max_speed, .. }) if clamp => {
            let n = saturated_speed(model, k, thrust, va, max_speed);
            Ok(Commanded {
                speed: n,
                thrust: model.thrust(k, n, va),
                saturated: true,
            })
        }
        Err(e) => Err(e),
    }
}

/// The speed a saturated thruster runs at when no |n| ≤ `max_speed` gives `thrust`: the
/// limit ±max_speed whose thrust T_k(±max_speed, V_a) is nearer the demand (the simulator
/// clamps to it instead of stopping the run; the linearization refuses saturated points).
pub fn saturated_speed(
    model: &dyn VehicleModel,
    k: usize,
    thrust: f64,
    va: f64,
    max_speed: f64,
) -> f64 {
    let hi = (model.thrust(k, max_speed, va) - thrust).abs();
    let lo = (model.thrust(k, -max_speed, va) - thrust).abs();
    if lo < hi {
        -max_speed
    } else {
        max_speed
    }
}

/// Expand from n0 until r changes sign (or, at the speed limit, |r| ≤ [`THRUST_TOL`]). Returns
/// (a, r(a), b, r(b)) with a < b.
fn bracket(
    r: &impl Fn(f64) -> f64,
    n0: f64,
    r0: f64,
    max_speed: f64,
) -> Option<(f64, f64, f64, f64)> {
    // Preferred direction: thrust increases with n, so a negative residual asks for more speed.
    let first = if r0 < 0.0 { 1.0 } else { -1.0 };
    for dir in [first, -first] {
        let mut h = 0.5_f64.max(0.1 * n0.abs());
        let (mut prev, mut rprev) = (n0, r0);
        loop {
            let n = (n0 + dir * h).clamp(-max_speed, max_speed);
            let rn = r(n);
            // At the speed limit a demand within THRUST_TOL of T(±max_speed) is reached
            // there (the QP asks for exactly the limit thrust, which its table computes with
            // `thrust` while this search may round an ulp the other way).
            let at_limit = n.abs() >= max_speed && rn.abs() <= THRUST_TOL;
            if rn.is_finite() && (rn == 0.0 || at_limit || rn.signum() != rprev.signum()) {
                return Some(if prev < n {
                    (prev, rprev, n, rn)
                } else {
                    (n, rn, prev, rprev)
                });
            }
            if n.abs() >= max_speed {
                break;
            }
            prev = n;
            rprev = rn;
            h *= 2.0;
        }
    }
    None
}

#[allow(clippy::too_many_arguments)]
fn newton_in_bracket(
    model: &dyn VehicleModel,
    k: usize,
    va: f64,
    thrust: f64,
    mut a: f64,
    mut ra: f64,
    mut b: f64,
    mut rb: f64,
    n0: f64,
    r0: f64,
    mut slopes: (f64, f64),
) -> Result<Inverted, InversionError> {
    // The thrust at a speed whose residual is r: r + T_d up to rounding, so evaluate it.
    let at = |n: f64| Inverted {
        speed: n,
        thrust: model.thrust(k, n, va),
        slopes,
    };
    if ra.abs() <= THRUST_TOL {
        return Ok(at(a));
    }
    if rb.abs() <= THRUST_TOL {
        return Ok(at(b));
    }
    // Start from the warm start if it is inside the bracket, else from the better end.
    let (mut n, mut rn) = if n0 > a && n0 < b {
        (n0, r0)
    } else if ra.abs() < rb.abs() {
        (a, ra)
    } else {
        (b, rb)
    };
    let (mut best_n, mut best_r) = (n, rn);
    for _ in 0..MAX_ITER {
        let (dn, dva) = model.dthrust(k, n, va);
        slopes = (dn, dva);
        let mut next = if dn != 0.0 && dn.is_finite() {
            n - rn / dn
        } else {
            f64::NAN
        };
        if !(next > a && next < b) {
            next = 0.5 * (a + b);
        }
        // T at the iterate, kept: the result's thrust is this value (no second call).
        let mut tnext = model.thrust(k, next, va);
        let mut rnext = tnext - thrust;
        if rnext.is_finite() && rnext.abs() > 0.5 * rn.abs() {
            // Newton is not making progress: bisect instead.
            let mid = 0.5 * (a + b);
            if mid != next {
                next = mid;
                tnext = model.thrust(k, next, va);
                rnext = tnext - thrust;
            }
        }
        if !rnext.is_finite() {
            break;
        }
        n = next;
        rn = rnext;
        if rn.abs() < best_r.abs() {
            best_n = n;
            best_r = rn;
        }
        if rn.abs() <= THRUST_TOL {
            return Ok(Inverted {
                speed: n,
                thrust: tnext,
                slopes,
            });
        }
        if rn.signum() == ra.signum() {
            a = n;
            ra = rn;
        } else {
            b = n;
            rb = rn;
        }
        let _ = rb;
        if b - a <= 4.0 * f64::EPSILON * (a.abs().max(b.abs()).max(1e-300)) {
            break;
        }
    }
    Err(InversionError::NoConvergence {
        thruster: k,
        thrust,
        va,
        speed: best_n,
        residual: best_r,
    })
}
