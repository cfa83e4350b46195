//! One panel: a declarative time-series (or x–y) description ([`Panel`], [`Line`]), and the
//! axes every figure kind draws on ([`axes`]): title, legend, tick labels and margins laid out
//! from the estimated widths of their texts in the print convention of [`super::style`].

use plotters::coord::ranged1d::{BoldPoints, Ranged};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::data::{axis_range, extent};
use super::style::{
    font, line_height, pt, pt_px, text_width, wrap, AXIS_PT, FRAME_PT, LEGEND_PT, TICK_PT, TITLE_PT,
};

/// How a line is stroked.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stroke {
    /// Continuous line (simulation runs).
    Solid,
    /// Dashed line (references, true values, limits).
    Dashed,
}

/// One line of a panel, already split into finite, decimated segments.
#[derive(Clone, Debug)]
pub struct Line {
    /// Legend label; an empty label adds no legend entry (e.g. the second line of a pair
    /// that shares one entry).
    pub label: String,
    /// Finite polyline segments (see [`super::data::segments`]).
    pub segments: Vec<Vec<(f64, f64)>>,
    /// Line colour.
    pub color: RGBColor,
    /// Stroke.
    pub stroke: Stroke,
    /// Line width, pt.
    pub width_pt: f64,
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

/// Tick label: at most 6 significant decimals, no trailing noise (`0.30000000000000004`).
pub fn tick(v: f64) -> String {
    let r = (v * 1e6).round() / 1e6;
    let r = if r == 0.0 { 0.0 } else { r }; // no "-0"
    format!("{r}")
}

/// Colours of the named sets 0, 1, … of a pole map or histogram (cycling).
pub const SET_COLORS: [RGBColor; 5] = [
    RGBColor(213, 62, 0),
    RGBColor(0, 90, 181),
    RGBColor(0, 140, 80),
    RGBColor(128, 60, 170),
    RGBColor(230, 159, 0),
];

/// Colour of the legend frame (one `<rect>` per legend, nothing else in a figure has it).
pub const LEGEND_FRAME: RGBColor = RGBColor(110, 110, 110);

/// A marker shape of a scatter legend entry and series.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Marker {
    /// ×.
    Cross,
    /// ○.
    Circle,
    /// △.
    Triangle,
}

/// The sample drawn before a legend label.
#[derive(Clone, Copy, Debug)]
pub enum Key {
    /// A line sample (solid or dashed) of the line's colour and width.
    Line(RGBColor, Stroke, f64),
    /// A vertical line sample (an axis drawn across the panel).
    Vertical(RGBColor, f64),
    /// A marker.
    Marker(Marker, RGBColor),
}

/// One legend entry.
#[derive(Clone, Debug)]
pub struct Entry {
    /// The text.
    pub label: String,
    /// Its sample.
    pub key: Key,
}

/// Length of a legend sample, pt.
const KEY_PT: f64 = 14.0;
/// Gap between a legend sample and its label, pt.
const KEY_GAP_PT: f64 = 3.0;
/// Gap between legend entries on one row, pt.
const ENTRY_GAP_PT: f64 = 8.0;
/// Padding inside the legend frame, pt.
const LEGEND_PAD_PT: f64 = 2.5;
/// Padding at the panel's edges, pt.
const EDGE_PT: f64 = 3.0;
/// Dash and gap of a dashed line, pt.
pub const DASH_PT: (f64, f64) = (3.0, 2.0);
/// Tick mark length, pt.
const TICK_LEN_PT: f64 = 2.5;

/// A legend entry's label lines: wrapped so that sample and label fit `max_w` px.
fn entry_lines(e: &Entry, max_w: f64) -> Vec<String> {
    let room = max_w - 2.0 * pt(LEGEND_PAD_PT) - pt(KEY_PT + KEY_GAP_PT);
    let lines = wrap(&e.label, LEGEND_PT, room);
    if lines.is_empty() {
        vec![String::new()]
    } else {
        lines
    }
}

