//! The generated testbed functions against a hand-written nalgebra implementation of the same
//! equations (`fathom_tests::nalgebra_testbed`), in the same run: `xdot`, `dfdx`, `dfdn`
//! (baked and runtime-parameter modules), the fused `xdot_and_jacobians` against the three
//! calls, and the per-thruster thrust. After the criterion groups it prints the ratios of the
//! medians (nalgebra / generated, and three calls / fused).
//!
//! Every contender is called through an opaque function pointer ([`opaque`]), as a C harness
//! calls CasADi's compiled function and as the simulator calls the model (through
//! `dyn VehicleModel`): the compiler can inline none of them into the timing loop. Without it,
//! whether a contender is inlined is the compiler's choice per call site (the runtime-parameter
//! `xdot` was inlined, the baked one was not), and an inlined body lets consecutive iterations
//! overlap, so the timings were not of the same thing.
//!
//! The baked testbed with fused multiply-adds (`generated::testbed_auv_baked_fma`) is timed
//! beside them where the CPU has FMA (detected at run time on x86-64, through
//! `#[target_feature(enable = "fma")]` callers, [`fma`]): the conditions of the CasADi anchor
//! (`gcc -O3 -march=native`).
//!
//! `cargo bench -p fathom-benches --bench model`

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use fathom_tests::nalgebra_testbed::Matrix6x3;
use fathom_tests::nalgebra_testbed::NalgebraTestbed;
use generated::{testbed_auv, testbed_auv_baked};
use nalgebra::{Matrix6, Vector3, Vector6};
use std::time::Instant;

/// A state and speeds in the paper scenario's range (descending, pitching, all thrusters on).
const X: [f64; 6] = [3.0, 2.5, 0.12, 0.42, 0.08, -0.05];
const N: [f64; 3] = [12.5, 60.0, -35.0];

/// `f` behind [`black_box`]: a function pointer the compiler cannot see through, so every call
/// through it is a real call (module doc).
fn opaque<F: Copy>(f: F) -> F {
    black_box(f)
}

/// A model function of (state, speeds) as a function pointer.
type ModelFn<M, X, N, R> = fn(&M, &X, &N) -> R;
/// A thrust function of (n, V_a) as a function pointer.
type ThrustFn<M, R> = fn(&M, f64, f64) -> R;
type Baked = testbed_auv_baked::Model;
type BakedFma = generated::testbed_auv_baked_fma::Model;
type Runtime = testbed_auv::Model;
type Na = NalgebraTestbed;
/// ẋ, ∂f/∂x, ∂f/∂n of the generated modules.
type Fused = ([f64; 6], [[f64; 6]; 6], [[f64; 3]; 6]);
type XdotFn<M> = ModelFn<M, [f64; 6], [f64; 3], [f64; 6]>;
type DfdxFn<M> = ModelFn<M, [f64; 6], [f64; 3], [[f64; 6]; 6]>;
type DfdnFn<M> = ModelFn<M, [f64; 6], [f64; 3], [[f64; 3]; 6]>;
type FusedFn<M> = ModelFn<M, [f64; 6], [f64; 3], Fused>;
type NaFn<R> = ModelFn<Na, Vector6<f64>, Vector3<f64>, R>;

/// The contenders, each an opaque function pointer ([`opaque`]).
struct Calls {
    baked_xdot: XdotFn<Baked>,
    baked_dfdx: DfdxFn<Baked>,
    baked_dfdn: DfdnFn<Baked>,
    baked_fused: FusedFn<Baked>,
    runtime_xdot: XdotFn<Runtime>,
    runtime_dfdx: DfdxFn<Runtime>,
    runtime_dfdn: DfdnFn<Runtime>,
    runtime_fused: FusedFn<Runtime>,
    na_xdot: NaFn<Vector6<f64>>,
    na_dfdx: NaFn<Matrix6<f64>>,
    na_dfdn: NaFn<Matrix6x3>,
    thrust_vf: ThrustFn<Baked, f64>,
    dthrust_vf: ThrustFn<Baked, (f64, f64)>,
    thrust_and_dthrust_vf: ThrustFn<Baked, (f64, f64, f64)>,
    na_thrust: ThrustFn<Na, (f64, f64, f64)>,
    /// `xdot`, `dfdx`, `xdot_and_jacobians` of the FMA module, when the CPU has FMA.
    fma: Option<(XdotFn<BakedFma>, DfdxFn<BakedFma>, FusedFn<BakedFma>)>,
}

