//! Print-readiness of every figure kind, checked on the SVG text the renderer emits
//! (`fathom_cli::plots::style` states the convention):
//!
//! - every `<text>`'s font size ÷ canvas width ≥ 8 pt ÷ the figure's printed width (3.5 in for
//!   a single-column figure, 7.16 in for a double-column one): it prints at ≥ 8 pt;
//! - every text's estimated extent (0.6 em per character from its anchor, one em tall from
//!   its vertical anchor, rotation-aware) lies inside the canvas;
//! - exactly one legend per panel: one legend frame (a `<rect>` stroked in the legend grey)
//!   sits directly above each panel frame (the black `<rect>` around a plotting area), and
//!   every legend belongs to a panel;
//! - the display names (FL, α-UDE, the scenario's labels), never the raw controller names;
//! - the thrust limits on the thrust panels of the saturating-step study, and their values
//!   against the exact limit search.
//!
//! `checks_catch_the_reported_defects` shows each check failing on the defects reported
//! against the earlier figures (10.5 px text on a 1000 px canvas, a "120" tick label centred
//! 2 px from the right edge, two legends over one panel).

use std::path::{Path, PathBuf};

use fathom_cli::plots::{
    histogram, paper_figures, paper_figures_with, pole_map, thrust_limits, PaperOptions,
    LIMITS_LABEL,
};
use verify::sim::SimLog;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn out_dir(tag: &str) -> PathBuf {
    let parent =
        std::env::var_os("FATHOM_PLOTS_DIR").map_or_else(std::env::temp_dir, PathBuf::from);
    let dir = parent.join(format!("fathom-print-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

// ---------------------------------------------------------------- a small SVG reader

/// The value of attribute `name` in the tag text `tag` (`<text x="1" …>`).
fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let start = tag.find(&key)? + key.len();
    let end = tag[start..].find('"')? + start;
    Some(&tag[start..end])
}

fn num(tag: &str, name: &str) -> f64 {
    attr(tag, name)
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("attribute {name} missing or not a number in {tag}"))
}

/// Every element `<name …>` of the document: its start tag, and for `<text>` its content.
fn elements<'a>(svg: &'a str, name: &str) -> Vec<(&'a str, &'a str)> {
    let open = format!("<{name} ");
    let mut out = Vec::new();
    let mut rest = svg;
    while let Some(i) = rest.find(&open) {
        let tag_end = rest[i..].find('>').expect("unterminated tag") + i;
        let tag = &rest[i..=tag_end];
        let content = if tag.ends_with("/>") {
            ""
        } else {
            let close = format!("</{name}>");
            let c_end = rest[tag_end..]
                .find(&close)
                .map_or(tag_end + 1, |c| c + tag_end);
            rest[tag_end + 1..c_end].trim()
        };
        out.push((tag, content));
        rest = &rest[tag_end + 1..];
    }
    out
}

/// Canvas size (px).
fn canvas(svg: &str) -> (f64, f64) {
    let (tag, _) = elements(svg, "svg")[0];
    (num(tag, "width"), num(tag, "height"))
}

/// A text element as laid out: content, font size, its box (x0, x1, y0, y1).
struct TextBox {
    content: String,
    size: f64,
    bx: (f64, f64, f64, f64),
}