/// Legend entries arranged in rows no wider than `max_w` px (a label too long for a row is
/// wrapped onto lines of its own): (rows of entry indices, the widest row's width).
fn legend_rows(entries: &[Entry], max_w: f64) -> (Vec<Vec<usize>>, f64) {
    let entry_w = |e: &Entry| {
        pt(KEY_PT + KEY_GAP_PT)
            + entry_lines(e, max_w)
                .iter()
                .map(|l| text_width(l, LEGEND_PT))
                .fold(0.0, f64::max)
    };
    let inner = max_w - 2.0 * pt(LEGEND_PAD_PT);
    let mut rows: Vec<Vec<usize>> = Vec::new();
    let mut widths: Vec<f64> = Vec::new();
    for (i, e) in entries.iter().enumerate() {
        let w = entry_w(e);
        match (rows.last_mut(), widths.last_mut()) {
            (Some(row), Some(rw)) if *rw + pt(ENTRY_GAP_PT) + w <= inner => {
                row.push(i);
                *rw += pt(ENTRY_GAP_PT) + w;
            }
            _ => {
                rows.push(vec![i]);
                widths.push(w);
            }
        }
    }
    let widest = widths.iter().copied().fold(0.0, f64::max);
    (rows, widest + 2.0 * pt(LEGEND_PAD_PT))
}

/// The tick values plotters' mesh draws for `n` labels on [lo, hi] (the same key points).
fn ticks(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let r: RangedCoordf64 = (lo..hi).into();
    r.key_points(BoldPoints(n))
}

/// The widest of the labels `fmt` gives the ticks of [lo, hi] with `n` labels, px.
fn widest_tick(lo: f64, hi: f64, n: usize, fmt: &dyn Fn(f64) -> String) -> f64 {
    ticks(lo, hi, n)
        .into_iter()
        .map(|v| text_width(&fmt(v), TICK_PT))
        .fold(0.0, f64::max)
}

/// What [`axes`] lays out.
pub struct AxesSpec<'s> {
    /// Panel title (wrapped to the panel width).
    pub title: &'s str,
    /// x-axis description.
    pub x_desc: &'s str,
    /// y-axis description.
    pub y_desc: &'s str,
    /// x range (plotted coordinates).
    pub xr: (f64, f64),
    /// y range (plotted coordinates).
    pub yr: (f64, f64),
    /// Tick values are shown multiplied by this (−1 for a y axis drawn downward).
    pub y_sign: f64,
    /// The legend (none when empty).
    pub legend: &'s [Entry],
}

