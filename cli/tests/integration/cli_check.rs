//! The built `fathom check` binary: exit code 0 and the JSON keys for valid specs, exit code
//! 2 and a located error on stderr for invalid ones.

use std::path::{Path, PathBuf};
use std::process::Command;

fn fathom() -> Command {
    Command::new(env!("CARGO_BIN_EXE_fathom"))
}

fn specs() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs")
}

#[test]
fn valid_testbed_exits_0_with_summary() {
    let out = fathom()
        .arg("check")
        .arg(specs().join("testbed_auv.toml"))
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    for needle in [
        "testbed_auv",
        "surge, heave, pitch",
        "84.118000",
        "169.268000",
        "31.570000",
        "0.585000",
        "K_T0",
        "buoyant",
    ] {
        assert!(text.contains(needle), "missing `{needle}` in:\n{text}");
    }
}

#[test]
fn json_has_the_keys_and_values() {
    let out = fathom()
        .arg("check")
        .arg(specs().join("testbed_auv.toml"))
        .arg("--json")
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    for key in [
        "dofs",
        "mass_matrix",
        "mass_matrix_inv",
        "thrusters",
        "configuration_matrix",
        "kt0",
        "kq0",
        "warnings",
    ] {
        assert!(v.get(key).is_some(), "missing key `{key}`");
    }
    assert_eq!(v["dofs"], serde_json::json!(["surge", "heave", "pitch"]));
    assert_eq!(v["thrusters"], serde_json::json!(["p", "vf", "va"]));
    // Eq. 4 and Eq. 8.
    let m = &v["mass_matrix"];
    let expected = [
        [84.118, 0.0, 2.0025],
        [0.0, 169.268, -0.24],
        [2.0025, -0.24, 31.57],
    ];
    for i in 0..3 {
        for j in 0..3 {
            let x = m[i][j].as_f64().unwrap();
            assert!((x - expected[i][j]).abs() < 1e-9, "M[{i}][{j}] = {x}");
        }
    }
    assert_eq!(
        v["configuration_matrix"],
        serde_json::json!([[1.0, 0.0, 0.0], [0.0, -1.0, -1.0], [0.0, 0.585, -0.585]])
    );
    // M · M⁻¹ = I.
    let inv = &v["mass_matrix_inv"];
    for i in 0..3 {
        for j in 0..3 {
            let p: f64 = (0..3)
                .map(|k| m[i][k].as_f64().unwrap() * inv[k][j].as_f64().unwrap())
                .sum();
            assert!((p - if i == j { 1.0 } else { 0.0 }).abs() < 1e-12);
        }
    }
    // K_T0 of the stand-in propeller: 0.445 (the value its file states).
    for k in v["kt0"].as_array().unwrap() {
        assert!((k.as_f64().unwrap() - 0.445).abs() < 5e-4);
    }
    assert_eq!(v["kq0"].as_array().unwrap().len(), 3);
    // The net buoyancy is a note (a fact), and the testbed has no warning (probable mistake).
    assert!(v["notes"]
        .as_array()
        .unwrap()
        .iter()
        .any(|w| w.as_str().unwrap().contains("buoyant")));
    assert!(v["warnings"].as_array().unwrap().is_empty());
}

#[test]
fn bluerov2_json_is_6x6_with_8_thrusters() {
    let out = fathom()
        .arg("check")
        .arg(specs().join("bluerov2_heavy.toml"))
        .arg("--json")
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["mass_matrix"].as_array().unwrap().len(), 6);
    assert_eq!(v["thrusters"].as_array().unwrap().len(), 8);
    assert_eq!(v["configuration_matrix"][0].as_array().unwrap().len(), 8);
    assert_eq!(v["configuration_rank"], 6);
}

