//! Thrust models: how a thruster's thrust T(n, V_a) (N) and torque Q(n, V_a) (N·m), or its
//! electrical power P(n) (W), follow from its propeller speed n (rev/s, signed: n > 0 is
//! forward thrust) and the axial inflow V_a (m/s, along the thrust direction e).
//!
//! [`ThrustModel`] is the one extension point: the validated model holds one per thruster,
//! `codegen::vehicle::thrust` builds T and Q symbolically from it (one file per model, so
//! ∂T/∂n, ∂T/∂V_a, the Jacobians and the emitted code follow), and verification uses only
//! the generated functions, except for the energy of a power table ([`ThrustModel::electric_power`]).
//!
//! | model | T | Q |
//! |---|---|---|
//! | [`FourQuadrant`] | C_T*(β) π/8 ρ (V_a² + (0.7πnD)²) D², β = atan2(V_a, 0.7πnD) | C_Q*(β) π/8 ρ (…) D³ |
//! | [`Quadratic`] | k n\|n\| − k_inflow \|n\| V_a, k = k_forward (n > 0) or k_reverse (n ≤ 0) | kq n\|n\| − kq_inflow \|n\| V_a |
//! | [`OpenWater`] | ρ D⁴ K_T(J) n\|n\|, J = V_a/(nD) | ρ D⁵ K_Q(J) n\|n\| |
//! | [`ThrustTable`] | PCHIP of the tabulated T(n) (bollard, no V_a) | PCHIP of Q(n), or none with a power row |

mod pchip;
pub(crate) mod validate;

pub use pchip::{Pchip, SegmentedPchip};

use crate::model::Propeller;

/// A thruster's thrust model (see the module doc for the formulas).
#[derive(Clone, Debug, PartialEq)]
pub enum ThrustModel {
    /// The four-quadrant Fourier propeller (Eqs. 9–12): `model = { type = "four_quadrant",
    /// … }` or, as before, `propeller_file` / `propeller` on the thruster.
    FourQuadrant(FourQuadrant),
    /// T = k n|n| with separate forward and reverse coefficients.
    Quadratic(Quadratic),
    /// Open-water K_T(J), K_Q(J) polynomials.
    OpenWater(OpenWater),
    /// A bollard table interpolated by PCHIP.
    Table(ThrustTable),
}

/// The four-quadrant propeller of diameter D.
#[derive(Clone, Debug, PartialEq)]
pub struct FourQuadrant {
    /// Propeller diameter D, m (> 0).
    pub diameter: f64,
    /// Its open-water characteristics C_T*(β), C_Q*(β).
    pub propeller: Propeller,
}

/// T = k n|n| − k_inflow |n| V_a with k = `k_forward` for n > 0 and `k_reverse` for n ≤ 0
/// (so T(n < 0) = −k_reverse n² at bollard pull); Q = kq n|n| − kq_inflow |n| V_a likewise.
/// The inflow term is Blanke's T_{|n|V_a} (thrust falls as the propeller advances).
#[derive(Clone, Debug, PartialEq)]
pub struct Quadratic {
    /// N/(rev/s)², > 0.
    pub k_forward: f64,
    /// N/(rev/s)², > 0 (magnitude: reverse thrust is −k_reverse n²).
    pub k_reverse: f64,
    /// N·m/(rev/s)², ≥ 0.
    pub kq_forward: f64,
    /// N·m/(rev/s)², ≥ 0.
    pub kq_reverse: f64,
    /// N/((rev/s)·(m/s)), default 0.
    pub k_inflow: f64,
    /// N·m/((rev/s)·(m/s)), default 0.
    pub kq_inflow: f64,
}

/// Open-water curves K_T(J) = Σ_i `kt[i]` Jⁱ and K_Q(J) = Σ_i `kq[i]` Jⁱ in the advance ratio
/// J = V_a/(nD), valid for J in [`valid_j`](Self::valid_j); T = ρ D⁴ K_T(J) n|n|,
/// Q = ρ D⁵ K_Q(J) n|n|.
///
/// - **Reverse (n < 0):** the same curves with J = V_a/(nD) signed, i.e. the propeller is
///   taken as odd-symmetric: T(−n, −V_a) = −T(n, V_a).
/// - **Outside `valid_j`:** K_T and K_Q are extended linearly from the nearer end j_b with the
///   slope there, K(J) = K(j_b) + K′(j_b)(J − j_b) (value and slope continuous, so T stays
///   C¹). Then T = ρ D⁴ [(K_T(j_b) − K_T′(j_b) j_b) n|n| + K_T′(j_b) |n| V_a / D]: Blanke's
///   quadratic form with an inflow term, which has no J in it.
/// - **n = 0:** J is undefined (V_a/0); |J| → ∞ as n → 0 at any V_a ≠ 0, so the extended
///   form applies, and it tends to T = Q = 0. T = Q = 0 at n = 0 exactly, with derivative 0
///   there (the convention of d|n| at 0).
#[derive(Clone, Debug, PartialEq)]
pub struct OpenWater {
    /// Propeller diameter D, m (> 0).
    pub diameter: f64,
    /// K_T polynomial coefficients, constant term first (K_T(0) > 0).
    pub kt: Vec<f64>,
    /// K_Q polynomial coefficients, constant term first.
    pub kq: Vec<f64>,
    /// [j_min, j_max] with j_min ≤ 0 ≤ j_max, j_min < j_max.
    pub valid_j: [f64; 2],
}

