//! The verdict's words on a lagged 8-thruster vehicle (`specs/bluerov2_heavy_lag.toml`, a
//! 0.05 s motor lag on every thruster): the design judged on the design loop (ideal
//! actuators, no disturbance), the real loop on stability and margins with its shifts
//! reported; a destabilizing gain fails as "not stable", naming the mode; a loose tolerance
//! never merges distinct designed roots.

use crate::common::root;
use verify::scenario::Scenario;
use verify::sim::{Sampler, Setup};
use verify::stability::{check_point, CheckInput, Criteria, Criterion, ModeKind, OperatingPoint};
use verify::uncertainty::Uncertainty;

fn run(spec: &str, scenario: &str, criteria: Criteria) -> verify::stability::PointCheck {
    let spec = model_spec::load(&root(spec)).unwrap();
    let model = verify::model_on(&spec, None).unwrap();
    let sc: Scenario = verify::scenario::load(&root(scenario)).unwrap();
    let setup = Setup::new(model.as_ref(), &sc).unwrap();
    let op = OperatingPoint::at_start(&setup);
    let sampler = Sampler::new(&spec, &Uncertainty::uniform(10.0), 1);
    let input = CheckInput {
        spec: &spec,
        model: model.as_ref(),
        compiled: true,
        scenario: &sc,
        controllers: &sc.controllers,
        at: &[],
        operating_point: &op,
        criteria,
        sampler: &sampler,
    };
    check_point(&input, None, &[]).unwrap()
}

/// The designed poles by hand: s² + k_d s + k_p with heave (1, 2.5) → −0.5, −2; roll and
/// pitch (1, 2) → −1 twice; the α-UDE's filters −1/τ_d = −0.4.
#[test]
fn a_good_design_on_a_lagged_vehicle_passes_the_default_gate() {
    let check = run(
        "specs/bluerov2_heavy_lag.toml",
        "scenarios/stability/bluerov2_lag_hold.toml",
        Criteria::default(),
    );
    assert!(check.verdict.pass(), "{:?}", check.verdict.failures);
    for c in &check.controllers {
        let d = c
            .design_loop
            .as_ref()
            .expect("a lagged plant has a design loop");
        assert!(
            d.idealized
                .iter()
                .any(|s| s == "motor lag of all 8 thrusters taken to 0"),
            "{:?}",
            d.idealized
        );
        assert!(d.idealized.iter().any(|s| s.contains("d_heave removed")));
        // The design loop: no actuator mode, every controlled mode at its hand-derived pole.
        assert!(d
            .analysis
            .modes
            .iter()
            .all(|m| m.kind != ModeKind::Actuator));
        for m in d.analysis.modes.iter().filter(|m| m.kind.is_controlled()) {
            let want: &[f64] = match (m.kind, m.dof.as_str()) {
                (ModeKind::Designed, "heave") => &[-0.5, -2.0],
                (ModeKind::Designed, _) => &[-1.0],
                (ModeKind::Filter, _) => &[-0.4],
                k => panic!("unexpected mode {k:?}"),
            };
            let err = want
                .iter()
                .map(|w| (m.re - w).hypot(m.im))
                .fold(f64::INFINITY, f64::min);
            // Simple roots to rounding, the double roots to about √ε (a cluster).
            assert!(
                err < 1e-6,
                "{} {:?}: {} {}",
                c.analysis.controller,
                m.kind,
                m.re,
                m.im
            );
        }
        assert!(d.analysis.matches_design && c.reproduces_design);
        // The real loop: eight actuator modes, and the lag moves the fast roll and pitch
        // loops far from the design (shift > 0.1 1/s), which is reported, not judged.
        let a = &c.analysis;
        assert_eq!(
            a.modes
                .iter()
                .filter(|m| m.kind == ModeKind::Actuator)
                .count(),
            8
        );
        let roll_shift = a
            .modes
            .iter()
            .filter(|m| m.dof == "roll" && m.kind == ModeKind::Designed)
            .map(|m| m.error)
            .fold(0.0, f64::max);
        assert!(roll_shift > 0.1, "{roll_shift}");
        assert!(!a.matches_design && a.stable && a.meets_margin && a.pass);
        assert!(a.failures.is_empty());
    }
}

