//! Scenario parsing: the paper's numbers, and refusal of bad scenarios with positions.

use std::path::Path;
use verify::control::{AccelRealization, FlConfig, UdeConfig};
use verify::scenario::{parse_str, Allocation, Evaluation, Uncontrolled};

fn paper() -> verify::scenario::Scenario {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper.toml");
    verify::scenario::load(&p).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn paper_toml_has_eq_27_to_31() {
    let s = paper();
    assert_eq!((s.duration, s.step), (120.0, 0.01));
    assert_eq!(s.evaluation, Evaluation::Zoh);
    assert_eq!(s.uncontrolled, Uncontrolled::Constrained);
    let z = s.reference("z").unwrap();
    // Eq. 27
    for (t, v) in [
        (0.0, 5.0),
        (39.99, 5.0),
        (40.0, 2.0),
        (79.99, 2.0),
        (80.0, 1.0),
        (120.0, 1.0),
    ] {
        assert_eq!(z.sample(t), (v, 0.0, 0.0), "t = {t}");
    }
    // Eq. 28
    assert_eq!(s.reference("theta").unwrap().sample(60.0), (0.0, 0.0, 0.0));
    // Eq. 29
    let dz = s.disturbance(model_spec::Dof::Heave).unwrap();
    assert_eq!(
        (dz.constant, dz.amplitude, dz.omega, dz.phase),
        (5.0, 10.0, 0.2, 0.0)
    );
    let dt = s.disturbance(model_spec::Dof::Pitch).unwrap();
    assert_eq!((dt.constant, dt.amplitude), (2.0, 0.0));
    assert!(s.disturbance(model_spec::Dof::Surge).is_none());
    // Section IV: main thruster at 12.5 rev/s; Eq. 8 inverted.
    assert_eq!(s.fixed_speed_of("p"), Some(12.5));
    assert_eq!(s.allocation.value, Allocation::Inverse);
    // Eq. 30, 31
    assert_eq!(
        s.controlled
            .iter()
            .map(|c| c.value.name())
            .collect::<Vec<_>>(),
        ["heave", "pitch"]
    );
    let fl_spec = &s.controllers[0];
    assert_eq!((fl_spec.name.as_str(), fl_spec.kind.as_str()), ("fl", "fl"));
    let fl = fl_spec
        .config_as::<FlConfig>()
        .expect("an FL configuration");
    assert_eq!(
        (
            fl.gains[0].k_p,
            fl.gains[0].k_d,
            fl.gains[1].k_p,
            fl.gains[1].k_d
        ),
        (1.0, 2.5, 1.0, 2.0)
    );
    let ude_spec = &s.controllers[1];
    assert_eq!(
        (ude_spec.name.as_str(), ude_spec.kind.as_str()),
        ("alpha_ude", "alpha_ude")
    );
    let ude = ude_spec
        .config_as::<UdeConfig>()
        .expect("an α-UDE configuration");
    assert_eq!(ude.acceleration, AccelRealization::Exact);
    assert_eq!(
        (
            ude.gains[0].k_p,
            ude.gains[0].k_d,
            ude.gains[1].k_p,
            ude.gains[1].k_d
        ),
        (1.0, 2.5, 1.0, 2.0)
    );
    assert_eq!(
        (
            ude.filter[0].tau_d,
            ude.filter[0].alpha,
            ude.filter[1].tau_d,
            ude.filter[1].alpha
        ),
        (2.5, 0.9, 2.5, 0.85)
    );
}

const BASE: &str = "duration = 10.0\nstep = 0.01\ncontrolled = [\"heave\", \"pitch\"]\n";
const CTRL: &str = "[[controller]]\ntype = \"fl\"\ngains.heave = { k_p = 1.0, k_d = 2.5 }\ngains.pitch = { k_p = 1.0, k_d = 2.0 }\n";

fn err(text: &str) -> verify::scenario::ScenarioError {
    match parse_str(text, Path::new("bad.toml")) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e,
    }
}