/// The FMA module's functions compiled with the `fma` target feature: each `#[inline]`
/// generated function is inlined into a `#[target_feature(enable = "fma")]` caller, so its
/// `mul_add`s are instructions. `None` when the CPU has no FMA.
#[cfg(target_arch = "x86_64")]
mod fma {
    use super::{BakedFma, Fused, FusedFn};
    use super::{DfdxFn, XdotFn};

    #[target_feature(enable = "fma")]
    unsafe fn xdot_fma(m: &BakedFma, x: &[f64; 6], n: &[f64; 3]) -> [f64; 6] {
        m.xdot(x, n)
    }
    #[target_feature(enable = "fma")]
    unsafe fn dfdx_fma(m: &BakedFma, x: &[f64; 6], n: &[f64; 3]) -> [[f64; 6]; 6] {
        m.dfdx(x, n)
    }
    #[target_feature(enable = "fma")]
    unsafe fn fused_fma(m: &BakedFma, x: &[f64; 6], n: &[f64; 3]) -> Fused {
        m.xdot_and_jacobians(x, n)
    }
    fn xdot(m: &BakedFma, x: &[f64; 6], n: &[f64; 3]) -> [f64; 6] {
        // SAFETY: handed out by `calls` only after `is_x86_feature_detected!("fma")`.
        unsafe { xdot_fma(m, x, n) }
    }
    fn dfdx(m: &BakedFma, x: &[f64; 6], n: &[f64; 3]) -> [[f64; 6]; 6] {
        // SAFETY: as `xdot`.
        unsafe { dfdx_fma(m, x, n) }
    }
    fn fused(m: &BakedFma, x: &[f64; 6], n: &[f64; 3]) -> Fused {
        // SAFETY: as `xdot`.
        unsafe { fused_fma(m, x, n) }
    }
    pub(super) fn calls() -> Option<(XdotFn<BakedFma>, DfdxFn<BakedFma>, FusedFn<BakedFma>)> {
        std::arch::is_x86_feature_detected!("fma").then_some((
            xdot as XdotFn<BakedFma>,
            dfdx as DfdxFn<BakedFma>,
            fused as FusedFn<BakedFma>,
        ))
    }
}

/// On aarch64 FMA is part of the base instruction set.
#[cfg(target_arch = "aarch64")]
mod fma {
    use super::{BakedFma, DfdxFn, FusedFn, XdotFn};
    pub(super) fn calls() -> Option<(XdotFn<BakedFma>, DfdxFn<BakedFma>, FusedFn<BakedFma>)> {
        Some((BakedFma::xdot, BakedFma::dfdx, BakedFma::xdot_and_jacobians))
    }
}

#[cfg(not(any(target_arch = "x86_64", target_arch = "aarch64")))]
mod fma {
    use super::{BakedFma, DfdxFn, FusedFn, XdotFn};
    pub(super) fn calls() -> Option<(XdotFn<BakedFma>, DfdxFn<BakedFma>, FusedFn<BakedFma>)> {
        None
    }
}