/// The `<text>` elements with their estimated boxes: width 0.6 em per character placed by
/// `text-anchor`; one em tall placed by `dy` (plotters: `0.76em` top, `0.5ex` centre,
/// `-0.5ex` bottom); `rotate(90|270, x, y)` turns the box about the anchor.
fn texts(svg: &str) -> Vec<TextBox> {
    elements(svg, "text")
        .into_iter()
        .map(|(tag, content)| {
            let content = content
                .replace("&amp;", "&")
                .replace("&lt;", "<")
                .replace("&gt;", ">")
                .replace("&quot;", "\"");
            let (x, y, size) = (num(tag, "x"), num(tag, "y"), num(tag, "font-size"));
            let w = 0.6 * size * content.chars().count() as f64;
            // Along the text direction (u) and across it (v, positive = down the glyphs).
            let (u0, u1) = match attr(tag, "text-anchor").unwrap_or("start") {
                "middle" => (-w / 2.0, w / 2.0),
                "end" => (-w, 0.0),
                _ => (0.0, w),
            };
            let (v0, v1) = match attr(tag, "dy").unwrap_or("0") {
                "0.76em" => (0.0, size),
                "0.5ex" => (-0.5 * size, 0.5 * size),
                "-0.5ex" => (-size, 0.0),
                _ => (-0.8 * size, 0.2 * size), // baseline
            };
            let bx = match attr(tag, "transform") {
                // rotate(270): the text runs upwards, "down" is +x.
                Some(t) if t.starts_with("rotate(270") => (x + v0, x + v1, y - u1, y - u0),
                // rotate(90): the text runs downwards, "down" is −x.
                Some(t) if t.starts_with("rotate(90") => (x - v1, x - v0, y + u0, y + u1),
                Some(t) => panic!("unexpected transform {t}"),
                None => (x + u0, x + u1, y + v0, y + v1),
            };
            TextBox { content, size, bx }
        })
        .collect()
}

/// Rectangles (x0, x1, y0, y1) whose `stroke` is `color` and that are not filled.
fn frames(svg: &str, color: &str) -> Vec<(f64, f64, f64, f64)> {
    elements(svg, "rect")
        .into_iter()
        .filter(|(tag, _)| attr(tag, "stroke") == Some(color) && attr(tag, "fill") == Some("none"))
        .map(|(tag, _)| {
            let (x, y) = (num(tag, "x"), num(tag, "y"));
            (x, x + num(tag, "width"), y, y + num(tag, "height"))
        })
        .collect()
}

/// The legend frame colour (`verify::plots` panel.rs `LEGEND_FRAME`, RGB 110, 110, 110).
const LEGEND: &str = "#6E6E6E";
/// The panel frame colour.
const PANEL: &str = "#000000";

// ---------------------------------------------------------------- the checks

/// Printed width of a figure kind, in.
#[derive(Clone, Copy, Debug)]
enum Print {
    Single,
    Double,
}

impl Print {
    fn inches(self) -> f64 {
        match self {
            Print::Single => 3.5,
            Print::Double => 7.16,
        }
    }
}

/// Every violation of the print rules in `svg` (a figure printed `print` wide with one legend
/// per panel).
fn violations(svg: &str, print: Print) -> Vec<String> {
    let mut out = Vec::new();
    let (w, h) = canvas(svg);
    let min_ratio = 8.0 / (72.0 * print.inches());
    let boxes = texts(svg);
    if boxes.is_empty() {
        out.push("no text".into());
    }
    for t in &boxes {
        if t.size / w < min_ratio * (1.0 - 1e-9) {
            out.push(format!(
                "`{}`: font {:.2} px on a {w} px canvas is {:.1} pt at {} in",
                t.content,
                t.size,
                t.size / w * print.inches() * 72.0,
                print.inches()
            ));
        }
        let (x0, x1, y0, y1) = t.bx;
        let tol = 0.5;
        if x0 < -tol || x1 > w + tol || y0 < -tol || y1 > h + tol {
            out.push(format!(
                "`{}` extends to [{x0:.1}, {x1:.1}] × [{y0:.1}, {y1:.1}] on a {w} × {h} canvas",
                t.content
            ));
        }
    }
    let panels = frames(svg, PANEL);
    let legends = frames(svg, LEGEND);
    if panels.is_empty() {
        out.push("no panel frame".into());
    }
    // Each legend belongs to the nearest panel below it that spans it horizontally.
    let mut count = vec![0usize; panels.len()];
    for l in &legends {
        let owner = panels
            .iter()
            .enumerate()
            .filter(|(_, p)| p.0 <= l.0 + 0.5 && l.1 <= p.1 + 0.5 && l.3 <= p.2 + 0.5)
            .min_by(|a, b| (a.1 .2 - l.3).total_cmp(&(b.1 .2 - l.3)));
        match owner {
            Some((i, _)) => count[i] += 1,
            None => out.push(format!("legend at {l:?} belongs to no panel")),
        }
    }
    for (p, c) in panels.iter().zip(&count) {
        if *c != 1 {
            out.push(format!("panel at {p:?} has {c} legends"));
        }
    }
    out
}

