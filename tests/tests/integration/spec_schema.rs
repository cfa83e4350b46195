//! The committed JSON Schemas (`docs/schema/`) are what `fathom schema` prints, and every
//! shipped spec, propeller file and scenario validates against them (the TOML converted to a JSON
//! value, validated with the pure-Rust `boon` validator). Bless after a format change:
//! `cargo run --release -p fathom-cli -- schema spec -o docs/schema/spec.schema.json` and
//! `cargo run --release -p fathom-cli -- schema propeller -o docs/schema/propeller.schema.json`.

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn committed(name: &str) -> String {
    std::fs::read_to_string(root().join("docs/schema").join(name)).unwrap()
}

/// A compiled schema and its index.
fn compile(name: &str) -> (boon::Schemas, boon::SchemaIndex) {
    let value: serde_json::Value = serde_json::from_str(&committed(name)).unwrap();
    let mut schemas = boon::Schemas::new();
    let mut compiler = boon::Compiler::new();
    let url = format!("file:///fathom/docs/schema/{name}");
    compiler.add_resource(&url, value).unwrap();
    let index = compiler.compile(&url, &mut schemas).unwrap();
    (schemas, index)
}

fn toml_value(text: &str) -> serde_json::Value {
    toml::from_str::<serde_json::Value>(text).unwrap()
}

fn tomls(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    v.sort();
    v
}

