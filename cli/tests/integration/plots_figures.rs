//! `verify::plots`: the paper's figures and the pole map from synthetic logs with known
//! content, checked as SVG text (labels, axis texts, decimation, depth-down axis) and for
//! clean errors on bad input.

use std::f64::consts::PI;
use std::path::PathBuf;

use fathom_cli::plots::{paper_figures, pole_map, PlotError};
use verify::sim::{Rows, SimLog};

const DT: f64 = 0.01;
const DURATION: f64 = 120.0;

/// Eq. 27 depth reference, m.
fn z_ref(t: f64) -> f64 {
    if t < 40.0 {
        5.0
    } else if t < 80.0 {
        2.0
    } else {
        1.0
    }
}

/// Step response of ÿ + k_d ẏ + k_p y = k_p r with k_p = 1, k_d = 2.5 (poles −0.5, −2) from
/// rest at y0 towards r: y = r + (y0 − r)(4/3 e^{−t/2} − 1/3 e^{−2t}), and its derivative.
fn step(y0: f64, r: f64, t: f64) -> (f64, f64) {
    let e1 = (-0.5 * t).exp();
    let e2 = (-2.0 * t).exp();
    (
        r + (y0 - r) * (4.0 / 3.0 * e1 - 1.0 / 3.0 * e2),
        (y0 - r) * (-2.0 / 3.0 * e1 + 2.0 / 3.0 * e2),
    )
}

/// Depth along the piecewise reference, each segment a step response from the previous
/// segment's end (velocity jumps ignored: synthetic data).
fn depth(t: f64) -> (f64, f64) {
    let (z40, _) = step(0.0, 5.0, 40.0);
    let (z80, _) = step(z40, 2.0, 40.0);
    if t < 40.0 {
        step(0.0, 5.0, t)
    } else if t < 80.0 {
        step(z40, 2.0, t - 40.0)
    } else {
        step(z80, 1.0, t - 80.0)
    }
}

/// A synthetic FL (`estimating = false`) or α-UDE run with the paper's layout: states
/// x z theta u w q, DOFs surge heave pitch (heave, pitch controlled), thrusters main (fixed
/// 12.5 rev/s), vf, va.
fn synthetic(controller: &str, estimating: bool, pitch_offset_deg: f64) -> SimLog {
    let n = (DURATION / DT).round() as usize + 1;
    let mut log = SimLog {
        controller: controller.into(),
        state_names: ["x", "z", "theta", "u", "w", "q"]
            .map(String::from)
            .to_vec(),
        dof_names: ["surge", "heave", "pitch"].map(String::from).to_vec(),
        controlled: ["heave", "pitch"].map(String::from).to_vec(),
        thruster_names: ["main", "vf", "va"].map(String::from).to_vec(),
        ..SimLog::default()
    };
    for k in 0..n {
        let t = k as f64 * DT;
        let (z, w) = depth(t);
        let th = pitch_offset_deg.to_radians() * (1.0 - (-0.5 * t).exp());
        let q = pitch_offset_deg.to_radians() * 0.5 * (-0.5 * t).exp();
        let u = 0.5 * (1.0 - (-0.2 * t).exp());
        let x = 0.5 * (t - 5.0 * (1.0 - (-0.2 * t).exp()));
        let d_z = 5.0 + 10.0 * (0.2 * t).cos();
        let d_true = vec![0.0, d_z, 2.0];
        let lag = 1.0 - (-t / 2.5).exp();
        let d_hat = if estimating {
            vec![0.0, d_z * lag, 2.0 * lag]
        } else {
            vec![0.0; 3]
        };
        let tau_z = 40.0 * (z_ref(t) - z) - 30.0 * w;
        let tau_m = -10.0 * th;
        let t_vf = 0.5 * tau_z + tau_m / (2.0 * 0.585);
        let t_va = 0.5 * tau_z - tau_m / (2.0 * 0.585);
        let n_of = |thr: f64| thr.signum() * (thr.abs() / 0.5).sqrt();
        log.t.push(t);
        log.x.push(vec![x, z, th, u, w, q]);
        log.reference.push(vec![0.0, z_ref(t), 0.0]);
        log.tau.push(vec![20.0, tau_z, tau_m]);
        log.thrust.push(vec![20.0, t_vf, t_va]);
        log.speed.push(vec![12.5, n_of(t_vf), n_of(t_va)]);
        log.torque.push(vec![1.0, 0.1 * t_vf, 0.1 * t_va]);
        log.d_hat.push(d_hat.clone());
        log.d_hat_acc.push(d_hat);
        log.d_true.push(d_true);
    }
    log
}

