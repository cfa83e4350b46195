//! `fathom allocate` end to end on the testbed spec (and a copy of it with 50 rev/s limits).

use std::path::{Path, PathBuf};
use std::process::Command;

fn fathom() -> Command {
    Command::new(env!("CARGO_BIN_EXE_fathom"))
}

fn testbed() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/testbed_auv.toml")
}

/// The testbed spec with `max_speed = 50.0` on every thruster, in a fresh directory (with the
/// propeller file beside it).
fn limited_testbed(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("fathom-alloc-cli-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("propellers")).unwrap();
    let specs = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs");
    std::fs::copy(
        specs.join("propellers/wageningen-b4-70-pd1.0.toml"),
        dir.join("propellers/wageningen-b4-70-pd1.0.toml"),
    )
    .unwrap();
    let text = std::fs::read_to_string(testbed()).unwrap();
    let mut out = String::new();
    for line in text.lines() {
        out.push_str(line);
        out.push('\n');
        if line.trim_start().starts_with("diameter =") {
            out.push_str("max_speed = 50.0\n");
        }
    }
    assert_eq!(out.matches("max_speed = 50.0").count(), 3);
    let path = dir.join("testbed_limited.toml");
    std::fs::write(&path, out).unwrap();
    path
}

fn json(out: &std::process::Output) -> serde_json::Value {
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "bad JSON ({e}): {}\n{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        )
    })
}

