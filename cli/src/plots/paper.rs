//! The paper's Figs. 4–7 (Section IV) drawn from simulation logs, one SVG per figure.
//!
//! Signals are found by name in each [`SimLog`] (`state_names`, `dof_names`, `controlled`,
//! `thruster_names`), never by position; a panel whose signal no run holds is left out, and a
//! figure without any panel is not written. Angles are converted from rad (rad/s) to degrees
//! (deg/s); every other quantity is plotted in the log's SI units.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use model_spec::Dof;
use plotters::style::{RGBColor, BLACK};

use super::data::{
    any_finite, any_nonzero, column, segments, thrust_limits, LimitSeries, MAX_POINTS_PER_LINE,
};
use super::error::PlotError;
use super::panel::{Line, Panel, Stroke};
use super::render::{caption_height, draw_grid, grid_rows, write_svg};
use super::style::{inch_px, PrintWidth, LINE_PT, THIN_PT};
use verify::sim::{Rows, SimLog};
use verify::VehicleModel;

/// Degrees per radian.
const DEG: f64 = 180.0 / PI;

/// Line colours of runs 0, 1, … (colour-blind-safe: blue, vermilion, green, purple, orange,
/// sky), cycling.
const RUN_COLORS: [RGBColor; 6] = [
    RGBColor(0, 90, 181),
    RGBColor(213, 62, 0),
    RGBColor(0, 140, 80),
    RGBColor(128, 60, 170),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
];

/// A figure ready to render.
struct Figure {
    file: String,
    caption: String,
    groups: Vec<Vec<Panel>>,
    ncols: usize,
    width: PrintWidth,
    /// Height of one row of panels, in.
    row_in: f64,
}

impl Figure {
    /// Canvas size, px: the print width's, and the caption plus the rows' height.
    fn size(&self) -> (u32, u32) {
        let w = self.width.px();
        let rows = grid_rows(&self.groups, self.ncols) as f64;
        (
            w,
            caption_height(&self.caption, w) + inch_px(self.row_in * rows),
        )
    }
}

/// Options of [`paper_figures_with`].
#[derive(Clone, Default)]
pub struct PaperOptions<'m> {
    /// Legend name of each run, in the order of the runs (the scenario's display names,
    /// [`verify::scenario::ControllerSpec::display_name`]); a missing entry is [`display_name`] of
    /// the run's controller.
    pub labels: Vec<String>,
    /// The controllers' model. With it, the thrust panels of Fig. 6 draw the thrust limits
    /// T_min(V_a(t)), T_max(V_a(t)) of each speed-limited thruster, recomputed from each
    /// run's logged states ([`super::data::thrust_limits`]).
    pub model: Option<&'m dyn VehicleModel>,
}

/// What every figure function reads: the runs, their legend names and their thrust limits.
struct Ctx<'a> {
    runs: &'a [&'a SimLog],
    labels: Vec<String>,
    /// Per run, the limits of its speed-limited thrusters (empty without a model).
    limits: Vec<Vec<LimitSeries>>,
}

/// Writes the paper's figures for `runs` (typically `[FL, α-UDE]`) into `out_dir` (created
/// if missing) and returns the written paths, in this order when present:
///
/// - `fig4a_trajectory.svg`: x–z trajectory of every run, depth axis pointing down;
/// - `fig4b_<dofs>.svg`: position of each controlled DOF (depth z in m, angles in deg)
///   against its reference, the file named after the DOFs drawn (`fig4b_depth_pitch.svg` for
///   the paper, `fig4b_depth_roll_pitch_yaw.svg` for a vehicle holding those);
/// - `fig5_velocities.svg`: body velocities u, w (m/s), q (deg/s) of every run;
/// - `fig6_forces.svg`: panels (a)… : τ of each controlled DOF (N, N·m), thrust (N) and
///   propeller speed (rev/s) of each thruster whose speed varies (constant-speed thrusters,
///   such as the main propulsion thruster at 12.5 rev/s, are left out unless every thruster
///   is constant);
/// - `fig7_disturbance.svg`: d̂ (body-frame generalized force, N / N·m) of each run that
///   estimates (non-zero `d_hat` on a controlled DOF) against the true d.
///
/// Non-finite samples are skipped (lines break there); long series are decimated to
/// ≤ [`MAX_POINTS_PER_LINE`] points per line, keeping each bucket's extremes.
///
/// # Errors
/// [`PlotError::NoRuns`] for an empty `runs`, [`PlotError::NoSamples`] for a run with empty
/// `t`, [`PlotError::LengthMismatch`] when a non-empty per-sample field's row count differs
/// from `t.len()`, and I/O or drawing failures.
pub fn paper_figures(runs: &[&SimLog], out_dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    paper_figures_with(runs, &PaperOptions::default(), out_dir)
}

