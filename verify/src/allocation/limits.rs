//! Thrust limits of a speed-limited thruster at its current axial inflow.
//!
//! With |n| ≤ n_max (rev/s) and the four-quadrant model T(n, V_a) (Eq. 10, N), the attainable
//! thrust at inflow V_a (m/s) is the interval
//!
//! ```text
//! T_min(V_a) = min_{n ∈ [−n_max, n_max]} T(n, V_a),   T_max(V_a) = max_{…} T(n, V_a).
//! ```
//!
//! (T is continuous in n, so every value in between is reached.) T need not be monotonic in
//! n (C_T*(β) is a Fourier series; at V_a ≠ 0 the reverse quadrants can make thrust turn
//! back), so the extremes are not assumed to lie at ±n_max: T is sampled at
//! [`LIMIT_SAMPLES`] equally spaced speeds, and the best sample of each extreme is refined by
//! golden-section search on the bracket formed by its two neighbours. The refined value
//! replaces the sample only when it is better, so the result is never worse than dense
//! sampling.

use crate::model::VehicleModel;
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

/// Number of equally spaced speeds sampled on [−n_max, n_max].
pub const LIMIT_SAMPLES: usize = 401;

/// Golden-section iterations: the bracket (2 n_max / 400 wide) shrinks by 0.618⁶⁰ ≈ 3e-13.
const GOLDEN_ITERS: usize = 60;

/// (T_min, T_max) in N over n ∈ [−n_max, n_max] at inflow `va` for the thrust map
/// `thrust(n, va)`. `n_max` is used as |n_max|. Non-finite inputs or thrusts give
/// (NaN, NaN), which the allocators reject as invalid input.
pub fn thrust_limits(thrust: &dyn Fn(f64, f64) -> f64, n_max: f64, va: f64) -> (f64, f64) {
    let e = search(thrust, n_max, va);
    (e.t_lo, e.t_hi)
}

/// The extremes of T(·, V_a) on [−n_max, n_max] and the speeds where they were found.
#[derive(Clone, Copy, Debug)]
struct Extremes {
    t_lo: f64,
    n_lo: f64,
    t_hi: f64,
    n_hi: f64,
}

const NAN_EXTREMES: Extremes = Extremes {
    t_lo: f64::NAN,
    n_lo: f64::NAN,
    t_hi: f64::NAN,
    n_hi: f64::NAN,
};

/// The exact search of the module doc (dense samples, golden refinement of the best ones).
fn search(thrust: &dyn Fn(f64, f64) -> f64, n_max: f64, va: f64) -> Extremes {
    let n_max = n_max.abs();
    if !(n_max.is_finite() && va.is_finite()) {
        return NAN_EXTREMES;
    }
    if n_max == 0.0 {
        let t = thrust(0.0, va);
        return if t.is_finite() {
            Extremes {
                t_lo: t,
                n_lo: 0.0,
                t_hi: t,
                n_hi: 0.0,
            }
        } else {
            NAN_EXTREMES
        };
    }
    let step = 2.0 * n_max / (LIMIT_SAMPLES - 1) as f64;
    let speed = |i: usize| {
        if i == LIMIT_SAMPLES - 1 {
            n_max
        } else {
            -n_max + step * i as f64
        }
    };
    let (mut i_lo, mut i_hi) = (0, 0);
    let (mut t_lo, mut t_hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for i in 0..LIMIT_SAMPLES {
        let t = thrust(speed(i), va);
        if !t.is_finite() {
            return NAN_EXTREMES;
        }
        if t < t_lo {
            t_lo = t;
            i_lo = i;
        }
        if t > t_hi {
            t_hi = t;
            i_hi = i;
        }
    }
    let (mut n_lo, mut n_hi) = (speed(i_lo), speed(i_hi));
    let bracket = |i: usize| {
        (
            speed(i.saturating_sub(1)),
            speed((i + 1).min(LIMIT_SAMPLES - 1)),
        )
    };
    let (a, b) = bracket(i_lo);
    let (r, at) = golden_min(&|n| thrust(n, va), a, b);
    if r < t_lo {
        t_lo = r;
        n_lo = at;
    }
    let (a, b) = bracket(i_hi);
    let (r, at) = golden_min(&|n| -thrust(n, va), a, b);
    if -r > t_hi {
        t_hi = -r;
        n_hi = at;
    }
    Extremes {
        t_lo,
        n_lo,
        t_hi,
        n_hi,
    }
}

/// min of f on [a, b] by golden-section search (f assumed unimodal on the bracket); returns
/// the smallest value evaluated, including at a and b, and where it was evaluated.
fn golden_min(f: &dyn Fn(f64) -> f64, mut a: f64, mut b: f64) -> (f64, f64) {
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let (fa, fb) = (f(a), f(b));
    let (mut best, mut at) = if fb < fa { (fb, b) } else { (fa, a) };
    let mut c = b - g * (b - a);
    let mut d = a + g * (b - a);
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..GOLDEN_ITERS {
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = f(d);
        }
    }
    for (v, n) in [(fc, c), (fd, d)] {
        if v < best {
            best = v;
            at = n;
        }
    }
    (best, at)
}

