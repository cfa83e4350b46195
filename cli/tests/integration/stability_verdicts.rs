//! Verdicts: every mode judged except proven free integrators (the README's Monte
//! Carlo case with its right-half-plane surge pole fails), repeated designed roots matched as
//! clusters (natural gains on the getting-started hover ROV pass), trims at the thrust
//! inversion's floor converge, `--margin-uncontrolled`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use verify::stability::eigenvalues_faer;
use verify::stability::monte_carlo;
use verify::stability::perturbed_plant;
use verify::stability::{ClosedLoop, OperatingPoint};
use verify::stability::{Criteria, Criterion};

fn root(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(p)
}

fn stability(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fathom"))
        .arg("stability")
        .args(args)
        .output()
        .expect("fathom runs")
}

fn s(p: &str) -> String {
    root(p).to_string_lossy().into_owned()
}

fn json(o: &Output) -> serde_json::Value {
    serde_json::from_slice(&o.stdout)
        .unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&o.stdout)))
}

/// The abscissa of a closed loop over every eigenvalue of the full Jacobian A (faer, an
/// eigen-solver independent of the nalgebra Schur form the verdict uses) except one zero per
/// free position whose column of A is exactly zero.
fn independent_abscissa(cl: &ClosedLoop<'_>) -> f64 {
    let trim = cl.trim().unwrap();
    let mut warm = trim.speeds.clone();
    let (_, a) = cl.jacobian(&trim.state, &mut warm).unwrap();
    let mut ev = eigenvalues_faer(&a).unwrap();
    for &p in &trim.free_integrators {
        assert!(
            (0..a.nrows()).all(|i| a[(i, p)] == 0.0),
            "column {p} not zero"
        );
        let k = (0..ev.len())
            .min_by(|&i, &j| ev[i].0.hypot(ev[i].1).total_cmp(&ev[j].0.hypot(ev[j].1)))
            .unwrap();
        assert!(ev[k].0.hypot(ev[k].1) < 1e-9);
        ev.remove(k);
    }
    ev.iter().map(|e| e.0).fold(f64::NEG_INFINITY, f64::max)
}

/// The README's Monte Carlo case (`--monte-carlo 200 --uncertainty 10 --seed 1`) has an FL
/// sample with an unstable surge pole (the pole map shows it at Re ≈ +0.12): it must not
/// report every sample stable, and its worst abscissa is that pole, checked against faer on
/// the rebuilt sample.
#[test]
fn readme_monte_carlo_judges_the_surge_pole() {
    let o = stability(&[
        &s("specs/testbed_auv.toml"),
        &s("scenarios/paper.toml"),
        "--monte-carlo",
        "200",
        "--uncertainty",
        "10",
        "--seed",
        "1",
        "--json",
    ]);
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v = json(&o);
    let fl = &v["controllers"]["fl"];
    let worst = fl["worst_spectral_abscissa"].as_f64().unwrap();
    assert!(worst > 0.05, "{worst}");
    assert_eq!(fl["worst_mode"]["kind"], "uncontrolled");
    assert_eq!(fl["worst_mode"]["dof"], "surge");
    // The worst sample's modes, with kinds; its right-half-plane one is the uncontrolled surge.
    let modes = fl["worst_modes"].as_array().unwrap();
    assert!(modes
        .iter()
        .any(|m| m["kind"] == "uncontrolled" && m["re"].as_f64().unwrap() == worst));
    assert!(modes.iter().any(|m| m["kind"] == "free_integrator"));
    // Each sample's abscissa; stable exactly when it is negative; the count agrees.
    let samples = fl["samples"].as_array().unwrap();
    assert_eq!(samples.len(), 200);
    let mut n_stable = 0;
    for x in samples {
        let a = x["spectral_abscissa"].as_f64().unwrap();
        assert_eq!(x["stable"].as_bool().unwrap(), a < 0.0, "{x}");
        n_stable += (a < 0.0) as u64;
        assert!(a <= worst);
    }
    assert_eq!(fl["n_stable"].as_u64().unwrap(), n_stable);
    assert!(n_stable < 200);
    assert_eq!(v["stable"], false);

    // Rebuild the worst sample and compute its abscissa independently.
    let label = fl["worst_case"].as_str().unwrap();
    let k: usize = label.strip_prefix("sample ").unwrap().parse().unwrap();
    let spec = model_spec::load(&root("specs/testbed_auv.toml")).unwrap();
    let nominal = verify::model_on(&spec, None).unwrap();
    let sc = verify::scenario::load(&root("scenarios/paper.toml")).unwrap();
    let cases = monte_carlo(
        &spec,
        &verify::stability::Uncertainty::uniform(10.0),
        200,
        1,
    );
    let plant = perturbed_plant(&spec, true, &cases[k].params).unwrap();
    let setup = verify::sim::Setup::new(nominal.as_ref(), &sc).unwrap();
    let c = sc.controllers.iter().find(|c| c.name == "fl").unwrap();
    let cl = ClosedLoop::new(
        plant.as_ref(),
        nominal.as_ref(),
        &sc,
        c,
        OperatingPoint::at_start(&setup),
    )
    .unwrap();
    let independent = independent_abscissa(&cl);
    assert!(
        (independent - worst).abs() < 1e-9,
        "{independent} vs {worst}"
    );
    // The library verdict on that sample fails, naming the uncontrolled surge mode and the
    // criterion (stability itself, not a margin: Re λ > 0).
    let a = verify::stability::analyse(&cl, &Criteria::default()).unwrap();
    assert!(!a.stable && !a.meets_margin && !a.pass);
    assert!(
        a.failures.iter().any(|f| f.criterion == Criterion::Stable
            && f.dof == "surge"
            && f.mode == verify::stability::ModeKind::Uncontrolled
            && f.message.contains("surge uncontrolled mode")
            && f.message.contains("not stable")),
        "{:?}",
        a.failures
    );
}