impl Calls {
    fn new() -> Self {
        Calls {
            baked_xdot: opaque(testbed_auv_baked::Model::xdot),
            baked_dfdx: opaque(testbed_auv_baked::Model::dfdx),
            baked_dfdn: opaque(testbed_auv_baked::Model::dfdn),
            baked_fused: opaque(testbed_auv_baked::Model::xdot_and_jacobians),
            runtime_xdot: opaque(testbed_auv::Model::xdot),
            runtime_dfdx: opaque(testbed_auv::Model::dfdx),
            runtime_dfdn: opaque(testbed_auv::Model::dfdn),
            runtime_fused: opaque(testbed_auv::Model::xdot_and_jacobians),
            na_xdot: opaque(NalgebraTestbed::xdot),
            na_dfdx: opaque(NalgebraTestbed::dfdx),
            na_dfdn: opaque(NalgebraTestbed::dfdn),
            thrust_vf: opaque(testbed_auv_baked::Model::thrust_vf),
            dthrust_vf: opaque(testbed_auv_baked::Model::dthrust_vf),
            thrust_and_dthrust_vf: opaque(testbed_auv_baked::Model::thrust_and_dthrust_vf),
            na_thrust: opaque(NalgebraTestbed::thrust_and_derivatives),
            fma: opaque(fma::calls()),
        }
    }

    /// ẋ, ∂f/∂x and ∂f/∂n of the baked module as three calls.
    fn baked_three(&self, m: &Baked, x: &[f64; 6], n: &[f64; 3]) -> Fused {
        (
            (self.baked_xdot)(m, x, n),
            (self.baked_dfdx)(m, x, n),
            (self.baked_dfdn)(m, x, n),
        )
    }

    /// The same three of the nalgebra code.
    fn na_three(
        &self,
        m: &Na,
        x: &Vector6<f64>,
        n: &Vector3<f64>,
    ) -> (Vector6<f64>, Matrix6<f64>, Matrix6x3) {
        (
            (self.na_xdot)(m, x, n),
            (self.na_dfdx)(m, x, n),
            (self.na_dfdn)(m, x, n),
        )
    }
}

