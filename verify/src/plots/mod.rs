//! Figures as SVG (plotters): the paper's Figs. 4–7 from simulation logs
//! ([`paper_figures`]), eigenvalue maps for stability checks ([`pole_map`]) and histograms of
//! Monte Carlo studies ([`histogram`]).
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

pub use error::PlotError;
pub use histogram::histogram;
pub use paper::{display_name, paper_figures};
pub use poles::pole_map;
