//! Saturation margins (`verify::stability::margin`) against a brute-force search on the
//! simulator, for every controller (FL, α-UDE) × controlled DOF (heave, pitch) × sign × kind
//! (constant disturbance, reference step) of `specs/testbed_auv_limited.toml`: bisection on
//! the magnitude, each probe a full closed-loop simulation with the QP allocator (the library
//! calls `fathom simulate` makes), started at the trim, until a thruster sits at its thrust
//! limit. Agreement within 1 %.
//!
//! What a probe "saturates" means follows the margin's definition:
//! - disturbance: the headroom in the last [`SETTLED_WINDOW`] s of the run, extrapolated to
//!   t → ∞ (see [`settled_headroom`]), is below [`AT_LIMIT`];
//! - step: the headroom right after the step (the first logged sample: the initial demand) or
//!   in the settled state is below [`AT_LIMIT`]. An overshooting transient in between is not
//!   part of the definition (`docs/guide/verdicts.md`, "Saturation margins"); the test
//!   measures, and prints, the step at which the *whole* run first touches a limit, and where
//!   that is smaller than the margin it says so (column `transient`) and checks only that
//!   the whole-run step is not larger than the margin (a margin can never be exceeded by a
//!   run that stays inside the limits at the two instants it judges).
//!
//! Runs: 2 × 2 × 2 × 2 = 16 cases on rayon, each a coarse-to-fine bisection bracketed at
//! ±1.5 % around the predicted margin (so ~7 probes per case).