/// [`paper_figures`] with the scenario's display names and, given the model, the thrust
/// limits on Fig. 6's thrust panels (dashed, in each run's colour, one legend entry
/// "T_min, T_max").
///
/// # Errors
/// As [`paper_figures`].
pub fn paper_figures_with(
    runs: &[&SimLog],
    options: &PaperOptions<'_>,
    out_dir: &Path,
) -> Result<Vec<PathBuf>, PlotError> {
    if runs.is_empty() {
        return Err(PlotError::NoRuns);
    }
    for run in runs {
        validate(run)?;
    }
    let cx = Ctx {
        runs,
        labels: runs
            .iter()
            .enumerate()
            .map(|(i, r)| {
                options
                    .labels
                    .get(i)
                    .cloned()
                    .unwrap_or_else(|| display_name(&r.controller))
            })
            .collect(),
        limits: {
            // The runs share the controllers' model, so their limit tables share nodes.
            let nodes = std::sync::Arc::new(verify::allocation::LimitNodes::new());
            runs.iter()
                .map(|r| {
                    options
                        .model
                        .map_or_else(Vec::new, |m| thrust_limits(r, m, &nodes))
                })
                .collect()
        },
    };
    let figures = [fig4a(&cx), fig4b(&cx), fig5(&cx), fig6(&cx), fig7(&cx)];
    let mut written = Vec::new();
    for fig in figures.into_iter().flatten() {
        let path = out_dir.join(&fig.file);
        write_svg(&path, fig.size(), &fig.file, |root| {
            draw_grid(root, &fig.caption, &fig.groups, fig.ncols)
        })?;
        written.push(path);
    }
    Ok(written)
}

/// Every run has samples and every non-empty per-sample field has `t.len()` rows.
fn validate(run: &SimLog) -> Result<(), PlotError> {
    let samples = run.t.len();
    if samples == 0 {
        return Err(PlotError::NoSamples {
            controller: run.controller.clone(),
        });
    }
    let fields: [(&'static str, &Rows); 9] = [
        ("x", &run.x),
        ("reference", &run.reference),
        ("tau", &run.tau),
        ("thrust", &run.thrust),
        ("speed", &run.speed),
        ("torque", &run.torque),
        ("d_hat", &run.d_hat),
        ("d_hat_acc", &run.d_hat_acc),
        ("d_true", &run.d_true),
    ];
    for (field, rows) in fields {
        if !rows.is_empty() && rows.len() != samples {
            return Err(PlotError::LengthMismatch {
                controller: run.controller.clone(),
                field,
                rows: rows.len(),
                samples,
            });
        }
    }
    Ok(())
}

/// Legend name of a controller in every figure: the paper's spelling for the known ones
/// (`fl` → FL, `alpha_ude` → α-UDE), otherwise the scenario's name.
pub fn display_name(controller: &str) -> String {
    verify::scenario::controllers::display_name(controller)
}

fn run_color(i: usize) -> RGBColor {
    RUN_COLORS[i % RUN_COLORS.len()]
}

/// Typeset name of a state (`theta` → `θ`).
fn symbol(state: &str) -> &str {
    match state {
        "phi" => "φ",
        "theta" => "θ",
        "psi" => "ψ",
        other => other,
    }
}

/// State `name` of `run`, scaled, if the run has it.
fn state(run: &SimLog, name: &str, scale: f64) -> Option<Vec<f64>> {
    let i = run.state_names.iter().position(|n| n == name)?;
    Some(column(&run.x, i, scale))
}

/// Column of DOF `dof` in a per-DOF table of `run`, scaled.
fn dof_column(run: &SimLog, rows: &Rows, dof: &str, scale: f64) -> Option<Vec<f64>> {
    let i = run.dof_names.iter().position(|n| n == dof)?;
    Some(column(rows, i, scale))
}

/// Column of thruster `name` in a per-thruster table of `run`.
fn thruster_column(run: &SimLog, rows: &Rows, name: &str) -> Option<Vec<f64>> {
    let i = run.thruster_names.iter().position(|n| n == name)?;
    Some(column(rows, i, 1.0))
}

fn time_line(run: &SimLog, label: String, ys: &[f64], color: RGBColor, stroke: Stroke) -> Line {
    Line {
        label,
        segments: segments(&run.t, ys, MAX_POINTS_PER_LINE),
        color,
        stroke,
        width_pt: LINE_PT,
    }
}

/// Names from every run, first-seen order, no duplicates.
fn union<'a>(lists: impl Iterator<Item = &'a [String]>) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for list in lists {
        for n in list {
            if !out.contains(n) {
                out.push(n.clone());
            }
        }
    }
    out
}

