//! Verify a controller of your own with Fathom's library, as `fathom simulate` and `fathom
//! stability` verify the built-in ones: simulate it on a scenario, linearize the closed loop
//! at the trim, judge its eigenvalues against the poles the law declares, compute its
//! saturation margins, print the report and exit with the verdict's code (0 pass, 1 the
//! verdict failed, 2 bad input).
//!
//! `cargo run --release -p own-controller -- [SPEC SCENARIO]` (default: the testbed AUV on
//! the paper's scenario, from the repository root).

use own_controller::PolePlacement;
use std::path::{Path, PathBuf};
use verify::control::Controller;
use verify::stability::{
    analyse_law_loops, ideal_actuator_model, saturation_margins, Criteria, OperatingPoint,
};

/// The designed poles per controlled DOF (heave, pitch), 1/s.
const POLES: [[f64; 3]; 2] = [[-0.5, -1.0, -2.0], [-0.6, -1.0, -1.5]];

fn law(structure: verify::control::Structure) -> Box<dyn Controller> {
    match PolePlacement::new("pole_placement", structure, &POLES) {
        Ok(law) => Box::new(law),
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    }
}

fn run(spec: &Path, scenario: &Path) -> Result<bool, Box<dyn std::error::Error>> {
    let spec_model = model_spec::load(spec)?;
    let model = verify::model_on(&spec_model, None)?;
    // With motor lag the design is judged on the design loop (every lag taken to 0).
    let ideal = ideal_actuator_model(&spec_model, true)?;
    let scenario = verify::scenario::load(scenario)?;

    let log = verify::sim::simulate_law(model.as_ref(), &scenario, law)?;
    let m = verify::metrics::compute(&log);
    println!("pole placement on {}:", scenario.name);
    for (dof, j) in &m.tracking {
        println!("  J_{dof} = {j:.3}");
    }
    println!("  J_E = {:.3}, E_total = {:.3} kW·s", m.j_e, m.e_total_kws);

    let setup = verify::sim::Setup::new(model.as_ref(), &scenario)?;
    let at = OperatingPoint::at_start(&setup);
    let loops = analyse_law_loops(
        model.as_ref(),
        model.as_ref(),
        ideal.as_deref(),
        &scenario,
        &at,
        &Criteria::default(),
        &law,
    )?;
    let (cl, a) = (&loops.real, &loops.analysis);
    println!("stability at the trim of t = 0:");
    for mode in &a.modes {
        println!(
            "  {:>6} {:?}: λ = {:+.6} {:+.6}i, designed {:+.6} {:+.6}i, |error| = {:.1e}",
            mode.dof, mode.kind, mode.re, mode.im, mode.designed_re, mode.designed_im, mode.error
        );
    }
    if let Some(d) = &loops.design {
        println!(
            "  design loop ({}): reproduces the design: {}",
            d.idealized.join("; "),
            d.analysis.matches_design
        );
    }
    println!(
        "  spectral abscissa {:.4} 1/s; stable: {}; reproduces the design: {}",
        a.spectral_abscissa,
        a.stable,
        loops.reproduces_design()
    );
    let design_failures = loops.design.iter().flat_map(|d| &d.analysis.failures);
    for f in a.failures.iter().chain(design_failures) {
        println!("  fail: {f}");
    }
    let margins = saturation_margins(cl)?;
    if margins.headroom.is_finite() {
        println!(
            "saturation margins (headroom at the trim {:.3} N):",
            margins.headroom
        );
        let show = |d: &verify::stability::Directed| {
            d.margin
                .map_or_else(|| "unbounded".to_string(), |m| format!("{m:.4}"))
        };
        for d in &margins.dofs {
            println!(
                "  {}: disturbance +{} / −{} {}; reference step +{} / −{} {}",
                d.dof,
                show(&d.disturbance_plus),
                show(&d.disturbance_minus),
                d.disturbance_unit,
                show(&d.step_plus),
                show(&d.step_minus),
                d.step_unit
            );
        }
    } else {
        println!("saturation margins: none (no free thruster has a speed limit)");
    }
    let pass = a.pass && loops.design.as_ref().is_none_or(|d| d.analysis.pass);
    println!("verdict: {}", if pass { "pass" } else { "fail" });
    Ok(pass)
}

fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (spec, scenario) = match args.as_slice() {
        [] => (
            root.join("specs/testbed_auv.toml"),
            root.join("scenarios/paper.toml"),
        ),
        [s, c] => (PathBuf::from(s), PathBuf::from(c)),
        _ => {
            eprintln!("usage: own-controller [SPEC SCENARIO]");
            std::process::exit(2);
        }
    };
    match run(&spec, &scenario) {
        Ok(true) => {}
        Ok(false) => std::process::exit(1),
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    }
}
