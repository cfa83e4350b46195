//! Pseudo-inverse allocation (`allocation = "pseudo_inverse"`): the map is nalgebra's
//! Moore–Penrose pseudo-inverse of B[controlled, free] on the BlueROV2 Heavy (4 vertical
//! thrusters for heave, roll and pitch), the QP gives the same speeds while no limit is
//! active, the closed loop reproduces the designed poles, and a thrust beyond its limit is
//! clipped, with the linearization holding that thruster at its limit speed.

use nalgebra::DMatrix;
use std::path::{Path, PathBuf};
use verify::scenario::Scenario;
use verify::sim::Setup;
use verify::stability::{analyse, ClosedLoop, Criteria, OperatingPoint};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn load(spec: &str, scenario: &str) -> (Box<dyn verify::VehicleModel>, Scenario) {
    let model = verify::load_model(&root().join(spec), None).unwrap();
    let sc = verify::scenario::load(&root().join(scenario)).unwrap();
    (model, sc)
}

#[test]
fn the_map_is_the_moore_penrose_pseudo_inverse() {
    let (model, sc) = load(
        "specs/bluerov2_heavy.toml",
        "scenarios/stability/bluerov2_pinv_hold.toml",
    );
    let s = Setup::new(model.as_ref(), &sc).unwrap();
    let map = s.inverse.as_ref().unwrap().map();
    let (nc, nf) = (s.structure.controlled.len(), s.free_thrusters.len());
    assert_eq!((nc, nf), (3, 4));
    let bc = DMatrix::from_fn(nc, nf, |i, j| {
        s.b[s.structure.controlled[i] * s.nt + s.free_thrusters[j]]
    });
    let want = bc.clone().pseudo_inverse(1e-12).unwrap();
    for j in 0..nf {
        for c in 0..nc {
            let got = map.inverse()[j * nc + c];
            assert!(
                (got - want[(j, c)]).abs() <= 1e-12 * (1.0 + want[(j, c)].abs()),
                "P[{j}][{c}] = {got}, nalgebra {}",
                want[(j, c)]
            );
        }
    }
    // The vertical thrusters put nothing on surge, sway and yaw: K = 0.
    assert!(s.structure.coupling.iter().all(|&k| k == 0.0));
}

#[test]
fn without_an_active_limit_the_qp_commands_the_same_speeds() {
    let (model, pinv) = load(
        "specs/bluerov2_heavy.toml",
        "scenarios/stability/bluerov2_pinv_hold.toml",
    );
    let qp =
        verify::scenario::load(&root().join("scenarios/stability/bluerov2_qp_hold.toml")).unwrap();
    for (a, b) in pinv.controllers.iter().zip(&qp.controllers) {
        let la = verify::sim::simulate(model.as_ref(), &pinv, a).unwrap();
        let lb = verify::sim::simulate(model.as_ref(), &qp, b).unwrap();
        assert!(la.saturated_time.iter().all(|&t| t == 0.0));
        let mut worst: f64 = 0.0;
        for k in 0..la.len() {
            for (x, y) in la
                .speed
                .get(k)
                .unwrap()
                .iter()
                .zip(lb.speed.get(k).unwrap())
            {
                worst = worst.max((x - y).abs());
            }
        }
        // The QP's slack bias (Q/W = 1e6) and its interior-point tolerance, in rev/s.
        assert!(worst < 1e-3, "{}: speeds differ by {worst} rev/s", a.name);
    }
}

#[test]
fn its_closed_loop_reproduces_the_design() {
    let (model, sc) = load(
        "specs/bluerov2_heavy.toml",
        "scenarios/stability/bluerov2_pinv_hold.toml",
    );
    let setup = Setup::new(model.as_ref(), &sc).unwrap();
    for c in &sc.controllers {
        let at = OperatingPoint::at_start(&setup);
        let cl = ClosedLoop::new(model.as_ref(), model.as_ref(), &sc, c, at).unwrap();
        let a = analyse(&cl, &Criteria::default()).unwrap();
        assert!(a.pass, "{}: {:?}", c.name, a.failures);
        assert!(a.trim.clipped.is_empty());
        // Roll and pitch have the double root −1 (s² + 2s + 1), computed to about √ε.
        for m in a
            .modes
            .iter()
            .filter(|m| m.kind == verify::control::ModeKind::Designed)
        {
            assert!(
                m.error < 1e-6,
                "{}: {} mode off by {}",
                c.name,
                m.dof,
                m.error
            );
        }
    }
}