/// (T_min, T_max) of thruster `k` of `model` at inflow `va` (m/s), from `model.thrust(k, n,
/// va)` over |n| ≤ `model.max_speed(k)`; `None` when the thruster has no speed limit
/// (unbounded thrust).
pub fn limits_for_model(model: &dyn VehicleModel, k: usize, va: f64) -> Option<(f64, f64)> {
    let n_max = model.max_speed(k)?;
    Some(thrust_limits(&|n, v| model.thrust(k, n, v), n_max, va))
}

/// (T_min, T_max) of thruster `k` of `model` at inflow `va` (m/s) over |n| ≤
/// [`fathom_control::speed_cap`]: its `max_speed`, or the thrust inversion's bound
/// [`fathom_control::DEFAULT_MAX_SPEED`] when the spec gives none. The limits the allocators
/// bound every free thruster by, so that an allocated thrust is one the inversion can reach.
pub fn speed_limits(model: &dyn VehicleModel, k: usize, va: f64) -> (f64, f64) {
    let n_max = fathom_control::speed_cap(model, k);
    thrust_limits(&|n, v| model.thrust(k, n, v), n_max, va)
}

/// Limits of every thruster of `model` at inflows `va` (nt) into `out` (nt), in the form the
/// allocators take: [`speed_limits`] (finite for finite thrust maps; NaN for non-finite
/// inputs, which the allocators refuse).
pub fn model_limits(model: &dyn VehicleModel, va: &[f64], out: &mut [(f64, f64)]) {
    for (k, (o, v)) in out.iter_mut().zip(va).enumerate() {
        *o = speed_limits(model, k, *v);
    }
}

/// Spacing of the [`LimitTable`]'s inflow grid, m/s (2⁻⁶, so the nodes i·h are exact).
pub const TABLE_STEP: f64 = 1.0 / 64.0;

/// Beyond this |V_a| (m/s) the [`LimitTable`] runs the exact search directly (the table's
/// nodes are a dense array over the inflows met, at most 2·256·64 per thruster).
const TABLE_MAX_INFLOW: f64 = 256.0;

/// Thrust limits at O(1) cost per query: a table on the inflow grid V_i = i·[`TABLE_STEP`]
/// of where the exact search ([`thrust_limits`]) finds the extremes of each speed-limited
/// thruster, filled node by node when first needed (so the same nodes, hence the same
/// results, whatever the order of the queries: runs stay deterministic).
///
/// At inflow V_a in [V_i, V_{i+1}] the candidates for the maximizer are the two limits ±n_max
/// and the maximizers n*_i, n*_{i+1} of the two nodes; T(·, V_a) is evaluated at each
/// candidate, and an interior one is refined by golden-section search on the bracket
/// spanning n*_i and n*_{i+1} widened by one sample spacing (2 n_max/400) each side; the
/// largest value is T̃_max(V_a) (the minimum likewise). That is about 70 thrust evaluations
/// with an interior extremum and 2 (T at ±n_max) without, against ≈ 530 for the exact search.
///
/// Error bound: T̃_max(V_a) is a thrust the thruster produces at V_a (a value of T(n, V_a)
/// with |n| ≤ n_max), so it never overstates the limit, and
/// 0 ≤ T_max(V_a) − T̃_max(V_a) ≤ L_V |V_a − V_i| ≤ L_V · [`TABLE_STEP`] · 2 with
/// L_V = max |∂T/∂V_a| over the cell (T(n*_i, V_a) ≥ T(n*_i, V_i) − L_V |V_a − V_i| =
/// T_max(V_i) − L_V |V_a − V_i| ≥ T_max(V_a) − 2 L_V |V_a − V_i|, T_max being L_V-Lipschitz).
/// When the global maximizer at V_a is a speed limit (the shipped specs at every inflow
/// they meet) the value is exactly the exact search's; in the interior the refinement
/// finds it to the golden section's tolerance (tested against [`thrust_limits`] in
/// `verify/tests/integration/allocation_limits.rs`).
///
/// Tables of one model can share their nodes ([`LimitTable::sharing`], [`LimitNodes`]): a node
/// is a pure function of the model, the thruster and its index, so a node another table
/// computed is the node this one would compute, and sharing changes no result.
#[derive(Clone, Debug, Default)]
pub struct LimitTable {
    /// Per thruster: its speed limit and the nodes computed so far.
    thrusters: Vec<Option<ThrusterTable>>,
    /// Nodes shared with the other tables of the same model (looked up on a local miss).
    shared: Option<Arc<LimitNodes>>,
}

