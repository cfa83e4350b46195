//! Robustness reproducers of the CLI, each against the built `fathom` binary: a closed pipe ends the
//! program quietly, non-finite results of finite input are errors (never `null` with exit 0),
//! saturated operation counts and huge numbers are printed in bounded form, `--sweep
//! --monte-carlo` is refused, `generate --stats -o FILE` writes FILE, and no output file
//! leaves `--out`.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn fathom() -> Command {
    Command::new(env!("CARGO_BIN_EXE_fathom"))
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn testbed() -> String {
    root().join("specs/testbed_auv.toml").display().to_string()
}

fn paper() -> String {
    root().join("scenarios/paper.toml").display().to_string()
}

/// A fresh temporary directory for one test (removed first if left over).
fn tmp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("fathom-cli-rob-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(args: &[&str]) -> Output {
    fathom().args(args).output().expect("fathom runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// No run of digits longer than 25 (a 300-digit number) in `s`.
fn no_long_numbers(s: &str) {
    let mut run = 0;
    for c in s.chars() {
        run = if c.is_ascii_digit() { run + 1 } else { 0 };
        assert!(run <= 25, "a {run}-digit number in: {s}");
    }
}

/// The reader closes the pipe before (or while) fathom writes: no panic, no "Broken pipe"
/// message, and the exit code the command would have had (0 here).
#[test]
fn closed_stdout_ends_quietly_for_every_subcommand() {
    let cases: Vec<Vec<String>> = vec![
        vec!["generate".into(), testbed()],
        vec!["check".into(), testbed()],
        vec!["check".into(), testbed(), "--json".into()],
        vec![
            "eval".into(),
            testbed(),
            "--x".into(),
            "0,0,0,1,0,0".into(),
            "--n".into(),
            "10,0,0".into(),
        ],
        vec![
            "allocate".into(),
            testbed(),
            "--tau".into(),
            "0,-10,2".into(),
            "--fixed".into(),
            "p=12.5".into(),
        ],
        vec!["stability".into(), testbed(), paper()],
    ];
    for args in &cases {
        // Read 10 bytes, then close (as `| head -c 10`).
        let mut child = fathom()
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let mut out = child.stdout.take().unwrap();
        let mut head = [0u8; 10];
        let _ = out.read(&mut head);
        drop(out);
        let o = child.wait_with_output().unwrap();
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(0), "{args:?}: {err}");
        assert!(
            !err.contains("panicked") && !err.contains("Broken pipe"),
            "{args:?}: {err}"
        );
        // Closed before anything is written.
        let mut child = fathom()
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let o = child.wait_with_output().unwrap();
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(0), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

#[test]
fn eval_overflowing_state_is_an_error_naming_the_entry() {
    let t = testbed();
    let o = run(&[
        "eval",
        &t,
        "--x",
        "0,0,0,1e155,0,0",
        "--n",
        "0,0,0",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        o.stdout.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    let err = stderr(&o);
    // u² = 1e310 overflows in the surge damping: du/dt is the first non-finite entry.
    assert!(
        err.starts_with("error: ") && err.contains("du/dt") && err.contains("not finite"),
        "{err}"
    );
    // A finite state gives finite JSON without null, exit 0.
    let o = run(&[
        "eval",
        &t,
        "--x",
        "0,1,0.1,0.5,0,0",
        "--n",
        "10,1,-1",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(!text.contains("null"), "{text}");
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["xdot"].as_array().unwrap().len(), 6);
    // Non-finite and duplicate-free list rules of the one parser.
    for (x, needle) in [
        ("0,0,0,1e400,0,0", "not a finite number"),
        ("0,0,0,inf,0,0", "not a finite number"),
        (
            "0,0,0,1,0",
            "expected 6 comma-separated values (x, z, theta, u, w, q)",
        ),
        ("0,0,,1,0,0", "is empty"),
    ] {
        let o = run(&["eval", &t, "--x", x, "--n", "0,0,0"]);
        assert_eq!(o.status.code(), Some(2), "{x}");
        let err = stderr(&o);
        assert!(err.contains("--x: ") && err.contains(needle), "{x}: {err}");
    }
}

/// A scenario whose depth reference is 1e307 m with zero gains: over 20 s the tracking
/// integral of heave, about 2e308 m·s, overflows (J_z = inf) although every input is finite.
#[test]
fn non_finite_metric_is_an_error_naming_it() {
    let dir = tmp("metric");
    let text = std::fs::read_to_string(paper())
        .unwrap()
        .replace("duration = 120.0", "duration = 20.0")
        .replacen("value = 5.0", "value = 1e307", 1)
        .replace(
            "gains.heave = { k_p = 1.0, k_d = 2.5 }",
            "gains.heave = { k_p = 0.0, k_d = 0.0 }",
        );
    let sc = dir.join("huge_reference.toml");
    std::fs::write(&sc, text).unwrap();
    for json in [false, true] {
        let mut a = vec!["simulate".to_string(), testbed(), sc.display().to_string()];
        if json {
            a.push("--json".into());
        }
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        let o = run(&a);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(o.stdout.is_empty());
        assert!(err.contains("J_z") && err.contains("not finite"), "{err}");
        no_long_numbers(&err);
    }
}

#[test]
fn huge_numbers_in_messages_are_bounded() {
    let dir = tmp("huge");
    // A speed limit so that --fixed is checked against it.
    std::fs::create_dir_all(dir.join("propellers")).unwrap();
    std::fs::copy(
        root().join("specs/propellers/wageningen-b4-70-pd1.0.toml"),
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
    let spec = dir.join("limited.toml");
    std::fs::write(&spec, out).unwrap();
    let s = spec.to_str().unwrap();
    let o = run(&["allocate", s, "--tau", "0,0,0", "--fixed", "p=1e300"]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(
        err.contains("1e300") && err.contains("speed limit 50"),
        "{err}"
    );
    no_long_numbers(&err);
    let o = run(&["allocate", s, "--tau", "0,1e300,0"]);
    no_long_numbers(&String::from_utf8_lossy(&o.stdout));
    no_long_numbers(&stderr(&o));
    let long = format!("1{}", "0".repeat(300));
    let o = run(&["allocate", s, "--tau", &format!("0,{long}x,0")]);
    assert_eq!(o.status.code(), Some(2));
    no_long_numbers(&stderr(&o));
    let o = run(&[
        "stability",
        &testbed(),
        &paper(),
        "--at",
        &format!("z={long}"),
    ]);
    no_long_numbers(&String::from_utf8_lossy(&o.stdout));
    no_long_numbers(&stderr(&o));
}

#[test]
fn duplicates_unknown_names_and_non_finite_values_are_refused_everywhere() {
    let t = testbed();
    let p = paper();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["stability", &t, &p, "--at", "z=1,z=2"],
            "--at: `z` given twice",
        ),
        (
            vec!["allocate", &t, "--tau", "0,0,0", "--fixed", "p=1,p=2"],
            "--fixed: `p` given twice",
        ),
        (
            vec![
                "allocate",
                &t,
                "--attainable",
                "--require",
                "heave=1,heave=2",
            ],
            "--require: `heave` given twice",
        ),
        (
            vec!["stability", &t, &p, "--at", "z=inf"],
            "--at: `inf` is not a finite number",
        ),
        (
            vec!["allocate", &t, "--tau", "0,0,0", "--fixed", "p=NaN"],
            "--fixed: `NaN` is not a finite number",
        ),
        (
            vec!["allocate", &t, "--tau", "0,0,0", "--fixed", "q=3"],
            "--fixed: no thruster `q` (thrusters: p, vf, va)",
        ),
        (
            vec!["allocate", &t, "--attainable", "--require", "yaw=3"],
            "--require: no DOF `yaw` (DOFs: surge, heave, pitch)",
        ),
        (
            vec!["allocate", &t, "--attainable", "--require", "heave=-3"],
            "--require: ",
        ),
        (
            vec!["allocate", &t, "--tau", "0,0,0", "--va", "0,0,1e999"],
            "--va: `1e999` is not a finite number",
        ),
        (
            vec!["stability", &t, &p, "--at", "nonsense=1"],
            "unknown name (positions: x, z, theta",
        ),
    ];
    for (args, needle) in cases {
        let o = run(&args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: `{needle}` not in {err}");
        assert!(!err.contains("panicked"));
    }
}

#[test]
fn sweep_and_monte_carlo_together_are_refused() {
    let o = run(&[
        "stability",
        &testbed(),
        &paper(),
        "--sweep",
        "--monte-carlo",
        "3",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(
        err.contains("--sweep") && err.contains("--monte-carlo"),
        "{err}"
    );
    assert!(o.stdout.is_empty());
    let o = run(&[
        "stability",
        &testbed(),
        &paper(),
        "--monte-carlo",
        "1000000000",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--monte-carlo"));
}

#[test]
fn generate_stats_with_output_writes_the_file() {
    let dir = tmp("gen");
    let file = dir.join("testbed.rs");
    let o = run(&[
        "generate",
        &testbed(),
        "--stats",
        "-o",
        file.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let stats = String::from_utf8(o.stdout).unwrap();
    assert!(
        stats.contains("operation counts of `testbed_auv`"),
        "{stats}"
    );
    assert!(stats.contains("xdot"));
    let written = std::fs::read_to_string(&file).expect("-o FILE written with --stats");
    let plain = run(&["generate", &testbed()]);
    assert_eq!(written.as_bytes(), plain.stdout.as_slice());
    // --stats alone writes nothing but the table.
    let o = run(&["generate", &testbed(), "--stats"]);
    assert!(!String::from_utf8_lossy(&o.stdout).contains("pub mod"));
}

/// A propeller with 64 Fourier terms: the expression-tree operation count exceeds u64 and
/// saturates; it is printed as "> 1.8e19", never as 18446744073709551615.
#[test]
fn saturated_operation_counts_are_not_printed_as_u64_max() {
    let dir = tmp("sat");
    std::fs::create_dir_all(dir.join("propellers")).unwrap();
    let coeffs = |base: f64| -> String {
        (0..64)
            .map(|k| format!("{:e}", base / (1.0 + k as f64)))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let prop = format!(
        "name = \"many terms\"\nAT = [{}]\nBT = [0.0, {}]\nAQ = [{}]\nBQ = [0.0, {}]\n",
        coeffs(0.02),
        coeffs(-0.5).split_once(", ").unwrap().1,
        coeffs(0.002),
        coeffs(-0.05).split_once(", ").unwrap().1,
    );
    std::fs::write(dir.join("propellers/wageningen-b4-70-pd1.0.toml"), prop).unwrap();
    let spec = dir.join("many.toml");
    std::fs::copy(testbed(), &spec).unwrap();
    let o = run(&["generate", spec.to_str().unwrap(), "--stats"]);
    let out = String::from_utf8_lossy(&o.stdout);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(!out.contains("18446744073709551615"), "{out}");
    assert!(out.contains("> 1.8e19"), "{out}");
}

#[test]
fn controller_names_cannot_leave_out() {
    let dir = tmp("escape");
    let out = dir.join("out");
    let text = std::fs::read_to_string(paper())
        .unwrap()
        .replace("duration = 120.0", "duration = 0.5")
        .replace("name = \"fl\"", "name = \"../escaped\"");
    let sc = dir.join("escape.toml");
    std::fs::write(&sc, text).unwrap();
    let o = run(&[
        "simulate",
        &testbed(),
        sc.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(!dir.join("escaped.csv").exists());
    assert!(!out.join("alpha_ude.csv").exists(), "nothing is written");
    assert!(stderr(&o).contains("../escaped"), "{}", stderr(&o));
}

/// Output files that are FIFOs are refused at once (exit 2, naming what the path is) instead
/// of waiting forever for a reader: `generate -o`, `schema -o` and `stability --plot`; a
/// character device such as /dev/null is written.
#[test]
fn output_to_a_fifo_is_refused_not_a_hang() {
    let dir = tmp("fifo-out");
    let fifo = dir.join("out");
    let made = Command::new("mkfifo").arg(&fifo).status();
    if !made.map(|s| s.success()).unwrap_or(false) {
        return; // no mkfifo on this system
    }
    let f = fifo.display().to_string();
    let (tb, pp) = (testbed(), paper());
    for args in [
        vec!["generate", tb.as_str(), "-o", f.as_str()],
        vec!["schema", "spec", "-o", f.as_str()],
        vec!["stability", tb.as_str(), pp.as_str(), "--plot", f.as_str()],
    ] {
        let mut child = fathom()
            .args(&args)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let started = std::time::Instant::now();
        let status = loop {
            if let Some(s) = child.try_wait().unwrap() {
                break s;
            }
            if started.elapsed().as_secs() > 60 {
                let _ = child.kill();
                panic!("{args:?} still waiting on the FIFO after 60 s");
            }
            std::thread::sleep(std::time::Duration::from_millis(20));
        };
        let mut err = String::new();
        child
            .stderr
            .take()
            .unwrap()
            .read_to_string(&mut err)
            .unwrap();
        assert_eq!(status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("a FIFO"), "{args:?}: {err}");
    }
    let o = run(&["schema", "spec", "-o", "/dev/null"]);
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::remove_dir_all(&dir).unwrap();
}
