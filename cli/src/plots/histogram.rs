//! Histograms of Monte Carlo results: one outline per named set over shared bins, so the
//! controllers' distributions of one index can be compared on one axis.

use std::path::Path;

use plotters::prelude::*;

use super::data::{axis_range, extent};
use super::error::PlotError;
use super::panel::{axes, AxesSpec, Entry, Key, Stroke, SET_COLORS};
use super::render::write_svg;
use super::style::{inch_px, pt_px, PrintWidth, LINE_PT};

/// Number of bins for `n` values: ⌈√n⌉ clamped to [5, 60].
pub fn bin_count(n: usize) -> usize {
    ((n as f64).sqrt().ceil() as usize).clamp(5, 60)
}

/// Counts of `values` in `bins` equal bins over [lo, hi] (the last bin closed); non-finite
/// values are skipped.
pub fn bin(values: &[f64], lo: f64, hi: f64, bins: usize) -> Vec<usize> {
    let mut counts = vec![0; bins];
    let width = (hi - lo) / bins as f64;
    for &v in values.iter().filter(|v| v.is_finite()) {
        let k = if width > 0.0 {
            (((v - lo) / width).floor() as isize).clamp(0, bins as isize - 1) as usize
        } else {
            0
        };
        counts[k] += 1;
    }
    counts
}

/// Writes an SVG histogram to `path` (parent directory created if missing): each named set of
/// values binned over the shared range of all sets ([`bin_count`] bins of the largest set) and
/// drawn as a step outline with a light fill; x axis `x_label`, y axis the sample count.
///
/// # Errors
/// [`PlotError::NoData`] if no set holds a finite value; I/O and drawing failures.
pub fn histogram(
    path: &Path,
    title: &str,
    x_label: &str,
    sets: &[(&str, &[f64])],
) -> Result<(), PlotError> {
    let all = || {
        sets.iter()
            .flat_map(|(_, v)| v.iter().copied().filter(|v| v.is_finite()))
    };
    let Some((lo, hi)) = extent(all()) else {
        return Err(PlotError::NoData {
            figure: format!("histogram `{title}`"),
        });
    };
    // A degenerate range (every value equal) gets a unit-relative width.
    let (lo, hi) = if hi > lo {
        (lo, hi)
    } else {
        let w = lo.abs().max(1.0) * 1e-3;
        (lo - w, hi + w)
    };
    let bins = bin_count(sets.iter().map(|(_, v)| v.len()).max().unwrap_or(0));
    let width = (hi - lo) / bins as f64;
    let outlines: Vec<Vec<(f64, f64)>> = sets
        .iter()
        .map(|(_, v)| {
            let counts = bin(v, lo, hi, bins);
            let mut pts = vec![(lo, 0.0)];
            for (k, c) in counts.iter().enumerate() {
                let x0 = lo + k as f64 * width;
                pts.push((x0, *c as f64));
                pts.push((x0 + width, *c as f64));
            }
            pts.push((hi, 0.0));
            pts
        })
        .collect();
    let top = outlines
        .iter()
        .flat_map(|o| o.iter().map(|p| p.1))
        .fold(1.0, f64::max);
    let xr = axis_range(
        Some((lo, hi)),
        0.03,
        &format!("histogram `{title}`, x axis"),
    )
    .map_err(PlotError::OutOfRange)?;
    let legend: Vec<Entry> = sets
        .iter()
        .enumerate()
        .map(|(k, (name, _))| Entry {
            label: (*name).to_string(),
            key: Key::Line(SET_COLORS[k % SET_COLORS.len()], Stroke::Solid, LINE_PT),
        })
        .collect();
    let size = (PrintWidth::Single.px(), inch_px(2.6));
    write_svg(path, size, title, |root| {
        let mut chart = axes(
            root,
            &AxesSpec {
                title,
                x_desc: x_label,
                y_desc: "samples",
                xr,
                yr: (0.0, top * 1.05),
                y_sign: 1.0,
                legend: &legend,
            },
        )?;
        for (k, pts) in outlines.iter().enumerate() {
            let color = SET_COLORS[k % SET_COLORS.len()];
            chart
                .draw_series(std::iter::once(Polygon::new(pts.clone(), color.mix(0.12))))
                .map_err(|e| e.to_string())?;
            chart
                .draw_series(LineSeries::new(
                    pts.iter().copied(),
                    color.stroke_width(pt_px(LINE_PT) as u32),
                ))
                .map_err(|e| e.to_string())?;
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn binning_by_hand() {
        // [0, 4] in 4 bins: 0 → 0, 0.99 → 0, 1 → 1, 3.5 → 3, 4 (closed end) → 3.
        assert_eq!(
            bin(&[0.0, 0.99, 1.0, 3.5, 4.0, f64::NAN], 0.0, 4.0, 4),
            vec![2, 1, 0, 2]
        );
        assert_eq!(bin_count(4), 5);
        assert_eq!(bin_count(10_000), 60);
        assert_eq!(bin_count(200), 15);
    }
}
