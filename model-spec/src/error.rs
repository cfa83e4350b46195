//! [`SpecError`]: what went wrong in a spec, and where (file, 1-based line and column, the
//! dotted key path of the field).

use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};

/// The class of a spec error. Each validation rule has its own kind so that callers and tests
/// can tell them apart without parsing messages.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ErrorKind {
    /// The spec or a propeller file could not be read: missing, unreadable, not a regular
    /// file, or larger than [`crate::MAX_INPUT_BYTES`]. No position (line and column 0),
    /// except for a propeller file, whose error is located at its `propeller_file` key in
    /// the spec (field `thruster[k].propeller_file`).
    Io,
    /// Not valid TOML (or not UTF-8).
    Syntax,
    /// A key the format does not define (including malformed hydrodynamic derivative names).
    UnknownKey,
    /// A required key is absent.
    MissingField,
    /// A value of the wrong TOML type (e.g. a string where a number is expected).
    WrongType,
    /// A NaN or infinite number (TOML allows `nan` and `inf`).
    NonFinite,
    /// A quantity that must be strictly positive is not (mass, weight, buoyancy, diameter,
    /// water density, gravity, max_speed, modelled inertia diagonal).
    NonPositive,
    /// A thruster direction whose Euclidean norm differs from 1 by more than 1e-6.
    NotUnitVector,
    /// Propeller coefficient arrays (AT, BT, AQ, BQ) of different lengths.
    UnequalLengths,
    /// A name that is not a Rust identifier `[a-z_][a-z0-9_]*` (or is a Rust keyword).
    BadName,
    /// Two thrusters, or two DOFs, with the same name.
    DuplicateName,
    /// M = M_RB + M_A (restricted to the modelled DOFs) is not symmetric (relative tol 1e-9).
    MassMatrixNotSymmetric,
    /// M = M_RB + M_A (restricted to the modelled DOFs) is not positive definite.
    MassMatrixNotPositiveDefinite,
    /// A full `inertia_matrix` that is not symmetric.
    InertiaNotSymmetric,
    /// A full `inertia_matrix` that is not positive definite.
    InertiaNotPositiveDefinite,
    /// A modelled DOF on which no thruster acts (its row of the configuration matrix is ~0).
    UncontrollableDof,
    /// A `propeller_file` that does not exist.
    PropellerFileMissing,
    /// A list that must not be empty is empty (`dofs`, `thruster`, coefficient arrays).
    Empty,
    /// Two mutually exclusive keys both given, or neither of two alternatives given
    /// (`inertia` / `inertia_matrix`, `propeller` / `propeller_file`, derivatives / `matrix`).
    Conflict,
    /// A value outside its allowed set (unknown DOF name, unknown option, wrong array length).
    InvalidValue,
    /// A diagonal damping derivative of a modelled DOF that injects energy (X_u > 0 or
    /// X_uu > 0 in SNAME signs), without `[options] allow_negative_damping = "reason"`.
    EnergyInjectingDamping,
    /// Beyond a size limit of the format ([`crate::limits`]): a name too long, too many
    /// thrusters or too many propeller coefficients.
    LimitExceeded,
    /// A quantity derived from finite inputs is not finite (it overflows f64): an entry of
    /// the mass matrix, the configuration matrix or the restoring forces, a bollard-pull
    /// coefficient K_T0 / K_Q0, a propeller's coefficient sum, or ρ D⁵.
    NonFiniteDerived,
    /// A thrust table whose `speed` or `thrust` row is not strictly increasing.
    NotMonotone,
    /// A quantity that must be ≥ 0 is negative (torque coefficients, electrical power).
    Negative,
}

