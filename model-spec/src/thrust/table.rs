//! The bollard table: `model = { type = "table", speed, thrust, torque | power }`.

use super::context::{row, Cx};
use super::{Pchip, ThrustKind, ThrustSpec, ThrustSummary};
use crate::error::{ErrorKind, Source, SpecError};
use crate::raw_values::Numbers;
use schemars::JsonSchema;

/// This model's row of the table of thrust models in [`mod@crate::format`].
macro_rules! format_row {
    () => {
        r#" | `table` | `speed` (rev/s, strictly increasing; reverse rows negative, forward positive, in one array), `thrust` (N, strictly increasing), and exactly one of `torque` (N·m) or `power` (electrical W, ≥ 0); equal lengths, 2 to 256 points | Monotone PCHIP (Fritsch–Carlson, slopes by Fritsch–Butland's weighted harmonic mean, as MATLAB `pchip`): C¹, every tabulated point reproduced exactly, monotone between. Beyond the first/last speed the end values are held. Bollard data: no V_a dependence. With `power`, the torque output is 0 and energy is ∫ P dt. |"#
    };
}
pub(crate) use format_row;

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

raw_keys! {
    /// The keys of `type = "table"`.
    pub(crate) struct Raw {
        speed: Numbers,
        thrust: Numbers,
        torque: Numbers,
        power: Numbers,
    }
}

/// A bollard table (V_a = 0) interpolated by monotone PCHIP (Fritsch–Carlson), held at
/// the end values beyond: equal-length rows (2 to 256 points), forward and reverse speeds
/// in one array; exactly one of `torque` / `power`.
#[derive(JsonSchema)]
#[serde(deny_unknown_fields)]
#[allow(dead_code)]
pub(crate) struct Schema {
    /// Propeller speed n, rev/s, strictly increasing (negative = reverse).
    #[schemars(length(min = 2, max = 256))]
    speed: Vec<f64>,
    /// Thrust T, N, strictly increasing with speed.
    #[schemars(length(min = 2, max = 256))]
    thrust: Vec<f64>,
    /// Shaft torque Q, N·m (energy ∫ 2π n Q dt).
    #[schemars(length(min = 2, max = 256))]
    torque: Option<Vec<f64>>,
    /// Electrical power P ≥ 0, W (energy ∫ P dt).
    #[schemars(length(min = 2, max = 256))]
    power: Option<Vec<f64>>,
}

impl ThrustSpec for ThrustTable {
    const NAME: &'static str = "table";
    type Raw = Raw;
    type Schema = Schema;

    fn validate(cx: &Cx<'_>, raw: &Raw) -> Result<Self, SpecError> {
        let (src, at) = (cx.src, cx.at.as_str());
        let speed_raw = cx.required(
            &raw.speed,
            "speed",
            "the propeller speeds n, rev/s, strictly increasing",
        )?;
        let thrust_raw = cx.required(&raw.thrust, "thrust", "the thrust T at each speed, N")?;
        let speed = row(src, speed_raw, &cx.field("speed"))?;
        let thrust = row(src, thrust_raw, &cx.field("thrust"))?;
        same_length(src, &speed, thrust_raw, &thrust, at, "thrust")?;
        increasing(src, speed_raw, &speed, &cx.field("speed"), "speed")?;
        increasing(src, thrust_raw, &thrust, &cx.field("thrust"), "thrust")?;
        let shaft = shaft(cx, raw, &speed)?;
        Ok(ThrustTable {
            thrust: Pchip::new(&speed, &thrust),
            shaft,
        })
    }
}