/// The controlled DOFs (the runs' `controlled`, in DOF order); when no run names any, the
/// DOFs with a non-zero reference somewhere.
fn controlled_dofs(runs: &[&SimLog]) -> Vec<String> {
    let dofs = union(runs.iter().map(|r| r.dof_names.as_slice()));
    let named = union(runs.iter().map(|r| r.controlled.as_slice()));
    if !named.is_empty() {
        let mut out: Vec<String> = dofs.iter().filter(|d| named.contains(d)).cloned().collect();
        out.extend(named.into_iter().filter(|d| !dofs.contains(d)));
        return out;
    }
    dofs.into_iter()
        .filter(|d| {
            runs.iter()
                .any(|r| dof_column(r, &r.reference, d, 1.0).is_some_and(|c| any_nonzero(&c)))
        })
        .collect()
}

/// Position state, its display scale and unit for a DOF name.
fn position_of(dof: &str) -> Option<(&'static str, f64, &'static str)> {
    let d = Dof::from_name(dof)?;
    Some(if d.is_rotational() {
        (d.position_name(), DEG, "deg")
    } else {
        (d.position_name(), 1.0, "m")
    })
}

/// The word for a DOF's position in a file name: `depth` for heave, `x`/`y` for surge and
/// sway positions, the DOF name for the rotations.
fn file_word(dof: &str) -> &'static str {
    match Dof::from_name(dof) {
        Some(Dof::Surge) => "x",
        Some(Dof::Sway) => "y",
        Some(Dof::Heave) => "depth",
        Some(Dof::Roll) => "roll",
        Some(Dof::Pitch) => "pitch",
        Some(Dof::Yaw) => "yaw",
        None => "position",
    }
}

/// Generalized-force unit of a DOF name.
fn force_unit(dof: &str) -> &'static str {
    match Dof::from_name(dof) {
        Some(d) if d.is_rotational() => "N·m",
        Some(_) => "N",
        None => "N or N·m",
    }
}

fn capitalised(s: &str) -> String {
    let mut c = s.chars();
    match c.next() {
        Some(f) => f.to_uppercase().chain(c).collect(),
        None => String::new(),
    }
}

/// Title of a DOF position panel: "Depth z", "Pitch θ", "Surge x".
fn position_title(dof: &str, state: &str) -> String {
    match dof {
        "heave" => format!("Depth {}", symbol(state)),
        other => format!("{} {}", capitalised(other), symbol(state)),
    }
}

/// A figure of stacked panels: one column at single-column width for up to three panels,
/// two columns at double-column width for more (a page is about 9 in tall). Rows are `row_in`
/// in tall.
fn stacked(file: String, caption: String, panels: Vec<Panel>, row_in: f64) -> Option<Figure> {
    if panels.is_empty() {
        return None;
    }
    let (ncols, width) = if panels.len() <= 3 {
        (1, PrintWidth::Single)
    } else {
        (2, PrintWidth::Double)
    };
    Some(Figure {
        file,
        caption,
        groups: vec![panels],
        ncols,
        width,
        row_in,
    })
}

