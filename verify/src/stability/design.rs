//! The design model at the trim ([`fathom_control::DesignModel`]): the controller's model
//! linearized in the coordinates (η, η̇ = J(η)ν) the laws work in, for the laws whose designed
//! poles depend on the vehicle (the PID family).
//!
//! With x = (η, ν) and the kinematic rows η̇ = J(η)ν, the map T = ∂(η, η̇)/∂(η, ν) is
//! [[I, 0], [K₁, K₂]] (K₁ = ∂(Jν)/∂η, K₂ = J), so ∂Λ/∂(η, η̇) = ∂Λ/∂(η, ν) T⁻¹:
//! D_η = ∂Λ/∂ν K₂⁻¹ and K_η = ∂Λ/∂η − D_η K₁. The restoring part G_η = ∂g/∂η is ∂Λ/∂η at
//! (η, ν = 0), where Λ = g.

use super::closed_loop::ClosedLoop;
use super::StabilityError;
use fathom_control::DesignModel;
use nalgebra::DMatrix;

/// The controller's model linearized at the closed-loop state `state` (its first ns entries
/// are the vehicle's).
pub fn design_model(cl: &ClosedLoop<'_>, state: &[f64]) -> Result<DesignModel, StabilityError> {
    let m = cl.law_model;
    let (nd, ns) = (cl.setup.nd, cl.setup.ns);
    let x = &state[..ns];
    let (mut mt, mut la) = (vec![0.0; nd * nd], vec![0.0; nd]);
    m.fl_terms(x, &mut mt, &mut la);
    let (mut dmt, mut dla) = (vec![0.0; nd * nd * ns], vec![0.0; nd * ns]);
    m.fl_terms_jacobian(x, &mut dmt, &mut dla);
    let mut kin = vec![0.0; ns * ns];
    m.dftau_dx(x, &vec![0.0; nd], &mut kin);
    let k1 = DMatrix::from_fn(nd, nd, |i, j| kin[i * ns + j]);
    let k2 = DMatrix::from_fn(nd, nd, |i, j| kin[i * ns + nd + j]);
    let kinematics = (0..nd * nd).map(|r| k2[(r / nd, r % nd)]).collect();
    let k2_inv = k2.lu().try_inverse().ok_or_else(|| {
        StabilityError::Evaluation("the kinematics J(η) is singular at the trim".into())
    })?;
    let dla_eta = DMatrix::from_fn(nd, nd, |i, j| dla[i * ns + j]);
    let dla_nu = DMatrix::from_fn(nd, nd, |i, j| dla[i * ns + nd + j]);
    let damping = &dla_nu * k2_inv;
    let stiffness = dla_eta - &damping * k1;
    let mut x0 = x.to_vec();
    x0[nd..].iter_mut().for_each(|v| *v = 0.0);
    m.fl_terms_jacobian(&x0, &mut dmt, &mut dla);
    let row_major = |a: &DMatrix<f64>| (0..nd * nd).map(|r| a[(r / nd, r % nd)]).collect();
    let model = DesignModel {
        nd,
        m_theta: mt,
        damping: row_major(&damping),
        stiffness: row_major(&stiffness),
        restoring_stiffness: (0..nd * nd).map(|r| dla[(r / nd) * ns + r % nd]).collect(),
        kinematics,
    };
    let finite = [
        &model.m_theta,
        &model.damping,
        &model.stiffness,
        &model.restoring_stiffness,
        &model.kinematics,
    ]
    .iter()
    .all(|v| v.iter().all(|x| x.is_finite()));
    if !finite {
        return Err(StabilityError::Evaluation(
            "the model's linearization at the trim is not finite".into(),
        ));
    }
    Ok(model)
}
