//! Turning logged columns into drawable polylines: column extraction by index, splitting at
//! non-finite samples, and extremes-preserving decimation; and quantities recomputed from a
//! log's states for drawing ([`thrust_limits`]).

use std::sync::Arc;
use verify::allocation::{LimitNodes, LimitTable};
use verify::sim::SimLog;
use verify::{PlantExt, VehicleModel};

/// The thrust limits T_min(V_a(t_k)), T_max(V_a(t_k)) (N) of one speed-limited thruster at
/// every logged sample.
#[derive(Clone, Debug, PartialEq)]
pub struct LimitSeries {
    /// Thruster name.
    pub thruster: String,
    /// T_min per sample, N.
    pub lower: Vec<f64>,
    /// T_max per sample, N.
    pub upper: Vec<f64>,
}

/// The thrust limits the simulation worked with, recomputed from the log: at each logged
/// state x_k the inflow V_a = `model.inflow(x_k)` (m/s, per thruster) and the limits of every
/// thruster with a speed limit through a [`LimitTable`] on `model`, the table the simulator's
/// QP allocation queries (same nodes whatever the query order, so the same values), O(1) per
/// sample; its nodes are shared through `nodes` (one store for every run of `model`). The simulator evaluates the controller at x_k of the step that starts at t_k, which
/// is the logged row, so these are the limits of each logged step. `model` is the
/// controllers' model (in a Monte Carlo sample the nominal one, which the allocation used).
///
/// Empty when the log's states or thrusters are not the model's (a log of another vehicle)
/// or no thruster has a speed limit; a row whose inflow is not finite gives NaN (skipped
/// when drawn).
pub fn thrust_limits(
    log: &SimLog,
    model: &dyn VehicleModel,
    nodes: &Arc<LimitNodes>,
) -> Vec<LimitSeries> {
    let nt = model.n_thrusters();
    if log.state_names != model.state_names() || log.thruster_names != model.thruster_names() {
        return Vec::new();
    }
    let limited: Vec<usize> = (0..nt).filter(|&k| model.max_speed(k).is_some()).collect();
    if limited.is_empty() {
        return Vec::new();
    }
    let mut table = LimitTable::sharing(model, nodes.clone());
    let mut va = vec![0.0; nt];
    let mut out: Vec<LimitSeries> = limited
        .iter()
        .map(|&k| LimitSeries {
            thruster: log.thruster_names[k].clone(),
            lower: Vec::with_capacity(log.x.len()),
            upper: Vec::with_capacity(log.x.len()),
        })
        .collect();
    for x in &log.x {
        let ok = x.len() == model.n_states() && x.iter().all(|v| v.is_finite());
        if ok {
            model.inflow(x, &mut va);
        }
        for (series, &k) in out.iter_mut().zip(&limited) {
            let (lo, hi) = if ok && va[k].is_finite() {
                table
                    .limits(model, k, va[k])
                    .unwrap_or((f64::NAN, f64::NAN))
            } else {
                (f64::NAN, f64::NAN)
            };
            series.lower.push(lo);
            series.upper.push(hi);
        }
    }
    out
}

/// Default cap on the points drawn per line (per figure line, summed over its segments).
pub const MAX_POINTS_PER_LINE: usize = 2000;

/// Column `i` of a row-per-sample table, `scale`d; a missing row or entry is NaN (and is
/// therefore skipped when drawn).
pub fn column<R: AsRef<[f64]>>(
    rows: impl IntoIterator<Item = R>,
    i: usize,
    scale: f64,
) -> Vec<f64> {
    rows.into_iter()
        .map(|r| r.as_ref().get(i).map_or(f64::NAN, |v| v * scale))
        .collect()
}

/// Does the column hold at least one finite value?
pub fn any_finite(ys: &[f64]) -> bool {
    ys.iter().any(|v| v.is_finite())
}

/// Does the column hold at least one finite non-zero value?
pub fn any_nonzero(ys: &[f64]) -> bool {
    ys.iter().any(|v| v.is_finite() && *v != 0.0)
}

/// A polyline `(xs[k], ys[k])` as finite segments (broken wherever either coordinate is
/// non-finite), decimated to at most about `max_points` points in total.
///
/// Decimation splits the index range into buckets and keeps, per finite run inside a bucket,
/// its first, last, minimum-`y` and maximum-`y` points in index order, so steps, spikes and
/// extremes survive (the classic min/max envelope). Pairs beyond the shorter slice are
/// ignored.
pub fn segments(xs: &[f64], ys: &[f64], max_points: usize) -> Vec<Vec<(f64, f64)>> {
    let n = xs.len().min(ys.len());
    let finite = |k: usize| xs[k].is_finite() && ys[k].is_finite();
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    let flush = |current: &mut Vec<(f64, f64)>, out: &mut Vec<Vec<(f64, f64)>>| {
        if !current.is_empty() {
            out.push(std::mem::take(current));
        }
    };
    if n <= max_points.max(4) {
        for k in 0..n {
            if finite(k) {
                current.push((xs[k], ys[k]));
            } else {
                flush(&mut current, &mut out);
            }
        }
        flush(&mut current, &mut out);
        return out;
    }
    let buckets = (max_points / 4).max(1);
    let size = n.div_ceil(buckets);
    let mut start = 0;
    while start < n {
        let end = (start + size).min(n);
        let mut k = start;
        while k < end {
            if !finite(k) {
                flush(&mut current, &mut out);
                k += 1;
                continue;
            }
            // One finite run [k, j) inside the bucket.
            let mut j = k;
            let (mut kmin, mut kmax) = (k, k);
            while j < end && finite(j) {
                if ys[j] < ys[kmin] {
                    kmin = j;
                }
                if ys[j] > ys[kmax] {
                    kmax = j;
                }
                j += 1;
            }
            let mut keep = [k, kmin, kmax, j - 1];
            keep.sort_unstable();
            let mut last = usize::MAX;
            for &idx in &keep {
                if idx != last {
                    current.push((xs[idx], ys[idx]));
                    last = idx;
                }
            }
            k = j;
        }
        start = end;
    }
    flush(&mut current, &mut out);
    out
}

