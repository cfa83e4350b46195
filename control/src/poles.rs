//! The designed spectrum of a control law: the eigenvalues its error dynamics are designed to
//! have, which Fathom's stability check matches to the closed loop's computed eigenvalues.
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
//! a motor lag adds −1/T_m ([`ModeKind::Actuator`], the stability check's actuator modes).
//!
//! Matching ([`assign`]): greedy global nearest pairs (repeatedly the closest remaining
//! computed/designed pair), which is optimal for well-separated sets like these.

use crate::math::{hypot, sqrt};
use alloc::string::String;
use alloc::vec;
use alloc::vec::Vec;

/// What a mode is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModeKind {
    /// A root of s² + k_d s + k_p of a controlled DOF.
    Designed,
    /// The α-filter's −1/τ_d (or a filtered accelerometer's pole).
    Filter,
    /// A thruster's motor lag, −1/T_m (the stability check's actuator modes).
    Actuator,
    /// A mode of the uncontrolled DOFs (e.g. the free surge velocity).
    Uncontrolled,
    /// A free position that nothing depends on (a zero eigenvalue; not an instability).
    FreeIntegrator,
}

impl ModeKind {
    /// Is the mode one the controller is responsible for (judged by the verdict)?
    pub fn is_controlled(self) -> bool {
        matches!(
            self,
            ModeKind::Designed | ModeKind::Filter | ModeKind::Actuator
        )
    }
    /// snake_case name.
    pub fn as_str(self) -> &'static str {
        match self {
            ModeKind::Designed => "designed",
            ModeKind::Filter => "filter",
            ModeKind::Actuator => "actuator",
            ModeKind::Uncontrolled => "uncontrolled",
            ModeKind::FreeIntegrator => "free_integrator",
        }
    }
}

/// A designed (expected) eigenvalue.
#[derive(Clone, Debug, PartialEq)]
pub struct DesignedPole {
    /// Re λ, 1/s.
    pub re: f64,
    /// Im λ, rad/s.
    pub im: f64,
    /// What the mode is (designed PD root, α-UDE filter, uncontrolled, free integrator).
    pub kind: ModeKind,
    /// The DOF it belongs to (`heave`, `pitch`, `surge`, …).
    pub dof: String,
}

impl DesignedPole {
    /// Each of `roots` (Re, Im) as a [`ModeKind::Designed`] pole of DOF `dof`.
    pub fn designed(dof: &str, roots: impl IntoIterator<Item = (f64, f64)>) -> Vec<Self> {
        roots
            .into_iter()
            .map(|(re, im)| DesignedPole {
                re,
                im,
                kind: ModeKind::Designed,
                dof: dof.into(),
            })
            .collect()
    }
}

/// Roots of s² + k_d s + k_p.
pub fn pd_roots(k_p: f64, k_d: f64) -> [(f64, f64); 2] {
    let disc = k_d * k_d - 4.0 * k_p;
    if disc >= 0.0 {
        let r = sqrt(disc);
        // Numerically stable pair: q = −(k_d + sign(k_d) r)/2, roots q and k_p/q.
        let q = -0.5 * (k_d + if k_d >= 0.0 { r } else { -r });
        if q == 0.0 {
            return [(0.0, 0.0), (-k_d, 0.0)];
        }
        let (a, b) = (q, k_p / q);
        if a <= b {
            [(a, 0.0), (b, 0.0)]
        } else {
            [(b, 0.0), (a, 0.0)]
        }
    } else {
        let im = 0.5 * sqrt(-disc);
        [(-0.5 * k_d, -im), (-0.5 * k_d, im)]
    }
}

/// Greedy global-nearest assignment of `computed` to `designed` (equal lengths). Returns, for
/// each designed index, the computed index.
pub fn assign(computed: &[(f64, f64)], designed: &[(f64, f64)]) -> Vec<usize> {
    let n = designed.len().min(computed.len());
    let mut pairs: Vec<(f64, usize, usize)> = Vec::with_capacity(computed.len() * designed.len());
    for (i, c) in computed.iter().enumerate() {
        for (j, d) in designed.iter().enumerate() {
            pairs.push((hypot(c.0 - d.0, c.1 - d.1), i, j));
        }
    }
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut used_c = vec![false; computed.len()];
    let mut out = vec![usize::MAX; designed.len()];
    let mut done = 0;
    for (_, i, j) in pairs {
        if done == n {
            break;
        }
        if !used_c[i] && out[j] == usize::MAX {
            used_c[i] = true;
            out[j] = i;
            done += 1;
        }
    }
    out
}

/// The design-level loop of one axis with the filtered accelerometer (module doc), as the
/// row-major 4×4 matrix A of ṡ = A s, s = (η, η̇, ξ, v): its eigenvalues are the axis's four
/// designed poles (computed by the caller's eigensolver, [`crate::Eigenvalues`]).
pub fn filtered_axis_matrix(k_p: f64, k_d: f64, tau_d: f64, alpha: f64, tau_f: f64) -> [f64; 16] {
    let c1 = (1.0 - alpha) / alpha;
    let c2 = 1.0 / (alpha * tau_d);
    // States s = (η, η̇, ξ, v), η_d = 0, d = 0 (poles do not depend on a constant d).
    // U = −k_p η − k_d η̇; acc = (η̇ − v)/τ_f; d̂ = c1 (acc − U) + c2 (η̇ − ξ);
    // η̈ = U − d̂; ξ̇ = U; v̇ = acc.
    let u = [-k_p, -k_d, 0.0, 0.0];
    let acc = [0.0, 1.0 / tau_f, 0.0, -1.0 / tau_f];
    let mut dh = [0.0; 4];
    for i in 0..4 {
        dh[i] = c1 * (acc[i] - u[i]);
    }
    dh[1] += c2;
    dh[2] -= c2;
    [
        0.0,
        1.0,
        0.0,
        0.0, //
        u[0] - dh[0],
        u[1] - dh[1],
        u[2] - dh[2],
        u[3] - dh[3], //
        u[0],
        u[1],
        u[2],
        u[3], //
        acc[0],
        acc[1],
        acc[2],
        acc[3],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use alloc::vec;

    #[test]
    fn pd_roots_by_hand() {
        // s² + 2.5 s + 1 = (s + 2)(s + 0.5); s² + 2 s + 1 = (s + 1)²; s² + 2 s + 5: −1 ± 2i;
        // s² + 2 s − 0.5: −1 ± √1.5.
        assert_eq!(pd_roots(1.0, 2.5), [(-2.0, 0.0), (-0.5, 0.0)]);
        assert_eq!(pd_roots(1.0, 2.0), [(-1.0, 0.0), (-1.0, 0.0)]);
        assert_eq!(pd_roots(5.0, 2.0), [(-1.0, -2.0), (-1.0, 2.0)]);
        let r = pd_roots(-0.5, 2.0);
        assert!((r[0].0 - (-1.0 - 1.5_f64.sqrt())).abs() < 1e-15);
        assert!((r[1].0 - (-1.0 + 1.5_f64.sqrt())).abs() < 1e-15);
        // k_p = 0: a root at 0.
        assert_eq!(pd_roots(0.0, 3.0), [(-3.0, 0.0), (0.0, 0.0)]);
    }

    #[test]
    fn greedy_assignment_pairs_nearest() {
        let computed = [(-0.49, 0.0), (-2.01, 0.0), (0.0, 0.0), (-1.0, 0.3)];
        let designed = [(-2.0, 0.0), (-0.5, 0.0), (-1.0, 0.29), (0.0, 0.0)];
        assert_eq!(assign(&computed, &designed), vec![1, 0, 3, 2]);
    }
}
