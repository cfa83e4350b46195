//! Sweeps, the uncertainty model and log decimation: the sweep grid is data (the default grid is the
//! one the sweep always used; `--sweep-var` names its variables), the Monte Carlo perturbs
//! groups with their own ranges and W/B correlated on request, both Monte Carlos share one
//! sampler whose default draws are the old sequential stream's, and a decimated log keeps
//! the indices of the undecimated run.

use std::path::{Path, PathBuf};
use std::process::Command;
use verify::sim::{study_key, Sampler};
use verify::stability::{default_vars, grid, sweep_var};
use verify::stability::{uncertain_parameters, Group, SplitMix64, Uncertainty};

fn root(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(p)
}

fn fathom(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_fathom"))
        .args(args)
        .current_dir(root(""))
        .output()
        .unwrap()
}

fn paper_setup() -> (Box<dyn verify::VehicleModel>, verify::sim::Setup) {
    let model = verify::load_model(&root("specs/testbed_auv.toml"), None).unwrap();
    let sc = verify::scenario::load(&root("scenarios/paper.toml")).unwrap();
    let setup = verify::sim::Setup::new(model.as_ref(), &sc).unwrap();
    (model, setup)
}

#[test]
fn default_grid_is_the_old_hard_coded_grid() {
    let (_, setup) = paper_setup();
    let cases = grid(&default_vars(&setup)).unwrap();
    // The earlier default grid, written out by hand: fixed speed 5, 7.5, …, 20 rev/s
    // outermost, then pitch −0.1, 0, 0.1 rad, then depth 1, 5 m.
    let mut old = Vec::new();
    for n in [5.0, 7.5, 10.0, 12.5, 15.0, 17.5, 20.0] {
        for th in [-0.1, 0.0, 0.1] {
            for z in [1.0, 5.0] {
                old.push(format!("n_p={n},theta={th},z={z}"));
            }
        }
    }
    let labels: Vec<String> = cases.iter().map(|c| c.label.clone()).collect();
    assert_eq!(labels, old);
    // The same grid from named variables.
    let named = vec![
        sweep_var(
            &setup,
            "n_fixed",
            vec![5.0, 7.5, 10.0, 12.5, 15.0, 17.5, 20.0],
        )
        .unwrap(),
        sweep_var(&setup, "theta", vec![-0.1, 0.0, 0.1]).unwrap(),
        sweep_var(&setup, "z", vec![1.0, 5.0]).unwrap(),
    ];
    assert_eq!(grid(&named).unwrap(), cases);
}

#[test]
fn sweep_variables_are_checked() {
    let (_, setup) = paper_setup();
    for (name, why) in [
        ("n_vf", "drives"),
        ("x", "uncontrolled"),
        ("speed", "unknown name"),
    ] {
        let e = sweep_var(&setup, name, vec![1.0]).unwrap_err();
        assert!(e.contains(why) && e.contains("n_fixed"), "{name}: {e}");
    }
    let twice = vec![
        sweep_var(&setup, "n_fixed", vec![5.0]).unwrap(),
        sweep_var(&setup, "n_p", vec![6.0]).unwrap(),
    ];
    assert!(grid(&twice).unwrap_err().contains("swept twice"));
    let big = vec![
        sweep_var(&setup, "z", vec![1.0; 101]).unwrap(),
        sweep_var(&setup, "theta", vec![0.0; 100]).unwrap(),
    ];
    assert!(grid(&big).unwrap_err().contains("more than 10000"));
    // A disturbance sweep: d_heave = −20, 0, 20 N, each point's label names it.
    let d = grid(&[sweep_var(&setup, "d_heave", vec![-20.0, 0.0, 20.0]).unwrap()]).unwrap();
    assert_eq!(d[2].at, vec![("d_heave".to_string(), 20.0)]);
}

