//! The print convention every figure follows: canvases sized in physical units, fonts and
//! line widths in points, and the one text-width estimate the layout uses.
//!
//! A figure is laid out for a printed width: a single column of 3.5 in ([`PrintWidth::Single`])
//! or a double column of 7.16 in ([`PrintWidth::Double`], the IEEE two-column page). The
//! canvas is drawn at [`PX_PER_IN`] = 288 px per inch, three times the nominal 96 px/in of CSS,
//! because plotters' SVG coordinates are whole pixels (288 px/in gives 1/288 in resolution);
//! one point (1/72 in) is therefore [`PX_PER_PT`] = 4 px. A single-column canvas is 1008 px
//! wide, a double-column one 2062 px. Text is 8 pt (ticks, legends) to 9.5 pt (figure
//! captions): font size ÷ canvas width = 8 pt ÷ 3.5 in at least for a single-column figure
//! (8 pt ÷ 7.16 in for a double-column one), so every text prints at ≥ 8 pt at its width.
//! `cli/tests/integration/plots_print.rs` checks this on the SVG text, with the text extents below.
//!
//! Text widths are estimated as 0.6 em per character ([`text_width`]; DejaVu Sans and
//! Helvetica average 0.5–0.58 em over digits and lower-case letters), and every margin is
//! computed from the widths of the texts it has to hold (tick labels, titles, legends), so no
//! label leaves the canvas.

use plotters::style::{FontDesc, FontFamily, FontStyle, IntoFont};

/// Canvas pixels per inch (3 × the CSS 96 px/in; see the module doc).
pub const PX_PER_IN: f64 = 288.0;

/// Canvas pixels per point (1 pt = 1/72 in).
pub const PX_PER_PT: f64 = PX_PER_IN / 72.0;

/// Font family used throughout.
pub const FONT: &str = "sans-serif";

/// Tick labels, pt.
pub const TICK_PT: f64 = 8.0;
/// Legend entries, pt.
pub const LEGEND_PT: f64 = 8.0;
/// Axis descriptions, pt.
pub const AXIS_PT: f64 = 8.5;
/// Panel titles, pt.
pub const TITLE_PT: f64 = 9.0;
/// Figure captions, pt.
pub const CAPTION_PT: f64 = 9.5;
/// The smallest font of any figure, pt (the print rule of the module doc).
pub const MIN_FONT_PT: f64 = 8.0;

/// Data lines, pt.
pub const LINE_PT: f64 = 1.0;
/// Thrust-limit and other secondary dashed lines, pt.
pub const THIN_PT: f64 = 0.75;
/// Axis frame, pt.
pub const FRAME_PT: f64 = 0.5;

/// Width in em of one character in the layout's estimate.
pub const EM_PER_CHAR: f64 = 0.6;

/// The printed width a figure is designed for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PrintWidth {
    /// One column, 3.5 in.
    Single,
    /// Two columns, 7.16 in.
    Double,
}

impl PrintWidth {
    /// Printed width, in.
    pub fn inches(self) -> f64 {
        match self {
            PrintWidth::Single => 3.5,
            PrintWidth::Double => 7.16,
        }
    }

    /// Canvas width, px (rounded down).
    pub fn px(self) -> u32 {
        (self.inches() * PX_PER_IN) as u32
    }
}

/// Points to canvas pixels.
pub fn pt(points: f64) -> f64 {
    points * PX_PER_PT
}

/// Points to whole canvas pixels (rounded, at least 1).
pub fn pt_px(points: f64) -> i32 {
    (points * PX_PER_PT).round().max(1.0) as i32
}

/// Inches to whole canvas pixels (rounded).
pub fn inch_px(inches: f64) -> u32 {
    (inches * PX_PER_IN).round() as u32
}

/// The font of `points` pt. plotters' SVG backend writes `font-size` as the requested size
/// divided by 1.24, so the request is 1.24 × the pixel size wanted.
pub fn font(points: f64) -> FontDesc<'static> {
    (FontFamily::Name(FONT), pt(points) * 1.24, FontStyle::Normal).into_font()
}

/// Estimated width (px) of `text` at `points` pt: [`EM_PER_CHAR`] em per character.
pub fn text_width(text: &str, points: f64) -> f64 {
    EM_PER_CHAR * pt(points) * text.chars().count() as f64
}

/// Height (px) of one line of text at `points` pt, with its leading (1.2 em).
pub fn line_height(points: f64) -> f64 {
    1.2 * pt(points)
}

/// `text` broken at spaces into lines no wider than `max_px` at `points` pt; a word wider
/// than a line is cut into pieces that fit (at least one character each).
pub fn wrap(text: &str, points: f64, max_px: f64) -> Vec<String> {
    let per_line = ((max_px / (EM_PER_CHAR * pt(points))) as usize).max(1);
    let words: Vec<String> = text
        .split_whitespace()
        .flat_map(|w| {
            let chars: Vec<char> = w.chars().collect();
            chars
                .chunks(per_line)
                .map(|c| c.iter().collect::<String>())
                .collect::<Vec<_>>()
        })
        .collect();
    let mut lines: Vec<String> = Vec::new();
    let mut current = String::new();
    for word in &words {
        let word = word.as_str();
        let candidate = if current.is_empty() {
            word.to_string()
        } else {
            format!("{current} {word}")
        };
        if current.is_empty() || text_width(&candidate, points) <= max_px {
            current = candidate;
        } else {
            lines.push(std::mem::take(&mut current));
            current = word.to_string();
        }
    }
    if !current.is_empty() {
        lines.push(current);
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn physical_sizes() {
        assert_eq!(PrintWidth::Single.px(), 1008);
        assert_eq!(PrintWidth::Double.px(), 2062);
        // 8 pt at 288 px/in is 32 px; the ratio to a single column is 8 pt / 3.5 in.
        assert_eq!(pt(8.0), 32.0);
        let ratio = pt(MIN_FONT_PT) / f64::from(PrintWidth::Single.px());
        assert!((ratio - 8.0 / (3.5 * 72.0)).abs() < 1e-12);
    }

    #[test]
    fn wrapping_keeps_width() {
        let text = "Fig. 4(b) Tracking of depth z and pitch θ: FL vs α-UDE vs α-UDE (anti-windup)";
        let max = 600.0;
        let lines = wrap(text, 9.0, max);
        assert!(lines.len() > 1);
        assert!(lines.iter().all(|l| text_width(l, 9.0) <= max), "{lines:?}");
        assert_eq!(lines.join(" "), text);
        assert!(wrap("", 9.0, max).is_empty());
        // A word wider than the line is cut: 10 characters a line at 8 pt in 192 px.
        let cut = wrap("n_t7_vert_aft_starboard", 8.0, 192.0);
        assert_eq!(cut, ["n_t7_vert_", "aft_starbo", "ard"]);
    }
}