fn nums(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn allocate_testbed_with_fixed_main_thruster() {
    let out = fathom()
        .arg("allocate")
        .arg(testbed())
        .args(["--tau", "0,-10,2", "--fixed", "p=12.5", "--json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v = json(&out);
    for key in [
        "status",
        "thrusts",
        "speeds",
        "slack",
        "tau_achieved",
        "saturated",
    ] {
        assert!(v.get(key).is_some(), "missing key {key}");
    }
    assert_eq!(v["status"], "solved");
    let t = nums(&v["thrusts"]);
    // Eq. 8 inverted for heave −10 N, pitch 2 N·m: T_vf = 5 + 2/1.17, T_va = 5 − 2/1.17
    // (to within the QP's slack bias, ~1e-5 N at Q/W = 1e6).
    assert!(
        (t[1] - (5.0 + 2.0 / 1.17)).abs() < 1e-4 && (t[2] - (5.0 - 2.0 / 1.17)).abs() < 1e-4,
        "{t:?}"
    );
    // The main thruster at 12.5 rev/s, V_a = 0: bollard pull K_T0 ρ n² D⁴ (K_T0 = 0.445).
    let bollard = 0.445 * 1025.0 * 12.5 * 12.5 * 0.073f64.powi(4);
    assert!(
        (t[0] - bollard).abs() < 1e-3 * bollard,
        "{} vs {bollard}",
        t[0]
    );
    let speeds = nums(&v["speeds"]);
    assert_eq!(speeds[0], 12.5);
    // Bollard pull again: n = sqrt(T / (K_T0 ρ D⁴)).
    for k in 1..3 {
        let n = (t[k] / (0.445 * 1025.0 * 0.073f64.powi(4))).sqrt();
        assert!(
            (speeds[k] - n).abs() < 1e-3 * n,
            "speed {k}: {} vs {n}",
            speeds[k]
        );
    }
    // Surge is not controllable with p fixed: its slack is −T_p.
    let slack = nums(&v["slack"]);
    assert!((slack[0] + t[0]).abs() < 1e-12);
    assert_eq!(v["speed_capped"], serde_json::json!([false, true, true]));
}

#[test]
fn saturation_with_speed_limits() {
    let spec = limited_testbed("sat");
    let out = fathom()
        .arg("allocate")
        .arg(&spec)
        .args(["--tau", "0,-80,0", "--fixed", "p=12.5", "--json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v = json(&out);
    // −80 N of heave needs 40 N per vertical thruster; at 50 rev/s the stand-in gives 32.39 N.
    assert_eq!(
        v["saturated"],
        serde_json::json!(["none", "upper", "upper"])
    );
    let t = nums(&v["thrusts"]);
    assert!(
        (t[1] - 32.389).abs() < 1e-2 && (t[2] - 32.389).abs() < 1e-2,
        "{t:?}"
    );
    let speeds = nums(&v["speeds"]);
    assert!(
        (speeds[1] - 50.0).abs() < 1e-3 && (speeds[2] - 50.0).abs() < 1e-3,
        "{speeds:?}"
    );
    assert!((nums(&v["slack"])[1] + (80.0 - 2.0 * t[1])).abs() < 1e-9);
}

#[test]
fn attainable_requirements() {
    let spec = limited_testbed("att");
    // Heave alone: both thrusters equal, −2·32.39 ≤ Z ≤ 2·25.26 (astern thrust is smaller).
    let ok = fathom()
        .arg("allocate")
        .arg(&spec)
        .args([
            "--attainable",
            "--fixed",
            "p=12.5",
            "--require",
            "heave=40,pitch=10",
            "--json",
        ])
        .output()
        .unwrap();
    assert_eq!(
        ok.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    let v = json(&ok);
    let heave = &v["extents"][1];
    assert!(
        (heave["max"].as_f64().unwrap() - 50.515).abs() < 1e-2,
        "{heave}"
    );
    assert!(
        (heave["min"].as_f64().unwrap() + 64.778).abs() < 1e-2,
        "{heave}"
    );
    assert!((v["condition_number"].as_f64().unwrap() - 1.0 / 0.585).abs() < 1e-9);
    assert_eq!(v["fraction"]["points"], 81);
    assert_eq!(v["fraction"]["attained"], 41);
    // 100 N of heave in both directions is not attainable: exit 1, naming heave only.
    let bad = fathom()
        .arg("allocate")
        .arg(&spec)
        .args([
            "--attainable",
            "--fixed",
            "p=12.5",
            "--require",
            "heave=100,pitch=10",
        ])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(1));
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(err.contains("heave") && !err.contains("pitch"), "{err}");
    // Without speed limits everything is attainable, and the output says so.
    let unl = fathom()
        .arg("allocate")
        .arg(testbed())
        .args([
            "--attainable",
            "--fixed",
            "p=12.5",
            "--require",
            "heave=1000",
        ])
        .output()
        .unwrap();
    assert_eq!(unl.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&unl.stdout).contains("no max_speed"));
}

#[test]
fn bad_input_exits_2() {
    let cases: &[&[&str]] = &[
        &["--tau", "0,-10"],
        &["--tau", "0,-10,NaN"],
        &["--tau", "0,x,1"],
        &["--tau", "0,0,0", "--fixed", "nope=3"],
        &["--tau", "0,0,0", "--fixed", "p"],
        &["--tau", "0,0,0", "--va", "1,2"],
        &["--tau", "0,0,0", "--fixed", "p=1,vf=1,va=1"],
        &["--attainable", "--require", "yaw=3"],
        &["--tau", "0,0,0", "--method", "inverse", "--fixed", "p=12.5"],
    ];
    for args in cases {
        let out = fathom()
            .arg("allocate")
            .arg(testbed())
            .args(*args)
            .output()
            .unwrap();
        assert_eq!(
            out.status.code(),
            Some(2),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stdout)
        );
        assert!(!out.stderr.is_empty(), "{args:?}: no message");
    }
    let out = fathom()
        .arg("allocate")
        .arg("/nonexistent.toml")
        .args(["--tau", "0"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}

/// `--method pseudo_inverse` on the BlueROV2 Heavy: a 30 N heave demand is shared equally by
/// the four vertical thrusters (±7.5 N, the sign each one's mounting needs; by hand, B's heave
/// row is ±1 on them and 0 on the horizontal ones), exactly and with no slack; 250 N is
/// beyond them, so each is clipped at its limit and the rest shows as slack (no
/// redistribution).
#[test]
fn pseudo_inverse_shares_and_clips() {
    let spec = concat!(env!("CARGO_MANIFEST_DIR"), "/../specs/bluerov2_heavy.toml");
    let run = |tau: &str| {
        let out = fathom()
            .arg("allocate")
            .arg(spec)
            .args(["--tau", tau, "--method", "pseudo_inverse", "--json"])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        json(&out)
    };
    let v = run("0,0,30,0,0,0");
    let t = nums(&v["thrusts"]);
    for (k, tk) in t.iter().enumerate() {
        let want = if k < 4 { 0.0 } else { 7.5 };
        assert!((tk.abs() - want).abs() < 1e-12, "thruster {k}: {tk}");
    }
    assert!(nums(&v["slack"]).iter().all(|s| s.abs() < 1e-12));
    let v = run("0,0,250,0,0,0");
    let slack = nums(&v["slack"]);
    assert!((slack[2] - (250.0 - 177.810878)).abs() < 1e-5, "{slack:?}");
}

/// T(n, V_a = 0) / n² of thruster `k` of the testbed from the spec's data (the four-quadrant
/// model at β = 0: C_T*(0) · π/8 · ρ (0.7 π D)² D²), independent of the generated code.
fn bollard_coefficient(k: usize) -> f64 {
    use std::f64::consts::PI;
    let m = model_spec::load(&testbed()).unwrap();
    let fq = m.thrusters[k].four_quadrant().unwrap();
    let d = fq.diameter;
    fq.propeller.ct(0.0) * PI / 8.0 * m.environment.water_density * (0.7 * PI * d).powi(2) * d * d
}

#[test]
fn a_vehicle_without_speed_limits_saturates_at_the_inversion_speed_cap() {
    // No max_speed on the testbed: the allocation bounds each thruster at the thrust the
    // inversion's 1000 rev/s cap gives, T = K_T0 ρ D⁴ · 1000² at V_a = 0.
    let cap = verify::DEFAULT_MAX_SPEED;
    let t_cap = bollard_coefficient(1) * cap * cap;
    assert_eq!(bollard_coefficient(1), bollard_coefficient(2));
    let o = fathom()
        .arg("allocate")
        .arg(testbed())
        .args(["--tau", "0,-1e6,0", "--json"])
        .output()
        .unwrap();
    // A demand beyond reach is a result, not bad input: the QP saturates (exit 0), both
    // vertical thrusters at the cap's thrust, the rest of the demand in the slack.
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(
        v["saturated"],
        serde_json::json!(["none", "upper", "upper"])
    );
    for (k, tk) in v["thrusts"].as_array().unwrap().iter().enumerate().skip(1) {
        let tk = tk.as_f64().unwrap();
        assert!(
            (tk - t_cap).abs() < 1e-6 * t_cap,
            "thrust {k}: {tk} vs {t_cap}"
        );
    }
    // Heave: both push up (−z) with t_cap each; the slack is what is left of −10⁶ N.
    let slack = v["slack"][1].as_f64().unwrap();
    assert!(
        (slack - (-1e6 + 2.0 * t_cap)).abs() < 1e-3,
        "{slack} vs {}",
        -1e6 + 2.0 * t_cap
    );
    // The inverse clips at the same limit and inverts it to exactly the cap.
    let o = fathom()
        .arg("allocate")
        .arg(testbed())
        .args(["--tau", "0,-1e6,0", "--method", "inverse", "--json"])
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let t = v["thrusts"].as_array().unwrap();
    let n = v["speeds"].as_array().unwrap();
    for k in 1..3 {
        let tk = t[k].as_f64().unwrap();
        assert!(
            (tk - t_cap).abs() < 1e-6 * t_cap,
            "thrust {k}: {tk} vs {t_cap}"
        );
        assert!(
            (n[k].as_f64().unwrap() - cap).abs() < 1e-6,
            "speed {k}: {}",
            n[k]
        );
    }
    assert_eq!(v["speed_capped"], serde_json::json!([true, true, true]));
}
