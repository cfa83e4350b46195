//! One time-series (or x–y) panel: a declarative description ([`Panel`], [`Line`]) and its
//! drawing onto any plotters drawing area.

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::data::{extent, padded};

/// How a line is stroked.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stroke {
    /// Continuous line (simulation runs).
    Solid,
    /// Dashed line (references, true values).
    Dashed,
}

/// One labelled line of a panel, already split into finite, decimated segments.
#[derive(Clone, Debug)]
pub struct Line {
    /// Legend label.
    pub label: String,
    /// Finite polyline segments (see [`super::data::segments`]).
    pub segments: Vec<Vec<(f64, f64)>>,
    /// Line colour.
    pub color: RGBColor,
    /// Stroke.
    pub stroke: Stroke,
}

/// A panel: title, axis labels (with units) and its lines.
#[derive(Clone, Debug)]
pub struct Panel {
    /// Panel title.
    pub title: String,
    /// x-axis label with unit.
    pub x_label: String,
    /// y-axis label with unit.
    pub y_label: String,
    /// Lines, drawn in order (later on top).
    pub lines: Vec<Line>,
    /// Draw the y axis pointing down (depth): larger values lower on the page.
    pub y_down: bool,
}

impl Panel {
    /// Does any line hold a point?
    pub fn has_data(&self) -> bool {
        self.lines
            .iter()
            .any(|l| l.segments.iter().any(|s| !s.is_empty()))
    }

    fn points(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.lines
            .iter()
            .flat_map(|l| l.segments.iter().flatten().copied())
    }
}

/// Font family used throughout.
pub const FONT: &str = "sans-serif";

/// Tick label: at most 6 significant decimals, no trailing noise (`0.30000000000000004`).
pub fn tick(v: f64) -> String {
    let r = (v * 1e6).round() / 1e6;
    let r = if r == 0.0 { 0.0 } else { r }; // no "-0"
    format!("{r}")
}

/// Does the segment p–q meet the axis-aligned box `[x0, x1] × [y0, y1]`? (Liang–Barsky.)
fn segment_hits_box(p: (f64, f64), q: (f64, f64), (x0, x1, y0, y1): (f64, f64, f64, f64)) -> bool {
    let (dx, dy) = (q.0 - p.0, q.1 - p.1);
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    for (den, num) in [
        (-dx, p.0 - x0),
        (dx, x1 - p.0),
        (-dy, p.1 - y0),
        (dy, y1 - p.1),
    ] {
        if den == 0.0 {
            if num < 0.0 {
                return false;
            }
        } else {
            let r = num / den;
            if den < 0.0 {
                lo = lo.max(r);
            } else {
                hi = hi.min(r);
            }
            if lo > hi {
                return false;
            }
        }
    }
    true
}

/// Where the legend goes, and the y range that leaves room for it.
///
/// `polylines` are in data coordinates; `legend` is the legend box size as fractions of the
/// plotting area (width, height). The first corner (upper right, upper left, lower right,
/// lower left) whose box no line crosses is used; if every corner is crossed, the y range is
/// extended upwards so the data stay below the box and the legend goes upper right.
pub fn place_legend<'p>(
    polylines: impl Iterator<Item = &'p [(f64, f64)]> + Clone,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
    (fw, fh): (f64, f64),
) -> (SeriesLabelPosition, (f64, f64)) {
    let (fw, fh) = (fw.clamp(0.0, 0.9), fh.clamp(0.0, 0.6));
    let to_frac = |(x, y): (f64, f64)| ((x - x0) / (x1 - x0), (y - y0) / (y1 - y0));
    let boxes = [
        (
            SeriesLabelPosition::UpperRight,
            (1.0 - fw, 1.0, 1.0 - fh, 1.0),
        ),
        (SeriesLabelPosition::UpperLeft, (0.0, fw, 1.0 - fh, 1.0)),
        (SeriesLabelPosition::LowerRight, (1.0 - fw, 1.0, 0.0, fh)),
        (SeriesLabelPosition::LowerLeft, (0.0, fw, 0.0, fh)),
    ];
    for (pos, bx) in boxes {
        let crossed = polylines.clone().any(|line| {
            let first = line.first().map(|&p| to_frac(p));
            first.is_some_and(|f| segment_hits_box(f, f, bx))
                || line
                    .windows(2)
                    .any(|w| segment_hits_box(to_frac(w[0]), to_frac(w[1]), bx))
        });
        if !crossed {
            return (pos, (y0, y1));
        }
    }
    // Data top at fraction 1 − fh − 2 % of the new range.
    let top = polylines
        .flat_map(|l| l.iter().map(|p| p.1))
        .fold(y0, f64::max);
    let y1_new = y0 + (top - y0) / (1.0 - fh - 0.02);
    (SeriesLabelPosition::UpperRight, (y0, y1_new.max(y1)))
}

