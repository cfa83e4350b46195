//! The deployed autopilot commands what Fathom verified: driven along `scenario.toml` (the
//! paper's scenario) with the simulator's state at each step as its measurement, its
//! propeller speeds equal, bit for bit at every one of the 12 001 steps, the speeds of the
//! simulation `fathom simulate` runs (`verify::sim::simulate` on the compiled testbed), for FL
//! and the α-UDE. Its step allocates nothing (a counting global allocator), and bad input is
//! an error.

use deploy_controller::{DepthPitchAutopilot, Setpoint, N_STATES, N_THRUSTERS};
use fathom_control::{AutopilotError, ControlLaw};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::Path;
use verify::sim::Setup;
use verify::{load_model_on, Backend};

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

fn allocations() -> u64 {
    ALLOCS.with(Cell::get)
}

fn here(file: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(file)
}

/// Drive `pilot` along the simulation of controller `name` of `scenario.toml`; the steps
/// compared and the allocations their `step` calls made.
fn replay<L: ControlLaw>(mut pilot: DepthPitchAutopilot<L>, name: &str) -> (usize, u64) {
    let (model, backend) = load_model_on(
        &here("../../specs/testbed_auv.toml"),
        Some(Backend::Compiled),
    )
    .unwrap();
    assert_eq!(backend, Backend::Compiled);
    let sc = verify::scenario::load(&here("scenario.toml")).unwrap();
    let spec = sc.controllers.iter().find(|c| c.name == name).unwrap();
    let log = verify::sim::simulate(model.as_ref(), &sc, spec).unwrap();
    let setup = Setup::new(model.as_ref(), &sc).unwrap();
    assert_eq!(log.log_every, 1, "every step is logged");
    assert_eq!(log.len(), setup.n_steps + 1);
    assert_eq!(setup.state_names.len(), N_STATES);
    let mut allocated = 0;
    let mut r = Setpoint::default();
    for k in 0..log.len() {
        let t = log.t[k];
        setup.reference_at(t, &mut r.eta_d, &mut r.eta_d_dot, &mut r.eta_d_ddot);
        let mut x = [0.0; N_STATES];
        x.copy_from_slice(log.x.get(k).unwrap());
        let before = allocations();
        let n = pilot.step(&x, &r, setup.dt).unwrap();
        allocated += allocations() - before;
        let simulated = log.speed.get(k).unwrap();
        assert_eq!(simulated.len(), N_THRUSTERS);
        for j in 0..N_THRUSTERS {
            assert_eq!(
                n[j].to_bits(),
                simulated[j].to_bits(),
                "{name}, t = {t} s, thruster {j}: deployed {} rev/s, simulated {} rev/s",
                n[j],
                simulated[j]
            );
        }
    }
    (log.len(), allocated)
}

#[test]
fn the_deployed_alpha_ude_commands_what_fathom_simulates() {
    let (steps, allocated) = replay(DepthPitchAutopilot::alpha_ude().unwrap(), "alpha_ude");
    assert_eq!(steps, 12_001);
    assert_eq!(allocated, 0, "the step allocates nothing");
}

#[test]
fn the_deployed_fl_commands_what_fathom_simulates() {
    let (steps, allocated) = replay(DepthPitchAutopilot::feedback_linearization().unwrap(), "fl");
    assert_eq!(steps, 12_001);
    assert_eq!(allocated, 0);
}

/// The body-frame PID (derivative filter, anti-windup; the autopilot forms J⁻¹ = M⁻¹ M_θ as
/// the simulator does) and the PD with restoring compensation (g(η) = Λ(η, 0) likewise).
#[test]
fn the_deployed_pid_family_commands_what_fathom_simulates() {
    let (steps, allocated) = replay(DepthPitchAutopilot::pid().unwrap(), "pid");
    assert_eq!((steps, allocated), (12_001, 0));
    let (steps, allocated) = replay(DepthPitchAutopilot::pd_restoring().unwrap(), "pd_restoring");
    assert_eq!((steps, allocated), (12_001, 0));
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let mut pilot = DepthPitchAutopilot::alpha_ude().unwrap();
    let r = Setpoint::hold(5.0, 0.0);
    let mut x = [0.0; N_STATES];
    x[4] = f64::NAN;
    match pilot.step(&x, &r, 0.01) {
        Err(AutopilotError::NonFinite { what, index }) => {
            assert_eq!((what, index), ("measurement", 4));
        }
        other => panic!("{other:?}"),
    }
    let x = [0.0; N_STATES];
    let bad = Setpoint::hold(f64::INFINITY, 0.0);
    assert!(matches!(
        pilot.step(&x, &bad, 0.01),
        Err(AutopilotError::NonFinite {
            what: "reference",
            index: 1
        })
    ));
    assert!(matches!(
        pilot.step(&x, &r, -0.01),
        Err(AutopilotError::TimeStep(_))
    ));
    // A demand far beyond the thrusters (1 km deeper) is clamped at the speed limit or
    // refused with a located error, never a panic.
    let far = Setpoint::hold(1000.0, 0.0);
    match pilot.step(&x, &far, 0.01) {
        Ok(n) => assert!(n.iter().all(|v| v.is_finite())),
        Err(e) => assert!(!e.to_string().is_empty()),
    }
}

/// The α-UDE with the paper's exact accelerometer needs the plant's acceleration map with
/// the true disturbance, which a vehicle does not have: the autopilot refuses it at set-up.
#[test]
fn a_law_that_needs_the_true_disturbance_is_refused() {
    use deploy_controller::{testbed_auv, HEAVE, PITCH};
    use fathom_control::{inverse_allocation, AccelRealization, AlphaUde, Autopilot, Uncontrolled};
    let model = testbed_auv::Model::nominal();
    let fixed = [Some(12.5), None, None];
    let (st, map) =
        inverse_allocation(&model, &[HEAVE, PITCH], Uncontrolled::Constrained, &fixed).unwrap();
    let exact = AlphaUde::new(
        "exact".into(),
        st,
        vec![1.0, 1.0],
        vec![2.5, 2.0],
        vec![2.5, 2.5],
        vec![0.9, 0.85],
        AccelRealization::Exact,
    );
    match Autopilot::new(model, exact, map, &fixed) {
        Err(AutopilotError::Setup(m)) => assert!(m.contains("only in simulation"), "{m}"),
        other => panic!("{other:?}"),
    }
}