#[test]
fn nan_disturbance_is_refused_with_its_line() {
    let text = format!("{BASE}[disturbance.heave]\nconstant = 5.0\namplitude = nan\n{CTRL}");
    let e = err(&text);
    assert_eq!(e.line, 6, "{e}");
    assert_eq!(e.field, "disturbance.heave.amplitude");
    assert!(e.message.contains("finite"), "{e}");
    assert!(e.to_string().starts_with("bad.toml:6:"), "{e}");
}

#[test]
fn bad_scenarios_are_refused() {
    let cases: Vec<(String, &str, usize)> = vec![
        (format!("duration = 10.0\nstep = 0.0\ncontrolled = [\"heave\"]\n{CTRL}"), "step", 2),
        (format!("duration = -1.0\nstep = 0.01\ncontrolled = [\"heave\"]\n{CTRL}"), "duration", 1),
        (format!("duration = inf\nstep = 0.01\ncontrolled = [\"heave\"]\n{CTRL}"), "duration", 1),
        (format!("{BASE}[disturbance.hover]\nconstant = 1.0\n{CTRL}"), "disturbance.hover", 4),
        (format!("{BASE}[thrusters]\nfixed_speed = {{ p = nan }}\n{CTRL}"), "thrusters.fixed_speed.p", 5),
        (format!("{BASE}[[reference.depth]]\nfrom = 0.0\nvalue = 1.0\n{CTRL}"), "reference.depth", 4),
        (format!("{BASE}[[reference.z]]\nfrom = 5.0\nvalue = 1.0\n[[reference.z]]\nfrom = 1.0\nvalue = 2.0\n{CTRL}"), "reference.z[1].from", 8),
        (format!("{BASE}bogus = 1\n{CTRL}"), "bogus", 4),
        (format!("duration = 10.0\ncontrolled = [\"heave\", \"pitch\"]\n{CTRL}"), "step", 1),
        (format!("{BASE}[[controller]]\ntype = \"fl\"\ngains.heave = {{ k_p = 1.0, k_d = 2.5 }}\n"), "controller[0].gains.pitch", 6),
        (format!("{BASE}[[controller]]\ntype = \"alpha_ude\"\ngains.heave = {{ k_p = 1.0, k_d = 2.5 }}\ngains.pitch = {{ k_p = 1.0, k_d = 2.0 }}\nfilter.heave = {{ tau_d = 0.0, alpha = 0.9 }}\nfilter.pitch = {{ tau_d = 2.5, alpha = 0.85 }}\n"), "controller[0].filter.heave.tau_d", 8),
        (format!("{BASE}[[controller]]\ntype = \"lqr\"\ngains.heave = {{ k_p = 1.0, k_d = 2.5 }}\n"), "controller[0].type", 5),
        (format!("{BASE}{CTRL}[[controller]]\ntype = \"fl\"\ngains.heave = {{ k_p = 1.0, k_d = 2.5 }}\ngains.pitch = {{ k_p = 1.0, k_d = 2.0 }}\n"), "controller[1].name", 8),
        (format!("{BASE}controller_evaluation = \"sometimes\"\n{CTRL}"), "controller_evaluation", 4),
        // Each controller reads its own table: keys of another controller type are unknown
        // here, refused at the key.
        (format!("{BASE}{CTRL}filter.heave = {{ tau_d = 2.5, alpha = 0.9 }}\n"), "controller[0].filter", 8),
        (format!("{BASE}[[controller]]\ntype = \"fl\"\nacceleration = \"exact\"\ngains.heave = {{ k_p = 1.0, k_d = 2.5 }}\ngains.pitch = {{ k_p = 1.0, k_d = 2.0 }}\n"), "controller[0].acceleration", 6),
        (format!("{BASE}[[controller]]\ntype = \"alpha_ude\"\ngains.heave = {{ k_p = 1.0, k_d = 2.5 }}\ngains.pitch = {{ k_p = 1.0, k_d = 2.0 }}\n"), "controller[0].filter", 4),
        (format!("{BASE}[[controller]]\ntype = \"alpha_ude\"\nacceleration = \"filtered\"\ngains.heave = {{ k_p = 1.0, k_d = 2.5 }}\ngains.pitch = {{ k_p = 1.0, k_d = 2.0 }}\nfilter.heave = {{ tau_d = 2.5, alpha = 0.9 }}\nfilter.pitch = {{ tau_d = 2.5, alpha = 0.0 }}\n"), "controller[0].filter.pitch.alpha", 10),
        (format!("{BASE}[[controller]]\ntype = \"fl\"\ngains.heave = {{ k_p = 1.0, k_d = 2.5, k_i = 0.1 }}\ngains.pitch = {{ k_p = 1.0, k_d = 2.0 }}\n"), "controller[0].k_i", 6),
        (format!("{BASE}[[controller]]\ntype = 3\n"), "controller[0].type", 5),
    ];
    for (text, field, line) in cases {
        let e = err(&text);
        assert_eq!(e.field, field, "{e}\n{text}");
        assert_eq!(e.line, line, "{e}\n{text}");
        assert!(e.column >= 1);
    }
}

