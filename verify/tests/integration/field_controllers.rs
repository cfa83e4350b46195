//! The field's controllers (PID, PD with restoring compensation, nonlinear PID, sliding mode)
//! against hand derivations on a vehicle whose DOFs decouple at rest
//! (`tests/data/decoupled_hover.toml`, whose header derives its linearized rows):
//!
//! - heave 26 δz̈ + 6 δż = δZ, pitch 0.6 δθ̈ + 0.8 δθ̇ + 3.555 δθ = δM (B z_gb = 118.5 × 0.03);
//! - PID gains chosen so that each axis's s (m s² + (d + k_d) s + k + k_p) + k_i is
//!   m (s + 1)(s + 2)(s + 3) (heave: k_d = 156 − 6, k_p = 286, k_i = 156) and
//!   m (s + 1.5)(s + 2.5)(s + 4) (pitch: m s³ + 4.8 s² + 11.85 s + 9, so k_d = 4.8 − 0.8,
//!   k_p = 11.85 − 3.555, k_i = 9);
//! - PD+g cancels the restoring stiffness: m s² + (d + k_d) s + k_p = m (s + 1)(s + 2) and
//!   m (s + 1.5)(s + 2.5); the nonlinear PID cancels d and k: m s³ + k_d s² + k_p s + k_i;
//! - sliding mode: −λ and −k/φ per DOF, and a matched disturbance beyond k·m has no trim
//!   (the reaching condition), so its heave disturbance margin is k·m = 0.5 × 26 = 13 N.

use std::path::{Path, PathBuf};
use verify::control::ModeKind;
use verify::scenario::Scenario;
use verify::sim::Setup;
use verify::stability::{
    analyse, design_model, saturation_margins, ClosedLoop, Criteria, OperatingPoint,
};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

const SCENARIO: &str = r#"
name = "hover_field"
duration = 20.0
step = 0.01
controlled = ["heave", "pitch"]
[[reference.z]]
from = 0.0
value = 2.0
[thrusters]
fixed_speed = { stern = 0.0 }
allocation = "inverse"
[[controller]]
name = "pid"
type = "pid"
gains.heave = { k_p = 286.0, k_i = 156.0, k_d = 150.0 }
gains.pitch = { k_p = 8.295, k_i = 9.0, k_d = 4.0 }
[[controller]]
name = "pidf"
type = "pid"
derivative_filter = 0.05
gains.heave = { k_p = 286.0, k_i = 156.0, k_d = 150.0 }
gains.pitch = { k_p = 8.295, k_i = 9.0, k_d = 4.0 }
[[controller]]
name = "pdg"
type = "pd_restoring"
gains.heave = { k_p = 52.0, k_d = 72.0 }
gains.pitch = { k_p = 2.25, k_d = 1.6 }
[[controller]]
name = "npid"
type = "nonlinear_pid"
gains.heave = { k_p = 286.0, k_i = 156.0, k_d = 156.0 }
gains.pitch = { k_p = 11.85, k_i = 9.0, k_d = 4.8 }
[[controller]]
name = "smc"
type = "sliding_mode"
gains.heave = { lambda = 1.0, k = 0.5, phi = 0.25 }
gains.pitch = { lambda = 1.5, k = 1.0, phi = 0.25 }
"#;

fn load(text: &str) -> (Box<dyn verify::VehicleModel>, Scenario) {
    let model = verify::load_model(&root().join("tests/data/decoupled_hover.toml"), None).unwrap();
    let sc = verify::scenario::parse_str(text, Path::new("hover_field.toml")).unwrap();
    (model, sc)
}

/// The closed loop of controller `name` of `sc` at the scenario's start.
fn closed_loop<'a>(
    model: &'a dyn verify::VehicleModel,
    sc: &Scenario,
    name: &str,
) -> ClosedLoop<'a> {
    let setup = Setup::new(model, sc).unwrap();
    let c = sc.controllers.iter().find(|c| c.name == name).unwrap();
    ClosedLoop::new(model, model, sc, c, OperatingPoint::at_start(&setup)).unwrap()
}

/// The hand-derived poles of controller `name` on DOF `dof` (module doc).
fn by_hand(name: &str, dof: &str) -> Vec<f64> {
    match (name, dof) {
        ("pid" | "npid", "heave") => vec![-1.0, -2.0, -3.0],
        ("pid" | "npid", "pitch") => vec![-1.5, -2.5, -4.0],
        ("pdg", "heave") => vec![-1.0, -2.0],
        ("pdg", "pitch") => vec![-1.5, -2.5],
        ("smc", "heave") => vec![-1.0, -2.0],
        ("smc", "pitch") => vec![-1.5, -4.0],
        _ => unreachable!(),
    }
}

