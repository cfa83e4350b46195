//! The hand-written nalgebra testbed (the model bench's baseline) computes the same ẋ, ∂f/∂x
//! and ∂f/∂n as the generated code, to ~1e-12; and the fused generated functions
//! (`xdot_and_jacobians`, `control_terms`, `thrust_and_dthrust`) equal the separate ones bit
//! for bit.

use crate::common::Rng;
use fathom_tests::nalgebra_testbed::NalgebraTestbed;
use generated::{testbed_auv, testbed_auv_baked};
use nalgebra::{Vector3, Vector6};

fn state(rng: &mut Rng) -> ([f64; 6], [f64; 3]) {
    let mut x = [0.0; 6];
    for v in &mut x {
        *v = rng.uniform(-1.5, 1.5);
    }
    let n = [
        rng.uniform(-80.0, 80.0),
        rng.uniform(-80.0, 80.0),
        rng.uniform(-80.0, 80.0),
    ];
    (x, n)
}

/// |a − b| ≤ 1e-12 · max(1, max |b| over the output), entry by entry.
fn close(what: &str, a: &[f64], b: &[f64]) {
    assert_eq!(a.len(), b.len());
    let scale = b.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= 1e-12 * scale,
            "{what}[{i}]: nalgebra {x} vs generated {y} (scale {scale})"
        );
    }
}

#[test]
fn nalgebra_testbed_agrees_with_generated_code() {
    let na = NalgebraTestbed::paper();
    let m = testbed_auv::Model::nominal();
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    for _ in 0..500 {
        let (x, n) = state(&mut rng);
        let (xv, nv) = (Vector6::from_row_slice(&x), Vector3::from_row_slice(&n));
        close("xdot", na.xdot(&xv, &nv).as_slice(), &m.xdot(&x, &n));
        // nalgebra is column-major: compare through the transpose's slice (row-major)
        close(
            "dfdx",
            na.dfdx(&xv, &nv).transpose().as_slice(),
            m.dfdx(&x, &n).as_flattened(),
        );
        close(
            "dfdn",
            na.dfdn(&xv, &nv).transpose().as_slice(),
            m.dfdn(&x, &n).as_flattened(),
        );
        let (t, dn, dva) = na.thrust_and_derivatives(n[1], x[4]);
        close("thrust_and_dthrust_vf", &[t, dn, dva], &{
            let (a, b, c) = m.thrust_and_dthrust_vf(n[1], x[4]);
            [a, b, c]
        });
    }
}

#[test]
fn fused_functions_equal_the_separate_ones_bit_for_bit() {
    let mut rng = Rng(17);
    let (b, r) = (
        testbed_auv_baked::Model::nominal(),
        testbed_auv::Model::nominal(),
    );
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    for k in 0..300 {
        let (mut x, mut n) = state(&mut rng);
        if k == 0 {
            // the origin of every thruster's (V_a, 0.7πnD): the select conventions
            x = [0.0; 6];
            n = [0.0; 3];
        }
        let (f, fx, fn_) = b.xdot_and_jacobians(&x, &n);
        assert_eq!(bits(&f), bits(&b.xdot(&x, &n)));
        assert_eq!(bits(fx.as_flattened()), bits(b.dfdx(&x, &n).as_flattened()));
        assert_eq!(
            bits(fn_.as_flattened()),
            bits(b.dfdn(&x, &n).as_flattened())
        );
        let (f, fx, fn_) = r.xdot_and_jacobians(&x, &n);
        assert_eq!(bits(&f), bits(&r.xdot(&x, &n)));
        assert_eq!(bits(fx.as_flattened()), bits(r.dfdx(&x, &n).as_flattened()));
        assert_eq!(
            bits(fn_.as_flattened()),
            bits(r.dfdn(&x, &n).as_flattened())
        );
        for (ed, mt, la, va, f0, (mt1, la1), va1) in [
            {
                let (ed, mt, la, va) = b.control_terms(&x);
                (
                    ed,
                    mt,
                    la,
                    va,
                    b.xdot_tau(&x, &[0.0; 3]),
                    b.fl_terms(&x),
                    b.inflow(&x),
                )
            },
            {
                let (ed, mt, la, va) = r.control_terms(&x);
                (
                    ed,
                    mt,
                    la,
                    va,
                    r.xdot_tau(&x, &[0.0; 3]),
                    r.fl_terms(&x),
                    r.inflow(&x),
                )
            },
        ] {
            assert_eq!(bits(&ed), bits(&f0[..3]));
            assert_eq!(bits(mt.as_flattened()), bits(mt1.as_flattened()));
            assert_eq!(bits(&la), bits(&la1));
            assert_eq!(bits(&va), bits(&va1));
        }
        for (kt, va) in [(0, x[3]), (1, x[4]), (2, x[5])] {
            let (t, dn, dva) = b.thrust_and_dthrust(kt, n[kt], va);
            let (d1, d2) = b.dthrust(kt, n[kt], va);
            assert_eq!(
                bits(&[t, dn, dva]),
                bits(&[b.thrust(kt, n[kt], va), d1, d2])
            );
        }
    }
}
