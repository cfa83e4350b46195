//! The testbed spec reproduces the paper's Eq. 4 (mass matrix) and Eq. 8 (configuration
//! matrix) from Table II; the BlueROV2 Heavy spec is a valid 6-DOF, 8-thruster model.

use model_spec::{load, parse_str, warnings, CoriolisModel, Dof, Model};
use std::path::{Path, PathBuf};

fn specs_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs")
}

fn testbed() -> Model {
    load(&specs_dir().join("testbed_auv.toml")).expect("the testbed spec is valid")
}

// Table II.
const M: f64 = 80.100;
const I_YY: f64 = 12.010;
const Z_G: f64 = 0.025;
const X_UDOT: f64 = -4.018;
const Z_WDOT: f64 = -89.168;
const Z_QDOT: f64 = 0.240;
const M_WDOT: f64 = 0.240;
const M_QDOT: f64 = -19.560;

#[test]
fn testbed_mass_matrix_is_eq4() {
    let model = testbed();
    assert_eq!(model.dofs, vec![Dof::Surge, Dof::Heave, Dof::Pitch]);
    let m = model.mass_matrix();
    assert_eq!(m.shape(), (3, 3));
    // Eq. 4 by hand: M = M_RB + M_A with M_RB = [[m, 0, m z_g], [0, m, −m x_g], [m z_g, −m x_g, I_yy]]
    // (x_g = 0) and M_A = −[[X_udot, 0, 0], [0, Z_wdot, Z_qdot], [0, M_wdot, M_qdot]].
    let expected = [
        [M - X_UDOT, 0.0, M * Z_G],
        [0.0, M - Z_WDOT, -Z_QDOT],
        [M * Z_G, -M_WDOT, I_YY - M_QDOT],
    ];
    // The numbers quoted in the task: 84.118, 2.0025, 169.268, −0.24, 31.57.
    let quoted = [
        [84.118, 0.0, 2.0025],
        [0.0, 169.268, -0.24],
        [2.0025, -0.24, 31.57],
    ];
    for i in 0..3 {
        for j in 0..3 {
            assert!(
                (m[(i, j)] - expected[i][j]).abs() < 1e-9,
                "M[{i}][{j}] = {}",
                m[(i, j)]
            );
            assert!(
                (m[(i, j)] - quoted[i][j]).abs() < 1e-9,
                "M[{i}][{j}] = {}",
                m[(i, j)]
            );
        }
    }
    // M is SPD and its inverse is an inverse.
    let inv = m.clone().try_inverse().expect("invertible");
    let id = &m * &inv;
    for i in 0..3 {
        for j in 0..3 {
            assert!((id[(i, j)] - if i == j { 1.0 } else { 0.0 }).abs() < 1e-12);
        }
    }
    assert!(nalgebra::Cholesky::new(m).is_some());
}

#[test]
fn testbed_configuration_matrix_is_eq8() {
    let model = testbed();
    let names: Vec<&str> = model.thrusters.iter().map(|t| t.name.as_str()).collect();
    assert_eq!(names, ["p", "vf", "va"]);
    let b = model.configuration_matrix();
    assert_eq!(b.shape(), (3, 3));
    // Eq. 8: rows surge, heave, pitch; columns p, vf, va; (l_vf, l_va) = (0.585, −0.585).
    let eq8 = [[1.0, 0.0, 0.0], [0.0, -1.0, -1.0], [0.0, 0.585, -0.585]];
    for i in 0..3 {
        for j in 0..3 {
            assert!(
                (b[(i, j)] - eq8[i][j]).abs() < 1e-12,
                "B[{i}][{j}] = {}",
                b[(i, j)]
            );
        }
    }
}