/// A fresh output directory under the system temp dir (`FATHOM_PLOTS_DIR` overrides the
/// parent, to keep the figures for inspection).
fn out_dir(name: &str) -> PathBuf {
    let parent =
        std::env::var_os("FATHOM_PLOTS_DIR").map_or_else(std::env::temp_dir, PathBuf::from);
    let dir = parent.join(format!("fathom-plots-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn read(path: &PathBuf) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The `points` attribute of every `<polyline>` as (x, y) pixel pairs.
fn polylines(svg: &str) -> Vec<Vec<(f64, f64)>> {
    svg.split("<polyline")
        .skip(1)
        .filter_map(|s| {
            let start = s.find("points=\"")? + 8;
            let end = start + s[start..].find('"')?;
            Some(
                s[start..end]
                    .split_whitespace()
                    .filter_map(|p| {
                        let (a, b) = p.split_once(',')?;
                        Some((a.parse().ok()?, b.parse().ok()?))
                    })
                    .collect(),
            )
        })
        .collect()
}

#[test]
fn all_paper_figures_with_labels_and_units() {
    let fl = synthetic("fl", false, 3.0);
    let ude = synthetic("alpha_ude", true, 0.5);
    let dir = out_dir("all");
    let files = paper_figures(&[&fl, &ude], &dir).expect("figures");
    let names: Vec<String> = files
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        names,
        [
            "fig4a_trajectory.svg",
            "fig4b_depth_pitch.svg",
            "fig5_velocities.svg",
            "fig6_forces.svg",
            "fig7_disturbance.svg"
        ]
    );
    let expect: [(&str, &[&str]); 5] = [
        ("fig4a", &["FL", "α-UDE", "x (m)", "depth z (m, down)"]),
        (
            "fig4b",
            &[
                "FL",
                "α-UDE",
                "reference",
                "t (s)",
                "z (m)",
                "θ (deg)",
                "Depth z",
                "Pitch θ",
            ],
        ),
        ("fig5", &["FL", "α-UDE", "u (m/s)", "w (m/s)", "q (deg/s)"]),
        (
            "fig6",
            &[
                "FL",
                "α-UDE",
                "(a) Control input τ_heave",
                "(b) Control input τ_pitch",
                "τ_heave (N)",
                "τ_pitch (N·m)",
                "(c) Thrust T_vf",
                "(d) Thrust T_va",
                "T_vf (N)",
                "T_va (N)",
                "(e) Propeller speed n_vf",
                "(f) Propeller speed n_va",
                "n_vf (rev/s)",
                "n_va (rev/s)",
            ],
        ),
        (
            "fig7",
            &[
                "true d_heave",
                "true d_pitch",
                "estimate d̂_heave (α-UDE)",
                "d_heave (N)",
                "d_pitch (N·m)",
            ],
        ),
    ];
    for (path, (tag, labels)) in files.iter().zip(expect) {
        let svg = read(path);
        assert!(svg.starts_with("<svg"), "{tag}: not an SVG document");
        assert!(
            svg.trim_end().ends_with("</svg>"),
            "{tag}: unterminated SVG"
        );
        let width: u32 = svg
            .split_once("width=\"")
            .and_then(|(_, rest)| rest.split_once('"'))
            .and_then(|(w, _)| w.parse().ok())
            .expect("width attribute");
        // Single column (3.5 in) or double column (7.16 in) at 288 px/in.
        assert!([1008, 2062].contains(&width), "{tag}: {width} px wide");
        for label in labels {
            assert!(svg.contains(label), "{tag}: missing text `{label}`");
        }
        assert!(!svg.contains("NaN"), "{tag}: NaN coordinate written");
        // 12001 samples per line, decimated to at most 2000 points per polyline.
        for line in polylines(&svg) {
            assert!(
                line.len() <= 2000,
                "{tag}: polyline with {} points",
                line.len()
            );
        }
    }
    let fig6 = read(&files[3]);
    assert!(
        !fig6.contains("T_main"),
        "the fixed-speed main thruster is left out of Fig. 6"
    );
    assert!(!fig6.contains("(g)"), "exactly six panels");
    let fig7 = read(&files[4]);
    assert!(
        !fig7.contains("(FL)"),
        "FL does not estimate: no d̂ line for it"
    );
}

#[test]
fn trajectory_depth_axis_points_down() {
    let ude = synthetic("alpha_ude", true, 0.5);
    let dir = out_dir("traj");
    let files = paper_figures(&[&ude], &dir).expect("figures");
    let svg = read(&files[0]);
    // The data line is the longest polyline; depth grows from 0 to ~5 m over the first 40 s
    // (x ≈ 0 → 15.5 m), so the polyline's deepest point (max z ≈ 5 m, at t ≈ 40 s) must be
    // lower on the page (larger SVG y) than its start at the surface.
    let lines = polylines(&svg);
    let data = lines.iter().max_by_key(|l| l.len()).expect("a data line");
    assert!(data.len() > 100);
    let start = data[0];
    let max_y = data.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
    assert!(
        max_y > start.1 + 100.0,
        "deepest point {max_y} px not below start {} px",
        start.1
    );
    // The surface starts at the top: no point above the starting point by more than the
    // 6 % range margin.
    let min_y = data.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    assert!(min_y >= start.1 - 1.0);
}

#[test]
fn nan_samples_are_skipped_and_missing_signals_drop_panels() {
    let mut fl = synthetic("fl", false, 3.0);
    // NaN holes in depth and a pitch column that is entirely non-finite.
    for k in (1000..1500).chain(6000..6001) {
        fl.x[k][1] = f64::NAN;
    }
    for row in &mut fl.x {
        row[2] = f64::INFINITY;
    }
    // Drop the surge state "x" by name: Fig. 4(a) has nothing to draw.
    fl.state_names[0] = "x_unused".into();
    let dir = out_dir("nan");
    let files = paper_figures(&[&fl], &dir).expect("NaN data is skipped, not an error");
    let names: Vec<String> = files
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    // No trajectory (x missing), no disturbance figure (FL does not estimate); Fig. 4(b) is
    // named after what it draws (the pitch panel is left out, see below).
    assert_eq!(
        names,
        ["fig4b_depth.svg", "fig5_velocities.svg", "fig6_forces.svg"]
    );
    let svg = read(&files[0]);
    assert!(!svg.contains("NaN") && !svg.contains("inf"));
    // Pitch is all non-finite: its panel (reference only) is left out, depth stays.
    assert!(svg.contains("Depth z") && !svg.contains("Pitch θ"));
    // The depth line is broken into three finite pieces around the two holes.
    let long: Vec<_> = polylines(&svg)
        .into_iter()
        .filter(|l| l.len() > 10)
        .collect();
    assert!(long.len() >= 3, "{} long polylines", long.len());
    // Rows shorter than the name lists are treated as missing values, not a panic.
    let mut short = synthetic("fl", false, 3.0);
    short.speed = Rows::from(
        short
            .speed
            .iter()
            .map(|r| r[..1].to_vec())
            .collect::<Vec<_>>(),
    );
    paper_figures(&[&short], &out_dir("short")).expect("short rows skipped");
}

#[test]
fn bad_runs_give_clear_errors() {
    let dir = out_dir("errors");
    assert!(matches!(paper_figures(&[], &dir), Err(PlotError::NoRuns)));
    let empty = SimLog {
        controller: "fl".into(),
        ..SimLog::default()
    };
    let good = synthetic("alpha_ude", true, 0.5);
    match paper_figures(&[&good, &empty], &dir) {
        Err(e @ PlotError::NoSamples { .. }) => assert!(e.to_string().contains("`fl`")),
        other => panic!("expected NoSamples, got {other:?}"),
    }
    let mut ragged = synthetic("fl", false, 3.0);
    ragged.thrust.truncate(ragged.thrust.len() - 1);
    match paper_figures(&[&ragged], &dir) {
        Err(PlotError::LengthMismatch {
            field,
            rows,
            samples,
            ..
        }) => {
            assert_eq!((field, rows, samples), ("thrust", 12000, 12001));
        }
        other => panic!("expected LengthMismatch, got {other:?}"),
    }
    // An output path that is a file, not a directory.
    let file = std::env::temp_dir().join(format!("fathom-plots-{}-afile", std::process::id()));
    std::fs::write(&file, "x").unwrap();
    assert!(matches!(
        paper_figures(&[&good], &file),
        Err(PlotError::CreateDir { .. })
    ));
}

#[test]
fn pole_map_draws_sets_and_imaginary_axis() {
    let dir = out_dir("poles");
    let path = dir.join("poles.svg");
    // Designed error dynamics (docs/guide/model.md, Eq. 25–26): roots of s² + 2.5 s + 1 and −1/τ_d.
    let designed = [(-0.5, 0.0), (-2.0, 0.0), (-0.4, 0.0)];
    // s² + 2 s + 1 (double root −1) and a complex pair of a lightly damped mode.
    let linearized = [
        (-1.0, 0.0),
        (-1.0, 0.0),
        (-0.1, 2.0 * PI),
        (-0.1, -2.0 * PI),
        (f64::NAN, 1.0),
    ];
    pole_map(
        &path,
        "Closed-loop poles",
        &[("designed", &designed), ("linearized", &linearized)],
    )
    .expect("pole map");
    let svg = read(&path);
    assert!(svg.starts_with("<svg"));
    for text in [
        "Closed-loop poles",
        "designed",
        "linearized",
        "imaginary axis",
        "Re λ (1/s)",
        "Im λ (rad/s)",
    ] {
        assert!(svg.contains(text), "missing `{text}`");
    }
    assert!(!svg.contains("NaN"));
    let empty: [(f64, f64); 0] = [];
    assert!(matches!(
        pole_map(
            &dir.join("none.svg"),
            "none",
            &[("a", &empty), ("b", &[(f64::NAN, 0.0)])]
        ),
        Err(PlotError::NoData { .. })
    ));
}

/// Fig. 4(b)'s file is named after the DOFs it draws: a run that controls heave, roll, pitch
/// and yaw gets `fig4b_depth_roll_pitch_yaw.svg` (and the paper's heave + pitch keeps
/// `fig4b_depth_pitch.svg`, checked above); a run without pitch does not get "pitch".
#[test]
fn fig4b_file_is_named_after_the_controlled_dofs() {
    let mut run = synthetic("fl", false, 0.0);
    // Re-label the layout: heave and yaw controlled (pitch data kept but not controlled).
    run.dof_names = ["surge", "heave", "yaw"].map(String::from).to_vec();
    run.state_names = ["x", "z", "psi", "u", "w", "r"].map(String::from).to_vec();
    run.controlled = ["heave", "yaw"].map(String::from).to_vec();
    let dir = out_dir("fig4b_names");
    let files = paper_figures(&[&run], &dir).expect("figures");
    let names: Vec<String> = files
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert!(
        names.contains(&"fig4b_depth_yaw.svg".to_string()),
        "{names:?}"
    );
    assert!(!names.iter().any(|n| n.contains("pitch")), "{names:?}");
    let svg = read(&dir.join("fig4b_depth_yaw.svg"));
    assert!(svg.contains("ψ"), "yaw panel labelled with ψ");
}
