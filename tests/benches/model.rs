//! The generated testbed functions against a hand-written nalgebra implementation of the same
//! equations (`fathom_tests::nalgebra_testbed`), in the same run: `xdot`, `dfdx`, `dfdn`
//! (baked and runtime-parameter modules), the fused `xdot_and_jacobians` against the three
//! calls, and the per-thruster thrust. After the criterion groups it prints the ratios of the
//! medians (nalgebra / generated, and three calls / fused).
//!
//! `cargo bench -p fathom-tests --bench model`

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use fathom_tests::nalgebra_testbed::NalgebraTestbed;
use generated::{testbed_auv, testbed_auv_baked};
use nalgebra::{Vector3, Vector6};
use std::time::Instant;

/// A state and speeds in the paper scenario's range (descending, pitching, all thrusters on).
const X: [f64; 6] = [3.0, 2.5, 0.12, 0.42, 0.08, -0.05];
const N: [f64; 3] = [12.5, 60.0, -35.0];

fn bench(c: &mut Criterion) {
    let baked = testbed_auv_baked::Model::nominal();
    let runtime = testbed_auv::Model::nominal();
    let na = NalgebraTestbed::paper();
    let (xv, nv) = (Vector6::from_row_slice(&X), Vector3::from_row_slice(&N));

    let mut g = c.benchmark_group("testbed_xdot");
    g.bench_function("baked", |b| {
        b.iter(|| baked.xdot(black_box(&X), black_box(&N)))
    });
    g.bench_function("runtime", |b| {
        b.iter(|| runtime.xdot(black_box(&X), black_box(&N)))
    });
    g.bench_function("nalgebra", |b| {
        b.iter(|| na.xdot(black_box(&xv), black_box(&nv)))
    });
    g.finish();

    let mut g = c.benchmark_group("testbed_dfdx");
    g.bench_function("baked", |b| {
        b.iter(|| baked.dfdx(black_box(&X), black_box(&N)))
    });
    g.bench_function("runtime", |b| {
        b.iter(|| runtime.dfdx(black_box(&X), black_box(&N)))
    });
    g.bench_function("nalgebra", |b| {
        b.iter(|| na.dfdx(black_box(&xv), black_box(&nv)))
    });
    g.finish();

    let mut g = c.benchmark_group("testbed_dfdn");
    g.bench_function("baked", |b| {
        b.iter(|| baked.dfdn(black_box(&X), black_box(&N)))
    });
    g.bench_function("runtime", |b| {
        b.iter(|| runtime.dfdn(black_box(&X), black_box(&N)))
    });
    g.bench_function("nalgebra", |b| {
        b.iter(|| na.dfdn(black_box(&xv), black_box(&nv)))
    });
    g.finish();

    let mut g = c.benchmark_group("testbed_xdot_and_jacobians");
    g.bench_function("baked_fused", |b| {
        b.iter(|| baked.xdot_and_jacobians(black_box(&X), black_box(&N)))
    });
    g.bench_function("baked_three_calls", |b| {
        b.iter(|| {
            let (x, n) = (black_box(&X), black_box(&N));
            (baked.xdot(x, n), baked.dfdx(x, n), baked.dfdn(x, n))
        })
    });
    g.bench_function("runtime_fused", |b| {
        b.iter(|| runtime.xdot_and_jacobians(black_box(&X), black_box(&N)))
    });
    g.bench_function("nalgebra_three_calls", |b| {
        b.iter(|| {
            let (x, n) = (black_box(&xv), black_box(&nv));
            (na.xdot(x, n), na.dfdx(x, n), na.dfdn(x, n))
        })
    });
    g.finish();

    let mut g = c.benchmark_group("testbed_thrust_vf");
    g.bench_function("baked_thrust", |b| {
        b.iter(|| baked.thrust_vf(black_box(N[1]), black_box(-0.11)))
    });
    g.bench_function("baked_thrust_and_dthrust", |b| {
        b.iter(|| baked.thrust_and_dthrust_vf(black_box(N[1]), black_box(-0.11)))
    });
    g.bench_function("baked_thrust_then_dthrust", |b| {
        b.iter(|| {
            let (n, va) = (black_box(N[1]), black_box(-0.11));
            (baked.thrust_vf(n, va), baked.dthrust_vf(n, va))
        })
    });
    g.bench_function("nalgebra_thrust_and_derivatives", |b| {
        b.iter(|| na.thrust_and_derivatives(black_box(N[1]), black_box(-0.11)))
    });
    g.finish();

    ratios(&baked, &runtime, &na, &xv, &nv);
}

/// Median ns per call of `f` over 31 batches of `iters` calls.
fn median_ns<R>(iters: u32, mut f: impl FnMut() -> R) -> f64 {
    let mut t: Vec<f64> = (0..31)
        .map(|_| {
            let start = Instant::now();
            for _ in 0..iters {
                black_box(f());
            }
            start.elapsed().as_secs_f64() * 1e9 / f64::from(iters)
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[t.len() / 2]
}

/// The ratios of medians within this run, interleaving the contenders batch by batch is not
/// needed: each median is over 31 batches taken back to back.
fn ratios(
    baked: &testbed_auv_baked::Model,
    runtime: &testbed_auv::Model,
    na: &NalgebraTestbed,
    xv: &Vector6<f64>,
    nv: &Vector3<f64>,
) {
    let it = 20_000;
    let (x, n) = (&X, &N);
    let rows: [(&str, f64, f64, f64); 3] = [
        (
            "xdot",
            median_ns(it, || baked.xdot(black_box(x), black_box(n))),
            median_ns(it, || runtime.xdot(black_box(x), black_box(n))),
            median_ns(it, || na.xdot(black_box(xv), black_box(nv))),
        ),
        (
            "dfdx",
            median_ns(it, || baked.dfdx(black_box(x), black_box(n))),
            median_ns(it, || runtime.dfdx(black_box(x), black_box(n))),
            median_ns(it, || na.dfdx(black_box(xv), black_box(nv))),
        ),
        (
            "dfdn",
            median_ns(it, || baked.dfdn(black_box(x), black_box(n))),
            median_ns(it, || runtime.dfdn(black_box(x), black_box(n))),
            median_ns(it, || na.dfdn(black_box(xv), black_box(nv))),
        ),
    ];
    println!("\nmedian ns per call (this run)   baked   runtime  nalgebra  nalgebra/baked  nalgebra/runtime");
    for (name, b, r, a) in rows {
        println!(
            "{name:<30} {b:>7.1} {r:>9.1} {a:>9.1} {:>15.2} {:>17.2}",
            a / b,
            a / r
        );
    }
    let fused = median_ns(it, || baked.xdot_and_jacobians(black_box(x), black_box(n)));
    let three = median_ns(it, || {
        let (x, n) = (black_box(x), black_box(n));
        (baked.xdot(x, n), baked.dfdx(x, n), baked.dfdn(x, n))
    });
    let na3 = median_ns(it, || {
        let (x, n) = (black_box(xv), black_box(nv));
        (na.xdot(x, n), na.dfdx(x, n), na.dfdn(x, n))
    });
    println!(
        "xdot_and_jacobians (baked)     fused {fused:.1} ns, three calls {three:.1} ns \
         (ratio {:.2}), nalgebra three calls {na3:.1} ns (nalgebra/fused {:.2})",
        three / fused,
        na3 / fused
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
