//! Alternative spellings of the format (inertia products, added-mass `matrix`, quoted
//! `|v|v` keys, inline propellers) and the non-fatal warnings, on small self-contained specs.

use model_spec::{notes, parse_str, warnings, Dof, ErrorKind};
use std::path::Path;

/// A minimal valid spec: one surge thruster, surge only, with inline propeller.
fn base() -> String {
    r#"
name = "mini"
dofs = ["surge"]
[rigid_body]
mass = 10.0
inertia = { I_xx = 1.0 }
center_of_gravity = [0.0, 0.0, 0.0]
center_of_buoyancy = [0.0, 0.0, 0.0]
weight = 98.1
buoyancy = 98.1
[added_mass]
X_udot = -1.0
[damping]
X_u = -2.0
[[thruster]]
name = "t"
position = [-0.5, 0.0, 0.0]
direction = [1.0, 0.0, 0.0]
diameter = 0.1
propeller = { name = "toy", AT = [0.1, 0.5], BT = [0.0, 0.0], AQ = [0.05, 0.01], BQ = [0.0, 0.0] }
"#
    .to_string()
}

fn parse(text: &str) -> Result<model_spec::Model, model_spec::SpecError> {
    parse_str(text, Path::new("mini.toml"))
}

#[test]
fn minimal_spec_and_inline_propeller() {
    let m = parse(&base()).unwrap();
    assert_eq!(m.dofs, [Dof::Surge]);
    let p = &m.thrusters[0].four_quadrant().unwrap().propeller;
    assert_eq!((p.name.as_str(), p.source.as_ref()), ("toy", None));
    // K_T0 = (0.5 + 0.1) · 0.49 π³ / 8.
    assert!((p.kt0() - 0.6 * 0.49 * std::f64::consts::PI.powi(3) / 8.0).abs() < 1e-15);
    assert_eq!(m.mass_matrix()[(0, 0)], 11.0);
    assert!(warnings(&m).is_empty(), "{:?}", warnings(&m));
    // With z_g ≠ 0 surge couples with the unmodelled pitch (M_RB[0][4] = m z_g = 1).
    let m = parse(&base().replace(
        "center_of_gravity = [0.0, 0.0, 0.0]",
        "center_of_gravity = [0.0, 0.0, 0.1]",
    ))
    .unwrap();
    // A dropped coupling is a note (a fact of the DOF restriction), not a warning.
    assert!(!warnings(&m).iter().any(|s| s.contains("couples")));
    let w = notes(&m);
    assert!(
        w.iter()
            .any(|s| s.contains("couples modelled surge with unmodelled pitch (|M| = 1.0000)")),
        "{w:?}"
    );
}

#[test]
fn inertia_products_enter_with_a_minus_sign() {
    let text = base().replace(
        "inertia = { I_xx = 1.0 }",
        "inertia = { I_xx = 1.0, I_yy = 2.0, I_zz = 3.0, I_xy = 0.1, I_xz = 0.2, I_yz = 0.3 }",
    );
    let m = parse(&text).unwrap();
    assert_eq!(
        m.rigid_body.inertia,
        [[1.0, -0.1, -0.2], [-0.1, 2.0, -0.3], [-0.2, -0.3, 3.0]]
    );
    // The same tensor given as a matrix.
    let text2 = base().replace(
        "inertia = { I_xx = 1.0 }",
        "inertia_matrix = [[1.0, -0.1, -0.2], [-0.1, 2.0, -0.3], [-0.2, -0.3, 3.0]]",
    );
    assert_eq!(
        parse(&text2).unwrap().rigid_body.inertia,
        m.rigid_body.inertia
    );
}

#[test]
fn added_mass_matrix_is_minus_the_derivatives() {
    let text = base().replace(
        "X_udot = -1.0",
        "matrix = [[1.0, 0, 0, 0, 0, 0], [0, 2, 0, 0, 0, 0], [0, 0, 3, 0, 0, 0], [0, 0, 0, 4, 0, 0], [0, 0, 0, 0, 5, 0], [0, 0, 0, 0, 0, 6]]",
    );
    let m = parse(&text).unwrap();
    assert_eq!(m.added_mass[0][0], -1.0);
    assert_eq!(m.added_mass[5][5], -6.0);
    assert_eq!(m.mass_matrix()[(0, 0)], 11.0);
    // A 5-row matrix is rejected with the row count.
    let bad = base().replace("X_udot = -1.0", "matrix = [[1.0]]");
    let e = parse(&bad).unwrap_err();
    assert_eq!(
        (e.kind, e.field.as_str()),
        (ErrorKind::InvalidValue, "added_mass.matrix")
    );
}

