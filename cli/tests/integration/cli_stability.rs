//! `fathom stability` end to end: exit codes 0 / 1 / 2, the JSON shape, the failing mode's
//! name, Monte Carlo with 0 % uncertainty equal to the nominal loop, and the pole map.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn fathom(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fathom"))
        .arg("stability")
        .args(args)
        .output()
        .expect("fathom runs")
}

fn path(p: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(p)
        .to_string_lossy()
        .into_owned()
}

fn spec() -> String {
    path("specs/testbed_auv.toml")
}

fn paper() -> String {
    path("scenarios/paper.toml")
}

fn json(o: &Output) -> serde_json::Value {
    serde_json::from_slice(&o.stdout)
        .unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&o.stdout)))
}

#[test]
fn paper_passes_with_exit_0_and_json_keyed_by_controller() {
    let o = fathom(&[&spec(), &paper(), "--json"]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v = json(&o);
    for name in ["fl", "alpha_ude"] {
        let c = &v[name];
        assert_eq!(c["stable"], true);
        assert_eq!(c["pass"], true);
        let modes = c["modes"].as_array().unwrap();
        assert_eq!(modes.len(), if name == "fl" { 6 } else { 8 });
        for m in modes {
            for k in [
                "re",
                "im",
                "designed_re",
                "designed_im",
                "kind",
                "natural_frequency",
            ] {
                assert!(m.get(k).is_some(), "{k} missing in {m}");
            }
        }
        let want = if name == "fl" { -0.5 } else { -0.4 };
        assert!((c["controlled_abscissa"].as_f64().unwrap() - want).abs() < 1e-8);
        // The abscissa over every judged mode is the uncontrolled surge mode's (paper.md:
        // −0.108156 FL, −0.101504 α-UDE).
        let surge = if name == "fl" { -0.108156 } else { -0.101504 };
        assert!((c["spectral_abscissa"].as_f64().unwrap() - surge).abs() < 1e-6);
        assert_eq!(c["abscissa_mode"]["kind"], "uncontrolled");
        assert_eq!(c["abscissa_mode"]["dof"], "surge");
        assert!(c["trim"]["state"]["u"].as_f64().unwrap() > 0.1);
        assert_eq!(c["trim"]["speeds"]["p"], 12.5);
        assert!(c["discrete"]["spectral_radius"].as_f64().unwrap() < 1.0);
    }
}

#[test]
fn one_controller_gives_the_plain_object() {
    let o = fathom(&[
        &spec(),
        &paper(),
        "--controller",
        "fl",
        "--json",
        "--at",
        "z=2,theta=0.05,d_heave=5",
    ]);
    assert_eq!(o.status.code(), Some(0));
    let v = json(&o);
    assert!(v.get("modes").is_some() && v.get("trim").is_some());
    let z = v["trim"]["state"]["z"].as_f64().unwrap();
    assert!(
        z > 2.0 && z < 2.2,
        "FL settles below the reference under +z disturbance: {z}"
    );
}

#[test]
fn negative_kp_exits_1_naming_the_pitch_mode() {
    let o = fathom(&[&spec(), &path("scenarios/stability/destabilized_kp.toml")]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(err.contains("pitch designed mode"), "{err}");
    assert!(out.contains("verdict: FAIL"), "{out}");
    // s² + 2 s − 0.5: the unstable root −1 + √1.5.
    assert!(
        err.contains(&format!("{:.6}", -1.0 + 1.5_f64.sqrt())),
        "{err}"
    );
}

#[test]
fn margin_beyond_the_slowest_mode_exits_1() {
    let o = fathom(&[
        &spec(),
        &paper(),
        "--controller",
        "alpha_ude",
        "--margin",
        "0.45",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("filter mode"));
    let o = fathom(&[
        &spec(),
        &paper(),
        "--controller",
        "alpha_ude",
        "--margin",
        "0.35",
        "--discrete",
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn bad_input_exits_2() {
    for args in [
        vec![spec(), paper(), "--at".into(), "nonsense=1".into()],
        vec![spec(), paper(), "--at".into(), "z".into()],
        vec![spec(), paper(), "--at".into(), "n_vf=3".into()],
        vec![spec(), paper(), "--controller".into(), "pid".into()],
        vec![spec(), "/nonexistent/scenario.toml".into()],
        vec!["/nonexistent/spec.toml".into(), paper()],
        vec![spec(), paper(), "--tol".into(), "-1".into()],
        // A negative margin would count an unstable mode as stable (Re λ < +10).
        vec![spec(), paper(), "--margin=-10".into()],
        vec![spec(), paper(), "--tol".into(), "1e308".into()],
        vec![spec(), paper(), "--margin-uncontrolled=-1".into()],
        vec![
            spec(),
            paper(),
            "--monte-carlo".into(),
            "3".into(),
            "--margin-uncontrolled=-1".into(),
        ],
        // Unreachable trim: a heave disturbance beyond what the thrusters can hold.
        vec![spec(), paper(), "--at".into(), "d_heave=1e7".into()],
    ] {
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = fathom(&a);
        assert_eq!(
            o.status.code(),
            Some(2),
            "{a:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(
            String::from_utf8_lossy(&o.stderr).starts_with("error:"),
            "{a:?}"
        );
    }
}

#[test]
fn monte_carlo_with_zero_uncertainty_equals_nominal() {
    let mc = fathom(&[
        &spec(),
        &paper(),
        "--monte-carlo",
        "3",
        "--uncertainty",
        "0",
        "--json",
    ]);
    assert_eq!(
        mc.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&mc.stderr)
    );
    let mc = json(&mc);
    let nominal = json(&fathom(&[&spec(), &paper(), "--json"]));
    for name in ["fl", "alpha_ude"] {
        let a = mc["controllers"][name]["worst_spectral_abscissa"]
            .as_f64()
            .unwrap();
        let b = nominal[name]["spectral_abscissa"].as_f64().unwrap();
        assert_eq!(a, b, "{name}");
        assert_eq!(mc["controllers"][name]["n_stable"], 3);
    }
}

#[test]
fn monte_carlo_and_sweep_write_a_pole_map() {
    let dir: PathBuf =
        std::env::temp_dir().join(format!("fathom-stability-cli-{}", std::process::id()));
    let svg = dir.join("poles.svg");
    let o = fathom(&[
        &spec(),
        &paper(),
        "--monte-carlo",
        "8",
        "--uncertainty",
        "10",
        "--seed",
        "7",
        "--plot",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg") || text.contains("<svg"));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("worst spectral abscissa"), "{out}");
    let o = fathom(&[&spec(), &paper(), "--sweep", "--json"]);
    assert_eq!(o.status.code(), Some(0));
    let v = json(&o);
    assert_eq!(v["cases"], 42);
    // The worst case over every judged mode is the maximum of the per-case abscissae, and
    // for FL it is the slow uncontrolled surge mode (above the −0.5 of the controlled ones).
    let fl = &v["controllers"]["fl"];
    let samples = fl["samples"].as_array().unwrap();
    assert_eq!(samples.len(), 42);
    let max = samples
        .iter()
        .map(|s| s["spectral_abscissa"].as_f64().unwrap())
        .fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(fl["worst_spectral_abscissa"].as_f64().unwrap(), max);
    assert!(max > -0.5 && max < 0.0, "{max}");
    assert_eq!(fl["worst_mode"]["kind"], "uncontrolled");
    for s in samples {
        assert!((s["controlled_abscissa"].as_f64().unwrap() + 0.5).abs() < 1e-8);
    }
}

/// A QP scenario is linearized through the QP's active set at the trim: exit 0 with the
/// designed poles, the active set and the saturation margins in the JSON; `--require-margin`
/// fails the verdict (exit 1) with a named reason when a margin is below, and a malformed or
/// unknown requirement is bad input (exit 2).
#[test]
fn qp_scenario_reports_active_set_and_margins() {
    let limited = path("specs/testbed_auv_limited.toml");
    let qp = path("scenarios/paper_qp.toml");
    let o = fathom(&[&limited, &qp, "--controller", "fl", "--json"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{out}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["active_set"]["thrusters"]["vf"], "free");
    assert_eq!(v["active_set"]["thrusters"]["va"], "free");
    assert_eq!(v["active_set"]["thrusters"]["p"], "fixed");
    assert_eq!(v["active_set"]["slack_used"], false);
    let heave = &v["saturation_margin"]["dofs"]["heave"]["disturbance"];
    let (plus, minus) = (
        heave["plus"].as_f64().unwrap(),
        heave["minus"].as_f64().unwrap(),
    );
    assert!(plus > 10.0 && minus > 10.0, "{heave}");
    // A requirement above the margin fails with the DOF named; below it passes.
    let req = format!("heave={}", (plus.min(minus) * 1.5).round());
    let o = fathom(&[
        &limited,
        &qp,
        "--controller",
        "fl",
        "--require-margin",
        &req,
    ]);
    let text = String::from_utf8_lossy(&o.stdout).to_string() + &String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{text}");
    assert!(text.contains("saturation margin of heave"), "{text}");
    let o = fathom(&[
        &limited,
        &qp,
        "--controller",
        "fl",
        "--require-margin",
        "heave=1,pitch=1",
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    for bad in ["surge=1", "heave=x", "heave=-1", "heave"] {
        let o = fathom(&[&limited, &qp, "--controller", "fl", "--require-margin", bad]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{bad}: {err}");
        assert!(err.contains("--require-margin"), "{bad}: {err}");
    }
}

/// A loop that cannot be analysed at all (no trim: a heave disturbance beyond what the
/// thrusters hold) is bad input nominally, and a study in which no case can be analysed is
/// the same error, not a verdict whose "worst" case is −∞.
#[test]
fn a_study_with_no_analysable_case_is_an_error() {
    let base = [spec(), paper(), "--at".into(), "d_heave=1e7".into()];
    let base: Vec<&str> = base.iter().map(String::as_str).collect();
    let nominal = fathom(&base);
    assert_eq!(nominal.status.code(), Some(2));
    let mut args = base.clone();
    args.extend(["--monte-carlo", "3"]);
    let study = fathom(&args);
    let err = String::from_utf8_lossy(&study.stderr);
    assert_eq!(study.status.code(), Some(2), "{err}");
    assert!(
        err.contains("none of the 3 cases could be analysed"),
        "{err}"
    );
    assert!(!err.contains("-inf") && !String::from_utf8_lossy(&study.stdout).contains("-inf"));
}

/// The report states the operating point the trim holds, and `--trim-at` chooses its time:
/// at t = 50 s the paper's depth reference is 2 m (Eq. 27) and the heave disturbance
/// 5 + 10 cos(0.2 × 50) N (Eq. 29); the trim holds that depth.
#[test]
fn the_trim_holds_the_operating_point_of_trim_at() {
    let o = fathom(&[&spec(), &paper(), "--trim-at", "50", "--json"]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v = json(&o);
    let op = &v["operating_point"];
    assert_eq!(op["t"], 50.0);
    assert_eq!(op["references"]["z"], 2.0);
    assert_eq!(op["references"]["theta"], 0.0);
    let d_heave = 5.0 + 10.0 * (0.2_f64 * 50.0).cos();
    assert!((op["disturbance"]["heave"].as_f64().unwrap() - d_heave).abs() < 1e-12);
    assert_eq!(op["disturbance"]["pitch"], 2.0);
    assert_eq!(op["fixed_speeds"]["p"], 12.5);
    // The α-UDE holds the reference exactly; FL with the steady offset of the disturbance
    // (−3.39 N against (m − Z_wdot) k_p ≈ 169 N/m: about 2 cm).
    let z = |c: &str| v[c]["trim"]["state"]["z"].as_f64().unwrap();
    assert!(
        (z("alpha_ude") - 2.0).abs() < 1e-9,
        "α-UDE trim z = {}",
        z("alpha_ude")
    );
    assert!((z("fl") - 2.0).abs() < 0.05, "FL trim z = {}", z("fl"));
    // The text report's first line says the same.
    let t = fathom(&[&spec(), &paper(), "--trim-at", "50"]);
    let text = String::from_utf8_lossy(&t.stdout);
    let first = text.lines().next().unwrap();
    assert!(
        first.starts_with("operating point (t = 50 s): z = 2 m, theta = 0 rad; d_heave = ")
            && first.ends_with("d_pitch = 2 N·m; n_p = 12.5 rev/s"),
        "{first}"
    );
    // Default: t = 0, where the depth reference is 5 m.
    let d = json(&fathom(&[&spec(), &paper(), "--json"]));
    assert_eq!(d["operating_point"]["t"], 0.0);
    assert_eq!(d["operating_point"]["references"]["z"], 5.0);
    // Outside the scenario: bad input.
    for bad in ["-1", "121", "nan"] {
        let o = fathom(&[&spec(), &paper(), "--trim-at", bad]);
        assert_eq!(o.status.code(), Some(2), "--trim-at {bad}");
    }
}

/// The scenario key `trim_at` chooses the trim's time as `--trim-at` does (the same report),
/// the flag overrides it, and a time outside the scenario is refused at the key.
#[test]
fn the_scenario_key_trim_at_is_the_flags_default() {
    let text = std::fs::read_to_string(paper()).unwrap();
    let keyed = |t: &str| text.replacen("\nstep = ", &format!("\ntrim_at = {t}\nstep = "), 1);
    let dir = std::env::temp_dir().join(format!("fathom_trim_key_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("paper_trim.toml");
    std::fs::write(&file, keyed("50.0")).unwrap();
    let f = file.display().to_string();
    let by_key = fathom(&[&spec(), &f]);
    let by_flag = fathom(&[&spec(), &paper(), "--trim-at", "50"]);
    assert_eq!(by_key.status.code(), Some(0));
    assert_eq!(by_key.stdout, by_flag.stdout);
    assert!(String::from_utf8_lossy(&by_key.stdout).starts_with("operating point (t = 50 s)"));
    let overridden = fathom(&[&spec(), &f, "--trim-at", "0"]);
    assert_eq!(overridden.stdout, fathom(&[&spec(), &paper()]).stdout);
    std::fs::write(&file, keyed("500.0")).unwrap();
    let bad = fathom(&[&spec(), &f]);
    let err = String::from_utf8_lossy(&bad.stderr);
    assert_eq!(bad.status.code(), Some(2), "{err}");
    assert!(
        err.contains("field `trim_at`") && err.contains("0 to 120 s"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