use rayon::prelude::*;
use std::path::{Path, PathBuf};
use verify::allocation::limits_for_model;
use verify::sim::SimLog;
use verify::stability::saturation_margins;
use verify::stability::{ClosedLoop, OperatingPoint};
use verify::VehicleModel;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The testbed with depth and pitch held at `z_ref`, `theta_ref`, a constant disturbance, the
/// main thruster at 12.5 rev/s, QP allocation; started at `initial` (x, z, θ, u, w, q) and
/// with the references from t = 0.
fn scenario(
    duration: f64,
    d_heave: f64,
    d_pitch: f64,
    z_ref: f64,
    theta_ref: f64,
    initial: &[f64],
) -> String {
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
value = {theta_ref:e}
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

/// Headroom (N) of the free thrusters at log sample `i` (limits at that sample's inflow).
fn headroom_at(model: &dyn VehicleModel, log: &SimLog, i: usize) -> f64 {
    let nt = model.n_thrusters();
    let mut va = vec![0.0; nt];
    model.inflow(&log.x[i], &mut va);
    let mut h = f64::INFINITY;
    for k in 1..nt {
        let (lo, hi) = limits_for_model(model, k, va[k]).unwrap();
        h = h.min(hi - log.thrust[i][k]).min(log.thrust[i][k] - lo);
    }
    h
}

/// Length of the window at the end of a run whose headroom is extrapolated, s.
const SETTLED_WINDOW: f64 = 10.0;

/// The settled headroom: the run's last [`SETTLED_WINDOW`] s decay like one exponential (the
/// slowest closed-loop mode, surge at ≈ −0.1 1/s, is all that is left after the designed
/// modes at −0.4 … −2 have died out), h(t) = h∞ + c e^{−λt}; with three equally spaced samples
/// h₀, h₁, h₂ of the window, h∞ = h₂ − (h₂ − h₁)²/((h₂ − h₁) − (h₁ − h₀)) (Aitken's Δ²),
/// used when the differences have one sign and shrink (else the window is already flat to
/// rounding and h₂ is returned). Also the smallest headroom over the window: a thruster that
/// reached its limit (the QP clamps it onto the limit) shows as ≈ 0 there.
fn settled_headroom(model: &dyn VehicleModel, log: &SimLog) -> f64 {
    let n = log.len();
    let dt = log.t[1] - log.t[0];
    let w = (SETTLED_WINDOW / dt).round() as usize;
    let (i0, i1, i2) = (n - 1 - w, n - 1 - w / 2, n - 1);
    let (h0, h1, h2) = (
        headroom_at(model, log, i0),
        headroom_at(model, log, i1),
        headroom_at(model, log, i2),
    );
    let min_window = (i0..n)
        .map(|i| headroom_at(model, log, i))
        .fold(f64::INFINITY, f64::min);
    let (d1, d2) = (h1 - h0, h2 - h1);
    let extrapolated = if d1 * d2 > 0.0 && d2.abs() < d1.abs() {
        h2 - d2 * d2 / (d2 - d1)
    } else {
        h2
    };
    extrapolated.min(min_window)
}

/// A thruster is at its limit when its headroom is below this (N; ≈ 1e-4 of its ≈ 57 N range;
/// the QP clamps a saturated thrust onto the limit, and the steady state's headroom moves by
/// ≈ 0.85 N per N·m of pitch disturbance and 0.5 N per N of heave disturbance, so this is
/// < 0.1 % of every margin here).
const AT_LIMIT: f64 = 5e-3;

/// The magnitude in [lo, hi] at which `saturates` switches, by bisection to `rel` relative;
/// `None` if the bracket does not bracket it (lo saturates, or hi does not).
fn bisect(
    mut lo: f64,
    mut hi: f64,
    rel: f64,
    saturates: &mut dyn FnMut(f64) -> bool,
) -> Result<f64, String> {
    if saturates(lo) {
        return Err(format!("{lo:.5} already saturates"));
    }
    if !saturates(hi) {
        return Err(format!("{hi:.5} does not saturate"));
    }
    while hi - lo > rel * hi {
        let mid = 0.5 * (lo + hi);
        if saturates(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Ok(0.5 * (lo + hi))
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind {
    Disturbance,
    Step,
}

struct Row {
    name: String,
    margin: f64,
    at: String,
    brute: Result<f64, String>,
    whole_run: Option<Result<f64, String>>,
}

/// Bracket half-width around the predicted margin, relative.
const BRACKET: f64 = 0.015;
/// Bisection accuracy, relative.
const BISECT_REL: f64 = 1e-3;

#[test]
fn margins_match_brute_force_simulation() {
    let model = verify::load_model(&root().join("specs/testbed_auv_limited.toml"), None).unwrap();
    let m = model.as_ref();
    let (d_heave, d_pitch, z_ref) = (15.0, 2.0, 5.0);
    let base = parse(&scenario(1.0, d_heave, d_pitch, z_ref, 0.0, &[0.0; 6]));
    let setup = verify::sim::Setup::new(m, &base).unwrap();
    let op = OperatingPoint::at_start(&setup);
    let mut cases = Vec::new();
    for ctrl in ["fl", "alpha_ude"] {
        for dof in ["heave", "pitch"] {
            for kind in [Kind::Disturbance, Kind::Step] {
                for sign in [1.0, -1.0] {
                    cases.push((ctrl, dof, kind, sign));
                }
            }
        }
    }
    let rows: Vec<Row> = cases
        .par_iter()
        .map(|&(ctrl, dof, kind, sign)| {
            let c = base.controllers.iter().find(|c| c.name == ctrl).unwrap();
            let cl = ClosedLoop::new(m, m, &base, c, op.clone()).unwrap();
            let trim = cl.trim().unwrap();
            let margins = saturation_margins(&cl, &base, c).unwrap();
            let dm = margins.dofs.iter().find(|d| d.dof == dof).unwrap();
            let directed = match (kind, sign > 0.0) {
                (Kind::Disturbance, true) => &dm.disturbance_plus,
                (Kind::Disturbance, false) => &dm.disturbance_minus,
                (Kind::Step, true) => &dm.step_plus,
                (Kind::Step, false) => &dm.step_minus,
            };
            let margin = directed.margin.expect("bounded margin");
            let x0 = trim.state[..6].to_vec();
            // One probe: the run, then (headroom right after the start, settled headroom,
            // smallest headroom over the whole run).
            let probe = |mag: f64| -> Option<(f64, f64, f64)> {
                let (mut dh, mut dp, mut zr, mut tr) = (d_heave, d_pitch, z_ref, 0.0);
                match (kind, dof) {
                    (Kind::Disturbance, "heave") => dh += sign * mag,
                    (Kind::Disturbance, _) => dp += sign * mag,
                    (Kind::Step, "heave") => zr += sign * mag,
                    (Kind::Step, _) => tr += sign * mag,
                }
                let sc = parse(&scenario(80.0, dh, dp, zr, tr, &x0));
                let spec = sc.controllers.iter().find(|c| c.name == ctrl).unwrap();
                // clarabel can stop at its iteration limit on a demand the thrusters cannot
                // meet (a saturated run): that probe saturates.
                let log = verify::sim::simulate(m, &sc, spec).ok()?;
                let whole = (0..log.len())
                    .map(|i| headroom_at(m, &log, i))
                    .fold(f64::INFINITY, f64::min);
                Some((headroom_at(m, &log, 0), settled_headroom(m, &log), whole))
            };
            let name = format!(
                "{ctrl} {dof} {} {}",
                if sign > 0.0 { "+" } else { "−" },
                match kind {
                    Kind::Disturbance => "disturbance",
                    Kind::Step => "step",
                }
            );
            let bracket: f64 = std::env::var("MARGIN_BRACKET").ok().and_then(|s| s.parse().ok()).unwrap_or(BRACKET);
            let (lo, hi) = ((1.0 - bracket) * margin, (1.0 + bracket) * margin);
            let brute = bisect(lo, hi, BISECT_REL, &mut |mag| match probe(mag) {
                None => true,
                Some((first, settled, _)) => match kind {
                    Kind::Disturbance => settled < AT_LIMIT,
                    Kind::Step => first < AT_LIMIT || settled < AT_LIMIT,
                },
            });
            let whole_run = (kind == Kind::Step).then(|| {
                bisect(0.0, hi, BISECT_REL, &mut |mag| {
                    mag > 0.0 && probe(mag).is_none_or(|(_, _, w)| w < AT_LIMIT)
                })
            });
            Row {
                name,
                margin,
                at: directed.at.clone().unwrap_or_default(),
                brute,
                whole_run,
            }
        })
        .collect();
    eprintln!("| case | margin | at | brute force | difference | whole run (step) |");
    eprintln!("|---|---|---|---|---|---|");
    let mut failures = Vec::new();
    for r in &rows {
        let (b, diff) = match &r.brute {
            Ok(b) => (format!("{b:.4}"), format!("{:+.3} %", 100.0 * (b - r.margin) / r.margin)),
            Err(e) => (e.clone(), "—".into()),
        };
        let whole = match &r.whole_run {
            None => "—".to_string(),
            Some(Ok(w)) if *w < (1.0 - BRACKET) * r.margin => format!("{w:.4} (transient)"),
            Some(Ok(w)) => format!("{w:.4}"),
            Some(Err(e)) => e.clone(),
        };
        eprintln!(
            "| {} | {:.4} | {} | {b} | {diff} | {whole} |",
            r.name, r.margin, r.at
        );
        match &r.brute {
            Ok(b) if ((b - r.margin) / r.margin).abs() < 0.01 => {}
            _ => failures.push(format!("{}: margin {} vs brute force {:?}", r.name, r.margin, r.brute)),
        }
        if let Some(w) = &r.whole_run {
            match w {
                Ok(w) if *w <= r.margin * (1.0 + 0.01) => {}
                _ => failures.push(format!(
                    "{}: the whole run stays inside the limits beyond the margin {} ({w:?})",
                    r.name, r.margin
                )),
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
