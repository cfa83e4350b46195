//! Saturation margins (`verify::stability::margin`) against a brute-force search on the
//! simulator, for every controller (FL, α-UDE) × controlled DOF (heave, pitch) × sign × kind
//! (constant disturbance, reference step) of `specs/testbed_auv_limited.toml`: bisection on
//! the magnitude, each probe a full closed-loop simulation with the QP allocator (the library
//! calls `fathom simulate` makes), started at the trim, until a thruster sits at its thrust
//! limit. Agreement within 0.2 % ([`AGREE`]) in all 16 cases; the table is printed
//! (`--nocapture`) and copied in `docs/guide/verdicts.md` ("Saturation margins").
//!
//! What a probe "saturates" means follows the margin's definition:
//! - disturbance: the settled headroom ([`settled_headroom`], runs of [`SETTLE_RUN`] s; for
//!   the α-UDE the extra disturbance rises smoothly, [`RAMP_RUN`]) is below [`AT_LIMIT`];
//! - step (taken at t = [`WARM_UP`]): the headroom right after the step (the initial demand)
//!   or in the settled state is below [`AT_LIMIT`]. An overshooting transient in between is
//!   deliberately not part of the definition (`docs/guide/verdicts.md`); the test also
//!   searches the whole run and reports, as "transient: not covered", the step at which a
//!   limit is first touched when that is below the margin (FL and α-UDE pitch −step).
//!
//! 16 cases on rayon, each a bisection bracketed at ±1.5 % around the predicted margin.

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

/// The testbed with depth and pitch held at `z0`, `theta0` until `t_step`, then at `z_ref`,
/// `theta_ref`, a constant disturbance, the main thruster at 12.5 rev/s, QP allocation;
/// started at `initial` (x, z, θ, u, w, q). The disturbance is `d + ramp·cos(ω t + π)`:
/// constant for ramp = 0, else a smooth rise by 2·ramp over t ∈ [0, π/ω].
#[allow(clippy::too_many_arguments)] // one test scenario's knobs, each named at the call
fn scenario(
    duration: f64,
    d_heave: f64,
    d_pitch: f64,
    (z0, z_ref): (f64, f64),
    (theta0, theta_ref): (f64, f64),
    t_step: f64,
    (ramp_heave, ramp_pitch, omega): (f64, f64, f64),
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
value = {z0:e}
[[reference.z]]
from = {t_step:e}
value = {z_ref:e}
[[reference.theta]]
from = 0.0
value = {theta0:e}
[[reference.theta]]
from = {t_step:e}
value = {theta_ref:e}
[disturbance.heave]
constant = {d_heave:e}
amplitude = {ramp_heave:e}
omega = {omega:e}
phase = 3.141592653589793
[disturbance.pitch]
constant = {d_pitch:e}
amplitude = {ramp_pitch:e}
omega = {omega:e}
phase = 3.141592653589793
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
    /// Steps: the step at which the whole run first touches a limit, if that is below the
    /// bracket (an overshooting transient); `None` when the run stays inside the limits up to
    /// the bracket's lower end.
    transient: Option<Result<f64, String>>,
}

