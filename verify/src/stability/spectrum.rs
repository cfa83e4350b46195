//! The designed spectrum of a closed loop and the matching of computed eigenvalues to it.
//!
//! Per controlled DOF i (η̃ = η_d − η, Eq. 17/25): the roots of s² + k_d,i s + k_p,i
//! (kind [`ModeKind::Designed`]). For the α-UDE (Eq. 26, exact or previous-step
//! accelerometer): −1/τ_d,i per controlled DOF ([`ModeKind::Filter`]). With the filtered
//! (dirty-derivative) accelerometer the per-axis design-level loop
//! (η, η̇, ξ, v) with η̈ = U + d − d̂, d̂ = c₁((η̇ − v)/τ_f − U) + c₂(η̇ − ξ), ξ̇ = U,
//! v̇ = (η̇ − v)/τ_f is solved for its four eigenvalues instead (c₁ = (1−α)/α, c₂ = 1/(ατ_d)).
//!
//! The modes the design leaves alone come from the closed loop itself: in the coordinates
//! (η, η̇ = J(η)ν, z) the matrix Ã = T A T⁻¹ is block triangular when the partial feedback
//! linearization decouples the controlled DOFs; the block of the uncontrolled DOFs (positions
//! and inertial velocities) gives their eigenvalues. A free position whose column of A is zero
//! (x of the testbed) is an integrator (designed value 0, [`ModeKind::FreeIntegrator`]); the
//! rest are [`ModeKind::Uncontrolled`] (the surge velocity mode at the trim). A thruster with
//! a motor lag adds −1/T_m ([`ModeKind::Actuator`], [`super::actuator`]).
//!
//! Matching: greedy global nearest pairs (repeatedly the closest remaining computed/designed
//! pair), which is optimal for well-separated sets like these.

pub use fathom_control::{assign, pd_roots, DesignedPole, ModeKind};
use serde::{Serialize, Serializer};

/// A [`ModeKind`] in JSON: its snake_case name ([`ModeKind::as_str`]).
pub(crate) fn kind_name<S: Serializer>(kind: &ModeKind, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(kind.as_str())
}

/// A computed eigenvalue matched to a designed one.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Mode {
    /// Re λ of the computed eigenvalue, 1/s.
    pub re: f64,
    /// Im λ, rad/s.
    pub im: f64,
    /// Re of the designed eigenvalue it is matched to.
    pub designed_re: f64,
    /// Im of the designed eigenvalue.
    pub designed_im: f64,
    /// The designed mode's kind.
    #[serde(serialize_with = "kind_name")]
    pub kind: ModeKind,
    /// The designed mode's DOF.
    pub dof: String,
    /// ζ = −Re λ/|λ| (None for λ = 0).
    pub damping: Option<f64>,
    /// ω_n = |λ|, rad/s.
    pub natural_frequency: f64,
    /// |λ − λ_designed|.
    pub error: f64,
}

/// Build a [`Mode`] from a computed eigenvalue and its designed partner.
pub fn mode(ev: (f64, f64), d: &DesignedPole) -> Mode {
    let mag = ev.0.hypot(ev.1);
    Mode {
        re: ev.0,
        im: ev.1,
        designed_re: d.re,
        designed_im: d.im,
        kind: d.kind,
        dof: d.dof.clone(),
        damping: if mag > 0.0 { Some(-ev.0 / mag) } else { None },
        natural_frequency: mag,
        error: (ev.0 - d.re).hypot(ev.1 - d.im),
    }
}

/// Match eigenvalues to the designed poles; modes in the order of `designed`.
pub fn match_modes(computed: &[(f64, f64)], designed: &[DesignedPole]) -> Vec<Mode> {
    let d: Vec<(f64, f64)> = designed.iter().map(|p| (p.re, p.im)).collect();
    let a = assign(computed, &d);
    designed
        .iter()
        .zip(&a)
        .filter(|(_, &i)| i != usize::MAX)
        .map(|(p, &i)| mode(computed[i], p))
        .collect()
}

/// The eigenvalues of a row-major n×n matrix (empty when they cannot be computed): the
/// eigensolver the laws' designed spectra are computed with ([`fathom_control::Eigenvalues`]).
pub fn eigenvalues_of(a: &[f64], n: usize) -> Vec<(f64, f64)> {
    if a.len() != n * n {
        return Vec::new();
    }
    super::eigen::eigenvalues(&nalgebra::DMatrix::from_row_slice(n, n, a)).unwrap_or_default()
}

/// The four design-level poles of one axis with the filtered accelerometer (module doc).
#[cfg(test)]
pub fn filtered_axis_poles(
    k_p: f64,
    k_d: f64,
    tau_d: f64,
    alpha: f64,
    tau_f: f64,
) -> Vec<(f64, f64)> {
    eigenvalues_of(
        &fathom_control::filtered_axis_matrix(k_p, k_d, tau_d, alpha, tau_f),
        4,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn filtered_axis_tends_to_the_ideal_design() {
        // τ_f → 0: the dirty derivative becomes the exact acceleration; poles → PD roots,
        // −1/τ_d, and a fast pole near −1/(α τ_f)·… (far left).
        let p = filtered_axis_poles(1.0, 2.5, 2.5, 0.9, 1e-5);
        let mut re: Vec<f64> = p.iter().map(|x| x.0).collect();
        re.sort_by(f64::total_cmp);
        assert!(re[0] < -1e4);
        for (got, want) in re[1..].iter().zip([-2.0, -0.5, -0.4]) {
            assert!((got - want).abs() < 1e-3, "{re:?}");
        }
    }
}
