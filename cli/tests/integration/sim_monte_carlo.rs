//! Monte Carlo simulation (`fathom simulate --monte-carlo`): at 0 % every sample is the
//! nominal run bit for bit; shards merged equal the unsharded study bit for bit; a sample
//! rerun alone (`--sample I`) gives the study's numbers; a sample's perturbed plant is the one
//! its seed says; bad shards and mismatched studies are refused.

use std::path::{Path, PathBuf};
use std::process::Command;
use verify::sim::{
    merge, run_study, sample_factors, sample_seed, study_key, Outcome, Shard, Study,
};

fn root(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(p)
}

/// The paper's scenario shortened to its first 20 s (keeps the test fast; the depth step and
/// the pitch transient are inside).
fn short_paper_scenario() -> PathBuf {
    // Written once per test process: the tests run in parallel and read it (some through a
    // child `fathom`), so it must never be rewritten while another test reads it.
    static PATH: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    PATH.get_or_init(|| {
        let text = std::fs::read_to_string(root("scenarios/paper.toml")).unwrap();
        assert!(text.contains("duration = 120.0"));
        let text = text.replace("duration = 120.0", "duration = 20.0");
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("sim_monte_carlo");
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join(format!("paper_20s_{}.toml", std::process::id()));
        std::fs::write(&p, text).unwrap();
        p
    })
    .clone()
}

