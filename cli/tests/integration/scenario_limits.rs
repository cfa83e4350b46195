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

/// scenarios/paper.toml with `edit` applied to its text, parsed.
fn parse_paper(edit: impl Fn(&str) -> String) -> Result<verify::scenario::Scenario, String> {
    let text = std::fs::read_to_string(root("scenarios/paper.toml")).unwrap();
    let text = edit(&text);
    verify::scenario::parse_str(&text, Path::new("paper_edit.toml")).map_err(|e| e.to_string())
}

/// The paper's α-UDE heave filter with τ_d = `tau` (and the evaluation `eval`).
fn with_tau_d(tau: &str, eval: &str) -> Result<verify::scenario::Scenario, String> {
    parse_paper(|t| {
        assert!(t.contains("filter.heave = { tau_d = 2.5"));
        t.replace(
            "filter.heave = { tau_d = 2.5",
            &format!("filter.heave = {{ tau_d = {tau}"),
        )
        .replace(
            "controller_evaluation = \"zoh\"",
            &format!("controller_evaluation = \"{eval}\""),
        )
    })
}

#[test]
fn filter_time_constants_the_step_cannot_resolve_are_refused_at_parsing() {
    // Step 0.01 s. Zero-order hold: forward Euler, τ_d > step/2 = 0.005 s.
    let e = with_tau_d("1e-300", "zoh").unwrap_err();
    assert!(e.contains("controller[1].filter.heave.tau_d"), "{e}");
    assert!(e.contains("too short for the step 0.01 s"), "{e}");
    assert!(e.contains("more than step/2 = 0.005 s"), "{e}");
    assert!(with_tau_d("0.0051", "zoh").is_ok());
    assert!(with_tau_d("0.005", "zoh").is_err());
    // Per RK4 stage: step/τ_d ≤ 2.785, τ_d ≥ 0.0035907 s.
    assert!(with_tau_d("0.0036", "per_stage").is_ok());
    let e = with_tau_d("0.0035", "per_stage").unwrap_err();
    assert!(e.contains("2.785"), "{e}");
    // The CLI: bad input, exit 2, no JSON with null fields.
    let dir = std::env::temp_dir().join(format!("fathom-tau-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(root("scenarios/paper.toml"))
        .unwrap()
        .replace(
            "filter.heave = { tau_d = 2.5",
            "filter.heave = { tau_d = 1e-300",
        );
    let p = dir.join("tau.toml");
    std::fs::write(&p, text).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_fathom"))
        .args(["simulate", root("specs/testbed_auv.toml").to_str().unwrap()])
        .arg(&p)
        .arg("--json")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(o.stdout.is_empty());
    assert!(String::from_utf8_lossy(&o.stderr).contains("filter.heave.tau_d"));
}

/// The paper's FL heave gains replaced by `gains` (`k_p = …, k_d = …`).
fn with_fl_heave_gains(gains: &str) -> Result<verify::scenario::Scenario, String> {
    parse_paper(|t| {
        let old = "gains.heave = { k_p = 1.0, k_d = 2.5 }";
        assert!(t.contains(old));
        t.replacen(old, &format!("gains.heave = {{ {gains} }}"), 1)
    })
}

#[test]
fn gains_whose_poles_the_step_cannot_resolve_are_refused_at_parsing() {
    // step · max(|k_d|/2, √|k_p|) < 2 at step 0.01 s: √k_p < 200, |k_d| < 400.
    let e = with_fl_heave_gains("k_p = 1e300, k_d = 2.5").unwrap_err();
    assert!(e.contains("controller[0].gains.heave.k_p"), "{e}");
    assert!(e.contains("at least 1e150 1/s"), "{e}");
    assert!(with_fl_heave_gains("k_p = 39000.0, k_d = 2.5").is_ok());
    assert!(with_fl_heave_gains("k_p = 40000.0, k_d = 2.5").is_err());
    assert!(with_fl_heave_gains("k_p = -39000.0, k_d = 2.5").is_ok());
    assert!(with_fl_heave_gains("k_p = 1.0, k_d = -399.0").is_ok());
    let e = with_fl_heave_gains("k_p = 1.0, k_d = 1e300").unwrap_err();
    assert!(e.contains("controller[0].gains.heave.k_d"), "{e}");
}

#[test]
fn initial_positions_beyond_a_local_frame_are_refused_at_parsing() {
    let at = |x: &str| {
        parse_paper(|t| {
            assert!(t.contains("\nx = 0.0"));
            t.replacen("\nx = 0.0", &format!("\nx = {x}"), 1)
        })
    };
    let e = at("1e308").unwrap_err();
    assert!(e.contains("field `initial.x`"), "{e}");
    assert!(e.contains("beyond ±10000000 m"), "{e}");
    assert!(at("-1.0e7").is_ok());
    assert!(at("1.00001e7").is_err());
}

#[test]
fn figures_of_data_beyond_double_precision_axes_are_refused() {
    let dir = std::env::temp_dir().join(format!("fathom-axis-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("h.svg");
    let e = fathom_cli::plots::histogram(&p, "huge", "J", &[("fl", &[1e308, -1e308, 0.0])])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("histogram `huge`, x axis: the data reach"),
        "{e}"
    );
    assert!(!p.exists(), "a figure was written");
    // Values within ±1e300 are drawn, with finite tick labels.
    fathom_cli::plots::histogram(&p, "large", "J", &[("fl", &[1e299, 2e299, 3e299])]).unwrap();
    let svg = std::fs::read_to_string(&p).unwrap();
    assert!(!svg.contains(">inf<") && !svg.contains("NaN"), "{svg}");
}
