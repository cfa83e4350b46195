//! Size limits, input files that are not regular files, derived values that overflow, and
//! the warnings for likely mistakes in a valid spec.

use model_spec::limits::{MAX_FOURIER_COEFFICIENTS, MAX_NAME_LEN, MAX_THRUSTERS};
use model_spec::{load, parse_str, read_input_file, warnings, ErrorKind, MAX_INPUT_BYTES};
use std::path::{Path, PathBuf};

/// A minimal valid spec: surge only, one surge thruster with a reversible inline propeller
/// (C_T*(0) = 0.6, C_T*(π) = −0.4).
fn base() -> String {
    r#"name = "mini"
dofs = ["surge"]
[rigid_body]
mass = 10.0
inertia = { I_xx = 1.0 }
center_of_gravity = [0.0, 0.0, 0.0]
center_of_buoyancy = [0.0, 0.0, 0.0]
weight = 98.1
buoyancy = 98.1
[added_mass]
X_udot = -1.0
[damping]
X_u = -2.0
[[thruster]]
name = "t"
position = [-0.5, 0.0, 0.0]
direction = [1.0, 0.0, 0.0]
diameter = 0.1
propeller = { name = "toy", AT = [0.1, 0.5], BT = [0.0, 0.0], AQ = [0.05, 0.01], BQ = [0.0, 0.0] }
"#
    .to_string()
}

const PROP: &str = r#"propeller = { name = "toy", AT = [0.1, 0.5], BT = [0.0, 0.0], AQ = [0.05, 0.01], BQ = [0.0, 0.0] }"#;

fn parse(text: &str) -> Result<model_spec::Model, model_spec::SpecError> {
    parse_str(text, Path::new("mini.toml"))
}

fn line_of(text: &str, needle: &str) -> usize {
    text.lines().position(|l| l.contains(needle)).unwrap() + 1
}

fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("fathom-spec-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn base_is_valid_and_quiet() {
    let m = parse(&base()).unwrap();
    assert!(warnings(&m).is_empty(), "{:?}", warnings(&m));
}

#[test]
fn long_names_are_refused_at_the_key() {
    let ok = "t".repeat(MAX_NAME_LEN);
    assert!(parse(&base().replace("name = \"t\"", &format!("name = \"{ok}\""))).is_ok());
    // A reproducer: 65,536 characters.
    let long = "t".repeat(65_536);
    let text = base().replace("name = \"t\"", &format!("name = \"{long}\""));
    let e = parse(&text).unwrap_err();
    assert_eq!(
        (e.kind, e.line, e.field.as_str()),
        (
            ErrorKind::LimitExceeded,
            line_of(&text, "tttt"),
            "thruster[0].name"
        )
    );
    assert!(
        e.message.contains("65536 characters") && e.message.contains("64"),
        "{e}"
    );
    assert!(
        e.to_string().len() < 200,
        "the message does not echo the name"
    );
    let long = "v".repeat(MAX_NAME_LEN + 1);
    let e = parse(&base().replace("name = \"mini\"", &format!("name = \"{long}\""))).unwrap_err();
    assert_eq!(
        (e.kind, e.line, e.field.as_str()),
        (ErrorKind::LimitExceeded, 1, "name")
    );
}

fn with_thrusters(n: usize) -> String {
    let head = &base()[..base().find("[[thruster]]").unwrap()];
    let mut s = head.to_string();
    for k in 0..n {
        s.push_str(&format!(
            "[[thruster]]\nname = \"t{k}\"\nposition = [-0.5, 0.0, 0.0]\ndirection = [1.0, 0.0, 0.0]\ndiameter = 0.1\n{PROP}\n"
        ));
    }
    s
}

#[test]
fn thruster_count_is_limited() {
    assert_eq!(
        parse(&with_thrusters(MAX_THRUSTERS))
            .unwrap()
            .thrusters
            .len(),
        MAX_THRUSTERS
    );
    let e = parse(&with_thrusters(1000)).unwrap_err();
    assert_eq!(
        (e.kind, e.field.as_str()),
        (ErrorKind::LimitExceeded, "thruster")
    );
    assert!(e.message.contains("1000 thrusters"), "{e}");
}

#[test]
fn fourier_coefficients_are_limited() {
    let series = |n: usize| {
        let v: Vec<String> = (0..n)
            .map(|k| if k == 0 { "0.1".into() } else { "0.0".into() })
            .collect();
        v.join(", ")
    };
    let prop = |n: usize| {
        let a = series(n);
        let mut at: Vec<String> = vec!["0.1".into(), "0.5".into()];
        at.resize(n, "0.0".into());
        format!(
            "propeller = {{ name = \"big\", AT = [{}], BT = [{a}], AQ = [{a}], BQ = [{a}] }}",
            at.join(", ")
        )
    };
    let m = parse(&base().replace(PROP, &prop(MAX_FOURIER_COEFFICIENTS))).unwrap();
    assert_eq!(
        m.thrusters[0].four_quadrant().unwrap().propeller.at.len(),
        MAX_FOURIER_COEFFICIENTS
    );
    let text = base().replace(PROP, &prop(10_000));
    let e = parse(&text).unwrap_err();
    assert_eq!(
        (e.kind, e.line, e.field.as_str()),
        (
            ErrorKind::LimitExceeded,
            line_of(&text, "propeller ="),
            "thruster[0].propeller.AT"
        )
    );
    assert!(e.message.contains("10000 coefficients"), "{e}");
}