#[test]
fn quoted_abs_spelling_of_quadratic_damping() {
    let text = base().replace("X_u = -2.0", "X_u = -2.0\n\"X_|u|u\" = -7.0\nZ_ww = -3.0");
    let m = parse(&text).unwrap();
    assert_eq!(m.quadratic_damping[0][0], -7.0);
    assert_eq!(m.quadratic_damping[2][2], -3.0);
    // Z_ww belongs to the unmodelled heave: reported as ignored (a note).
    let w = notes(&m);
    assert!(
        w.iter()
            .any(|s| s.contains("ignored") && s.contains("Z_ww")),
        "{w:?}"
    );
}

#[test]
fn propeller_ref_resolves_relative_to_the_spec_directory() {
    let specs = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs");
    let text = base().replace(
        "propeller = { name = \"toy\", AT = [0.1, 0.5], BT = [0.0, 0.0], AQ = [0.05, 0.01], BQ = [0.0, 0.0] }",
        "propeller_file = \"propellers/wageningen-b4-70-pd1.0.toml\"",
    );
    let m = parse_str(&text, &specs.join("virtual.toml")).unwrap();
    assert_eq!(
        m.thrusters[0].four_quadrant().unwrap().propeller.at.len(),
        21
    );
    // From another directory the same reference is missing.
    let e = parse_str(&text, Path::new("/tmp/elsewhere/virtual.toml")).unwrap_err();
    assert_eq!(e.kind, ErrorKind::PropellerFileMissing);
}

#[test]
fn warnings_for_suspicious_physics() {
    let with = |from: &str, to: &str| warnings(&parse(&base().replace(from, to)).unwrap());
    // W differs from m g by more than 1 %.
    let w = with(
        "weight = 98.1\nbuoyancy = 98.1",
        "weight = 90.0\nbuoyancy = 90.0",
    );
    assert!(w.iter().any(|s| s.contains("differs from m·g")), "{w:?}");
    // Positive diagonal damping injects energy: an error at the coefficient, unless the spec
    // gives the reason; then it stays a warning.
    let e = parse(&base().replace("X_u = -2.0", "X_u = 2.0")).unwrap_err();
    assert_eq!(e.kind, ErrorKind::EnergyInjectingDamping, "{e}");
    assert_eq!(e.field, "damping.X_u", "{e}");
    assert!(
        e.line > 1 && e.to_string().contains("allow_negative_damping"),
        "{e}"
    );
    let allowed = format!(
        "{}\n[options]\nallow_negative_damping = \"identified in a towing test\"\n",
        base().replace("X_u = -2.0", "X_u = 2.0")
    );
    // Allowed with a reason, it is a note (the spec says it is meant), not a warning.
    let m = parse(&allowed).unwrap();
    assert!(!warnings(&m).iter().any(|s| s.contains("adds energy")));
    let w = notes(&m);
    assert!(
        w.iter()
            .any(|s| s.contains("X_u") && s.contains("adds energy")),
        "{w:?}"
    );
    let empty = allowed.replace("identified in a towing test", " ");
    let e = parse(&empty).unwrap_err();
    assert_eq!(e.field, "options.allow_negative_damping", "{e}");
    // No damping at all.
    let w = with("X_u = -2.0", "");
    assert!(w.iter().any(|s| s.contains("no damping")), "{w:?}");
    // Pitch modelled with the CG above the CB: unstable; and the surge–pitch coupling m z_g
    // is kept, while heave (unmodelled) is not coupled.
    let text = base()
        .replace("dofs = [\"surge\"]", "dofs = [\"surge\", \"pitch\"]")
        .replace("inertia = { I_xx = 1.0 }", "inertia = { I_yy = 1.0 }")
        .replace(
            "center_of_gravity = [0.0, 0.0, 0.0]",
            "center_of_gravity = [0.0, 0.0, -0.1]",
        )
        .replace("position = [-0.5, 0.0, 0.0]", "position = [-0.5, 0.0, 0.2]");
    let m = parse(&text).unwrap();
    let w = warnings(&m);
    assert!(w.iter().any(|s| s.contains("unstable")), "{w:?}");
    // Surge and pitch from one thruster: rank 1 < 2.
    assert!(w.iter().any(|s| s.contains("rank 1 < 2")), "{w:?}");
    // r_g = (0, 0, −0.1) couples modelled surge with pitch only (M_RB[0][4] = m z_g), and
    // sway with roll (both unmodelled): no coupling warning.
    assert!(!w.iter().any(|s| s.contains("couples")), "{w:?}");
    // With x_g ≠ 0, pitch couples with heave (unmodelled): M_RB[2][4] = −m x_g.
    let m = parse(&text.replace("[0.0, 0.0, -0.1]", "[0.05, 0.0, -0.1]")).unwrap();
    let w = notes(&m);
    assert!(
        w.iter()
            .any(|s| s.contains("couples modelled pitch with unmodelled heave")),
        "{w:?}"
    );
    assert!(
        w.iter().any(|s| s.contains("trims at a non-zero pitch")),
        "{w:?}"
    );
}

