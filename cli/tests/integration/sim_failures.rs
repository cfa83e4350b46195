//! Failed Monte Carlo samples explain themselves: each failure has a category
//! ([`verify::sim::FailureKind`]), a time and a reason; a QP that fails inside a running
//! simulation is the saturation it is, not a set-up error; `--sample I` of a failed sample
//! writes its CSV and figures up to the failure and exits 1; merged shards list the same
//! failures as the unsharded study.

use std::path::{Path, PathBuf};
use std::process::Command;
use verify::sim::{
    merge, run_study, sample_factors, sample_seed, study_key, FailureKind, Outcome, Shard, Study,
};

fn root(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(p)
}

/// Depth step of this size (m) at [`STEP_AT`]: FL on the speed-limited testbed then demands
/// (m − Z_ẇ)·k_p·Δz ≈ 1.7 MN of heave force, beyond anything two 73 mm thrusters give.
const DEPTH_STEP: f64 = 10_000.0;
/// When the depth reference steps, s (a multiple of the 0.01 s step: step 100).
const STEP_AT: f64 = 1.0;

/// A 3 s scenario on `specs/testbed_auv_limited.toml` (QP allocation within the speed
/// limits) whose depth reference steps by [`DEPTH_STEP`] at [`STEP_AT`].
fn saturating_scenario() -> PathBuf {
    static PATH: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    PATH.get_or_init(|| {
        let text = format!(
            r#"name = "saturate_at_1s"
duration = 3.0
step = 0.01
controlled = ["heave", "pitch"]
uncontrolled = "constrained"

[[reference.z]]
from = 0.0
value = 0.0
[[reference.z]]
from = {STEP_AT:?}
value = {DEPTH_STEP:?}
[[reference.theta]]
from = 0.0
value = 0.0

[thrusters]
fixed_speed = {{ p = 12.5 }}
allocation = "qp"

[[controller]]
name = "fl"
type = "fl"
gains.heave = {{ k_p = 1.0, k_d = 2.5 }}
gains.pitch = {{ k_p = 1.0, k_d = 2.0 }}
"#
        );
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("sim_failures");
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join(format!("saturate_at_1s_{}.toml", std::process::id()));
        std::fs::write(&p, text).unwrap();
        p
    })
    .clone()
}

fn study(spec: &str, scenario: &Path, n: usize, pct: f64, seed: u64, shard: Shard) -> Study {
    let model = model_spec::load(&root(spec)).unwrap();
    let scenario = verify::scenario::load(scenario).unwrap();
    let (nominal, _) = verify::resolve_backend(&model, None).unwrap();
    let u = verify::stability::Uncertainty::uniform(pct);
    let key = study_key(&model, &scenario, n, &u, seed);
    run_study(
        &model,
        nominal.as_ref(),
        &scenario,
        key,
        shard,
        true,
        &|| {},
    )
    .unwrap()
}

fn fathom(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_fathom"))
        .args(args)
        .output()
        .expect("run fathom")
}

/// A demand a thousand times beyond reach does not stop a run: the QP saturates (its slack
/// takes what the thrusters cannot give), both vertical thrusters at their limits from the
/// step on, and the run completes.
#[test]
fn a_demand_far_beyond_reach_saturates_and_the_run_goes_on() {
    let spec = model_spec::load(&root("specs/testbed_auv_limited.toml")).unwrap();
    let model = verify::load_model(&root("specs/testbed_auv_limited.toml"), None).unwrap();
    let scenario = verify::scenario::load(&saturating_scenario()).unwrap();
    let log = verify::sim::simulate(model.as_ref(), &scenario, &scenario.controllers[0])
        .unwrap_or_else(|e| panic!("{e}"));
    // The thrusters stay within their speed limits, and the vehicle, pushing as hard as
    // they can, is still within metres of the start 2 s after a 10 km step.
    for k in [1, 2] {
        let limit = spec.thrusters[k].max_speed.unwrap();
        let peak = (0..log.speed.len())
            .map(|i| log.speed.get(i).unwrap()[k].abs())
            .fold(0.0, f64::max);
        assert!(
            peak <= limit * (1.0 + 1e-12) && peak > 0.8 * limit,
            "thruster {k}: {peak}"
        );
    }
    let z = log.x.get(log.x.len() - 1).unwrap()[1];
    assert!(z.abs() < 10.0, "z = {z}");
    assert!(log.t.last().unwrap() > &(scenario.duration - 0.2));
}

/// The BlueROV2 T200 hold at ±60 % (seed 1, 12 samples): FL fails samples 1, 5 and 9
/// (saturated: demands thousands of times beyond reach, where the QP solver gives up) and 8
/// (attitude: pitch through 90°); each is listed with its seed, factors, category and time.
const WILD: (&str, &str, usize, f64) = (
    "specs/bluerov2_heavy_t200.toml",
    "scenarios/bluerov2_t200_hold.toml",
    12,
    60.0,
);

