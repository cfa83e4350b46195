//! [`ClosedLoop::new`]: the loop built ([`ClosedLoop`]'s own checks and parts), then, with QP
//! allocation, its active set fixed at the trim (`qp::fix_active_set`: trim and active set
//! iterated until the set reproduces itself), so that the linearization differentiates the
//! QP's map for that set.

use super::closed_loop::ClosedLoop;
use super::operating::OperatingPoint;
use super::StabilityError;
use crate::model::VehicleModel;
use crate::scenario::{Allocation, ControllerSpec, Scenario};
use fathom_control::{Controller, Structure};

impl<'a> ClosedLoop<'a> {
    /// The loop of `controller` of `scenario` with the plant `plant` and the controller's model
    /// `law_model` at `op` (see [`OperatingPoint::at_start`]).
    pub fn new(
        plant: &'a dyn VehicleModel,
        law_model: &'a dyn VehicleModel,
        scenario: &Scenario,
        controller: &ControllerSpec,
        op: OperatingPoint,
    ) -> Result<Self, StabilityError> {
        let mut cl = ClosedLoop::unfixed(plant, law_model, scenario, controller, op)?;
        if cl.setup.allocation == Allocation::Qp {
            let qp = super::qp::fix_active_set(&mut cl)?;
            cl.set_qp_trim(qp);
        }
        Ok(cl)
    }

    /// The loop of a law of your own on `scenario` (its allocation, references, disturbance
    /// and timing; its `[[controller]]` tables are not used): `make_law` builds the law on the
    /// scenario's PFL structure on `law_model`. Everything else as [`ClosedLoop::new`]: the
    /// same linearization, and [`super::analyse`] judges the eigenvalues against the poles
    /// the law declares ([`fathom_control::ControllerInfo::designed_poles`]).
    pub fn for_law(
        plant: &'a dyn VehicleModel,
        law_model: &'a dyn VehicleModel,
        scenario: &Scenario,
        op: OperatingPoint,
        make_law: impl FnOnce(Structure) -> Box<dyn Controller>,
    ) -> Result<Self, StabilityError> {
        let mut cl =
            ClosedLoop::unfixed_with(plant, law_model, scenario, op, |st| Ok(make_law(st)))?;
        if cl.setup.allocation == Allocation::Qp {
            let qp = super::qp::fix_active_set(&mut cl)?;
            cl.set_qp_trim(qp);
        }
        Ok(cl)
    }
}