type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Lays out and draws a panel's frame on `area`: the title on top (wrapped), the legend in
/// one framed box between title and plot (entries wrapped into rows), then the plotting area
/// with grid, ticks and axis descriptions. The left margin holds the widest y tick label
/// and the rotated y description; the right margin half the last x tick label, so every
/// tick label stays on the canvas. Returns the chart to draw the series on.
pub fn axes<'a, DB: DrawingBackend + 'a>(
    area: &'a DrawingArea<DB, Shift>,
    spec: &AxesSpec<'_>,
) -> Result<Chart<'a, DB>, String> {
    let (w, h) = area.dim_in_pixel();
    let (w, h) = (f64::from(w), f64::from(h));
    let edge = pt(EDGE_PT);
    let (x0, x1) = spec.xr;
    let (y0, y1) = spec.yr;
    let ys = spec.y_sign;
    let fmt_x = |v: f64| tick(v);
    let fmt_y = move |v: f64| tick(ys * v);

    let title_lines = wrap(spec.title, TITLE_PT, w - 2.0 * edge);
    let title_h = title_lines.len() as f64 * line_height(TITLE_PT);
    let tick_len = pt_px(TICK_LEN_PT);
    let label_dist = f64::from(2 * tick_len);
    let desc_h = line_height(AXIS_PT);
    let x_area = label_dist + line_height(TICK_PT) + pt(1.5) + desc_h;

    // Tick counts from the space they get: y labels ~3 font heights apart, x labels their
    // own width plus 10 pt apart.
    let plot_h_guess = (h - title_h - x_area - 3.0 * edge).max(pt(20.0));
    let n_y = ((plot_h_guess / (3.0 * pt(TICK_PT))) as usize).clamp(2, 10);
    let y_tick_w = widest_tick(y0, y1, n_y, &fmt_y);
    // The y description, rotated, wrapped to the plot's height (less a tenth for the legend,
    // which is not laid out yet).
    let y_desc = wrap(
        spec.y_desc,
        AXIS_PT,
        0.9 * (plot_h_guess - pt(24.0)).max(pt(20.0)),
    );
    let y_area = y_desc.len().max(1) as f64 * desc_h + pt(2.0) + y_tick_w + label_dist;
    let plot_w_guess = (w - 2.0 * edge - y_area).max(pt(20.0));
    let x_tick_w10 = widest_tick(x0, x1, 10, &fmt_x);
    let n_x = ((plot_w_guess / (x_tick_w10 + pt(10.0))) as usize).clamp(2, 10);
    let last_x = ticks(x0, x1, n_x)
        .into_iter()
        .fold(f64::NEG_INFINITY, f64::max);
    // The last x label is centred on its tick: half of it may reach past the plot's right end.
    let right = if last_x.is_finite() {
        let frac = ((x1 - last_x) / (x1 - x0)).clamp(0.0, 1.0);
        let overhang = 0.5 * text_width(&fmt_x(last_x), TICK_PT) - frac * plot_w_guess;
        edge + overhang.max(0.0)
    } else {
        edge
    };
    // Where plotters puts the plotting area: the whole-pixel margin plus label area.
    let plot_left = f64::from(edge as u32 + y_area.ceil() as u32);
    let plot_w = (w - plot_left - right).max(pt(20.0));

    let (rows, legend_w) = legend_rows(spec.legend, plot_w);
    // Lines of each row: its tallest entry's.
    let row_lines: Vec<usize> = rows
        .iter()
        .map(|r| {
            r.iter()
                .map(|&i| entry_lines(&spec.legend[i], plot_w).len())
                .max()
                .unwrap_or(1)
        })
        .collect();
    let legend_h = if spec.legend.is_empty() {
        0.0
    } else {
        row_lines.iter().sum::<usize>() as f64 * line_height(LEGEND_PT) + 2.0 * pt(LEGEND_PAD_PT)
    };
    let legend_top = edge + title_h + pt(2.0);
    // Above the plot: half a tick label (the top y label is centred on its tick).
    let top = legend_top + legend_h + pt(2.0) + 0.6 * pt(TICK_PT);

    // Title, centred on the panel.
    for (i, line) in title_lines.iter().enumerate() {
        let y = edge + i as f64 * line_height(TITLE_PT);
        area.draw(&Text::new(
            line.clone(),
            ((w / 2.0) as i32, y as i32),
            font(TITLE_PT)
                .into_text_style(area)
                .pos(Pos::new(HPos::Center, VPos::Top)),
        ))
        .map_err(|e| e.to_string())?;
    }
    // Legend: one frame, rows of sample + label, left-aligned with the plot.
    if !spec.legend.is_empty() {
        let lx = plot_left;
        let frame = Rectangle::new(
            [
                (lx as i32, legend_top as i32),
                ((lx + legend_w) as i32, (legend_top + legend_h) as i32),
            ],
            ShapeStyle::from(&LEGEND_FRAME).stroke_width(pt_px(FRAME_PT) as u32),
        );
        area.draw(&frame).map_err(|e| e.to_string())?;
        let mut line0 = 0usize;
        for (row, n_lines) in rows.iter().zip(&row_lines) {
            let cy = |k: usize| {
                legend_top + pt(LEGEND_PAD_PT) + (k as f64 + 0.5) * line_height(LEGEND_PT)
            };
            let mut x = lx + pt(LEGEND_PAD_PT);
            for &i in row {
                let e = &spec.legend[i];
                draw_key(area, e.key, (x, cy(line0)))?;
                let lines = entry_lines(e, plot_w);
                for (k, line) in lines.iter().enumerate() {
                    area.draw(&Text::new(
                        line.clone(),
                        ((x + pt(KEY_PT + KEY_GAP_PT)) as i32, cy(line0 + k) as i32),
                        font(LEGEND_PT)
                            .into_text_style(area)
                            .pos(Pos::new(HPos::Left, VPos::Center)),
                    ))
                    .map_err(|e| e.to_string())?;
                }
                let text_w = lines
                    .iter()
                    .map(|l| text_width(l, LEGEND_PT))
                    .fold(0.0, f64::max);
                x += pt(KEY_PT + KEY_GAP_PT) + text_w + pt(ENTRY_GAP_PT);
            }
            line0 += n_lines;
        }
    }

    let mut chart = ChartBuilder::on(area)
        .margin_top(top as u32)
        .margin_bottom(edge as u32)
        .margin_left(edge as u32)
        .margin_right(right.ceil() as u32)
        .x_label_area_size(x_area.ceil() as u32)
        .y_label_area_size(y_area.ceil() as u32)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| e.to_string())?;
    let fmt_xr = move |v: &f64| fmt_x(*v);
    let fmt_yr = move |v: &f64| fmt_y(*v);
    let frame_style = BLACK.stroke_width(pt_px(FRAME_PT) as u32);
    chart
        .configure_mesh()
        .x_desc(spec.x_desc)
        .x_labels(n_x)
        .y_labels(n_y)
        .x_label_formatter(&fmt_xr)
        .y_label_formatter(&fmt_yr)
        .set_all_tick_mark_size(tick_len)
        .label_style(font(TICK_PT))
        .axis_desc_style(font(AXIS_PT))
        .axis_style(frame_style)
        .bold_line_style(BLACK.mix(0.12).stroke_width(1))
        .light_line_style(BLACK.mix(0.04).stroke_width(1))
        .draw()
        .map_err(|e| e.to_string())?;
    // The y description, centred on the plot, one rotated line after the other.
    let (_, y_px) = chart.plotting_area().get_pixel_range();
    let (_, base_y) = area.get_base_pixel();
    let mid = 0.5 * f64::from(y_px.start + y_px.end) - f64::from(base_y);
    for (i, line) in y_desc.iter().enumerate() {
        area.draw(&Text::new(
            line.clone(),
            ((edge + i as f64 * desc_h) as i32, mid as i32),
            font(AXIS_PT)
                .transform(FontTransform::Rotate270)
                .into_text_style(area)
                .pos(Pos::new(HPos::Center, VPos::Top)),
        ))
        .map_err(|e| e.to_string())?;
    }
    // The frame around the plotting area (no fill: one `<rect>` per panel).
    chart
        .plotting_area()
        .draw(&Rectangle::new([(x0, y0), (x1, y1)], frame_style))
        .map_err(|e| e.to_string())?;
    Ok(chart)
}

