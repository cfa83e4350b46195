//! Allocation on a loaded vehicle model: limits from the model's thrust map, the QP and
//! inverse allocators built from the model's configuration matrix, thrust inversion of the
//! result.

use model_spec::Model;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use verify::allocation::{
    limits_for_model, model_limits, thrust_limits, Allocator, InverseAllocator, LimitNodes,
    LimitTable, QpSettings, Saturation, TABLE_STEP,
};
use verify::invert_thrust;
use verify::{load_model, Backend};

fn specs() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs")
}

/// The testbed spec with `max_speed = 50.0` on every thruster, in a fresh directory per call
/// (tests run in parallel threads: a shared file could be read half-written).
fn limited_testbed() -> PathBuf {
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir =
        std::env::temp_dir().join(format!("fathom-alloc-model-{}-{call}", std::process::id()));
    std::fs::create_dir_all(dir.join("propellers")).unwrap();
    std::fs::copy(
        specs().join("propellers/wageningen-b4-70-pd1.0.toml"),
        dir.join("propellers/wageningen-b4-70-pd1.0.toml"),
    )
    .unwrap();
    let text = std::fs::read_to_string(specs().join("testbed_auv.toml")).unwrap();
    let mut out = String::new();
    for line in text.lines() {
        out.push_str(line);
        out.push('\n');
        if line.trim_start().starts_with("diameter =") {
            out.push_str("max_speed = 50.0\n");
        }
    }
    let path = dir.join("testbed_limited.toml");
    std::fs::write(&path, out).unwrap();
    path
}

/// Eq. 10 from the validated model's data, independent of the backends.
fn thrust_from_spec(m: &Model, k: usize) -> impl Fn(f64, f64) -> f64 + '_ {
    move |n: f64, va: f64| {
        let t = &m.thrusters[k];
        let d = t.four_quadrant().unwrap().diameter;
        let vr = 0.7 * PI * n * d;
        t.four_quadrant().unwrap().propeller.ct(va.atan2(vr)) * PI / 8.0
            * m.environment.water_density
            * (va * va + vr * vr)
            * d
            * d
    }
}

#[test]
fn model_limits_match_the_spec_propeller() {
    let spec = limited_testbed();
    let model = load_model(&spec, Some(Backend::Interpreter)).unwrap();
    let data = model_spec::load(&spec).unwrap();
    for &va in &[-1.0, 0.0, 0.7, 3.0] {
        for k in 0..3 {
            let got = limits_for_model(model.as_ref(), k, va).unwrap();
            let want = thrust_limits(&thrust_from_spec(&data, k), 50.0, va);
            assert!(
                (got.0 - want.0).abs() < 1e-9 && (got.1 - want.1).abs() < 1e-9,
                "k {k} va {va}: {got:?} vs {want:?}"
            );
        }
    }
    // The shipped testbed has no speed limits: none in the spec, and the allocation's limits
    // are those of the thrust inversion's speed cap.
    let free = load_model(&specs().join("testbed_auv.toml"), None).unwrap();
    let free_data = model_spec::load(&specs().join("testbed_auv.toml")).unwrap();
    assert_eq!(limits_for_model(free.as_ref(), 1, 0.0), None);
    let mut l = [(0.0, 0.0); 3];
    model_limits(free.as_ref(), &[0.0; 3], &mut l);
    for (k, got) in l.iter().enumerate() {
        let want = thrust_limits(
            &thrust_from_spec(&free_data, k),
            verify::DEFAULT_MAX_SPEED,
            0.0,
        );
        assert!(
            (got.0 - want.0).abs() < 1e-9 * want.0.abs() && (got.1 - want.1).abs() < 1e-9 * want.1,
            "k {k}: {got:?} vs {want:?}"
        );
    }
}

