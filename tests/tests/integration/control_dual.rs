//! The control laws evaluated on dual numbers give the same values as on f64 and derivatives
//! that match central finite differences (what closed-loop linearization will rely on).

use fathom_tests::reference::ReferenceTestbed;
use verify::control::{
    AccelRealization, AlphaUde, FeedbackLinearization, LawInput, ModelTerms, Structure,
};
use verify::scenario::Uncontrolled;
use verify::VehicleModel;
use verify::{Dual, Scalar};

const N: usize = 8; // seeds: η (3), η̇ (3), ξ (2)

struct Point {
    eta: [f64; 3],
    eta_dot: [f64; 3],
    xi: [f64; 2],
}

fn structure() -> Structure {
    Structure {
        nd: 3,
        controlled: vec![1, 2],
        free: vec![0],
        uncontrolled: Uncontrolled::Constrained,
        coupling: vec![0.0, 0.0],
    }
}

/// τ_C (and d̂) of the α-UDE at a point, on scalar S, with model terms frozen at x0 (f64).
fn law<S: Scalar>(
    ude: &AlphaUde,
    fl: &FeedbackLinearization,
    eta: [S; 3],
    eta_dot: [S; 3],
    xi: [S; 2],
    use_ude: bool,
) -> [S; 2] {
    let m = ReferenceTestbed::paper();
    let x0 = [0.0, 1.0, 0.1, 0.4, 0.05, -0.02];
    let (mut mt, mut l) = ([0.0; 9], [0.0; 3]);
    m.fl_terms(&x0, &mut mt, &mut l);
    let (mut p, mut p0) = ([0.0; 9], [0.0; 3]);
    m.accel_map(&x0, &mut p, &mut p0);
    let c = |v: &[f64]| v.iter().map(|x| S::cst(*x)).collect::<Vec<S>>();
    let (mt, l, p, p0) = (c(&mt), c(&l), c(&p), c(&p0));
    let tf = c(&[1.5, 0.0, 0.0]);
    let eta_d = c(&[0.0, 2.0, 0.0]);
    let zero = c(&[0.0; 3]);
    let inp = LawInput {
        eta: &eta,
        eta_dot: &eta_dot,
        eta_d: &eta_d,
        eta_d_dot: &zero,
        eta_d_ddot: &zero,
        terms: ModelTerms {
            m_theta: &mt,
            lambda: &l,
            tau_fixed: &tf,
            restoring: &[],
            j_inv: &[],
        },
        accel_p: &p,
        accel_p0: &p0,
    };
    let out = if use_ude {
        ude.evaluate_generic(&inp, &xi, &[]).unwrap()
    } else {
        fl.evaluate_generic(&inp).unwrap()
    };
    [out.tau_c[0], out.tau_c[1]]
}

#[test]
fn dual_jacobian_of_the_laws_matches_finite_differences() {
    let st = structure();
    let ude = AlphaUde::new(
        "u".into(),
        st.clone(),
        vec![1.0, 1.0],
        vec![2.5, 2.0],
        vec![2.5, 2.5],
        vec![0.9, 0.85],
        AccelRealization::Exact,
    );
    let fl = FeedbackLinearization::new("f".into(), st, vec![1.0, 1.0], vec![2.5, 2.0]);
    let pt = Point {
        eta: [0.0, 1.0, 0.1],
        eta_dot: [0.4, 0.05, -0.02],
        xi: [0.03, -0.01],
    };
    let flat = |p: &Point| -> [f64; N] {
        [
            p.eta[0],
            p.eta[1],
            p.eta[2],
            p.eta_dot[0],
            p.eta_dot[1],
            p.eta_dot[2],
            p.xi[0],
            p.xi[1],
        ]
    };
    let v0 = flat(&pt);
    for use_ude in [false, true] {
        let d: Vec<Dual<N>> = (0..N).map(|i| Dual::variable(v0[i], i)).collect();
        let r = law(
            &ude,
            &fl,
            [d[0], d[1], d[2]],
            [d[3], d[4], d[5]],
            [d[6], d[7]],
            use_ude,
        );
        let f = |v: &[f64; N]| {
            law(
                &ude,
                &fl,
                [v[0], v[1], v[2]],
                [v[3], v[4], v[5]],
                [v[6], v[7]],
                use_ude,
            )
        };
        let base = f(&v0);
        for i in 0..2 {
            assert!((r[i].v - base[i]).abs() < 1e-12);
        }
        for j in 0..N {
            let h = 1e-6;
            let (mut vp, mut vm) = (v0, v0);
            vp[j] += h;
            vm[j] -= h;
            let (fp, fm) = (f(&vp), f(&vm));
            for i in 0..2 {
                let fd = (fp[i] - fm[i]) / (2.0 * h);
                assert!(
                    (r[i].d[j] - fd).abs() < 1e-6 * (1.0 + fd.abs()),
                    "ude {use_ude} ∂τ_{i}/∂v_{j}: dual {} fd {fd}",
                    r[i].d[j]
                );
            }
        }
    }
}