#[test]
fn committed_schemas_are_what_fathom_schema_prints() {
    let dir = std::env::temp_dir().join(format!("fathom-spec-schema-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (format, file) in [
        ("spec", "spec.schema.json"),
        ("propeller", "propeller.schema.json"),
        ("scenario", "scenario.schema.json"),
    ] {
        let out = dir.join(file);
        let args = ["fathom", "--quiet", "schema", format, "-o"].map(std::ffi::OsString::from);
        let exit = fathom_cli::fathom(args.into_iter().chain([out.clone().into_os_string()]));
        assert_eq!(exit, verify::Exit::Ok, "fathom schema {format}");
        assert!(
            committed(file) == std::fs::read_to_string(&out).unwrap(),
            "docs/schema/{file} is stale: bless it with `cargo run --release -p fathom-cli -- schema {format} -o docs/schema/{file}`"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn every_shipped_spec_validates_and_names_its_schema() {
    let (schemas, index) = compile("spec.schema.json");
    let dirs = [
        (
            root().join("specs"),
            "#:schema ../docs/schema/spec.schema.json",
        ),
        (
            root().join("examples/embed-model/spec"),
            "#:schema ../../../docs/schema/spec.schema.json",
        ),
    ];
    let mut n = 0;
    for (dir, directive) in dirs {
        for path in tomls(&dir) {
            let text = std::fs::read_to_string(&path).unwrap();
            assert_eq!(text.lines().next(), Some(directive), "{}", path.display());
            // The directive's relative path resolves to the committed schema.
            let rel = directive.trim_start_matches("#:schema ");
            assert!(dir.join(rel).is_file(), "{}", path.display());
            let value = toml_value(&text);
            if let Err(e) = schemas.validate(&value, index) {
                panic!("{} does not validate: {e:#}", path.display());
            }
            // And Fathom itself accepts it.
            model_spec::load(&path).unwrap();
            n += 1;
        }
    }
    assert_eq!(n, 8);
}

#[test]
fn every_shipped_propeller_file_validates() {
    let (schemas, index) = compile("propeller.schema.json");
    let dir = root().join("specs/propellers");
    let files = tomls(&dir);
    assert!(!files.is_empty());
    for path in files {
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(
            text.lines().next(),
            Some("#:schema ../../docs/schema/propeller.schema.json")
        );
        let value = toml_value(&text);
        if let Err(e) = schemas.validate(&value, index) {
            panic!("{} does not validate: {e:#}", path.display());
        }
    }
}

#[test]
fn the_schema_rejects_what_the_parser_rejects_structurally() {
    let (schemas, index) = compile("spec.schema.json");
    let text = std::fs::read_to_string(root().join("specs/testbed_auv.toml")).unwrap();
    let ok = toml_value(&text);
    assert!(schemas.validate(&ok, index).is_ok());
    let edits = [
        ("mass = 80.1", "mass = -80.1"),           // exclusiveMinimum 0
        ("mass = 80.1", "mass = 80.1\nmasss = 1"), // unknown key
        ("name = \"testbed_auv\"", "name = \"Testbed\""), // not an identifier
        ("X_udot", "X_udott"),                     // not an SNAME key
        ("coriolis = \"full\"", "coriolis = \"fossen\""),
        (
            "dofs = [\"surge\", \"heave\", \"pitch\"]",
            "dofs = [\"surge\", \"heave\", \"surge\"]",
        ),
    ];
    for (from, to) in edits {
        assert!(text.contains(from), "{from}");
        let bad = toml_value(&text.replacen(from, to, 1));
        assert!(schemas.validate(&bad, index).is_err(), "{to} was accepted");
        assert!(
            model_spec::parse_str(&text.replacen(from, to, 1), &root().join("specs/x.toml"))
                .is_err(),
            "{to}"
        );
    }
}

#[test]
fn sname_keys_carry_meaning_and_units() {
    let s: serde_json::Value = serde_json::from_str(&committed("spec.schema.json")).unwrap();
    let d = &s["definitions"];
    let desc = |t: &str, k: &str| {
        d[t]["properties"][k]["description"]
            .as_str()
            .unwrap()
            .to_string()
    };
    assert!(
        desc("AddedMass", "Z_qdot").contains("heave force Z")
            && desc("AddedMass", "Z_qdot").contains("pitch rate q")
            && desc("AddedMass", "Z_qdot").contains("kg·m")
    );
    assert!(desc("Damping", "M_qq").contains("|q| q") && desc("Damping", "M_qq").contains("kg·m²"));
    assert!(desc("Damping", "X_u").contains("kg/s"));
    assert!(desc("RawRigidBody", "mass").contains("kg"));
}

#[test]
fn every_shipped_scenario_validates_and_names_its_schema() {
    let (schemas, index) = compile("scenario.schema.json");
    let dirs = [
        (
            root().join("scenarios"),
            "#:schema ../docs/schema/scenario.schema.json",
        ),
        (
            root().join("scenarios/stability"),
            "#:schema ../../docs/schema/scenario.schema.json",
        ),
        (
            root().join("examples/getting-started"),
            "#:schema ../../docs/schema/scenario.schema.json",
        ),
    ];
    let mut n = 0;
    for (dir, directive) in dirs {
        for path in tomls(&dir) {
            let text = std::fs::read_to_string(&path).unwrap();
            let value = toml_value(&text);
            // examples/getting-started also holds a spec; scenarios have `controller`.
            if value.get("controller").is_none() {
                continue;
            }
            assert_eq!(text.lines().next(), Some(directive), "{}", path.display());
            let rel = directive.trim_start_matches("#:schema ");
            assert!(dir.join(rel).is_file(), "{}", path.display());
            if let Err(e) = schemas.validate(&value, index) {
                panic!("{} does not validate: {e:#}", path.display());
            }
            // And Fathom itself accepts it.
            verify::scenario::load(&path).unwrap();
            n += 1;
        }
    }
    assert!(n >= 13, "{n} scenarios");
}

/// Edits of the paper scenario that the parser refuses for their structure: the schema
/// refuses them too (and accepts the original), so the schema is neither looser nor stricter
/// than the parser on these.
#[test]
fn the_scenario_schema_rejects_what_the_parser_rejects_structurally() {
    let (schemas, index) = compile("scenario.schema.json");
    let path = root().join("scenarios/paper.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(schemas.validate(&toml_value(&text), index).is_ok());
    let edits = [
        ("duration = 120.0", "duration = -120.0"), // exclusiveMinimum 0
        ("step = 0.01", "step = 0.01\nsteps = 1"), // unknown top-level key
        ("integrator = \"rk4\"", "integrator = \"euler\""),
        (
            "controlled = [\"heave\", \"pitch\"]",
            "controlled = [\"heave\", \"heave\"]",
        ),
        (
            "controlled = [\"heave\", \"pitch\"]",
            "controlled = [\"depth\"]",
        ),
        ("type = \"fl\"", "type = \"lqr\""), // not a registered controller
        ("type = \"alpha_ude\"", "type = \"alpha_ude\"\nk_i = 1.0"), // not an α-UDE key
        ("[initial]\n", "[initial]\nzz = 1.0\n"), // not a state
        ("name = \"fl\"", "name = \"../escaped\""), // not an identifier
    ];
    for (from, to) in edits {
        assert!(text.contains(from), "{from}");
        let edited = text.replacen(from, to, 1);
        let bad = toml_value(&edited);
        assert!(schemas.validate(&bad, index).is_err(), "{to} was accepted");
        assert!(
            verify::scenario::parse_str(&edited, &path).is_err(),
            "the parser accepted {to}"
        );
    }
    // Controller keys are checked per type: FL has no filter.
    let fl_filter = text.replacen(
        "type = \"fl\"",
        "type = \"fl\"\nfilter.heave = { tau_d = 2.5, alpha = 0.9 }",
        1,
    );
    assert!(schemas.validate(&toml_value(&fl_filter), index).is_err());
    assert!(verify::scenario::parse_str(&fl_filter, &path).is_err());
}