/// The finite extent `(min, max)` of values, or `None` if there is none.
pub fn extent<I: IntoIterator<Item = f64>>(values: I) -> Option<(f64, f64)> {
    values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// The largest magnitude an axis end may have: beyond it the span, the tick spacing and the
/// tick labels (powers of ten above the largest value) overflow double precision (an axis
/// at 1e308 was labelled `inf`).
pub const AXIS_MAX: f64 = 1e300;

/// [`padded`], refused (with a message naming `what` and the offending value) when the data
/// or the padded range reach beyond ±[`AXIS_MAX`] or the span is not finite: such a figure
/// cannot be drawn with finite, distinct tick labels.
pub fn axis_range(
    extent: Option<(f64, f64)>,
    margin: f64,
    what: &str,
) -> Result<(f64, f64), String> {
    let (lo, hi) = padded(extent, margin);
    let ok = |v: f64| v.is_finite() && v.abs() <= AXIS_MAX;
    if ok(lo) && ok(hi) && (hi - lo).is_finite() && hi > lo {
        return Ok((lo, hi));
    }
    let worst = extent.map_or(f64::NAN, |(a, b)| if a.abs() > b.abs() { a } else { b });
    Err(format!(
        "{what}: the data reach {} (axis [{}, {}]), beyond ±{}: an axis cannot be drawn and \
         labelled in double precision; the figure is not written",
        verify::fmt::num(worst),
        verify::fmt::num(lo),
        verify::fmt::num(hi),
        verify::fmt::num(AXIS_MAX)
    ))
}

/// An axis range around `(lo, hi)` with a relative `margin` on both sides; a degenerate
/// (constant) extent is widened by 10 % of its magnitude, or ±1 around zero; `None` gives
/// [0, 1].
pub fn padded(extent: Option<(f64, f64)>, margin: f64) -> (f64, f64) {
    match extent {
        None => (0.0, 1.0),
        Some((lo, hi)) => {
            let span = hi - lo;
            if !span.is_finite() || span <= 1e-12 * lo.abs().max(hi.abs()) {
                let pad = if lo.abs() > 0.0 { 0.1 * lo.abs() } else { 1.0 };
                (lo - pad, hi + pad)
            } else {
                (lo - margin * span, hi + margin * span)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_series_split_at_nan() {
        let xs = [0.0, 1.0, 2.0, 3.0, 4.0];
        let ys = [1.0, f64::NAN, 2.0, 3.0, f64::INFINITY];
        let s = segments(&xs, &ys, 100);
        assert_eq!(s, vec![vec![(0.0, 1.0)], vec![(2.0, 2.0), (3.0, 3.0)]]);
    }

    #[test]
    fn decimation_keeps_extremes_and_ends() {
        let n = 100_000;
        let xs: Vec<f64> = (0..n).map(|k| k as f64).collect();
        let mut ys: Vec<f64> = (0..n).map(|k| (k as f64 * 1e-3).sin()).collect();
        ys[54_321] = 7.0; // a one-sample spike
        ys[77_777] = -9.0;
        let s = segments(&xs, &ys, 2000);
        assert_eq!(s.len(), 1);
        let pts = &s[0];
        assert!(pts.len() <= 2000, "{} points", pts.len());
        assert_eq!(pts[0], (0.0, 0.0));
        assert_eq!(*pts.last().unwrap(), (xs[n - 1], ys[n - 1]));
        assert!(pts.contains(&(54_321.0, 7.0)));
        assert!(pts.contains(&(77_777.0, -9.0)));
        assert!(pts.windows(2).all(|w| w[0].0 < w[1].0), "index order kept");
    }

    #[test]
    fn axis_ranges_beyond_double_precision_are_refused() {
        assert_eq!(axis_range(Some((0.0, 10.0)), 0.05, "p"), Ok((-0.5, 10.5)));
        for e in [
            (1e308, 1e308),
            (-1e308, 1e308),
            (0.0, 1e301),
            (-f64::MAX, 0.0),
        ] {
            let m = axis_range(Some(e), 0.05, "panel `x`").unwrap_err();
            assert!(m.starts_with("panel `x`: the data reach"), "{m}");
        }
        // Up to AXIS_MAX the range is drawn.
        assert!(axis_range(Some((0.0, 1e299)), 0.05, "p").is_ok());
    }

    #[test]
    fn padded_ranges() {
        assert_eq!(padded(None, 0.05), (0.0, 1.0));
        assert_eq!(padded(Some((0.0, 0.0)), 0.05), (-1.0, 1.0));
        assert_eq!(padded(Some((12.5, 12.5)), 0.05), (11.25, 13.75));
        assert_eq!(padded(Some((0.0, 10.0)), 0.05), (-0.5, 10.5));
        assert_eq!(
            extent([f64::NAN, 2.0, -1.0, f64::INFINITY]),
            Some((-1.0, 2.0))
        );
    }
}
