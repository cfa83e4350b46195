//! Anti-windup α-UDE (docs/guide/saturation.md): off is the plain α-UDE bit for bit;
//! without saturation it changes nothing (to the thrust inversion's tolerance), also in the
//! linearization; with the 50 rev/s limits and QP allocation it lowers J_E below FL's.

use crate::common::root;
use std::path::Path;
use verify::control::{AntiWindup, UdeConfig};
use verify::scenario::{parse_str, Scenario};
use verify::sim::SimLog;
use verify::stability::{ClosedLoop, OperatingPoint};
use verify::VehicleModel;

fn model(spec: &str) -> Box<dyn VehicleModel> {
    verify::load_model(&root(spec), None).expect("spec loads")
}

/// `file` with `anti_windup = <aw>` added to (or, with `None`, left off) every α-UDE table.
fn scenario(file: &str, aw: Option<&str>) -> Scenario {
    let text = std::fs::read_to_string(root(file)).expect("scenario reads");
    let text = match aw {
        Some(v) => text.replace(
            "type = \"alpha_ude\"",
            &format!("type = \"alpha_ude\"\nanti_windup = {v}"),
        ),
        None => text,
    };
    parse_str(&text, Path::new(file)).unwrap_or_else(|e| panic!("{e}"))
}

fn run(m: &dyn VehicleModel, sc: &Scenario, name: &str) -> SimLog {
    let c = sc
        .controllers
        .iter()
        .find(|c| c.name == name)
        .expect("controller");
    verify::sim::simulate(m, sc, c).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn the_key_is_parsed_and_checked() {
    let sc = scenario("scenarios/paper_qp_anti_windup.toml", None);
    let aw: Vec<AntiWindup> = sc
        .controllers
        .iter()
        .filter_map(|c| c.config_as::<UdeConfig>().map(|u| u.anti_windup))
        .collect();
    assert_eq!(
        aw,
        [
            AntiWindup::Off,
            AntiWindup::AchievedForce,
            AntiWindup::Conditional
        ]
    );
    let base = "duration = 10.0\nstep = 0.01\ncontrolled = [\"heave\", \"pitch\"]\n\
                [[controller]]\ntype = \"alpha_ude\"\n";
    let tail = "gains.heave = { k_p = 1.0, k_d = 2.5 }\ngains.pitch = { k_p = 1.0, k_d = 2.0 }\n\
                filter.heave = { tau_d = 2.5, alpha = 0.9 }\nfilter.pitch = { tau_d = 2.5, alpha = 0.85 }\n";
    for (extra, line) in [
        ("anti_windup = \"sometimes\"\n", 6),
        ("anti_windup = 1\n", 6),
        (
            "acceleration = \"filtered\"\ntau_f = 0.05\nanti_windup = true\n",
            8,
        ),
    ] {
        let e = parse_str(&format!("{base}{extra}{tail}"), Path::new("b.toml"))
            .err()
            .unwrap_or_else(|| panic!("accepted {extra}"));
        assert_eq!(
            (e.field.as_str(), e.line),
            ("controller[0].anti_windup", line),
            "{e}"
        );
    }
}

/// `anti_windup = false` is the plain α-UDE (without anti-windup): every logged number identical.
#[test]
fn off_is_the_plain_alpha_ude_bit_for_bit() {
    let m = model("specs/testbed_auv_limited.toml");
    let a = run(
        m.as_ref(),
        &scenario("scenarios/paper_qp.toml", None),
        "alpha_ude",
    );
    let b = run(
        m.as_ref(),
        &scenario("scenarios/paper_qp.toml", Some("false")),
        "alpha_ude",
    );
    assert_eq!(a.x, b.x);
    assert_eq!(a.thrust, b.thrust);
    assert_eq!(a.d_hat, b.d_hat);
}

/// Without saturation (the unlimited testbed, inverse allocation) the achieved force is the
/// demanded one up to the thrust inversion's tolerance, so δ ≈ 0 and the runs agree to
/// round-off (not bit for bit: δ is a difference of two thrusts equal only to the Newton
/// tolerance of the inversion). Conditional integration never triggers.
#[test]
fn without_saturation_on_equals_off() {
    let m = model("specs/testbed_auv.toml");
    let off = run(
        m.as_ref(),
        &scenario("scenarios/paper.toml", None),
        "alpha_ude",
    );
    for aw in ["true", "\"conditional\""] {
        let on = run(
            m.as_ref(),
            &scenario("scenarios/paper.toml", Some(aw)),
            "alpha_ude",
        );
        let mut worst: f64 = 0.0;
        for (xa, xb) in off.x.iter().zip(&on.x) {
            for (a, b) in xa.iter().zip(xb) {
                worst = worst.max((a - b).abs());
            }
        }
        assert!(worst < 1e-9, "{aw}: max state difference {worst:e}");
        let (ma, mb) = (
            verify::metrics::compute(&off),
            verify::metrics::compute(&on),
        );
        assert!(
            (ma.j_e - mb.j_e).abs() < 1e-8 * ma.j_e,
            "{aw}: J_E {} vs {}",
            ma.j_e,
            mb.j_e
        );
    }
}

/// With the 50 rev/s limits the estimator no longer reads the missing thrust as a
/// disturbance: J_E drops below FL's and the pitch error still vanishes. The thresholds are
/// the requirement (J_E below FL's) and the paper's claim (zero steady pitch error), not fitted.
#[test]
fn with_saturation_anti_windup_beats_fl_and_keeps_zero_pitch_error() {
    let m = model("specs/testbed_auv_limited.toml");
    let sc = scenario("scenarios/paper_qp_anti_windup.toml", None);
    let j = |name: &str| {
        let log = run(m.as_ref(), &sc, name);
        let theta_end = log.x.last().unwrap()[2];
        (verify::metrics::compute(&log).j_e, theta_end)
    };
    let (fl, _) = j("fl");
    let (ude, _) = j("alpha_ude");
    assert!(ude > fl, "the paper's α-UDE winds up: {ude} vs FL {fl}");
    for name in ["alpha_ude_aw", "alpha_ude_ci"] {
        let (je, theta) = j(name);
        assert!(je < fl, "{name}: J_E {je} vs FL {fl}");
        assert!(theta.abs() < 1e-3, "{name}: θ(120 s) = {theta}");
    }
}

/// At an unsaturated trim the achieved force equals the demanded one identically in a
/// neighbourhood, so the exact Jacobian of the loop with anti-windup equals the one without.
#[test]
fn linearization_at_an_unsaturated_trim_is_unchanged() {
    let m = model("specs/testbed_auv.toml");
    let jac = |aw: Option<&str>| {
        let sc = scenario("scenarios/paper.toml", aw);
        let c = sc
            .controllers
            .iter()
            .find(|c| c.name == "alpha_ude")
            .unwrap();
        let setup = verify::sim::Setup::new(m.as_ref(), &sc).unwrap();
        let op = OperatingPoint::at_start(&setup);
        let cl = ClosedLoop::new(m.as_ref(), m.as_ref(), &sc, c, op).unwrap();
        let trim = cl.trim().unwrap_or_else(|e| panic!("{e}"));
        let mut warm = cl.initial_warm();
        cl.jacobian(&trim.state, &mut warm).unwrap().1
    };
    let off = jac(None);
    for aw in ["true", "\"conditional\""] {
        let on = jac(Some(aw));
        let scale = off.iter().fold(1.0_f64, |a, v| a.max(v.abs()));
        let diff = (&on - &off).iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        assert!(diff <= 1e-9 * scale, "{aw}: max |ΔA| = {diff:e}");
    }
}