/// Bracket half-width around the predicted margin, relative.
const BRACKET: f64 = 0.015;
/// Bisection accuracy, relative.
const BISECT_REL: f64 = 1e-3;
/// Agreement asked of the margin and the brute force, relative: the brute force reports the
/// middle of its last bracket (±0.05 % at [`BISECT_REL`]), and its "at the limit" is a
/// headroom below [`AT_LIMIT`] (< 0.1 % of these margins). Every case agrees within 0.05 %
/// (the table in `docs/guide/verdicts.md`); until the margin search went on past a failed
/// cold trim, two cases ended `no trim` 0.6–0.7 % short and this was 1 %.
const AGREE: f64 = 2e-3;
/// Length of a probe run that must settle, s. The surge mode is slow (−0.1 1/s at the trim,
/// slower far from it): FL with 25 N·m more nose-down moment reverses the surge speed from
/// +0.43 to −0.40 m/s, and after 50 s the aft thruster is still 3.9 N short of its final
/// thrust (−18.6 against −22.67 N, reached by ≈ 150 s) — so 50 s runs wrongly found that case
/// saturated 1.5 % below its margin.
const SETTLE_RUN: f64 = 150.0;
/// Length of the α-UDE's disturbance-ramp runs, s. The simulator starts the α-UDE's
/// estimator at zero, not at its trim value; with the whole extra disturbance applied at
/// t = 0 the estimator's catch-up overshoots the steady thrust, the QP saturates and the
/// estimator winds up (no anti-windup in this scenario), so a run whose steady state is 1.5 %
/// inside the limits still ended saturated (α-UDE heave − and pitch + disturbance). The
/// margin is about the steady state, so the brute force raises the α-UDE's extra
/// disturbance smoothly (half a cosine over the run) and reads the headroom at its end.
const RAMP_RUN: f64 = 200.0;
/// Steps are taken at t = WARM_UP s, after the run has settled at the trim: the simulator
/// starts a law's own states (the α-UDE's estimator) at zero, not at the trim's values, and
/// the margin's initial demand is the control step at the loop's trim, estimator included.
const WARM_UP: f64 = 40.0;

/// The first log sample at or after the step.
fn step_index(log: &SimLog) -> usize {
    log.t.iter().position(|&t| t >= WARM_UP - 1e-9).unwrap_or(0)
}
/// Length of a run searched whole for an overshooting transient, s.
const TRANSIENT_RUN: f64 = 25.0;