/// A bound on the shift (`--max-shift`) judges the real loop: 0.1 fails on the roll and
/// pitch modes, naming the criterion; 1 passes.
#[test]
fn max_shift_judges_the_real_loop_only_when_asked() {
    let tight = run(
        "specs/bluerov2_heavy_lag.toml",
        "scenarios/stability/bluerov2_lag_hold.toml",
        Criteria {
            max_shift: Some(0.1),
            ..Criteria::default()
        },
    );
    assert!(!tight.verdict.pass());
    let fl = &tight.controllers[0].analysis;
    assert!(fl.failures.iter().all(|f| f.criterion == Criterion::Shift));
    assert!(fl.failures.iter().any(|f| f.dof.contains("pitch")));
    assert!(fl.failures[0].message.contains("shifted beyond the bound"));
    let loose = run(
        "specs/bluerov2_heavy_lag.toml",
        "scenarios/stability/bluerov2_lag_hold.toml",
        Criteria {
            max_shift: Some(1.0),
            ..Criteria::default()
        },
    );
    assert!(loose.verdict.pass(), "{:?}", loose.verdict.failures);
}

/// Pitch k_p = −0.5: s² + 2s − 0.5 has the root −1 + √1.5 = +0.224745 (by hand). The design
/// loop reproduces it (the implementation is right), and the real loop fails "not stable"
/// on that pitch mode.
#[test]
fn a_destabilized_design_fails_as_not_stable_naming_the_mode() {
    let check = run(
        "specs/bluerov2_heavy_lag.toml",
        "scenarios/stability/bluerov2_lag_destabilized.toml",
        Criteria::default(),
    );
    assert!(!check.verdict.pass());
    for c in &check.controllers {
        let d = c.design_loop.as_ref().unwrap();
        let unstable = d
            .analysis
            .modes
            .iter()
            .find(|m| m.dof == "pitch" && m.re > 0.0)
            .unwrap();
        assert!((unstable.re - (-1.0 + 1.5f64.sqrt())).abs() < 1e-9);
        assert!(c.reproduces_design);
        let f = &c.analysis.failures;
        assert_eq!(f.len(), 1, "{f:?}");
        assert_eq!(f[0].criterion, Criterion::Stable);
        assert_eq!(
            (f[0].dof.as_str(), f[0].mode),
            ("pitch", ModeKind::Designed)
        );
        assert!(f[0].message.contains("not stable"), "{}", f[0].message);
        assert!(!c.analysis.stable && !c.analysis.meets_margin);
    }
}

/// A margin is a separate word: the testbed's slowest controlled mode is the α-UDE filter at
/// −0.4 (FL: heave −0.5), so with --margin 0.45 the α-UDE misses the margin while both stay
/// stable and reproduce the design.
#[test]
fn missing_a_margin_is_not_being_unstable() {
    let check = run(
        "specs/testbed_auv.toml",
        "scenarios/paper.toml",
        Criteria {
            margin: 0.45,
            ..Criteria::default()
        },
    );
    let by = |n: &str| {
        check
            .controllers
            .iter()
            .find(|c| c.analysis.controller == n)
            .unwrap()
    };
    let (fl, ude) = (by("fl"), by("alpha_ude"));
    assert!(fl.analysis.pass && fl.analysis.meets_margin);
    assert!(ude.analysis.stable && !ude.analysis.meets_margin && ude.reproduces_design);
    assert!(ude
        .analysis
        .failures
        .iter()
        .all(|f| f.criterion == Criterion::Margin && f.mode == ModeKind::Filter));
    assert!(ude.analysis.failures[0]
        .message
        .contains("misses the margin"));
    // Disturbance alone, and the poles unmoved by it: the real loop is its own design loop.
    assert!(fl.design_loop.is_none() && ude.design_loop.is_none());
}

/// A loose tolerance does not merge distinct designed roots: the paper's α-UDE has −0.4
/// (filters) and −0.5 (heave) 0.1 apart; at --tol 0.5 they stay separate clusters / modes.
#[test]
fn a_loose_tolerance_never_merges_distinct_roots() {
    let check = run(
        "specs/testbed_auv.toml",
        "scenarios/paper.toml",
        Criteria {
            tol: 0.5,
            ..Criteria::default()
        },
    );
    for c in &check.controllers {
        for k in &c.analysis.clusters {
            let members: Vec<f64> = k
                .members
                .iter()
                .map(|&i| c.analysis.modes[i].designed_re)
                .collect();
            assert!(
                members.iter().all(|&d| (d - k.designed_re).abs() < 1e-12),
                "{members:?}"
            );
            // The rounding bound of a double root stays small and finite whatever the tolerance.
            assert!(k.spread_judged && k.spread_bound < 1e-3, "{k:?}");
        }
    }
}