#[test]
fn cli_sweep_var_runs_and_refuses() {
    let o = fathom(&[
        "stability",
        "specs/testbed_auv.toml",
        "scenarios/paper.toml",
        "--sweep-var",
        "z=1:3:3",
        "--sweep-var",
        "d_heave=-10:10:2",
        "--json",
    ]);
    // A verdict either way (exit 0 or 1), not bad input.
    assert!(
        matches!(o.status.code(), Some(0 | 1)),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["cases"], 6);
    assert_eq!(v["sweep"][1]["values"], serde_json::json!([-10.0, 10.0]));
    let samples = v["controllers"]["fl"]["samples"].as_array().unwrap();
    assert_eq!(samples[5]["case"], "z=3,d_heave=10");
    for bad in ["z=3:1:3", "z=1:2:0", "q=1:2:2", "z=1:2:20000"] {
        let o = fathom(&[
            "stability",
            "specs/testbed_auv.toml",
            "scenarios/paper.toml",
            "--sweep-var",
            bad,
        ]);
        assert_eq!(o.status.code(), Some(2), "{bad}");
        assert!(String::from_utf8_lossy(&o.stderr).contains("--sweep-var"));
    }
}

#[test]
fn default_sampler_draws_the_old_sequential_stream() {
    let spec = model_spec::load(&root("specs/testbed_auv.toml")).unwrap();
    let u = Uncertainty::uniform(10.0);
    let params = uncertain_parameters(&spec, &u);
    let cases = verify::stability::monte_carlo(&spec, &u, 60, 1);
    // The earlier sampler: one SplitMix64 stream read sequentially, sample after
    // sample, parameter after parameter, v·(1 + 0.1·u).
    let mut rng = SplitMix64::new(1);
    for c in &cases {
        for ((name, v), p) in c.params.iter().zip(&params) {
            assert_eq!(name, &p.name);
            assert_eq!(*v, p.nominal * (1.0 + 10.0 / 100.0 * rng.uniform_pm1()));
        }
    }
    // Mass and inertia are kept by default.
    assert!(params.iter().all(|p| p.group != Group::MassInertia));
}

#[test]
fn groups_and_correlated_weight_and_buoyancy() {
    let spec = model_spec::load(&root("specs/testbed_auv.toml")).unwrap();
    let u = Uncertainty {
        pct: 10.0,
        groups: vec![
            (Group::Damping, 30.0),
            (Group::AddedMass, 0.0),
            (Group::MassInertia, 5.0),
        ],
        correlate_weight_buoyancy: true,
    };
    let s = Sampler::new(&spec, &u, 3);
    let names: Vec<&str> = s.parameters.iter().map(|p| p.name.as_str()).collect();
    assert!(names.contains(&"m") && names.contains(&"I_yy"), "{names:?}");
    assert!(!names.iter().any(|n| n.ends_with("dot")), "{names:?}");
    let (w, b) = (
        names.iter().position(|n| *n == "W").unwrap(),
        names.iter().position(|n| *n == "B").unwrap(),
    );
    // B shares W's draw: one draw fewer than parameters.
    assert_eq!(
        verify::stability::draws(&s.parameters),
        s.parameters.len() - 1
    );
    let mut wide = false;
    for i in 0..200 {
        let (_, f) = s.sample(i);
        assert_eq!(f[w], f[b], "sample {i}");
        for (p, fj) in s.parameters.iter().zip(&f) {
            let lim = match p.group {
                Group::Damping => 0.3,
                Group::MassInertia => 0.05,
                _ => 0.1,
            };
            assert!((fj - 1.0).abs() <= lim, "{} ×{fj}", p.name);
            wide |= p.group == Group::Damping && (fj - 1.0).abs() > 0.1;
        }
        // Net buoyancy scales: W − B = factor × (W₀ − B₀).
        let o = s.overrides(&f);
        let (wv, bv) = (o[w].1, o[b].1);
        let net0 = spec.rigid_body.weight - spec.rigid_body.buoyancy;
        assert!(((wv - bv) - f[w] * net0).abs() < 1e-9);
    }
    assert!(
        wide,
        "no damping factor beyond ±10 % in 200 samples at ±30 %"
    );
    // The simulation study's key holds the same sampler.
    let sc = verify::scenario::load(&root("scenarios/paper.toml")).unwrap();
    let key = study_key(&spec, &sc, 10, &u, 3);
    assert_eq!(key.sampler, s);
}