/// Every computed controlled eigenvalue of each law is one of its hand-derived poles (to
/// 1e-9), each hand pole is hit, and the verdict reproduces the design.
#[test]
fn the_closed_loop_poles_are_the_hand_derived_ones() {
    let (model, sc) = load(SCENARIO);
    let setup = Setup::new(model.as_ref(), &sc).unwrap();
    for c in sc.controllers.iter().filter(|c| c.name != "pidf") {
        let at = OperatingPoint::at_start(&setup);
        let cl = ClosedLoop::new(model.as_ref(), model.as_ref(), &sc, c, at).unwrap();
        let a = analyse(&cl, &Criteria::default()).unwrap();
        assert!(a.pass, "{}: {:?}", c.name, a.failures);
        for dof in ["heave", "pitch"] {
            let mut got: Vec<(f64, f64)> = a
                .modes
                .iter()
                .filter(|m| m.kind == ModeKind::Designed && m.dof == dof)
                .map(|m| (m.re, m.im))
                .collect();
            got.sort_by(|x, y| y.0.total_cmp(&x.0));
            let want = by_hand(&c.name, dof);
            assert_eq!(got.len(), want.len(), "{} {dof}: {got:?}", c.name);
            for ((re, im), w) in got.iter().zip(&want) {
                assert!(
                    (re - w).abs() < 1e-9 && im.abs() < 1e-9,
                    "{} {dof}: computed {re}{im:+}i, by hand {w}",
                    c.name
                );
            }
        }
    }
}

/// p(s) at a complex s (coefficients from the highest power), and Σ|c_i||s|^i for scale.
fn eval(p: &[f64], re: f64, im: f64) -> (f64, f64, f64) {
    let (mut a, mut b, mut scale) = (0.0, 0.0, 0.0);
    let r = re.hypot(im);
    for &c in p {
        let (na, nb) = (a * re - b * im + c, a * im + b * re);
        a = na;
        b = nb;
        scale = scale * r + c.abs();
    }
    (a, b, scale)
}

/// Every computed controlled eigenvalue of `dof` is a root of `p` (relative to its scale),
/// and there are as many as `p`'s degree.
fn assert_roots_of(a: &verify::stability::Analysis, dof: &str, p: &[f64]) {
    let roots: Vec<_> = a
        .modes
        .iter()
        .filter(|m| m.kind.is_controlled() && m.dof == dof)
        .collect();
    assert_eq!(roots.len(), p.len() - 1, "{dof}");
    for m in roots {
        let (pr, pi, scale) = eval(p, m.re, m.im);
        assert!(
            pr.hypot(pi) < 1e-11 * scale,
            "{dof}: p({}{:+}i) = {pr}{pi:+}i",
            m.re,
            m.im
        );
    }
}

/// With the derivative filter T_f = 0.05 s every computed controlled eigenvalue of a DOF is a
/// root of that DOF's hand-expanded quartic (m s³ + d s² + k_p' s + k_i)(T_f s + 1) + k_d s²:
/// heave 1.3 s⁴ + 26.3 s³ + 170.3 s² + 293.8 s + 156 (26 × 0.05 = 1.3, 6 × 0.05 + 26 = 26.3,
/// 6 + 286 × 0.05 + 150 = 170.3, 286 + 156 × 0.05 = 293.8), pitch 0.03 s⁴ + 0.64 s³ +
/// 5.3925 s² + 12.3 s + 9 (0.6 × 0.05, 0.8 × 0.05 + 0.6, 0.8 + 11.85 × 0.05 + 4, 11.85 + 9 × 0.05).
#[test]
fn the_filtered_pid_poles_are_roots_of_the_hand_quartic() {
    let (model, sc) = load(SCENARIO);
    let cl = closed_loop(model.as_ref(), &sc, "pidf");
    let a = analyse(&cl, &Criteria::default()).unwrap();
    assert!(a.pass, "{:?}", a.failures);
    for (dof, p) in [
        ("heave", [1.3, 26.3, 170.3, 293.8, 156.0]),
        ("pitch", [0.03, 0.64, 5.3925, 12.3, 9.0]),
    ] {
        assert_roots_of(&a, dof, &p);
    }
}

