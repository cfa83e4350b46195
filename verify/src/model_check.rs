//! The summary of a vehicle spec that `fathom check` prints: the modelled DOFs, the mass
//! matrix M = M_RB + M_A (the paper's Eq. 4 for the testbed), its inverse and eigenvalues,
//! the thruster configuration matrix B with τ = B T (rows = DOFs, columns = thrusters; the
//! paper's Eq. 8) and its rank, the bollard pull of each propeller, and the non-fatal
//! warnings of [`model_spec::warnings`].

use crate::fmt;
use model_spec::{CoriolisModel, Model};
use nalgebra::DMatrix;
use serde::Serialize;

/// One thruster's propeller and thrust model as the check reports it (in spec order).
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct PropellerSummary {
    /// The thruster's name.
    pub thruster: String,
    /// The thrust model's `type` (`four_quadrant`, `quadratic`, `open_water`, `table`).
    pub model: String,
    /// The four-quadrant propeller's name, or a description of the other models.
    pub propeller: String,
    /// Propeller file, if not inline.
    pub source: Option<String>,
    /// D, m (`null` for the models without a diameter).
    pub diameter: Option<f64>,
    /// |n| limit, rev/s (the key is absent without a limit).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_speed: Option<f64>,
    /// Bollard-pull K_T0 (T = K_T0 ρ n² D⁴ at n > 0): C_T*(0) · 0.49 π³ / 8 for the
    /// four-quadrant model, kt\[0\] for open water; `null` for quadratic and table.
    pub kt0: Option<f64>,
    /// Bollard-pull K_Q0 (Q = K_Q0 ρ n² D⁵) likewise.
    pub kq0: Option<f64>,
    /// Bollard thrust T(+max_speed, 0) and T(−max_speed, 0), N (absent without a limit).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bollard_thrust: Option<[f64; 2]>,
    /// Where the energy comes from: `"shaft"` (∫ 2π n Q dt) or `"electric"` (∫ P dt, a power
    /// table).
    pub energy: String,
}

/// What a vehicle spec defines, with the derived matrices; `fathom check` prints it and
/// serializes it as is with `--json`.
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct SpecSummary {
    /// The vehicle's name.
    pub name: String,
    /// The spec as the caller names it (its path).
    pub spec: String,
    /// Modelled DOFs in Fossen's order (the row/column order of every matrix below).
    pub dofs: Vec<String>,
    /// State vector names x = [η; ν].
    pub states: Vec<String>,
    /// ρ, kg/m³.
    pub water_density: f64,
    /// g, m/s².
    pub gravity: f64,
    /// `"full"` or `"paper_eq5"`.
    pub coriolis: String,
    /// M = M_RB + M_A restricted to the DOFs, as rows.
    pub mass_matrix: Vec<Vec<f64>>,
    /// M⁻¹ (from the Cholesky factor of M), as rows.
    pub mass_matrix_inv: Vec<Vec<f64>>,
    /// Eigenvalues of M, ascending.
    pub mass_matrix_eigenvalues: Vec<f64>,
    /// Thruster names in spec order (the column order of the configuration matrix).
    pub thrusters: Vec<String>,
    /// B (rows = DOFs, columns = thrusters): column k is [e_k; r_k × e_k] restricted to the DOFs.
    pub configuration_matrix: Vec<Vec<f64>>,
    /// Numerical rank of B (tolerance 1e-9 · max |B|).
    pub configuration_rank: usize,
    /// K_T0 of each thruster's propeller, in thruster order (`null` where the model has none).
    pub kt0: Vec<Option<f64>>,
    /// K_Q0 of each thruster's propeller, in thruster order (`null` where the model has none).
    pub kq0: Vec<Option<f64>>,
    /// Each thruster's propeller and thrust model, in thruster order.
    pub propellers: Vec<PropellerSummary>,
    /// The probable mistakes of [`model_spec::warnings`].
    pub warnings: Vec<String>,
    /// The informational findings of [`model_spec::notes`] (a net buoyancy, dropped
    /// couplings), and what validation changed (an added-mass pair symmetrized,
    /// [`model_spec::load_noted`]) when the caller adds it.
    pub notes: Vec<String>,
}

