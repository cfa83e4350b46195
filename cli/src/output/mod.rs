//! Output formats: the CSV time series of a simulation log ([`write_csv`], [`csv_header`];
//! columns t, states, references, τ, T, n, Q, d̂, d in SI units) and the one number
//! formatter of every message and table ([`format_number`], [`format_fixed`],
//! [`format_count`]: no 300-digit numbers, a saturated count as `> 1.8e19`).

pub(crate) mod csv;

use std::path::Path;

/// `path` may be written as an output file: it does not exist yet, or it is a regular file or
/// a character device such as `/dev/null` (following symbolic links). A FIFO (a write would
/// wait forever for a reader), a socket, a block device or a directory is refused, naming
/// what the path is.
pub fn check_output_file(path: &Path) -> Result<(), String> {
    let Ok(meta) = std::fs::metadata(path) else {
        return Ok(());
    };
    let ft = meta.file_type();
    if ft.is_file() {
        return Ok(());
    }
    let what = if ft.is_dir() {
        "a directory"
    } else {
        #[cfg(unix)]
        {
            use std::os::unix::fs::FileTypeExt;
            if ft.is_char_device() {
                return Ok(());
            } else if ft.is_fifo() {
                "a FIFO (the write would wait for a reader; leave out the option to print to \
                 standard output)"
            } else if ft.is_socket() {
                "a socket"
            } else if ft.is_block_device() {
                "a block device"
            } else {
                "not a regular file"
            }
        }
        #[cfg(not(unix))]
        {
            "not a regular file"
        }
    };
    Err(format!(
        "{}: cannot write the output there: it is {what}",
        path.display()
    ))
}

pub use csv::{header as csv_header, write as write_csv, write_to as write_csv_to};
pub use verify::fmt::{count as format_count, fixed as format_fixed, num as format_number};