/// The free integrator is proven from A: x's column is exactly zero, the reduced matrix's
/// eigenvalues plus one exact 0 are the full spectrum (faer on the full A).
#[test]
fn free_integrator_is_proven_from_the_jacobian() {
    let spec = model_spec::load(&root("specs/testbed_auv.toml")).unwrap();
    let model = verify::model_on(&spec, None).unwrap();
    let sc = verify::scenario::load(&root("scenarios/paper.toml")).unwrap();
    let setup = verify::sim::Setup::new(model.as_ref(), &sc).unwrap();
    for c in &sc.controllers {
        let cl = ClosedLoop::new(
            model.as_ref(),
            model.as_ref(),
            &sc,
            c,
            OperatingPoint::at_start(&setup),
        )
        .unwrap();
        let a = verify::stability::analyse(&cl, &Criteria::default()).unwrap();
        let free = verify::stability::free_integrators(&a.a, &[0, 1, 2]);
        assert_eq!(free, vec![0], "only x (index 0) is free");
        let mut full = eigenvalues_faer(&a.a).unwrap();
        full.sort_by(|p, q| p.0.total_cmp(&q.0));
        assert_eq!(full.len(), a.eigenvalues.len());
        for (p, q) in full.iter().zip(&a.eigenvalues) {
            assert!(
                (p.0 - q.0).abs() < 1e-7 && (p.1 - q.1).abs() < 1e-7,
                "{p:?} {q:?}"
            );
        }
        assert_eq!(
            a.eigenvalues.iter().filter(|e| **e == (0.0, 0.0)).count(),
            1
        );
        // Sampled loop: the judged spectral radius is the surge mode's |z| ≈ exp(λ dt)
        // (above the controlled radius).
        let d = a.discrete.as_ref().unwrap();
        let surge = a.spectral_abscissa;
        assert!(((surge * d.dt).exp() - d.spectral_radius).abs() < 1e-6);
        assert!(d.spectral_radius > d.controlled_spectral_radius);
    }
}

/// `--margin-uncontrolled` asks more of the uncontrolled modes (surge at −0.108 / −0.1015).
#[test]
fn margin_uncontrolled_is_judged() {
    let run = |m: &str| {
        stability(&[
            &s("specs/testbed_auv.toml"),
            &s("scenarios/paper.toml"),
            "--margin-uncontrolled",
            m,
        ])
    };
    assert_eq!(run("0.1").status.code(), Some(0));
    let o = run("0.2");
    assert_eq!(o.status.code(), Some(1));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("surge uncontrolled mode") && out.contains("--margin-uncontrolled"),
        "{out}"
    );
    assert_eq!(run("inf").status.code(), Some(2));
}

