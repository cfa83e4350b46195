//! The design model: the vehicle linearized at the operating point, in the coordinates the
//! laws work in (η, η̇ = J(η)ν), for the laws whose designed error dynamics depend on the
//! plant (the PID family: a PID does not cancel the vehicle's dynamics, so its closed-loop
//! poles are those of the vehicle with the PID around it).
//!
//! Near the operating point (η*, η̇*) the model's rows M_θ η̈ + Λ(η, η̇) = τ (docs/guide/model.md)
//! linearize to
//!
//!   M_θ δη̈ + D_η δη̇ + K_η δη = δτ,   D_η = ∂Λ/∂η̇,   K_η = ∂Λ/∂η (η̇ held),
//!
//! and the restoring part alone to ∂g/∂η (G_η). A per-DOF ("decoupled") design reads the
//! diagonal of each matrix ([`DesignModel::axis`]): axis c is m_c η̈_c + d_c η̇_c + k_c η_c = τ_c,
//! which is the vehicle's motion exactly when its DOFs decouple at the operating point
//! (diagonal M_θ, D_η and K_η, as for a vehicle with diagonal added mass and linear damping
//! hovering at level attitude) and an approximation otherwise: there the stability check
//! reports how far the computed poles are from the decoupled design.

use alloc::vec::Vec;

/// The vehicle linearized at the operating point (all row-major nd×nd, model DOF order, SI
/// units: kg or kg·m², N·s/m or N·m·s/rad, N/m or N·m/rad). Computed by the caller (Fathom's
/// stability check, from the controller's model at the trim).
#[derive(Clone, Debug, PartialEq)]
pub struct DesignModel {
    /// Number of DOFs.
    pub nd: usize,
    /// M_θ = M J⁻¹ at the operating point.
    pub m_theta: Vec<f64>,
    /// D_η = ∂Λ/∂η̇.
    pub damping: Vec<f64>,
    /// K_η = ∂Λ/∂η at constant η̇.
    pub stiffness: Vec<f64>,
    /// G_η = ∂g/∂η, the restoring forces' part of K_η.
    pub restoring_stiffness: Vec<f64>,
    /// J(η) at the operating point (η̇ = J ν).
    pub kinematics: Vec<f64>,
}

/// One DOF of the decoupled design: m η̈ + d η̇ + k η = τ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Axis {
    /// m = M_θ\[c,c\] (inertia with added mass).
    pub m: f64,
    /// d = D_η\[c,c\] (linear damping at the operating point).
    pub d: f64,
    /// k = K_η\[c,c\] (stiffness: restoring and velocity-dependent terms).
    pub k: f64,
    /// G_η\[c,c\] (the restoring part of k).
    pub k_restoring: f64,
}

impl DesignModel {
    /// The model of a vehicle nobody has linearized: every entry NaN (for a law that does not
    /// read it; a law that does then declares NaN poles, which no check accepts).
    pub fn unknown(nd: usize) -> Self {
        let nan = alloc::vec![f64::NAN; nd * nd];
        DesignModel {
            nd,
            m_theta: nan.clone(),
            damping: nan.clone(),
            stiffness: nan.clone(),
            restoring_stiffness: nan.clone(),
            kinematics: nan,
        }
    }

    /// The same vehicle with every matrix multiplied by `f` (the vehicle that a force
    /// scaled by 1/f drives as this one is driven by the force itself).
    pub fn scaled(&self, f: f64) -> Self {
        let s = |v: &[f64]| v.iter().map(|x| x * f).collect();
        DesignModel {
            nd: self.nd,
            m_theta: s(&self.m_theta),
            damping: s(&self.damping),
            stiffness: s(&self.stiffness),
            restoring_stiffness: s(&self.restoring_stiffness),
            kinematics: self.kinematics.clone(),
        }
    }

    /// The decoupled axis of body DOF `c` (for errors in the body frame, q = J⁻¹ δη): the
    /// diagonal entries of M_θ J, D_η J, K_η J and G_η J (with δη = J q at the operating
    /// point).
    pub fn body_axis(&self, c: usize) -> Axis {
        let nd = self.nd;
        let col = |a: &[f64]| {
            (0..nd)
                .map(|k| a[c * nd + k] * self.kinematics[k * nd + c])
                .sum()
        };
        Axis {
            m: col(&self.m_theta),
            d: col(&self.damping),
            k: col(&self.stiffness),
            k_restoring: col(&self.restoring_stiffness),
        }
    }

    /// The decoupled axis of DOF `c` (an index into the model's DOFs).
    pub fn axis(&self, c: usize) -> Axis {
        let i = c * self.nd + c;
        Axis {
            m: self.m_theta[i],
            d: self.damping[i],
            k: self.stiffness[i],
            k_restoring: self.restoring_stiffness[i],
        }
    }
}

/// The roots of the polynomial c\[0\] sⁿ + c\[1\] sⁿ⁻¹ + … + c\[n\] (c\[0\] ≠ 0), as the
/// eigenvalues of its companion matrix (computed by the caller's eigensolver): (Re, Im), in
/// the solver's order.
pub fn polynomial_roots(c: &[f64], eigenvalues: crate::Eigenvalues<'_>) -> Vec<(f64, f64)> {
    let n = c.len().saturating_sub(1);
    if n == 0 {
        return Vec::new();
    }
    // Companion matrix: first row −c[1..]/c[0], ones on the subdiagonal.
    let mut a = alloc::vec![0.0; n * n];
    for j in 0..n {
        a[j] = -c[j + 1] / c[0];
    }
    for i in 1..n {
        a[i * n + i - 1] = 1.0;
    }
    eigenvalues(&a, n)
}

/// Product of two polynomials (coefficients from the highest power).
pub(crate) fn poly_mul(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut out = alloc::vec![0.0; a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            out[i + j] += x * y;
        }
    }
    out
}

/// Sum of two polynomials (coefficients from the highest power, aligned at the constant).
pub(crate) fn poly_add(a: &[f64], b: &[f64]) -> Vec<f64> {
    let n = a.len().max(b.len());
    let mut out = alloc::vec![0.0; n];
    for (i, x) in a.iter().enumerate() {
        out[n - a.len() + i] += x;
    }
    for (i, y) in b.iter().enumerate() {
        out[n - b.len() + i] += y;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polynomial_algebra_by_hand() {
        // (s + 1)(s + 2) = s² + 3 s + 2; + (s + 5) = s² + 4 s + 7.
        assert_eq!(poly_mul(&[1.0, 1.0], &[1.0, 2.0]), [1.0, 3.0, 2.0]);
        assert_eq!(poly_add(&[1.0, 3.0, 2.0], &[1.0, 5.0]), [1.0, 4.0, 7.0]);
    }

    #[test]
    fn companion_matrix_of_a_cubic() {
        // 2 s³ + 4 s² − 6 s − 12 = 2 (s + 2)(s² − 3): first row (−2, 3, 6), subdiagonal ones.
        let seen = core::cell::RefCell::new(Vec::new());
        let solver = |a: &[f64], n: usize| {
            seen.borrow_mut().extend_from_slice(a);
            alloc::vec![(0.0, 0.0); n]
        };
        assert_eq!(polynomial_roots(&[2.0, 4.0, -6.0, -12.0], &solver).len(), 3);
        assert_eq!(
            *seen.borrow(),
            [-2.0, 3.0, 6.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]
        );
    }
}