/// A bollard table: thrust (and torque or electrical power) against signed propeller speed,
/// forward (n > 0) and reverse (n < 0) rows in one strictly increasing `speed` array,
/// interpolated by [`Pchip`] and held at the end values beyond it. T does not depend on V_a
/// (bollard data: ∂T/∂V_a = 0).
#[derive(Clone, Debug, PartialEq)]
pub struct ThrustTable {
    /// T(n), N, strictly increasing in n (so the inversion n(T) is unique).
    pub thrust: Pchip,
    /// Q(n), N·m, or P(n), W.
    pub shaft: TableShaft,
}

/// The second row of a [`ThrustTable`].
#[derive(Clone, Debug, PartialEq)]
pub enum TableShaft {
    /// Shaft torque Q(n), N·m: energy is ∫ 2π n Q dt.
    Torque(Pchip),
    /// Electrical power P(n) ≥ 0, W (e.g. supply voltage × current): energy is ∫ P dt; the
    /// model's torque output is 0 (not known).
    Power(Pchip),
}

impl ThrustModel {
    /// The spec's `type` name.
    pub fn type_name(&self) -> &'static str {
        match self {
            ThrustModel::FourQuadrant(_) => "four_quadrant",
            ThrustModel::Quadratic(_) => "quadratic",
            ThrustModel::OpenWater(_) => "open_water",
            ThrustModel::Table(_) => "table",
        }
    }

    /// Propeller diameter D, m, for the models that have one.
    pub fn diameter(&self) -> Option<f64> {
        match self {
            ThrustModel::FourQuadrant(f) => Some(f.diameter),
            ThrustModel::OpenWater(o) => Some(o.diameter),
            _ => None,
        }
    }

    /// Bollard-pull thrust T(n, 0), N, at water density `rho` (kg/m³): the reference value
    /// `fathom check` prints (the generated code is the implementation used everywhere else).
    pub fn bollard_thrust(&self, n: f64, rho: f64) -> f64 {
        match self {
            ThrustModel::FourQuadrant(f) => {
                // β = 0 (n > 0) or π (n < 0); T = C_T*(β) π/8 ρ (0.7πnD)² D².
                let beta = if n < 0.0 { std::f64::consts::PI } else { 0.0 };
                let d = f.diameter;
                let vr = 0.7 * std::f64::consts::PI * n * d;
                f.propeller.ct(beta) * std::f64::consts::PI / 8.0 * rho * vr * vr * d * d
            }
            ThrustModel::Quadratic(q) => {
                let k = if n > 0.0 { q.k_forward } else { q.k_reverse };
                k * n * n.abs()
            }
            ThrustModel::OpenWater(o) => rho * o.diameter.powi(4) * o.kt[0] * n * n.abs(),
            ThrustModel::Table(t) => t.thrust.eval(n),
        }
    }

    /// Electrical power P(n), W, of a power table; `None` for a model with a torque (its
    /// power is the shaft power 2π n Q).
    pub fn electric_power(&self, n: f64) -> Option<f64> {
        match self {
            ThrustModel::Table(ThrustTable {
                shaft: TableShaft::Power(p),
                ..
            }) => Some(p.eval(n)),
            _ => None,
        }
    }

    /// The tabulated speed range [n_min, n_max] of a table, rev/s.
    pub fn table_range(&self) -> Option<(f64, f64)> {
        match self {
            ThrustModel::Table(t) => Some((t.thrust.x[0], t.thrust.x[t.thrust.x.len() - 1])),
            _ => None,
        }
    }
}

impl OpenWater {
    /// K_T(J) on `valid_j`, extended linearly beyond (see the type doc).
    pub fn kt_at(&self, j: f64) -> f64 {
        extended(&self.kt, self.valid_j, j)
    }
    /// K_Q(J) likewise.
    pub fn kq_at(&self, j: f64) -> f64 {
        extended(&self.kq, self.valid_j, j)
    }
}

/// Σ c_i jⁱ on [lo, hi], linear beyond with the end slope.
pub fn extended(c: &[f64], [lo, hi]: [f64; 2], j: f64) -> f64 {
    let (p, dp) = poly(c, j.clamp(lo, hi));
    if j > hi {
        p + dp * (j - hi)
    } else if j < lo {
        p + dp * (j - lo)
    } else {
        p
    }
}

/// (Σ c_i xⁱ, Σ i c_i xⁱ⁻¹) by Horner.
pub fn poly(c: &[f64], x: f64) -> (f64, f64) {
    let (mut p, mut dp) = (0.0, 0.0);
    for &ci in c.iter().rev() {
        dp = dp * x + p;
        p = p * x + ci;
    }
    (p, dp)
}