/// A legend sample centred vertically at `(x, cy)`, starting at `x`.
fn draw_key<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    key: Key,
    (x, cy): (f64, f64),
) -> Result<(), String> {
    let (x, cy) = (x as i32, cy as i32);
    let len = pt_px(KEY_PT);
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    match key {
        Key::Line(color, stroke, width) => {
            let style = ShapeStyle::from(&color).stroke_width(pt_px(width) as u32);
            match stroke {
                Stroke::Solid => area
                    .draw(&PathElement::new(vec![(x, cy), (x + len, cy)], style))
                    .map_err(err),
                Stroke::Dashed => {
                    let (dash, gap) = (pt_px(DASH_PT.0), pt_px(DASH_PT.1));
                    let mut a = x;
                    while a < x + len {
                        let b = (a + dash).min(x + len);
                        area.draw(&PathElement::new(vec![(a, cy), (b, cy)], style))
                            .map_err(err)?;
                        a = b + gap;
                    }
                    Ok(())
                }
            }
        }
        Key::Vertical(color, width) => {
            let style = ShapeStyle::from(&color).stroke_width(pt_px(width) as u32);
            let half = pt_px(LEGEND_PT * 0.45);
            area.draw(&PathElement::new(
                vec![(x + len / 2, cy - half), (x + len / 2, cy + half)],
                style,
            ))
            .map_err(err)
        }
        Key::Marker(shape, color) => {
            let c = (x + len / 2, cy);
            draw_marker(area, shape, color, c).map_err(err)
        }
    }
}

/// Marker size (radius), pt.
pub const MARKER_PT: f64 = 2.2;