/// The nodes of every [`LimitTable`] of one model, shared between runs (the controllers of a
/// scenario and every sample of a Monte Carlo study, which all design on one nominal model,
/// in parallel):
/// a table looks here when a node is not yet its own, and stores what it computes. Each entry
/// is what [`LimitTable`] computes for (thruster, node index) on that model, whichever run
/// computes it first. Use it only with tables of the model it was made for
/// ([`crate::sim::Setup`] holds the one of its model).
#[derive(Debug, Default)]
pub struct LimitNodes {
    nodes: Mutex<HashMap<(usize, i64), Extremes>>,
}

impl LimitNodes {
    /// No nodes yet.
    pub fn new() -> Self {
        LimitNodes::default()
    }

    /// Number of nodes computed so far (all thrusters).
    pub fn len(&self) -> usize {
        self.nodes.lock().map_or(0, |m| m.len())
    }

    /// No node computed yet.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn get(&self, k: usize, i: i64) -> Option<Extremes> {
        // A poisoned lock only loses the sharing, never a result.
        self.nodes.lock().ok()?.get(&(k, i)).copied()
    }

    fn put(&self, k: usize, i: i64, e: Extremes) {
        if let Ok(mut m) = self.nodes.lock() {
            m.entry((k, i)).or_insert(e);
        }
    }
}

#[derive(Clone, Debug)]
struct ThrusterTable {
    n_max: f64,
    /// Node `base + j` is `nodes[j]`, once computed.
    base: i64,
    nodes: Vec<Option<Extremes>>,
}

impl ThrusterTable {
    /// Node i (V_i = i·h) of thruster `k`: this table's, else `shared`'s, else computed by the
    /// exact search (and given to `shared`).
    fn node(
        &mut self,
        k: usize,
        i: i64,
        thrust: &dyn Fn(f64, f64) -> f64,
        shared: Option<&LimitNodes>,
    ) -> Extremes {
        if self.nodes.is_empty() {
            self.base = i;
        }
        if i < self.base {
            let grow = (self.base - i) as usize;
            self.nodes.splice(0..0, std::iter::repeat_n(None, grow));
            self.base = i;
        }
        let j = (i - self.base) as usize;
        if j >= self.nodes.len() {
            self.nodes.resize(j + 1, None);
        }
        if let Some(e) = self.nodes[j] {
            return e;
        }
        let e = match shared.and_then(|s| s.get(k, i)) {
            Some(e) => e,
            None => {
                let e = search(thrust, self.n_max, i as f64 * TABLE_STEP);
                if let Some(s) = shared {
                    s.put(k, i, e);
                }
                e
            }
        };
        self.nodes[j] = Some(e);
        e
    }
}

impl LimitTable {
    /// An empty table for the thrusters of `model`.
    pub fn new(model: &dyn VehicleModel) -> Self {
        LimitTable {
            thrusters: (0..model.n_thrusters())
                .map(|k| {
                    Some(ThrusterTable {
                        n_max: fathom_control::speed_cap(model, k).abs(),
                        base: 0,
                        nodes: Vec::new(),
                    })
                })
                .collect(),
            shared: None,
        }
    }

    /// An empty table for the thrusters of `model` that shares its nodes through `nodes`
    /// (made for the same model; see [`LimitNodes`]).
    pub fn sharing(model: &dyn VehicleModel, nodes: Arc<LimitNodes>) -> Self {
        LimitTable {
            shared: Some(nodes),
            ..LimitTable::new(model)
        }
    }

    /// [`model_limits`] through the table: the limits of every thruster of `model` (the
    /// model the table was made for) at inflows `va` into `out`.
    pub fn model_limits(&mut self, model: &dyn VehicleModel, va: &[f64], out: &mut [(f64, f64)]) {
        for (k, (o, v)) in out.iter_mut().zip(va).enumerate() {
            *o = self
                .limits(model, k, *v)
                .unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
        }
    }