/// A matrix as rows.
fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| m.row(i).iter().copied().collect())
        .collect()
}

/// Summarize a validated model (`spec`: how to name it): M, M⁻¹ from the Cholesky factor
/// of M, the eigenvalues of M, B and its numerical rank (SVD), each propeller's bollard
/// pull. Fails only if M cannot be inverted, which a validated model excludes (M is checked
/// positive definite).
pub fn summarize(model: &Model, spec: &str) -> Result<SpecSummary, String> {
    let m = model.mass_matrix();
    let inv = m
        .clone()
        .cholesky()
        .map(|c| c.inverse())
        .ok_or_else(|| "the mass matrix is not positive definite".to_string())?;
    let mut eig: Vec<f64> = nalgebra::SymmetricEigen::new(m.clone())
        .eigenvalues
        .iter()
        .copied()
        .collect();
    eig.sort_by(f64::total_cmp);
    let b = model.configuration_matrix();
    let rank = b
        .clone()
        .svd(false, false)
        .rank(1e-9 * b.amax().max(f64::MIN_POSITIVE));
    let propellers: Vec<PropellerSummary> = model
        .thrusters
        .iter()
        .map(|t| {
            let rho = model.environment.water_density;
            let m = t.model.summary(&fmt::num);
            let (propeller, source, kt0, kq0) = (m.description, m.source, m.kt0, m.kq0);
            PropellerSummary {
                thruster: t.name.clone(),
                model: t.model.type_name().to_string(),
                propeller,
                source,
                diameter: t.model.diameter(),
                max_speed: t.max_speed,
                kt0,
                kq0,
                bollard_thrust: t.max_speed.map(|n| {
                    [
                        t.model.bollard_thrust(n, rho),
                        t.model.bollard_thrust(-n, rho),
                    ]
                }),
                energy: if t.model.electric_power(0.0).is_some() {
                    "electric".into()
                } else {
                    "shaft".into()
                },
            }
        })
        .collect();
    Ok(SpecSummary {
        name: model.name.clone(),
        spec: spec.to_string(),
        dofs: model.dofs.iter().map(|d| d.name().to_string()).collect(),
        states: model.state_names().iter().map(|s| s.to_string()).collect(),
        water_density: model.environment.water_density,
        gravity: model.environment.gravity,
        coriolis: match model.options.coriolis {
            CoriolisModel::Full => "full".into(),
            CoriolisModel::PaperEq5 => "paper_eq5".into(),
        },
        mass_matrix: rows(&m),
        mass_matrix_inv: rows(&inv),
        mass_matrix_eigenvalues: eig,
        thrusters: model.thrusters.iter().map(|t| t.name.clone()).collect(),
        configuration_matrix: rows(&b),
        configuration_rank: rank,
        kt0: propellers.iter().map(|p| p.kt0).collect(),
        kq0: propellers.iter().map(|p| p.kq0).collect(),
        propellers,
        warnings: model_spec::warnings(model),
        notes: model_spec::notes(model),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn testbed_summary() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../specs/testbed_auv.toml");
        let model = model_spec::load(std::path::Path::new(path)).unwrap();
        let r = summarize(&model, path).unwrap();
        assert_eq!(r.dofs, ["surge", "heave", "pitch"]);
        assert_eq!(r.thrusters, ["p", "vf", "va"]);
        assert_eq!(
            r.configuration_matrix,
            vec![
                vec![1.0, 0.0, 0.0],
                vec![0.0, -1.0, -1.0],
                vec![0.0, 0.585, -0.585]
            ]
        );
        assert_eq!(r.configuration_rank, 3);
        // M M⁻¹ = I.
        for i in 0..3 {
            for j in 0..3 {
                let p: f64 = (0..3)
                    .map(|k| r.mass_matrix[i][k] * r.mass_matrix_inv[k][j])
                    .sum();
                assert!((p - if i == j { 1.0 } else { 0.0 }).abs() < 1e-12);
            }
        }
    }
}