fn assert_print_ready(file: &Path, print: Print) -> String {
    let svg = std::fs::read_to_string(file).expect("read figure");
    let v = violations(&svg, print);
    assert!(v.is_empty(), "{}:\n  {}", file.display(), v.join("\n  "));
    svg
}

/// The texts of a figure.
fn contents(svg: &str) -> Vec<String> {
    texts(svg).into_iter().map(|t| t.content).collect()
}

fn assert_display_names(svg: &str, file: &Path, expected: &[&str]) {
    let all = contents(svg);
    for raw in ["fl", "alpha_ude", "alpha_ude_aw", "alpha_ude_ci", "ude"] {
        assert!(
            !all.iter()
                .any(|t| t == raw || t.contains(&format!("({raw})"))),
            "{}: raw controller name `{raw}` shown",
            file.display()
        );
    }
    for name in expected {
        assert!(
            all.iter()
                .any(|t| t == name || t.contains(&format!("({name})"))),
            "{}: display name `{name}` missing in {all:?}",
            file.display()
        );
    }
}

// ---------------------------------------------------------------- the figures

fn simulate(
    spec: &str,
    scenario: &str,
) -> (
    Box<dyn verify::VehicleModel>,
    verify::scenario::Scenario,
    Vec<SimLog>,
) {
    let model = verify::load_model(&root().join(spec), None).expect("model");
    let sc = verify::scenario::load(&root().join(scenario)).expect("scenario");
    let logs = verify::sim::simulate_all(model.as_ref(), &sc).expect("simulation");
    (model, sc, logs)
}

fn file_named<'a>(files: &'a [PathBuf], name: &str) -> &'a Path {
    files
        .iter()
        .find(|p| p.file_name().is_some_and(|f| f == name))
        .unwrap_or_else(|| panic!("{name} not written: {files:?}"))
}

#[test]
fn paper_figures_are_print_ready() {
    let (_, _, logs) = simulate("specs/testbed_auv.toml", "scenarios/paper.toml");
    let runs: Vec<&SimLog> = logs.iter().collect();
    let files = paper_figures(&runs, &out_dir("paper")).expect("figures");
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
    for file in &files {
        // Fig. 6 has two panels a row (τ of two DOFs, two varying thrusters): double column.
        let print = if file.ends_with("fig6_forces.svg") {
            Print::Double
        } else {
            Print::Single
        };
        let svg = assert_print_ready(file, print);
        let expected: &[&str] = if file.ends_with("fig7_disturbance.svg") {
            &["α-UDE"]
        } else {
            &["FL", "α-UDE"]
        };
        assert_display_names(&svg, file, expected);
        // The unlimited testbed has no thrust limits to draw.
        assert!(!contents(&svg).iter().any(|t| t == LIMITS_LABEL));
    }
    // The caption names the DOFs the file name is made of.
    let fig4b = std::fs::read_to_string(file_named(&files, "fig4b_depth_pitch.svg")).unwrap();
    let caption: String = contents(&fig4b)
        .into_iter()
        .take_while(|t| !t.starts_with("Depth"))
        .collect::<Vec<_>>()
        .join(" ");
    assert!(caption.contains("depth z and pitch θ"), "{caption}");
}