/// Legend box size (px) for `labels` at the 13 px legend font: rows of ~18 px, a 24 px line
/// sample, and the label text at ~6.5 px per character.
pub fn legend_size_px<'l>(labels: impl Iterator<Item = &'l str>) -> (f64, f64) {
    let (rows, chars) = labels.fold((0usize, 0usize), |(r, c), l| {
        (r + 1, c.max(l.chars().count()))
    });
    (48.0 + 6.5 * chars as f64, 10.0 + 18.0 * rows as f64)
}

/// Grid, tick labels and axis descriptions in the figures' common style; tick values are
/// shown multiplied by `x_sign` / `y_sign` (−1 for an axis drawn downward).
pub fn draw_mesh<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    x_desc: &str,
    y_desc: &str,
    x_sign: f64,
    y_sign: f64,
) -> Result<(), String> {
    let fmt_x = move |v: &f64| tick(x_sign * *v);
    let fmt_y = move |v: &f64| tick(y_sign * *v);
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .x_label_formatter(&fmt_x)
        .y_label_formatter(&fmt_y)
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 15))
        .bold_line_style(BLACK.mix(0.12))
        .light_line_style(BLACK.mix(0.04))
        .draw()
        .map_err(|e| e.to_string())
}

/// Draws `panel` filling `area`. Errors are plotters' messages.
pub fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
) -> Result<(), String> {
    let sign = if panel.y_down { -1.0 } else { 1.0 };
    let (x0, x1) = padded(extent(panel.points().map(|p| p.0)), 0.0);
    let (y0, y1) = padded(extent(panel.points().map(|p| sign * p.1)), 0.06);
    // Polylines in plotted coordinates (y negated for a downward axis).
    let plotted: Vec<Vec<(f64, f64)>> = panel
        .lines
        .iter()
        .flat_map(|l| l.segments.iter())
        .map(|s| s.iter().map(|&(x, y)| (x, sign * y)).collect())
        .collect();
    let labels: Vec<&str> = panel
        .lines
        .iter()
        .filter(|l| !l.label.is_empty() && l.segments.iter().any(|s| !s.is_empty()))
        .map(|l| l.label.as_str())
        .collect();
    // Plotting area ≈ the cell minus label areas, margins and caption.
    let (w, h) = area.dim_in_pixel();
    let plot_w = (f64::from(w) - 70.0 - 20.0).max(50.0);
    let plot_h = (f64::from(h) - 42.0 - 20.0 - 28.0).max(50.0);
    let (lw, lh) = legend_size_px(labels.iter().copied());
    let (corner, (y0, y1)) = place_legend(
        plotted.iter().map(Vec::as_slice),
        (x0, x1),
        (y0, y1),
        ((lw + 10.0) / plot_w, (lh + 10.0) / plot_h),
    );

    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, (FONT, 18))
        .margin(10)
        .x_label_area_size(42)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| e.to_string())?;

    draw_mesh(&mut chart, &panel.x_label, &panel.y_label, 1.0, sign)?;

    let mut labelled = false;
    for line in &panel.lines {
        let style = ShapeStyle::from(&line.color).stroke_width(2);
        let mut first = true;
        for seg in line.segments.iter().filter(|s| !s.is_empty()) {
            let pts = seg.iter().map(move |&(x, y)| (x, sign * y));
            let anno = match line.stroke {
                Stroke::Solid => chart.draw_series(LineSeries::new(pts, style)),
                Stroke::Dashed => chart.draw_series(DashedLineSeries::new(pts, 9, 6, style)),
            }
            .map_err(|e| e.to_string())?;
            if first && !line.label.is_empty() {
                let dashed = line.stroke == Stroke::Dashed;
                anno.label(line.label.as_str()).legend(move |(x, y)| {
                    // A 24 px sample: one stroke, or two dashes for a dashed line.
                    let (a, b) = if dashed { (9, 15) } else { (24, 24) };
                    EmptyElement::at((x, y))
                        + PathElement::new(vec![(0, 0), (a, 0)], style)
                        + PathElement::new(vec![(b, 0), (24, 0)], style)
                });
                labelled = true;
            }
            first = false;
        }
    }
    if labelled {
        draw_legend(&mut chart, corner, 13)?;
    }
    Ok(())
}