#[test]
fn invalid_spec_exits_2_with_located_error() {
    let text = std::fs::read_to_string(specs().join("testbed_auv.toml")).unwrap();
    let bad = text.replacen("mass = 80.1", "mass = -80.1", 1);
    let line = bad[..bad.find("mass = -80.1").unwrap()]
        .matches('\n')
        .count()
        + 1;
    // Written next to the real spec's directory layout so that propeller files resolve.
    let dir = std::env::temp_dir().join(format!("fathom-cli-check-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("propellers")).unwrap();
    std::fs::copy(
        specs().join("propellers/wageningen-b4-70-pd1.0.toml"),
        dir.join("propellers/wageningen-b4-70-pd1.0.toml"),
    )
    .unwrap();
    let path = dir.join("bad.toml");
    std::fs::write(&path, bad).unwrap();
    for json in [false, true] {
        let mut cmd = fathom();
        cmd.arg("check").arg(&path);
        if json {
            cmd.arg("--json");
        }
        let out = cmd.output().unwrap();
        assert_eq!(out.status.code(), Some(2));
        assert!(out.stdout.is_empty());
        let err = String::from_utf8(out.stderr).unwrap();
        let expected = format!("{}:{line}:8: field `rigid_body.mass`: ", path.display());
        assert!(err.contains(&expected), "{err}");
    }
    // A file that does not exist.
    let out = fathom()
        .arg("check")
        .arg(dir.join("nope.toml"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn dof_set_not_closed_under_the_kinematics_exits_2_at_check() {
    // Heave and pitch without surge: valid TOML, physically plausible, but ż = −u sin θ +
    // w cos θ needs u, so no later command could build the equations. `check` used to pass it.
    let dir = std::env::temp_dir().join(format!("fathom-check-dofs-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let prop = specs().join("propellers/wageningen-b4-70-pd1.0.toml");
    let spec = dir.join("heave_pitch.toml");
    std::fs::write(
        &spec,
        format!(
            r#"name = "heave_pitch"
dofs = ["heave", "pitch"]
[rigid_body]
mass = 12.0
inertia = {{ I_yy = 0.35 }}
center_of_gravity = [0.0, 0.0, 0.03]
center_of_buoyancy = [0.0, 0.0, 0.0]
weight = 117.7
buoyancy = 118.5
[[thruster]]
name = "fore"
position = [0.2, 0.0, 0.0]
direction = [0.0, 0.0, -1.0]
diameter = 0.076
propeller_file = "{p}"
[[thruster]]
name = "aft"
position = [-0.2, 0.0, 0.0]
direction = [0.0, 0.0, -1.0]
diameter = 0.076
propeller_file = "{p}"
"#,
            p = prop.display()
        ),
    )
    .unwrap();
    let out = fathom().arg("check").arg(&spec).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("field `dofs`") && err.contains("not closed"),
        "{err}"
    );
    // The same vehicle with surge modelled passes (the kinematics close).
    let text = std::fs::read_to_string(&spec)
        .unwrap()
        .replace(r#"dofs = ["heave", "pitch"]"#, r#"dofs = ["surge", "heave", "pitch"]"#)
        .replace(
            "[[thruster]]\nname = \"fore\"",
            &format!(
                "[[thruster]]\nname = \"stern\"\nposition = [-0.3, 0.0, 0.0]\ndirection = [1.0, 0.0, 0.0]\ndiameter = 0.076\npropeller_file = \"{}\"\n[[thruster]]\nname = \"fore\"",
                prop.display()
            ),
        );
    std::fs::write(&spec, text).unwrap();
    let out = fathom().arg("check").arg(&spec).output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `--deny-warnings`: a spec with thrusters in millimetres (a warning) exits 2 naming it; the
/// testbed, whose only findings are notes (its net buoyancy), exits 0.
#[test]
fn deny_warnings_fails_on_a_mistake_not_on_a_note() {
    let out = deny_warnings_on_testbed_with(
        "position = [-0.9, 0.0, 0.0]",
        "position = [-900.0, 0.0, 0.0]",
        "deny",
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--deny-warnings: 1 warning") && err.contains("thruster `p` is 900.0000 m"),
        "{err}"
    );
    let ok = fathom()
        .args(["check", "--deny-warnings"])
        .arg(specs().join("testbed_auv.toml"))
        .output()
        .unwrap();
    assert_eq!(ok.status.code(), Some(0));
    let text = String::from_utf8_lossy(&ok.stdout);
    assert!(text.contains("No warnings.") && text.contains("Notes:") && text.contains("buoyant"));
}

/// The published asymmetry of an added-mass table (M_wdot 0.2401 against Z_qdot 0.240) is a
/// note with both values: `--deny-warnings` passes.
#[test]
fn added_mass_rounding_is_a_note_that_deny_warnings_accepts() {
    let out = deny_warnings_on_testbed_with("M_wdot = 0.240 ", "M_wdot = 0.2401", "sym");
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let notes = text.split("Notes:").nth(1).unwrap_or("");
    assert!(
        notes.contains("M_wdot = 0.2401") && notes.contains("symmetrized to 0.24005"),
        "{text}"
    );
}

/// `fathom check --deny-warnings` on the testbed spec with `from` replaced by `to`, written to
/// a scratch file (its propeller files named absolutely, as the copy is elsewhere).
fn deny_warnings_on_testbed_with(from: &str, to: &str, tag: &str) -> std::process::Output {
    let text = std::fs::read_to_string(specs().join("testbed_auv.toml")).unwrap();
    assert!(text.contains(from), "{from}");
    let props = specs().join("propellers");
    let changed = text.replace(from, to).replace(
        "propeller_file = \"propellers/",
        &format!("propeller_file = \"{}/", props.display()),
    );
    let dir = std::env::temp_dir().join(format!("fathom_{tag}_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("spec.toml");
    std::fs::write(&path, &changed).unwrap();
    let out = fathom()
        .args(["check", "--deny-warnings"])
        .arg(&path)
        .output()
        .unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    out
}
