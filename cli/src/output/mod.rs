//! Output formats: the CSV time series of a simulation log ([`write_csv`], [`csv_header`];
//! columns t, states, references, τ, T, n, Q, d̂, d in SI units) and the one number
//! formatter of every message and table ([`format_number`], [`format_fixed`],
//! [`format_count`]: no 300-digit numbers, a saturated count as `> 1.8e19`).

pub(crate) mod csv;

pub use csv::{header as csv_header, write as write_csv, write_to as write_csv_to};
pub use verify::fmt::{count as format_count, fixed as format_fixed, num as format_number};
