//! Malformed variants of the testbed spec: each must fail with the right [`ErrorKind`], at
//! the line of the offending text (found in the edited text, not hard-coded), naming the
//! right field.

use model_spec::{load, parse_str, ErrorKind, SpecError};
use std::path::{Path, PathBuf};

fn spec_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/testbed_auv.toml")
}

fn testbed_text() -> String {
    std::fs::read_to_string(spec_path()).expect("testbed spec readable")
}

/// 1-based line of byte offset `at`.
fn line_at(text: &str, at: usize) -> usize {
    text[..at].matches('\n').count() + 1
}

/// 1-based line of the first line of `text` that contains `needle` (which must occur once).
fn line_of(text: &str, needle: &str) -> usize {
    assert_eq!(
        text.matches(needle).count(),
        1,
        "`{needle}` must occur exactly once"
    );
    line_at(text, text.find(needle).unwrap())
}

/// Replace the `nth` (0-based) occurrence of `from` with `to`; returns the edited text and
/// the line where the replacement starts.
fn edit(text: &str, from: &str, nth: usize, to: &str) -> (String, usize) {
    let (at, _) = text
        .match_indices(from)
        .nth(nth)
        .unwrap_or_else(|| panic!("no occurrence {nth} of `{from}`"));
    let edited = format!("{}{}{}", &text[..at], to, &text[at + from.len()..]);
    let line = line_at(&edited, at);
    (edited, line)
}

fn parse(text: &str) -> Result<model_spec::Model, SpecError> {
    parse_str(text, &spec_path())
}

#[track_caller]
fn assert_error(text: &str, kind: ErrorKind, line: usize, field: &str) -> SpecError {
    let err = parse(text).expect_err("the variant must be rejected");
    assert_eq!(err.kind, kind, "{err}");
    assert_eq!(err.line, line, "{err}");
    assert_eq!(err.field, field, "{err}");
    assert!(err.column >= 1, "{err}");
    assert_eq!(err.file, spec_path());
    let shown = err.to_string();
    let mut prefix = format!("{}:{}:{}: ", spec_path().display(), err.line, err.column);
    if !field.is_empty() {
        prefix.push_str(&format!("field `{field}`: "));
    }
    assert!(shown.starts_with(&prefix), "{shown}");
    assert!(!err.message.is_empty());
    err
}

/// Replace occurrence `nth` of `from` with `to`; the error is expected on the line of the
/// replacement that contains `at` (the first line of the replacement if `at` is empty).
struct Case {
    from: &'static str,
    nth: usize,
    to: &'static str,
    at: &'static str,
    kind: ErrorKind,
    field: &'static str,
}

const fn case(
    from: &'static str,
    nth: usize,
    to: &'static str,
    kind: ErrorKind,
    field: &'static str,
) -> Case {
    Case {
        from,
        nth,
        to,
        at: "",
        kind,
        field,
    }
}

const fn case_at(
    from: &'static str,
    nth: usize,
    to: &'static str,
    at: &'static str,
    kind: ErrorKind,
    field: &'static str,
) -> Case {
    Case {
        from,
        nth,
        to,
        at,
        kind,
        field,
    }
}

#[test]
fn testbed_is_valid() {
    parse(&testbed_text()).expect("the unedited testbed parses");
}