#[test]
fn derived_values_that_overflow_are_errors() {
    // K_Q0 = (1e308 + 1e308) · 0.49 π³ / 8 = inf from finite coefficients.
    let text = base().replace("AQ = [0.05, 0.01]", "AQ = [1e308, 1e308]");
    let e = parse(&text).unwrap_err();
    assert_eq!(
        (e.kind, e.line, e.field.as_str()),
        (
            ErrorKind::NonFiniteDerived,
            line_of(&text, "propeller ="),
            "thruster[0].propeller"
        )
    );
    assert!(e.message.contains("C_Q*"), "{e}");
    // m · g = 1e308 · 9.81 overflows.
    let text = base().replace("mass = 10.0", "mass = 1e308");
    let e = parse(&text).unwrap_err();
    assert_eq!(
        (e.kind, e.line, e.field.as_str()),
        (ErrorKind::NonFiniteDerived, 4, "rigid_body.mass")
    );
    // The yaw arm x e_y − y e_x = 1.5e308 · 0.8 + 1.5e308 · 0.6 overflows.
    let text = base()
        .replace("dofs = [\"surge\"]", "dofs = [\"surge\", \"yaw\"]")
        .replace(
            "inertia = { I_xx = 1.0 }",
            "inertia = { I_xx = 1.0, I_zz = 1.0 }",
        )
        .replace(
            "position = [-0.5, 0.0, 0.0]",
            "position = [1.5e308, -1.5e308, 0.0]",
        )
        .replace("direction = [1.0, 0.0, 0.0]", "direction = [0.6, 0.8, 0.0]");
    let e = parse(&text).unwrap_err();
    assert_eq!(
        (e.kind, e.field.as_str()),
        (ErrorKind::NonFiniteDerived, "thruster[0].position"),
        "{e}"
    );
    // ρ D⁵ with D = 1e100.
    let e = parse(&base().replace("diameter = 0.1", "diameter = 1e100")).unwrap_err();
    assert_eq!(
        (e.kind, e.field.as_str()),
        (ErrorKind::NonFiniteDerived, "thruster[0].diameter")
    );
}

#[test]
fn positive_added_mass_is_warned() {
    let m = parse(&base().replace("X_udot = -1.0", "X_udot = 5.5")).unwrap();
    let w = warnings(&m);
    assert!(
        w.iter()
            .any(|s| s.contains("X_udot = 5.5 > 0") && s.contains("negative")),
        "{w:?}"
    );
}

#[test]
fn mass_in_grams_is_warned() {
    // 10 kg written as 10,000 (grams), W adjusted to m g: B = 98.1 N says ρ∇ = 10 kg.
    let text = base()
        .replace("mass = 10.0", "mass = 10000.0")
        .replace("weight = 98.1", "weight = 98100.0");
    let w = warnings(&parse(&text).unwrap());
    let hit: Vec<_> = w.iter().filter(|s| s.contains("displaced mass")).collect();
    assert_eq!(hit.len(), 1, "{w:?}");
    // m g / B = 98100 / 98.1 = 1000, and ρ∇ = B / g = 10 kg.
    assert!(
        hit[0].contains("1.0000e3") && hit[0].contains("= 10.0000 kg"),
        "{}",
        hit[0]
    );
    // 1.5 × is within the factor 2: only the buoyancy warning.
    let text = base().replace("buoyancy = 98.1", "buoyancy = 147.15");
    let w = warnings(&parse(&text).unwrap());
    assert!(!w.iter().any(|s| s.contains("displaced mass")), "{w:?}");
}

#[test]
fn thrust_in_unmodelled_dofs_is_warned() {
    // A surge thruster 0.2 m below CO also pitches: M = z e_x = 0.2 m per newton.
    let text = base().replace("position = [-0.5, 0.0, 0.0]", "position = [-0.5, 0.0, 0.2]");
    let w = warnings(&parse(&text).unwrap());
    let hit: Vec<_> = w.iter().filter(|s| s.contains("does not model")).collect();
    assert_eq!(hit.len(), 1, "{w:?}");
    assert!(hit[0].contains("t (M 0.2000 m)"), "{}", hit[0]);
    // Tilted 30° down: a Z force of sin 30° = 0.5 per newton, and at x = −0.5 m a pitch
    // moment z e_x − x e_z = 0.5 · 0.5 = 0.25 m per newton.
    let text = base().replace(
        "direction = [1.0, 0.0, 0.0]",
        "direction = [0.8660254037844386, 0.0, 0.5]",
    );
    let w = warnings(&parse(&text).unwrap());
    assert!(
        w.iter().any(|s| s.contains("t (Z 0.5000, M 0.2500 m)")),
        "{w:?}"
    );
}

