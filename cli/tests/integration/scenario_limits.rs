//! Crash reproducers: a scenario whose step count is beyond [`verify::scenario::MAX_STEPS`]
//! (`duration = 1e12`, `step = 1e-9`, `step = 1e-300`, `duration = 1e308`) aborted on a
//! multi-terabyte allocation or ran without end. It is refused at parsing (exit 2), with a
//! message naming the fields and no 300-digit numbers, before anything is allocated.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(p)
}

/// scenarios/paper.toml with its duration and step replaced, written to a temp file.
fn scenario(duration: &str, step: &str, tag: &str) -> PathBuf {
    let text = std::fs::read_to_string(root("scenarios/paper.toml")).unwrap();
    let out: String = text
        .lines()
        .map(|l| {
            if l.starts_with("duration =") {
                format!("duration = {duration}\n")
            } else if l.starts_with("step =") {
                format!("step = {step}\n")
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    let dir = std::env::temp_dir().join(format!("fathom-limits-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(format!("{tag}.toml"));
    std::fs::write(&p, out).unwrap();
    p
}

#[test]
fn step_counts_beyond_the_limit_are_refused_at_parsing() {
    for (i, (d, s)) in [
        ("1e12", "0.01"),
        ("120.0", "1e-9"),
        ("120.0", "1e-300"),
        ("1e308", "0.01"),
        ("1e308", "1e-300"),
    ]
    .iter()
    .enumerate()
    {
        let p = scenario(d, s, &format!("case{i}"));
        let e = verify::scenario::load(&p).unwrap_err().to_string();
        assert!(e.contains("step") && e.contains("duration"), "{e}");
        assert!(e.contains("1000000 steps"), "{e}");
        assert!(!e.contains(&"0".repeat(20)), "a long number in: {e}");
        let t0 = std::time::Instant::now();
        let o = Command::new(env!("CARGO_BIN_EXE_fathom"))
            .arg("simulate")
            .arg(root("specs/testbed_auv.toml"))
            .arg(&p)
            .arg("--out")
            .arg(std::env::temp_dir().join(format!("fathom-limits-out-{}", std::process::id())))
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{d} / {s}");
        assert!(t0.elapsed().as_secs_f64() < 10.0);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains("`step`") || err.contains("step"), "{err}");
    }
}

#[test]
fn the_limit_itself_is_accepted() {
    // 1e6 steps exactly (100 s at 0.1 ms) parses; one more step does not.
    let ok = scenario("100.0", "0.0001", "at_limit");
    assert!(verify::scenario::load(&ok).is_ok());
    let over = scenario("100.0001", "0.0001", "over_limit");
    assert!(verify::scenario::load(&over).is_err());
}

#[test]
fn a_scenario_built_in_code_is_checked_by_the_setup() {
    let model = verify::load_model(&root("specs/testbed_auv.toml"), None).unwrap();
    let mut sc = verify::scenario::load(&root("scenarios/paper.toml")).unwrap();
    sc.duration = 1e12;
    let e = verify::sim::Setup::new(model.as_ref(), &sc)
        .expect_err("refused")
        .to_string();
    assert!(e.contains("duration") && e.contains("step"), "{e}");
}