/// Fig. 4(a): x–z trajectory, depth down.
fn fig4a(cx: &Ctx<'_>) -> Option<Figure> {
    let lines: Vec<Line> = cx
        .runs
        .iter()
        .enumerate()
        .filter_map(|(i, r)| {
            let x = state(r, "x", 1.0)?;
            let z = state(r, "z", 1.0)?;
            Some(Line {
                label: cx.labels[i].clone(),
                segments: segments(&x, &z, MAX_POINTS_PER_LINE),
                color: run_color(i),
                stroke: Stroke::Solid,
                width_pt: LINE_PT,
            })
        })
        .collect();
    let panel = Panel {
        title: "Trajectory in the vertical (X–Z) plane".into(),
        x_label: "x (m)".into(),
        y_label: "depth z (m, down)".into(),
        lines,
        y_down: true,
    };
    let panels = if panel.has_data() {
        vec![panel]
    } else {
        vec![]
    };
    stacked(
        "fig4a_trajectory.svg".into(),
        "Fig. 4(a) Trajectory of the AUV in the X–Z plane".into(),
        panels,
        2.6,
    )
}

/// Fig. 4(b): each controlled DOF's position against its reference.
fn fig4b(cx: &Ctx<'_>) -> Option<Figure> {
    let runs = cx.runs;
    let mut panels = Vec::new();
    // The DOFs drawn, named as the file says them: `fig4b_depth_pitch.svg` for the paper.
    let mut shown: Vec<&'static str> = Vec::new();
    for dof in controlled_dofs(runs) {
        let Some((name, scale, unit)) = position_of(&dof) else {
            continue;
        };
        let mut lines = Vec::new();
        // The reference of the first run that has one (the runs share the scenario).
        if let Some((run, r)) = runs.iter().find_map(|r| {
            dof_column(r, &r.reference, &dof, scale)
                .filter(|c| any_finite(c))
                .map(|c| (*r, c))
        }) {
            lines.push(time_line(
                run,
                "reference".into(),
                &r,
                BLACK,
                Stroke::Dashed,
            ));
        }
        for (i, run) in runs.iter().enumerate() {
            if let Some(y) = state(run, name, scale) {
                lines.push(time_line(
                    run,
                    cx.labels[i].clone(),
                    &y,
                    run_color(i),
                    Stroke::Solid,
                ));
            }
        }
        let responds =
            |l: &Line| l.stroke == Stroke::Solid && l.segments.iter().any(|s| !s.is_empty());
        if !lines.iter().any(responds) {
            continue; // a reference without any run's response: nothing to compare
        }
        let panel = Panel {
            title: position_title(&dof, name),
            x_label: "t (s)".into(),
            y_label: format!("{} ({unit})", symbol(name)),
            lines,
            y_down: false,
        };
        if panel.has_data() {
            panels.push(panel);
            shown.push(file_word(&dof));
        }
    }
    let file = format!("fig4b_{}.svg", shown.join("_"));
    let what: Vec<String> = panels.iter().map(|p| p.title.to_lowercase()).collect();
    let who = &cx.labels;
    stacked(
        file,
        format!(
            "Fig. 4(b) Tracking of {}: {}",
            what.join(" and "),
            who.join(" vs ")
        ),
        panels,
        2.4,
    )
}

/// Fig. 5: body velocities.
fn fig5(cx: &Ctx<'_>) -> Option<Figure> {
    let runs = cx.runs;
    let dofs = union(runs.iter().map(|r| r.dof_names.as_slice()));
    let mut panels = Vec::new();
    for dof in dofs {
        let Some(d) = Dof::from_name(&dof) else {
            continue;
        };
        let name = d.velocity_name();
        let (scale, unit, kind) = if d.is_rotational() {
            (DEG, "deg/s", "angular")
        } else {
            (1.0, "m/s", "linear")
        };
        let lines: Vec<Line> = runs
            .iter()
            .enumerate()
            .filter_map(|(i, run)| {
                let y = state(run, name, scale)?;
                Some(time_line(
                    run,
                    cx.labels[i].clone(),
                    &y,
                    run_color(i),
                    Stroke::Solid,
                ))
            })
            .collect();
        let panel = Panel {
            title: format!("{} velocity {name} ({kind})", capitalised(&dof)),
            x_label: "t (s)".into(),
            y_label: format!("{name} ({unit})"),
            lines,
            y_down: false,
        };
        if panel.has_data() {
            panels.push(panel);
        }
    }
    stacked(
        "fig5_velocities.svg".into(),
        "Fig. 5 Linear and angular velocity responses".into(),
        panels,
        2.1,
    )
}