/// The design model at the trim is the hand linearization of the spec's header (to
/// round-off): M_θ = diag(15, 26, 0.6), D_η = diag(4, 6, 0.8), K_η has the pitch restoring
/// 3.555 and the surge row's (W − B) = −0.8 from the tilted net buoyancy, G_η the same.
#[test]
fn the_design_model_is_the_hand_linearization() {
    let (model, sc) = load(SCENARIO);
    let cl = closed_loop(model.as_ref(), &sc, &sc.controllers[0].name);
    let trim = cl.trim().unwrap();
    let d = design_model(&cl, &trim.state).unwrap();
    let diag = |m: &[f64], i: usize| m[i * 3 + i];
    let close = |a: f64, b: f64| assert!((a - b).abs() < 1e-12 * (1.0 + b.abs()), "{a} vs {b}");
    for (i, (m, dd)) in [(15.0, 4.0), (26.0, 6.0), (0.6, 0.8)]
        .into_iter()
        .enumerate()
    {
        close(diag(&d.m_theta, i), m);
        close(diag(&d.damping, i), dd);
    }
    close(d.stiffness[2 * 3 + 2], 3.555);
    close(d.restoring_stiffness[2 * 3 + 2], 3.555);
    close(d.stiffness[2], -0.8);
    for (i, v) in d.damping.iter().enumerate() {
        if i % 4 != 0 {
            assert_eq!(*v, 0.0, "off-diagonal damping [{i}]");
        }
    }
}

/// A matched heave disturbance beyond the switching gain times the inertia, k m = 13 N, has
/// no trim: the sliding-mode loop's disturbance margin is the reaching condition's bound.
#[test]
fn the_sliding_mode_disturbance_margin_is_the_reaching_bound() {
    let (model, sc) = load(SCENARIO);
    let cl = closed_loop(model.as_ref(), &sc, "smc");
    let m = saturation_margins(&cl).unwrap();
    let heave = m.dofs.iter().find(|d| d.dof == "heave").unwrap();
    for side in [&heave.disturbance_plus, &heave.disturbance_minus] {
        let v = side.margin.unwrap();
        assert!(
            (v - 13.0).abs() < 1e-3,
            "heave disturbance margin {v} N, k m = 13 N"
        );
    }
}

/// Conditional integration: while a thruster cannot deliver the 2 m depth step's demand,
/// the PID's integral is held; without anti-windup it winds up and the depth overshoots
/// further.
#[test]
fn conditional_integration_holds_the_integral_while_saturated() {
    let text = SCENARIO.replace(
        "name = \"pidf\"\ntype = \"pid\"",
        "name = \"pidf\"\ntype = \"pid\"\nanti_windup = false",
    );
    let (model, sc) = load(&text);
    let overshoot = |name: &str| {
        let c = sc.controllers.iter().find(|c| c.name == name).unwrap();
        let log = verify::sim::simulate(model.as_ref(), &sc, c).unwrap();
        let iz = log.state_names.iter().position(|n| n == "z").unwrap();
        let peak = (0..log.len())
            .map(|k| log.x.get(k).unwrap()[iz])
            .fold(f64::MIN, f64::max);
        assert!(
            log.saturated_time.iter().any(|&t| t > 0.5),
            "{name} saturates"
        );
        peak - 2.0
    };
    let (with, without) = (overshoot("pid"), overshoot("pidf"));
    assert!(
        with >= 0.0 && without > with + 0.05,
        "overshoot {with} m with anti-windup, {without} m without"
    );
}

/// Each new table's keys are checked at their position.
#[test]
fn bad_tables_are_located_errors() {
    let cases = [
        ("gains.heave = { k_p = 52.0, k_d = 72.0 }", "gains.heave = { k_p = 52.0, k_i = 1.0, k_d = 72.0 }", "controller[2].gains.heave.k_i", "no integral gain"),
        ("gains.heave = { lambda = 1.0, k = 0.5, phi = 0.25 }", "gains.heave = { lambda = 1.0, k = 0.5, phi = 0.0 }", "controller[4].gains.heave.phi", "must be > 0"),
        ("derivative_filter = 0.05", "derivative_filter = -0.05", "controller[1].derivative_filter", "must be > 0"),
        ("gains.pitch = { k_p = 8.295, k_i = 9.0, k_d = 4.0 }\n[[controller]]\nname = \"pidf\"", "gains.pitch = { k_p = 8.295, k_i = 9.0, k_d = 4.0, k_x = 1.0 }\n[[controller]]\nname = \"pidf\"", "controller[0].k_x", "expected one of `k_p`, `k_i`, `k_d`"),
    ];
    for (from, to, field, msg) in cases {
        assert!(SCENARIO.contains(from), "{from}");
        let text = SCENARIO.replacen(from, to, 1);
        let e = verify::scenario::parse_str(&text, Path::new("f.toml")).unwrap_err();
        assert_eq!(e.field, field, "{e}");
        assert!(e.to_string().contains(msg), "{e}");
        assert!(e.line > 1, "{e}");
    }
}