/// Natural gains (k_p = 1, k_d = 2, τ_d = 1) on the getting-started hover ROV: a 4-fold
/// (FL) and a 6-fold (α-UDE) designed root at −1. The α-UDE's eigenvalues split by ≈ 1e-5
/// (the cube root of rounding) and failed one by one; as a cluster they pass.
#[test]
fn natural_gains_on_the_hover_rov_pass_as_clusters() {
    let o = stability(&[
        &s("examples/getting-started/hover_rov.toml"),
        &s("scenarios/stability/hover_natural_gains.toml"),
        "--json",
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    let v = json(&o);
    for (name, m) in [("fl", 4), ("ude", 6)] {
        let c = &v[name]["clusters"];
        assert_eq!(c.as_array().unwrap().len(), 1, "{c}");
        assert_eq!(c[0]["multiplicity"], m);
        // The mean from the listed modes, by hand: the sum of the eigenvalues at −1 is −m.
        let near: Vec<f64> = v[name]["modes"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|x| (x["designed_re"].as_f64().unwrap() + 1.0).abs() < 1e-12)
            .map(|x| x["re"].as_f64().unwrap())
            .collect();
        assert_eq!(near.len(), m);
        let sum: f64 = near.iter().sum();
        assert!((sum + m as f64).abs() < 1e-12, "{sum}");
        assert!(c[0]["mean_error"].as_f64().unwrap() < 1e-12);
        assert!(c[0]["spread"].as_f64().unwrap() <= c[0]["spread_limit"].as_f64().unwrap());
    }
    // The α-UDE split is beyond a simple root's tolerance 2e-6 (it would fail one by one).
    assert!(v["ude"]["clusters"][0]["spread"].as_f64().unwrap() > 2e-6);
}

/// A 1.2 kg hover vehicle: the thrust inversion's 1e-9 N tolerance puts ≈ 1e-7 rad/s² of
/// noise into the pitch acceleration; 28 of 42 α-UDE sweep trims failed ("Newton line search
/// failed … (residual 1.86e-9)") before the trim tolerance included that floor.
#[test]
fn trims_at_the_inversion_floor_converge() {
    let o = stability(&[
        &s("tests/data/mini_hover.toml"),
        &s("examples/getting-started/hold.toml"),
        "--sweep",
        "--json",
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    let v = json(&o);
    for name in ["fl", "ude"] {
        assert_eq!(v["controllers"][name]["n_errors"], 0);
        assert_eq!(v["controllers"][name]["n_stable"], 42);
    }
    // The tolerance, by hand from M⁻¹B. Surge–pitch block of M: [[m − X_udot, m z_g],
    // [m z_g, I_yy − M_qdot]] = [[1.5, 0.036], [0.036, 0.006]]; heave m − Z_wdot = 2.6. B:
    // stern (1, 0, 0), fore (0, −1, 0.2), aft (0, −1, −0.2) in (surge, heave, pitch).
    // Rows of |M⁻¹B|: pitch |inv_θu|·1 + inv_θθ·0.2·2; surge inv_uu + |inv_uθ|·0.2·2;
    // heave 2/2.6.
    let det = 1.5 * 0.006 - 0.036 * 0.036;
    let (inv_uu, inv_ut, inv_tt): (f64, f64, f64) = (0.006 / det, 0.036 / det, 1.5 / det);
    let floor: f64 = (inv_ut + 0.4 * inv_tt)
        .max(inv_uu + 0.4 * inv_ut)
        .max(2.0 / 2.6);
    let want = 1e-10 + 2e-9 * floor;
    let spec = model_spec::load(&root("tests/data/mini_hover.toml")).unwrap();
    let model = verify::model_on(&spec, None).unwrap();
    let sc = verify::scenario::load(&root("examples/getting-started/hold.toml")).unwrap();
    let setup = verify::sim::Setup::new(model.as_ref(), &sc).unwrap();
    let cl = ClosedLoop::new(
        model.as_ref(),
        model.as_ref(),
        &sc,
        &sc.controllers[1],
        OperatingPoint::at_start(&setup),
    )
    .unwrap();
    let got = cl.trim_tolerance();
    assert!((got - want).abs() < 1e-3 * want, "{got} vs {want}");
}

/// A constant body-fixed yaw moment N_d makes FL's designed roll and pitch poles wrong, and
/// the verdict says so. FL cancels the model in Euler coordinates, so the closed loop is
/// η̈ = U + T(Θ) ω̇_d with ω̇_d = (0, 0, ṙ_d), ṙ_d = N_d / (I_zz − N_ṙ) (rotational inertia
/// diagonal, CG at CO). Linearized at φ = θ = 0: δφ̈ = ṙ_d δθ, δθ̈ = −ṙ_d δφ, so
/// z = e_φ + i e_θ obeys s² + k_d s + k_p = −i ṙ_d: with k_p = 1, k_d = 2,
/// λ = −1 ± √(ṙ_d/2)(1 − i) and conjugates. FL's steady yaw offset is ψ = ṙ_d / k_p.
/// (A hand derivation, independent of the dual-number linearization it checks.)
#[test]
fn body_fixed_yaw_moment_couples_fl_roll_and_pitch_as_derived() {
    let n_d = 3.0; // N·m
    let text =
        std::fs::read_to_string(root("scenarios/stability/bluerov2_t200_hold.toml")).unwrap();
    let scenario = text.replacen(
        "[thrusters]",
        &format!("[disturbance.yaw]\nconstant = {n_d:?}\n\n[thrusters]"),
        1,
    );
    for g in [
        "gains.roll = { k_p = 1.0, k_d = 2.0 }",
        "gains.pitch = { k_p = 1.0, k_d = 2.0 }",
        "gains.yaw = { k_p = 1.0, k_d = 2.0 }",
    ] {
        assert!(scenario.contains(g), "{g}");
    }
    let dir = std::env::temp_dir().join(format!("fathom-yaw-moment-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("t200_yaw_moment.toml");
    std::fs::write(&path, scenario).unwrap();
    let o = stability(&[
        &s("specs/bluerov2_heavy_t200.toml"),
        path.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let all = json(&o);
    // α-UDE's Jacobian here is one on which nalgebra's Schur iteration does not converge
    // (before the fallback this command failed with exit 2): the eigenvalues come from faer
    // instead, and the verdict is a verdict (exit 1), not an error.
    assert_eq!(all["alpha_ude"]["stable"], false, "{}", all["alpha_ude"]);
    assert_eq!(all["alpha_ude"]["modes"].as_array().unwrap().len(), 18);
    let v = &all["fl"];
    assert_eq!(v["stable"], false);

    // ṙ_d from the spec: I_zz = 0.37 kg·m², N_ṙ = −0.2215 kg·m².
    let spec = model_spec::load(&root("specs/bluerov2_heavy_t200.toml")).unwrap();
    let i_zz = spec.rigid_body.inertia[2][2];
    let n_rdot = spec.added_mass[5][5];
    assert_eq!((i_zz, n_rdot), (0.37, -0.2215));
    let r_dot = n_d / (i_zz - n_rdot);
    let psi = v["trim"]["state"]["psi"].as_f64().unwrap();
    assert!((psi - r_dot).abs() < 1e-9, "{psi} vs {r_dot}");

    let a = (r_dot / 2.0).sqrt();
    let predicted = [(-1.0 + a, a), (-1.0 + a, -a), (-1.0 - a, a), (-1.0 - a, -a)];
    let modes = v["modes"].as_array().unwrap();
    for (re, im) in predicted {
        let hit = modes.iter().any(|m| {
            (m["re"].as_f64().unwrap() - re).abs() < 1e-6
                && (m["im"].as_f64().unwrap() - im).abs() < 1e-6
        });
        assert!(hit, "no mode at {re} {im:+}i: {modes:?}");
    }
    // The other two designed −1 roots (yaw) stay.
    let at_minus_one = modes
        .iter()
        .filter(|m| {
            (m["re"].as_f64().unwrap() + 1.0).abs() < 1e-6 && m["im"].as_f64().unwrap().abs() < 1e-6
        })
        .count();
    assert_eq!(at_minus_one, 2);
    std::fs::remove_dir_all(&dir).ok();
}