/// The O(1) limit table against the exact search, on the shipped limited testbed (compiled)
/// over inflows off the table's grid, in an order that revisits cells: equal to 1e-9 N for
/// |V_a| ≤ 3 m/s,
/// never outside the exact interval (a limit the thruster reaches), and within the stated
/// bound 2 L_V h. Inflows up to ±15 m/s include cells whose extremes are interior (the
/// reverse-flow quadrants), so the refinement path is exercised, not only ±n_max.
#[test]
fn limit_table_matches_the_exact_search() {
    let model = load_model(&specs().join("testbed_auv_limited.toml"), None).unwrap();
    let mut table = LimitTable::new(model.as_ref());
    let (mut interior, mut queries) = (0, 0);
    for pass in 0..2 {
        for i in 0..3001 {
            let va = -15.0 + 0.01 * i as f64 + 0.0037 * pass as f64;
            for k in 1..3 {
                let exact = limits_for_model(model.as_ref(), k, va).unwrap();
                let got = table.limits(model.as_ref(), k, va).unwrap();
                // L_V = max |∂T/∂V_a| at this inflow over the speed range, sampled.
                let l_v = (0..=100)
                    .map(|j| model.dthrust(k, -50.0 + j as f64, va).1.abs())
                    .fold(0.0, f64::max);
                let bound = 2.0 * 1.5 * l_v * TABLE_STEP;
                for (g, e, sign) in [(got.0, exact.0, 1.0), (got.1, exact.1, -1.0)] {
                    // 1e-9 N over the inflows a vehicle meets; beyond, within the bound.
                    assert!(
                        (g - e).abs() <= 1e-9 || va.abs() > 3.0,
                        "k {k} va {va}: {got:?} vs exact {exact:?}"
                    );
                    assert!(
                        (g - e) * sign >= -1e-12,
                        "outside the exact interval at {va}"
                    );
                    assert!((g - e).abs() <= bound);
                }
                let ends = [model.thrust(k, 50.0, va), model.thrust(k, -50.0, va)];
                if exact.1 > ends[0].max(ends[1]) + 1e-9 || exact.0 < ends[0].min(ends[1]) - 1e-9 {
                    interior += 1;
                }
                queries += 1;
            }
        }
    }
    assert!(
        interior > 100,
        "{interior} of {queries} queries had an interior extreme"
    );
    // No limit in the spec: the inversion's speed cap, as model_limits.
    let free = load_model(&specs().join("testbed_auv.toml"), None).unwrap();
    let mut t = LimitTable::new(free.as_ref());
    let mut exact = [(0.0, 0.0); 3];
    model_limits(free.as_ref(), &[0.3; 3], &mut exact);
    let got = t.limits(free.as_ref(), 1, 0.3).unwrap();
    assert!(
        (got.0 - exact[1].0).abs() < 1e-6 * exact[1].0.abs()
            && (got.1 - exact[1].1).abs() < 1e-6 * exact[1].1,
        "{got:?} vs {:?}",
        exact[1]
    );
    // Non-finite inflow: NaN, as the exact search.
    assert!(table
        .limits(model.as_ref(), 1, f64::NAN)
        .unwrap()
        .0
        .is_nan());
}

