//! [`PlotError`]: why a figure could not be produced.

use std::path::PathBuf;

/// A figure could not be produced.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// `paper_figures` was called without any run.
    #[error("no simulation runs given to plot")]
    NoRuns,
    /// A run has no samples (`t` is empty).
    #[error("run `{controller}` has no samples (t is empty)")]
    NoSamples {
        /// Controller name of the run.
        controller: String,
    },
    /// A per-sample field has a different number of rows than `t`.
    #[error("run `{controller}`: field `{field}` has {rows} rows but t has {samples} samples")]
    LengthMismatch {
        /// Controller name of the run.
        controller: String,
        /// The offending `SimLog` field.
        field: &'static str,
        /// Rows in that field.
        rows: usize,
        /// Samples in `t`.
        samples: usize,
    },
    /// Nothing finite to draw in a figure that cannot be skipped (e.g. a pole map without any
    /// finite eigenvalue).
    #[error("{figure}: no finite data to plot")]
    NoData {
        /// Figure being drawn.
        figure: String,
    },
    /// The data reach beyond what an axis can be drawn and labelled with
    /// ([`super::data::AXIS_MAX`]); the message names the figure and the value.
    #[error("{0}")]
    OutOfRange(String),
    /// The output directory could not be created.
    #[error("cannot create output directory {path}: {source}")]
    CreateDir {
        /// Directory path.
        path: PathBuf,
        /// Underlying I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The SVG file could not be written.
    #[error("cannot write {path}: {source}")]
    Write {
        /// File path.
        path: PathBuf,
        /// Underlying I/O error.
        #[source]
        source: std::io::Error,
    },
    /// plotters reported a drawing failure.
    #[error("drawing {figure} failed: {message}")]
    Draw {
        /// Figure being drawn.
        figure: String,
        /// plotters' error message.
        message: String,
    },
}
