//! Attainable set of the testbed's vertical pair: extents, grid fraction, condition number.

use verify::allocation::ThrusterRole;
use verify::allocation::{
    attainable_fraction, bounding_box, condition_number, dof_extents, is_attainable,
};

const B: [f64; 4] = [-1.0, -1.0, 0.585, -0.585];
const FREE: ThrusterRole = ThrusterRole::Free {
    weight: 1.0,
    bounded: true,
};

#[test]
fn testbed_extents_by_hand() {
    // |T| limits: −20 N astern, +30 N ahead. Heave alone (pitch 0): T_vf = T_va = t ∈ [−20, 30],
    // Z = −2t ∈ [−60, 40]. Pitch alone (heave 0): T_vf = −T_va = t, |t| ≤ 20, M = 1.17 t.
    let limits = [(-20.0, 30.0); 2];
    let e = dof_extents(&B, 2, &[FREE; 2], &limits, &[0.0; 2]).unwrap();
    let tol = 1e-6;
    assert!(
        (e[0].min.unwrap() + 60.0).abs() < tol && (e[0].max.unwrap() - 40.0).abs() < tol,
        "{e:?}"
    );
    assert!(
        (e[1].min.unwrap() + 23.4).abs() < tol && (e[1].max.unwrap() - 23.4).abs() < tol,
        "{e:?}"
    );
    let bbox = bounding_box(&B, 2, &[FREE; 2], &limits, &[0.0; 2]).unwrap();
    // Bounding box: Z ∈ [−60, 40], M ∈ ±0.585·(30 + 20).
    let expect = [(-60.0, 40.0), (-29.25, 29.25)];
    for (got, want) in bbox.iter().zip(expect) {
        assert!(
            (got.0 - want.0).abs() < 1e-12 && (got.1 - want.1).abs() < 1e-12,
            "{bbox:?}"
        );
    }
}

#[test]
fn testbed_fraction_is_the_inscribed_rhombus() {
    // The image of the square of thrusts under the 2×2 B is a parallelogram of area
    // |det B| ΔT² = 1.17 ΔT², inscribed in its bounding box of area 2ΔT · 1.17ΔT: half of it.
    // On the 9×9 cell-centre grid, the points inside are those with |i'| + |j'| ≤ 4
    // (i', j' ∈ −4..4): 41 of 81.
    let limits = [(-20.0, 30.0); 2];
    let f = attainable_fraction(&B, 2, &[FREE; 2], &limits, &[0.0; 2], 20_000)
        .unwrap()
        .unwrap();
    assert_eq!(f.points_per_dof, vec![9, 9]);
    assert_eq!((f.points, f.attained, f.undecided), (81, 41, 0));
    // Unbounded thrusters: the box is infinite, no fraction.
    let unb = [ThrusterRole::Free {
        weight: 1.0,
        bounded: false,
    }; 2];
    let inf = [(f64::NEG_INFINITY, f64::INFINITY); 2];
    assert!(attainable_fraction(&B, 2, &unb, &inf, &[0.0; 2], 20_000)
        .unwrap()
        .is_none());
    let e = dof_extents(&B, 2, &unb, &inf, &[0.0; 2]).unwrap();
    assert_eq!(e[0].max, Some(f64::INFINITY));
    assert_eq!(e[1].min, Some(f64::NEG_INFINITY));
}

#[test]
fn condition_numbers() {
    // σ(B) = √2 and 0.585·√2: κ = 1/0.585.
    let (k, rows) = condition_number(&B, 2, &[FREE; 2]).unwrap();
    assert!((k - 1.0 / 0.585).abs() < 1e-12, "{k}");
    assert_eq!(rows, vec![0, 1]);
    // 3 DOF with the main thruster fixed: surge has no free thruster; κ over heave, pitch.
    let b3 = [1.0, 0.0, 0.0, 0.0, -1.0, -1.0, 0.0, 0.585, -0.585];
    let roles = [ThrusterRole::Fixed, FREE, FREE];
    let (k, rows) = condition_number(&b3, 3, &roles).unwrap();
    assert!((k - 1.0 / 0.585).abs() < 1e-12);
    assert_eq!(rows, vec![1, 2]);
    // ... and the surge extent is the fixed thrust.
    let limits = [(0.0, 0.0), (-20.0, 30.0), (-20.0, 30.0)];
    let e = dof_extents(&b3, 3, &roles, &limits, &[15.0, 0.0, 0.0]).unwrap();
    assert_eq!((e[0].min, e[0].max), (Some(15.0), Some(15.0)));
    assert!((e[1].max.unwrap() - 40.0).abs() < 1e-6);
    let f = attainable_fraction(&b3, 3, &roles, &limits, &[15.0, 0.0, 0.0], 20_000)
        .unwrap()
        .unwrap();
    assert_eq!(f.points_per_dof, vec![1, 9, 9]);
    assert_eq!(f.attained, 41);
    // Two thrusters for three DOFs, all free: not full row rank.
    let b32 = [1.0, 0.0, 0.0, -1.0, 0.5, 0.5];
    assert_eq!(
        condition_number(&b32, 3, &[FREE; 2]).unwrap().0,
        f64::INFINITY
    );
}

#[test]
fn one_demand_is_attainable_or_not_by_hand() {
    // Limits −20 … 30 N. T_vf = T_va = t gives Z = −2t, M = 0; T_vf = −T_va gives pitch.
    let limits = [(-20.0, 30.0); 2];
    let at = |tau: [f64; 2]| is_attainable(&B, 2, &[FREE; 2], &limits, &[0.0; 2], &tau).unwrap();
    // Z = −50 N: t = 25 N each, within the limits.
    assert_eq!(at([-50.0, 0.0]), Some(true));
    // Z = −70 N: beyond the heave extent −60 N and outside the bounding box.
    assert_eq!(at([-70.0, 0.0]), Some(false));
    // Z = −60 N with M = 20 N·m: inside the box (Z ∈ [−60, 40], M ∈ ±29.25) but both
    // thrusters at 30 N are needed for Z, leaving nothing for M: T_vf − T_va = 20/0.585.
    assert_eq!(at([-60.0, 20.0]), Some(false));
}
