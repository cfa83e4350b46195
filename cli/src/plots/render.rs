//! Rendering to SVG files: the document is drawn into memory, then written in one go, so a
//! drawing failure never leaves a half-written file and I/O errors keep their path.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::error::PlotError;
use super::panel::{draw_panel, Panel};
use super::style::{font, line_height, pt, wrap, CAPTION_PT};

/// Draws a `size` (px) SVG with `draw` and writes it to `path`, creating the directories
/// above `path` that do not exist yet (the one place figures create their output directory).
/// `figure` names the figure in errors.
pub fn write_svg<F>(path: &Path, size: (u32, u32), figure: &str, draw: F) -> Result<(), PlotError>
where
    F: FnOnce(&DrawingArea<SVGBackend<'_>, Shift>) -> Result<(), String>,
{
    crate::output::check_output_file(path).map_err(|message| PlotError::Write {
        path: path.to_path_buf(),
        source: std::io::Error::new(std::io::ErrorKind::InvalidInput, message),
    })?;
    let buf = render_svg(size, figure, draw)?;
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|source| PlotError::CreateDir {
            path: dir.to_path_buf(),
            source,
        })?;
    }
    std::fs::write(path, buf).map_err(|source| PlotError::Write {
        path: path.to_path_buf(),
        source,
    })
}

/// The SVG text of a `size` (px) drawing made by `draw` on a white background.
pub fn render_svg<F>(size: (u32, u32), figure: &str, draw: F) -> Result<String, PlotError>
where
    F: FnOnce(&DrawingArea<SVGBackend<'_>, Shift>) -> Result<(), String>,
{
    let draw_err = |message: String| PlotError::Draw {
        figure: figure.to_string(),
        message,
    };
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| draw_err(e.to_string()))?;
        draw(&root).map_err(draw_err)?;
        root.present().map_err(|e| draw_err(e.to_string()))?;
    }
    Ok(buf)
}

/// Height (px) of `caption` wrapped to a canvas `width` px wide, with its padding.
pub fn caption_height(caption: &str, width: u32) -> u32 {
    let lines = wrap(caption, CAPTION_PT, f64::from(width) - 2.0 * pt(4.0)).len();
    (lines as f64 * line_height(CAPTION_PT) + pt(4.0)).ceil() as u32
}

/// `caption` centred on top of `root` (wrapped to its width); returns the area below it.
pub fn draw_caption<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    caption: &str,
) -> Result<DrawingArea<DB, Shift>, String> {
    let (w, _) = root.dim_in_pixel();
    let lines = wrap(caption, CAPTION_PT, f64::from(w) - 2.0 * pt(4.0));
    for (i, line) in lines.iter().enumerate() {
        let y = pt(2.0) + i as f64 * line_height(CAPTION_PT);
        root.draw(&Text::new(
            line.clone(),
            ((w / 2) as i32, y as i32),
            font(CAPTION_PT)
                .into_text_style(root)
                .pos(Pos::new(HPos::Center, VPos::Top)),
        ))
        .map_err(|e| e.to_string())?;
    }
    let (_, below) = root.split_vertically(caption_height(caption, w));
    Ok(below)
}

/// A figure made of panel groups: each group starts a new row of a `ncols`-column grid,
/// under a figure `caption`. Empty cells stay blank.
pub fn draw_grid<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    caption: &str,
    groups: &[Vec<Panel>],
    ncols: usize,
) -> Result<(), String> {
    let ncols = ncols.max(1);
    let area = draw_caption(root, caption)?;
    let rows: Vec<&[Panel]> = groups.iter().flat_map(|g| g.chunks(ncols)).collect();
    if rows.is_empty() {
        return Ok(());
    }
    let cells = area.split_evenly((rows.len(), ncols));
    for (r, row) in rows.iter().enumerate() {
        for (c, panel) in row.iter().enumerate() {
            if let Some(cell) = cells.get(r * ncols + c) {
                draw_panel(cell, panel)?;
            }
        }
    }
    Ok(())
}

/// Rows a [`draw_grid`] layout needs.
pub fn grid_rows(groups: &[Vec<Panel>], ncols: usize) -> usize {
    groups.iter().map(|g| g.len().div_ceil(ncols.max(1))).sum()
}