#[test]
fn cli_monte_carlo_sample_and_groups() {
    let run = |extra: &[&str]| {
        let mut a = vec![
            "stability",
            "specs/testbed_auv.toml",
            "scenarios/paper.toml",
            "--controller",
            "fl",
            "--monte-carlo",
            "60",
            "--seed",
            "1",
            "--json",
        ];
        a.extend_from_slice(extra);
        fathom(&a)
    };
    let o = run(&[]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let samples = v["controllers"]["fl"]["samples"]
        .as_array()
        .unwrap()
        .clone();
    let rec = &samples[55];
    assert_eq!(rec["case"], "sample 55");
    let seed = rec["seed"].as_u64().unwrap();
    // --sample 55 analyses that plant alone: the same abscissa.
    let o = run(&["--sample", "55"]);
    let one: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(one["sample"]["seed"].as_u64(), Some(seed));
    assert_eq!(one["spectral_abscissa"], rec["spectral_abscissa"]);
    assert_eq!(
        o.status.code(),
        Some(if rec["stable"] == true { 0 } else { 1 })
    );
    // Refused: a sample outside N, an unknown group, a range of 100 %.
    for bad in [
        &["--sample", "60"][..],
        &["--uncertainty-group", "drag=3"],
        &["--uncertainty-group", "damping=100"],
    ] {
        assert_eq!(run(bad).status.code(), Some(2), "{bad:?}");
    }
}

#[test]
fn decimated_log_keeps_the_indices() {
    let spec = model_spec::load(&root("specs/testbed_auv.toml")).unwrap();
    let model = verify::load_model(&root("specs/testbed_auv.toml"), None).unwrap();
    let text = std::fs::read_to_string(root("scenarios/paper.toml")).unwrap();
    let text = text.replace("duration = 120.0", "duration = 30.0");
    let sc = verify::scenario::parse_str(&text, Path::new("paper_30s.toml")).unwrap();
    let setup = verify::sim::Setup::new(model.as_ref(), &sc).unwrap();
    let energy = verify::metrics::EnergySource::of(&spec);
    for c in &sc.controllers {
        let ctrl = verify::sim::build_controller(c, &setup).unwrap();
        let plant = verify::sim::Plant {
            model: model.as_ref(),
            setup: &setup,
        };
        let full = verify::sim::run_on_plant_every(
            model.as_ref(),
            &setup,
            plant,
            ctrl.as_ref(),
            sc.evaluation,
            1,
        )
        .unwrap();
        let dec = verify::sim::run_on_plant_every(
            model.as_ref(),
            &setup,
            plant,
            ctrl.as_ref(),
            sc.evaluation,
            7,
        )
        .unwrap();
        assert_eq!(full.len(), setup.n_steps + 1);
        // Rows 0, 7, 14, … and the last.
        assert_eq!(dec.len(), setup.n_steps.div_ceil(7) + 1);
        assert_eq!(dec.t[1], full.t[7]);
        assert_eq!(dec.x[2], full.x[14]);
        assert_eq!(dec.t.last(), full.t.last());
        let (a, b) = (
            verify::metrics::compute_with(&full, &energy),
            verify::metrics::compute_with(&dec, &energy),
        );
        // The same trapezoid sums, term by term: equal bit for bit.
        assert_eq!(a.tracking, b.tracking, "{}", c.name);
        assert_eq!(a.j_e, b.j_e);
        assert_eq!(a.e_total_kws, b.e_total_kws);
        assert_eq!(a.e_total_abs_kws, b.e_total_abs_kws);
        // The rows alone would not give them (the decimation is real).
        let mut rows_only = dec.clone();
        rows_only.log_every = 1;
        assert_ne!(
            verify::metrics::compute_with(&rows_only, &energy).j_e,
            a.j_e
        );
    }
    assert_eq!(verify::sim::decimation(1_000_000), 10);
    assert_eq!(verify::sim::decimation(100_000), 1);
    assert_eq!(verify::sim::decimation(100_001), 2);
}
