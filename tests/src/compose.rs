//! The fused `Plant` functions written as the separate functions they fuse: what the
//! generated fused functions are tested against bit for bit, and how a hand-written model
//! (`crate::reference`) provides them.

use verify::VehicleModel;

/// `control_terms` from the separate functions: η̇ = the kinematic rows (the first nd) of
/// `xdot_tau` at τ = 0, (M_θ, Λ) from `fl_terms`, V_a from `inflow`. Output lengths as
/// `control_terms`'s (nd, nd·nd, nd, nt).
pub fn control_terms_separately(
    m: &dyn VehicleModel,
    x: &[f64],
    eta_dot: &mut [f64],
    m_theta: &mut [f64],
    lambda: &mut [f64],
    va: &mut [f64],
) {
    let (nd, ns) = (m.n_dof(), m.n_states());
    let mut f0 = vec![0.0; ns];
    m.xdot_tau(x, &vec![0.0; nd], &mut f0);
    eta_dot.copy_from_slice(&f0[..nd]);
    m.fl_terms(x, m_theta, lambda);
    m.inflow(x, va);
}