#[test]
fn propellers_that_cannot_reverse_or_push_are_warned() {
    // One term: C_T* = 0.5 for both directions.
    let text = base().replace(
        PROP,
        r#"propeller = { name = "one", AT = [0.5], BT = [0.0], AQ = [0.05], BQ = [0.0] }"#,
    );
    let w = warnings(&parse(&text).unwrap());
    assert!(
        w.iter().any(|s| s.contains("cannot reverse")
            && s.contains("one-term")
            && s.contains("C_T*(π) = 0.500000")),
        "{w:?}"
    );
    // Two terms of the same sign at β = π: 0.5 − 0.1 = 0.4 > 0.
    let text = base().replace("AT = [0.1, 0.5]", "AT = [0.5, 0.1]");
    let w = warnings(&parse(&text).unwrap());
    assert!(
        w.iter()
            .any(|s| s.contains("cannot reverse") && !s.contains("one-term")),
        "{w:?}"
    );
    // All zero.
    let text = base().replace("AT = [0.1, 0.5]", "AT = [0.0, 0.0]");
    let w = warnings(&parse(&text).unwrap());
    assert!(w.iter().any(|s| s.contains("zero thrust")), "{w:?}");
}

#[test]
fn shipped_propeller_reverses() {
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/testbed_auv.toml");
    let w = warnings(&load(&spec).unwrap());
    assert!(
        !w.iter()
            .any(|s| s.contains("reverse") || s.contains("zero thrust")),
        "{w:?}"
    );
}

#[test]
fn input_files_must_be_regular_and_bounded() {
    let dir = scratch("input");
    // A directory.
    let e = load(&dir).unwrap_err();
    assert_eq!((e.kind, e.line), (ErrorKind::Io, 0));
    assert!(
        e.message.contains("not a regular file") && e.message.contains("directory"),
        "{e}"
    );
    // /dev/zero: a device, refused before reading a byte.
    let e = load(Path::new("/dev/zero")).unwrap_err();
    assert!(e.message.contains("a device"), "{e}");
    // A FIFO would block `open` forever; it is refused from its metadata.
    let fifo = dir.join("spec.fifo");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if made.map(|s| s.success()).unwrap_or(false) {
        let e = load(&fifo).unwrap_err();
        assert!(e.message.contains("a FIFO"), "{e}");
    }
    // Above the size limit (a sparse file: no disk space used).
    let big = dir.join("big.toml");
    let f = std::fs::File::create(&big).unwrap();
    f.set_len(MAX_INPUT_BYTES + 1).unwrap();
    let e = read_input_file(&big, "scenario").unwrap_err();
    assert!(
        e.message.contains("too large") && e.message.contains("the scenario"),
        "{e}"
    );
    // Exactly at the limit is read (and then is simply not UTF-8-invalid: NUL bytes are text).
    f.set_len(MAX_INPUT_BYTES).unwrap();
    assert_eq!(
        read_input_file(&big, "scenario").unwrap().len() as u64,
        MAX_INPUT_BYTES
    );
    // Invalid UTF-8: line and column of the bad byte.
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, b"name = \"x\"\ndofs = [\"s\xffurge\"]\n").unwrap();
    let e = load(&bad).unwrap_err();
    assert_eq!(
        (e.kind, e.line, e.column),
        (ErrorKind::Syntax, 2, 11),
        "{e}"
    );
    assert!(e.message.contains("0xff"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn propeller_file_io_errors_name_the_spec_line_and_thruster() {
    let dir = scratch("propfile");
    std::fs::create_dir_all(dir.join("props/dir.toml")).unwrap();
    let text = base().replace(PROP, "propeller_file = \"props/dir.toml\"");
    let spec = dir.join("v.toml");
    std::fs::write(&spec, &text).unwrap();
    let e = load(&spec).unwrap_err();
    assert_eq!(
        (e.kind, e.line, e.column, e.field.as_str()),
        (
            ErrorKind::Io,
            line_of(&text, "propeller_file"),
            18,
            "thruster[0].propeller_file"
        ),
        "{e}"
    );
    assert_eq!(e.file, spec);
    assert!(
        e.message.contains("dir.toml") && e.message.contains("directory"),
        "{e}"
    );
    // A propeller file that is not UTF-8 is located in that file.
    std::fs::write(dir.join("props/p.toml"), b"name = \"p\"\n\xfe").unwrap();
    std::fs::write(&spec, text.replace("dir.toml", "p.toml")).unwrap();
    let e = load(&spec).unwrap_err();
    assert_eq!((e.kind, e.line, e.column), (ErrorKind::Syntax, 2, 1), "{e}");
    assert_eq!(e.file, dir.join("props/p.toml"));
    std::fs::remove_dir_all(&dir).unwrap();
}
