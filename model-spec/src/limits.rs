//! Size limits of the spec format, refused at load with [`crate::ErrorKind::LimitExceeded`]
//! at the offending key. They keep every later stage (code generation, interpretation,
//! verification) within seconds and well below 1 GB of memory, and keep names usable as
//! Rust identifiers and in aligned tables. Documented in [`mod@crate::format`].
//!
//! A public module (not re-exported at the crate root) because the format's documentation
//! and the guides name each limit by its path, `model_spec::limits::MAX_…`.

/// Longest vehicle or thruster name, in characters (names become Rust identifiers).
pub const MAX_NAME_LEN: usize = 64;
/// Longest propeller name (a free-form label), in characters.
pub const MAX_LABEL_LEN: usize = 256;
/// Most thrusters in one spec.
pub const MAX_THRUSTERS: usize = 32;
/// Most Fourier coefficients per propeller array (`AT`, `BT`, `AQ`, `BQ`; k = 0 … N−1).
pub const MAX_FOURIER_COEFFICIENTS: usize = 64;
/// Most polynomial coefficients of an open-water K_T or K_Q curve.
pub const MAX_POLYNOMIAL_COEFFICIENTS: usize = 16;
/// Most points of a thrust table row.
pub const MAX_TABLE_POINTS: usize = 256;