#[test]
fn testbed_fields_are_table_ii() {
    let model = testbed();
    let rb = &model.rigid_body;
    assert_eq!((rb.mass, rb.weight, rb.buoyancy), (80.1, 780.87, 785.78));
    assert_eq!(
        rb.inertia,
        [[0.0, 0.0, 0.0], [0.0, 12.01, 0.0], [0.0, 0.0, 0.0]]
    );
    assert_eq!(rb.center_of_gravity, [0.0, 0.0, 0.025]);
    assert_eq!(rb.center_of_buoyancy, [0.0, 0.0, 0.0]);
    assert_eq!(
        (model.environment.water_density, model.environment.gravity),
        (1025.0, 9.81)
    );
    assert_eq!(model.options.coriolis, CoriolisModel::Full);
    // SNAME indices: X=0, Z=2, M=4; u=0, w=2, q=4.
    assert_eq!(model.added_mass[0][0], -4.018);
    assert_eq!(model.added_mass[2][2], -89.168);
    assert_eq!(model.added_mass[2][4], 0.240);
    assert_eq!(model.added_mass[4][2], 0.240);
    assert_eq!(model.added_mass[4][4], -19.560);
    let lin = [
        (0, 0, -0.230),
        (2, 2, -26.561),
        (4, 2, 15.264),
        (2, 4, -2.848),
        (4, 4, -2.763),
    ];
    for (i, j, v) in lin {
        assert_eq!(model.linear_damping[i][j], v, "linear [{i}][{j}]");
    }
    let quad = [
        (0, 0, -8.070),
        (2, 2, -119.456),
        (4, 2, -16.862),
        (2, 4, -290.363),
        (4, 4, -252.996),
    ];
    for (i, j, v) in quad {
        assert_eq!(model.quadratic_damping[i][j], v, "quadratic [{i}][{j}]");
    }
    // Everything else is zero.
    let nonzero_lin = model
        .linear_damping
        .iter()
        .flatten()
        .filter(|x| **x != 0.0)
        .count();
    let nonzero_quad = model
        .quadratic_damping
        .iter()
        .flatten()
        .filter(|x| **x != 0.0)
        .count();
    let nonzero_am = model
        .added_mass
        .iter()
        .flatten()
        .filter(|x| **x != 0.0)
        .count();
    assert_eq!((nonzero_lin, nonzero_quad, nonzero_am), (5, 5, 5));
    for t in &model.thrusters {
        assert_eq!(t.four_quadrant().unwrap().diameter, 0.073);
        assert_eq!(t.max_speed, None);
        assert_eq!(t.four_quadrant().unwrap().propeller.at.len(), 21);
        let src = t
            .four_quadrant()
            .unwrap()
            .propeller
            .source
            .as_ref()
            .expect("from a file");
        assert!(
            src.ends_with("propellers/wageningen-b4-70-pd1.0.toml"),
            "{}",
            src.display()
        );
        // The propeller file's own stated check: K_T0 = 0.445.
        assert!(
            (t.four_quadrant().unwrap().propeller.kt0() - 0.445).abs() < 5e-4,
            "{}",
            t.four_quadrant().unwrap().propeller.kt0()
        );
    }
    assert_eq!(
        model.source.as_deref(),
        Some(specs_dir().join("testbed_auv.toml").as_path())
    );
}

#[test]
fn testbed_warnings_say_buoyant_and_nothing_else_alarming() {
    let w = warnings(&testbed());
    // B − W = 785.78 − 780.87 = 4.91 N: a note (a fact of the design), not a warning.
    assert!(
        model_spec::notes(&testbed())
            .iter()
            .any(|s| s.contains("positively buoyant") && s.contains("4.910")),
        "{w:?}"
    );
    assert!(w.is_empty(), "{w:?}");
    // |W − m g| = |780.87 − 785.781| = 4.911 N = 0.62 % < 1 %: no weight warning.
    assert!(!w.iter().any(|s| s.contains("differs from m·g")), "{w:?}");
    // z_g = 0.025 > z_b = 0: CG below CB, no stability warning.
    assert!(!w.iter().any(|s| s.contains("unstable")), "{w:?}");
    // M_w = +15.264 is an off-diagonal term: no "adds energy" warning.
    assert!(!w.iter().any(|s| s.contains("adds energy")), "{w:?}");
    assert_eq!(model_spec::notes(&testbed()).len(), 1);
}