#[test]
fn margins_match_brute_force_simulation() {
    let model = verify::load_model(&root().join("specs/testbed_auv_limited.toml"), None).unwrap();
    let m = model.as_ref();
    let (d_heave, d_pitch, z_ref) = (15.0, 2.0, 5.0);
    let base = parse(&scenario(
        1.0,
        d_heave,
        d_pitch,
        (z_ref, z_ref),
        (0.0, 0.0),
        0.5,
        (0.0, 0.0, 0.0),
        &[0.0; 6],
    ));
    let setup = verify::sim::Setup::new(m, &base).unwrap();
    let op = OperatingPoint::at_start(&setup);
    // The margins and the trim of each controller (computed once).
    let ctrls: Vec<_> = ["fl", "alpha_ude"]
        .par_iter()
        .map(|&ctrl| {
            let c = base.controllers.iter().find(|c| c.name == ctrl).unwrap();
            let cl = ClosedLoop::new(m, m, &base, c, op.clone()).unwrap();
            let trim = cl.trim().unwrap();
            (
                ctrl,
                saturation_margins(&cl).unwrap(),
                trim.state[..6].to_vec(),
            )
        })
        .collect();
    let mut cases = Vec::new();
    for (ci, _) in ctrls.iter().enumerate() {
        for dof in ["heave", "pitch"] {
            for kind in [Kind::Disturbance, Kind::Step] {
                for sign in [1.0, -1.0] {
                    cases.push((ci, dof, kind, sign));
                }
            }
        }
    }
    let rows: Vec<Row> = cases
        .par_iter()
        .map(|&(ci, dof, kind, sign)| {
            let (ctrl, margins, x0) = &ctrls[ci];
            let dm = margins.dofs.iter().find(|d| d.dof == dof).unwrap();
            let directed = match (kind, sign > 0.0) {
                (Kind::Disturbance, true) => &dm.disturbance_plus,
                (Kind::Disturbance, false) => &dm.disturbance_minus,
                (Kind::Step, true) => &dm.step_plus,
                (Kind::Step, false) => &dm.step_minus,
            };
            let margin = directed.margin.expect("bounded margin");
            // One run of `duration` s from the trim with the extra disturbance or the step.
            let run = |mag: f64, duration: f64| -> Option<SimLog> {
                let (mut dh, mut dp, mut zr, mut tr) = (d_heave, d_pitch, z_ref, 0.0);
                let t_step = if kind == Kind::Step { WARM_UP } else { 1.0 };
                // The α-UDE's disturbance rises smoothly (module doc); FL's steps at t = 0.
                let ramp = kind == Kind::Disturbance && *ctrl == "alpha_ude";
                let (mut rh, mut rp) = (0.0, 0.0);
                match (kind, dof) {
                    (Kind::Disturbance, "heave") if ramp => {
                        (dh, rh) = (dh + 0.5 * sign * mag, 0.5 * sign * mag)
                    }
                    (Kind::Disturbance, _) if ramp => {
                        (dp, rp) = (dp + 0.5 * sign * mag, 0.5 * sign * mag)
                    }
                    (Kind::Disturbance, "heave") => dh += sign * mag,
                    (Kind::Disturbance, _) => dp += sign * mag,
                    (Kind::Step, "heave") => zr += sign * mag,
                    (Kind::Step, _) => tr += sign * mag,
                }
                let sc = parse(&scenario(
                    t_step + duration,
                    dh,
                    dp,
                    (z_ref, zr),
                    (0.0, tr),
                    t_step,
                    (
                        rh,
                        rp,
                        if ramp {
                            std::f64::consts::PI / (t_step + duration)
                        } else {
                            0.0
                        },
                    ),
                    x0,
                ));
                let spec = sc.controllers.iter().find(|c| &c.name == ctrl).unwrap();
                // clarabel can stop at its iteration limit on a demand the thrusters cannot
                // meet (a saturated run): `None`, which saturates.
                verify::sim::simulate(m, &sc, spec).ok()
            };
            let name = format!(
                "{ctrl} {dof} {} {}",
                if sign > 0.0 { "+" } else { "−" },
                match kind {
                    Kind::Disturbance => "disturbance",
                    Kind::Step => "step",
                }
            );
            let (lo, hi) = ((1.0 - BRACKET) * margin, (1.0 + BRACKET) * margin);
            let brute = bisect(lo, hi, BISECT_REL, &mut |mag| {
                // A step's initial demand first (two control steps suffice), then the
                // settled state.
                if kind == Kind::Step {
                    match run(mag, 0.02) {
                        Some(log) if headroom_at(m, &log, step_index(&log)) >= AT_LIMIT => {}
                        _ => return true,
                    }
                }
                if kind == Kind::Disturbance && *ctrl == "alpha_ude" {
                    // At the end of the ramp, where the disturbance peaks (d' = 0).
                    return run(mag, RAMP_RUN)
                        .is_none_or(|log| headroom_at(m, &log, log.len() - 1) < AT_LIMIT);
                }
                run(mag, SETTLE_RUN).is_none_or(|log| settled_headroom(m, &log) < AT_LIMIT)
            });
            // The whole run of a step, transient included: does it touch a limit below the
            // bracket? If so, where (to 1 %).
            let transient = (kind == Kind::Step)
                .then(|| {
                    let touches = |mag: f64| {
                        run(mag, TRANSIENT_RUN).is_none_or(|log| {
                            (step_index(&log)..log.len())
                                .map(|i| headroom_at(m, &log, i))
                                .fold(f64::INFINITY, f64::min)
                                < AT_LIMIT
                        })
                    };
                    touches(lo).then(|| bisect(0.0, lo, 1e-2, &mut |mag| mag > 0.0 && touches(mag)))
                })
                .flatten();
            Row {
                name,
                margin,
                at: directed.at.clone().unwrap_or_default(),
                brute,
                transient,
            }
        })
        .collect();
    eprintln!(
        "| case | margin | limited at | brute force | difference | whole run touches a limit at |"
    );
    eprintln!("|---|---|---|---|---|---|");
    let mut failures = Vec::new();
    for r in &rows {
        let (b, diff) = match &r.brute {
            Ok(b) => (
                format!("{b:.4}"),
                format!("{:+.3} %", 100.0 * (b - r.margin) / r.margin),
            ),
            Err(e) => (e.clone(), "—".into()),
        };
        let whole = match &r.transient {
            None if r.name.ends_with("step") => {
                format!("≥ {:.4} (no overshoot)", (1.0 - BRACKET) * r.margin)
            }
            None => "—".to_string(),
            Some(Ok(w)) => format!("{w:.4} (transient: not covered)"),
            Some(Err(e)) => e.clone(),
        };
        eprintln!(
            "| {} | {:.4} | {} | {b} | {diff} | {whole} |",
            r.name, r.margin, r.at
        );
        match &r.brute {
            Ok(b) if ((b - r.margin) / r.margin).abs() < AGREE => {}
            _ => failures.push(format!(
                "{}: margin {} vs brute force {:?}",
                r.name, r.margin, r.brute
            )),
        }
        if let Some(Err(e)) = &r.transient {
            failures.push(format!("{}: transient search {e}", r.name));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// A margin found past the point where the cold trim fails (`verify::stability::margin`,
/// "Where the trim fails"). On the getting-started hover ROV under FL, the steady state under
/// a growing nose-down pitch disturbance leaves the cold Newton's reach at ≈ 6.08 N·m (the
/// search used to stop there, `no trim`); continued from the trims it holds, it ends where
/// `fore` reaches its limit. Checked here by bisection on 200 s simulations of the shipped
/// scenario with the disturbance added (started at rest, as `fathom simulate` runs it):
/// below the margin the run settles inside the limits, above it `fore` saturates. (Larger
/// disturbances have another steady state, with less thrust, which a cold start can find and
/// the simulation from this trim does not reach: at 7 and 8 N·m the same runs settle
/// with `fore` at 21 and 13 N.)
#[test]
fn a_margin_past_the_cold_trims_reach_is_the_simulations() {
    let model = verify::load_model(
        &root().join("examples/getting-started/hover_rov.toml"),
        None,
    )
    .unwrap();
    let m = model.as_ref();
    let text = std::fs::read_to_string(root().join("scenarios/stability/hover_natural_gains.toml"))
        .unwrap();
    let base = parse(&text);
    let setup = verify::sim::Setup::new(m, &base).unwrap();
    let op = OperatingPoint::at_start(&setup);
    let c = base.controllers.iter().find(|c| c.name == "fl").unwrap();
    let cl = ClosedLoop::new(m, m, &base, c, op).unwrap();
    let margins = saturation_margins(&cl).unwrap();
    let pitch = margins.dofs.iter().find(|d| d.dof == "pitch").unwrap();
    let d = &pitch.disturbance_minus;
    assert_eq!(
        (d.thruster.as_deref(), d.at.as_deref()),
        (Some("fore"), Some("steady")),
        "{d:?}"
    );
    let margin = d.margin.unwrap();
    assert!(margin > 6.1, "{margin} is not past the cold trim's reach");
    let saturates = |mag: f64| {
        let probe = text.replace("duration = 30.0", "duration = 200.0").replace(
            "[thrusters]",
            &format!("[disturbance.pitch]\nconstant = {:e}\n\n[thrusters]", -mag),
        );
        let sc = parse(&probe);
        let spec = sc.controllers.iter().find(|c| c.name == "fl").unwrap();
        verify::sim::simulate(m, &sc, spec).map_or(true, |log| settled_headroom(m, &log) < AT_LIMIT)
    };
    let brute = bisect(
        (1.0 - BRACKET) * margin,
        (1.0 + BRACKET) * margin,
        BISECT_REL,
        &mut |mag| saturates(mag),
    )
    .unwrap();
    eprintln!("hover FL pitch − disturbance: margin {margin:.4} N·m, brute force {brute:.4}");
    assert!(
        ((brute - margin) / margin).abs() < AGREE,
        "margin {margin}, brute force {brute}"
    );
}