#[test]
fn anti_windup_study_draws_thrust_limits_with_scenario_names() {
    let (model, sc, logs) = simulate(
        "specs/testbed_auv_limited.toml",
        "scenarios/paper_qp_anti_windup.toml",
    );
    let runs: Vec<&SimLog> = logs.iter().collect();
    let labels: Vec<String> = sc.controllers.iter().map(|c| c.display_name()).collect();
    assert_eq!(
        labels,
        ["FL", "α-UDE", "α-UDE (anti-windup)", "α-UDE (conditional)"]
    );
    let options = PaperOptions {
        labels: labels.clone(),
        model: Some(model.as_ref()),
    };
    let files = paper_figures_with(&runs, &options, &out_dir("anti-windup")).expect("figures");
    let label_refs: Vec<&str> = labels.iter().map(String::as_str).collect();
    for file in &files {
        let print = if file.ends_with("fig6_forces.svg") {
            Print::Double
        } else {
            Print::Single
        };
        let svg = assert_print_ready(file, print);
        if !file.ends_with("fig7_disturbance.svg") {
            assert_display_names(&svg, file, &label_refs);
        }
    }

    // Fig. 6: the limits' legend entry in each thrust panel's legend (the two vertical
    // thrusters), nowhere else.
    let fig6 = std::fs::read_to_string(file_named(&files, "fig6_forces.svg")).unwrap();
    let boxes = texts(&fig6);
    let legends = frames(&fig6, LEGEND);
    let inside = |t: &TextBox, l: &(f64, f64, f64, f64)| {
        let (cx, cy) = (t.bx.0, 0.5 * (t.bx.2 + t.bx.3));
        l.0 <= cx && cx <= l.1 && l.2 <= cy && cy <= l.3
    };
    let with_limits: Vec<&(f64, f64, f64, f64)> = legends
        .iter()
        .filter(|l| {
            boxes
                .iter()
                .any(|t| t.content == LIMITS_LABEL && inside(t, l))
        })
        .collect();
    assert_eq!(with_limits.len(), 2, "one limits entry per thrust panel");
    for title in ["(c) Thrust T_vf", "(d) Thrust T_va"] {
        let t = boxes.iter().find(|t| t.content == title).expect(title);
        // The title is the text right above that legend (same panel column).
        assert!(
            with_limits
                .iter()
                .any(|l| l.0 <= t.bx.1 && t.bx.0 <= l.1 && t.bx.3 <= l.2 && l.2 - t.bx.3 < 60.0),
            "{title} has no limits legend"
        );
    }
    assert_eq!(
        boxes.iter().filter(|t| t.content == LIMITS_LABEL).count(),
        2
    );

    // The limit values: the table's against the exact search at the logged states (the
    // table never overstates a limit and is within its bound of the exact one), and the
    // thrust within them wherever the QP allocated.
    let nodes = std::sync::Arc::new(verify::allocation::LimitNodes::new());
    for log in &logs {
        let limits = thrust_limits(log, model.as_ref(), &nodes);
        let names: Vec<&str> = limits.iter().map(|l| l.thruster.as_str()).collect();
        assert_eq!(names, ["vf", "va"], "the speed-limited thrusters");
        let ns = model.n_states();
        for l in &limits {
            let k = log.thruster_index(&l.thruster).unwrap();
            assert_eq!(l.upper.len(), log.t.len());
            let mut va = vec![0.0; model.n_thrusters()];
            for row in (0..log.t.len()).step_by(997) {
                model.inflow(&log.x[row][..ns], &mut va);
                let (lo, hi) = verify::allocation::limits_for_model(model.as_ref(), k, va[k])
                    .expect("limited");
                assert!(hi > 0.0 && lo < 0.0);
                let tol = 1e-6 * hi.abs().max(1.0);
                assert!(
                    l.upper[row] <= hi + tol && l.upper[row] >= hi - 1e-3,
                    "{row}"
                );
                assert!(
                    l.lower[row] >= lo - tol && l.lower[row] <= lo + 1e-3,
                    "{row}"
                );
            }
            for row in 0..log.t.len() {
                let t = log.thrust[row][k];
                let slack = 1e-6 * l.upper[row].abs().max(1.0);
                assert!(
                    t <= l.upper[row] + slack && t >= l.lower[row] - slack,
                    "{}: thrust {t} of {} outside [{}, {}] at t = {}",
                    log.controller,
                    l.thruster,
                    l.lower[row],
                    l.upper[row],
                    log.t[row]
                );
            }
        }
        // The saturating step reaches the limit: some sample sits on T_max or T_min.
        let on_limit = limits.iter().any(|l| {
            let k = log.thruster_index(&l.thruster).unwrap();
            (0..log.t.len()).any(|r| {
                let t = log.thrust[r][k];
                (t - l.upper[r]).abs() < 1e-6 || (t - l.lower[r]).abs() < 1e-6
            })
        });
        assert!(on_limit, "{}: never at a thrust limit", log.controller);
    }
}