#[test]
fn failed_samples_are_listed_with_category_time_seed_and_factors() {
    let (spec, sc, n, pct) = WILD;
    let s = study(spec, &root(sc), n, pct, 1, Shard::ALL);
    let params = &s.study.sampler.parameters;
    let sum = &s.summary[0];
    assert_eq!((sum.n_ok, sum.n_failed), (8, 4));
    assert_eq!(
        sum.failure_counts,
        [(FailureKind::Attitude, 1), (FailureKind::Saturated, 3)]
    );
    let listed: Vec<(usize, FailureKind)> =
        sum.failures.iter().map(|f| (f.index, f.kind)).collect();
    assert_eq!(
        listed,
        [
            (1, FailureKind::Saturated),
            (5, FailureKind::Saturated),
            (8, FailureKind::Attitude),
            (9, FailureKind::Saturated)
        ]
    );
    for f in &sum.failures {
        // One draw per parameter (none correlated): sample i starts at draw i·P.
        assert_eq!(f.seed, sample_seed(1, f.index, params.len()));
        let factors: Vec<f64> = f.factors.iter().map(|(_, v)| *v).collect();
        assert_eq!(factors, sample_factors(f.seed, params));
        let t = f.t.unwrap();
        assert!(t > 0.0 && t < 30.0, "{t}");
        match &s.samples[f.index].outcomes[0] {
            Outcome::Failed { kind, t: tt, .. } => assert_eq!((*kind, *tt), (f.kind, f.t)),
            o => panic!("sample {} did not fail: {o:?}", f.index),
        }
        if f.kind == FailureKind::Saturated {
            assert!(f.error.contains("heave can reach at most"), "{}", f.error);
        }
    }
    // The JSON names the category by its word.
    let v = serde_json::to_value(&s).unwrap();
    assert_eq!(v["samples"][1]["outcomes"][0]["kind"], "saturated");
    assert_eq!(v["samples"][8]["outcomes"][0]["kind"], "attitude");
}

#[test]
fn the_reported_bluerov2_sample_saturates_at_its_time_not_in_set_up() {
    // ±30 %, seed 1: sample 12 of 40 is the one FL fails (shard 13/40 runs only it).
    let sc = root("scenarios/bluerov2_t200_hold.toml");
    let s = study(
        "specs/bluerov2_heavy_t200.toml",
        &sc,
        40,
        30.0,
        1,
        Shard::new(13, 40).unwrap(),
    );
    assert_eq!(s.range, (12, 13));
    match &s.samples[0].outcomes[0] {
        Outcome::Failed { kind, t, error } => {
            assert_eq!(*kind, FailureKind::Saturated, "{error}");
            let t = t.unwrap();
            assert!(t > 0.0 && t < 30.0, "{t}");
            assert!(!error.contains("set-up"), "{error}");
            assert!(error.contains("heave can reach at most"), "{error}");
        }
        o => panic!("FL completed sample 12: {o:?}"),
    }
    assert!(matches!(s.samples[0].outcomes[1], Outcome::Ok { .. }));
}

