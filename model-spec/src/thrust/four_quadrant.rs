//! The four-quadrant Fourier propeller (Eqs. 9–12): `model = { type = "four_quadrant",
//! propeller_file | propeller }`, or the thruster's own `propeller_file` / `propeller`
//! (without `model`); needs the thruster's `diameter`.

use super::context::Cx;
use super::{ThrustKind, ThrustSpec, ThrustSummary};
use crate::error::{ErrorKind, Source, SpecError};
use crate::propeller::{self, Propeller};
use crate::raw_values::RawPropeller;
use schemars::JsonSchema;
use std::ops::Range;
use std::path::Path;
use toml::Spanned;

/// This model's row of the table of thrust models in [`mod@crate::format`].
macro_rules! format_row {
    () => {
        r#" | `four_quadrant` | `propeller_file` or `propeller` (as above); needs `diameter` | T = C_T*(β) π/8 ρ (V_a² + (0.7πnD)²) D², β = atan2(V_a, 0.7πnD); Q likewise with C_Q* and D³ (Eqs. 9–12). The default: `propeller_file = …` on the thruster means this model. |"#
    };
}
pub(crate) use format_row;

/// The four-quadrant propeller of diameter D.
#[derive(Clone, Debug, PartialEq)]
pub struct FourQuadrant {
    /// Propeller diameter D, m (> 0).
    pub diameter: f64,
    /// Its open-water characteristics C_T*(β), C_Q*(β).
    pub propeller: Propeller,
}


raw_keys! {
    /// The keys of `type = "four_quadrant"`.
    pub(crate) struct Raw {
        propeller_file: Spanned<String>,
        propeller: Spanned<RawPropeller>,
    }
}

/// The four-quadrant Fourier propeller (Eqs. 9–12; needs the thruster's `diameter`):
/// exactly one of `propeller_file` / `propeller`.
#[derive(JsonSchema)]
#[serde(deny_unknown_fields)]
#[allow(dead_code)]
pub(crate) struct Schema {
    /// Path of a propeller file, relative to the spec's directory.
    #[schemars(length(min = 1))]
    propeller_file: Option<String>,
    /// The Fourier coefficients inline.
    propeller: Option<RawPropeller>,
}

impl ThrustSpec for FourQuadrant {
    const NAME: &'static str = "four_quadrant";
    type Raw = Raw;
    type Schema = Schema;

    fn validate(cx: &Cx<'_>, raw: &Raw) -> Result<Self, SpecError> {
        let diameter = cx.diameter()?;
        let (file, inline) = (raw.propeller_file.as_ref(), raw.propeller.as_ref());
        let (span, at) = (cx.span.clone(), cx.at.as_str());
        on_thruster(cx.src, diameter, file, inline, span, at, cx.base_dir, cx.name)
    }
}

/// The model from a propeller file or an inline propeller (keys under `prefix`, the table
/// holding them at `whole`): the `model` table's, or the thruster's own without one.
#[allow(clippy::too_many_arguments)]
pub(crate) fn on_thruster(
    src: &Source<'_>,
    diameter: f64,
    file: Option<&Spanned<String>>,
    inline: Option<&Spanned<RawPropeller>>,
    whole: Range<usize>,
    prefix: &str,
    base_dir: &Path,
    name: &str,
) -> Result<FourQuadrant, SpecError> {
    let propeller = match (file, inline) {
        (Some(_), Some(p)) => Err(src.error(
            ErrorKind::Conflict,
            p.span(),
            format!("{prefix}.propeller"),
            "give either `propeller_file` or an inline `propeller` table, not both",
        )),
        (None, None) => Err(src.error(
            ErrorKind::MissingField,
            whole,
            format!("{prefix}.propeller_file"),
            format!("thruster `{name}` has no propeller: give `propeller_file = \"…\"` or `propeller = {{ name = …, AT = […], BT = […], AQ = […], BQ = […] }}`, or another thrust model as `model = {{ type = \"quadratic\" | \"open_water\" | \"table\", … }}`"),
        )),
        (Some(f), None) => {
            propeller::load_referenced(src, base_dir, f, &format!("{prefix}.propeller_file"))
        }
        (None, Some(p)) => {
            propeller::from_raw(src, p.get_ref(), &format!("{prefix}.propeller"), None)
        }
    }?;
    Ok(FourQuadrant {
        diameter,
        propeller,
    })
}

impl ThrustKind for FourQuadrant {
    fn diameter(&self) -> Option<f64> {
        Some(self.diameter)
    }

    fn bollard_thrust(&self, n: f64, rho: f64) -> f64 {
        // β = 0 (n > 0) or π (n < 0); T = C_T*(β) π/8 ρ (0.7πnD)² D².
        let beta = if n < 0.0 { std::f64::consts::PI } else { 0.0 };
        let d = self.diameter;
        let vr = 0.7 * std::f64::consts::PI * n * d;
        self.propeller.ct(beta) * std::f64::consts::PI / 8.0 * rho * vr * vr * d * d
    }

    fn overflow_checks(&self, thruster: &str) -> (Vec<(&'static str, f64)>, String) {
        let bound = |a: &[f64], b: &[f64]| a.iter().chain(b).map(|x| x.abs()).sum::<f64>();
        let p = &self.propeller;
        (
            vec![
                ("Σ |AT| + |BT| (the bound of C_T*(β))", bound(&p.at, &p.bt)),
                ("Σ |AQ| + |BQ| (the bound of C_Q*(β))", bound(&p.aq, &p.bq)),
                ("the bollard-pull thrust coefficient K_T0", p.kt0()),
                ("the bollard-pull torque coefficient K_Q0", p.kq0()),
            ],
            format!("propeller `{}` of thruster `{thruster}`", p.name),
        )
    }

    /// A propeller that cannot reverse or gives no thrust. At bollard pull (V_a = 0) the
    /// advance angle is β = 0 for n > 0 and β = π for n < 0, so the thrust has the sign of
    /// C_T*(0) forward and of C_T*(π) in reverse; a one-term series (C_T* = AT\[0\]) is the
    /// same constant in both.
    fn warnings(&self, thruster: &str, out: &mut Vec<String>) {
        let p = &self.propeller;
        let (fwd, rev) = (p.ct(0.0), p.ct(std::f64::consts::PI));
        let scale = p.at.iter().chain(&p.bt).fold(0.0f64, |a, x| a.max(x.abs()));
        let zero = |x: f64| x.abs() <= 1e-12 * scale.max(f64::MIN_POSITIVE);
        let who = format!("thruster `{thruster}` (propeller `{}`)", p.name);
        if scale == 0.0 || (zero(fwd) && zero(rev)) {
            out.push(format!(
                "{who} gives zero thrust at bollard pull: C_T*(0) = {fwd:e} and C_T*(π) = {rev:e}"
            ));
        } else if fwd * rev >= 0.0 || fwd <= 0.0 {
            let hint = if p.at.len() == 1 {
                " (a one-term series C_T* = AT[0] is constant in β)"
            } else {
                ""
            };
            out.push(format!(
                "{who} cannot reverse as expected: at bollard pull C_T*(0) = {fwd:.6} (n > 0) and C_T*(π) = {rev:.6} (n < 0) \
                 should be positive and negative{hint}"
            ));
        }
    }

    fn summary(&self, _num: &dyn Fn(f64) -> String) -> ThrustSummary {
        ThrustSummary {
            description: self.propeller.name.clone(),
            source: self
                .propeller
                .source
                .as_ref()
                .map(|p| p.display().to_string()),
            kt0: Some(self.propeller.kt0()),
            kq0: Some(self.propeller.kq0()),
        }
    }
}
