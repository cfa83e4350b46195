//! Figures as SVG (plotters): the paper's Figs. 4–7 from simulation logs
//! ([`paper_figures`]), eigenvalue maps for stability checks ([`pole_map`]) and histograms of
//! Monte Carlo studies ([`histogram()`]).
//!
//! Every figure is laid out for print (`style`): a single column of 3.5 in or a double column
//! of 7.16 in, drawn at 288 px/in (1 pt = 4 px), fonts of 8–9.5 pt, margins computed from the
//! estimated widths of the tick labels, titles and legends they hold, one legend per panel
//! (framed, between the panel title and the plot).
//!
//! Every drawing is rendered in memory and written in one piece; plotters' failures and I/O
//! errors come back as [`PlotError`], never as panics. Non-finite samples are skipped and
//! long series decimated (min/max envelope, ≤ `MAX_POINTS_PER_LINE` = 2000 points a line).

pub(crate) mod data;
mod error;
mod histogram;
pub(crate) mod panel;
mod paper;
mod poles;
mod render;
pub mod style;

pub use data::{thrust_limits, LimitSeries};
pub use error::PlotError;
pub use histogram::histogram;
pub use paper::{display_name, paper_figures, paper_figures_with, PaperOptions, LIMITS_LABEL};
pub use poles::pole_map;