/// Colours of the named sets 0, 1, … of a pole map or histogram (cycling).
pub const SET_COLORS: [RGBColor; 5] = [
    RGBColor(213, 62, 0),
    RGBColor(0, 90, 181),
    RGBColor(0, 140, 80),
    RGBColor(128, 60, 170),
    RGBColor(230, 159, 0),
];

/// The series legend of `chart` at `corner` in the figures' common style (label font `size`
/// px, translucent white box, grey border).
pub fn draw_legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    corner: SeriesLabelPosition,
    size: u32,
) -> Result<(), String> {
    chart
        .configure_series_labels()
        .position(corner)
        .margin(8)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.4))
        .label_font((FONT, size))
        .draw()
        .map_err(|e| e.to_string())
}

/// A single-chart figure's axes on `root` in the common style: `title` as caption, room for
/// the tick labels, x range `xr` and y range `yr`.
pub fn single_chart<'a, DB: DrawingBackend + 'a>(
    root: &'a DrawingArea<DB, Shift>,
    title: &str,
    xr: (f64, f64),
    yr: (f64, f64),
) -> Result<ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>, String> {
    ChartBuilder::on(root)
        .caption(title, (FONT, 22))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
        .map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_box_intersection() {
        let bx = (0.0, 1.0, 0.0, 1.0);
        assert!(segment_hits_box((0.5, 0.5), (0.5, 0.5), bx)); // point inside
        assert!(!segment_hits_box((1.5, 0.5), (1.5, 0.5), bx)); // point outside
        assert!(segment_hits_box((-1.0, 0.5), (2.0, 0.5), bx)); // passes through
        assert!(segment_hits_box((0.5, -1.0), (0.5, 2.0), bx)); // vertical step edge
        assert!(!segment_hits_box((-1.0, 2.0), (2.0, 1.5), bx)); // above
        assert!(!segment_hits_box((-1.0, 0.5), (0.5, 3.0), bx)); // misses the corner (0, 1)
        assert!(segment_hits_box((-0.5, 0.0), (0.5, 1.0), bx)); // clips the corner (0, 0.5)
    }

    #[test]
    fn legend_avoids_lines_or_makes_headroom() {
        // A line hugging the top: upper corners are crossed, the lower right is free.
        let top = [(0.0, 9.0), (10.0, 9.0)];
        let (pos, yr) = place_legend([&top[..]].into_iter(), (0.0, 10.0), (0.0, 10.0), (0.3, 0.2));
        assert!(matches!(pos, SeriesLabelPosition::LowerRight));
        assert_eq!(yr, (0.0, 10.0));
        // A vertical step crossing at x = 9.5 and a line along the bottom: every corner box
        // is crossed except the upper left.
        let step = [(0.0, 1.0), (9.5, 1.0), (9.5, 9.0), (10.0, 9.0)];
        let (pos, _) = place_legend(
            [&step[..]].into_iter(),
            (0.0, 10.0),
            (0.0, 10.0),
            (0.3, 0.2),
        );
        assert!(matches!(pos, SeriesLabelPosition::UpperLeft));
        // Lines through all four corners: y range grows so the data top (10) sits below the
        // box: y1 = 10 / (1 - 0.2 - 0.02).
        let a = [(0.0, 0.0), (10.0, 10.0)];
        let b = [(0.0, 10.0), (10.0, 0.0)];
        let (pos, (y0, y1)) = place_legend(
            [&a[..], &b[..]].into_iter(),
            (0.0, 10.0),
            (0.0, 10.0),
            (0.3, 0.2),
        );
        assert!(matches!(pos, SeriesLabelPosition::UpperRight));
        assert_eq!(y0, 0.0);
        assert!((y1 - 10.0 / 0.78).abs() < 1e-12, "{y1}");
    }

    #[test]
    fn ticks_are_clean() {
        assert_eq!(tick(0.1 + 0.2), "0.3");
        assert_eq!(tick(-0.0), "0");
        assert_eq!(tick(-1e-9), "0");
        assert_eq!(tick(120.0), "120");
    }
}
