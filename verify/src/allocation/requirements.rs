//! Attainability requirements per DOF, as data: "the vehicle must produce at least ±m in DOF
//! i" (N for translations, N·m for rotations), judged against the per-DOF extents of the
//! attainable set ([`super::attainable::dof_extents`]): met when max ≥ m and min ≤ −m.

use super::attainable::Extent;
use fathom_control::allocation::AllocError;

/// DOF `dof` (index in the model's DOF order) must reach `magnitude` (≥ 0) in both directions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Requirement {
    /// Index of the DOF in the model's DOF order.
    pub dof: usize,
    /// N or N·m, finite and ≥ 0.
    pub magnitude: f64,
}

/// One requirement judged.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RequirementCheck {
    /// The requirement judged.
    pub requirement: Requirement,
    /// The DOF's extent (`None`: no attainable point with the other DOFs at their reference).
    pub min: Option<f64>,
    /// (Both N or N·m; max is the + extent, min the − extent.)
    pub max: Option<f64>,
    /// max ≥ magnitude and min ≤ −magnitude.
    pub met: bool,
}

/// Judge every requirement against `extents` (one per DOF). A DOF index out of range, a
/// negative or non-finite magnitude, or a DOF required twice is invalid input.
pub fn check_requirements(
    extents: &[Extent],
    requirements: &[Requirement],
) -> Result<Vec<RequirementCheck>, AllocError> {
    let mut out: Vec<RequirementCheck> = Vec::with_capacity(requirements.len());
    for &r in requirements {
        let e = extents.get(r.dof).ok_or_else(|| {
            AllocError::InvalidInput(format!("requirement on DOF {} of {}", r.dof, extents.len()))
        })?;
        if !(r.magnitude.is_finite() && r.magnitude >= 0.0) {
            return Err(AllocError::InvalidInput(format!(
                "required magnitude {} must be finite and ≥ 0",
                crate::fmt::num(r.magnitude)
            )));
        }
        if out.iter().any(|c| c.requirement.dof == r.dof) {
            return Err(AllocError::InvalidInput(format!(
                "DOF {} is required twice",
                r.dof
            )));
        }
        let met = matches!((e.min, e.max), (Some(lo), Some(hi)) if hi >= r.magnitude && lo <= -r.magnitude);
        out.push(RequirementCheck {
            requirement: r,
            min: e.min,
            max: e.max,
            met,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_directions_are_required() {
        let ext = [
            Extent {
                min: Some(-64.8),
                max: Some(50.5),
            },
            Extent {
                min: None,
                max: None,
            },
            Extent {
                min: Some(f64::NEG_INFINITY),
                max: Some(f64::INFINITY),
            },
        ];
        let r = |dof, magnitude| Requirement { dof, magnitude };
        let c = check_requirements(&ext, &[r(0, 40.0), r(1, 0.0), r(2, 1e9)]).unwrap();
        assert_eq!(
            c.iter().map(|c| c.met).collect::<Vec<_>>(),
            [true, false, true]
        );
        // 50.5 up but 64.8 down: ±60 fails on the upper side only.
        assert!(!check_requirements(&ext, &[r(0, 60.0)]).unwrap()[0].met);
        assert!(check_requirements(&ext, &[r(0, 50.5)]).unwrap()[0].met);
        assert!(check_requirements(&ext, &[r(3, 1.0)]).is_err());
        assert!(check_requirements(&ext, &[r(0, -1.0)]).is_err());
        assert!(check_requirements(&ext, &[r(0, f64::NAN)]).is_err());
        assert!(check_requirements(&ext, &[r(0, 1.0), r(0, 2.0)]).is_err());
    }
}