fn study(n: usize, pct: f64, seed: u64, shard: Shard) -> Study {
    let model = model_spec::load(&root("specs/testbed_auv.toml")).unwrap();
    let scenario = verify::scenario::load(&short_paper_scenario()).unwrap();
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

fn values(s: &Study, sample: usize, controller: usize) -> Vec<f64> {
    match &s.samples[sample].outcomes[controller] {
        Outcome::Ok { values, .. } => values.clone(),
        Outcome::Failed { error, .. } => panic!("sample {sample} failed: {error}"),
    }
}

#[test]
fn zero_uncertainty_samples_are_the_nominal_run() {
    let s = study(3, 0.0, 7, Shard::ALL);
    let model = verify::load_model(&root("specs/testbed_auv.toml"), None).unwrap();
    let scenario = verify::scenario::load(&short_paper_scenario()).unwrap();
    let spec = model_spec::load(&root("specs/testbed_auv.toml")).unwrap();
    let energy = verify::metrics::EnergySource::of(&spec);
    let logs = verify::sim::simulate_all(model.as_ref(), &scenario).unwrap();
    for (c, log) in logs.iter().enumerate() {
        let m = verify::metrics::compute_with(log, &energy);
        let mut nominal: Vec<f64> = m.tracking.iter().map(|t| t.1).collect();
        nominal.push(m.j_e);
        nominal.push(m.e_total_kws);
        for i in 0..3 {
            assert_eq!(values(&s, i, c), nominal, "controller {c}, sample {i}");
        }
        let st = &s.summary[c].stats;
        assert_eq!(
            st.iter().map(|x| x.0.as_str()).collect::<Vec<_>>(),
            ["J_z", "J_theta", "J_E", "E_total_kWs"]
        );
        // Three equal values: every order statistic is that value, the mean (a+a+a)/3 is
        // within rounding of it.
        for (k, (_, x)) in st.iter().enumerate() {
            for v in [x.min, x.p05, x.p50, x.p95, x.max] {
                assert_eq!(v, nominal[k]);
            }
            assert!((x.mean - nominal[k]).abs() <= 4.0 * f64::EPSILON * nominal[k].abs());
        }
    }
}

#[test]
fn merged_shards_equal_the_unsharded_study_bit_for_bit() {
    let whole = study(7, 10.0, 3, Shard::ALL);
    let parts: Vec<Study> = [3, 1, 2]
        .iter()
        .map(|&k| study(7, 10.0, 3, Shard::new(k, 3).unwrap()))
        .collect();
    let merged = merge(parts.clone()).unwrap();
    assert_eq!(merged, whole);
    // Through JSON, as `fathom merge` reads the files.
    let round: Vec<Study> = parts
        .iter()
        .map(|p| serde_json::from_str(&serde_json::to_string(p).unwrap()).unwrap())
        .collect();
    assert_eq!(merge(round).unwrap(), whole);
    // Missing or repeated shards, another study: refused.
    assert!(merge(parts[..2].to_vec()).unwrap_err().contains("missing"));
    let mut twice = parts.clone();
    twice.push(parts[0].clone());
    assert!(merge(twice).unwrap_err().contains("overlap"));
    let other = study(7, 10.0, 4, Shard::new(1, 3).unwrap());
    let mut mixed = parts[1..].to_vec();
    mixed.push(other);
    assert!(merge(mixed).unwrap_err().contains("another study"));
    // A sample of the wrong shape: an "ok" outcome with one index too few, or none.
    for keep in [3, 0] {
        let mut bad = parts.clone();
        if let Outcome::Ok { values, .. } = &mut bad[0].samples[0].outcomes[0] {
            values.truncate(keep);
        }
        let e = merge(bad).unwrap_err();
        assert!(e.contains("does not have the study's shape"), "{e}");
    }
    // An index name that would become a path outside the output directory.
    let mut bad = parts.clone();
    for p in &mut bad {
        p.study.metrics[0] = "x/../../ESCAPED".into();
    }
    let e = merge(bad).unwrap_err();
    assert!(e.contains("not an identifier"), "{e}");
}

#[test]
fn samples_are_their_seeds_perturbation() {
    let s = study(4, 10.0, 11, Shard::ALL);
    let model = model_spec::load(&root("specs/testbed_auv.toml")).unwrap();
    let u = verify::stability::Uncertainty::uniform(10.0);
    let params = verify::stability::uncertain_parameters(&model, &u);
    for (i, rec) in s.samples.iter().enumerate() {
        assert_eq!(rec.index, i);
        // One draw per parameter: sample i starts at draw i·P of the stream seeded with 11.
        assert_eq!(rec.seed, sample_seed(11, i, params.len()));
        assert_eq!(rec.factors, sample_factors(rec.seed, &params));
        assert!(rec.factors.iter().all(|f| (0.9..=1.1).contains(f)));
    }
    // A perturbed plant moves the indices.
    assert_ne!(values(&s, 0, 0), values(&s, 1, 0));
    // The worst sample (largest J_E) is found.
    for (c, sum) in s.summary.iter().enumerate() {
        let j_e: Vec<f64> = (0..4).map(|i| values(&s, i, c)[2]).collect();
        let max = j_e.iter().cloned().fold(f64::MIN, f64::max);
        let w = sum.worst.as_ref().unwrap();
        assert_eq!(w.j_e, max);
        assert_eq!(j_e[w.index], max);
    }
}

fn fathom(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_fathom"))
        .args(args)
        .output()
        .expect("run fathom")
}

/// A `--json` report without its `timing` field (the one part that may differ between runs).
fn without_timing(b: &[u8]) -> serde_json::Value {
    let mut v: serde_json::Value = serde_json::from_slice(b).unwrap();
    v.as_object_mut().unwrap().remove("timing");
    v
}

#[test]
fn cli_shards_merge_and_rerun_one_sample() {
    let spec = root("specs/testbed_auv.toml");
    let sc = short_paper_scenario();
    let (spec, sc) = (spec.to_str().unwrap(), sc.to_str().unwrap());
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("sim_monte_carlo_cli");
    std::fs::create_dir_all(&dir).unwrap();
    let mc = [
        "simulate",
        spec,
        sc,
        "--monte-carlo",
        "4",
        "--seed",
        "5",
        "--json",
    ];
    let whole = fathom(&mc);
    assert!(
        whole.status.success(),
        "{}",
        String::from_utf8_lossy(&whole.stderr)
    );
    let mut files = Vec::new();
    for k in ["1/2", "2/2"] {
        let mut a = mc.to_vec();
        a.extend(["--shard", k]);
        let o = fathom(&a);
        assert!(o.status.success());
        let f = dir.join(format!("shard{}.json", &k[..1]));
        std::fs::write(&f, &o.stdout).unwrap();
        files.push(f.to_str().unwrap().to_string());
    }
    let merged = fathom(&["merge", &files[1], &files[0], "--json"]);
    assert!(
        merged.status.success(),
        "{}",
        String::from_utf8_lossy(&merged.stderr)
    );
    assert_eq!(
        without_timing(&merged.stdout),
        without_timing(&whole.stdout)
    );
    assert_eq!(without_timing(&whole.stdout)["backend"], "compiled");

    // `--sample 2` reruns sample 2 as an ordinary simulation with the same indices.
    let w = without_timing(&whole.stdout);
    let one = fathom(&[
        "simulate",
        spec,
        sc,
        "--monte-carlo",
        "4",
        "--seed",
        "5",
        "--sample",
        "2",
        "--json",
    ]);
    assert!(
        one.status.success(),
        "{}",
        String::from_utf8_lossy(&one.stderr)
    );
    let one: serde_json::Value = serde_json::from_slice(&one.stdout).unwrap();
    let vals = &w["samples"][2]["outcomes"][1]["values"];
    assert_eq!(one["alpha_ude"]["J_E"], vals[2]);
    assert_eq!(one["alpha_ude"]["E_total_kWs"], vals[3]);

    // Bad input: exit 2 with a message.
    for bad in [
        vec!["--shard", "3/2"],
        vec!["--shard", "0/2"],
        vec!["--sample", "4"],
        vec!["--uncertainty", "150"],
    ] {
        let mut a = mc.to_vec();
        a.extend(bad.iter().copied());
        let o = fathom(&a);
        assert_eq!(o.status.code(), Some(2), "{bad:?}");
        assert!(!o.stderr.is_empty());
    }
    let o = fathom(&["simulate", spec, sc, "--monte-carlo", "0"]);
    assert_eq!(o.status.code(), Some(2));
    let o = fathom(&["simulate", spec, sc, "--monte-carlo", "100001"]);
    assert_eq!(o.status.code(), Some(2));
    let o = fathom(&["merge", &files[0]]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("missing"));
    let o = fathom(&["merge", spec]);
    assert_eq!(o.status.code(), Some(2));
}

/// `--threads N` sets the size of the pool the samples run on (the `--verbose` detail says
/// so), and the study does not depend on it: 1, 3 and the default number of threads give the
/// same report bit for bit (timing aside). 0 and more than 1024 are refused.
#[test]
fn threads_set_the_pool_and_change_no_result() {
    let spec = root("specs/testbed_auv.toml");
    let sc = short_paper_scenario();
    let (spec, sc) = (spec.to_str().unwrap(), sc.to_str().unwrap());
    let mc = [
        "simulate",
        spec,
        sc,
        "--monte-carlo",
        "5",
        "--seed",
        "11",
        "--json",
        "--verbose",
    ];
    let default = fathom(&mc);
    assert!(
        default.status.success(),
        "{}",
        String::from_utf8_lossy(&default.stderr)
    );
    for n in ["1", "3"] {
        let mut a = mc.to_vec();
        a.extend(["--threads", n]);
        let o = fathom(&a);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(e.contains(&format!("info: worker threads: {n}\n")), "{e}");
        assert_eq!(
            without_timing(&o.stdout),
            without_timing(&default.stdout),
            "--threads {n}"
        );
    }
    for bad in ["0", "1025", "-1", "two"] {
        let arg = format!("--threads={bad}");
        let o = fathom(&[&arg, "check", spec]);
        assert_eq!(o.status.code(), Some(2), "--threads {bad}");
        assert!(String::from_utf8_lossy(&o.stderr).contains("--threads"));
    }
    // RAYON_NUM_THREADS is checked like --threads (rayon would try to start them all).
    for bad in ["5000", "100000", "two", "-3"] {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_fathom"))
            .args(["check", spec])
            .env("RAYON_NUM_THREADS", bad)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "RAYON_NUM_THREADS={bad}");
        assert!(
            String::from_utf8_lossy(&o.stderr).contains("RAYON_NUM_THREADS"),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_fathom"))
        .args(["--verbose", "check", spec])
        .env("RAYON_NUM_THREADS", "2")
        .output()
        .unwrap();
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("info: worker threads: 2\n"));
}

#[test]
fn histograms_are_written() {
    let spec = root("specs/testbed_auv.toml");
    let sc = short_paper_scenario();
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("sim_monte_carlo_plots");
    let _ = std::fs::remove_dir_all(&dir);
    let o = fathom(&[
        "simulate",
        spec.to_str().unwrap(),
        sc.to_str().unwrap(),
        "--monte-carlo",
        "3",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for m in ["J_z", "J_theta", "J_E", "E_total_kWs"] {
        let svg = std::fs::read_to_string(dir.join(format!("monte_carlo_{m}.svg"))).unwrap();
        assert!(svg.starts_with("<svg"), "{m}");
        // Both controllers in the legend, by the figures' display names.
        let label = |l: &str| svg.lines().any(|line| line.trim() == l);
        assert!(label("FL") && label("α-UDE"), "{m}");
    }
}

#[test]
fn saturated_samples_are_counted() {
    // The shipped BlueROV2 hold saturates its vertical thrusters near t = 0.45 s (nominal
    // plant); at 0 % every sample is that run, so every sample counts as saturated, for the
    // time the nominal simulation logs.
    let model = model_spec::load(&root("specs/bluerov2_heavy.toml")).unwrap();
    let scenario = verify::scenario::load(&root("scenarios/stability/bluerov2_hold.toml")).unwrap();
    let (nominal, _) = verify::resolve_backend(&model, None).unwrap();
    let u = verify::stability::Uncertainty::uniform(0.0);
    let key = study_key(&model, &scenario, 2, &u, 1);
    let s = run_study(
        &model,
        nominal.as_ref(),
        &scenario,
        key,
        Shard::ALL,
        true,
        &|| {},
    )
    .unwrap();
    let logs = verify::sim::simulate_all(nominal.as_ref(), &scenario).unwrap();
    for (c, log) in logs.iter().enumerate() {
        let longest = log.saturated_time.iter().copied().fold(0.0, f64::max);
        let sum = &s.summary[c];
        if longest > 0.0 {
            assert_eq!(sum.n_saturated, 2, "{}", sum.controller);
        } else {
            assert_eq!(sum.n_saturated, 0, "{}", sum.controller);
        }
        assert_eq!(sum.max_saturated_s, longest, "{}", sum.controller);
    }
    assert!(s.summary.iter().any(|c| c.n_saturated == 2));
}

/// Two scenario files of one name (the paper's) with other gains are different studies: their
/// keys differ in the scenario fingerprint and their shards do not merge; the fingerprint does
/// not depend on the file's name or on where in it the values are written.
#[test]
fn shards_of_scenarios_with_one_name_and_other_contents_do_not_merge() {
    let text = std::fs::read_to_string(short_paper_scenario()).unwrap();
    let parse = |t: &str, f: &str| verify::scenario::parse_str(t, Path::new(f)).unwrap();
    let fp = verify::sim::scenario_fingerprint;
    let base = fp(&parse(&text, "a.toml"));
    // Another file name, a comment and a blank line: the same runs, the same fingerprint.
    assert_eq!(base, fp(&parse(&format!("# a copy\n\n{text}"), "b.toml")));
    let other_gain = text.replacen("k_p = 1.0", "k_p = 1.5", 1);
    assert_ne!(other_gain, text);
    assert_ne!(base, fp(&parse(&other_gain, "a.toml")));
    let other_duration = text.replace("duration = 20.0", "duration = 19.0");
    assert_ne!(base, fp(&parse(&other_duration, "a.toml")));

    let model = model_spec::load(&root("specs/testbed_auv.toml")).unwrap();
    let (nominal, _) = verify::resolve_backend(&model, None).unwrap();
    let u = verify::stability::Uncertainty::uniform(10.0);
    let shard = |t: &str, k: usize| {
        let sc = parse(t, "paper.toml");
        let key = study_key(&model, &sc, 4, &u, 3);
        run_study(
            &model,
            nominal.as_ref(),
            &sc,
            key,
            Shard::new(k, 2).unwrap(),
            true,
            &|| {},
        )
        .unwrap()
    };
    let e = merge(vec![shard(&text, 1), shard(&other_gain, 2)]).unwrap_err();
    assert!(e.contains("another study"), "{e}");
    assert!(merge(vec![shard(&text, 1), shard(&text, 2)]).is_ok());
}