/// Is the thruster's speed the same constant in every run that has it (a fixed-speed
/// thruster, e.g. the main propulsion thruster)?
fn fixed_speed(runs: &[&SimLog], name: &str) -> bool {
    let mut seen = false;
    for run in runs {
        let Some(n) = thruster_column(run, &run.speed, name) else {
            continue;
        };
        if n.is_empty() || n.iter().any(|v| !v.is_finite()) {
            return false;
        }
        let (lo, hi) = n
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            });
        if hi - lo > 1e-9 * hi.abs().max(1.0) {
            return false;
        }
        seen = true;
    }
    seen
}

/// Panels of one quantity across runs, only those with data; `extra(item)` adds lines drawn
/// over the runs' (the thrust limits).
fn run_panels<F>(
    cx: &Ctx<'_>,
    items: &[String],
    extra: &dyn Fn(&str) -> Vec<Line>,
    mut make: F,
) -> Vec<Panel>
where
    F: FnMut(
        &str,
    ) -> (
        String,
        String,
        Box<dyn Fn(&SimLog) -> Option<Vec<f64>> + '_>,
    ),
{
    let mut out = Vec::new();
    for item in items {
        let (title, y_label, get) = make(item);
        let mut lines: Vec<Line> = cx
            .runs
            .iter()
            .enumerate()
            .filter_map(|(i, run)| {
                let y = get(run)?;
                Some(time_line(
                    run,
                    cx.labels[i].clone(),
                    &y,
                    run_color(i),
                    Stroke::Solid,
                ))
            })
            .collect();
        if lines
            .iter()
            .any(|l| l.segments.iter().any(|s| !s.is_empty()))
        {
            lines.extend(extra(item));
        }
        let panel = Panel {
            title,
            x_label: "t (s)".into(),
            y_label,
            lines,
            y_down: false,
        };
        if panel.has_data() {
            out.push(panel);
        }
    }
    out
}

/// Fig. 6: control forces, thrusts and propeller speeds, panels lettered (a), (b), ….
/// Legend label of the thrust-limit lines.
pub const LIMITS_LABEL: &str = "limits T_min, T_max";

/// The thrust-limit lines of `thruster` in every run that has them: T_max and T_min dashed in
/// the run's colour, one legend entry ([`LIMITS_LABEL`]) for all of them.
fn limit_lines(cx: &Ctx<'_>, thruster: &str) -> Vec<Line> {
    let mut out = Vec::new();
    for (i, (run, limits)) in cx.runs.iter().zip(&cx.limits).enumerate() {
        let Some(l) = limits.iter().find(|l| l.thruster == thruster) else {
            continue;
        };
        for ys in [&l.upper, &l.lower] {
            let label = if out.is_empty() {
                LIMITS_LABEL.to_string()
            } else {
                String::new()
            };
            let mut line = time_line(run, label, ys, run_color(i), Stroke::Dashed);
            line.width_pt = THIN_PT;
            if line.segments.iter().any(|s| !s.is_empty()) {
                out.push(line);
            }
        }
    }
    out
}