/// One marker at pixel `c` of `area`.
fn draw_marker<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    shape: Marker,
    color: RGBColor,
    c: (i32, i32),
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let style = marker_style(color);
    let r = pt_px(MARKER_PT);
    match shape {
        Marker::Cross => area.draw(&Cross::new(c, r, style)),
        Marker::Circle => area.draw(&Circle::new(c, r, style)),
        Marker::Triangle => area.draw(&TriangleMarker::new(c, r + 2, style)),
    }
}

/// The stroke of markers.
pub fn marker_style(color: RGBColor) -> ShapeStyle {
    ShapeStyle::from(&color).stroke_width(pt_px(0.6) as u32)
}

/// Draws `panel` filling `area`. Errors are plotters' messages.
pub fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
) -> Result<(), String> {
    let sign = if panel.y_down { -1.0 } else { 1.0 };
    let xr = axis_range(
        extent(panel.points().map(|p| p.0)),
        0.0,
        &format!("panel `{}`, x axis ({})", panel.title, panel.x_label),
    )?;
    let yr = axis_range(
        extent(panel.points().map(|p| sign * p.1)),
        0.06,
        &format!("panel `{}`, y axis ({})", panel.title, panel.y_label),
    )?;
    let legend: Vec<Entry> = panel
        .lines
        .iter()
        .filter(|l| !l.label.is_empty() && l.segments.iter().any(|s| !s.is_empty()))
        .map(|l| Entry {
            label: l.label.clone(),
            key: Key::Line(l.color, l.stroke, l.width_pt),
        })
        .collect();
    let mut chart = axes(
        area,
        &AxesSpec {
            title: &panel.title,
            x_desc: &panel.x_label,
            y_desc: &panel.y_label,
            xr,
            yr,
            y_sign: sign,
            legend: &legend,
        },
    )?;
    for line in &panel.lines {
        let style = ShapeStyle::from(&line.color).stroke_width(pt_px(line.width_pt) as u32);
        for seg in line.segments.iter().filter(|s| !s.is_empty()) {
            let pts = seg.iter().map(move |&(x, y)| (x, sign * y));
            match line.stroke {
                Stroke::Solid => chart.draw_series(LineSeries::new(pts, style)).map(|_| ()),
                Stroke::Dashed => chart
                    .draw_series(DashedLineSeries::new(
                        pts,
                        pt_px(DASH_PT.0) as u32,
                        pt_px(DASH_PT.1) as u32,
                        style,
                    ))
                    .map(|_| ()),
            }
            .map_err(|e| e.to_string())?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_clean() {
        assert_eq!(tick(0.1 + 0.2), "0.3");
        assert_eq!(tick(-0.0), "0");
        assert_eq!(tick(-1e-9), "0");
        assert_eq!(tick(120.0), "120");
    }

    #[test]
    fn legend_rows_wrap_within_width() {
        let e = |s: &str| Entry {
            label: s.into(),
            key: Key::Line(BLACK, Stroke::Solid, 1.0),
        };
        let entries = [
            e("reference"),
            e("FL"),
            e("α-UDE"),
            e("α-UDE (anti-windup)"),
        ];
        let one = pt(KEY_PT + KEY_GAP_PT) + text_width("α-UDE (anti-windup)", LEGEND_PT);
        // Wide enough for everything: one row.
        let (rows, _) = legend_rows(&entries, 10_000.0);
        assert_eq!(rows, vec![vec![0, 1, 2, 3]]);
        // Just the longest entry: every entry on its own row or paired when they fit.
        let (rows, w) = legend_rows(&entries, one + 2.0 * pt(LEGEND_PAD_PT));
        assert!(
            rows.len() >= 2 && rows.iter().flatten().count() == 4,
            "{rows:?}"
        );
        assert!(w <= one + 2.0 * pt(LEGEND_PAD_PT) + 1e-9);
    }

    #[test]
    fn ticks_match_plotters_key_points() {
        let t = ticks(0.0, 120.0, 7);
        assert!(t.contains(&120.0) && t.contains(&0.0), "{t:?}");
        assert!(t.len() <= 7);
    }
}
