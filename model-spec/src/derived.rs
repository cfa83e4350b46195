//! Quantities derived from the (finite) spec values must be finite too: a finite input can
//! overflow f64 in a product or a sum (mass 1e308 gives m g = inf, `AQ = [1e308, 1e308]`
//! gives K_Q0 = inf), and the generated code and every verdict would then compute with ±∞ or
//! NaN. Each is an [`ErrorKind::NonFiniteDerived`] at the key it comes from.

use crate::error::{ErrorKind, Source, SpecError};
use crate::model::*;
use crate::raw::{RawSpec, RawThruster};
use std::ops::Range;

/// Check the derived quantities of a model assembled from `raw`.
pub(crate) fn check(model: &Model, raw: &RawSpec, src: &Source<'_>) -> Result<(), SpecError> {
    let rb = &model.rigid_body;
    let r = raw.rigid_body.get_ref();
    let g = model.environment.gravity;
    let rho = model.environment.water_density;
    let fail = |span: Range<usize>, field: &str, what: String| {
        src.error(
            ErrorKind::NonFiniteDerived,
            span,
            field,
            format!("{what} is not finite (the inputs are finite but the result overflows f64); use values of a physical size"),
        )
    };
    let mg = rb.mass * g;
    if !mg.is_finite() {
        return Err(fail(
            r.mass.span(),
            "rigid_body.mass",
            format!("m·g = {} · {g}", rb.mass),
        ));
    }
    let restoring = |w: f64, c: [f64; 3]| c.iter().all(|x| (w * x).is_finite());
    if !restoring(rb.weight, rb.center_of_gravity) || !(rb.weight - rb.buoyancy).is_finite() {
        return Err(fail(
            r.center_of_gravity.span(),
            "rigid_body.center_of_gravity",
            "the restoring moment W·r_g".to_string(),
        ));
    }
    if !restoring(rb.buoyancy, rb.center_of_buoyancy) {
        return Err(fail(
            r.center_of_buoyancy.span(),
            "rigid_body.center_of_buoyancy",
            "the restoring moment B·r_b".to_string(),
        ));
    }
    let mrb = model.rigid_body_mass_matrix();
    if mrb.iter().flatten().any(|x| !x.is_finite()) {
        return Err(fail(
            r.center_of_gravity.span(),
            "rigid_body.center_of_gravity",
            "the rigid-body mass matrix M_RB (m·r_g)".to_string(),
        ));
    }
    let ma = model.added_mass_matrix();
    let mut scale = 0.0f64;
    for i in 0..6 {
        for j in 0..6 {
            let x = mrb[i][j] + ma[i][j];
            scale = scale.max(x.abs());
            if !x.is_finite() || !scale.is_finite() {
                let span = raw.added_mass.as_ref().map_or(r.mass.span(), |a| a.span());
                return Err(fail(
                    span,
                    "added_mass",
                    format!("the mass matrix entry M[{i}][{j}] = M_RB + M_A"),
                ));
            }
        }
    }
    let columns = model.configuration_matrix_full();
    for (k, (t, col)) in model.thrusters.iter().zip(&columns).enumerate() {
        let rt: &RawThruster = raw.thruster.get_ref()[k].get_ref();
        if col.iter().any(|x| !x.is_finite()) {
            return Err(fail(
                rt.position.span(),
                &format!("thruster[{k}].position"),
                format!("the moment arm r × e of thruster `{}`", t.name),
            ));
        }
        let model_at = || match &rt.model {
            Some(m) => (format!("thruster[{k}].model"), m.span()),
            None => (format!("thruster[{k}]"), raw.thruster.get_ref()[k].span()),
        };
        if let Some(d) = t.model.diameter() {
            if !(rho * d.powi(5)).is_finite() || !(rho * d.powi(4)).is_finite() {
                let (field, span) = match &rt.diameter {
                    Some(dd) => (format!("thruster[{k}].diameter"), dd.span()),
                    None => model_at(),
                };
                return Err(fail(span, &field, format!("ρ D⁵ of thruster `{}`", t.name)));
            }
        }
        let (checks, who) = t.model.overflow_checks(&t.name);
        let (field, span) = match (&rt.propeller_file, &rt.propeller) {
            (Some(f), _) => (format!("thruster[{k}].propeller_file"), f.span()),
            (None, Some(p)) => (format!("thruster[{k}].propeller"), p.span()),
            (None, None) => model_at(),
        };
        for (what, x) in checks {
            if !x.is_finite() {
                return Err(fail(span.clone(), &field, format!("{what} of {who}")));
            }
        }
    }
    Ok(())
}
