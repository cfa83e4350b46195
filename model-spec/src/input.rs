//! Reading an input file (a spec, a propeller file, later a scenario) safely: only a regular
//! file (not a FIFO, which would block forever, nor a device such as `/dev/zero`, which never
//! ends), at most [`MAX_INPUT_BYTES`], and UTF-8 text (a bad byte is reported with its line
//! and column).

use crate::error::{io_error, ErrorKind, Source, SpecError};
use std::io::Read;
use std::path::Path;

/// The largest input file accepted, in bytes (16 MiB). The shipped specs are about 5 KiB; a
/// spec at the format's limits ([`crate::limits`]) is well below 1 MiB.
pub const MAX_INPUT_BYTES: u64 = 16 * 1024 * 1024;

/// Read `path` as UTF-8 text. `what` names the file in messages (e.g. `"spec"`,
/// `"propeller file"`, `"scenario"`).
///
/// Errors: [`ErrorKind::Io`] (no position) if the file cannot be opened or read, is not a
/// regular file (directory, FIFO, socket, device) or is larger than [`MAX_INPUT_BYTES`];
/// [`ErrorKind::Syntax`] at the line and column of the first byte that is not UTF-8.
/// Symbolic links are followed. A file that grows while it is read is cut at the limit and
/// refused, so no input reads more than `MAX_INPUT_BYTES + 1` bytes.
pub fn read_input_file(path: &Path, what: &str) -> Result<String, SpecError> {
    read_input_file_limited(path, what, "TOML", MAX_INPUT_BYTES)
}

/// [`read_input_file`] for a file of another format and size limit: `format` names the
/// expected format in the message that refuses a non-regular file (`"TOML"`, `"JSON"`), and
/// the file may have at most `max_bytes` bytes (a multiple of 1 MiB, named in MiB in the
/// message that refuses a larger file).
///
/// Errors: as [`read_input_file`]'s, with `max_bytes` for [`MAX_INPUT_BYTES`].
pub fn read_input_file_limited(
    path: &Path,
    what: &str,
    format: &str,
    max_bytes: u64,
) -> Result<String, SpecError> {
    let meta = std::fs::metadata(path)
        .map_err(|e| io_error(path, format!("cannot read the {what}: {e}")))?;
    if !meta.is_file() {
        let kind = describe(&meta);
        return Err(io_error(
            path,
            format!(
                "the {what} is not a regular file (it is {kind}); give the path of a {format} file"
            ),
        ));
    }
    if meta.len() > max_bytes {
        return Err(too_large(path, what, meta.len(), max_bytes));
    }
    let file = std::fs::File::open(path)
        .map_err(|e| io_error(path, format!("cannot read the {what}: {e}")))?;
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    file.take(max_bytes + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| io_error(path, format!("cannot read the {what}: {e}")))?;
    if bytes.len() as u64 > max_bytes {
        return Err(too_large(path, what, bytes.len() as u64, max_bytes));
    }
    decode(bytes, path, what)
}

fn too_large(path: &Path, what: &str, len: u64, max_bytes: u64) -> SpecError {
    io_error(
        path,
        format!(
            "the {what} is too large: {len} bytes, the limit is {max_bytes} bytes ({} MiB)",
            max_bytes >> 20
        ),
    )
}

/// What a non-regular file is, for the message.
fn describe(meta: &std::fs::Metadata) -> &'static str {
    if meta.is_dir() {
        return "a directory";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = meta.file_type();
        if t.is_fifo() {
            return "a FIFO";
        }
        if t.is_socket() {
            return "a socket";
        }
        if t.is_char_device() || t.is_block_device() {
            return "a device";
        }
    }
    "not a regular file"
}

/// UTF-8 text, or a [`ErrorKind::Syntax`] error at the first bad byte.
fn decode(bytes: Vec<u8>, path: &Path, what: &str) -> Result<String, SpecError> {
    String::from_utf8(bytes).map_err(|e| {
        let valid = e.utf8_error().valid_up_to();
        let bytes = e.as_bytes();
        // The valid prefix decodes by construction; positions are computed on it.
        let prefix = std::str::from_utf8(&bytes[..valid]).unwrap_or_default();
        Source::new(prefix, path).error(
            ErrorKind::Syntax,
            valid..valid,
            "",
            format!(
                "the {what} is not valid UTF-8 (byte 0x{:02x})",
                bytes[valid]
            ),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refuses_what_is_not_a_regular_file() {
        let e = read_input_file(Path::new("/"), "spec").unwrap_err();
        assert_eq!(e.kind, ErrorKind::Io);
        assert!(e.message.contains("a directory"), "{e}");
        #[cfg(unix)]
        {
            let e = read_input_file(Path::new("/dev/zero"), "spec").unwrap_err();
            assert!(e.message.contains("a device"), "{e}");
        }
    }
}