#[test]
fn pitch_through_90_degrees_with_roll_and_yaw_is_an_attitude_failure() {
    // ±60 %, seed 1: FL on sample 8 pitches through 90° (shard 9/40 runs only it).
    let spec = "specs/bluerov2_heavy_t200.toml";
    let sc = root("scenarios/bluerov2_t200_hold.toml");
    let s = study(spec, &sc, 40, 60.0, 1, Shard::new(9, 40).unwrap());
    let Outcome::Failed { kind, t, error } = &s.samples[0].outcomes[0] else {
        panic!("FL completed sample 8")
    };
    assert_eq!(*kind, FailureKind::Attitude, "{error}");
    let t = t.unwrap();
    // Rerun alone with its log: the last logged row is the step before, still below 90°.
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("sim_failures_attitude");
    let o = fathom(&[
        "simulate",
        root(spec).to_str().unwrap(),
        sc.to_str().unwrap(),
        "--monte-carlo",
        "40",
        "--uncertainty",
        "60",
        "--seed",
        "1",
        "--sample",
        "8",
        "--out",
        dir.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["fl"]["failure"]["kind"], "attitude");
    assert_eq!(v["fl"]["failure"]["t"], t);
    let csv = std::fs::read_to_string(dir.join("fl.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let theta = header.iter().position(|h| h.starts_with("theta")).unwrap();
    let last: Vec<f64> = csv
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    assert!(last[0] < t, "last row {} after the failure {t}", last[0]);
    assert!(last[theta].cos() > 0.0, "θ = {} in range", last[theta]);
}

/// Every number of a JSON document, recursively: none may be `null`.
fn assert_no_null(v: &serde_json::Value, at: &str) {
    match v {
        serde_json::Value::Null => panic!("null at {at}"),
        serde_json::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                assert_no_null(x, &format!("{at}[{i}]"));
            }
        }
        serde_json::Value::Object(o) => {
            for (k, x) in o {
                assert_no_null(x, &format!("{at}.{k}"));
            }
        }
        _ => {}
    }
}

#[test]
fn sample_rerun_of_a_failed_sample_writes_the_log_up_to_the_failure_and_exits_1() {
    let (spec, sc, n, pct) = WILD;
    let (spec, sc) = (root(spec), root(sc));
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("sim_failures_sample");
    let _ = std::fs::remove_dir_all(&dir);
    let (n, pct) = (n.to_string(), pct.to_string());
    let args = [
        "simulate",
        spec.to_str().unwrap(),
        sc.to_str().unwrap(),
        "--monte-carlo",
        &n,
        "--uncertainty",
        &pct,
        "--seed",
        "1",
        "--sample",
        "1",
        "--out",
        dir.to_str().unwrap(),
    ];
    let o = fathom(&args);
    let (out, err) = (
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr),
    );
    assert_eq!(o.status.code(), Some(1), "{out}\n{err}");
    assert!(out.contains("`fl` failed (saturated) at t = "), "{out}");
    assert!(err.contains("fail: `fl` failed (saturated)"), "{err}");
    // JSON: the failure with its category and time, and no null anywhere.
    let mut a = args[..11].to_vec();
    a.push("--json");
    let o = fathom(&a);
    assert_eq!(o.status.code(), Some(1));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["fl"]["failure"]["kind"], "saturated");
    let t = v["fl"]["failure"]["t"].as_f64().unwrap();
    assert!(v["fl"]["failure"]["logged_until"].as_f64().unwrap() < t);
    assert_no_null(&v, "$");
    // The CSV (a row every 0.1 s) ends before the failure, and holds every row up to it.
    let csv = std::fs::read_to_string(dir.join("fl.csv")).unwrap();
    let times: Vec<f64> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert!(times.iter().all(|x| *x < t), "{t}");
    assert!(
        times.len() as f64 >= (t / 0.1).floor() - 1.0,
        "{} rows, t = {t}",
        times.len()
    );
    for fig in [
        "fig4a_trajectory.svg",
        "fig5_velocities.svg",
        "fig6_forces.svg",
    ] {
        assert!(dir.join(fig).is_file(), "{fig} not written");
    }
}

#[test]
fn merged_shards_list_the_failures_of_the_unsharded_study() {
    let (spec, sc, n, pct) = WILD;
    let sc = root(sc);
    let whole = study(spec, &sc, n, pct, 1, Shard::ALL);
    let parts: Vec<Study> = [2, 1]
        .iter()
        .map(|&k| study(spec, &sc, n, pct, 1, Shard::new(k, 2).unwrap()))
        .collect();
    let round: Vec<Study> = parts
        .iter()
        .map(|p| serde_json::from_str(&serde_json::to_string(p).unwrap()).unwrap())
        .collect();
    let merged = merge(round).unwrap();
    assert_eq!(merged, whole);
    assert_eq!(merged.summary[0].failures.len(), 4);
    // The text `fathom merge` prints equals the unsharded run's.
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("sim_failures_merge");
    std::fs::create_dir_all(&dir).unwrap();
    let base = [
        "simulate".to_string(),
        root(spec).to_str().unwrap().to_string(),
        sc.to_str().unwrap().to_string(),
        "--monte-carlo".into(),
        n.to_string(),
        "--uncertainty".into(),
        pct.to_string(),
        "--seed".into(),
        "1".into(),
    ];
    let run = |extra: &[&str]| {
        let mut a: Vec<&str> = base.iter().map(String::as_str).collect();
        a.extend(extra);
        fathom(&a)
    };
    let text = run(&[]);
    assert!(text.status.success());
    let mut files = Vec::new();
    for k in ["1/2", "2/2"] {
        let o = run(&["--shard", k, "--json"]);
        assert!(o.status.success());
        let p = dir.join(format!("shard_{}.json", &k[..1]));
        std::fs::write(&p, &o.stdout).unwrap();
        files.push(p);
    }
    let m = fathom(&[
        "merge",
        files[0].to_str().unwrap(),
        files[1].to_str().unwrap(),
    ]);
    assert!(m.status.success(), "{}", String::from_utf8_lossy(&m.stderr));
    let (m, t) = (
        String::from_utf8_lossy(&m.stdout),
        String::from_utf8_lossy(&text.stdout),
    );
    assert_eq!(m, t);
    assert!(
        t.contains("fl: 8 completed, 4 failed (1 attitude, 3 saturated)"),
        "{t}"
    );
    assert!(t.contains("failed: sample 8 (seed "), "{t}");
}

#[test]
fn failure_kinds_serialize_as_their_words() {
    for k in FailureKind::ALL {
        assert_eq!(serde_json::to_value(k).unwrap(), k.as_str());
        assert_eq!(k.to_string(), k.as_str());
        assert!(k.as_str().bytes().all(|b| b.is_ascii_lowercase()));
    }
}