#[test]
fn single_line_edits() {
    use ErrorKind::*;
    let cases = [
        case("mass = 80.1", 0, "mass = -80.1", NonPositive, "rigid_body.mass"),
        case("mass = 80.1", 0, "mass = 0", NonPositive, "rigid_body.mass"),
        case("mass = 80.1", 0, "mass = nan", NonFinite, "rigid_body.mass"),
        case("mass = 80.1", 0, "mass = \"80.1\"", WrongType, "rigid_body.mass"),
        case("mass = 80.1", 0, "mass = 80.1.2", Syntax, "rigid_body.mass"),
        case("[rigid_body]", 0, "[rigid_body", Syntax, ""),
        case("weight = 780.87", 0, "weight = 0.0", NonPositive, "rigid_body.weight"),
        case("weight = 780.87", 0, "wieght = 780.87", UnknownKey, "rigid_body.wieght"),
        case("buoyancy = 785.78", 0, "buoyancy = -inf", NonFinite, "rigid_body.buoyancy"),
        case("buoyancy = 785.78", 0, "buoyancy = -1", NonPositive, "rigid_body.buoyancy"),
        case("water_density = 1025.0", 0, "water_density = 0", NonPositive, "environment.water_density"),
        case("gravity = 9.81", 0, "gravity = inf", NonFinite, "environment.gravity"),
        case("gravity = 9.81", 0, "gravity = -9.81", NonPositive, "environment.gravity"),
        case("inertia = { I_yy = 12.01 }", 0, "inertia = { I_yy = 0.0 }", NonPositive, "rigid_body.inertia.I_yy"),
        case("inertia = { I_yy = 12.01 }", 0, "inertia = { I_xx = 1.0 }", MissingField, "rigid_body.inertia.I_yy"),
        case("inertia = { I_yy = 12.01 }", 0, "inertia = { I_yy = 12.01, J = 1 }", UnknownKey, "rigid_body.inertia.J"),
        case(
            "inertia = { I_yy = 12.01 }",
            0,
            "inertia_matrix = [[1.0, 0.1, 0.0], [0.0, 12.01, 0.0], [0.0, 0.0, 1.0]]",
            InertiaNotSymmetric,
            "rigid_body.inertia_matrix[1][0]",
        ),
        case(
            "inertia = { I_yy = 12.01 }",
            0,
            "inertia_matrix = [[0.0, 0.0, 0.0], [0.0, 12.01, 0.0], [0.0, 0.0, 1.0]]",
            InertiaNotPositiveDefinite,
            "rigid_body.inertia_matrix",
        ),
        case_at(
            "inertia = { I_yy = 12.01 }",
            0,
            "inertia = { I_yy = 12.01 }\ninertia_matrix = [[1.0, 0.0, 0.0], [0.0, 12.01, 0.0], [0.0, 0.0, 1.0]]",
            "inertia_matrix",
            Conflict,
            "rigid_body.inertia_matrix",
        ),
        case("center_of_gravity = [0.0, 0.0, 0.025]", 0, "center_of_gravity = [0.0, 0.025]", InvalidValue, "rigid_body.center_of_gravity"),
        case("center_of_gravity = [0.0, 0.0, 0.025]", 0, "center_of_gravity = [0.0, 0.0, nan]", NonFinite, "rigid_body.center_of_gravity[2]"),
        case("direction = [1.0, 0.0, 0.0]", 0, "direction = [1.0, 0.1, 0.0]", NotUnitVector, "thruster[0].direction"),
        case("direction = [0.0, 0.0, -1.0]", 1, "direction = [0.0, 0.0, -1.00001]", NotUnitVector, "thruster[2].direction"),
        case("diameter = 0.073", 1, "diameter = -0.073", NonPositive, "thruster[1].diameter"),
        case_at("diameter = 0.073", 2, "diameter = 0.073\nmax_speed = 0.0", "max_speed", NonPositive, "thruster[2].max_speed"),
        case("X_udot = -4.018", 0, "X_udott = -4.018", UnknownKey, "added_mass.X_udott"),
        case("X_udot = -4.018", 0, "X_udot = true", WrongType, "added_mass.X_udot"),
        case("X_u = -0.230", 0, "X_uw = -0.230", UnknownKey, "damping.X_uw"),
        case("Z_w = -26.561", 0, "Z_w = nan", NonFinite, "damping.Z_w"),
        // M[pitch][heave] = −M_wdot ≠ M[heave][pitch] = −Z_qdot: blamed on M_wdot.
        case("M_wdot = 0.240", 0, "M_wdot = 0.5", MassMatrixNotSymmetric, "added_mass.M_wdot"),
        // M₃₃ = I_yy − M_qdot = 12.01 − 19.56 < 0.
        case("M_qdot = -19.560", 0, "M_qdot = 19.560", MassMatrixNotPositiveDefinite, "added_mass.M_qdot"),
        // M₁₁ = m − X_udot = 80.1 − 90 < 0.
        case("X_udot = -4.018", 0, "X_udot = 90.0", MassMatrixNotPositiveDefinite, "added_mass.X_udot"),
        case("name = \"testbed_auv\"", 0, "name = \"Testbed-AUV\"", BadName, "name"),
        case("name = \"testbed_auv\"", 0, "name = \"fn\"", BadName, "name"),
        case("name = \"va\"", 0, "name = \"2va\"", BadName, "thruster[2].name"),
        case("name = \"vf\"", 0, "name = \"p\"", DuplicateName, "thruster[1].name"),
        case("dofs = [\"surge\", \"heave\", \"pitch\"]", 0, "dofs = []", Empty, "dofs"),
        case("dofs = [\"surge\", \"heave\", \"pitch\"]", 0, "dofs = [\"surge\", \"heave\", \"pitchh\"]", InvalidValue, "dofs[2]"),
        case(
            "dofs = [\"surge\", \"heave\", \"pitch\"]",
            0,
            "dofs = [\"surge\", \"heave\", \"pitch\", \"heave\"]",
            DuplicateName,
            "dofs[3]",
        ),
        // No thruster has a y component: sway is uncontrollable (M stays SPD: M_sway = m).
        case(
            "dofs = [\"surge\", \"heave\", \"pitch\"]",
            0,
            "dofs = [\"surge\", \"heave\", \"pitch\", \"sway\"]",
            UncontrollableDof,
            "dofs[3]",
        ),
        case("dofs = [\"surge\", \"heave\", \"pitch\"]", 0, "dofs = \"surge\"", WrongType, "dofs"),
        case("coriolis = \"full\"", 0, "coriolis = \"fulll\"", InvalidValue, "options.coriolis"),
        case_at("coriolis = \"full\"", 0, "coriolis = \"full\"\nextra = 1", "extra", UnknownKey, "options.extra"),
        case(
            "propeller_file = \"propellers/wageningen-b4-70-pd1.0.toml\"",
            0,
            "propeller_file = \"propellers/missing.toml\"",
            PropellerFileMissing,
            "thruster[0].propeller_file",
        ),
        case(
            "propeller_file = \"propellers/wageningen-b4-70-pd1.0.toml\"",
            1,
            "propeller = { name = \"x\", AT = [1.0, 2.0], BT = [0.0], AQ = [1.0, 2.0], BQ = [0.0, 1.0] }",
            UnequalLengths,
            "thruster[1].propeller.BT",
        ),
        case(
            "propeller_file = \"propellers/wageningen-b4-70-pd1.0.toml\"",
            2,
            "propeller = { name = \"x\", AT = [], BT = [], AQ = [], BQ = [] }",
            Empty,
            "thruster[2].propeller.AT",
        ),
        case_at(
            "propeller_file = \"propellers/wageningen-b4-70-pd1.0.toml\"",
            2,
            "propeller_file = \"propellers/wageningen-b4-70-pd1.0.toml\"\npropeller = { name = \"x\", AT = [1.0], BT = [0.0], AQ = [1.0], BQ = [0.0] }",
            "propeller =",
            Conflict,
            "thruster[2].propeller",
        ),
        case_at("[added_mass]", 0, "[added_mass]\nmatrix = [[1.0]]", "matrix", Conflict, "added_mass.matrix"),
    ];
    assert!(cases.len() >= 20);
    let text = testbed_text();
    for c in &cases {
        let (edited, edit_line) = edit(&text, c.from, c.nth, c.to);
        let offset = c.to.find(c.at).expect("`at` is part of the replacement");
        let expected = edit_line + c.to[..offset].matches('\n').count();
        let err = std::panic::catch_unwind(|| assert_error(&edited, c.kind, expected, c.field));
        if err.is_err() {
            panic!("case `{}` -> `{}` failed (see above)", c.from, c.to);
        }
    }
}