    /// (T̃_min, T̃_max) of thruster `k` at inflow `va` (see the type's doc); `None` without a
    /// speed limit.
    pub fn limits(&mut self, model: &dyn VehicleModel, k: usize, va: f64) -> Option<(f64, f64)> {
        let shared = self.shared.as_deref();
        let Some(Some(tab)) = self.thrusters.get_mut(k) else {
            return limits_for_model(model, k, va);
        };
        let n_max = tab.n_max;
        let thrust = |n: f64, v: f64| model.thrust(k, n, v);
        if !(va.is_finite() && va.abs() <= TABLE_MAX_INFLOW) || n_max == 0.0 || !n_max.is_finite() {
            return Some(thrust_limits(&thrust, n_max, va));
        }
        let i = (va / TABLE_STEP).floor() as i64;
        let (a, b) = (
            tab.node(k, i, &thrust, shared),
            tab.node(k, i + 1, &thrust, shared),
        );
        if [a.n_lo, a.n_hi, b.n_lo, b.n_hi]
            .iter()
            .any(|n| !n.is_finite())
        {
            return Some(thrust_limits(&thrust, n_max, va));
        }
        let width = 2.0 * n_max / (LIMIT_SAMPLES - 1) as f64;
        let t_hi = extreme(&|n| -thrust(n, va), n_max, width, a.n_hi, b.n_hi);
        let t_lo = extreme(&|n| thrust(n, va), n_max, width, a.n_lo, b.n_lo);
        if t_lo.is_finite() && t_hi.is_finite() {
            Some((t_lo, -t_hi))
        } else {
            Some(thrust_limits(&thrust, n_max, va))
        }
    }
}

/// min of f over the candidates ±n_max, n1, n2 and, when n1 or n2 is interior, the golden
/// section's best by golden
/// on [min(n1, n2) − width, max(n1, n2) + width] ∩ [−n_max, n_max]; NaN if any value is.
fn extreme(f: &dyn Fn(f64) -> f64, n_max: f64, width: f64, n1: f64, n2: f64) -> f64 {
    // NaN-propagating min: a non-finite thrust sends the caller to the exact search.
    let min = |a: f64, b: f64| {
        if a.is_nan() || b.is_nan() {
            f64::NAN
        } else {
            a.min(b)
        }
    };
    let mut best = min(f(n_max), f(-n_max));
    let interior = |n: f64| n.abs() < n_max;
    if interior(n1) || interior(n2) {
        for n in [n1, n2] {
            if interior(n) {
                best = min(best, f(n));
            }
        }
        let a = (n1.min(n2) - width).max(-n_max);
        let b = (n1.max(n2) + width).min(n_max);
        best = min(best, golden_min(f, a, b).0);
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::Cell;

    fn table(n_max: f64) -> ThrusterTable {
        ThrusterTable {
            n_max,
            base: 0,
            nodes: Vec::new(),
        }
    }

    /// A node another table put in the shared store costs no thrust evaluation and is the
    /// node the search gives; without the store every table searches again.
    #[test]
    fn a_shared_node_is_searched_once() {
        let calls = Cell::new(0usize);
        // Thrust that turns back at high speed (an interior maximum near n = 40).
        let thrust = |n: f64, va: f64| {
            calls.set(calls.get() + 1);
            n * (80.0 - n.abs()) - 3.0 * va * n
        };
        let shared = LimitNodes::new();
        let a = table(50.0).node(1, 7, &thrust, Some(&shared));
        let searched = calls.replace(0);
        assert!(searched > 400, "{searched} evaluations");
        let b = table(50.0).node(1, 7, &thrust, Some(&shared));
        assert_eq!(calls.get(), 0);
        let c = table(50.0).node(1, 7, &thrust, None);
        assert_eq!(calls.get(), searched);
        for e in [b, c] {
            assert_eq!(
                [e.t_lo, e.n_lo, e.t_hi, e.n_hi].map(f64::to_bits),
                [a.t_lo, a.n_lo, a.t_hi, a.n_hi].map(f64::to_bits)
            );
        }
        // Another thruster or node of the store is not that entry.
        calls.set(0);
        table(50.0).node(2, 7, &thrust, Some(&shared));
        assert_eq!(calls.get(), searched);
        assert_eq!(shared.len(), 2);
    }
}
