//! [`StepWork`] buffers kept per thread and reused, so that a caller evaluating one control
//! step at a time (the linearization's residual and Jacobian evaluations, thousands per
//! `fathom stability` check) does not allocate and zero some thirty buffers for each step.
//! For dual numbers those are tens of kilobytes: a fresh `StepWork` was a fifth of a BlueROV2
//! stability check's instructions.
//!
//! A reused buffer is [`StepWork::reset`]: everything [`super::step::step`] carries from one
//! step to the next (the inversion predictors, the saturation flags, the allocation's maps)
//! is cleared; the scratch buffers keep their contents, which `step` writes before it reads
//! (test `a_reused_step_work_gives_a_fresh_ones_bits`, which poisons them with NaN first).

use super::setup::Setup;
use super::step::{StepScalar, StepWork};
use std::any::Any;
use std::cell::RefCell;

/// At most this many buffers are kept per thread (of any scalar type and size).
const KEPT: usize = 8;

thread_local! {
    static POOL: RefCell<Vec<Box<dyn Any>>> = const { RefCell::new(Vec::new()) };
}

/// A buffer for `setup` on scalar `S`: a kept one that fits, reset, or a new one.
pub(crate) fn take<S: StepScalar + 'static>(setup: &Setup) -> Box<StepWork<S>> {
    let kept = POOL
        .try_with(|p| {
            let mut p = p.try_borrow_mut().ok()?;
            let i = p.iter().position(|b| {
                b.downcast_ref::<StepWork<S>>()
                    .is_some_and(|w| w.fits(setup))
            })?;
            p.swap_remove(i).downcast::<StepWork<S>>().ok()
        })
        .ok()
        .flatten();
    match kept {
        Some(mut w) => {
            w.reset();
            w
        }
        None => Box::new(StepWork::new(setup, None)),
    }
}

/// Keep `w` for the next [`take`] on this thread (dropped if the pool is full).
pub(crate) fn give<S: StepScalar + 'static>(w: Box<StepWork<S>>) {
    let _ = POOL.try_with(|p| {
        if let Ok(mut p) = p.try_borrow_mut() {
            if p.len() < KEPT {
                p.push(w);
            }
        }
    });
}