/// Exactly one of `torque` / `power`, a row like `speed`'s (power ≥ 0).
fn shaft(cx: &Cx<'_>, raw: &Raw, speed: &[f64]) -> Result<TableShaft, SpecError> {
    let (src, at) = (cx.src, cx.at.as_str());
    match (&raw.torque, &raw.power) {
        (Some(_), Some(p)) => Err(src.error(
            ErrorKind::Conflict,
            p.span(),
            cx.field("power"),
            "give either `torque` (N·m) or `power` (W), not both",
        )),
        (None, None) => Err(src.error(
            ErrorKind::MissingField,
            cx.span.clone(),
            cx.field("torque"),
            format!("the `table` thrust model of thruster `{}` needs `torque` (shaft torque, N·m) or `power` (electrical power, W) at each speed", cx.name),
        )),
        (Some(q), None) => {
            let v = row(src, q, &cx.field("torque"))?;
            same_length(src, speed, q, &v, at, "torque")?;
            Ok(TableShaft::Torque(Pchip::new(speed, &v)))
        }
        (None, Some(p)) => {
            let v = row(src, p, &cx.field("power"))?;
            same_length(src, speed, p, &v, at, "power")?;
            if let Some(i) = v.iter().position(|x| *x < 0.0) {
                return Err(src.error(
                    ErrorKind::Negative,
                    p.get_ref()[i].span(),
                    cx.field(&format!("power[{i}]")),
                    format!("electrical power must be ≥ 0 W, got {}", v[i]),
                ));
            }
            Ok(TableShaft::Power(Pchip::new(speed, &v)))
        }
    }
}

fn same_length(
    src: &Source<'_>,
    speed: &[f64],
    raw: &Numbers,
    v: &[f64],
    at: &str,
    key: &str,
) -> Result<(), SpecError> {
    if v.len() == speed.len() {
        return Ok(());
    }
    Err(src.error(
        ErrorKind::UnequalLengths,
        raw.span(),
        format!("{at}.{key}"),
        format!(
            "`{key}` has {} points but `speed` has {}: the rows of a table must have the same length",
            v.len(),
            speed.len()
        ),
    ))
}

fn increasing(
    src: &Source<'_>,
    raw: &Numbers,
    v: &[f64],
    field: &str,
    what: &str,
) -> Result<(), SpecError> {
    for i in 1..v.len() {
        if v[i] <= v[i - 1] {
            let why = if what == "thrust" {
                " (thrust must grow with speed, so that each thrust has one speed; forward and reverse rows go in one array, reverse speeds and thrusts negative)"
            } else {
                ""
            };
            return Err(src.error(
                ErrorKind::NotMonotone,
                raw.get_ref()[i].span(),
                format!("{field}[{i}]"),
                format!(
                    "`{what}` must be strictly increasing, but {what}[{i}] = {} ≤ {what}[{}] = {}{why}",
                    v[i],
                    i - 1,
                    v[i - 1]
                ),
            ));
        }
    }
    Ok(())
}

impl ThrustKind for ThrustTable {
    fn bollard_thrust(&self, n: f64, _rho: f64) -> f64 {
        self.thrust.eval(n)
    }

    fn electric_power(&self, n: f64) -> Option<f64> {
        match &self.shaft {
            TableShaft::Power(p) => Some(p.eval(n)),
            TableShaft::Torque(_) => None,
        }
    }

    fn speed_range(&self) -> Option<(f64, f64)> {
        let x = &self.thrust.x;
        Some((x[0], x[x.len() - 1]))
    }

    fn default_max_speed(&self) -> Option<f64> {
        let x = &self.thrust.x;
        Some(x[0].abs().max(x[x.len() - 1].abs()))
    }

    fn overflow_checks(&self, thruster: &str) -> (Vec<(&'static str, f64)>, String) {
        let row = match &self.shaft {
            TableShaft::Torque(p) | TableShaft::Power(p) => p,
        };
        let coeffs = |p: &Pchip| {
            (0..p.x.len() - 1)
                .flat_map(|i| p.segment(i))
                .map(f64::abs)
                .sum::<f64>()
        };
        (
            vec![
                ("the interpolating cubics of `thrust`", coeffs(&self.thrust)),
                ("the interpolating cubics of `torque`/`power`", coeffs(row)),
            ],
            format!("the table of thruster `{thruster}`"),
        )
    }

    fn summary(&self, num: &dyn Fn(f64) -> String) -> ThrustSummary {
        let x = &self.thrust.x;
        ThrustSummary {
            description: format!(
                "bollard table of {} speeds in [{}, {}] rev/s, PCHIP",
                x.len(),
                num(x[0]),
                num(x[x.len() - 1])
            ),
            source: None,
            kt0: None,
            kq0: None,
        }
    }
}