#[test]
fn missing_field_points_at_its_table() {
    let text = testbed_text();
    let (edited, _) = edit(&text, "weight = 780.87\n", 0, "");
    assert_error(
        &edited,
        ErrorKind::MissingField,
        line_of(&edited, "[rigid_body]"),
        "rigid_body.weight",
    );
    // A thruster without a diameter: its [[thruster]] header (the third one).
    let (edited, _) = edit(&text, "diameter = 0.073\n", 2, "");
    let header = edited.match_indices("\n[[thruster]]").nth(2).unwrap().0 + 1;
    assert_error(
        &edited,
        ErrorKind::MissingField,
        line_at(&edited, header),
        "thruster[2].diameter",
    );
    // A thruster with neither propeller_file nor propeller.
    let (edited, _) = edit(
        &text,
        "propeller_file = \"propellers/wageningen-b4-70-pd1.0.toml\"\n",
        0,
        "",
    );
    let header = edited.match_indices("\n[[thruster]]").next().unwrap().0 + 1;
    assert_error(
        &edited,
        ErrorKind::MissingField,
        line_at(&edited, header),
        "thruster[0].propeller_file",
    );
    // No inertia at all.
    let (edited, _) = edit(&text, "inertia = { I_yy = 12.01 }\n", 0, "");
    assert_error(
        &edited,
        ErrorKind::MissingField,
        line_of(&edited, "[rigid_body]"),
        "rigid_body.inertia",
    );
    // A missing top-level key is reported at the start of the document.
    let (edited, _) = edit(&text, "name = \"testbed_auv\"\n", 0, "");
    assert_error(&edited, ErrorKind::MissingField, 1, "name");
    // All thrusters removed: `thruster` is missing.
    let first = text.find("\n[[thruster]]").unwrap() + 1;
    let edited = text[..first].to_string();
    assert_error(&edited, ErrorKind::MissingField, 1, "thruster");
    // An explicitly empty thruster list (a top-level key, so before the first table).
    let edited = text[..first].replace("\n[environment]", "\nthruster = []\n[environment]");
    assert_error(
        &edited,
        ErrorKind::Empty,
        line_of(&edited, "thruster = []"),
        "thruster",
    );
}

