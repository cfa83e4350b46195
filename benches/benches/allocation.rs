//! Per-solve time of the QP allocator (the exact shortcut, else clarabel with b-only data
//! updates; and clarabel alone, the shortcut off) vs the direct Eq. 8
//! inverse on the testbed's vertical pair: DOFs heave and pitch, thrusters vf and va
//! (B = [[−1, −1], [0.585, −0.585]]), limits T_min(0), T_max(0) of the stand-in propeller
//! (Wageningen B4-70, D = 0.073 m, ρ = 1025 kg/m³) at 50 rev/s.
//!
//! Run: `cargo bench -p fathom-benches --bench allocation`.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use std::f64::consts::PI;
use verify::allocation::{
    thrust_limits, Allocation, Allocator, InverseAllocator, QpSettings, ThrusterRole,
    DEFAULT_SLACK_WEIGHT_RATIO,
};

const B: [f64; 4] = [-1.0, -1.0, 0.585, -0.585];

fn standin_limits(n_max: f64) -> (f64, f64) {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../specs/propellers/wageningen-b4-70-pd1.0.toml"
    );
    let text = std::fs::read_to_string(path).expect("propeller data");
    let v: toml::Table = toml::from_str(&text).expect("propeller toml");
    let arr = |k: &str| -> Vec<f64> {
        v[k].as_array()
            .expect("array")
            .iter()
            .map(|x| x.as_float().expect("float"))
            .collect()
    };
    let (at, bt) = (arr("AT"), arr("BT"));
    let (d, rho) = (0.073, 1025.0);
    let t = move |n: f64, va: f64| {
        let vr = 0.7 * PI * n * d;
        let beta = va.atan2(vr);
        let ct: f64 = (0..at.len())
            .map(|k| at[k] * (k as f64 * beta).cos() + bt[k] * (k as f64 * beta).sin())
            .sum();
        ct * PI / 8.0 * rho * (va * va + vr * vr) * d * d
    };
    thrust_limits(&t, n_max, 0.0)
}

fn demands(n: usize, scale: f64) -> Vec<[f64; 2]> {
    // Deterministic spread of heave/pitch demands.
    (0..n)
        .map(|i| {
            let a = 2.0 * PI * i as f64 / n as f64;
            [scale * 40.0 * a.cos(), scale * 12.0 * (3.0 * a).sin()]
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let lim = standin_limits(50.0);
    let limits = [lim; 2];
    let roles = [ThrusterRole::Free {
        weight: 1.0,
        bounded: true,
    }; 2];
    let q = [DEFAULT_SLACK_WEIGHT_RATIO; 2];
    let mut qp = Allocator::new(&B, 2, &roles, &q, QpSettings::default()).expect("qp");
    // clarabel alone (the exact shortcut off): what every solve cost before the shortcut.
    let clarabel_only = QpSettings {
        shortcut: false,
        ..QpSettings::default()
    };
    let mut qp_clarabel = Allocator::new(&B, 2, &roles, &q, clarabel_only).expect("qp");
    let mut inv = InverseAllocator::new(&B, 2, &roles).expect("inverse");
    let mut out = Allocation::new(2, 2);
    let fixed = [0.0; 2];
    eprintln!(
        "testbed limits at V_a = 0, 50 rev/s: T ∈ [{:.4}, {:.4}] N",
        lim.0, lim.1
    );

    // Attainable demands (|T| well inside the limits) and saturating ones (2.5× larger).
    for (label, scale) in [("attainable", 0.5), ("saturating", 2.5)] {
        let ds = demands(64, scale);
        let mut i = 0;
        c.bench_function(&format!("qp_update_solve/{label}"), |b| {
            b.iter(|| {
                let d = &ds[i % ds.len()];
                i += 1;
                qp.solve_into(black_box(d), &limits, &fixed, &mut out)
                    .expect("qp solve");
                black_box(out.thrusts[0])
            })
        });
        let mut i = 0;
        c.bench_function(&format!("qp_clarabel_only/{label}"), |b| {
            b.iter(|| {
                let d = &ds[i % ds.len()];
                i += 1;
                qp_clarabel
                    .solve_into(black_box(d), &limits, &fixed, &mut out)
                    .expect("qp solve");
                black_box(out.thrusts[0])
            })
        });
        let mut i = 0;
        c.bench_function(&format!("inverse_allocator/{label}"), |b| {
            b.iter(|| {
                let d = &ds[i % ds.len()];
                i += 1;
                inv.solve_into(black_box(d), &limits, &fixed, &mut out)
                    .expect("inverse");
                black_box(out.thrusts[0])
            })
        });
    }
    // The bare Eq. 8 inverse: T_vf = −Z/2 + M/1.17, T_va = −Z/2 − M/1.17 (a 2×2 solve).
    let ds = demands(64, 0.5);
    let mut i = 0;
    c.bench_function("eq8_direct_2x2", |b| {
        b.iter(|| {
            let d = black_box(&ds[i % ds.len()]);
            i += 1;
            let m = nalgebra::Matrix2::new(B[0], B[1], B[2], B[3]);
            let t = m.lu().solve(&nalgebra::Vector2::new(d[0], d[1]));
            black_box(t)
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