/// An invalid or unreadable spec.
///
/// `line` and `column` are 1-based (column counts characters); both are 0 only for
/// [`ErrorKind::Io`]. `field` is the dotted key path, e.g. `rigid_body.mass`,
/// `thruster[1].direction` (0-based array index) or `added_mass.Z_qdot`; it may be empty for
/// syntax errors that are not inside a key. `file` is the file the position refers to: the
/// spec itself, or a propeller file referenced from it.
#[derive(Clone, Debug, PartialEq)]
pub struct SpecError {
    /// What kind of error (I/O, syntax, missing field, invalid value, …).
    pub kind: ErrorKind,
    /// The file the position refers to.
    pub file: PathBuf,
    /// 1-based line (0 only for I/O errors).
    pub line: usize,
    /// 1-based column in characters (0 only for I/O errors).
    pub column: usize,
    /// Dotted key path, e.g. `rigid_body.mass` (may be empty).
    pub field: String,
    /// The reason.
    pub message: String,
}

/// Write a located message as `file:line:col: field `a.b`: message` (the field part is left
/// out when empty, the position when the line is 0). Shared by every located error of
/// Fathom's input files (specs, propeller files, scenarios).
pub fn write_located(
    f: &mut fmt::Formatter<'_>,
    file: &Path,
    line: usize,
    column: usize,
    field: &str,
    message: &str,
) -> fmt::Result {
    write!(f, "{}", file.display())?;
    if line > 0 {
        write!(f, ":{line}:{column}")?;
    }
    write!(f, ": ")?;
    if !field.is_empty() {
        write!(f, "field `{field}`: ")?;
    }
    write!(f, "{message}")
}

impl fmt::Display for SpecError {
    /// `file:line:col: field `a.b`: message` ([`write_located`]).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write_located(
            f,
            &self.file,
            self.line,
            self.column,
            &self.field,
            &self.message,
        )
    }
}

impl std::error::Error for SpecError {}

/// A source text with its file name: turns byte spans into [`SpecError`]s.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Source<'a> {
    pub text: &'a str,
    pub file: &'a Path,
}

impl<'a> Source<'a> {
    pub fn new(text: &'a str, file: &'a Path) -> Self {
        Source { text, file }
    }

    /// 1-based (line, column) of byte offset `at` (clamped to the text; column in chars).
    pub fn position(&self, at: usize) -> (usize, usize) {
        let mut at = at.min(self.text.len());
        while !self.text.is_char_boundary(at) {
            at -= 1;
        }
        let before = &self.text[..at];
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        let column = before[line_start..].chars().count() + 1;
        (line, column)
    }

    /// An error located at the start of `span`.
    pub fn error(
        &self,
        kind: ErrorKind,
        span: Range<usize>,
        field: impl Into<String>,
        message: impl Into<String>,
    ) -> SpecError {
        let (line, column) = self.position(span.start);
        SpecError {
            kind,
            file: self.file.to_path_buf(),
            line,
            column,
            field: field.into(),
            message: message.into(),
        }
    }
}

/// An I/O error reading `file` (no position).
pub(crate) fn io_error(file: &Path, message: impl Into<String>) -> SpecError {
    SpecError {
        kind: ErrorKind::Io,
        file: file.to_path_buf(),
        line: 0,
        column: 0,
        field: String::new(),
        message: message.into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_are_one_based_and_count_chars() {
        let s = Source::new("ab\nçd = 1\n", Path::new("x.toml"));
        assert_eq!(s.position(0), (1, 1));
        assert_eq!(s.position(1), (1, 2));
        assert_eq!(s.position(3), (2, 1));
        // 'ç' is two bytes: byte 5 is the 'd', the second character of line 2.
        assert_eq!(s.position(5), (2, 2));
        // Inside a multi-byte char: snapped back to its start.
        assert_eq!(s.position(4), (2, 1));
        assert_eq!(s.position(10_000), (3, 1));
    }

    #[test]
    fn display_form() {
        let e = Source::new("a\nb = 1", Path::new("v.toml")).error(
            ErrorKind::NonPositive,
            2..3,
            "rigid_body.mass",
            "must be > 0",
        );
        assert_eq!(
            e.to_string(),
            "v.toml:2:1: field `rigid_body.mass`: must be > 0"
        );
        let io = io_error(Path::new("v.toml"), "not found");
        assert_eq!(io.to_string(), "v.toml: not found");
    }
}