#[test]
fn rigid_body_not_positive_definite_blames_the_inertia() {
    // Surge + pitch with I_yy < m z_g² (10 · 0.5² = 2.5): M_RB is indefinite.
    let text = base()
        .replace("dofs = [\"surge\"]", "dofs = [\"surge\", \"pitch\"]")
        .replace("inertia = { I_xx = 1.0 }", "inertia = { I_yy = 1.0 }")
        .replace(
            "center_of_gravity = [0.0, 0.0, 0.0]",
            "center_of_gravity = [0.0, 0.0, 0.5]",
        )
        .replace("position = [-0.5, 0.0, 0.0]", "position = [-0.5, 0.0, 0.2]");
    let e = parse(&text).unwrap_err();
    assert_eq!(
        (e.kind, e.field.as_str()),
        (
            ErrorKind::MassMatrixNotPositiveDefinite,
            "rigid_body.inertia"
        ),
        "{e}"
    );
    assert_eq!(
        e.line,
        1 + text[..text.find("inertia =").unwrap()]
            .matches('\n')
            .count()
    );
}

/// Thruster positions in millimetres (the testbed's 0.9 m and 0.585 m lever arms written as
/// 900 and 585) are far outside a vehicle whose largest radius of gyration is
/// √(12.01 / 80.1) = 0.387 m: a warning names each thruster and the ratio (900 / 0.387 ≈
/// 2324); in metres the same spec has no such warning.
#[test]
fn thruster_positions_in_millimetres_are_flagged() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs");
    let text = std::fs::read_to_string(dir.join("testbed_auv.toml")).unwrap();
    let parse_here = |t: &str| parse_str(t, &dir.join("testbed_auv.toml")).unwrap();
    let reach = |w: &[String]| {
        w.iter()
            .filter(|s| s.contains("radius of gyration"))
            .count()
    };
    assert_eq!(reach(&warnings(&parse_here(&text))), 0);
    let mm = text
        .replace(
            "position = [-0.9, 0.0, 0.0]",
            "position = [-900.0, 0.0, 0.0]",
        )
        .replace(
            "position = [0.585, 0.0, 0.0]",
            "position = [585.0, 0.0, 0.0]",
        )
        .replace(
            "position = [-0.585, 0.0, 0.0]",
            "position = [-585.0, 0.0, 0.0]",
        );
    assert_ne!(mm, text);
    let w = warnings(&parse_here(&mm));
    assert_eq!(reach(&w), 3, "{w:?}");
    assert!(
        w.iter()
            .any(|s| s.contains("thruster `p` is 900.0000 m") && s.contains("2324 times")),
        "{w:?}"
    );
}

/// An added-mass pair asymmetric by rounding (Z_qdot = 0.240 against M_wdot = 0.2401,
/// relative 4.2e-4 ≤ 1e-3) is symmetrized to the mean 0.24005 with a note giving both values
/// (not a warning: `--deny-warnings` accepts it);
/// 0.250 against 0.240 (4 %) is refused as before; a symmetric spec is unchanged.
#[test]
fn added_mass_asymmetric_by_rounding_is_symmetrized_with_a_warning() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs");
    let file = dir.join("testbed_auv.toml");
    let text = std::fs::read_to_string(&file).unwrap();
    let (plain, notes) = model_spec::parse_str_noted(&text, &file).unwrap();
    assert!(notes.is_empty(), "{notes:?}");
    let rounded = text.replace("M_wdot = 0.240 ", "M_wdot = 0.2401");
    assert_ne!(rounded, text);
    let (m, notes) = model_spec::parse_str_noted(&rounded, &file).unwrap();
    // Z_qdot is ∂Z/∂q̇: force 2 (Z), velocity 4 (q); M_wdot the transposed entry.
    assert_eq!(m.added_mass[2][4], 0.5 * (0.240 + 0.2401));
    assert_eq!(m.added_mass[4][2], m.added_mass[2][4]);
    assert_eq!(plain.added_mass[2][4], 0.240);
    assert_eq!(notes.len(), 1, "{notes:?}");
    assert!(
        notes[0].contains("M_wdot = 0.2401") && notes[0].contains("Z_qdot = 0.24"),
        "{}",
        notes[0]
    );
    let far = text.replace("M_wdot = 0.240 ", "M_wdot = 0.250 ");
    let e = model_spec::parse_str_noted(&far, &file).err().unwrap();
    assert!(e.to_string().contains("not symmetric"), "{e}");
}

/// Warnings are probable mistakes, notes are facts: the testbed's net buoyancy (B − W =
/// 4.91 N) is a note, so no shipped spec has a warning, and millimetre positions are one.
#[test]
fn net_buoyancy_is_a_note_not_a_warning() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs");
    let m = model_spec::load(&dir.join("testbed_auv.toml")).unwrap();
    assert!(warnings(&m).is_empty(), "{:?}", warnings(&m));
    assert!(model_spec::notes(&m)
        .iter()
        .any(|n| n.contains("positively buoyant: B − W = 4.910 N")));
}
