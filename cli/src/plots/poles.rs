//! Eigenvalue (pole) maps: scatter of λ = re + i·im per named set, with the imaginary axis
//! (the stability boundary of a continuous-time system) drawn.

use std::path::Path;

use plotters::prelude::*;

use super::data::{axis_range, extent};
use super::error::PlotError;
use super::panel::{axes, marker_style, AxesSpec, Entry, Key, Marker, MARKER_PT, SET_COLORS};
use super::render::write_svg;
use super::style::{inch_px, pt_px, PrintWidth, LINE_PT, THIN_PT};

/// Writes an SVG pole map to `path` (parent directory created if missing): every finite
/// eigenvalue `(re, im)` of each named set as a marker (× for the first set, ○ for the second,
/// △ for the third, cycling), with the imaginary axis Re λ = 0 drawn as a solid line and the
/// real axis as a light one. Axes: Re λ (1/s), Im λ (rad/s). Non-finite eigenvalues are
/// skipped.
///
/// # Errors
/// [`PlotError::NoData`] if no set holds a finite eigenvalue; I/O and drawing failures.
pub fn pole_map(path: &Path, title: &str, sets: &[(&str, &[(f64, f64)])]) -> Result<(), PlotError> {
    let finite = |p: &&(f64, f64)| p.0.is_finite() && p.1.is_finite();
    let all = || sets.iter().flat_map(|(_, pts)| pts.iter().filter(finite));
    if all().next().is_none() {
        return Err(PlotError::NoData {
            figure: format!("pole map `{title}`"),
        });
    }
    // Both axes include the origin, so the imaginary axis is always in view.
    let range = |v: Option<(f64, f64)>, axis: &str| {
        axis_range(v, 0.1, &format!("pole map `{title}`, {axis} axis"))
            .map_err(PlotError::OutOfRange)
    };
    let xr = range(extent(all().map(|p| p.0).chain([0.0])), "real")?;
    let yr = range(extent(all().map(|p| p.1).chain([0.0])), "imaginary")?;
    const SHAPES: [Marker; 3] = [Marker::Cross, Marker::Circle, Marker::Triangle];
    let mut legend: Vec<Entry> = sets
        .iter()
        .enumerate()
        .map(|(k, (name, _))| Entry {
            label: (*name).to_string(),
            key: Key::Marker(SHAPES[k % 3], SET_COLORS[k % SET_COLORS.len()]),
        })
        .collect();
    legend.push(Entry {
        label: "imaginary axis".into(),
        key: Key::Vertical(BLACK, LINE_PT),
    });
    let size = (PrintWidth::Single.px(), inch_px(3.0));
    write_svg(path, size, title, |root| {
        let mut chart = axes(
            root,
            &AxesSpec {
                title,
                x_desc: "Re λ (1/s)",
                y_desc: "Im λ (rad/s)",
                xr,
                yr,
                y_sign: 1.0,
                legend: &legend,
            },
        )?;
        let err = |e: DrawingAreaErrorKind<_>| e.to_string();
        chart
            .draw_series(LineSeries::new(
                [(xr.0, 0.0), (xr.1, 0.0)],
                BLACK.mix(0.35).stroke_width(pt_px(THIN_PT) as u32),
            ))
            .map_err(err)?;
        chart
            .draw_series(LineSeries::new(
                [(0.0, yr.0), (0.0, yr.1)],
                BLACK.stroke_width(pt_px(LINE_PT) as u32),
            ))
            .map_err(err)?;
        let r = pt_px(MARKER_PT);
        for (k, (_, pts)) in sets.iter().enumerate() {
            let style = marker_style(SET_COLORS[k % SET_COLORS.len()]);
            let pts: Vec<(f64, f64)> = pts.iter().filter(finite).copied().collect();
            match SHAPES[k % 3] {
                Marker::Cross => chart.draw_series(pts.iter().map(|&p| Cross::new(p, r, style))),
                Marker::Circle => chart.draw_series(pts.iter().map(|&p| Circle::new(p, r, style))),
                Marker::Triangle => {
                    chart.draw_series(pts.iter().map(|&p| TriangleMarker::new(p, r + 2, style)))
                }
            }
            .map_err(err)?;
        }
        Ok(())
    })
}