#[test]
fn negative_gains_are_accepted() {
    let text = format!("{BASE}[[controller]]\ntype = \"fl\"\ngains.heave = {{ k_p = -1.0, k_d = 2.5 }}\ngains.pitch = {{ k_p = 1.0, k_d = -2.0 }}\n");
    let s = parse_str(&text, Path::new("ok.toml")).unwrap();
    let fl = s.controllers[0].config_as::<FlConfig>().unwrap();
    assert_eq!(fl.gains[0].k_p, -1.0);
}

#[test]
fn model_dependent_names_are_checked_with_positions() {
    use fathom_tests::reference::ReferenceTestbed;
    use verify::PlantExt;
    let m = ReferenceTestbed::paper();
    let text = format!("{BASE}[disturbance.sway]\nconstant = 1.0\n{CTRL}");
    let s = parse_str(&text, Path::new("m.toml")).unwrap();
    let e = s
        .check_model(&m.dofs(), &m.state_names(), &m.thruster_names())
        .unwrap_err();
    assert_eq!((e.line, e.field.as_str()), (4, "disturbance.sway"));
    let text = format!("{BASE}[thrusters]\nfixed_speed = {{ main = 12.5 }}\n{CTRL}");
    let s = parse_str(&text, Path::new("m.toml")).unwrap();
    let e = s
        .check_model(&m.dofs(), &m.state_names(), &m.thruster_names())
        .unwrap_err();
    assert_eq!(
        (e.line, e.field.as_str()),
        (5, "thrusters.fixed_speed.main")
    );
    // All thrusters free with 2 controlled DOFs: inverse allocation is not square.
    let s = parse_str(&format!("{BASE}{CTRL}"), Path::new("m.toml")).unwrap();
    assert!(verify::sim::simulate(&m, &s, &s.controllers[0]).is_err());
}

#[test]
fn ramp_and_table_example_runs_and_tracks() {
    use fathom_tests::reference::ReferenceTestbed;
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/depth_ramp.toml");
    let s = verify::scenario::load(&p).unwrap_or_else(|e| panic!("{e}"));
    let z = s.reference("z").unwrap();
    assert_eq!(z.sample(5.0), (1.0, 0.2, 0.0));
    assert_eq!(z.sample(20.0), (3.0, 0.0, 0.0));
    let th = s.reference("theta").unwrap();
    let (v, dv, _) = th.sample(25.0);
    assert!((v - 0.05).abs() < 1e-12 && (dv - 0.01).abs() < 1e-12);
    let logs =
        verify::sim::simulate_all(&ReferenceTestbed::paper(), &s).unwrap_or_else(|e| panic!("{e}"));
    for l in &logs {
        let last = l.x.last().unwrap();
        // At t = 60 s the references are 3 m and 0 rad (held since 50 s).
        assert!(
            (last[1] - 3.0).abs() < 0.1,
            "{}: z = {}",
            l.controller,
            last[1]
        );
        assert!(last[2].abs() < 0.02, "{}: θ = {}", l.controller, last[2]);
    }
}

