//! The spec-facing CLI paths: a 65,536-character thruster name (which panicked
//! `fathom check` with "Formatting argument out of range") and a FIFO spec path (which
//! blocked forever) are bad input, exit 2; `fathom schema spec -o FILE` writes the schema.

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// `fathom --quiet check SPEC [--json]` as the binary runs it (through the library's one
/// entry point): the report rendered, the exit code returned.
fn check(spec: &Path, json: bool) -> ExitCode {
    let mut args: Vec<OsString> = vec!["fathom".into(), "--quiet".into(), "check".into()];
    args.push(spec.into());
    if json {
        args.push("--json".into());
    }
    fathom_cli::fathom(args).into()
}

/// `fathom --quiet schema spec -o OUT` likewise.
fn schema_spec(out: &Path) -> ExitCode {
    let args: Vec<OsString> = vec![
        "fathom".into(),
        "--quiet".into(),
        "schema".into(),
        "spec".into(),
        "-o".into(),
        out.into(),
    ];
    fathom_cli::fathom(args).into()
}

fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("fathom-spec-cli-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn same(a: ExitCode, b: ExitCode) -> bool {
    format!("{a:?}") == format!("{b:?}")
}

fn testbed() -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/testbed_auv.toml");
    std::fs::read_to_string(p).unwrap()
}

#[test]
fn long_thruster_name_is_bad_input_not_a_panic() {
    let dir = scratch("long");
    std::fs::create_dir_all(dir.join("propellers")).unwrap();
    let prop = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../specs/propellers/wageningen-b4-70-pd1.0.toml");
    std::fs::copy(prop, dir.join("propellers/wageningen-b4-70-pd1.0.toml")).unwrap();
    let spec = dir.join("long.toml");
    let text = testbed().replacen(
        "name = \"p\"",
        &format!("name = \"{}\"", "p".repeat(65_536)),
        1,
    );
    assert_ne!(text, testbed());
    std::fs::write(&spec, text).unwrap();
    let code = check(&spec, false);
    assert!(same(code, ExitCode::from(2)), "{code:?}");
    // At the limit the report is printed (exit 0).
    let text = testbed().replacen("name = \"p\"", &format!("name = \"{}\"", "p".repeat(64)), 1);
    std::fs::write(&spec, text).unwrap();
    let code = check(&spec, false);
    assert!(same(code, ExitCode::SUCCESS), "{code:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn fifo_spec_is_bad_input_not_a_hang() {
    let dir = scratch("fifo");
    let fifo = dir.join("spec.toml");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if made.map(|s| s.success()).unwrap_or(false) {
        let code = check(&fifo, true);
        assert!(same(code, ExitCode::from(2)), "{code:?}");
    }
    let code = check(Path::new("/dev/zero"), true);
    assert!(same(code, ExitCode::from(2)), "{code:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn schema_subcommand_writes_the_file() {
    let dir = scratch("schema");
    let out = dir.join("spec.schema.json");
    let code = schema_spec(&out);
    assert!(same(code, ExitCode::SUCCESS), "{code:?}");
    let written = std::fs::read_to_string(&out).unwrap();
    assert_eq!(written, model_spec::spec_schema_json());
    let v: serde_json::Value = serde_json::from_str(&written).unwrap();
    assert_eq!(v["$schema"], "http://json-schema.org/draft-07/schema#");
    assert_eq!(v["title"], "Fathom vehicle spec");
    // An unwritable path is bad input.
    let code = schema_spec(&dir.join("no/such/dir/x.json"));
    assert!(same(code, ExitCode::from(2)), "{code:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}