#[test]
fn pole_map_and_histogram_are_print_ready() {
    let dir = out_dir("kinds");
    let fl: Vec<(f64, f64)> = vec![(-1.0, 0.0), (-0.5, 0.866), (-0.5, -0.866), (-120.0, 0.0)];
    let ude: Vec<(f64, f64)> = vec![(-2.0, 1.0), (-2.0, -1.0), (-0.4, 0.0), (-35.5, 12.25)];
    let poles = dir.join("poles.svg");
    pole_map(
        &poles,
        "Closed-loop poles: 200 plants, ±10% parameters (seed 1)",
        &[("FL", &fl), ("α-UDE", &ude)],
    )
    .expect("pole map");
    let svg = assert_print_ready(&poles, Print::Single);
    assert_display_names(&svg, &poles, &["FL", "α-UDE"]);

    let a: Vec<f64> = (0..200)
        .map(|k| 400.0 + (k as f64 * 0.37).sin() * 30.0)
        .collect();
    let b: Vec<f64> = (0..200)
        .map(|k| 30.0 + (k as f64 * 0.11).cos() * 5.0)
        .collect();
    let hist = dir.join("hist.svg");
    histogram(
        &hist,
        "paper: J_E (m·s + deg·s) over 200 plants (±10% parameters, seed 1)",
        "J_E (m·s + deg·s)",
        &[("FL", &a), ("α-UDE", &b)],
    )
    .expect("histogram");
    let svg = assert_print_ready(&hist, Print::Single);
    assert_display_names(&svg, &hist, &["FL", "α-UDE"]);
}

#[test]
fn six_dof_figures_are_print_ready() {
    // BlueROV2 Heavy: four controlled DOFs and eight thrusters (Fig. 4(b) and Fig. 5 in two
    // columns, Fig. 6 in three).
    let (model, sc, logs) = simulate(
        "specs/bluerov2_heavy_t200.toml",
        "scenarios/bluerov2_t200_hold.toml",
    );
    let runs: Vec<&SimLog> = logs.iter().collect();
    let options = PaperOptions {
        labels: sc.controllers.iter().map(|c| c.display_name()).collect(),
        model: Some(model.as_ref()),
    };
    let files = paper_figures_with(&runs, &options, &out_dir("bluerov2")).expect("figures");
    for file in &files {
        let svg = std::fs::read_to_string(file).unwrap();
        let (w, _) = canvas(&svg);
        let print = if w > 1100.0 {
            Print::Double
        } else {
            Print::Single
        };
        assert_print_ready(file, print);
    }
    let fig4b = file_named(&files, "fig4b_depth_roll_pitch_yaw.svg");
    let (w, _) = canvas(&std::fs::read_to_string(fig4b).unwrap());
    assert_eq!(w, 2062.0, "four panels: double column");
}