/// 20 m below its depth reference the BlueROV2's FL demands more heave than its four vertical
/// thrusters give: each thrust is clipped and each runs at its limit speed. The
/// linearization holds those speeds constant, so the exact Jacobian there equals central
/// finite differences of the closed-loop derivative (the clipping does not change within
/// the difference step), where without clipping the linearization would refuse the point.
#[test]
fn clipped_thrusters_are_held_at_their_limit_in_the_linearization() {
    let (model, sc) = load(
        "specs/bluerov2_heavy.toml",
        "scenarios/stability/bluerov2_pinv_hold.toml",
    );
    let setup = Setup::new(model.as_ref(), &sc).unwrap();
    let at = OperatingPoint::at_start(&setup);
    let cl = ClosedLoop::new(model.as_ref(), model.as_ref(), &sc, &sc.controllers[0], at).unwrap();
    let trim = cl.trim().unwrap();
    let names = cl.state_names();
    let iz = names.iter().position(|n| n == "z").unwrap();
    let mut y = trim.state.clone();
    y[iz] += 20.0;
    let mut warm = trim.speeds.clone();
    let clipped = cl.clipped(&y, &mut warm).unwrap();
    assert_eq!(clipped.len(), 4, "{clipped:?}");
    let (n, _) = cl.speeds(&y, &mut warm).unwrap();
    for name in &clipped {
        let k = setup.thruster_names.iter().position(|t| t == name).unwrap();
        assert_eq!(
            n[k].abs(),
            model.max_speed(k).unwrap(),
            "{name} at its limit speed"
        );
    }
    let (_, a) = cl.jacobian(&y, &mut warm).unwrap();
    let h = 1e-6;
    let mut worst: f64 = 0.0;
    for j in 0..y.len() {
        let (mut yp, mut ym) = (y.clone(), y.clone());
        yp[j] += h;
        ym[j] -= h;
        let fp = cl.residual(&yp, &mut warm).unwrap();
        let fm = cl.residual(&ym, &mut warm).unwrap();
        for i in 0..y.len() {
            let fd = (fp[i] - fm[i]) / (2.0 * h);
            worst = worst.max((fd - a[(i, j)]).abs() / (1.0 + a[(i, j)].abs()));
        }
    }
    // At ν = 0 the quadratic damping |ν|ν has a second derivative that jumps, so central
    // differences are off by O(h) on the velocity diagonal (1e-5 here); a clipped speed that
    // moved with the state would put errors of order 1–100 here.
    assert!(
        worst < 1e-4,
        "exact Jacobian vs finite differences: {worst}"
    );
}

#[test]
fn weights_are_read_and_checked() {
    let base = std::fs::read_to_string(root().join("scenarios/stability/bluerov2_pinv_hold.toml"))
        .unwrap();
    let parse = |t: &str| verify::scenario::parse_str(t, Path::new("w.toml"));
    let ok = base.replace(
        "allocation = \"pseudo_inverse\"",
        "allocation = \"pseudo_inverse\"\nweights = { t5_vert_front_starboard = 2.0 }",
    );
    let sc = parse(&ok).unwrap();
    assert_eq!(sc.weights.len(), 1);
    let zero = ok.replace("= 2.0 }", "= 0.0 }");
    let e = parse(&zero).unwrap_err().to_string();
    assert!(e.contains("thrusters.weights"), "{e}");
    let fixed = ok.replace("t5_vert_front_starboard = 2.0", "t1_front_starboard = 2.0");
    let model = verify::load_model(&root().join("specs/bluerov2_heavy.toml"), None).unwrap();
    let e = Setup::new(model.as_ref(), &parse(&fixed).unwrap())
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("fixed speed"), "{e}");
    let qp = ok.replace("allocation = \"pseudo_inverse\"", "allocation = \"qp\"");
    let e = parse(&qp).unwrap_err().to_string();
    assert!(e.contains("needs allocation = \"pseudo_inverse\""), "{e}");
}