/// Controller names become file names: only identifiers of at most 64 characters, refused
/// with the name's own position.
#[test]
fn controller_names_must_be_identifiers() {
    let long_ok = "a".repeat(64);
    let long_bad = "a".repeat(65);
    for bad in [
        "../escaped",
        "1abc",
        "",
        "a-b",
        "fl alpha",
        "é",
        long_bad.as_str(),
    ] {
        let text = format!(
            "{BASE}[[controller]]\nname = \"{bad}\"\ntype = \"fl\"\ngains.heave = {{ k_p = 1.0, k_d = 2.5 }}\ngains.pitch = {{ k_p = 1.0, k_d = 2.0 }}\n"
        );
        let e = err(&text);
        assert_eq!(e.field, "controller[0].name", "{bad:?}: {e}");
        assert_eq!((e.line, e.column), (5, 8), "{bad:?}: {e}");
        assert!(e.message.contains("not an identifier"), "{bad:?}: {e}");
    }
    for good in ["_x", "fl_2", "ALPHA", long_ok.as_str()] {
        let text = format!(
            "{BASE}[[controller]]\nname = \"{good}\"\ntype = \"fl\"\ngains.heave = {{ k_p = 1.0, k_d = 2.5 }}\ngains.pitch = {{ k_p = 1.0, k_d = 2.0 }}\n"
        );
        let s = parse_str(&text, Path::new("ok.toml")).unwrap_or_else(|e| panic!("{good}: {e}"));
        assert_eq!(s.controllers[0].name, good);
    }
}

/// The unknown-type message lists exactly the registered controllers.
#[test]
fn unknown_controller_type_lists_the_registry() {
    let text = format!("{BASE}[[controller]]\ntype = \"lqr\"\ngains.heave = {{ k_p = 1.0, k_d = 2.5 }}\ngains.pitch = {{ k_p = 1.0, k_d = 2.0 }}\n");
    let e = err(&text);
    let names: Vec<&str> = verify::scenario::CONTROLLERS
        .iter()
        .map(|c| c.kind)
        .collect();
    assert_eq!(
        names,
        [
            "fl",
            "alpha_ude",
            "pid",
            "pd_restoring",
            "nonlinear_pid",
            "sliding_mode"
        ]
    );
    assert!(
        e.message
            .contains("unknown controller type `lqr` (expected \"fl\", \"alpha_ude\", \"pid\", \"pd_restoring\", \"nonlinear_pid\" or \"sliding_mode\")"),
        "{e}"
    );
}

#[test]
fn scenario_files_that_are_not_regular_or_not_utf8_are_refused() {
    // /dev/zero would be read for gigabytes and a FIFO would block forever: both are refused
    // before reading, as spec files are (model_spec::read_input_file).
    let e = verify::scenario::load(Path::new("/dev/zero")).unwrap_err();
    assert!(e.message.contains("not a regular file"), "{e}");
    let dir = std::env::temp_dir().join(format!("fathom-scenario-io-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let fifo = dir.join("fifo.toml");
    if std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .map(|s| s.success())
        .unwrap_or(false)
    {
        let e = verify::scenario::load(&fifo).unwrap_err();
        assert!(e.message.contains("not a regular file"), "{e}");
    }
    // Invalid UTF-8 on line 3, column 8 (a scenario used to get no position for it).
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, b"name = \"x\"\nduration = 1.0\nstep = \xff0.01\n").unwrap();
    let e = verify::scenario::load(&bad).unwrap_err();
    assert_eq!((e.line, e.column), (3, 8), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}