#[test]
fn checks_catch_the_reported_defects() {
    let head = |w: u32, h: u32| {
        format!("<svg width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" xmlns=\"http://www.w3.org/2000/svg\">\n")
    };
    let text = |x: f64, y: f64, anchor: &str, size: f64, s: &str| {
        format!("<text x=\"{x}\" y=\"{y}\" dy=\"0.76em\" text-anchor=\"{anchor}\" font-family=\"sans-serif\" font-size=\"{size}\" opacity=\"1\" fill=\"#000000\">\n{s}\n</text>\n")
    };
    let rect = |x: f64, y: f64, w: f64, h: f64, stroke: &str| {
        format!("<rect x=\"{x}\" y=\"{y}\" width=\"{w}\" height=\"{h}\" opacity=\"1\" fill=\"none\" stroke=\"{stroke}\"/>\n")
    };
    let panel = rect(100.0, 100.0, 800.0, 400.0, PANEL) + &rect(100.0, 60.0, 200.0, 30.0, LEGEND);

    // 13 px requested (10.48 px written) on a 1000 px canvas: 3 pt at 3.5 in.
    let small = head(1000, 600)
        + &text(500.0, 10.0, "middle", 10.483870967741936, "t (s)")
        + &panel
        + "</svg>";
    let v = violations(&small, Print::Single);
    assert!(v.len() == 1 && v[0].contains("font 10.48 px"), "{v:?}");

    // The "120" x tick label centred at x = 998 of 1000 (8 pt at 1008 px/3.5 in = 32 px).
    let edge = head(1008, 600) + &text(998.0, 520.0, "middle", 32.0, "120") + &panel + "</svg>";
    let v = violations(&edge, Print::Single);
    assert!(v.len() == 1 && v[0].contains("`120` extends"), "{v:?}");

    // Two legends over one panel.
    let two = head(1008, 600)
        + &text(500.0, 10.0, "middle", 32.0, "title")
        + &panel
        + &rect(400.0, 60.0, 200.0, 30.0, LEGEND)
        + "</svg>";
    let v = violations(&two, Print::Single);
    assert!(v.len() == 1 && v[0].contains("has 2 legends"), "{v:?}");

    // And the clean versions pass.
    let good = head(1008, 600) + &text(500.0, 10.0, "middle", 32.0, "120") + &panel + "</svg>";
    assert!(violations(&good, Print::Single).is_empty());

    // A rotated y-axis description (plotters: rotate(270) about its anchor) is checked along
    // its rotated extent: 30 characters at 34 px are 612 px tall.
    let rotated = head(1008, 600)
        + "<text x=\"12\" y=\"300\" dy=\"0.76em\" text-anchor=\"middle\" font-family=\"sans-serif\" font-size=\"34\" opacity=\"1\" fill=\"#000000\" transform=\"rotate(270, 12, 300)\">\nabcdefghijklmnopqrstuvwxyz0123\n</text>\n"
        + &panel
        + "</svg>";
    let v = violations(&rotated, Print::Single);
    assert!(v.len() == 1 && v[0].contains("extends"), "{v:?}");
}

/// `FATHOM_AUDIT_SVG=DIR`: report the violations of every SVG in DIR (single-column rule
/// unless the canvas is wider than 1100 px); a way to audit figures made elsewhere.
#[test]
fn audit_directory_from_env() {
    let Some(dir) = std::env::var_os("FATHOM_AUDIT_SVG") else {
        return;
    };
    let mut entries: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("audit dir")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "svg"))
        .collect();
    entries.sort();
    let mut bad = 0;
    for p in entries {
        let svg = std::fs::read_to_string(&p).unwrap();
        let (w, _) = canvas(&svg);
        let print = if w > 1100.0 {
            Print::Double
        } else {
            Print::Single
        };
        let v = violations(&svg, print);
        eprintln!("{}: {} violations", p.display(), v.len());
        for line in v.iter().take(8) {
            eprintln!("  {line}");
        }
        bad += usize::from(!v.is_empty());
    }
    eprintln!("{bad} figures with violations");
}
