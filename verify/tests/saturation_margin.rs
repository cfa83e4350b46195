//! Saturation margins (`verify::stability::margin`) against a brute-force search on the
//! simulator: bisection on the disturbance (or reference step) magnitude, each probe a full
//! closed-loop simulation with the QP allocator (the library calls `fathom simulate` makes),
//! until a thruster sits at its thrust limit. Agreement within 1 %.

use std::path::{Path, PathBuf};
use verify::allocation::limits_for_model;
use verify::sim::SimLog;
use verify::stability::saturation_margins;
use verify::stability::{ClosedLoop, OperatingPoint};
use verify::VehicleModel;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The testbed with depth and pitch held at z = 5 m, θ = 0, a constant disturbance, the main
/// thruster at 12.5 rev/s, QP allocation; started at `initial` (x, z, θ, u, w, q) and with the
/// depth reference `z_ref` from t = 0.
fn scenario(duration: f64, d_heave: f64, d_pitch: f64, z_ref: f64, initial: &[f64]) -> String {
    format!(
        r#"
name = "margin_probe"
duration = {duration}
step = 0.01
controlled = ["heave", "pitch"]
uncontrolled = "constrained"
[initial]
x = {:e}
z = {:e}
theta = {:e}
u = {:e}
w = {:e}
q = {:e}
[[reference.z]]
from = 0.0
value = {z_ref:e}
[[reference.theta]]
from = 0.0
value = 0.0
[disturbance.heave]
constant = {d_heave:e}
[disturbance.pitch]
constant = {d_pitch:e}
[thrusters]
fixed_speed = {{ p = 12.5 }}
allocation = "qp"
[[controller]]
name = "fl"
type = "fl"
gains.heave = {{ k_p = 1.0, k_d = 2.5 }}
gains.pitch = {{ k_p = 1.0, k_d = 2.0 }}
[[controller]]
name = "alpha_ude"
type = "alpha_ude"
acceleration = "exact"
gains.heave = {{ k_p = 1.0, k_d = 2.5 }}
gains.pitch = {{ k_p = 1.0, k_d = 2.0 }}
filter.heave = {{ tau_d = 2.5, alpha = 0.9 }}
filter.pitch = {{ tau_d = 2.5, alpha = 0.85 }}
"#,
        initial[0], initial[1], initial[2], initial[3], initial[4], initial[5]
    )
}

fn parse(text: &str) -> verify::scenario::Scenario {
    verify::scenario::parse_str(text, Path::new("margin_probe.toml")).expect("scenario")
}

/// Smallest headroom (N) of the free thrusters over the samples `from..` of a run (limits at
/// each sample's inflow).
fn min_headroom(model: &dyn VehicleModel, log: &SimLog, from: usize) -> f64 {
    let nt = model.n_thrusters();
    let mut va = vec![0.0; nt];
    let mut h = f64::INFINITY;
    for i in from..log.len() {
        model.inflow(&log.x[i], &mut va);
        for k in 1..nt {
            let (lo, hi) = limits_for_model(model, k, va[k]).unwrap();
            h = h.min(hi - log.thrust[i][k]).min(log.thrust[i][k] - lo);
        }
    }
    h
}

/// The magnitude in [lo, hi] at which `saturates` switches, by bisection to 2e-3 relative.
fn bisect(mut lo: f64, mut hi: f64, saturates: &mut dyn FnMut(f64) -> bool) -> f64 {
    assert!(!saturates(lo), "the lower bracket {lo} already saturates");
    assert!(saturates(hi), "the upper bracket {hi} does not saturate");
    while hi - lo > 2e-3 * hi {
        let mid = 0.5 * (lo + hi);
        if saturates(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

/// A thruster is at its limit when its headroom is below 1e-4 of its range (the QP clamps a
/// saturated thrust onto the limit; ~57 N range here).
const AT_LIMIT: f64 = 5e-3;

#[test]
fn margins_match_brute_force_simulation() {
    let model = verify::load_model(&root().join("specs/testbed_auv_limited.toml"), None).unwrap();
    let m = model.as_ref();
    let (d_heave, d_pitch) = (15.0, 2.0);
    let base = parse(&scenario(1.0, d_heave, d_pitch, 5.0, &[0.0; 6]));
    let setup = verify::sim::Setup::new(m, &base).unwrap();
    let op = OperatingPoint::at_start(&setup);
    for (ctrl, dof, sign, step) in [
        ("alpha_ude", "heave", 1.0, false),
        ("fl", "heave", 1.0, true),
    ] {
        let c = base.controllers.iter().find(|c| c.name == ctrl).unwrap();
        let cl = ClosedLoop::new(m, m, &base, c, op.clone()).unwrap();
        let trim = cl.trim().unwrap();
        let margins = saturation_margins(&cl, &base, c).unwrap();
        let dm = margins.dofs.iter().find(|d| d.dof == dof).unwrap();
        let directed = match (step, sign > 0.0) {
            (false, true) => &dm.disturbance_plus,
            (false, false) => &dm.disturbance_minus,
            (true, true) => &dm.step_plus,
            (true, false) => &dm.step_minus,
        };
        let margin = directed.margin.expect("bounded margin");
        let x0 = &trim.state[..6];
        let mut saturates = |mag: f64| -> bool {
            let text = if step {
                // The depth reference steps by `mag` at t = 0 from the trim; the demand peaks
                // right after the step, so the whole (short) run is searched.
                scenario(15.0, d_heave, d_pitch, 5.0 + sign * mag, x0)
            } else if dof == "heave" {
                scenario(40.0, d_heave + sign * mag, d_pitch, 5.0, x0)
            } else {
                scenario(60.0, d_heave, d_pitch + sign * mag, 5.0, x0)
            };
            let sc = parse(&text);
            let spec = sc.controllers.iter().find(|c| c.name == ctrl).unwrap();
            // clarabel can stop at its iteration limit on a demand the thrusters cannot meet
            // (a saturated run): that probe saturates.
            let Ok(log) = verify::sim::simulate(m, &sc, spec) else {
                return true;
            };
            // The steady state (the last 5 s) for a disturbance, the whole run for a step.
            let from = if step { 0 } else { log.len() - 500 };
            min_headroom(m, &log, from) < AT_LIMIT
        };
        let brute = bisect(0.9 * margin, 1.1 * margin, &mut saturates);
        let rel = (brute - margin).abs() / margin;
        eprintln!(
            "{ctrl} {dof} {} {}: margin {margin:.5}, brute force {brute:.5} ({:.3} %)",
            if sign > 0.0 { "+" } else { "−" },
            if step { "step" } else { "disturbance" },
            100.0 * rel
        );
        assert!(
            rel < 0.01,
            "{ctrl} {dof}: margin {margin} vs brute force {brute}"
        );
    }
}
