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

use crate::model::VehicleModel;

/// Convergence tolerance on the thrust residual, N.
pub const THRUST_TOL: f64 = 1e-9;
/// Speed bound searched when the spec gives no `max_speed`, rev/s.
pub const DEFAULT_MAX_SPEED: f64 = 1000.0;
const MAX_ITER: usize = 200;
/// Newton steps tried from the warm start before the bracketed search.
pub const FAST_NEWTON_STEPS: usize = 6;

/// Why a thrust could not be inverted.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum InversionError {
    /// Demanded thrust, inflow or warm start is NaN or infinite.
    #[error("thruster {thruster}: non-finite input (thrust {thrust}, inflow {va}, warm start {warm_start})")]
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
    #[error("thruster {thruster}: thrust {thrust} N at inflow {va} m/s is not reachable with |n| <= {max_speed} rev/s")]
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
    #[error("thruster {thruster}: thrust inversion did not converge (thrust {thrust} N, inflow {va} m/s, best residual {residual} N at n = {speed} rev/s)")]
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
}

/// [`invert_thrust`] with the thrust at the speed found.
pub fn invert(
    model: &dyn VehicleModel,
    k: usize,
    thrust: f64,
    va: f64,
    warm_start: f64,
) -> Result<Inverted, InversionError> {
    if !thrust.is_finite() || !va.is_finite() || !warm_start.is_finite() {
        return Err(InversionError::NonFinite {
            thruster: k,
            thrust,
            va,
            warm_start,
        });
    }
    let max_speed = model.max_speed(k).unwrap_or(DEFAULT_MAX_SPEED);
    let r = |n: f64| model.thrust(k, n, va) - thrust;
    let n0 = warm_start.clamp(-max_speed, max_speed);
    let (t0, d0, _) = model.thrust_and_dthrust(k, n0, va);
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
        });
    }
    if let Some(found) = fast_newton(model, k, thrust, va, n0, r0, d0, max_speed) {
        return Ok(found);
    }
    let (a, ra, b, rb) = bracket(&r, n0, r0, max_speed).ok_or(InversionError::NoBracket {
        thruster: k,
        thrust,
        va,
        max_speed,
    })?;
    newton_in_bracket(model, k, va, thrust, a, ra, b, rb, n0, r0)
}

/// Newton from (n0, r0 = T(n0) − T_d, d0 = ∂T/∂n(n0)), |r0| > tolerance, then secant steps.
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
    d0: f64,
    max_speed: f64,
) -> Option<Inverted> {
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
        let t = model.thrust(k, next, va);
        let rnext = t - thrust;
        if !(rnext.is_finite() && rnext.abs() <= 0.5 * r.abs()) {
            return None;
        }
        if rnext.abs() <= THRUST_TOL {
            return Some(Inverted {
                speed: next,
                thrust: t,
            });
        }
        if rnext.signum() != r.signum() {
            // Overshoot: the root lies between n and next.
            let (a, ra, b, rb) = if n < next {
                (n, r, next, rnext)
            } else {
                (next, rnext, n, r)
            };
            return newton_in_bracket(model, k, va, thrust, a, ra, b, rb, next, rnext).ok();
        }
        slope = (rnext - r) / (next - n);
        n = next;
        r = rnext;
    }
    None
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

/// Expand from n0 until r changes sign. Returns (a, r(a), b, r(b)) with a < b.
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
            if rn.is_finite() && (rn == 0.0 || rn.signum() != rprev.signum()) {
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
) -> Result<Inverted, InversionError> {
    // The thrust at a speed whose residual is r: r + T_d up to rounding, so evaluate it.
    let at = |n: f64| Inverted {
        speed: n,
        thrust: model.thrust(k, n, va),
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
        let (dn, _) = model.dthrust(k, n, va);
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
