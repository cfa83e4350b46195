//! The output conventions shared by every subcommand, against the built binary: units on
//! every printed metric, the global `--quiet` / `--verbose` flags, the verdict line and the
//! `"verdict"` JSON key, and exit codes 0 / 1 / 2.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fathom"))
        .args(args)
        .output()
        .expect("fathom runs")
}

fn path(p: &str) -> String {
    let p: PathBuf = Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(p);
    p.display().to_string()
}

fn out(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn err(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The paper's scenario: every index printed with its unit, the README's Table I digits.
#[test]
fn simulate_prints_units_on_every_metric() {
    let o = run(&[
        "simulate",
        &path("specs/testbed_auv.toml"),
        &path("scenarios/paper.toml"),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    let text = out(&o);
    for needle in [
        "∫|e_heave| dt (J_z) = 25.407 m·s",
        "∫|e_pitch| dt (J_θ) = 430.414 deg·s",
        "∫|e_heave| dt (J_z) = 23.471 m·s",
        "∫|e_pitch| dt (J_θ) = 8.583 deg·s",
        "E_total = 12.787 kW·s",
        "E_total = 12.599 kW·s",
        "final surge speed u = 0.4250 m/s",
        "peak |n| (rev/s)",
    ] {
        assert!(text.contains(needle), "`{needle}` missing in:\n{text}");
    }
    // Every line with " = " and a number carries a unit (or is the J_E sum, which names them).
    for line in text.lines().filter(|l| l.contains(" = ")) {
        assert!(
            ["m·s", "deg·s", "kW·s", "m/s"]
                .iter()
                .any(|u| line.contains(u)),
            "no unit: {line}"
        );
    }
}

#[test]
fn quiet_prints_only_the_verdict_line() {
    let spec = path("specs/testbed_auv.toml");
    let o = run(&["--quiet", "stability", &spec, &path("scenarios/paper.toml")]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    let text = out(&o);
    assert_eq!(text.lines().count(), 1, "{text}");
    assert!(text.starts_with("verdict: PASS ("), "{text}");
    assert!(err(&o).is_empty(), "{}", err(&o));
    // The flag is global: after the subcommand too; a failing verdict: one FAIL line, the
    // reasons on stderr, exit 1.
    let o = run(&[
        "stability",
        &spec,
        &path("scenarios/stability/destabilized_kp.toml"),
        "-q",
    ]);
    assert_eq!(o.status.code(), Some(1));
    let text = out(&o);
    assert_eq!(text.lines().count(), 1, "{text}");
    assert!(text.starts_with("verdict: FAIL ("), "{text}");
    assert!(
        err(&o).contains("fail: controller `fl_negative_kp`: pitch designed mode"),
        "{}",
        err(&o)
    );
    // check: the verdict line only; a command without a verdict prints nothing.
    let o = run(&["check", &spec, "-q"]);
    assert_eq!(
        out(&o),
        "verdict: PASS (vehicle spec `testbed_auv` is valid)\n"
    );
    let o = run(&["-q", "eval", &spec, "--x", "0,0,0,0,0,0", "--n", "0,0,0"]);
    assert_eq!(o.status.code(), Some(0));
    assert!(out(&o).is_empty(), "{}", out(&o));
    // Data asked for is still printed: the generated source, JSON.
    let o = run(&["-q", "generate", &spec]);
    assert!(out(&o).contains("pub mod testbed_auv"), "{}", out(&o));
    let o = run(&["-q", "check", &spec, "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["verdict"]["pass"], true);
}

/// `generate --baked --fma` writes the committed golden of the fused module (under the spec's
/// module name), and `--stats` counts one fused multiply-add per `mul_add` in its `xdot`.
#[test]
fn generate_fma_writes_the_golden_and_counts_it() {
    let spec = path("specs/testbed_auv.toml");
    let o = run(&["generate", "--baked", "--fma", &spec]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    let golden = std::fs::read_to_string(path("codegen/tests/golden/testbed_auv_baked_fma.rs"))
        .unwrap()
        .replace("pub mod testbed_auv_baked_fma {", "pub mod testbed_auv {");
    let src = out(&o);
    assert!(
        src == golden,
        "generate --baked --fma differs from the golden"
    );
    let start = src.find("pub fn xdot(").unwrap();
    let len = src[start..].find("\n        }\n").unwrap();
    let in_xdot = src[start..start + len]
        .matches("fathom_math::mul_add(")
        .count();
    let o = run(&["generate", "--baked", "--fma", "--stats", &spec]);
    let stats = out(&o);
    let section = stats
        .split("fused multiply-adds per call")
        .nth(1)
        .expect("a fused multiply-add section");
    let counted: usize = section
        .lines()
        .find_map(|l| l.strip_prefix("xdot ").map(|n| n.trim().parse().unwrap()))
        .expect("an xdot line");
    assert_eq!(counted, in_xdot);
    assert!(counted > 100, "{counted}");
    // Without --fma: no section, no mul_add.
    let o = run(&["generate", "--baked", "--stats", &spec]);
    assert!(!out(&o).contains("fused multiply-adds"));
}

#[test]
fn verbose_adds_backend_and_timing_on_stderr() {
    let spec = path("specs/testbed_auv.toml");
    let o = run(&[
        "--verbose",
        "eval",
        &spec,
        "--x",
        "0,0,0,1,0,0",
        "--n",
        "10,0,0",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    // stdout stays one JSON document.
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v.get("xdot").is_some());
    let e = err(&o);
    assert!(e.contains("info: backend: compiled"), "{e}");
    assert!(e.contains("info: elapsed "), "{e}");
    let o = run(&[
        "eval",
        &spec,
        "--x",
        "0,0,0,1,0,0",
        "--n",
        "10,0,0",
        "-v",
        "--backend",
        "interpreter",
    ]);
    assert!(
        err(&o).contains("info: backend: interpreter"),
        "{}",
        err(&o)
    );
    let o = run(&[
        "eval",
        &spec,
        "--x",
        "0,0,0,1,0,0",
        "--n",
        "10,0,0",
        "-v",
        "--backend",
        "jit",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    assert!(err(&o).contains("info: backend: jit"), "{}", err(&o));
    // A spec that is not compiled in runs on the JIT, and its JSON says so; the JIT and the
    // interpreter print the same ẋ, to the bit (JSON numbers round-trip).
    let lag = path("specs/bluerov2_heavy_t200_quadratic.toml");
    let x = "0.1,0.2,0.05,0.01,0.02,0.03,0.5,0.1,0.2,0.01,0.02,0.03";
    let n = "10,-10,5,5,3,3,-2,2";
    let jit = run(&["eval", &lag, "--x", x, "--n", n, "--json"]);
    assert_eq!(jit.status.code(), Some(0), "{}", err(&jit));
    let jv: serde_json::Value = serde_json::from_slice(&jit.stdout).unwrap();
    assert_eq!(jv["backend"], "jit");
    let interp = run(&[
        "eval",
        &lag,
        "--x",
        x,
        "--n",
        n,
        "--json",
        "--backend",
        "interpreter",
    ]);
    let iv: serde_json::Value = serde_json::from_slice(&interp.stdout).unwrap();
    assert_eq!(iv["backend"], "interpreter");
    let (a, b) = (
        jv["xdot"].as_array().unwrap(),
        iv["xdot"].as_array().unwrap(),
    );
    assert_eq!(a.len(), 12);
    for (a, b) in a.iter().zip(b) {
        let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
        assert_eq!(a.to_bits(), b.to_bits(), "{a} vs {b}");
    }
    let o = run(&[
        "eval",
        &spec,
        "--x",
        "0,0,0,1,0,0",
        "--n",
        "10,0,0",
        "--backend",
        "fast",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        err(&o).contains("`compiled`, `jit` or `interpreter`"),
        "{}",
        err(&o)
    );
    // Without --verbose nothing goes to stderr.
    let o = run(&["eval", &spec, "--x", "0,0,0,1,0,0", "--n", "10,0,0"]);
    assert!(err(&o).is_empty());
    // --quiet and --verbose exclude each other (bad input).
    let o = run(&["-q", "-v", "check", &spec]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn verdicts_render_the_same_for_every_check_command() {
    let spec = path("specs/testbed_auv.toml");
    let paper = path("scenarios/paper.toml");
    // Text: the verdict line is the last line of standard output.
    for args in [
        vec!["check", spec.as_str()],
        vec!["stability", spec.as_str(), paper.as_str()],
        vec!["stability", spec.as_str(), paper.as_str(), "--sweep"],
        vec![
            "allocate",
            spec.as_str(),
            "--attainable",
            "--fixed",
            "p=12.5",
            "--require",
            "heave=40",
        ],
    ] {
        let o = run(&args);
        assert_eq!(o.status.code(), Some(0), "{args:?}: {}", err(&o));
        let text = out(&o);
        assert!(
            text.lines().last().unwrap().starts_with("verdict: PASS ("),
            "{args:?}: {text}"
        );
        // JSON: the same verdict under "verdict".
        let mut a = args.clone();
        a.push("--json");
        let o = run(&a);
        let v: serde_json::Value =
            serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{a:?}: {e}: {}", out(&o)));
        assert_eq!(v["verdict"]["pass"], true, "{a:?}");
        assert!(v["verdict"]["failures"].as_array().unwrap().is_empty());
        let t = out(&o);
        assert!(!t.contains("null") || a[0] == "stability", "{a:?}: {t}");
    }
    // A failed verdict: exit 1 and the failure in the JSON and on stderr.
    let o = run(&[
        "stability",
        &spec,
        &path("scenarios/stability/destabilized_kp.toml"),
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(1));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["verdict"]["pass"], false);
    let f = v["verdict"]["failures"][0].as_str().unwrap();
    assert!(f.contains("pitch designed mode"), "{f}");
    assert!(err(&o).contains(f), "{}", err(&o));
}

/// `allocate` JSON never holds null. A thruster without `max_speed` is bounded by the
/// inversion's speed cap, so its limits, extents and the attainable fraction are finite.
#[test]
fn allocate_json_has_no_null_and_caps_thrusters_without_limits() {
    let o = run(&[
        "allocate",
        &path("specs/testbed_auv.toml"),
        "--attainable",
        "--fixed",
        "p=12.5",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    let t = out(&o);
    assert!(!t.contains("null"), "{t}");
    let v: serde_json::Value = serde_json::from_str(&t).unwrap();
    assert_eq!(v["speed_capped_thrusters"], serde_json::json!(["vf", "va"]));
    let (lo, hi) = (v["limits"][1][0].as_f64(), v["limits"][1][1].as_f64());
    assert!(
        lo.unwrap() < 0.0 && hi.unwrap() > 0.0,
        "{:?}",
        v["limits"][1]
    );
    assert!(v["extents"][1]["max"].as_f64().unwrap().is_finite());
    assert!(v["fraction"].is_object(), "{}", v["fraction"]);
}

/// `simulate --json` on the paper's scenario: finite indices, no null.
#[test]
fn simulate_json_has_no_null() {
    let o = run(&[
        "simulate",
        &path("specs/testbed_auv.toml"),
        &path("scenarios/paper.toml"),
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    let t = out(&o);
    assert!(!t.contains("null"), "{t}");
    let v: serde_json::Value = serde_json::from_str(&t).unwrap();
    assert!((v["fl"]["J_z"].as_f64().unwrap() - 25.407).abs() < 5e-4);
    assert!((v["alpha_ude"]["u_final"].as_f64().unwrap() - 0.390).abs() < 5e-4);
}
