//! No heap allocation in the simulator's step loop.
//!
//! A counting `#[global_allocator]` counts the allocations (alloc, alloc_zeroed, realloc) of
//! the calling thread. A run allocates during its set-up (the `Setup`, the controller, the
//! buffers of the step, the log's rows reserved for every logged step) and then steps; so if
//! the number of allocations of a whole run does not depend on its number of steps, the
//! steps allocate nothing. Checked on the compiled testbed for FL and α-UDE (exact
//! accelerometer, inverse allocation), with the log kept (`sim::simulate`) and without it
//! (`sim::simulate_indices`, the Monte Carlo's run).
//!
//! The QP path (`allocation = "qp"`) is measured and printed, not asserted: clarabel's solve
//! allocates internally (its KKT update and iteration), which `verify/src/allocation/` does not
//! control; everything else in its step is preallocated as on the inverse path.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::Path;
use verify::metrics::EnergySource;
use verify::scenario::Scenario;
use verify::{load_model_on, Backend, VehicleModel};

struct Counting;

thread_local! {
    static ALLOCS: Cell<u64> = const { Cell::new(0) };
}

fn count() {
    let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
}

// SAFETY: every call is forwarded to the system allocator unchanged; the counter is a
// thread-local `Cell` with a const initializer (no allocation, no destructor).
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        System.alloc(layout)
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count();
        System.alloc_zeroed(layout)
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        System.realloc(ptr, layout, new_size)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made by `f` on this thread.
fn allocations<T>(f: impl FnOnce() -> T) -> (u64, T) {
    let before = ALLOCS.with(Cell::get);
    let r = f();
    (ALLOCS.with(Cell::get) - before, r)
}

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
}

fn compiled(spec: &str) -> Box<dyn VehicleModel> {
    let (m, backend) = load_model_on(&root().join(spec), Some(Backend::Compiled)).unwrap();
    assert_eq!(backend, Backend::Compiled, "{spec} is compiled in");
    m
}

fn scenario(file: &str, duration: f64) -> Scenario {
    let mut sc = verify::scenario::load(&root().join(file)).unwrap();
    sc.duration = duration;
    sc
}

/// Allocations of a logged run and of an indices-only run of controller `c`, `steps` steps.
fn per_run(model: &dyn VehicleModel, file: &str, c: usize, steps: usize) -> (u64, u64) {
    let sc = scenario(file, steps as f64 * 0.01);
    assert_eq!(sc.step, 0.01);
    let energy = EnergySource::default();
    let (logged, log) = allocations(|| verify::sim::simulate(model, &sc, &sc.controllers[c]));
    let log = log.unwrap();
    assert_eq!(log.len(), steps + 1);
    let (indices, run) =
        allocations(|| verify::sim::simulate_indices(model, &sc, &sc.controllers[c], &energy));
    run.unwrap();
    (logged, indices)
}

#[test]
fn the_step_loop_does_not_allocate() {
    let model = compiled("specs/testbed_auv.toml");
    let sc = scenario("scenarios/paper.toml", 1.0);
    let names: Vec<&str> = sc.controllers.iter().map(|c| c.kind.as_str()).collect();
    assert_eq!(names, ["fl", "alpha_ude"]);
    for (c, name) in names.iter().enumerate() {
        let short = per_run(model.as_ref(), "scenarios/paper.toml", c, 50);
        let long = per_run(model.as_ref(), "scenarios/paper.toml", c, 3000);
        eprintln!(
            "{name}: allocations per run (logged, indices only): {short:?} for 50 steps, {long:?} for 3000"
        );
        assert!(short.0 > 0 && short.1 > 0, "the counter counts");
        assert_eq!(
            short, long,
            "{name}: 2950 more steps must not allocate more"
        );
    }
}

#[test]
fn the_qp_path_allocates_only_inside_clarabel() {
    let model = compiled("specs/testbed_auv_limited.toml");
    let (a, b) = (200, 1200);
    let short = per_run(model.as_ref(), "scenarios/paper_qp_anti_windup.toml", 0, a);
    let long = per_run(model.as_ref(), "scenarios/paper_qp_anti_windup.toml", 0, b);
    eprintln!(
        "QP (clarabel): {:.1} allocations per step (logged run), {:.1} (indices only)",
        (long.0 as f64 - short.0 as f64) / (b - a) as f64,
        (long.1 as f64 - short.1 as f64) / (b - a) as f64
    );
}
