//! Saturation in the simulator: with `allocation = "inverse"` a demand beyond a thruster's speed limit
//! used to stop the run ("thruster 4: thrust −53.4 N … not reachable with |n| ≤ 60 rev/s";
//! the shipped BlueROV2 hold scenario died at t = 0.45 s). The simulator clamps to the limit,
//! logs the time each thruster spent saturated, and names thrusters by name.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(p)
}

#[test]
fn bluerov2_hold_completes_with_saturated_time_per_thruster() {
    let model = verify::load_model(&root("specs/bluerov2_heavy.toml"), None).unwrap();
    let sc = verify::scenario::load(&root("scenarios/stability/bluerov2_hold.toml")).unwrap();
    let mut any = false;
    for c in &sc.controllers {
        let log = verify::sim::simulate(model.as_ref(), &sc, c).expect("the run completes");
        // Full length: duration / step + 1 samples.
        assert_eq!(log.t.len(), 1001, "{}", c.name);
        assert_eq!(log.saturated_time.len(), log.thruster_names.len());
        for (k, name) in log.thruster_names.iter().enumerate() {
            let time = log.saturated_time[k];
            assert!((0.0..=sc.duration + 1e-9).contains(&time), "{name}: {time}");
            // Independently from the log: a saturated thruster ran at exactly its limit
            // (58 rev/s in the spec) for at least as many steps as it was counted.
            let at_limit = log.speed.iter().filter(|n| n[k].abs() == 58.0).count();
            let counted = (time / sc.step).round() as usize;
            assert!(
                at_limit >= counted,
                "{name}: {at_limit} rows at the limit, {counted} counted"
            );
            match log.first_saturation[k] {
                Some(first) => {
                    any = true;
                    assert!(time > 0.0);
                    assert_eq!(first.speed.abs(), 58.0);
                    // Clamped: the demand is beyond what the limit gives, in its direction.
                    assert!(first.demand.abs() > first.thrust.abs(), "{first:?}");
                    assert_eq!(first.demand.signum(), first.thrust.signum());
                }
                None => assert_eq!(time, 0.0),
            }
        }
    }
    assert!(
        any,
        "the scenario saturates some thruster (it used to abort at t = 0.45 s)"
    );
}

#[test]
fn simulate_cli_reports_saturation_by_thruster_name() {
    let out = std::env::temp_dir().join(format!("fathom-sat-{}", std::process::id()));
    let run = |json: bool| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_fathom"));
        c.arg("simulate")
            .arg(root("specs/bluerov2_heavy.toml"))
            .arg(root("scenarios/stability/bluerov2_hold.toml"))
            .arg("--out")
            .arg(&out);
        if json {
            c.arg("--json");
        }
        c.output().unwrap()
    };
    let o = run(false);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("saturated for") && text.contains("thruster `t"),
        "{text}"
    );
    let o = run(true);
    assert_eq!(o.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let mut total = 0.0;
    for (_, r) in v
        .as_object()
        .unwrap()
        .iter()
        .filter(|(k, _)| *k != "backend")
    {
        let s = r["saturated_time"]
            .as_object()
            .expect("saturated_time by name");
        assert_eq!(s.len(), 8);
        assert!(s.contains_key("t5_vert_front_starboard"));
        total += s.values().map(|x| x.as_f64().unwrap()).sum::<f64>();
    }
    assert!(total > 0.0);
}
