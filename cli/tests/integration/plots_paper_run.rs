//! `verify::plots` on real simulator output: the paper scenario (`scenarios/paper.toml`) on
//! the testbed AUV, both controllers, through `paper_figures`.

use std::path::{Path, PathBuf};

use fathom_cli::plots::paper_figures;
use verify::sim::SimLog;

fn out_dir() -> PathBuf {
    let parent =
        std::env::var_os("FATHOM_PLOTS_DIR").map_or_else(std::env::temp_dir, PathBuf::from);
    let dir = parent.join(format!("fathom-plots-{}-paper-run", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn speed_of(log: &SimLog, thruster: &str) -> Vec<f64> {
    let i = log.thruster_index(thruster).expect("thruster");
    log.speed.iter().map(|r| r[i]).collect()
}

#[test]
fn paper_scenario_figures() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let model = verify::load_model(&root.join("specs/testbed_auv.toml"), None).expect("model");
    let scenario = verify::scenario::load(&root.join("scenarios/paper.toml")).expect("scenario");
    let logs = verify::sim::simulate_all(model.as_ref(), &scenario).expect("simulation");
    let runs: Vec<&SimLog> = logs.iter().collect();
    assert_eq!(runs.len(), 2, "FL and α-UDE");

    // The data behind Fig. 6's selection: the main thruster `p` runs at the scenario's fixed
    // 12.5 rev/s throughout, the vertical thrusters vary.
    for log in &runs {
        assert!(speed_of(log, "p").iter().all(|&n| n == 12.5));
        let vf = speed_of(log, "vf");
        assert!(vf.iter().any(|&n| (n - vf[0]).abs() > 1.0));
    }

    let files = paper_figures(&runs, &out_dir()).expect("figures");
    let svg: Vec<String> = files
        .iter()
        .map(|p| std::fs::read_to_string(p).expect("read"))
        .collect();
    assert_eq!(svg.len(), 5, "{files:?}");
    // Figs. 4–6 compare both controllers; Fig. 7 shows only the estimating one. (plotters
    // writes each text element's content on a line of its own.)
    assert!(svg
        .iter()
        .all(|s| s.starts_with("<svg") && s.contains("α-UDE")));
    assert!(
        svg[..4].iter().all(|s| s.contains("\nFL\n")),
        "FL legend missing"
    );
    let fig6 = &svg[3];
    for text in [
        "T_vf (N)",
        "T_va (N)",
        "n_vf (rev/s)",
        "n_va (rev/s)",
        "τ_heave (N)",
        "τ_pitch (N·m)",
    ] {
        assert!(fig6.contains(text), "Fig. 6 lacks `{text}`");
    }
    assert!(
        !fig6.contains("T_p ") && !fig6.contains("n_p "),
        "fixed-speed main thruster shown"
    );
    // Only α-UDE estimates (FL logs d_hat = 0).
    let fig7 = &svg[4];
    assert!(fig7.contains("estimate d̂_heave (α-UDE)") && !fig7.contains("(FL)"));
}