fn bench(c: &mut Criterion) {
    let baked = testbed_auv_baked::Model::nominal();
    let runtime = testbed_auv::Model::nominal();
    let na = NalgebraTestbed::paper();
    let (xv, nv) = (Vector6::from_row_slice(&X), Vector3::from_row_slice(&N));
    let f = Calls::new();
    let baked_fma = BakedFma::nominal();

    let mut g = c.benchmark_group("testbed_xdot");
    g.bench_function("baked", |b| {
        b.iter(|| (f.baked_xdot)(&baked, black_box(&X), black_box(&N)))
    });
    g.bench_function("runtime", |b| {
        b.iter(|| (f.runtime_xdot)(&runtime, black_box(&X), black_box(&N)))
    });
    g.bench_function("nalgebra", |b| {
        b.iter(|| (f.na_xdot)(&na, black_box(&xv), black_box(&nv)))
    });
    if let Some((xdot, _, _)) = f.fma {
        g.bench_function("baked_fma", |b| {
            b.iter(|| xdot(&baked_fma, black_box(&X), black_box(&N)))
        });
    }
    g.finish();

    let mut g = c.benchmark_group("testbed_dfdx");
    g.bench_function("baked", |b| {
        b.iter(|| (f.baked_dfdx)(&baked, black_box(&X), black_box(&N)))
    });
    g.bench_function("runtime", |b| {
        b.iter(|| (f.runtime_dfdx)(&runtime, black_box(&X), black_box(&N)))
    });
    g.bench_function("nalgebra", |b| {
        b.iter(|| (f.na_dfdx)(&na, black_box(&xv), black_box(&nv)))
    });
    if let Some((_, dfdx, _)) = f.fma {
        g.bench_function("baked_fma", |b| {
            b.iter(|| dfdx(&baked_fma, black_box(&X), black_box(&N)))
        });
    }
    g.finish();

    let mut g = c.benchmark_group("testbed_dfdn");
    g.bench_function("baked", |b| {
        b.iter(|| (f.baked_dfdn)(&baked, black_box(&X), black_box(&N)))
    });
    g.bench_function("runtime", |b| {
        b.iter(|| (f.runtime_dfdn)(&runtime, black_box(&X), black_box(&N)))
    });
    g.bench_function("nalgebra", |b| {
        b.iter(|| (f.na_dfdn)(&na, black_box(&xv), black_box(&nv)))
    });
    g.finish();

    let mut g = c.benchmark_group("testbed_xdot_and_jacobians");
    g.bench_function("baked_fused", |b| {
        b.iter(|| (f.baked_fused)(&baked, black_box(&X), black_box(&N)))
    });
    g.bench_function("baked_three_calls", |b| {
        b.iter(|| f.baked_three(&baked, black_box(&X), black_box(&N)))
    });
    g.bench_function("runtime_fused", |b| {
        b.iter(|| (f.runtime_fused)(&runtime, black_box(&X), black_box(&N)))
    });
    g.bench_function("nalgebra_three_calls", |b| {
        b.iter(|| f.na_three(&na, black_box(&xv), black_box(&nv)))
    });
    if let Some((_, _, fused)) = f.fma {
        g.bench_function("baked_fma_fused", |b| {
            b.iter(|| fused(&baked_fma, black_box(&X), black_box(&N)))
        });
    }
    g.finish();

    let mut g = c.benchmark_group("testbed_thrust_vf");
    g.bench_function("baked_thrust", |b| {
        b.iter(|| (f.thrust_vf)(&baked, black_box(N[1]), black_box(-0.11)))
    });
    g.bench_function("baked_thrust_and_dthrust", |b| {
        b.iter(|| (f.thrust_and_dthrust_vf)(&baked, black_box(N[1]), black_box(-0.11)))
    });
    g.bench_function("baked_thrust_then_dthrust", |b| {
        b.iter(|| {
            let (n, va) = (black_box(N[1]), black_box(-0.11));
            ((f.thrust_vf)(&baked, n, va), (f.dthrust_vf)(&baked, n, va))
        })
    });
    g.bench_function("nalgebra_thrust_and_derivatives", |b| {
        b.iter(|| (f.na_thrust)(&na, black_box(N[1]), black_box(-0.11)))
    });
    g.finish();

    ratios(&f, &baked, &runtime, &na, &xv, &nv);
}

/// A contender of [`paired`]: the call `$call`, its result kept alive by [`black_box`].
macro_rules! timed {
    ($call:expr) => {
        &mut || {
            black_box($call);
        }
    };
}

