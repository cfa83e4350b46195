//! Eigenvalue (pole) maps: scatter of λ = re + i·im per named set, with the imaginary axis
//! (the stability boundary of a continuous-time system) drawn.

use std::path::Path;

use plotters::prelude::*;

use super::data::{extent, padded};
use super::error::PlotError;
use super::panel::{
    draw_legend, draw_mesh, legend_size_px, place_legend, single_chart, SET_COLORS,
};
use super::render::write_svg;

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
    let xr = padded(extent(all().map(|p| p.0).chain([0.0])), 0.1);
    let yr = padded(extent(all().map(|p| p.1).chain([0.0])), 0.1);
    // Legend: the set names plus the imaginary axis entry, placed off the markers (each
    // marker counted as a point; the box is padded by more than a marker radius).
    let labels = sets.iter().map(|(n, _)| *n).chain(["imaginary axis"]);
    let (lw, lh) = legend_size_px(labels);
    let (plot_w, plot_h) = (900.0 - 70.0 - 30.0, 700.0 - 45.0 - 30.0 - 35.0);
    let markers: Vec<(f64, f64)> = all().copied().collect();
    let axes = [[(0.0, yr.0), (0.0, yr.1)], [(xr.0, 0.0), (xr.1, 0.0)]];
    let (corner, yr) = place_legend(
        markers
            .iter()
            .map(std::slice::from_ref)
            .chain(axes.iter().map(|a| a.as_slice())),
        xr,
        yr,
        ((lw + 20.0) / plot_w, (lh + 20.0) / plot_h),
    );
    write_svg(path, (900, 700), title, |root| {
        let mut chart = single_chart(root, title, xr, yr)?;
        draw_mesh(&mut chart, "Re λ (1/s)", "Im λ (rad/s)", 1.0, 1.0)?;
        chart
            .draw_series(LineSeries::new([(xr.0, 0.0), (xr.1, 0.0)], BLACK.mix(0.35)))
            .map_err(|e| e.to_string())?;
        chart
            .draw_series(LineSeries::new(
                [(0.0, yr.0), (0.0, yr.1)],
                BLACK.stroke_width(2),
            ))
            .map_err(|e| e.to_string())?
            .label("imaginary axis")
            .legend(|(x, y)| {
                PathElement::new(
                    vec![(x + 12, y - 7), (x + 12, y + 7)],
                    BLACK.stroke_width(2),
                )
            });
        for (k, (name, pts)) in sets.iter().enumerate() {
            let style = ShapeStyle::from(&SET_COLORS[k % SET_COLORS.len()]).stroke_width(2);
            let pts: Vec<(f64, f64)> = pts.iter().filter(finite).copied().collect();
            if pts.is_empty() {
                continue;
            }
            let anno = match k % 3 {
                0 => chart.draw_series(pts.iter().map(|&p| Cross::new(p, 6, style))),
                1 => chart.draw_series(pts.iter().map(|&p| Circle::new(p, 6, style))),
                _ => chart.draw_series(pts.iter().map(|&p| TriangleMarker::new(p, 7, style))),
            }
            .map_err(|e| e.to_string())?;
            let shape = k % 3;
            anno.label(*name)
                .legend(move |(x, y)| -> DynElement<'static, _, _> {
                    match shape {
                        0 => Cross::new((x + 12, y), 6, style).into_dyn(),
                        1 => Circle::new((x + 12, y), 6, style).into_dyn(),
                        _ => TriangleMarker::new((x + 12, y), 7, style).into_dyn(),
                    }
                });
        }
        draw_legend(&mut chart, corner, 14)
    })
}