#[test]
fn inline_propeller_equals_propeller_file() {
    let dir = specs_dir();
    let text = std::fs::read_to_string(dir.join("testbed_auv.toml")).unwrap();
    let prop = std::fs::read_to_string(dir.join("propellers/wageningen-b4-70-pd1.0.toml")).unwrap();
    let p = model_spec::parse_propeller_str(&prop, Path::new("w.toml")).unwrap();
    let list = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:e}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let inline = format!(
        "propeller = {{ name = {:?}, AT = [{}], BT = [{}], AQ = [{}], BQ = [{}] }}",
        p.name,
        list(&p.at),
        list(&p.bt),
        list(&p.aq),
        list(&p.bq)
    );
    let edited = text.replace(
        "propeller_file = \"propellers/wageningen-b4-70-pd1.0.toml\"",
        &inline,
    );
    assert_ne!(edited, text);
    let a = parse_str(&edited, &dir.join("testbed_auv.toml")).unwrap();
    let b = testbed();
    for (ta, tb) in a.thrusters.iter().zip(&b.thrusters) {
        assert_eq!(ta.four_quadrant().unwrap().propeller.source, None);
        assert_eq!(
            (
                &ta.four_quadrant().unwrap().propeller.at,
                &ta.four_quadrant().unwrap().propeller.bt
            ),
            (
                &tb.four_quadrant().unwrap().propeller.at,
                &tb.four_quadrant().unwrap().propeller.bt
            )
        );
        assert_eq!(
            (
                &ta.four_quadrant().unwrap().propeller.aq,
                &ta.four_quadrant().unwrap().propeller.bq
            ),
            (
                &tb.four_quadrant().unwrap().propeller.aq,
                &tb.four_quadrant().unwrap().propeller.bq
            )
        );
    }
}

#[test]
fn paper_eq5_option_and_defaults() {
    let dir = specs_dir();
    let text = std::fs::read_to_string(dir.join("testbed_auv.toml")).unwrap();
    let eq5 = text.replace("coriolis = \"full\"", "coriolis = \"paper_eq5\"");
    let m = parse_str(&eq5, &dir.join("testbed_auv.toml")).unwrap();
    assert_eq!(m.options.coriolis, CoriolisModel::PaperEq5);
    // Without [environment] and [options] the defaults apply.
    let start = text.find("[environment]").unwrap();
    let end = text.find("[rigid_body]").unwrap();
    let no_env = format!("{}{}", &text[..start], &text[end..]).replace("coriolis = \"full\"", "");
    let m = parse_str(&no_env, &dir.join("testbed_auv.toml")).unwrap();
    assert_eq!(
        (m.environment.water_density, m.environment.gravity),
        (1025.0, 9.81)
    );
    assert_eq!(m.options.coriolis, CoriolisModel::Full);
    // parse_str does not record a source; load does.
    assert_eq!(m.source, None);
}

#[test]
fn bluerov2_heavy_is_valid_6dof_8_thrusters() {
    let model = load(&specs_dir().join("bluerov2_heavy.toml")).expect("the BlueROV2 spec is valid");
    assert_eq!(model.dofs, Dof::ALL.to_vec());
    assert_eq!(model.thrusters.len(), 8);
    let m = model.mass_matrix();
    assert_eq!(m.shape(), (6, 6));
    assert!(
        nalgebra::Cholesky::new(m.clone()).is_some(),
        "M must be SPD"
    );
    // r_g = 0 and diagonal added mass: M = diag(m − X_udot, …, I_zz − N_rdot).
    let diag = [
        13.5 + 6.3567,
        13.5 + 7.1206,
        13.5 + 18.6863,
        0.26 + 0.1858,
        0.23 + 0.1348,
        0.37 + 0.2215,
    ];
    for i in 0..6 {
        for j in 0..6 {
            let e = if i == j { diag[i] } else { 0.0 };
            assert!((m[(i, j)] - e).abs() < 1e-12, "M[{i}][{j}] = {}", m[(i, j)]);
        }
    }
    // The layout actuates all six DOFs.
    let b = model.configuration_matrix();
    assert_eq!(b.shape(), (6, 8));
    assert_eq!(b.clone().svd(false, false).rank(1e-9), 6);
    // Horizontal thrusters: no heave; vertical thrusters: no surge, sway or yaw.
    for k in 0..4 {
        assert_eq!(b[(2, k)], 0.0);
    }
    for k in 4..8 {
        assert_eq!((b[(0, k)], b[(1, k)], b[(5, k)]), (0.0, 0.0, 0.0));
    }
    // Thruster 1 at (0.156, 0.111, 0.085) along (1, −1, 0)/√2: yaw arm x e_y − y e_x.
    let s = std::f64::consts::FRAC_1_SQRT_2;
    assert!((b[(5, 0)] - (0.156 * -s - 0.111 * s)).abs() < 1e-12);
    for t in &model.thrusters {
        assert_eq!(
            (t.four_quadrant().unwrap().diameter, t.max_speed),
            (0.076, Some(58.0))
        );
    }
    let w = warnings(&model);
    assert!(
        model_spec::notes(&model)
            .iter()
            .any(|s| s.contains("negatively buoyant")),
        "{w:?}"
    );
    assert!(!w.iter().any(|s| s.contains("rank")), "{w:?}");
}