/// ns per call of one batch of `iters` calls of `f`.
fn batch_ns(iters: u32, f: &mut dyn FnMut()) -> f64 {
    let start = Instant::now();
    for _ in 0..iters {
        f();
    }
    start.elapsed().as_secs_f64() * 1e9 / f64::from(iters)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Paired timing: 31 rounds, each one batch of `iters` calls of every contender, one after
/// another (the order rotating from round to round), so that a drift of the machine's speed
/// (this VM's runs differ by up to 2× within a minute) falls on all contenders of a round
/// alike. Returns each contender's median ns per call, and for every contender k the median
/// over the rounds of its time divided by contender 0's (its ratio against `fs[0]`).
fn paired(iters: u32, fs: &mut [&mut dyn FnMut()]) -> (Vec<f64>, Vec<f64>) {
    let n = fs.len();
    let mut t = vec![Vec::with_capacity(31); n];
    for round in 0..31 {
        let mut this = vec![0.0; n];
        for k in 0..n {
            let c = (k + round) % n;
            this[c] = batch_ns(iters, fs[c]);
        }
        for c in 0..n {
            t[c].push(this[c]);
        }
    }
    let ratios = (0..n)
        .map(|c| median(t[c].iter().zip(&t[0]).map(|(a, b)| a / b).collect()))
        .collect();
    (t.into_iter().map(median).collect(), ratios)
}

/// The ratios of this run, each from paired rounds ([`paired`]).
fn ratios(
    f: &Calls,
    baked: &testbed_auv_baked::Model,
    runtime: &testbed_auv::Model,
    na: &NalgebraTestbed,
    xv: &Vector6<f64>,
    nv: &Vector3<f64>,
) {
    let it = 20_000;
    let (x, n) = (&X, &N);
    println!(
        "\nmedian ns per call (this run, paired rounds)   baked   runtime  nalgebra  \
         nalgebra/baked  nalgebra/runtime"
    );
    let row = |name: &str, fs: &mut [&mut dyn FnMut()]| {
        let (t, r) = paired(it, fs);
        println!(
            "{name:<45} {:>7.1} {:>9.1} {:>9.1} {:>15.2} {:>17.2}",
            t[0],
            t[1],
            t[2],
            r[2],
            r[2] / r[1]
        );
    };
    row(
        "xdot",
        &mut [
            timed!((f.baked_xdot)(baked, black_box(x), black_box(n))),
            timed!((f.runtime_xdot)(runtime, black_box(x), black_box(n))),
            timed!((f.na_xdot)(na, black_box(xv), black_box(nv))),
        ],
    );
    row(
        "dfdx",
        &mut [
            timed!((f.baked_dfdx)(baked, black_box(x), black_box(n))),
            timed!((f.runtime_dfdx)(runtime, black_box(x), black_box(n))),
            timed!((f.na_dfdx)(na, black_box(xv), black_box(nv))),
        ],
    );
    row(
        "dfdn",
        &mut [
            timed!((f.baked_dfdn)(baked, black_box(x), black_box(n))),
            timed!((f.runtime_dfdn)(runtime, black_box(x), black_box(n))),
            timed!((f.na_dfdn)(na, black_box(xv), black_box(nv))),
        ],
    );
    let (t, r) = paired(
        it,
        &mut [
            timed!((f.baked_fused)(baked, black_box(x), black_box(n))),
            timed!(f.baked_three(baked, black_box(x), black_box(n))),
            timed!(f.na_three(na, black_box(xv), black_box(nv))),
        ],
    );
    println!(
        "xdot_and_jacobians (baked)     fused {:.1} ns, three calls {:.1} ns (ratio {:.2}), \
         nalgebra three calls {:.1} ns (nalgebra/fused {:.2})",
        t[0], t[1], r[1], t[2], r[2]
    );
    let Some((xdot_fma, dfdx_fma, fused_fma)) = f.fma else {
        println!("fused multiply-adds: this CPU has no FMA; the FMA module is not timed");
        return;
    };
    let m = BakedFma::nominal();
    println!(
        "\nmedian ns per call (this run, paired rounds)   baked  baked_fma  baked/fma  \
         nalgebra/baked_fma"
    );
    let row = |name: &str, fs: &mut [&mut dyn FnMut()]| {
        let (t, r) = paired(it, fs);
        println!(
            "{name:<45} {:>7.1} {:>10.1} {:>10.2} {:>19.2}",
            t[0],
            t[1],
            1.0 / r[1],
            r[2] / r[1]
        );
    };
    row(
        "xdot",
        &mut [
            timed!((f.baked_xdot)(baked, black_box(x), black_box(n))),
            timed!(xdot_fma(&m, black_box(x), black_box(n))),
            timed!((f.na_xdot)(na, black_box(xv), black_box(nv))),
        ],
    );
    row(
        "dfdx",
        &mut [
            timed!((f.baked_dfdx)(baked, black_box(x), black_box(n))),
            timed!(dfdx_fma(&m, black_box(x), black_box(n))),
            timed!((f.na_dfdx)(na, black_box(xv), black_box(nv))),
        ],
    );
    row(
        "xdot_and_jacobians",
        &mut [
            timed!((f.baked_fused)(baked, black_box(x), black_box(n))),
            timed!(fused_fma(&m, black_box(x), black_box(n))),
            timed!(f.na_three(na, black_box(xv), black_box(nv))),
        ],
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
