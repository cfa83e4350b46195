//! [`ScenarioError`]: what is wrong in a scenario file, and where.

use std::fmt;
use std::path::PathBuf;

/// An invalid or unreadable scenario: file, 1-based line and column (0 when unknown, e.g. an
/// I/O error), the dotted field path (e.g. `disturbance.heave.amplitude`,
/// `controller[1].gains.pitch.k_d`) and the reason.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenarioError {
    /// The scenario file.
    pub file: PathBuf,
    /// 1-based line (0 when unknown).
    pub line: usize,
    /// 1-based column (0 when unknown).
    pub column: usize,
    /// Dotted field path (empty when the error is not about one field).
    pub field: String,
    /// The reason.
    pub message: String,
}

impl fmt::Display for ScenarioError {
    /// `file:line:col: field `a.b`: message`, as spec errors are written.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        model_spec::write_located(
            f,
            &self.file,
            self.line,
            self.column,
            &self.field,
            &self.message,
        )
    }
}

impl std::error::Error for ScenarioError {}

/// A source position: 1-based line and column (0, 0 = unknown).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Pos {
    /// 1-based line (0 = unknown).
    pub line: usize,
    /// 1-based column (0 = unknown).
    pub column: usize,
}

/// 1-based (line, column) of byte offset `at` in `text` (column counts characters).
pub(crate) fn position(text: &str, at: usize) -> Pos {
    let mut at = at.min(text.len());
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let start = before.rfind('\n').map_or(0, |i| i + 1);
    Pos {
        line,
        column: before[start..].chars().count() + 1,
    }
}