/// Tables that share their nodes (`LimitTable::sharing`, as the runs of a Monte Carlo study
/// on one nominal model do, in parallel) give every query the bits a table of its own gives,
/// whatever the order of the queries and whichever table computed a node first; a second
/// table over the same inflows computes no node the first did not (the shared store does not
/// grow), and a table of its own fills the same number of nodes.
#[test]
fn shared_limit_nodes_change_no_result() {
    let model = load_model(&specs().join("testbed_auv_limited.toml"), None).unwrap();
    let m = model.as_ref();
    // Inflows in [−4, 4] m/s off the grid, with interior extremes among them.
    let inflows: Vec<f64> = (0..400).map(|i| -4.0 + 0.02 * i as f64 + 0.0031).collect();
    let nodes = std::sync::Arc::new(LimitNodes::new());
    let mut first = LimitTable::sharing(m, nodes.clone());
    let mut own = LimitTable::new(m);
    for &va in &inflows {
        for k in 1..3 {
            let a = first.limits(m, k, va).unwrap();
            let b = own.limits(m, k, va).unwrap();
            assert_eq!(
                (a.0.to_bits(), a.1.to_bits()),
                (b.0.to_bits(), b.1.to_bits())
            );
        }
    }
    let filled = nodes.len();
    assert!(filled > 0);
    // Per thruster, the nodes i and i + 1 of every inflow's cell, i = ⌊V_a / h⌋.
    let cells: std::collections::BTreeSet<i64> = inflows
        .iter()
        .flat_map(|va| {
            let i = (va / TABLE_STEP).floor() as i64;
            [i, i + 1]
        })
        .collect();
    assert_eq!(filled, 2 * cells.len());
    // A second table, the inflows in reverse order and a thruster at a time: the same bits
    // as a fresh table of its own, and no new node in the shared store.
    let mut second = LimitTable::sharing(m, nodes.clone());
    for k in [2, 1] {
        let mut fresh = LimitTable::new(m);
        for &va in inflows.iter().rev() {
            let a = second.limits(m, k, va).unwrap();
            let b = fresh.limits(m, k, va).unwrap();
            assert_eq!(
                (a.0.to_bits(), a.1.to_bits()),
                (b.0.to_bits(), b.1.to_bits())
            );
        }
    }
    assert_eq!(nodes.len(), filled);
}

#[test]
fn qp_on_the_model_then_thrust_inversion() {
    let spec = limited_testbed();
    let model = load_model(&spec, Some(Backend::Interpreter)).unwrap();
    let fixed = [true, false, false];
    let va = [0.4, -0.2, 0.3];
    let mut limits = [(0.0, 0.0); 3];
    model_limits(model.as_ref(), &va, &mut limits);
    let tp = model.thrust(0, 12.5, va[0]);
    let fixed_thrust = [tp, 0.0, 0.0];
    let mut qp = Allocator::for_model(model.as_ref(), &fixed, QpSettings::default()).unwrap();
    let mut inv = InverseAllocator::for_model(model.as_ref(), &[true, false, false]);
    // 3 DOF with p fixed: B_free is 3×2, so the inverse does not apply.
    assert!(inv.is_err());
    for &(z, m) in &[(-10.0, 2.0), (15.0, -4.0), (-90.0, 0.0), (0.0, 40.0)] {
        let a = qp.solve(&[0.0, z, m], &limits, &fixed_thrust).unwrap();
        for k in 1..3 {
            let t = a.thrusts[k];
            assert!(t >= limits[k].0 && t <= limits[k].1);
            let n = invert_thrust(model.as_ref(), k, t, va[k], 0.0).unwrap();
            assert!(n.abs() <= 50.0 + 1e-9);
            assert!(
                (model.thrust(k, n, va[k]) - t).abs() < 1e-6,
                "k {k}: T({n}) != {t}"
            );
        }
        // Attainable demands are met (to the slack bias); others saturate.
        if a.saturated[1..].iter().all(|s| *s == Saturation::None) {
            assert!(
                a.slack[1].abs() < 1e-3 && a.slack[2].abs() < 1e-3,
                "({z}, {m}): {:?}",
                a.slack
            );
        } else {
            assert!(a.slack[1].abs() + a.slack[2].abs() > 1.0);
        }
    }
    // The 2-DOF inverse view: heave/pitch rows of the model's B only, main thruster left out.
    let mut b = vec![0.0; 9];
    model.configuration_matrix(&mut b);
    assert_eq!(&b[3..], &[0.0, -1.0, -1.0, 0.0, 0.585, -0.585]);
    inv = InverseAllocator::new(
        &[b[4], b[5], b[7], b[8]],
        2,
        &[verify::allocation::ThrusterRole::Free {
            weight: 1.0,
            bounded: true,
        }; 2],
    );
    let a = inv
        .unwrap()
        .solve(&[-10.0, 2.0], &limits[1..], &[0.0; 2])
        .unwrap();
    assert!((a.thrusts[0] - (5.0 + 2.0 / 1.17)).abs() < 1e-12);
}