#[test]
fn uncontrollable_heave_names_the_dof() {
    // Both vertical thrusters turned to push along x: nothing acts on heave (nor pitch).
    let text = testbed_text();
    let edited = text.replace(
        "direction = [0.0, 0.0, -1.0]",
        "direction = [1.0, 0.0, 0.0]",
    );
    assert_ne!(edited, text);
    let err = assert_error(
        &edited,
        ErrorKind::UncontrollableDof,
        line_of(&edited, "dofs = [\"surge\", \"heave\", \"pitch\"]"),
        "dofs[1]",
    );
    assert!(err.message.contains("heave"), "{err}");
}

#[test]
fn errors_inside_a_propeller_file_name_that_file() {
    let dir = std::env::temp_dir().join(format!("fathom-spec-errors-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("propellers")).unwrap();
    let spec = dir.join("testbed_auv.toml");
    std::fs::write(&spec, testbed_text()).unwrap();
    let prop_path = dir.join("propellers/wageningen-b4-70-pd1.0.toml");
    let good = std::fs::read_to_string(
        spec_path()
            .parent()
            .unwrap()
            .join("propellers/wageningen-b4-70-pd1.0.toml"),
    )
    .unwrap();

    // A valid copy loads.
    std::fs::write(&prop_path, &good).unwrap();
    load(&spec).expect("the copied spec loads");

    // A NaN inside the propeller file.
    let (bad, line) = edit(&good, "2.5350e-02", 0, "nan");
    std::fs::write(&prop_path, &bad).unwrap();
    let err = load(&spec).unwrap_err();
    assert_eq!(
        (err.kind, err.line, err.field.as_str()),
        (ErrorKind::NonFinite, line, "AT[0]"),
        "{err}"
    );
    assert_eq!(err.file, prop_path);

    // An unknown key inside the propeller file.
    let (bad, line) = edit(&good, "name = ", 0, "nmae = ");
    std::fs::write(&prop_path, &bad).unwrap();
    let err = load(&spec).unwrap_err();
    assert_eq!(
        (err.kind, err.line, err.field.as_str()),
        (ErrorKind::UnknownKey, line, "nmae"),
        "{err}"
    );
    assert_eq!(err.file, prop_path);

    // A syntax error inside the propeller file.
    let (bad, line) = edit(&good, "BT = [", 0, "BT = [[");
    std::fs::write(&prop_path, &bad).unwrap();
    let err = load(&spec).unwrap_err();
    assert_eq!(err.kind, ErrorKind::Syntax, "{err}");
    assert!(err.line >= line, "{err}");
    assert_eq!(err.file, prop_path);

    // The propeller file deleted: reported at the reference in the spec.
    std::fs::remove_file(&prop_path).unwrap();
    let err = load(&spec).unwrap_err();
    let text = testbed_text();
    let first_ref = text.find("propeller_file = ").unwrap();
    assert_eq!(
        (err.kind, err.line, err.field.as_str()),
        (
            ErrorKind::PropellerFileMissing,
            line_at(&text, first_ref),
            "thruster[0].propeller_file"
        ),
        "{err}"
    );
    assert_eq!(err.file, spec);
    assert!(err.message.contains("wageningen-b4-70-pd1.0.toml"), "{err}");

    // Bytes that are not UTF-8.
    let mut bytes = testbed_text().into_bytes();
    let at = bytes.iter().position(|b| *b == b'\n').unwrap() + 1;
    bytes.insert(at, 0xff);
    std::fs::write(&spec, &bytes).unwrap();
    let err = load(&spec).unwrap_err();
    assert_eq!(
        (err.kind, err.line, err.column),
        (ErrorKind::Syntax, 2, 1),
        "{err}"
    );

    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn unreadable_spec_is_io() {
    let missing = Path::new("/nonexistent/fathom/spec.toml");
    let err = load(missing).unwrap_err();
    assert_eq!((err.kind, err.line, err.column), (ErrorKind::Io, 0, 0));
    assert!(
        err.to_string()
            .starts_with("/nonexistent/fathom/spec.toml: "),
        "{err}"
    );
}