/// Under each allocation (inverse, pseudo-inverse, QP) every field controller reproduces its
/// designed poles within the loop's design tolerance (the QP's slack bias widens it; for
/// the PID family by the poles of the design model the biased force drives).
#[test]
fn every_allocation_reproduces_the_design() {
    for allocation in ["inverse", "pseudo_inverse", "qp"] {
        let text = SCENARIO.replace(
            "allocation = \"inverse\"",
            &format!("allocation = \"{allocation}\""),
        );
        let (model, sc) = load(&text);
        let setup = Setup::new(model.as_ref(), &sc).unwrap();
        for c in &sc.controllers {
            let at = OperatingPoint::at_start(&setup);
            let cl = ClosedLoop::new(model.as_ref(), model.as_ref(), &sc, c, at).unwrap();
            let crit = Criteria {
                tol: verify::stability::design_tolerance(&cl, 1e-6),
                ..Criteria::default()
            };
            assert!(
                crit.tol < 1e-3,
                "{allocation} {}: tolerance {}",
                c.name,
                crit.tol
            );
            let a = analyse(&cl, &crit).unwrap();
            assert!(a.pass, "{allocation} {}: {:?}", c.name, a.failures);
        }
    }
}

/// The body-frame PID at 0.2 rad pitch: in the body axes q = J⁻¹ δη the vehicle's rows are
/// M_θ J = M = diag(15, 26, 0.6), D_η J = diag(4, 6, 0.8) and K_η J, whose pitch entry is
/// 3.555 cos 0.2 and whose other non-zero entries are in the pitch column (surge and heave
/// follow pitch, nothing feeds back): each closed-loop pole is a root of one axis's
/// s (m s² + (d + k_d) s + k + k_p) + k_i. Surge 15 (s + 0.5)(s + 1)(s + 2) (k_d = 52.5 − 4,
/// k_p = 52.5, k_i = 15), heave 26 (s + 1)(s + 2)(s + 3), pitch 0.6 s³ + 4.8 s² +
/// (3.555 cos 0.2 + 8.295) s + 9.
#[test]
fn the_body_frame_pid_poles_are_the_hand_derived_ones_at_a_pitch_angle() {
    let text = r#"
name = "body_pid"
duration = 10.0
step = 0.01
controlled = ["surge", "heave", "pitch"]
[[reference.z]]
from = 0.0
value = 2.0
[[reference.theta]]
from = 0.0
value = 0.2
[thrusters]
allocation = "inverse"
[[controller]]
name = "pid"
type = "pid"
frame = "body"
gains.surge = { k_p = 52.5, k_i = 15.0, k_d = 48.5 }
gains.heave = { k_p = 286.0, k_i = 156.0, k_d = 150.0 }
gains.pitch = { k_p = 8.295, k_i = 9.0, k_d = 4.0 }
"#;
    let (model, sc) = load(text);
    let cl = closed_loop(model.as_ref(), &sc, &sc.controllers[0].name);
    let a = analyse(&cl, &Criteria::default()).unwrap();
    assert!(a.pass, "{:?}", a.failures);
    let theta = a.state_names.iter().position(|n| n == "theta").unwrap();
    assert!((a.trim.state[theta] - 0.2).abs() < 1e-9);
    let k_pitch = 3.555 * 0.2_f64.cos();
    for (dof, p) in [
        ("surge", [15.0, 52.5, 52.5, 15.0]),
        ("heave", [26.0, 156.0, 286.0, 156.0]),
        ("pitch", [0.6, 4.8, k_pitch + 8.295, 9.0]),
    ] {
        assert_roots_of(&a, dof, &p);
    }
}