fn fig6(cx: &Ctx<'_>) -> Option<Figure> {
    let runs = cx.runs;
    let dofs = controlled_dofs(runs);
    let all = union(runs.iter().map(|r| r.thruster_names.as_slice()));
    let varying: Vec<String> = all
        .iter()
        .filter(|n| !fixed_speed(runs, n))
        .cloned()
        .collect();
    let thrusters = if varying.is_empty() { all } else { varying };

    let none = |_: &str| Vec::new();
    let tau = run_panels(cx, &dofs, &none, |dof| {
        let dof = dof.to_string();
        let unit = force_unit(&dof);
        (
            format!("Control input τ_{dof}"),
            format!("τ_{dof} ({unit})"),
            Box::new(move |r: &SimLog| dof_column(r, &r.tau, &dof, 1.0)),
        )
    });
    let limits = |name: &str| limit_lines(cx, name);
    let thrust = run_panels(cx, &thrusters, &limits, |name| {
        let name = name.to_string();
        (
            format!("Thrust T_{name}"),
            format!("T_{name} (N)"),
            Box::new(move |r: &SimLog| thruster_column(r, &r.thrust, &name)),
        )
    });
    let speed = run_panels(cx, &thrusters, &none, |name| {
        let name = name.to_string();
        (
            format!("Propeller speed n_{name}"),
            format!("n_{name} (rev/s)"),
            Box::new(move |r: &SimLog| thruster_column(r, &r.speed, &name)),
        )
    });
    let mut groups: Vec<Vec<Panel>> = [tau, thrust, speed]
        .into_iter()
        .filter(|g| !g.is_empty())
        .collect();
    if groups.is_empty() {
        return None;
    }
    for (k, p) in groups.iter_mut().flatten().enumerate() {
        p.title = format!("({}) {}", panel_letter(k), p.title);
    }
    let ncols = groups.iter().map(Vec::len).max().unwrap_or(1).clamp(1, 3);
    let width = if ncols == 1 {
        PrintWidth::Single
    } else {
        PrintWidth::Double
    };
    Some(Figure {
        file: "fig6_forces.svg".into(),
        caption: "Fig. 6 Control inputs, thrust forces and propeller speeds".into(),
        groups,
        ncols,
        width,
        row_in: 2.4,
    })
}

/// `a`, `b`, … `z`, `aa`, `ab`, ….
fn panel_letter(k: usize) -> String {
    let letters = b"abcdefghijklmnopqrstuvwxyz";
    if k < 26 {
        (letters[k] as char).to_string()
    } else {
        format!("{}{}", panel_letter(k / 26 - 1), letters[k % 26] as char)
    }
}

/// Fig. 7: disturbance estimate against the true disturbance, per controlled DOF.
fn fig7(cx: &Ctx<'_>) -> Option<Figure> {
    let runs = cx.runs;
    let dofs = controlled_dofs(runs);
    let estimating: Vec<(usize, &SimLog)> = runs
        .iter()
        .enumerate()
        .filter(|(_, r)| {
            dofs.iter()
                .any(|d| dof_column(r, &r.d_hat, d, 1.0).is_some_and(|c| any_nonzero(&c)))
        })
        .map(|(i, r)| (i, *r))
        .collect();
    if estimating.is_empty() {
        return None;
    }
    let mut panels = Vec::new();
    for dof in &dofs {
        let mut lines = Vec::new();
        if let Some((run, d)) = runs.iter().find_map(|r| {
            dof_column(r, &r.d_true, dof, 1.0)
                .filter(|c| any_finite(c))
                .map(|c| (*r, c))
        }) {
            lines.push(time_line(
                run,
                format!("true d_{dof}"),
                &d,
                BLACK,
                Stroke::Dashed,
            ));
        }
        for &(i, run) in &estimating {
            if let Some(y) = dof_column(run, &run.d_hat, dof, 1.0) {
                let label = format!("estimate d̂_{dof} ({})", cx.labels[i]);
                lines.push(time_line(run, label, &y, run_color(i), Stroke::Solid));
            }
        }
        let panel = Panel {
            title: format!("{} disturbance", capitalised(dof)),
            x_label: "t (s)".into(),
            y_label: format!("d_{dof} ({})", force_unit(dof)),
            lines,
            y_down: false,
        };
        if panel.has_data() {
            panels.push(panel);
        }
    }
    stacked(
        "fig7_disturbance.svg".into(),
        "Fig. 7 Disturbance estimate (α-filter) vs true disturbance".into(),
        panels,
        2.3,
    )
}
