//! Open-water curves: `model = { type = "open_water", kt, kq, valid_j }`; needs the
//! thruster's `diameter`.

use super::context::{numbers, polynomial, Cx};
use super::{ThrustKind, ThrustSpec, ThrustSummary};
use crate::error::{ErrorKind, SpecError};
use crate::raw_values::Numbers;
use schemars::JsonSchema;

/// This model's row of the table of thrust models in [`mod@crate::format`].
macro_rules! format_row {
    () => {
        r#" | `open_water` | `kt`, `kq` (polynomial coefficients in J, constant term first, 1 to 16; `kt[0]` > 0), `valid_j = [J_min, J_max]` (J_min < J_max, containing 0); needs `diameter` | T = ρ D⁴ K_T(J) n\|n\|, Q = ρ D⁵ K_Q(J) n\|n\|, J = V_a/(nD). **Outside `valid_j`** K_T, K_Q continue linearly with their slope at the nearer end (T stays C¹; far out this is T = ρD⁴[(K_T(j_b) − K_T′(j_b) j_b) n\|n\| + K_T′(j_b) \|n\| V_a/D]). **n < 0**: the same curves in the signed J (odd symmetry, T(−n, −V_a) = −T(n, V_a)). **n = 0**: J is undefined; T = Q = 0 (the limit of the extended form, \|J\| → ∞), derivative 0 there. |"#
    };
}
pub(crate) use format_row;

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

raw_keys! {
    /// The keys of `type = "open_water"`.
    pub(crate) struct Raw {
        kt: Numbers,
        kq: Numbers,
        valid_j: Numbers,
    }
}

/// Open-water curves K_T(J) = Σ `kt[i]` Jⁱ, K_Q(J) = Σ `kq[i]` Jⁱ in J = V_a/(nD) (needs the
/// thruster's `diameter`): T = ρ D⁴ K_T n|n|, Q = ρ D⁵ K_Q n|n|; linear extension of
/// K_T, K_Q beyond `valid_j`, odd symmetry for n < 0, T = Q = 0 at n = 0.
#[derive(JsonSchema)]
#[serde(deny_unknown_fields)]
#[allow(dead_code)]
pub(crate) struct Schema {
    /// K_T coefficients, constant term first (1 to 16; K_T(0) > 0).
    #[schemars(length(min = 1, max = 16))]
    kt: Vec<f64>,
    /// K_Q coefficients, constant term first (1 to 16).
    #[schemars(length(min = 1, max = 16))]
    kq: Vec<f64>,
    /// [J_min, J_max], the range of J the polynomials are valid on; must contain 0.
    valid_j: [f64; 2],
}

impl ThrustSpec for OpenWater {
    const NAME: &'static str = "open_water";
    type Raw = Raw;
    type Schema = Schema;

    fn validate(cx: &Cx<'_>, raw: &Raw) -> Result<Self, SpecError> {
        let src = cx.src;
        let diameter = cx.diameter()?;
        let kt_raw = cx.required(
            &raw.kt,
            "kt",
            "the K_T(J) polynomial coefficients, constant term first",
        )?;
        let kq_raw = cx.required(
            &raw.kq,
            "kq",
            "the K_Q(J) polynomial coefficients, constant term first",
        )?;
        let vj_raw = cx.required(
            &raw.valid_j,
            "valid_j",
            "[J_min, J_max], the advance ratios the curves are valid for",
        )?;
        let kt = polynomial(src, kt_raw, &cx.field("kt"))?;
        let kq = polynomial(src, kq_raw, &cx.field("kq"))?;
        if kt[0] <= 0.0 {
            return Err(src.error(
                ErrorKind::NonPositive,
                kt_raw.get_ref()[0].span(),
                cx.field("kt[0]"),
                format!("the bollard-pull thrust coefficient K_T(0) = kt[0] must be > 0 (the thruster must push forward for n > 0), got {}", kt[0]),
            ));
        }
        let vj = numbers(src, vj_raw, &cx.field("valid_j"))?;
        if vj.len() != 2 {
            return Err(src.error(
                ErrorKind::InvalidValue,
                vj_raw.span(),
                cx.field("valid_j"),
                format!(
                    "expected two advance ratios [J_min, J_max], got {}",
                    vj.len()
                ),
            ));
        }
        // Finite (`numbers`), so `>=` is the negation of `<`.
        if vj[0] >= vj[1] || vj[0] > 0.0 || vj[1] < 0.0 {
            return Err(src.error(
                ErrorKind::InvalidValue,
                vj_raw.span(),
                cx.field("valid_j"),
                format!(
                    "valid_j = [{}, {}] must be an interval J_min < J_max that contains J = 0 (bollard pull, and the reverse branch by odd symmetry)",
                    vj[0], vj[1]
                ),
            ));
        }
        Ok(OpenWater {
            diameter,
            kt,
            kq,
            valid_j: [vj[0], vj[1]],
        })
    }
}

impl ThrustKind for OpenWater {
    fn diameter(&self) -> Option<f64> {
        Some(self.diameter)
    }

    fn bollard_thrust(&self, n: f64, rho: f64) -> f64 {
        rho * self.diameter.powi(4) * self.kt[0] * n * n.abs()
    }

    fn overflow_checks(&self, thruster: &str) -> (Vec<(&'static str, f64)>, String) {
        let [lo, hi] = self.valid_j;
        let ends = |c: &[f64]| {
            let (a, da) = poly(c, lo);
            let (b, db) = poly(c, hi);
            a.abs() + da.abs() * (1.0 + lo.abs()) + b.abs() + db.abs() * (1.0 + hi.abs())
        };
        (
            vec![
                ("K_T and its slope at the ends of valid_j", ends(&self.kt)),
                ("K_Q and its slope at the ends of valid_j", ends(&self.kq)),
            ],
            format!("the open-water curves of thruster `{thruster}`"),
        )
    }

    fn summary(&self, num: &dyn Fn(f64) -> String) -> ThrustSummary {
        ThrustSummary {
            description: format!(
                "K_T(J), K_Q(J) of degree {} and {}, J in [{}, {}]",
                self.kt.len() - 1,
                self.kq.len() - 1,
                num(self.valid_j[0]),
                num(self.valid_j[1])
            ),
            source: None,
            kt0: Some(self.kt[0]),
            kq0: Some(self.kq[0]),
        }
    }
}
